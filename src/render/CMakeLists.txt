# The offscreen renderer (OSMesa, libpng) and the harness's snapshots drawn with it. Optional:
# without OSMesa or libpng it is left out, and `adaptbench run` says that rendering is unavailable.
if(NOT ADB_OSMESA_FOUND OR NOT ADB_PNG_FOUND)
  message(STATUS "OSMesa or libpng not found: the renderer (snapshots) is not built")
  return()
endif()
adb_add_library(render
  SOURCES image.cc scene.cc renderer.cc cell_snapshots.cc
  DEPS adb::common adb::sim adb::harness PkgConfig::ADB_OSMESA PkgConfig::ADB_PNG)
