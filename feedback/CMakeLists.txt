# wayfind::feedback - guidance for a pedestrian or a wheelchair from the stack's report.
# Links stack and sensors only, never sim/ or scenes/.
add_library(wayfind_feedback
  src/sound_map.cc
  src/guide.cc
  src/wheelchair.cc
  src/sinks.cc
  src/audio_out.cc)
add_library(wayfind::feedback ALIAS wayfind_feedback)
target_include_directories(wayfind_feedback PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wayfind_feedback PUBLIC wayfind::stack wayfind::sensors)
# Sound on the machine's output (audio_out.cc); not in any public header.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
target_link_libraries(wayfind_feedback PRIVATE PkgConfig::ALSA Threads::Threads)
wayfind_warnings(wayfind_feedback)
