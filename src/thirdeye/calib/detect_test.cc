#include "thirdeye/calib/detect.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "thirdeye/calib/sources.h"
#include "thirdeye/core/error.h"
#include "thirdeye/core/testing.h"

namespace thirdeye::calib {
namespace {

// A chessboard with (cols+1) x (rows+1) squares, seen through a mild perspective.
cv::Mat DrawBoard(int cols, int rows, bool dark_first) {
  const int sq = 40, margin = 60;
  const int w = (cols + 1) * sq + 2 * margin, h = (rows + 1) * sq + 2 * margin;
  cv::Mat flat(h, w, CV_8UC1, cv::Scalar(235));
  for (int i = 0; i <= rows; ++i) {
    for (int j = 0; j <= cols; ++j) {
      if (((i + j) % 2 == 0) == dark_first) {
        cv::rectangle(flat, {margin + j * sq, margin + i * sq, sq, sq}, cv::Scalar(25), cv::FILLED);
      }
    }
  }
  const std::vector<cv::Point2f> src = {{0, 0}, {float(w), 0}, {float(w), float(h)}, {0, float(h)}};
  const std::vector<cv::Point2f> dst = {
      {30, 20}, {float(w) + 10, 50}, {float(w) - 20, float(h) + 5}, {10, float(h) - 30}};
  cv::Mat warped;
  cv::warpPerspective(flat, warped, cv::getPerspectiveTransform(src, dst), {w + 40, h + 40},
                      cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(235));
  cv::GaussianBlur(warped, warped, {3, 3}, 0.8);
  return warped;
}

TEST(DetectBoard, OrderFollowsTheBoardNotTheImageUnderHalfTurns) {
  BoardSpec board;  // 9x6: a half turn swaps the corner colours
  const cv::Mat image = DrawBoard(9, 6, true);
  cv::Mat turned;
  cv::rotate(image, turned, cv::ROTATE_180);
  const Detection a = DetectBoard(image, board, {});
  const Detection b = DetectBoard(turned, board, {});
  ASSERT_TRUE(a.found) << a.reason;
  ASSERT_TRUE(b.found) << b.reason;
  for (int k = 0; k < board.NumPoints(); ++k) {
    const cv::Point2f expected(image.cols - 1 - a.points[k].x, image.rows - 1 - a.points[k].y);
    EXPECT_LT(cv::norm(b.points[k] - expected), 0.3) << "corner " << k;
  }
  EXPECT_GT(a.sharpness_px, 0);
}

TEST(DetectBoard, ColourAmbiguousBoardsStartTopLeft) {
  BoardSpec board;
  board.cols = 8;  // 9x7 squares: a half turn maps the colours onto themselves
  board.rows = 6;
  cv::Mat turned;
  cv::rotate(DrawBoard(8, 6, true), turned, cv::ROTATE_180);
  const Detection d = DetectBoard(turned, board, {});
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_LT(d.points.front().x + d.points.front().y, d.points.back().x + d.points.back().y);
}

TEST(BoardSpec, ParsesSizesAndRejectsBadOnes) {
  BoardSpec b;
  ParseBoardSize("12x8", b);
  EXPECT_EQ(b.cols, 12);
  EXPECT_EQ(b.rows, 8);
  EXPECT_THROW(ParseBoardSize("12by8", b), InputError);
  EXPECT_THROW(ParseBoardSize("1x8", b), InputError);
  EXPECT_THROW(ParsePatternKind("charuco"), InputError);
  b.kind = PatternKind::kAsymmetricCircles;
  b.cols = 4;
  b.rows = 3;
  b.square_m = 0.02;
  const auto pts = b.ObjectPoints();
  // OpenCV's asymmetric layout: ((2j + i % 2) s, i s).
  EXPECT_FLOAT_EQ(pts[4 + 1].x, 0.06f);
  EXPECT_FLOAT_EQ(pts[4 + 1].y, 0.02f);
}

TEST(FrameKey, IsTheWildcardPart) {
  EXPECT_EQ(FrameKeyFromGlob("/d/left*.jpg", "/d/left07.jpg"), "07");
  EXPECT_EQ(FrameKeyFromGlob("cam0/*.png", "cam0/000012.png"), "000012");
  EXPECT_EQ(FrameKeyFromGlob("x.png", "x.png"), "x.png");
}

TEST(PointFiles, ReadsOpenCVFileStorageFrames) {
  const std::string dir = testing::TempDir("calib_points");
  const std::string path = dir + "/cam.json";
  std::ofstream(path)
      << R"({ "frame_3": { "type_id": "opencv-matrix", "rows": 4, "cols": 1, "dt": "f",
      "data": [ 1.5, 2.5, 3.5, 4.5 ] },
    "frame_10": { "type_id": "opencv-matrix", "rows": 4, "cols": 1, "dt": "f",
      "data": [ 5, 6, 7, 8 ] } })";
  const auto frames = ReadOpenCVPointsFile(path, 2);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_FLOAT_EQ(frames.at("3")[1].x, 3.5f);
  EXPECT_FLOAT_EQ(frames.at("10")[1].y, 8.f);
  try {
    ReadOpenCVPointsFile(path, 3);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(e.location().key == "frame_3" || e.location().key == "frame_10")
        << e.location().key;
  }
  // The same in OpenCV's YAML, with its non-standard directive; XML is refused
  // by name (OpenCV's XML parser crashes on malformed files).
  const std::string yml = dir + "/cam.yml";
  std::ofstream(yml) << "%YAML:1.0\n---\nframe_3: !!opencv-matrix\n   rows: 4\n   cols: 1\n"
                        "   dt: f\n   data: [ 1.5, 2.5, 3.5, 4.5 ]\nframe_4: [ 1, 2, 3, 4 ]\n";
  const auto from_yaml = ReadOpenCVPointsFile(yml, 2);
  ASSERT_EQ(from_yaml.size(), 2u);
  EXPECT_FLOAT_EQ(from_yaml.at("3")[1].x, 3.5f);
  EXPECT_FLOAT_EQ(from_yaml.at("4")[1].y, 4.f);
  std::ofstream(dir + "/bad.yml") << "%YAML:1.0\n---\nframe_1: {rows: 4, cols: 9, data: [1, 2]}\n";
  EXPECT_THROW(ReadOpenCVPointsFile(dir + "/bad.yml", 2), InputError);
  std::ofstream(dir + "/cam.xml") << "<?xml version=\"1.0\"?>\n<opencv_storage></opencv_storage>\n";
  try {
    ReadOpenCVPointsFile(dir + "/cam.xml", 2);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("XML"), std::string::npos) << e.what();
  }
}

