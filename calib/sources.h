// Building CalibrationData from what the user gives per camera: an image glob
// (the board is detected), or a file of pre-detected points.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/detect.h"
#include "calib/observations.h"

namespace thirdeye::calib {

struct CameraSource {
  std::string name;
  // Exactly one of these: images to detect the board in; an OpenCV
  // FileStorage of frame_<n> nodes; a corners.vnl (with an optional glob of
  // the file names that belong to this camera).
  std::string images_glob;
  std::string points_file;
  std::string vnl_filename_glob;
  cv::Size image_size;  // required for points files

  std::string Check() const;
};

struct LoadedObservations {
  CalibrationData data;
  // Per camera, the per-image detections (empty for points files).
  std::vector<std::vector<ImageDetection>> detections;
};

// Frames are matched across cameras by frame key (the wildcard part of image
// names, the <n> of frame_<n>). InputError for unreadable sources.
LoadedObservations LoadObservations(const std::vector<CameraSource>& sources,
                                    const BoardSpec& board, const DetectionOptions& options);

}  // namespace thirdeye::calib
