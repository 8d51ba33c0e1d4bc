// The board observations a rig calibration starts from.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/board.h"

namespace thirdeye::calib {

// Frames are board poses; each camera saw a frame or not. A point that one
// camera did not see in a frame it saw is NaN.
struct CalibrationData {
  BoardSpec board;
  std::vector<std::string> camera_names;
  std::vector<cv::Size> image_sizes;
  std::vector<std::string> frame_keys;
  // points[frame][camera]: board.NumPoints() points, or empty when unseen.
  std::vector<std::vector<std::vector<cv::Point2f>>> points;

  int NumCameras() const { return static_cast<int>(camera_names.size()); }
  int NumFrames() const { return static_cast<int>(frame_keys.size()); }
  // Adds a camera (names must be unique) and returns its index.
  int AddCamera(const std::string& name, cv::Size image_size);
  // Records camera's points for the frame with this key (created on first use).
  void Add(int camera, const std::string& frame_key, std::vector<cv::Point2f> board_points);
  bool Sees(int frame, int camera) const { return !points[frame][camera].empty(); }
  // The data restricted to some frames (in the given order).
  CalibrationData Subset(const std::vector<int>& frames) const;
};

}  // namespace thirdeye::calib
