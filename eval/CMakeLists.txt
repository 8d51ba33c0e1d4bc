thirdeye_add_library(eval
  SOURCES prediction_error.cc calibration_spread.cc degradation.cc ground_truth.cc statistics.cc validation.cc maps.cc disagreement.cc
    disagreement_picture.cc json.cc
  DEPS thirdeye_core thirdeye_io nlohmann_json::nlohmann_json
  PRIVATE_DEPS thirdeye_native)
# The vector units speed up the census words and the popcounts; fused
# multiply-adds stay off so that scores are the same bit for bit on every CPU.
target_compile_options(thirdeye_eval PRIVATE -ffp-contract=off)

thirdeye_add_test(eval_test
  SOURCES prediction_error_test.cc ground_truth_test.cc statistics_test.cc validation_test.cc maps_test.cc
    disagreement_test.cc calibration_spread_test.cc
  DEPS thirdeye_eval thirdeye_io)
