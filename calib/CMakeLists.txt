thirdeye_add_library(calib
  SOURCES board.cc bootstrap.cc calibrate.cc compare.cc detect.cc model_selection.cc
          observations.cc rectify.cc report.cc sources.cc third_covariance.cc uncertainty.cc
  DEPS thirdeye_core thirdeye_io Ceres::ceres ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

thirdeye_add_test(calib_test
  SOURCES calibrate_test.cc checks_test.cc detect_test.cc real_data_test.cc third_covariance_test.cc
  DEPS thirdeye_calib)

# Calibration of the renderer's captures (the renderer module is added after
# this one and needs Embree, as in renderer/CMakeLists.txt).
if("renderer" IN_LIST THIRDEYE_MODULES AND TARGET embree)
  thirdeye_add_test(calib_render_test
    SOURCES rendered_captures_test.cc
    DEPS thirdeye_calib thirdeye_renderer)
  if(TARGET calib_render_test)
    target_compile_definitions(calib_render_test PRIVATE THIRDEYE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
endif()
