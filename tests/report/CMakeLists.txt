adb_add_test(report_test
  SOURCES page_test.cc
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
