# Third-party dependencies, all from Debian packages (ci/setup.sh installs them).
# Every target here is consumed as SYSTEM so that our warning flags stay on our code.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(Threads REQUIRED)
# the result store (src/results/store.h) and the series files' coding (series_file.h)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)

# Bullet in double precision: one target owns the choice. pkg-config's bullet-float64 adds
# -DBT_USE_DOUBLE_PRECISION and links the -float64 libraries; mixing the define with the float
# libraries links fine and corrupts memory, so nothing else in the tree may name Bullet directly.
pkg_check_modules(ADB_BULLET REQUIRED IMPORTED_TARGET bullet-float64>=3.24)
add_library(adb_bullet INTERFACE)
target_link_libraries(adb_bullet INTERFACE PkgConfig::ADB_BULLET)
add_library(adb::bullet ALIAS adb_bullet)

pkg_check_modules(ADB_URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)
pkg_check_modules(ADB_OSMESA IMPORTED_TARGET osmesa)
pkg_check_modules(ADB_PNG IMPORTED_TARGET libpng)

# orocos-kdl exports a plain library name; wrap it in a target with its include dirs.
add_library(adb_kdl INTERFACE)
target_include_directories(adb_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(adb_kdl INTERFACE ${orocos_kdl_LIBRARIES} Eigen3::Eigen)
add_library(adb::kdl ALIAS adb_kdl)

# header-only: L-BFGS (the sparse GP's hyperparameters) and k-d trees (PIDM's alignment)
find_path(ADB_LBFGSPP_INCLUDE_DIR LBFGS.h REQUIRED)
add_library(adb_lbfgspp INTERFACE)
target_include_directories(adb_lbfgspp SYSTEM INTERFACE ${ADB_LBFGSPP_INCLUDE_DIR})
target_link_libraries(adb_lbfgspp INTERFACE Eigen3::Eigen)
add_library(adb::lbfgspp ALIAS adb_lbfgspp)
find_package(nanoflann 1.4 REQUIRED)

if(ADB_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
endif()
if(ADB_BUILD_BENCH)
  find_package(benchmark 1.7 REQUIRED)
endif()

# the system's headers never warn at us
foreach(tgt Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::ADB_BULLET PkgConfig::ADB_URDFDOM)
  get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    set_target_properties(${tgt} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_inc}")
  endif()
endforeach()
