# The wayfind program: wires sources, stack and feedback together.
add_executable(wayfind main.cc cmd_scenes.cc cmd_render.cc cmd_dataset.cc cmd_eval.cc cmd_detect.cc)
target_link_libraries(wayfind PRIVATE wayfind::scenes wayfind::sim wayfind::stack
                                      wayfind::feedback wayfind::sensors CLI11::CLI11
                                      nlohmann_json::nlohmann_json)
target_compile_definitions(wayfind PRIVATE WAYFIND_VERSION="${PROJECT_VERSION}")
add_dependencies(wayfind wayfind_scene_data)
wayfind_warnings(wayfind)
