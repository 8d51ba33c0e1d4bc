# libFuzzer targets for the readers of user-supplied files (see fuzz/run.sh).
# Built only with -DTHIRDEYE_BUILD_FUZZ=ON and clang; the libraries they link
# are instrumented by the flags in cmake/ThirdeyeHelpers.cmake.
if(NOT TARGET thirdeye_io)
  message(FATAL_ERROR "fuzz targets need the core and io modules (THIRDEYE_MODULES)")
endif()

# thirdeye_add_fuzzer(NAME SOURCES ... DEPS ...): executable NAME built with libFuzzer's main.
function(thirdeye_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} thirdeye_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY THIRDEYE_FUZZERS ${name})
endfunction()

thirdeye_add_fuzzer(fuzz_config SOURCES config_fuzzer.cc DEPS thirdeye_io)
thirdeye_add_fuzzer(fuzz_rig SOURCES rig_fuzzer.cc DEPS thirdeye_io)
thirdeye_add_fuzzer(fuzz_pfm SOURCES pfm_fuzzer.cc DEPS thirdeye_io)
thirdeye_add_fuzzer(fuzz_triplet SOURCES triplet_fuzzer.cc DEPS thirdeye_io)
thirdeye_add_fuzzer(fuzz_image SOURCES image_fuzzer.cc DEPS thirdeye_io)

# The pre-detected-points readers live in the calib module, whose library
# needs Ceres; the readers themselves need only OpenCV, so their sources are
# compiled in directly (keeps the fuzz build to core + io).
set(CALIB_DIR ${CMAKE_SOURCE_DIR}/calib)
thirdeye_add_fuzzer(fuzz_points
  SOURCES points_fuzzer.cc ${CALIB_DIR}/board.cc ${CALIB_DIR}/detect.cc ${CALIB_DIR}/observations.cc
          ${CALIB_DIR}/sources.cc
  DEPS thirdeye_io ${OpenCV_LIBS})

# Render configs need the renderer module (fuzz/run.sh builds it; Embree
# itself stays uninstrumented, and the fuzzer never traces a ray).
if(TARGET thirdeye_renderer)
  thirdeye_add_fuzzer(fuzz_render_config SOURCES render_config_fuzzer.cc DEPS thirdeye_renderer)
endif()

get_property(fuzzers GLOBAL PROPERTY THIRDEYE_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
