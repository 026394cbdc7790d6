# The experiment harness: episodes, methods' interface, metrics (the physics half) and the
# sweep (parse, run, results, merge).
adb_add_library(harness
  SOURCES
    # the physics half: method registry, episodes, metrics (add files here)
    method.cc episode_config.cc trajectory.cc load_schedule.cc metrics.cc episode.cc snapshots.cc
    episode_settings.cc episode_step.cc recorders.cc variation.cc
    # continuous estimates: their truth and their scores
    estimate_truth.cc estimate_metrics.cc
    # the sweep: parse + validate, run in parallel, results and merge
    sweep_config.cc sweep_resolvers.cc schedule.cc sweep.cc
  DEPS adb::common adb::results adb::sim adb::learn adb::estimate Threads::Threads)

# build metadata recorded in every cell file (meta.cxx_flags, meta.adaptbench_version)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _adb_build_type)
get_target_property(_adb_options adb_options INTERFACE_COMPILE_OPTIONS)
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
set_property(SOURCE sweep.cc APPEND PROPERTY COMPILE_DEFINITIONS
  "ADB_CXX_FLAGS=\"${_adb_cxx_flags}\"" "ADB_VERSION=\"${PROJECT_VERSION}\""
  "ADB_CONFIGURED_COMMIT=\"${_adb_git_commit}\"")
