set(ADB_LEARN_SOURCES lwpr_config.cc lwpr.cc spgp_config.cc spgp.cc synthetic.cc learn_command.cc)
# the diagonal-D scan also in AVX2, chosen at run time where the CPU has it (x86-64 only)
set(ADB_LEARN_AVX2 OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(ADB_LEARN_AVX2 ON)
  list(APPEND ADB_LEARN_SOURCES lwpr_scan_avx2.cc)
endif()
adb_add_library(learn
  SOURCES ${ADB_LEARN_SOURCES}
  DEPS adb::common Eigen3::Eigen nlohmann_json::nlohmann_json)
# L-BFGS for the sparse GP's hyperparameters; only spgp.cc includes it
target_link_libraries(adb_learn PRIVATE adb::lbfgspp)
# sqrt and exp need not set errno: lets sqrt inline to one instruction (results are unchanged)
target_compile_options(adb_learn PRIVATE -fno-math-errno)
if(ADB_LEARN_AVX2)
  # AVX2 without FMA: the same roundings as the SSE2 code, lane by lane
  set_source_files_properties(lwpr_scan_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  target_compile_definitions(adb_learn PRIVATE ADB_LEARN_AVX2=1)
endif()
