find_package(benchmark REQUIRED)
add_executable(sim_benchmark sim_benchmark.cc)
target_link_libraries(sim_benchmark PRIVATE wayfind::sim wayfind::scenes benchmark::benchmark)
add_dependencies(sim_benchmark wayfind_scene_data)
wayfind_warnings(sim_benchmark)

# wayfind-bench: the stack against a PCL baseline. PCL stays in this one file.
find_package(PCL 1.10 QUIET COMPONENTS common features filters search segmentation sample_consensus)
if(PCL_FOUND)
  add_executable(wayfind-bench stack_bench.cc)
  target_include_directories(wayfind-bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(wayfind-bench PRIVATE wayfind::stack wayfind::sim wayfind::scenes
                        ${PCL_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json)
  add_dependencies(wayfind-bench wayfind_scene_data)
  wayfind_warnings(wayfind-bench)
else()
  message(WARNING "PCL not found: wayfind-bench (the PCL baseline) is not built")
endif()

# png-bench: PNG encodings timed and sized on a dataset's own images.
find_package(PNG REQUIRED)
add_executable(png-bench png_bench.cc)
target_link_libraries(png-bench PRIVATE PNG::PNG)
wayfind_warnings(png-bench)
