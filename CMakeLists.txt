cmake_minimum_required(VERSION 3.18)

# The version is written once, in pyproject.toml; a plain CMake build reads it from there.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(BEZGA_VERSION ${SKBUILD_PROJECT_VERSION})
else()
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _pyproject)
  string(REGEX MATCH "version = \"([0-9.]+)\"" _ "${_pyproject}")
  set(BEZGA_VERSION ${CMAKE_MATCH_1})
endif()
project(bezga VERSION ${BEZGA_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(_python_default OFF)
if(DEFINED SKBUILD)
  set(_python_default ON)
endif()
option(BEZGA_BUILD_PYTHON "Build the pybind11 module bezga._core" ${_python_default})
option(BEZGA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BEZGA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BEZGA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# How the batch kernels pick their instruction set:
#   dispatch - compile SSE2, AVX2+FMA and AVX-512 variants, pick one at run time (default; portable wheels)
#   native   - one variant for the build machine (-march=native)
#   scalar   - no explicit SIMD variants
set(BEZGA_SIMD "dispatch" CACHE STRING "SIMD strategy: dispatch, native or scalar")
set_property(CACHE BEZGA_SIMD PROPERTY STRINGS dispatch native scalar)

# A wheel's build (pyproject.toml) sets BEZGA_BUILD_TESTS and BEZGA_BUILD_BENCH OFF; scripts/test.sh
# turns them on in the same build folder, so the core is compiled once for the extension and the suite.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
# Mesh files (cpp/src/core/mesh_file.cpp): Debian's assimp.
find_package(assimp REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(xsimd REQUIRED)
# URDF import (cpp/src/kinematics/urdf_file.cpp, urdf.cpp): Debian's kdl_parser and urdfdom. kdl_parser's own CMake config
# pulls in ROS's pluginlib and ament, so the libraries and headers are found directly.
find_package(orocos_kdl REQUIRED)
find_library(BEZGA_KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_library(BEZGA_URDFDOM_MODEL_LIBRARY urdfdom_model REQUIRED)
find_library(BEZGA_TINYXML2_LIBRARY tinyxml2 REQUIRED)
find_library(BEZGA_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
# rosconsole: kdl_parser logs through it; urdf_file.cpp routes its lines away from stderr.
find_library(BEZGA_ROSCONSOLE_LIBRARY rosconsole REQUIRED)
find_library(BEZGA_ROSCONSOLE_BACKEND_LIBRARY rosconsole_backend_interface REQUIRED)
find_path(BEZGA_ROSCONSOLE_INCLUDE_DIR ros/console_backend.h REQUIRED)
find_path(BEZGA_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_path(BEZGA_URDFDOM_INCLUDE_DIR urdf_parser/urdf_parser.h REQUIRED)

if(BEZGA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(cpp)

if(BEZGA_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()

if(BEZGA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(BEZGA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
