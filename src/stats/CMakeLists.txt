# The statistics of a group of values (mean, Student t interval and distribution, median,
# bootstrap), the Mann–Whitney U test, the regression gate's verdict (gate.h) that compare,
# report and history share, and the aggregates over tasks (aggregate.h: interquartile mean,
# probability of improvement, stratified bootstrap); depends on common only (its seeded, portable Rng;
# nlohmann-json for the configuration comparison of the gate's pairing rule).
adb_add_library(stats SOURCES stats.cc gate.cc aggregate.cc
  DEPS adb::common nlohmann_json::nlohmann_json)
