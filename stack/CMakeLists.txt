# wayfind::stack - perception. Sees only sensors/ types: links wayfind::sensors and nothing
# of sim/ or scenes/ (tests/check_includes.cmake enforces it on the sources too).
add_library(wayfind_stack
  src/preprocess.cc
  src/planes.cc
  src/planes_normals.cc
  src/stack.cc
  src/params.cc
  src/color_floor.cc)
add_library(wayfind::stack ALIAS wayfind_stack)
target_include_directories(wayfind_stack PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# OpenCV stays private: no public header includes it.
target_link_libraries(wayfind_stack PUBLIC wayfind::sensors Eigen3::Eigen
                                    PRIVATE yaml-cpp opencv_core opencv_imgproc)
set_source_files_properties(src/planes.cc src/planes_normals.cc src/stack.cc PROPERTIES COMPILE_OPTIONS "-O3")
wayfind_warnings(wayfind_stack)
