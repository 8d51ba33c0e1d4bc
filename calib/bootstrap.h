// The spread of a calibration over a bootstrap across frames: the frames are
// drawn with replacement and the rig is solved again for every draw. Unlike
// the covariance, which assumes independent Gaussian corner noise and a model
// that fits, the bootstrap sees whatever makes frames disagree (a board that
// is not flat, detection bias that changes with the pose, model misfit).
#pragma once

#include <cstdint>
#include <vector>

#include "calib/calibrate.h"
#include "calib/uncertainty.h"

namespace thirdeye::calib {

// Fewest frames per camera for a frame bootstrap to say anything: a draw of n
// frames holds about 0.63 n distinct ones, so 8 frames leave about 5 distinct
// poses per draw (the solve needs 3), and with fewer the spread describes
// which frames happened to be drawn rather than the noise. 20 or more are
// advisable.
inline constexpr int kMinBootstrapFrames = 8;

struct BootstrapOptions {
  int resamples = 32;
  uint64_t seed = 1;
  int min_frames_per_camera = kMinBootstrapFrames;

  std::string Check() const;
};

struct Bootstrap {
  int resamples = 0;  // draws solved
  // Draws that left a camera fewer than 3 distinct frames or did not solve,
  // replaced by fresh draws.
  int redrawn = 0;
  // Per camera: the standard deviation over the draws of each quantity (the
  // rotation's: sqrt(mean |w - mean w|^2) of the rotation vectors w against
  // the full solve, the bootstrap's counterpart of QuantitySigmas).
  std::vector<Quantities> spread;
  // Per camera: the standard deviation of every parameter in the layout of
  // CameraResult::stddev (rotation as rotation-vector components).
  std::vector<std::vector<double>> parameter_spread;
};

// Solves `options.resamples` draws of data's frames (camera by camera the
// spread is around the draws' mean; rotations are taken relative to `full`,
// the solve on all frames). InputError, naming the camera and its frames,
// when a camera sees fewer than min_frames_per_camera frames.
Bootstrap BootstrapFrames(const CalibrationData& data, const CalibrationOptions& options,
                          const CalibrationResult& full, const BootstrapOptions& bootstrap);

// Camera c's parameters in the layout of CameraResult::stddev, the rotation
// as the rotation vector of its cam_from_rig against `reference`'s.
std::vector<double> ParameterVector(const CameraResult& c, const CameraResult& reference);

}  // namespace thirdeye::calib
