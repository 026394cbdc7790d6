# Discrete context estimation: HMM filtering, smoothing and Viterbi in log space, label matching.
adb_add_library(estimate
  SOURCES hmm.cc labels.cc
  DEPS adb::common Eigen3::Eigen)
