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

# Modules in dependency order; each is one library target thirdeye_<module>.
# THIRDEYE_MODULES can name a subset (e.g. "core;io;matchers") to build only those.
set(THIRDEYE_MODULES "core;io;matchers;eval;calib;renderer;experiments" CACHE STRING "Modules to build")

# Every dependency is required, except Embree (without it the renderer module
# is left out) and tinyobjloader (OBJ meshes in scenes; renderer/CMakeLists.txt).
# A missing one stops the configuration naming the Debian package to install.
thirdeye_require_package(OpenCV "libopencv-dev libopencv-contrib-dev" "every module"
  4 COMPONENTS core imgproc imgcodecs calib3d features2d stereo ximgproc)
thirdeye_require_package(Eigen3 libeigen3-dev "core" 3.3 NO_MODULE)
thirdeye_require_package(OpenImageIO libopenimageio-dev "io (EXR, TIFF and JPEG images)")
thirdeye_require_package(PNG libpng-dev "io")
thirdeye_require_package(yaml-cpp libyaml-cpp-dev "io (configs)")
thirdeye_require_package(spdlog libspdlog-dev "core (logging)")
thirdeye_require_package(fmt libfmt-dev "core (logging)")
thirdeye_require_package(TBB libtbb-dev "core (parallel loops)")
thirdeye_require_package(nlohmann_json nlohmann-json3-dev "eval and experiments (records)" 3)
thirdeye_require_package(CLI11 libcli11-dev "the thirdeye command (app/)")
if("matchers" IN_LIST THIRDEYE_MODULES)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(MAXFLOW QUIET IMPORTED_TARGET maxflow)
  endif()
  if(NOT MAXFLOW_FOUND)
    message(FATAL_ERROR "maxflow not found (pkg-config maxflow); the gc matcher (matchers/) "
                        "needs it: install libmaxflow-dev and pkg-config")
  endif()
endif()
if("calib" IN_LIST THIRDEYE_MODULES)
  thirdeye_require_package(Ceres libceres-dev "the calibration module (calib/)")
endif()
find_package(embree 3 QUIET)

if(THIRDEYE_BUILD_TESTS)
  enable_testing()
  thirdeye_require_package(GTest "libgtest-dev libgmock-dev" "the tests (THIRDEYE_BUILD_TESTS=OFF skips them)")
  include(GoogleTest)
endif()

# The data root for tests that use ../shared/data; tests skip when it is absent.
set(THIRDEYE_DATA_DEFAULT "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real data root used by tests")

foreach(module ${THIRDEYE_MODULES})
  if(EXISTS "${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()

# The app needs every module it has subcommands for; see app/CMakeLists.txt.
add_subdirectory(app)
if(THIRDEYE_BUILD_BENCH)
  thirdeye_require_package(benchmark libbenchmark-dev "the bench programs (THIRDEYE_BUILD_BENCH=OFF skips them)")
  add_subdirectory(bench)
endif()
if(THIRDEYE_BUILD_TESTS AND EXISTS "${CMAKE_SOURCE_DIR}/tests/CMakeLists.txt")
  add_subdirectory(tests)
endif()
if(THIRDEYE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
