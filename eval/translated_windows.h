// The prediction error with translated windows (`window_warp: translated`,
// inverse census), internal to the eval module: each counted pixel is judged
// by the third view's window around the point its own disparity (within the
// search) predicts, looked up in the frame's phase table.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/rig.h"
#include "eval/census.h"
#include "eval/prediction_error.h"

namespace thirdeye::eval {

// Scores `disparity` on the frame's channels (`ref`, `thr`), the reference's
// census words and, when the frame has one, its phase table (`phases`, or
// null: the windows are sampled). `counted`: the frame's counted pixels.
// `zbuffer` (or null): the map's own z-buffer in the third view, whose hidden
// pixels leave the count (pixels: visible_third).
PredictionErrorResult ScoreTranslatedWindows(
    const std::vector<cv::Mat>& ref, const std::vector<cv::Mat>& thr, const CensusWords& ref_words,
    const PhaseCensus* phases, const core::TripletGeometry& g, const PredictionErrorOptions& o,
    const cv::Mat& counted, const cv::Mat& disparity, const cv::Mat* zbuffer);

}  // namespace thirdeye::eval
