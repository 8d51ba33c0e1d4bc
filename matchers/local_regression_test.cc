// Bit-exactness guard for the local matcher engine: the disparity maps of
// sad/ssd/ncc/shd on a fixed synthetic triplet, for the shipped defaults and
// parameter sets that take the engine's other paths, must keep the hashes
// recorded with the straightforward implementation (commit b1a3daa plus the
// vectorised WTA). Speed work on local.cc may change how the sums are
// computed, never what they are.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>

#include "core/parallel.h"
#include "io/synthetic.h"
#include "matchers/local.h"
#include "matchers/registry.h"

namespace thirdeye::matchers {
namespace {

// FNV-1a over the float bits, with every NaN mapped to one pattern (NaN
// payloads are not part of the contract).
uint64_t HashDisparity(const cv::Mat& d) {
  uint64_t h = 1469598103934665603ull;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      float v = d.at<float>(y, x);
      if (std::isnan(v)) v = std::numeric_limits<float>::quiet_NaN();
      uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      for (int k = 0; k < 4; ++k) {
        h ^= (bits >> (8 * k)) & 0xffu;
        h *= 1099511628211ull;
      }
    }
  return h;
}

const io::TripletFrame& Scene() {
  static const io::TripletFrame f = [] {
    io::SyntheticTripletOptions o;
    o.width = 200;
    o.height = 120;
    o.focal_px = 300;
    o.noise_stddev = 2.0;
    return io::MakeSyntheticTriplet(o);
  }();
  return f;
}

struct Case {
  std::string matcher;
  std::map<std::string, std::string> params;
  int min_disparity;
  uint64_t expected;
};

std::string Describe(const Case& c) {
  std::string s = c.matcher + " min_disparity=" + std::to_string(c.min_disparity);
  for (const auto& [k, v] : c.params) s += " " + k + "=" + v;
  return s;
}

// ssd as it shipped before truncated differences were its default, with
// `params` on top.
std::map<std::string, std::string> OldSsd(std::map<std::string, std::string> params) {
  params.insert({{"window", "11"}, {"uniqueness", "15"}, {"truncation", "0"}});
  return params;
}

// ncc as it shipped before it correlated ranks (luma, no speckle removal),
// with `params` on top.
std::map<std::string, std::string> OldNcc(std::map<std::string, std::string> params) {
  params.insert({{"rank_window", "0"}, {"speckle_size", "0"}});
  return params;
}

// Parameter sets: shipped defaults; each extra off; other window sizes
// (including ones whose sums no longer fit 16 bits); a minimum disparity;
// colour, raw luma and other census shapes; post-processing.
const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
      {"sad", {}, 0, 0x31e13a5fe007d4full},
      {"sad", {{"shiftable", "0"}}, 0, 0xda28078761eb76e1ull},
      {"sad", {{"uniqueness", "0"}}, 0, 0xf71fb464ce42f3eaull},
      {"sad", {{"texture", "0"}}, 0, 0x31e13a5fe007d4full},
      {"sad", {{"texture", "12"}, {"prefilter_cap", "0"}}, 0, 0xf960e0d6324c86baull},
      {"sad",
       {{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}},
       0,
       0x2bcbfa141b57814aull},
      {"sad", {{"window", "5"}}, 0, 0x54c77bcf33c31f2aull},
      {"sad", {{"window", "1"}, {"shiftable", "0"}}, 0, 0x701df17db4ee6983ull},
      {"sad", {{"window", "17"}, {"prefilter_cap", "0"}}, 0, 0x73d819182f795821ull},
      {"sad", {}, 7, 0xcdd6dac07b048c29ull},
      {"sad", {{"use_color", "true"}, {"prefilter_cap", "0"}}, 0, 0x2f0f5ea0a151e90eull},
      {"sad",
       {{"use_color", "true"}, {"prefilter_cap", "0"}, {"window", "11"}},
       3,
       0xc7401e751b579017ull},
      {"sad", {{"prefilter_cap", "0"}}, 0, 0xf960e0d6324c86baull},
      {"sad", {{"subpixel", "false"}, {"lr_check", "false"}}, 0, 0x34f1eb012edf4320ull},
      {"sad", {{"speckle_size", "50"}, {"fill_holes", "true"}}, 0, 0xcab8eb3f0bcf28f6ull},
      {"sad", {{"shiftable", "4"}, {"uniqueness", "40"}}, 0, 0xa1443f852fbc18f8ull},
      // ssd's defaults before its truncation (window 11, uniqueness 15),
      // pinned so that the reference hashes still apply.
      {"ssd", OldSsd({}), 0, 0x63bf46040205948full},
      {"ssd", OldSsd({{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}}), 0,
       0xfc7eeea6dfe4bfe2ull},
      {"ssd", OldSsd({{"window", "5"}}), 4, 0x9f00e1b7fe4c1940ull},
      {"ssd", OldSsd({{"use_color", "true"}, {"prefilter_cap", "0"}}), 0, 0x94bcd7baddb6845cull},
      {"ssd", OldSsd({{"prefilter_cap", "0"}, {"window", "21"}}), 0, 0x9e2500ada4280256ull},
      // The shipped defaults (truncated differences), recorded when they were
      // introduced; TruncatedCostsMatchBruteForce checks that path exactly.
      {"ssd", {}, 0, 0xe81acb7d3f5a5f9eull},
      // ncc's defaults before ranks, pinned so that the reference hashes
      // still apply.
      {"ncc", OldNcc({}), 0, 0xfa2a9847afbc74c8ull},
      {"ncc", OldNcc({{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}}), 0,
       0x5ec716f5f29bd95cull},
      {"ncc", OldNcc({{"window", "5"}}), 5, 0xf60eed400356d22aull},
      {"ncc", OldNcc({{"uniqueness", "0"}}), 0, 0xbdda0fd9e090d0f7ull},
      {"ncc", OldNcc({{"texture", "12"}}), 0, 0xfa2a9847afbc74c8ull},
      // The shipped defaults (ranks over 5x5, speckles removed), recorded
      // when they were introduced; RankTransform's test checks the ranks
      // against their definition.
      {"ncc", {}, 0, 0x5a3bf096bc0ca1a4ull},
      {"ncc", {{"rank_window", "3"}, {"speckle_size", "0"}}, 4, 0x20a034d28cbac655ull},
      {"shd", {}, 0, 0x22d4d2d1d749e3b8ull},
      {"shd",
       {{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}},
       0,
       0xda073839342a2306ull},
      {"shd", {{"window", "9"}, {"shiftable", "0"}}, 0, 0xc8c240127304186ull},
      {"shd",
       {{"window", "5"}, {"census_width", "5"}, {"census_height", "5"}},
       6,
       0x5187ce04fa3eeec5ull},
      {"shd",
       {{"window", "25"}, {"census_width", "13"}, {"census_height", "5"}},
       0,
       0xd29507f97462cce0ull},
      {"shd", {{"texture", "12"}}, 0, 0x22d4d2d1d749e3b8ull},
  };
  return cases;
}

