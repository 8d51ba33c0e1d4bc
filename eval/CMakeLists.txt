thirdeye_add_library(eval
  SOURCES prediction_error.cc prediction_error_options.cc translated_windows.cc census.cc calibration_spread.cc degradation.cc ground_truth.cc statistics.cc validation.cc maps.cc disagreement.cc
    disagreement_picture.cc json.cc noise.cc
  DEPS thirdeye_core thirdeye_io nlohmann_json::nlohmann_json)
# The prediction error's census words and popcounts use the vector units, as
# the matchers' hot loops do (Eigen's alignment kept at 16 bytes, as in every
# other file); fused multiply-adds stay off so that scores are the same bit
# for bit on every CPU.
if(THIRDEYE_NATIVE)
  set_source_files_properties(prediction_error.cc translated_windows.cc census.cc PROPERTIES
    COMPILE_OPTIONS "-march=native;-ffp-contract=off" COMPILE_DEFINITIONS EIGEN_MAX_ALIGN_BYTES=16)
endif()

thirdeye_add_test(eval_test
  SOURCES prediction_error_test.cc census_test.cc ground_truth_test.cc statistics_test.cc validation_test.cc maps_test.cc
    disagreement_test.cc calibration_spread_test.cc noise_test.cc
  DEPS thirdeye_eval thirdeye_io)
