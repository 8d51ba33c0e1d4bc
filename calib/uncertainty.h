// What the calibration's uncertainty means for the prediction error: how
// precisely a point at the working distance, seen by one camera, is placed
// in another (the third) camera; and cross-validation of two calibrations
// from disjoint halves of the frames against that prediction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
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

// The quantities whose stated uncertainty is checked against empirical
// spreads (bootstrap, half split), per camera: the intrinsics, and the pose
// relative to the rig frame as the rotation (the angle of a small rotation on
// the left of cam_from_rig) and the camera centre in the rig frame.
enum Quantity { kFx, kFy, kCx, kCy, kRotation, kCentreX, kCentreY, kCentreZ, kNumQuantities };
using Quantities = std::array<double, kNumQuantities>;
// "fx", ..., "rotation", "centre x", ...
std::string QuantityName(int q);
// True for the pose quantities (meaningless for the rig frame's camera).
inline bool IsPoseQuantity(int q) { return q >= kRotation; }
// How a quantity is shown: px for the intrinsics, deg for the rotation, mm
// for the centre (value in display unit = scale x value in SI).
struct QuantityUnit {
  double scale;
  const char* unit;
};
QuantityUnit DisplayUnit(int q);

// Camera c's quantities in pixels, radians and metres; rotation is the angle
// of cam_from_rig itself.
Quantities CameraQuantities(const CameraResult& c);
// The rotation vector (radians) of a * b^-1: the small left rotation that
// takes b to a (the layout of the covariance's rotation block).
Eigen::Vector3d RotationDifference(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);
// One-sigma covariance uncertainty of camera c's quantities. The rotation's
// is sqrt(trace) of its 3x3 block (E|w|^2 for the rotation vector w of the
// error), the centre's comes from the rotation and translation blocks
// (C = -R^T t). Needs res.covariance_ok.
Quantities QuantitySigmas(const CalibrationResult& res, int c);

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
  // Per camera, the two halves' quantities: a - b (rotation: the angle
  // between them), and the sigma of that difference predicted by their
  // covariances, sqrt(sigma_a^2 + sigma_b^2).
  std::vector<Quantities> quantity_difference, quantity_predicted;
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
