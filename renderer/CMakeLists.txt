# The Embree renderer: synthetic indoor triplets with exact ground truth.
if(NOT TARGET embree)
  message(STATUS "renderer: embree 3 not found, module skipped")
  return()
endif()
find_package(tinyobjloader QUIET)

set(THIRDEYE_RENDERER_SOURCES
  calibration_captures.cc color.cc config.cc flicker.cc ground_truth.cc integrator.cc lighting.cc
  raytracer.cc raw_captures.cc render.cc scene.cc sensor.cc texture.cc validate.cc)
thirdeye_add_library(renderer
  SOURCES ${THIRDEYE_RENDERER_SOURCES}
  DEPS thirdeye_core thirdeye_io embree TBB::tbb)
if(TARGET tinyobjloader::tinyobjloader)
  target_link_libraries(thirdeye_renderer PRIVATE tinyobjloader::tinyobjloader)
  target_compile_definitions(thirdeye_renderer PRIVATE THIRDEYE_HAVE_TINYOBJLOADER=1)
endif()

thirdeye_add_test(renderer_test
  SOURCES flicker_test.cc color_test.cc render_test.cc config_test.cc calibration_captures_test.cc
          lighting_test.cc params_declared_test.cc
  DEPS thirdeye_renderer)
if(TARGET renderer_test)
  target_compile_definitions(renderer_test PRIVATE THIRDEYE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
