# wayfind::sensors - frame types, source interfaces, image I/O, JY-901 parser.
# Links nothing of ours: every other module may depend on it.
add_library(wayfind_sensors
  src/frames.cc
  src/image_io.cc
  src/jy901.cc
  src/visualize.cc
  src/recording.cc)
add_library(wayfind::sensors ALIAS wayfind_sensors)
target_include_directories(wayfind_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wayfind_sensors PUBLIC Eigen3::Eigen PRIVATE PkgConfig::PNG)
wayfind_warnings(wayfind_sensors)
