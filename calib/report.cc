#include "calib/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace thirdeye::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string Sd(const CameraResult& c, int i, double scale = 1, int digits = 3) {
  if (c.stddev.empty()) return "";
  return fmt::format(" ± {:.{}f}", c.stddev[i] * scale, digits);
}

}  // namespace

std::string CalibrationReport(const CalibrationData& data, const CalibrationResult& res,
                              const ReportExtras& extras) {
  std::string out;
  auto line = [&](const std::string& s) { out += s + "\n"; };
  line("# thirdeye calibration report");
  line(fmt::format("board: {} {}x{}, {} m; distortion model {}", PatternKindName(data.board.kind),
                   data.board.cols, data.board.rows, data.board.square_m,
                   DistortionModelName(res.model)));
  line(fmt::format("{} cameras, {} frames; {} points used, {} outliers rejected",
                   res.cameras.size(), data.NumFrames(), res.num_points, res.num_outliers));
  line(
      fmt::format("RMS reprojection error: {:.4f} px per point, {:.4f} px per coordinate; noise "
                  "estimate sigma {:.4f} px",
                  res.rms_px, res.rms_coord_px, res.sigma_px));
  line(fmt::format("median board distance from '{}': {:.3f} m", res.cameras[0].name,
                   res.working_distance_m));
  if (!res.covariance_ok && !res.covariance_message.empty())
    line("covariance: " + res.covariance_message);

  if (!extras.detections.empty()) {
    line("\n## Detection");
    for (size_t c = 0; c < extras.detections.size(); ++c) {
      const auto& dets = extras.detections[c];
      if (dets.empty()) {
        line(fmt::format("{}: pre-detected points", data.camera_names[c]));
        continue;
      }
      const int found = static_cast<int>(std::count_if(
          dets.begin(), dets.end(), [](const ImageDetection& d) { return d.detection.found; }));
      line(fmt::format("{}: board found in {} of {} images", data.camera_names[c], found,
                       dets.size()));
      for (const ImageDetection& d : dets) {
        if (d.detection.found) {
          line(fmt::format("  {}  found ({}{}), sharpness {:.2f} px", d.path, d.detection.method,
                           d.detection.flipped ? ", order flipped" : "", d.detection.sharpness_px));
        } else {
          line(fmt::format("  {}  REJECTED: {}", d.path, d.detection.reason));
        }
      }
    }
  }

  line("\n## Cameras (± one standard deviation)");
  const int nd = NumDistortionParams(res.model);
  for (const CameraResult& c : res.cameras) {
    const Camera& k = c.camera;
    line(fmt::format("### {} ({}x{})", c.name, k.width, k.height));
    line(fmt::format("  fx {:.3f}{}  fy {:.3f}{}", k.fx, Sd(c, 0), k.fy, Sd(c, 1)));
    line(fmt::format("  cx {:.3f}{}  cy {:.3f}{}", k.cx, Sd(c, 2), k.cy, Sd(c, 3)));
    std::string dist = "  distortion";
    for (int i = 0; i < nd; ++i)
      dist += fmt::format(" {:.5f}{}", k.distortion[i], Sd(c, 4 + i, 1, 5));
    if (nd > 0) line(dist);
    const Eigen::AngleAxisd aa(c.cam_from_rig.rotation);
    const Eigen::Vector3d centre = c.cam_from_rig.CenterInA();
    line(fmt::format(
        "  cam_from_rig: rotation {:.4f} deg about ({:.4f}, {:.4f}, {:.4f}); t ({:.5f}, "
        "{:.5f}, {:.5f}) m; centre in rig ({:.5f}, {:.5f}, {:.5f}) m",
        aa.angle() * kRadToDeg, aa.axis().x(), aa.axis().y(), aa.axis().z(),
        c.cam_from_rig.translation.x(), c.cam_from_rig.translation.y(),
        c.cam_from_rig.translation.z(), centre.x(), centre.y(), centre.z()));
    if (!c.stddev.empty()) {
      line(fmt::format(
          "  pose sigma: rotation ({:.4f}, {:.4f}, {:.4f}) deg, translation ({:.3f}, "
          "{:.3f}, {:.3f}) mm",
          c.stddev[4 + nd] * kRadToDeg, c.stddev[5 + nd] * kRadToDeg, c.stddev[6 + nd] * kRadToDeg,
          c.stddev[7 + nd] * 1e3, c.stddev[8 + nd] * 1e3, c.stddev[9 + nd] * 1e3));
    }
    line(fmt::format(
        "  RMS {:.4f} px per point, {:.4f} px per coordinate ({:.4f} with outliers); {} "
        "frames, {} points, {} outliers",
        c.rms_px, c.rms_coord_px, c.rms_all_px, c.frames_used, c.points_used, c.outliers));
  }

  line("\n## Frames (RMS per point, px)");
  std::string header = fmt::format("  {:>10}", "frame");
  for (const CameraResult& c : res.cameras) header += fmt::format(" {:>10}", c.name);
  line(header);
  for (const FrameResult& f : res.frames) {
    std::string row = fmt::format("  {:>10}", f.key);
    std::string notes;
    for (size_t c = 0; c < res.cameras.size(); ++c) {
      row += std::isfinite(f.rms_px[c])
                 ? fmt::format(" {:>10.4f}", f.rms_px[c])
                 : fmt::format(" {:>10}", data.Sees(&f - res.frames.data(), c) ? "dropped" : "-");
      if (!f.note[c].empty()) notes += fmt::format("  [{}: {}]", res.cameras[c].name, f.note[c]);
    }
    line(row + notes);
  }

  if (extras.triplet) {
    const TripletGeometry& g = *extras.triplet;
    line("\n## Rectified triplet");
    line(fmt::format("  rectified fx {:.3f} fy {:.3f} cx {:.3f} cy {:.3f}; baseline {:.5f} m",
                     g.left.fx, g.left.fy, g.left.cx, g.left.cy, g.baseline));
    const Eigen::AngleAxisd aa(g.third_from_left.rotation);
    line(fmt::format(
        "  third_from_rectified_left: rotation {:.4f} deg, t ({:.5f}, {:.5f}, {:.5f}) m",
        aa.angle() * kRadToDeg, g.third_from_left.translation.x(),
        g.third_from_left.translation.y(), g.third_from_left.translation.z()));
  }
  if (extras.third_uncertainty) {
    const TransferUncertainty& u = *extras.third_uncertainty;
    line("\n## Projection uncertainty of the third camera");
    line(fmt::format(
        "  points of '{}' at {:.3f} m seen in '{}': mean {:.4f} px, max {:.4f} px (1 "
        "sigma, over {} grid pixels)",
        extras.third_from, u.depth_m, extras.third_to, u.mean_px, u.max_px, u.grid_points));
  }
  if (extras.cross_validation) {
    const CrossValidation& cv = *extras.cross_validation;
    line("\n## Cross-validation (even frames against odd frames)");
    line(
        fmt::format("  {} and {} frames; '{}' -> '{}' at {:.3f} m: difference mean {:.4f} px, max "
                    "{:.4f} px; predicted (sqrt(sa^2 + sb^2)) mean {:.4f} px",
                    cv.frames_a, cv.frames_b, extras.third_from, extras.third_to, cv.depth_m,
                    cv.mean_difference_px, cv.max_difference_px, cv.mean_predicted_px));
    line(fmt::format(
        "  RMS over the grid: difference {:.4f} px, predicted {:.4f} px; difference in predicted "
        "sigmas (RMS) {:.2f} (1 expected; one split scatters from about 0.3 to 2, a value well "
        "above 1 over several splits means error the noise model misses)",
        cv.rms_difference_px, cv.rms_predicted_px, cv.normalized_rms));
  }
  if (!res.log.empty()) {
    line("\n## Log");
    for (const std::string& s : res.log) line("  " + s);
  }
  line("\n## Solver");
  out += res.solver_report;
  return out;
}

