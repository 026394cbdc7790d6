adb_add_library(sim
  SOURCES arm_model.cc urdf_loader.cc payload.cc dynamics.cc bullet_plant.cc sensors.cc
  DEPS adb::common adb::kdl PkgConfig::ADB_URDFDOM)
# only bullet_plant.cc includes Bullet; the target owns the double-precision choice
target_link_libraries(adb_sim PRIVATE adb::bullet)
