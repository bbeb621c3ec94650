# libFuzzer harnesses of every reader of outside input (WAYFIND_FUZZ=ON, clang). Each takes a
# corpus folder (corpus/NAME/, seeds from the repository's own files) and runs as libFuzzer
# does: `build-fuzz/fuzz/fuzz_scene -max_total_time=60 fuzz/corpus/scene`. ci/fuzz runs them all.
foreach(name scene scenario png camera_yaml tum jy901 oni)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  wayfind_warnings(fuzz_${name})
endforeach()
target_link_libraries(fuzz_scene PRIVATE wayfind::scenes)
target_link_libraries(fuzz_scenario PRIVATE wayfind::sim)
target_link_libraries(fuzz_png PRIVATE wayfind::sensors)
target_link_libraries(fuzz_camera_yaml PRIVATE wayfind::sensors)
target_link_libraries(fuzz_tum PRIVATE wayfind::sensors)
target_link_libraries(fuzz_jy901 PRIVATE wayfind::sensors)
target_link_libraries(fuzz_oni PRIVATE wayfind::sensors)
