# The one CLI: adaptbench <command> [options]. Each command lives in its own *_command.cc.
add_executable(adaptbench main.cc demo_command.cc run_command.cc merge_command.cc report_command.cc
               snapshot_command.cc index_command.cc)
target_include_directories(adaptbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(adaptbench PRIVATE adb::options adb::common adb::sim adb::learn adb::harness adb::methods adb::report)
if(TARGET adb_render)
  target_link_libraries(adaptbench PRIVATE adb::render)
  target_compile_definitions(adaptbench PRIVATE ADB_HAVE_RENDER)
endif()
# compare (and history): the regression gate over result sets and benchmark files
target_sources(adaptbench PRIVATE compare_command.cc history_command.cc)
target_link_libraries(adaptbench PRIVATE adb::compare)
