adb_add_library(learn
  SOURCES lwpr_config.cc lwpr.cc synthetic.cc
  DEPS adb::common Eigen3::Eigen nlohmann_json::nlohmann_json)
