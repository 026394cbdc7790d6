# The offscreen renderer's own tests (built only with OSMesa and libpng, see src/render).
adb_add_test(render_test
  SOURCES renderer_test.cc
  DEPS adb::render
  LABELS render)

# snapshots through the real CLI: run, --no-render, resume, shards + merge, bad input, snapshot
if(TARGET adaptbench)
  add_test(NAME render_snapshot_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/snapshot_cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/snapshot_cli_work)
  set_tests_properties(render_snapshot_cli PROPERTIES LABELS "render;cli" TIMEOUT 600)
endif()
