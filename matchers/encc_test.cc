#include "matchers/encc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/disparity_ops.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/testing.h"
#include "io/middlebury.h"
#include "matchers/registry.h"
#include "matchers/test_util.h"

namespace thirdeye::matchers {
namespace {

// A smooth random texture (float), band-limited so that shifting it by a
// fraction of a pixel with bilinear-free resampling is well defined.
cv::Mat SmoothTexture(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0, 255);
  cv::Mat m(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) m.at<float>(y, x) = value(rng);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 1.2);
  cv::normalize(m, m, 10, 245, cv::NORM_MINMAX);
  return m;
}

// right(x) = left(x + shift) by cubic resampling, as 8-bit images.
void ShiftedPair(const cv::Mat& texture, double shift, cv::Mat* left, cv::Mat* right) {
  cv::Mat mx(texture.size(), CV_32FC1), my(texture.size(), CV_32FC1);
  for (int y = 0; y < texture.rows; ++y)
    for (int x = 0; x < texture.cols; ++x) {
      mx.at<float>(y, x) = static_cast<float>(x + shift);
      my.at<float>(y, x) = static_cast<float>(y);
    }
  cv::Mat shifted;
  cv::remap(texture, shifted, mx, my, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  texture.convertTo(*left, CV_8UC1);
  shifted.convertTo(*right, CV_8UC1);
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size();
  mb /= b.size();
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

TEST(EnccClosedForm, MatchesBruteForceMaximisationOverTheInterpolation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    // l is r_d and r_(d+1) mixed at a random t, plus noise.
    const int n = 25;
    std::vector<double> u(n), v(n), l(n);
    for (int i = 0; i < n; ++i) {
      u[i] = noise(rng);
      v[i] = 0.6 * u[i] + noise(rng);
    }
    const double t_true = std::uniform_real_distribution<double>(0.05, 0.95)(rng);
    for (int i = 0; i < n; ++i) l[i] = (1 - t_true) * u[i] + t_true * v[i] + 0.2 * noise(rng);
    const double rho = Correlation(l, u), rho1 = Correlation(l, v), a = Correlation(u, v);
    double su = 0, sv = 0, mu = 0, mv = 0;
    for (int i = 0; i < n; ++i) mu += u[i] / n, mv += v[i] / n;
    for (int i = 0; i < n; ++i) su += (u[i] - mu) * (u[i] - mu), sv += (v[i] - mv) * (v[i] - mv);
    const EnccStep step = EnccClosedForm(rho, rho1, a, std::sqrt(sv / su));
    double best = -2, best_t = 0;
    for (double t = -1; t <= 2; t += 1e-4) {
      std::vector<double> w(n);
      for (int i = 0; i < n; ++i) w[i] = (1 - t) * u[i] + t * v[i];
      const double c = Correlation(l, w);
      if (c > best) best = c, best_t = t;
    }
    EXPECT_NEAR(step.score, best, 1e-6) << trial;
    EXPECT_NEAR(step.t, best_t, 2e-3) << trial;
    EXPECT_GE(step.score, rho - 1e-12);
  }
}

TEST(EnccClosedForm, NegativeMaximumKeepsTheIntegerCorrelation) {
  // l anti-correlated with both windows: no positive match in between.
  const EnccStep step = EnccClosedForm(-0.5, -0.6, 0.8, 1.0);
  EXPECT_EQ(step.t, 0.0);
  EXPECT_EQ(step.score, -0.5);
}

TEST(EnccMatcher, RecoversSubpixelShiftsBetterThanIntegerSteps) {
  const cv::Mat texture = SmoothTexture(160, 80, 2);
  for (double shift : {6.0, 6.25, 6.5, 6.8}) {
    cv::Mat left, right;
    ShiftedPair(texture, shift, &left, &right);
    const cv::Mat d =
        MatcherRegistry::Global().Create("encc")->Match({left, right, 0, 16}).disparity;
    double sum = 0;
    int n = 0;
    for (int y = 8; y < d.rows - 8; ++y)
      for (int x = 24; x < d.cols - 8; ++x)
        if (!std::isnan(d.at<float>(y, x))) sum += std::abs(d.at<float>(y, x) - shift), ++n;
    ASSERT_GT(n, 0.9 * (d.rows - 16) * (d.cols - 32)) << shift;
    EXPECT_LT(sum / n, 0.08) << "mean abs error at shift " << shift;
  }
}

TEST(EnccMatcher, InvariantToGainAndBiasOfOneImage) {
  const cv::Mat texture = SmoothTexture(120, 60, 9);
  cv::Mat left, right;
  ShiftedPair(texture, 4.4, &left, &right);
  cv::Mat darker;
  right.convertTo(darker, CV_8UC1, 0.6, 20);
  const auto m = MatcherRegistry::Global().Create("encc");
  const cv::Mat a = m->Match({left, right, 0, 12}).disparity;
  const cv::Mat b = m->Match({left, darker, 0, 12}).disparity;
  int agree = 0, n = 0;
  for (int y = 8; y < a.rows - 8; ++y)
    for (int x = 20; x < a.cols - 8; ++x) {
      ++n;
      agree += std::abs(a.at<float>(y, x) - b.at<float>(y, x)) < 0.05f;
    }
  EXPECT_GT(agree, 0.95 * n);
}

TEST(EnccRegistry, RangeDeterminismAndOptions) {
  const cv::Mat texture = SmoothTexture(128, 96, 4);
  cv::Mat left, right;
  ShiftedPair(texture, 7, &left, &right);
  const auto m = MatcherRegistry::Global().Create("encc");
  cv::Mat one;
  {
    core::ThreadLimit limit(1);
    one = m->Match({left, right, 2, 20}).disparity;
  }
  const cv::Mat all = m->Match({left, right, 2, 20}).disparity;
  EXPECT_EQ(std::memcmp(one.data, all.data, one.total() * one.elemSize()), 0);
  for (int y = 0; y < all.rows; ++y)
    for (int x = 0; x < all.cols; ++x) {
      const float v = all.at<float>(y, x);
      EXPECT_TRUE(std::isnan(v) || (v >= 1.5f && v <= 20.5f));
    }
  EXPECT_THROW(MatcherRegistry::Global().Create("encc", {{"window", "8"}}), core::InputError);
  EXPECT_THROW(MatcherRegistry::Global().Create("encc", {{"rank_window", "4"}}), core::InputError);
}

// Ranks (off by default) still find a uniform shift, independently of the
// thread count.
TEST(EnccMatcher, RanksFindAUniformShift) {
  const cv::Mat texture = SmoothTexture(160, 80, 5);
  cv::Mat left, right;
  ShiftedPair(texture, 6, &left, &right);
  const auto m = MatcherRegistry::Global().Create("encc", {{"rank_window", "5"}});
  cv::Mat one;
  {
    core::ThreadLimit limit(1);
    one = m->Match({left, right, 0, 16}).disparity;
  }
  const cv::Mat all = m->Match({left, right, 0, 16}).disparity;
  EXPECT_EQ(std::memcmp(one.data, all.data, one.total() * one.elemSize()), 0);
  int good = 0, n = 0;
  for (int y = 8; y < all.rows - 8; ++y)
    for (int x = 24; x < all.cols - 8; ++x, ++n)
      good += std::abs(all.at<float>(y, x) - 6.0f) < 0.5f;
  EXPECT_GT(good, 0.9 * n);
}

// The paper's claim: the interpolated correlation and its closed-form step
// are more accurate at half a pixel than NCC with a parabola fit, both on
// luma. Checked for the paper's plain encc and for the shipped one (speckles
// removed), each against the study's plain ZNCC (ncc on luma, as it shipped
// before ranks: the 0.5 px target figures). ncc's shipped ranks are better
// at 0.5 px than either (README), so they are not the reference here.
TEST(EnccMiddlebury, BeatsNccAtHalfPixel) {
  THIRDEYE_REQUIRE_DATA(root, "middlebury/v2");
  struct Pair {
    const char* name;
    std::map<std::string, std::string> encc, ncc;
  };
  const std::map<std::string, std::string> plain_ncc = {{"rank_window", "0"},
                                                        {"speckle_size", "0"}};
  const std::vector<Pair> pairs = {
      {"plain", {{"speckle_size", "0"}}, plain_ncc},
      {"shipped", {}, plain_ncc},
  };
  for (const Pair& p : pairs) {
    const auto encc = MatcherRegistry::Global().Create("encc", p.encc);
    const auto ncc = MatcherRegistry::Global().Create("ncc", p.ncc);
    for (const char* scene : {"tsukuba", "venus", "teddy", "cones"}) {
      const io::TripletFrame f = io::OpenMiddleburyV2(root + "/" + scene)->LoadFrame(0);
      const MatchInput in{f.left, f.right, 0, f.max_disparity};
      cv::Mat e_map = encc->Match(in).disparity, c_map = ncc->Match(in).disparity;
      core::FillHolesByBackground(e_map);
      core::FillHolesByBackground(c_map);
      const double e = testing::BadNonocc(e_map, f, 0.5);
      const double c = testing::BadNonocc(c_map, f, 0.5);
      std::printf("%s %s: encc %.2f %% vs ncc %.2f %% bad > 0.5 px nonocc\n", p.name, scene, e, c);
      EXPECT_LT(e, c) << p.name << " " << scene;
    }
  }
}

}  // namespace
}  // namespace thirdeye::matchers
