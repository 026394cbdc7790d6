add_subdirectory(common)
add_subdirectory(stats)
add_subdirectory(results)
add_subdirectory(sim)
add_subdirectory(learn)
add_subdirectory(estimate)
add_subdirectory(harness)
add_subdirectory(methods)
add_subdirectory(render)
add_subdirectory(compare)
add_subdirectory(report)
add_subdirectory(app)

# compare and report read results only: they must never link the physics (sim, harness, learn,
# estimate, methods, render). Checked at configure time over their link closure.
include(AdbCheckDeps)
adb_forbid_deps(adb_report FORBIDDEN adb_harness adb_sim adb_learn adb_estimate adb_methods adb_render)
adb_forbid_deps(adb_compare FORBIDDEN adb_harness adb_sim adb_learn adb_estimate adb_methods adb_render)