TEST(PointFiles, ReadsCornersVnlWithMissingPointsAndBoards) {
  const std::string dir = testing::TempDir("calib_vnl");
  const std::string path = dir + "/corners.vnl";
  std::ofstream(path) << "# filename x y level\n"
                         "frame001-cam0.jpg 10 20 0\n"
                         "frame001-cam0.jpg 11 21 -\n"
                         "frame001-cam1.jpg 30 40 0\n"
                         "frame001-cam1.jpg 31 41 1\n"
                         "frame002-cam0.jpg - - -\n";
  const auto cam0 = ReadCornersVnl(path, "frame*-cam0.jpg", 2);
  ASSERT_EQ(cam0.size(), 1u);
  EXPECT_FLOAT_EQ(cam0.at("001")[0].x, 10.f);
  EXPECT_TRUE(std::isnan(cam0.at("001")[1].x));  // level "-": not detected
  const auto cam1 = ReadCornersVnl(path, "frame*-cam1.jpg", 2);
  EXPECT_FLOAT_EQ(cam1.at("001")[1].y, 41.f);
  EXPECT_THROW(ReadCornersVnl(path, "", 3), InputError);  // 2 rows for a 3-point board
}

TEST(Sources, PointsNeedAnImageSize) {
  CameraSource s{"cam", "", "points.json", "", {}};
  EXPECT_NE(s.Check().find("image size"), std::string::npos);
}

// The left camera sees the board, the right one never does: the error names
// the right camera, the board looked for and its files with the reasons.
TEST(Sources, BoardFoundInNoImageNamesTheCameraAndItsFiles) {
  const std::string dir = testing::TempDir("calib_board_not_found");
  const cv::Mat board = DrawBoard(9, 6, true);
  for (int i = 0; i < 3; ++i) {
    const std::string key = std::to_string(i);
    cv::imwrite(dir + "/left" + key + ".png", board);
    cv::imwrite(dir + "/right" + key + ".png", cv::Mat(120, 160, CV_8UC1, cv::Scalar(90 + i)));
  }
  try {
    LoadObservations(
        {{"left", dir + "/left*.png", "", "", {}}, {"right", dir + "/right*.png", "", "", {}}},
        BoardSpec{}, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("camera 'right'"), std::string::npos) << what;
    EXPECT_NE(what.find("9x6 chessboard"), std::string::npos) << what;
    EXPECT_NE(what.find("3 image(s)"), std::string::npos) << what;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NE(what.find(dir + "/right" + std::to_string(i) + ".png"), std::string::npos) << what;
    }
    EXPECT_EQ(what.find("left0.png"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace thirdeye::calib
