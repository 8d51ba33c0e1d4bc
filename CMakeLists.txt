cmake_minimum_required(VERSION 3.20)
project(thirdeye VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(THIRDEYE_WERROR "Treat warnings as errors" OFF)
option(THIRDEYE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(THIRDEYE_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(THIRDEYE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(THIRDEYE_BUILD_BENCH "Build the benchmark programs" ON)
option(THIRDEYE_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see fuzz/run.sh)" OFF)

include(cmake/ThirdeyeHelpers.cmake)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d stereo ximgproc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenImageIO REQUIRED)
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 QUIET)
find_package(nlohmann_json 3 REQUIRED)
find_package(Ceres QUIET)
find_package(embree 3 QUIET)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MAXFLOW QUIET IMPORTED_TARGET maxflow)

if(THIRDEYE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# The data root for tests that use ../shared/data; tests skip when it is absent.
set(THIRDEYE_DATA_DEFAULT "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real data root used by tests")

# Modules in dependency order; each is one library target thirdeye_<module>.
# THIRDEYE_MODULES can name a subset (e.g. "core;io;matchers") to build only those.
set(THIRDEYE_MODULES "core;io;matchers;eval;calib;renderer;experiments" CACHE STRING "Modules to build")
foreach(module ${THIRDEYE_MODULES})
  if(EXISTS "${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()

# The app needs every module it has subcommands for; see app/CMakeLists.txt.
add_subdirectory(app)
if(THIRDEYE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(THIRDEYE_BUILD_TESTS AND EXISTS "${CMAKE_SOURCE_DIR}/tests/CMakeLists.txt")
  add_subdirectory(tests)
endif()
if(THIRDEYE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
