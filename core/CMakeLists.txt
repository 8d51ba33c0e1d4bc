thirdeye_add_library(core
  SOURCES camera.cc disparity_ops.cc error.cc image.cc log.cc parallel.cc params.cc progress.cc rig.cc rigid3.cc
  DEPS ${OpenCV_LIBS} Eigen3::Eigen spdlog::spdlog fmt::fmt TBB::tbb)

# Test support shared by every suite: gtest main, data-root lookup, skips.
if(THIRDEYE_BUILD_TESTS)
  add_library(thirdeye_testing STATIC testing.cc)
  target_include_directories(thirdeye_testing PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(thirdeye_testing PUBLIC thirdeye_core GTest::gtest GTest::gtest_main PRIVATE thirdeye_warnings)
endif()

thirdeye_add_test(core_test
  SOURCES camera_test.cc disparity_ops_test.cc rig_test.cc image_test.cc params_test.cc
  DEPS thirdeye_core)
