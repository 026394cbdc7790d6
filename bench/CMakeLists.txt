
adb_add_bench(learn_bench SOURCES learn_bench.cc DEPS adb::learn)
