# wayfind::sensors - frame types, source interfaces, image I/O, JY-901 parser.
# Links nothing of ours: every other module may depend on it.
add_library(wayfind_sensors
  src/frames.cc
  src/depth_stats.cc
  src/image_io.cc
  src/safe_io.cc
  src/jy901.cc
  src/visualize.cc
  src/recording.cc
  src/oni_file.cc
  src/tum_writer.cc
  src/jy901_serial.cc
  src/serial_port.cc)
add_library(wayfind::sensors ALIAS wayfind_sensors)
target_include_directories(wayfind_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(JPEG REQUIRED)  # .oni colour frames
target_link_libraries(wayfind_sensors PUBLIC Eigen3::Eigen PRIVATE PkgConfig::PNG JPEG::JPEG)
wayfind_warnings(wayfind_sensors)

# OpenNI2 cameras and .oni recordings: an optional backend (Debian's libopenni2-dev).
# AUTO uses it when found; OFF builds the stand-in that says the backend is missing.
set(WAYFIND_WITH_OPENNI2 AUTO CACHE STRING "OpenNI2 backend: AUTO, ON or OFF")
if(NOT WAYFIND_WITH_OPENNI2 STREQUAL "OFF")
  pkg_check_modules(OPENNI2 IMPORTED_TARGET libopenni2)
  if(WAYFIND_WITH_OPENNI2 STREQUAL "ON" AND NOT OPENNI2_FOUND)
    message(FATAL_ERROR "WAYFIND_WITH_OPENNI2=ON but libopenni2 was not found (apt-get install libopenni2-dev)")
  endif()
endif()
if(OPENNI2_FOUND AND NOT WAYFIND_WITH_OPENNI2 STREQUAL "OFF")
  target_sources(wayfind_sensors PRIVATE src/openni2.cc)
  target_link_libraries(wayfind_sensors PRIVATE PkgConfig::OPENNI2)
  set(WAYFIND_HAVE_OPENNI2 ON CACHE INTERNAL "")
  message(STATUS "wayfind: OpenNI2 backend on")
else()
  target_sources(wayfind_sensors PRIVATE src/openni2_missing.cc)
  set(WAYFIND_HAVE_OPENNI2 OFF CACHE INTERNAL "")
  message(STATUS "wayfind: OpenNI2 backend off")
endif()
