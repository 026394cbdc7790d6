adb_add_library(common
  SOURCES args.cc check.cc config_error.cc json_io.cc json_fields.cc rng.cc terminal.cc
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
# the draws round after every operation, as the reference computation does (no fused
# multiply-add where the target has one)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(rng.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