TEST(LocalRegression, DisparityMapsAreBitIdenticalToTheReference) {
  const io::TripletFrame& f = Scene();
  ASSERT_GE(f.max_disparity, 12);
  for (const Case& c : Cases()) {
    auto m = MatcherRegistry::Global().Create(c.matcher, c.params);
    const MatchInput in{f.left, f.right, c.min_disparity, f.max_disparity};
    const uint64_t got = HashDisparity(m->Match(in).disparity);
    EXPECT_EQ(got, c.expected) << Describe(c) << ": got 0x" << std::hex << got;
  }
}

// The raw maps of both views (before the left-right check) for the defaults.
TEST(LocalRegression, BothRawMapsAreBitIdenticalToTheReference) {
  const io::TripletFrame& f = Scene();
  const std::map<std::string, std::pair<uint64_t, uint64_t>> expected = {
      {"sad", {0xd6627e2b55c226d8ull, 0xcacda82f2318649aull}},
      {"ssd", {0x2a0bc0e0293821d6ull, 0x6ea1391e3bbb27eaull}},
      {"ncc", {0x4d747bb61f677d72ull, 0x7c47d5a4c0e82465ull}},
      {"shd", {0x286eaebf6e3d7bcull, 0x98dd13dd59a01843ull}},
  };
  for (const auto& [name, hashes] : expected) {
    core::ParamSet params = MatcherRegistry::Global().Params(name);
    if (name == "ssd")
      for (const auto& [key, value] : OldSsd({})) params.Set(key, value);
    if (name == "ncc")
      for (const auto& [key, value] : OldNcc({})) params.Set(key, value);
    const LocalCost cost = name == "sad"   ? LocalCost::kSad
                           : name == "ssd" ? LocalCost::kSsd
                           : name == "ncc" ? LocalCost::kNcc
                                           : LocalCost::kCensus;
    const LocalMatcher m(LocalMatcherOptionsFromParams(cost, params));
    cv::Mat left, right;
    m.MatchBoth({f.left, f.right, 0, f.max_disparity}, &left, &right);
    EXPECT_EQ(HashDisparity(left), hashes.first)
        << name << " left: got 0x" << std::hex << HashDisparity(left);
    EXPECT_EQ(HashDisparity(right), hashes.second)
        << name << " right: got 0x" << std::hex << HashDisparity(right);
  }
}

