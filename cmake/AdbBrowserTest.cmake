# adb_add_browser_test(<name> PAGE <index.html> CHARTS <n> [FIXTURES <setup fixture>]): opens a
# written page from file:// in headless Chromium (reports/browser_test.js with playwright-core
# from reports/node_modules, installed by ci/setup.sh) and checks that its <n> charts draw with
# no console errors and no network; the screenshot lands next to the page as screenshot.png.
include_guard(GLOBAL)
find_program(ADB_NODE node)
find_program(ADB_CHROMIUM NAMES chromium chromium-browser)
function(adb_add_browser_test name)
  cmake_parse_arguments(ARG "" "PAGE;CHARTS;FIXTURES" "" ${ARGN})
  if(NOT ADB_NODE)
    set(ADB_NODE node)
  endif()
  if(NOT ADB_CHROMIUM)
    set(ADB_CHROMIUM /usr/bin/chromium)
  endif()
  get_filename_component(_dir "${ARG_PAGE}" DIRECTORY)
  add_test(NAME ${name}
           COMMAND ${ADB_NODE} ${PROJECT_SOURCE_DIR}/reports/browser_test.js ${ARG_PAGE}
                   ${ARG_CHARTS} ${_dir}/screenshot.png)
  set_tests_properties(${name} PROPERTIES LABELS "browser" TIMEOUT 120
                       ENVIRONMENT "ADB_CHROMIUM=${ADB_CHROMIUM}")
  if(ARG_FIXTURES)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${ARG_FIXTURES})
  endif()
endfunction()
