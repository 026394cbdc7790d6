adb_add_library(common
  SOURCES args.cc build_info.cc check.cc config_error.cc json_io.cc json_fields.cc rng.cc terminal.cc
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
# the draws round after every operation, as the reference computation does (no fused
# multiply-add where the target has one)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(rng.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()

# build facts (common/build_info.h), on build_info.cc alone: the checkout's path, the flags and
# the configured commit change nothing else, so ccache shares every other file between clones
string(TOUPPER "${CMAKE_BUILD_TYPE}" _adb_build_type)
get_target_property(_adb_options adb_options INTERFACE_COMPILE_OPTIONS)
list(FILTER _adb_options EXCLUDE REGEX "^-ffile-prefix-map=")
list(JOIN _adb_options " " _adb_options)
set(_adb_cxx_flags
    "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_adb_build_type}} -std=c++${CMAKE_CXX_STANDARD} ${_adb_options}")
# the commit at configure time: what --version and the cell files say when the source tree's
# git cannot be asked at run time (an installed binary, a tarball: "unknown")
set(_adb_git_commit "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} rev-parse HEAD
                  OUTPUT_VARIABLE _adb_head OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _adb_git_result ERROR_QUIET)
  if(_adb_git_result EQUAL 0 AND _adb_head MATCHES "^[0-9a-f]+$")
    set(_adb_git_commit "${_adb_head}")
  endif()
endif()
set_property(SOURCE build_info.cc APPEND PROPERTY COMPILE_DEFINITIONS
  "ADB_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\""
  "ADB_BUILD_TYPE=\"$<IF:$<CONFIG:>,${CMAKE_BUILD_TYPE},$<CONFIG>>\""
  "ADB_CXX_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\""
  "ADB_CXX_FLAGS=\"${_adb_cxx_flags}\"" "ADB_VERSION=\"${PROJECT_VERSION}\""
  "ADB_CONFIGURED_COMMIT=\"${_adb_git_commit}\"")
