adb_add_test(report_test
  SOURCES page_test.cc report_data_test.cc
  DEPS adb::report
  LABELS report)

# the page writer's sample page (two charts) in headless Chromium
include(AdbBrowserTest)
set(_sample ${CMAKE_CURRENT_BINARY_DIR}/page_sample)
add_test(NAME report_page_sample
         COMMAND report_test --gtest_filter=PageTest.WritesSamplePageWithRealAssets)
set_tests_properties(report_page_sample PROPERTIES LABELS "report"
                     ENVIRONMENT "ADB_PAGE_SAMPLE_DIR=${_sample}" FIXTURES_SETUP report_page_sample)
adb_add_browser_test(report_page_browser PAGE ${_sample}/index.html CHARTS 2
                     FIXTURES report_page_sample)

# `adaptbench report` on the smoke sweep's results (harness_smoke_run): sections, tables and
# charts against the JSON, the baseline comparison, bad input; then the page in Chromium
if(TARGET adaptbench)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/report_work)
  add_test(NAME report_cli
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py $<TARGET_FILE:adaptbench>
                   ${PROJECT_BINARY_DIR}/tests/harness/smoke_out ${_work})
  set_tests_properties(report_cli PROPERTIES LABELS "report;cli" TIMEOUT 300
                       FIXTURES_REQUIRED harness_smoke FIXTURES_SETUP report_smoke)
  adb_add_browser_test(report_browser PAGE ${_work}/report/index.html
                       CHARTS @${_work}/report/expected_charts FIXTURES report_smoke)
endif()
if(TARGET adaptbench)
  # context and load estimates and snapshots (added to a copy of the smoke results)
  adb_add_browser_test(report_estimates_browser PAGE ${_work}/estimates/report/index.html
                       CHARTS @${_work}/estimates/report/expected_charts FIXTURES report_smoke)
  # censored adaptation times: the heatmap's grey layer and every other chart drawn
  adb_add_browser_test(report_censored_browser PAGE ${_work}/censored-merged/report/index.html
                       CHARTS @${_work}/censored-merged/report/expected_charts FIXTURES report_smoke)
  # a load label with U+2028, U+2029 and markup leaves every chart drawn
  adb_add_browser_test(report_labels_browser PAGE ${_work}/labels/report/index.html
                       CHARTS @${_work}/labels/report/expected_charts FIXTURES report_smoke)
endif()
