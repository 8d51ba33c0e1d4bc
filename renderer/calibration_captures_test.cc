#include "renderer/calibration_captures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/image.h"
#include "core/progress.h"
#include "core/testing.h"
#include "io/image_io.h"
#include "io/rig_io.h"

namespace thirdeye::renderer {
namespace {

CalibrationCaptureConfig SmallConfig() {
  const std::string yaml = R"(
mode: calibration
seed: 4
cameras:
  left:  {width: 240, height: 180, fx: 200, fy: 200, cx: 119.5, cy: 89.5,
          distortion_model: opencv5, distortion: [-0.2, 0.05, 0.0, 0.0, 0.0]}
  right: {width: 240, height: 180, fx: 201, fy: 201, cx: 121, cy: 88,
          distortion_model: opencv5, distortion: [-0.18, 0.04, 0.0, 0.0, 0.0],
          position_m: [0.12, 0, 0], rotation_deg: [0.5, -0.4, 0.2]}
board: {inner_corners: [7, 5], square_m: 0.05}
captures: 3
distance_m: [0.8, 1.2]
sensor: {auto_exposure: "off", white_balance: none, noise: false}
)";
  return ParseCalibrationConfig(io::ConfigMap::LoadString(yaml, "cal.yaml"));
}

TEST(CalibrationCapturesTest, ASensorMapKeepsTheBoardLensDefaults) {
  // SmallConfig's sensor map sets other keys: the captures' own vignetting
  // stays, and the map's keys apply.
  const CalibrationCaptureConfig c = SmallConfig();
  EXPECT_DOUBLE_EQ(c.sensor.vignetting, 0.15);
  EXPECT_FALSE(c.sensor.noise);
  const CalibrationCaptureConfig set = ParseCalibrationConfig(io::ConfigMap::LoadString(
      "mode: calibration\ncameras:\n  left: {width: 64, height: 48, fx: 60, fy: 60, cx: 31.5, "
      "cy: 23.5}\nsensor: {vignetting: 0.3}\n",
      "cal.yaml"));
  EXPECT_DOUBLE_EQ(set.sensor.vignetting, 0.3);
}

TEST(CalibrationCapturesTest, CornersAppearWhereTheTrueRigProjectsThem) {
  core::Progress::SetEnabled(false);
  const CalibrationCaptureConfig c = SmallConfig();
  const auto poses = CalibrationBoardPoses(c);
  ASSERT_EQ(poses.size(), 3u);
  for (size_t k = 0; k < poses.size(); ++k) {
    for (const auto& cam : c.rig.cameras) {
      const cv::Mat luma =
          core::ToLumaFloat(RenderBoardCapture(c, cam, poses[k], static_cast<int>(k)));
      const core::Rigid3d cam_from_board = cam.cam_from_rig * poses[k];
      int checked = 0, checker_like = 0;
      for (int j = 0; j < c.corner_rows; ++j)
        for (int i = 0; i < c.corner_cols; ++i) {
          // Points a third of a square away along both diagonals of the true corner.
          auto at = [&](double du, double dv) {
            const Eigen::Vector3d p =
                cam_from_board * Eigen::Vector3d((i + du) * c.square_m, (j + dv) * c.square_m, 0);
            const Eigen::Vector2d q = cam.camera.Project(p);
            const int x = static_cast<int>(std::lround(q.x())),
                      y = static_cast<int>(std::lround(q.y()));
            if (x < 0 || y < 0 || x >= luma.cols || y >= luma.rows) return -1.0f;
            return luma.at<float>(y, x);
          };
          const float a = at(0.33, 0.33), b = at(-0.33, -0.33), d = at(0.33, -0.33),
                      e = at(-0.33, 0.33);
          if (a < 0 || b < 0 || d < 0 || e < 0) continue;
          ++checked;
          // One diagonal dark, the other bright (the checker's saddle at the corner).
          checker_like +=
              std::min(a, b) - std::max(d, e) > 60 || std::min(d, e) - std::max(a, b) > 60;
        }
      ASSERT_GT(checked, 10) << cam.name << " capture " << k;
      EXPECT_EQ(checker_like, checked) << cam.name << " capture " << k;
    }
  }
}

// The captures' rays come from Camera::Unproject and the true corners from
// Camera::Project: a loose inverse would bias the rendered corners radially.
// Over the whole image of every camera of configs/render/calibration.yaml
// (and one pixel beyond), projecting the ray of a pixel lands on that pixel.
TEST(CalibrationCapturesTest, RayGenerationInvertsTheProjectionOverTheImage) {
  const CalibrationCaptureConfig c = ParseCalibrationConfig(
      io::LoadConfigWithOverrides(THIRDEYE_SOURCE_DIR "/configs/render/calibration.yaml", {}));
  for (const auto& rc : c.rig.cameras) {
    const core::Camera& cam = rc.camera;
    ASSERT_TRUE(cam.HasDistortion()) << rc.name;
    double worst = 0;
    // A 0.75 px step visits every phase of the pixel grid in quarters.
    for (double y = -1; y <= cam.height; y += 0.75) {
      for (double x = -1; x <= cam.width; x += 0.75) {
        const Eigen::Vector2d pixel(x, y);
        worst = std::max(worst, (cam.Project(cam.Unproject(pixel)) - pixel).norm());
      }
    }
    std::printf("%s: worst |Project(Unproject(p)) - p| %.3g px\n", rc.name.c_str(), worst);
    EXPECT_LT(worst, 1e-6) << rc.name;
  }
}

TEST(CalibrationCapturesTest, WritesImagesBoardAndTrueRig) {
  core::Progress::SetEnabled(false);
  const std::string dir = core::testing::TempDir("calib_captures");
  const CalibrationCaptureConfig c = SmallConfig();
  RenderCalibrationCaptures(c, dir, 2);
  EXPECT_TRUE(std::filesystem::exists(dir + "/left/000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/right/001.png"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/left/002.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/board.yaml"));
  const core::Rig rig = io::ReadRig(dir + "/rig_true.yaml");
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_NEAR(rig.cameras[1].camera.distortion[0], -0.18, 1e-12);
  EXPECT_NEAR(rig.cameras[1].cam_from_rig.CenterInA().x(), 0.12, 1e-9);
  EXPECT_EQ(io::ReadImage(dir + "/left/000.png").cols, 240);
}

}  // namespace
}  // namespace thirdeye::renderer
