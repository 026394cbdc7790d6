# The experiment harness: episodes, methods' interface, metrics (the physics half) and the
# sweep (parse, run, results, merge).
adb_add_library(harness
  SOURCES
    # the physics half: method registry, episodes, metrics (add files here)
    method.cc episode_config.cc trajectory.cc load_schedule.cc metrics.cc episode.cc snapshots.cc
    episode_settings.cc episode_step.cc recorders.cc variation.cc
    # continuous estimates: their truth and their scores
    estimate_truth.cc estimate_metrics.cc
    # the sweep: parse + validate, run in parallel, results and merge
    sweep_config.cc sweep_resolvers.cc schedule.cc sweep.cc
  DEPS adb::common adb::results adb::sim adb::learn adb::estimate Threads::Threads)
