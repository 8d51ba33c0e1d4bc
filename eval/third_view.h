// Where a reference pixel lands in the third view, and the third view
// sampled there: the geometry and the sampling that the prediction error's
// warps, its translated windows and its phase tables share (internal to the
// eval module). Header-only: these run once per pixel and search offset.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/rig.h"
#include "eval/prediction_error.h"

namespace thirdeye::eval {

// Position of a reference pixel in the third view and its nearness there
// (inverse depth scaled to disparity units; equal to d for collinear views).
struct ThirdPoint {
  double x = 0, y = 0, key = 0;
  bool valid = false;
};

class ThirdProjector {
 public:
  explicit ThirdProjector(const core::TripletGeometry& g)
      : g_(g), collinear_(g.CollinearFactor()), third_distorted_(g.third.HasDistortion()) {
    fb_ = g.left.fx * g.baseline;
    if (!collinear_ && !g.left.HasDistortion()) {
      // Camera::Unproject's own divisions, once per column and row.
      for (int x = 0; x < g.left.width; ++x) column_.push_back((x - g.left.cx) / g.left.fx);
      for (int y = 0; y < g.left.height; ++y) row_.push_back((y - g.left.cy) / g.left.fy);
    }
  }

  // The part of the projection that does not depend on the disparity: the
  // reference pixel's viewing ray (z = 1) rotated into the third camera. A
  // caller that projects one pixel at several disparities takes it once.
  // Unused (zero) in collinear views.
  Eigen::Vector3d Ray(int x, int y) const {
    if (collinear_) return Eigen::Vector3d::Zero();
    if (x >= 0 && y >= 0 && x < static_cast<int>(column_.size()) &&
        y < static_cast<int>(row_.size()))
      return g_.third_from_left.rotation * Eigen::Vector3d(column_[x], row_[y], 1.0);
    return g_.third_from_left.rotation * g_.left.Unproject(Eigen::Vector2d(x, y));
  }

  ThirdPoint operator()(int x, int y, float d) const {
    if (!std::isfinite(d) || d < 0) return {};
    return (*this)(x, y, d, Ray(x, y));
  }

  // Inlined: it runs once per pixel and search offset. `ray` is Ray(x, y).
  [[gnu::always_inline]] ThirdPoint operator()(int x, int y, float d,
                                               const Eigen::Vector3d& ray) const {
    ThirdPoint p;
    if (!std::isfinite(d) || d < 0) return p;  // negative: behind the reference camera
    if (collinear_) {
      p.x = x - *collinear_ * d;
      p.y = y;
      p.key = d;
      p.valid = true;
      return p;
    }
    // X = ray * Z with Z = fB / d; in homogeneous form X ~ ray + 0 and
    // third_from_left * X ~ R ray + t d / (f B), valid also for d = 0.
    const Eigen::Vector3d q = ray + g_.third_from_left.translation * (d / fb_);
    if (!(q.z() > 1e-12)) return p;
    if (third_distorted_) {
      const Eigen::Vector2d px = g_.third.Project(q);
      p.x = px.x();
      p.y = px.y();
    } else if (q.z() == 1.0) {  // a third camera parallel to the reference: x / 1 = x
      p.x = g_.third.fx * q.x() + g_.third.cx;
      p.y = g_.third.fy * q.y() + g_.third.cy;
    } else {  // core::Camera::Project without its distortion, inlined
      p.x = g_.third.fx * (q.x() / q.z()) + g_.third.cx;
      p.y = g_.third.fy * (q.y() / q.z()) + g_.third.cy;
    }
    p.key = q.z() == 1.0 ? d : d / q.z();
    p.valid = std::isfinite(p.x) && std::isfinite(p.y);
    return p;
  }

  // operator()'s x and y at the disparities float(d + deltas[k]), k < n, of
  // one pixel, NaN where the point is not valid: the same arithmetic (x / 1 =
  // x, so no shortcut is needed), written without branches for an undistorted
  // third camera so that the compiler vectorises it across the deltas.
  void Points(int x, int y, float d, const double* deltas, int n, const Eigen::Vector3d& ray,
              double* xs, double* ys) const {
    constexpr double kNotValid = std::numeric_limits<double>::quiet_NaN();
    if (collinear_ || third_distorted_) {
      for (int k = 0; k < n; ++k) {
        const ThirdPoint p = (*this)(x, y, static_cast<float>(d + deltas[k]), ray);
        xs[k] = p.valid ? p.x : kNotValid;
        ys[k] = p.valid ? p.y : kNotValid;
      }
      return;
    }
    const Eigen::Vector3d& t = g_.third_from_left.translation;
    const double tx = t.x(), ty = t.y(), tz = t.z(), rx = ray.x(), ry = ray.y(), rz = ray.z();
    const double fx = g_.third.fx, fy = g_.third.fy, cx = g_.third.cx, cy = g_.third.cy;
    for (int k = 0; k < n; ++k) {
      const float dk = static_cast<float>(d + deltas[k]);  // finite: d is, and deltas are small
      const double s = dk / fb_;
      const double qx = rx + tx * s, qy = ry + ty * s, qz = rz + tz * s;
      const bool ok = dk >= 0 && qz > 1e-12;
      xs[k] = ok ? fx * (qx / qz) + cx : kNotValid;
      ys[k] = ok ? fy * (qy / qz) + cy : kNotValid;
    }
  }

 private:
  const core::TripletGeometry& g_;
  std::optional<double> collinear_;
  bool third_distorted_;
  double fb_;
  // An undistorted reference's normalised coordinates per column and per row
  // (empty otherwise): its rays without a call per pixel.
  std::vector<double> column_, row_;
};

inline bool InsideForBilinear(double x, double y, int w, int h) {
  constexpr double eps = 1e-6;
  return x >= -eps && y >= -eps && x <= w - 1 + eps && y <= h - 1 + eps;
}

[[gnu::always_inline]] inline float Bilinear(const cv::Mat& img, double x, double y) {
  const int w = img.cols, h = img.rows;
  x = std::clamp(x, 0.0, double(w - 1));
  y = std::clamp(y, 0.0, double(h - 1));
  const int x0 = std::min(static_cast<int>(x), w - 1), y0 = std::min(static_cast<int>(y), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const double along_row = (1 - fx) * r0[x0] + fx * r0[x1];
  // On a whole row (every sample of collinear views) the second row's weight
  // is 0, and with finite pixels the full formula gives this value exactly.
  if (fy == 0) return static_cast<float>(along_row);
  const float* r1 = img.ptr<float>(y1);
  return static_cast<float>((1 - fy) * along_row + fy * ((1 - fx) * r1[x0] + fx * r1[x1]));
}

// The nonzero offsets of the search within +-radius, at most kSearchStep apart.
inline std::vector<double> SearchOffsets(double radius) {
  std::vector<double> out;
  const int n = static_cast<int>(std::ceil(radius / kSearchStep - 1e-9));
  for (int j = 1; j <= n; ++j) {
    out.push_back(radius * j / n);
    out.push_back(-radius * j / n);
  }
  return out;
}

}  // namespace thirdeye::eval
