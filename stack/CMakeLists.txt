# wayfind::stack - perception. Sees only sensors/ types: links wayfind::sensors and nothing
# of sim/ or scenes/ (tests/check_includes.cmake enforces it on the sources too).
# One file per stage (src/stages.h lists them in the order Stack::Process runs them).
set(WAYFIND_STACK_STAGES
  src/preprocess.cc
  src/level.cc
  src/planes.cc
  src/planes_ransac.cc
  src/planes_normals.cc
  src/classify.cc
  src/stairs.cc
  src/ramps.cc
  src/levels.cc
  src/labels.cc
  src/obstacles.cc
  src/dropoffs.cc
  src/terrain.cc
  src/free_directions.cc
  src/smoothness.cc
  src/color_floor.cc)
add_library(wayfind_stack ${WAYFIND_STACK_STAGES} src/stack.cc src/params.cc)
add_library(wayfind::stack ALIAS wayfind_stack)
target_include_directories(wayfind_stack PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# OpenCV stays private: no public header includes it.
target_link_libraries(wayfind_stack PUBLIC wayfind::sensors Eigen3::Eigen
                                    PRIVATE yaml-cpp opencv_core opencv_imgproc)
set(WAYFIND_STACK_HOT ${WAYFIND_STACK_STAGES})
list(REMOVE_ITEM WAYFIND_STACK_HOT src/preprocess.cc src/color_floor.cc)
set_source_files_properties(${WAYFIND_STACK_HOT} src/stack.cc PROPERTIES COMPILE_OPTIONS "-O3")
wayfind_warnings(wayfind_stack)
