#include "matchers/blocks/rank_transform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "core/error.h"

namespace thirdeye::matchers {
namespace {

// The definition, pixel by pixel.
int BruteRank(const cv::Mat& img, int y, int x, int side) {
  const int r = side / 2;
  const int c = img.at<uint8_t>(y, x);
  int rank = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dy == 0 && dx == 0) continue;
      const int v =
          img.at<uint8_t>(std::clamp(y + dy, 0, img.rows - 1), std::clamp(x + dx, 0, img.cols - 1));
      rank += v < c ? 2 : v == c ? 1 : 0;
    }
  return rank;
}

TEST(RankTransform, MatchesTheDefinitionIncludingBordersAndTies) {
  std::mt19937 rng(7);
  // Few levels, so that ties are common.
  std::uniform_int_distribution<int> level(0, 5);
  cv::Mat img(13, 17, CV_8U);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<uint8_t>(y, x) = static_cast<uint8_t>(40 * level(rng));
  for (int side : {3, 5, 11}) {
    const cv::Mat rank = RankTransform(img, side);
    ASSERT_EQ(rank.type(), CV_8U);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        ASSERT_EQ(rank.at<uint8_t>(y, x), BruteRank(img, y, x, side))
            << "side " << side << " at " << x << "," << y;
  }
}

TEST(RankTransform, FlatPatchIsTheMiddleValueAndMonotoneChangesDoNotMatter) {
  const cv::Mat flat(9, 9, CV_8U, cv::Scalar(77));
  const cv::Mat rank = RankTransform(flat, 5);
  EXPECT_EQ(cv::countNonZero(rank != 24), 0);  // 24 = side^2 - 1
  cv::Mat img(9, 12, CV_8U);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<uint8_t>(y, x) = static_cast<uint8_t>((x * 7 + y * 13) % 50);
  cv::Mat brighter = img * 3 + 20;  // monotone: 3 v + 20 <= 170
  EXPECT_EQ(cv::countNonZero(RankTransform(img, 5) != RankTransform(brighter, 5)), 0);
}

TEST(RankTransform, RejectsBadWindowsAndImages) {
  const cv::Mat img(5, 5, CV_8U, cv::Scalar(1));
  EXPECT_THROW(RankTransform(img, 4), core::InputError);
  EXPECT_THROW(RankTransform(img, 13), core::InputError);
  EXPECT_THROW(RankTransform(cv::Mat(5, 5, CV_8UC3), 5), core::InputError);
  EXPECT_EQ(RankWindowProblem(0), "");
  EXPECT_EQ(RankWindowProblem(5), "");
  EXPECT_NE(RankWindowProblem(1).find("rank_window=1"), std::string::npos);
  EXPECT_NE(RankWindowProblem(4), "");
}

}  // namespace
}  // namespace thirdeye::matchers
