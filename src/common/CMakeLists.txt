adb_add_library(common
  SOURCES args.cc check.cc config_error.cc json_io.cc json_fields.cc rng.cc terminal.cc
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
