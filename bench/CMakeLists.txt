
adb_add_bench(learn_bench SOURCES learn_bench.cc DEPS adb::learn adb::sim)
adb_add_bench(spgp_bench SOURCES spgp_bench.cc DEPS adb::learn)
adb_add_bench(sim_bench SOURCES sim_bench.cc DEPS adb::sim)
if(TARGET adb_render)
  adb_add_bench(render_bench SOURCES render_bench.cc DEPS adb::render)
endif()
adb_add_bench(estimate_bench SOURCES estimate_bench.cc DEPS adb::methods adb::harness adb::estimate)
