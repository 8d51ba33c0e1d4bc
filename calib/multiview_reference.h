// OpenCV's three-camera multiview test data (../shared/data/calib/
// opencv-multiview-3cams-one-line, see its README): the circle-grid board, the
// pre-detected point files, and OpenCV's reference poses, shared by the
// real-data test and bench/calib_compare.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calib/sources.h"

namespace thirdeye::calib {

inline BoardSpec MultiviewBoard() {
  BoardSpec board;
  board.kind = PatternKind::kAsymmetricCircles;
  board.cols = 8;
  board.rows = 11;
  board.square_m = 0.04;
  return board;
}

inline std::vector<CameraSource> MultiviewSources(const std::string& dir) {
  std::vector<CameraSource> sources;
  for (const char* name : {"cam_0", "cam_1", "cam_3"})
    sources.push_back({name, "", dir + "/" + name + ".json", "", {1920, 1080}});
  return sources;
}

// x_cam = R x_cam0 + t, for calibrated camera index `camera` (cam_1 = 1, cam_3 = 2).
struct ReferencePose {
  int camera;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
};

inline std::vector<ReferencePose> MultiviewReferencePoses() {
  return {{1,
           (Eigen::Matrix3d() << 0.99969145, -0.01160060, -0.02196436, 0.01228332, 0.99943745,
            0.03120740, 0.02158997, -0.03146757, 0.99927157)
               .finished(),
           Eigen::Vector3d(0.50788113, 0.00275347, 0.02413522)},
          {2,
           (Eigen::Matrix3d() << 0.99888482, -0.02558279, -0.03968171, 0.02617962, 0.99955071,
            0.01459448, 0.03929052, -0.01561706, 0.99910578)
               .finished(),
           Eigen::Vector3d(1.00721376, 0.01645068, 0.05394644)}};
}

}  // namespace thirdeye::calib
