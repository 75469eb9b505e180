cmake_minimum_required(VERSION 3.25)
project(stride LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRIDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STRIDE_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
# libFuzzer targets in tests/fuzz/ (clang only): every library is built with coverage
# instrumentation and ASan + UBSan, each fuzz target links libFuzzer's main
option(STRIDE_FUZZ "Build the libFuzzer targets in tests/fuzz/ (clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-copy)
if(STRIDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(STRIDE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STRIDE_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# every dependency is a Debian package (see README.md); nothing is downloaded
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian's mujocoConfig.cmake names include folders of packages it does not depend on
# (libqhull_r): use the library and header directly
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
add_library(mujoco::mujoco SHARED IMPORTED)
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_LOCATION "${MUJOCO_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${MUJOCO_INCLUDE_DIR}")
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d photo)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
if(STRIDE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

include(cmake/stride_helpers.cmake)

# all executables side by side, so `stride` finds stride-sim and stride-controller
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# where runtime files live; executables find models/ and config/ through this
set(STRIDE_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# layers, bottom up (each uses only those above it in this list):
#   controller/  the deployed controller (its own layers: see controller/CMakeLists.txt)
#   terrain_scenes/, scenarios/parser/  the testbench's scene generator and scenario reader
#   sim/         stride-sim
#   tools/       the stride CLI (run, batch, sweep, cmd)
add_subdirectory(controller)
add_subdirectory(terrain_scenes)
add_subdirectory(scenarios/parser)
add_subdirectory(sim)
add_subdirectory(tools)

# what goes onto the robot: the controller, its model and its configuration
install(TARGETS stride-controller RUNTIME DESTINATION bin)
install(DIRECTORY models/ DESTINATION share/stride/models)
install(DIRECTORY config/ DESTINATION share/stride/config)

enable_testing()
add_subdirectory(tests)
if(STRIDE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
include(cmake/stride_layers.cmake)
stride_write_link_graph(${CMAKE_BINARY_DIR}/link_graph.txt)
