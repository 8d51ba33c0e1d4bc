// The reprojection residual of one board point seen by one camera of the rig,
// for Ceres automatic differentiation. Parameter blocks:
//   intrinsics [fx, fy, cx, cy], distortion [k1 k2 p1 p2 k3 (k4 k5 k6)],
//   cam_from_rig rotation (Ceres quaternion w x y z) and translation,
//   rig_from_board rotation (quaternion) and translation.
// kNumDistortion is 5 (OpenCV) or 8 (rational, OpenCV's formula as in Camera::Distort).
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

namespace thirdeye::calib {

template <int kNumDistortion>
struct BoardReprojectionCost {
  static_assert(kNumDistortion == 5 || kNumDistortion == 8);

  BoardReprojectionCost(double observed_x, double observed_y, double board_x, double board_y)
      : u(observed_x), v(observed_y), bx(board_x), by(board_y) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* k, const T* cam_q, const T* cam_t, const T* board_q,
                  const T* board_t, T* residual) const {
    const T board_point[3] = {T(bx), T(by), T(0)};
    T rig_point[3], cam_point[3];
    ceres::UnitQuaternionRotatePoint(board_q, board_point, rig_point);
    for (int i = 0; i < 3; ++i) rig_point[i] += board_t[i];
    ceres::UnitQuaternionRotatePoint(cam_q, rig_point, cam_point);
    for (int i = 0; i < 3; ++i) cam_point[i] += cam_t[i];
    const T x = cam_point[0] / cam_point[2], y = cam_point[1] / cam_point[2];
    const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    T radial = T(1) + k[0] * r2 + k[1] * r4 + k[4] * r6;
    if constexpr (kNumDistortion == 8) radial /= T(1) + k[5] * r2 + k[6] * r4 + k[7] * r6;
    const T xd = x * radial + T(2) * k[2] * x * y + k[3] * (r2 + T(2) * x * x);
    const T yd = y * radial + k[2] * (r2 + T(2) * y * y) + T(2) * k[3] * x * y;
    residual[0] = intrinsics[0] * xd + intrinsics[2] - T(u);
    residual[1] = intrinsics[1] * yd + intrinsics[3] - T(v);
    return true;
  }

  static ceres::CostFunction* Create(double observed_x, double observed_y, double board_x,
                                     double board_y) {
    return new ceres::AutoDiffCostFunction<BoardReprojectionCost, 2, 4, kNumDistortion, 4, 3, 4, 3>(
        new BoardReprojectionCost(observed_x, observed_y, board_x, board_y));
  }

  double u, v, bx, by;
};

}  // namespace thirdeye::calib
