// What the calibration's uncertainty means for the prediction error: how
// precisely a point at the working distance, seen by one camera, is placed
// in another (the third) camera; and cross-validation of two calibrations
// from disjoint halves of the frames against that prediction.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "calib/calibrate.h"

namespace thirdeye::calib {

// The pixel of camera `to` where the point at depth `depth_m` (along the
// optical axis) behind `pixel` of camera `from` appears; nullopt when it is
// behind `to` or outside its image.
std::optional<Eigen::Vector2d> TransferPixel(const CameraResult& from, const CameraResult& to,
                                             const Eigen::Vector2d& pixel, double depth_m);

// sqrt(trace) of the 2x2 covariance of that transfer, from the joint
// covariance of both cameras' parameters (linear propagation); NaN when the
// point does not land in `to`. Needs res.covariance_ok.
double TransferSigmaPx(const CalibrationResult& res, int from, int to, const Eigen::Vector2d& pixel,
                       double depth_m);

struct TransferUncertainty {
  double depth_m = 0;
  int grid_points = 0;             // pixels of `from` whose point lands in `to`
  double mean_px = 0, max_px = 0;  // sqrt(trace of the 2x2 covariance) over the grid
};

// TransferSigmaPx over a grid x grid raster of `from`'s image.
TransferUncertainty EstimateTransferUncertainty(const CalibrationResult& res, int from, int to,
                                                double depth_m, int grid = 9);

struct CrossValidation {
  double depth_m = 0;
  int frames_a = 0, frames_b = 0;
  int grid_points = 0;
  double mean_difference_px = 0, max_difference_px = 0;  // |transfer_a - transfer_b|
  // Mean of sqrt(sigma_a^2 + sigma_b^2), sigma = sqrt(trace) of a transfer's
  // 2x2 covariance. It overstates the expected mean difference (for a 2D
  // Gaussian E|d| is 0.80 to 0.89 sqrt(trace)); compare the RMS values.
  double mean_predicted_px = 0;
  // sqrt(mean |d|^2) and sqrt(mean(sigma_a^2 + sigma_b^2)) over the grid: equal
  // in expectation when the halves are independent and the covariance is
  // right. One split is one draw of a few dominant modes, so their ratio
  // scatters by tens of per cent between splits.
  double rms_difference_px = 0, rms_predicted_px = 0;
  // sqrt(mean over the grid of |d|^2 / (sigma_a^2 + sigma_b^2)): 1 in
  // expectation, and not dominated by the few grid points near the image
  // border whose predicted sigma is large. Pool it over splits.
  double normalized_rms = 0;
};

// Calibrates the even and the odd frames separately and compares where they
// put `from`'s points (at depth_m, or the working distance when 0) in `to`.
CrossValidation CrossValidate(const CalibrationData& data, const CalibrationOptions& options,
                              int from, int to, double depth_m = 0, int grid = 9);

// The same with the two halves given as frame indices (disjoint).
CrossValidation CrossValidateHalves(const CalibrationData& data, const CalibrationOptions& options,
                                    const std::vector<int>& frames_a,
                                    const std::vector<int>& frames_b, int from, int to,
                                    double depth_m = 0, int grid = 9);

}  // namespace thirdeye::calib
