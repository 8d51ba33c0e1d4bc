// Human-readable calibration report and residual plot.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calib/calibrate.h"
#include "calib/detect.h"
#include "calib/uncertainty.h"

namespace thirdeye::calib {

struct ReportExtras {
  // Per camera, the image detections (empty for pre-detected points).
  std::vector<std::vector<ImageDetection>> detections;
  std::optional<TransferUncertainty> third_uncertainty;
  std::optional<CrossValidation> cross_validation;
  std::string third_from, third_to;  // names for the two sections above
  std::optional<TripletGeometry> triplet;
};

std::string CalibrationReport(const CalibrationData& data, const CalibrationResult& result,
                              const ReportExtras& extras);

// One column per camera: residual vectors scattered around zero (rings at
// 0.5 and 1 px, outliers in red) above the residuals drawn where they occur
// in the image, magnified. RGB, CV_8UC3.
cv::Mat ResidualPlot(const CalibrationResult& result);

}  // namespace thirdeye::calib
