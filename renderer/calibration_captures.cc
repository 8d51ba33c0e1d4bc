#include "renderer/calibration_captures.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/log.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "io/image_io.h"
#include "io/rig_io.h"
#include "renderer/config.h"
#include "renderer/random.h"
#include "renderer/texture.h"

namespace fs = std::filesystem;

namespace thirdeye::renderer {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d EulerXyz(const std::vector<double>& deg) {
  return (Eigen::AngleAxisd(deg[0] * kDeg, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(deg[1] * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(deg[2] * kDeg, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Albedo of the board plane at board coordinates (u, v) metres, or < 0 off the board.
double BoardAlbedo(const CalibrationCaptureConfig& c, double u, double v) {
  const double s = c.square_m;
  const double a = std::floor(u / s), b = std::floor(v / s);
  // Squares -1..cols (x) and -1..rows (y), then half a square of white margin.
  const double margin = 0.5 * s;
  if (u < -s - margin || v < -s - margin || u > c.corner_cols * s + margin ||
      v > c.corner_rows * s + margin)
    return -1;
  if (a < -1 || b < -1 || a > c.corner_cols - 1 || b > c.corner_rows - 1) return 0.85;
  return (static_cast<int64_t>(a + b) & 1) ? 0.85 : 0.04;
}

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

}  // namespace

std::string CalibrationCaptureConfig::Check() const {
  if (rig.cameras.empty()) return "no cameras";
  for (const auto& cam : rig.cameras)
    if (auto why = cam.camera.Check(); !why.empty()) return "camera " + cam.name + ": " + why;
  if (corner_cols < 3 || corner_rows < 3) return "the board needs at least 3x3 inner corners";
  if (!(square_m > 0)) return "square_m must be > 0";
  if (captures < 1 || captures > 1000) return "captures must be in 1..1000";
  if (!(min_distance_m > 0 && max_distance_m >= min_distance_m))
    return "distance_m must be [min, max] with 0 < min <= max";
  if (!(max_tilt_deg >= 0 && max_tilt_deg < 80)) return "max_tilt_deg must be in [0, 80)";
  if (supersample < 1 || supersample > 8) return "supersample must be in 1..8";
  if (!(exposure > 0 && exposure <= 1)) return "exposure must be in (0, 1]";
  return sensor.Check();
}

CalibrationCaptureConfig ParseCalibrationConfig(const io::ConfigMap& root) {
  CalibrationCaptureConfig c;
  if (root.GetString("mode") != "calibration") root.Fail("mode", "expected 'calibration'");
  if (root.Has("thirdeye_render") && root.GetInt("thirdeye_render") != 1)
    root.Fail("thirdeye_render", "unsupported version (expected 1)");
  c.seed = static_cast<uint64_t>(root.GetInt("seed", 1));
  const io::ConfigMap cams = root.GetMap("cameras");
  for (const auto& name : cams.Keys()) {
    const io::ConfigMap m = cams.GetMap(name);
    core::RigCamera rc;
    rc.name = name;
    rc.camera = io::ParseCamera(m);
    const auto pos =
        m.Has("position_m") ? m.GetDoubles("position_m", 3) : std::vector<double>{0, 0, 0};
    const auto rot =
        m.Has("rotation_deg") ? m.GetDoubles("rotation_deg", 3) : std::vector<double>{0, 0, 0};
    // rig_from_cam: axes rotated by `rotation_deg`, centre at `position_m` (metres, rig = first
    // camera).
    const core::Rigid3d rig_from_cam(EulerXyz(rot), Eigen::Vector3d(pos[0], pos[1], pos[2]));
    rc.cam_from_rig = rig_from_cam.Inverse();
    m.RejectUnknownKeys();
    c.rig.cameras.push_back(rc);
  }
  if (c.rig.cameras.empty()) cams.Fail("", "needs at least one camera");
  if (auto b = root.GetOptionalMap("board")) {
    const auto corners = b->GetDoubles("inner_corners", 2);
    c.corner_cols = static_cast<int>(corners[0]);
    c.corner_rows = static_cast<int>(corners[1]);
    c.square_m = b->GetDouble("square_m", c.square_m);
    b->RejectUnknownKeys();
  }
  c.captures = static_cast<int>(root.GetInt("captures", c.captures));
  if (root.Has("distance_m")) {
    const auto d = root.GetDoubles("distance_m", 2);
    c.min_distance_m = d[0];
    c.max_distance_m = d[1];
  }
  c.max_tilt_deg = root.GetDouble("max_tilt_deg", c.max_tilt_deg);
  c.supersample = static_cast<int>(root.GetInt("supersample", c.supersample));
  c.exposure = root.GetDouble("exposure", c.exposure);
  c.sensor.vignetting = 0.15;  // a lens for board captures; a `sensor:` map may set it
  if (auto s = root.GetOptionalMap("sensor")) c.sensor = ParseSensorOptions(*s, c.sensor);
  root.RejectUnknownKeys();
  if (auto why = c.Check(); !why.empty()) throw core::InputError(why, root.Where());
  return c;
}

std::vector<core::Rigid3d> CalibrationBoardPoses(const CalibrationCaptureConfig& c) {
  const core::Camera& left = c.rig.cameras.front().camera;
  const core::Rigid3d& left_from_rig = c.rig.cameras.front().cam_from_rig;
  (void)left_from_rig;
  Pcg32 rng(HashSeed(c.seed, 0xb0a4d), 1);
  const double bw = (c.corner_cols + 1) * c.square_m, bh = (c.corner_rows + 1) * c.square_m;
  std::vector<core::Rigid3d> poses;
  for (int attempt = 0; static_cast<int>(poses.size()) < c.captures && attempt < 10000; ++attempt) {
    const double z = c.min_distance_m + (c.max_distance_m - c.min_distance_m) * rng.Uniform();
    const double tilt = c.max_tilt_deg;
    const std::vector<double> rot = {tilt * (2 * rng.Uniform() - 1), tilt * (2 * rng.Uniform() - 1),
                                     20 * (2 * rng.Uniform() - 1)};
    const Eigen::Matrix3d r = EulerXyz(rot);
    // Board centre somewhere in the left view.
    const Eigen::Vector2d px(left.width * (0.2 + 0.6 * rng.Uniform()),
                             left.height * (0.2 + 0.6 * rng.Uniform()));
    const Eigen::Vector3d center = left.Unproject(px) * z;
    const Eigen::Vector3d board_center(0.5 * (c.corner_cols - 1) * c.square_m,
                                       0.5 * (c.corner_rows - 1) * c.square_m, 0);
    const core::Rigid3d pose(r, center - r * board_center);
    // Keep poses whose outer squares are all inside the left image, facing the camera.
    bool ok = (r * Eigen::Vector3d::UnitZ()).dot(center.normalized()) > 0.2;
    for (double u : {-c.square_m, bw - c.square_m})
      for (double v : {-c.square_m, bh - c.square_m}) {
        const Eigen::Vector3d p = pose * Eigen::Vector3d(u, v, 0);
        if (p.z() <= 0.1) {
          ok = false;
          continue;
        }
        const Eigen::Vector2d q = left.Project(p);
        if (q.x() < 5 || q.y() < 5 || q.x() > left.width - 6 || q.y() > left.height - 6) ok = false;
      }
    if (ok) poses.push_back(pose);
  }
  if (static_cast<int>(poses.size()) < c.captures)
    throw core::InputError("cannot place the board " + std::to_string(c.captures) +
                           " times inside the left view; reduce distance_m or the board size");
  return poses;
}

cv::Mat RenderBoardCapture(const CalibrationCaptureConfig& c, const core::RigCamera& rc,
                           const core::Rigid3d& left_from_board, int index) {
  const core::Camera& cam = rc.camera;
  const core::Rigid3d& left_from_rig = c.rig.cameras.front().cam_from_rig;
  const core::Rigid3d cam_from_board = rc.cam_from_rig * left_from_rig.Inverse() * left_from_board;
  const core::Rigid3d board_from_cam = cam_from_board.Inverse();
  const Eigen::Vector3d origin = board_from_cam.translation;  // camera centre in board frame
  cv::Mat exposure(cam.height, cam.width, CV_32FC3);
  const int ss = c.supersample;
  Texture background;
  background.pattern = Pattern::kNoise;
  background.color_a = Rgb(0.25f, 0.25f, 0.25f);
  background.color_b = Rgb(0.45f, 0.45f, 0.45f);
  background.scale_m = 0.2;
  core::ParallelFor(
      0, cam.height,
      [&](int64_t yy) {
        const int y = static_cast<int>(yy);
        auto* row = exposure.ptr<cv::Vec3f>(y);
        for (int x = 0; x < cam.width; ++x) {
          double sum = 0;
          for (int sy = 0; sy < ss; ++sy)
            for (int sx = 0; sx < ss; ++sx) {
              const Eigen::Vector2d px(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss);
              const Eigen::Vector3d dir = board_from_cam.rotation * cam.Unproject(px);
              double albedo = -1;
              if (std::abs(dir.z()) > 1e-12) {
                const double t = -origin.z() / dir.z();
                if (t > 0) {
                  const Eigen::Vector3d p = origin + t * dir;
                  albedo = BoardAlbedo(c, p.x(), p.y());
                }
              }
              if (albedo < 0) {  // a wall 3 m behind the camera's view axis
                const Eigen::Vector3d d = cam.Unproject(px) * 3.0;
                albedo = background.Eval(d.cast<float>(), Eigen::Vector3f::UnitZ())[0];
              }
              sum += albedo;
            }
          const float v = static_cast<float>(sum / (ss * ss));
          row[x] = {v, v, v};
        }
      },
      4);
  const double sensitivity = c.exposure * c.sensor.full_well_e / (0.85 * c.sensor.gain);
  const uint64_t name_hash = HashString(rc.name.c_str());
  return ApplySensor(exposure, c.sensor, sensitivity,
                     HashSeed(c.seed, static_cast<uint64_t>(index), name_hash, 99),
                     HashSeed(c.seed, name_hash, 77));
}

void RenderCalibrationCaptures(const CalibrationCaptureConfig& c, const std::string& out_dir,
                               int captures) {
  CalibrationCaptureConfig config = c;
  if (captures > 0) config.captures = captures;
  const std::vector<core::Rigid3d> poses = CalibrationBoardPoses(config);
  fs::create_directories(out_dir);
  io::WriteRig((fs::path(out_dir) / "rig_true.yaml").string(), config.rig);
  std::ostringstream y;
  y << "thirdeye_board: 1\n";
  y << "board: {inner_corners: [" << config.corner_cols << ", " << config.corner_rows
    << "], square_m: " << Num(config.square_m) << "}\n";
  y << "cameras: [";
  for (size_t i = 0; i < config.rig.cameras.size(); ++i)
    y << (i ? ", " : "") << config.rig.cameras[i].name;
  y << "]\ncaptures:\n";
  for (size_t k = 0; k < poses.size(); ++k) {
    const core::Rigid3d& p = poses[k];
    y << "  - {index: " << k << ", left_from_board: {R: [";
    for (int i = 0; i < 9; ++i) y << (i ? ", " : "") << Num(p.rotation(i / 3, i % 3));
    y << "], t: [" << Num(p.translation.x()) << ", " << Num(p.translation.y()) << ", "
      << Num(p.translation.z()) << "]}}\n";
  }
  io::WriteFileAtomically((fs::path(out_dir) / "board.yaml").string(), y.str());
  core::Progress progress("calibration captures", static_cast<int64_t>(poses.size()));
  for (size_t k = 0; k < poses.size(); ++k) {
    for (const auto& cam : config.rig.cameras) {
      fs::create_directories(fs::path(out_dir) / cam.name);
      std::ostringstream name;
      name << std::setw(3) << std::setfill('0') << k << ".png";
      io::WriteImage((fs::path(out_dir) / cam.name / name.str()).string(),
                     RenderBoardCapture(config, cam, poses[k], static_cast<int>(k)));
    }
    progress.Advance();
  }
  progress.Finish();
  spdlog::info("calibration: {} captures x {} cameras written to {}", poses.size(),
               config.rig.cameras.size(), out_dir);
}

}  // namespace thirdeye::renderer
