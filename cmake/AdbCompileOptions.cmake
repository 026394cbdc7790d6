# Warning, sanitizer and Eigen debugging flags shared by every adaptbench target.
add_library(adb_options INTERFACE)
add_library(adb::options ALIAS adb_options)
target_compile_options(adb_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(ADB_WERROR)
  target_compile_options(adb_options INTERFACE -Werror)
endif()
if(ADB_SANITIZE)
  string(REPLACE ";" "," _san "${ADB_SANITIZE}")
  target_compile_options(adb_options INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
  target_link_options(adb_options INTERFACE -fsanitize=${_san})
endif()
if(ADB_CHECK_MALLOC)
  target_compile_definitions(adb_options INTERFACE EIGEN_RUNTIME_NO_MALLOC ADB_CHECK_MALLOC=1)
endif()
if(ADB_INIT_NAN)
  target_compile_definitions(adb_options INTERFACE EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()
# Paths in debug information and __FILE__ relative to the checkout, so that object files do not
# depend on where it is (ccache then shares them between clones; ci/build.sh). The build facts
# that do depend on it are in src/common/build_info.cc alone.
target_compile_options(adb_options INTERFACE "-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=")

# adb_add_library(<module> SOURCES ... DEPS ...): the library adb_<module>, alias adb::<module>.
function(adb_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(adb_${name} STATIC ${ARG_SOURCES})
  add_library(adb::${name} ALIAS adb_${name})
  target_include_directories(adb_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(adb_${name} PUBLIC adb::options ${ARG_DEPS})
endfunction()

# adb_add_test(<name> SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary per module.
function(adb_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE adb::options ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "unit;${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# adb_add_bench(<name> SOURCES ... DEPS ...): a benchmark binary, also a ctest smoke test (label bench).
function(adb_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE adb::options ${ARG_DEPS} benchmark::benchmark)
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01)
  set_tests_properties(${name}_smoke PROPERTIES LABELS bench WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()
