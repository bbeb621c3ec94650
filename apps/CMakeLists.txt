# The wayfind program: wires sources, stack and feedback together.
# wayfind_session: attitude pairing, the stack, the guide or the advisor, command news; the one
# loop body of run, live, replay and eval (no simulator).
add_library(wayfind_session session.cc)
target_include_directories(wayfind_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wayfind_session PUBLIC wayfind::stack wayfind::feedback wayfind::sensors)
wayfind_warnings(wayfind_session)

# wayfind_loop: the closed loop (simulator, stack, feedback), its guidance and wheelchair
# scores against the scene's truth (shared with the scenario tests), and run's HTML report.
add_library(wayfind_loop loop.cc guidance.cc report.cc)
target_include_directories(wayfind_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wayfind_loop PUBLIC wayfind_session wayfind::sim wayfind::stack wayfind::feedback
                                           wayfind::scenes nlohmann_json::nlohmann_json)
wayfind_warnings(wayfind_loop)

# wayfind_live: live sessions from real sensors (no simulator).
add_library(wayfind_live live.cc)
target_include_directories(wayfind_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wayfind_live PUBLIC wayfind_session wayfind::stack wayfind::feedback wayfind::sensors)
wayfind_warnings(wayfind_live)

# wayfind_eval: the measures of `wayfind eval` against a dataset's truth.
add_library(wayfind_eval eval.cc)
target_include_directories(wayfind_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wayfind_eval PUBLIC wayfind::stack wayfind::scenes wayfind::sensors
                                          nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
wayfind_warnings(wayfind_eval)

add_executable(wayfind main.cc cmd_scenes.cc cmd_render.cc cmd_dataset.cc cmd_eval.cc cmd_detect.cc cmd_run.cc cmd_replay.cc cmd_live.cc cmd_noise_stats.cc cmd_sweep.cc options.cc)
target_link_libraries(wayfind PRIVATE wayfind_session wayfind_eval wayfind_loop wayfind_live wayfind::scenes wayfind::sim wayfind::stack
                                      wayfind::feedback wayfind::sensors CLI11::CLI11
                                      nlohmann_json::nlohmann_json)
target_compile_definitions(wayfind PRIVATE WAYFIND_VERSION="${PROJECT_VERSION}")
add_dependencies(wayfind wayfind_scene_data)
wayfind_warnings(wayfind)
