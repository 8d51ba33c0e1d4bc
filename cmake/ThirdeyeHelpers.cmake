# Shared compile settings and small helpers for thirdeye's targets.

add_library(thirdeye_warnings INTERFACE)
target_compile_options(thirdeye_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(THIRDEYE_WERROR)
  target_compile_options(thirdeye_warnings INTERFACE -Werror)
endif()
# thirdeye is built where it runs (a research tool, not a redistributed
# binary), so the hot loops of the matchers may use the machine's vector
# units. Only targets that link thirdeye_native get it, and Eigen keeps the
# 16-byte alignment of the Debian-built Ceres and OpenCV: mixing Eigen
# alignments across libraries corrupts the heap (seen in ceres::Covariance).
add_library(thirdeye_native INTERFACE)
if(THIRDEYE_NATIVE)
  target_compile_options(thirdeye_native INTERFACE -march=native)
  target_compile_definitions(thirdeye_native INTERFACE EIGEN_MAX_ALIGN_BYTES=16)
endif()
if(THIRDEYE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen 3.4 stops trusting malloc's 16-byte alignment when __SANITIZE_ADDRESS__
  # is defined and switches to its handmade allocator (offset stored before the
  # block). The uninstrumented Debian libceres keeps plain malloc/free, so an
  # Eigen matrix allocated on one side and freed on the other is a bad free
  # (e.g. GradientChecker::ProbeResults, Covariance). ASan's malloc is 16-byte
  # aligned on x86-64, so keep Eigen's normal allocator, as libceres has it.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# Fuzzing: every library gets libFuzzer's coverage instrumentation and the
# sanitizers, so a fuzz target sees memory errors and undefined behaviour as
# crashes; the fuzz executables add -fsanitize=fuzzer (fuzz/CMakeLists.txt).
if(THIRDEYE_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "THIRDEYE_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# thirdeye_require_package(PACKAGE DEBIAN_PACKAGE PURPOSE [find_package args]):
# find_package that stops the configuration naming the package to install.
macro(thirdeye_require_package package debian_package purpose)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "${package} not found; ${purpose} needs it: install ${debian_package} "
                        "(or point ${package}_DIR at its CMake package)")
  endif()
endmacro()

# thirdeye_add_library(NAME SOURCES ... DEPS ...): library thirdeye_NAME with the project root as include root.
function(thirdeye_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(thirdeye_${name} STATIC ${ARG_SOURCES})
  target_include_directories(thirdeye_${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(thirdeye_${name} PUBLIC ${ARG_DEPS} PRIVATE thirdeye_warnings ${ARG_PRIVATE_DEPS})
endfunction()

# thirdeye_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
function(thirdeye_add_test name)
  if(NOT THIRDEYE_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} thirdeye_testing GTest::gtest GTest::gmock thirdeye_warnings)
  # The configured data root is only a default: a THIRDEYE_DATA set when the
  # tests run wins (core/testing.cc reads THIRDEYE_DATA_DEFAULT when it is unset).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THIRDEYE_DATA_DEFAULT=${THIRDEYE_DATA_DEFAULT}")
  # Where CLI tests find the built command (an environment list would be split by ctest).
  target_compile_definitions(${name} PRIVATE THIRDEYE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
endfunction()
