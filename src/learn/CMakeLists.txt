adb_add_library(learn
  SOURCES lwpr_config.cc lwpr.cc synthetic.cc learn_command.cc
  DEPS adb::common Eigen3::Eigen nlohmann_json::nlohmann_json)
# sqrt and exp need not set errno: lets sqrt inline to one instruction (results are unchanged)
target_compile_options(adb_learn PRIVATE -fno-math-errno)
