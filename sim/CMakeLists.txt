# wayfind::sim - OSMesa renderer, sensor noise models, IMU model, JY-901 encoder.
# Implements the sensors/ interfaces; links sensors and scenes.
add_library(wayfind_sim
  src/renderer.cc
  src/noise.cc
  src/smooth_field.cc
  src/imu.cc
  src/camera.cc
  src/world.cc
  src/scenario.cc
  src/dataset.cc)
add_library(wayfind::sim ALIAS wayfind_sim)
target_include_directories(wayfind_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wayfind_sim
  PUBLIC wayfind::sensors wayfind::scenes
  PRIVATE PkgConfig::OSMESA PkgConfig::BULLET yaml-cpp nlohmann_json::nlohmann_json)
wayfind_warnings(wayfind_sim)
# The per-row noise arithmetic and the renderer's read-back conversions are written to be
# vectorised.
set_source_files_properties(src/noise.cc src/smooth_field.cc src/renderer.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# A dataset's fingerprint names the program version that wrote it.
set_source_files_properties(src/dataset.cc PROPERTIES COMPILE_DEFINITIONS WAYFIND_VERSION="${PROJECT_VERSION}")
