# The statistics of a group of values (mean, Student t interval, median, bootstrap) and the
# Mann–Whitney U test; depends on nothing else of adaptbench.
adb_add_library(stats SOURCES stats.cc)
