adb_add_test(sim_test
  SOURCES urdf_loader_test.cc payload_test.cc dynamics_test.cc bullet_plant_test.cc sensors_test.cc
  DEPS adb::sim)
