# Nonparametric statistics for comparing result sets (Mann–Whitney U).
adb_add_library(stats SOURCES stats.cc)