cv::Mat ResidualPlot(const CalibrationResult& res) {
  const int panel = 360, margin = 10;
  const int nc = static_cast<int>(res.cameras.size());
  int image_h = panel;
  if (nc > 0)
    image_h = panel * res.cameras[0].camera.height / std::max(1, res.cameras[0].camera.width);
  cv::Mat plot(margin * 3 + panel + image_h + 40, nc * (panel + margin) + margin, CV_8UC3,
               cv::Scalar(255, 255, 255));
  const cv::Scalar grey(170, 170, 170), inlier(30, 90, 200), outlier(220, 30, 30), black(0, 0, 0);
  for (int c = 0; c < nc; ++c) {
    const CameraResult& cam = res.cameras[c];
    const int x0 = margin + c * (panel + margin), y0 = margin + 20;
    // Scatter: +-1.5 px across the panel.
    const double scale = panel / 3.0;
    const cv::Point centre(x0 + panel / 2, y0 + panel / 2);
    cv::rectangle(plot, {x0, y0, panel, panel}, grey);
    cv::line(plot, {x0, centre.y}, {x0 + panel, centre.y}, grey);
    cv::line(plot, {centre.x, y0}, {centre.x, y0 + panel}, grey);
    cv::circle(plot, centre, static_cast<int>(0.5 * scale), grey);
    cv::circle(plot, centre, static_cast<int>(1.0 * scale), grey);
    cv::putText(plot,
                fmt::format("{}: RMS {:.3f} px/point (rings 0.5, 1 px)", cam.name, cam.rms_px),
                {x0, y0 - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    // Residuals drawn at their image position, magnified 100x.
    const int iy0 = y0 + panel + margin + 20;
    const double s = static_cast<double>(panel) / cam.camera.width;
    cv::rectangle(plot, {x0, iy0, panel, static_cast<int>(cam.camera.height * s)}, grey);
    cv::putText(plot, "residuals x100 where they occur in the image", {x0, iy0 - 6},
                cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
    for (const Residual& r : res.residuals) {
      if (r.camera != c) continue;
      const cv::Scalar colour = r.outlier ? outlier : inlier;
      cv::Point p(
          centre.x + static_cast<int>(std::clamp(r.error.x * scale, -panel / 2.0, panel / 2.0)),
          centre.y + static_cast<int>(std::clamp(r.error.y * scale, -panel / 2.0, panel / 2.0)));
      cv::circle(plot, p, 1, colour, cv::FILLED);
      const cv::Point2d a(x0 + r.observed.x * s, iy0 + r.observed.y * s);
      const cv::Point2d b = a + cv::Point2d(r.error.x, r.error.y) * (100 * s);
      cv::line(plot, a, b, colour, 1, cv::LINE_AA);
    }
  }
  return plot;
}

}  // namespace thirdeye::calib
