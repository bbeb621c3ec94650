cmake_minimum_required(VERSION 3.25)
project(wayfind VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(WAYFIND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WAYFIND_BUILD_TESTS "Build the tests" ON)
option(WAYFIND_BUILD_BENCHMARKS "Build the benchmarks" ON)
# libFuzzer harnesses of the input readers (fuzz/), with clang: only the modules they need are
# built, instrumented, under AddressSanitizer and UndefinedBehaviorSanitizer.
option(WAYFIND_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(WAYFIND_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WAYFIND_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(WAYFIND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on our code only: applied per target by this function.
function(wayfind_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(WAYFIND_SCENE_DIR_BUILD ${PROJECT_BINARY_DIR}/share/wayfind/scenes)

# Dependency direction: sensors -> (nothing of ours); scenes -> sensors;
# sim -> sensors, scenes; stack -> sensors; feedback -> stack, sensors; apps -> all.
add_subdirectory(sensors)
add_subdirectory(scenes)
add_subdirectory(sim)
if(WAYFIND_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(stack)
add_subdirectory(feedback)
add_subdirectory(apps)

if(WAYFIND_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(WAYFIND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
