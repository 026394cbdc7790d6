adb_add_library(methods
  SOURCES builtin.cc pd_method.cc oracle_method.cc lwpr_method.cc multi_model_method.cc
          load_estimation_method.cc reference_models.cc
          augmented_method.cc pidm_method.cc
  DEPS adb::harness adb::learn adb::sim adb::estimate)
