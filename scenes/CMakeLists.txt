# wayfind::scenes - scene files, procedural geometry, mesh import/export, ground truth.
# Links sensors (file helpers) only; never linked by stack/ or feedback/.
add_library(wayfind_scenes
  src/scene.cc
  src/movers.cc
  src/geometry.cc
  src/loader.cc
  src/yaml_fields.cc
  src/mesh_io.cc
  src/truth_io.cc
  src/families.cc)
add_library(wayfind::scenes ALIAS wayfind_scenes)
target_include_directories(wayfind_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wayfind_scenes
  PUBLIC Eigen3::Eigen wayfind::sensors
  PRIVATE yaml-cpp PkgConfig::ASSIMP nlohmann_json::nlohmann_json)
target_compile_definitions(wayfind_scenes PRIVATE
  WAYFIND_SOURCE_SCENE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
wayfind_warnings(wayfind_scenes)

# Bundled scenes are copied next to the build's executables (share/wayfind/scenes).
file(GLOB_RECURSE WAYFIND_SCENE_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/data/*)
set(_stamp ${PROJECT_BINARY_DIR}/share/wayfind/scenes.stamp)
add_custom_command(OUTPUT ${_stamp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${WAYFIND_SCENE_DIR_BUILD}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/data ${WAYFIND_SCENE_DIR_BUILD}
  COMMAND ${CMAKE_COMMAND} -E touch ${_stamp}
  DEPENDS ${WAYFIND_SCENE_FILES}
  COMMENT "Copying bundled scenes")
add_custom_target(wayfind_scene_data ALL DEPENDS ${_stamp})