// The pixel-by-pixel engine that MatchBoth runs for 16-bit window sums
// against the plane-by-plane one, on random images with flat patches (for
// the texture and uniqueness tests), for every cost it serves and the
// options that take its other paths: both maps bit for bit.
TEST(LocalRegression, PixelEngineMatchesPlaneEngineOnRandomImages) {
  cv::RNG rng(20261218);
  struct Options {
    std::string matcher;
    LocalCost cost;
    std::map<std::string, std::string> params;
  };
  const std::vector<Options> options = {
      {"sad", LocalCost::kSad, {}},
      {"sad", LocalCost::kSad, {{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}}},
      {"sad", LocalCost::kSad, {{"window", "3"}, {"shiftable", "5"}, {"texture", "6"}}},
      {"sad",
       LocalCost::kSad,
       {{"use_color", "true"}, {"prefilter_cap", "0"}, {"truncation", "40"}}},
      {"ssd", LocalCost::kSsd, {}},
      {"ssd", LocalCost::kSsd, {{"window", "5"}, {"shiftable", "1"}, {"subpixel", "false"}}},
      {"shd", LocalCost::kCensus, {}},
      {"shd", LocalCost::kCensus, {{"window", "7"}, {"census_width", "5"}, {"census_height", "3"}}},
  };
  for (int trial = 0; trial < 3; ++trial) {
    // Odd sizes, and ranges on both sides of the 32-disparity lane block.
    const int w = 67 + 31 * trial, h = 41 + 7 * trial;
    const int dmin = 3 * trial, dmax = dmin + 20 + 17 * trial;
    // Two fronto-parallel layers (a near square over the background) seen
    // with noise, and one flat patch.
    cv::Mat left(h, w, CV_8UC3), right(h, w, CV_8UC3), noise(h, w, CV_16SC3);
    rng.fill(left, cv::RNG::UNIFORM, 0, 256);
    left(cv::Rect(w / 5, h / 2, w / 6, h / 3)).setTo(cv::Scalar(90, 90, 90));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool near = x > w / 2 && x < 3 * w / 4 && y > h / 4 && y < 3 * h / 4;
        const int d = near ? dmax - 2 : dmin + 4;
        right.at<cv::Vec3b>(y, x) = left.at<cv::Vec3b>(y, std::min(x + d, w - 1));
      }
    rng.fill(noise, cv::RNG::NORMAL, 0, 6);
    cv::add(right, noise, right, cv::noArray(), CV_8UC3);
    for (const Options& o : options) {
      core::ParamSet params = MatcherRegistry::Global().Params(o.matcher);
      for (const auto& [k, v] : o.params) params.Set(k, v);
      const LocalMatcher m(LocalMatcherOptionsFromParams(o.cost, params));
      const MatchInput in{left, right, dmin, dmax};
      cv::Mat fast_left, fast_right, plane_left, plane_right;
      m.MatchBothWith(LocalMatcher::Engine::kPixelByPixel, in, &fast_left, &fast_right);
      m.MatchBothWith(LocalMatcher::Engine::kPlaneByPlane, in, &plane_left, &plane_right);
      std::string what = "trial " + std::to_string(trial) + ", " + o.matcher;
      for (const auto& [k, v] : o.params) what += " " + k + "=" + v;
      EXPECT_GT(cv::countNonZero(fast_left == fast_left), w * h / 4) << what;
      EXPECT_EQ(HashDisparity(fast_left), HashDisparity(plane_left)) << what << ", left";
      EXPECT_EQ(HashDisparity(fast_right), HashDisparity(plane_right)) << what << ", right";
    }
  }
}

}  // namespace
}  // namespace thirdeye::matchers
