# The statistics of a group of values (mean, Student t interval and distribution, median,
# bootstrap), the Mann–Whitney U test, and the regression gate's verdict (gate.h) that compare,
# report and history share; depends only on common (the bootstrap's portable draws, rng.h) and
# nlohmann-json (the configuration comparison of the gate's pairing rule).
adb_add_library(stats SOURCES stats.cc gate.cc DEPS adb::common nlohmann_json::nlohmann_json)
