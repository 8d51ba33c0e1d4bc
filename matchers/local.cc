#include "matchers/local.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <type_traits>
#include <vector>

#include "core/disparity_ops.h"
#include "core/error.h"
#include "core/image.h"
#include "core/parallel.h"
#include "matchers/blocks/rank_transform.h"
#include "matchers/blocks/subpixel.h"
#include "matchers/blocks/uniqueness.h"
#include "matchers/registry.h"

namespace thirdeye::matchers {

namespace {

// Table order is the order of `thirdeye list` and of the job keys.
const core::ParamTable<LocalMatcherOptions>& LocalParams() {
  using O = LocalMatcherOptions;
  static const auto table =
      core::ParamTable<O>()
          .Add(&O::window, "window", {1, 101, 2}, "side of the square aggregation window (odd)")
          .Add(&O::use_color, "use_color", "sum the cost over RGB instead of luma")
          .Add(&O::prefilter_cap, "prefilter_cap", {0, 127},
               "match the x-Sobel response clipped to +-cap instead of luma (0 = off)")
          .Add(&O::truncation, "truncation", {0, 255},
               "sad/ssd: clip each pixel's difference to this before summing or squaring (0 = "
               "off)")
          .Add(&O::census_width, "census_width", {3, 65, 2}, "census window width (odd)")
          .Add(&O::census_height, "census_height", {1, 65, 2},
               "census window height (odd; width*height <= 65)")
          .Add(&O::subpixel, "subpixel", "parabola fit through the costs at d-1, d, d+1")
          .Add(&O::lr_check, "lr_check",
               "invalidate pixels that fail the left-right consistency check")
          .Add(&O::lr_max_diff, "lr_max_diff", {0, 1000},
               "largest left-right disagreement kept, pixels")
          .Add(&O::uniqueness, "uniqueness", {0, 1000},
               "percent margin the best cost must keep over any non-adjacent disparity "
               "(0 = off)")
          .Add(&O::shiftable, "shiftable", {0, 50},
               "shiftable windows: best window centred within this many pixels in x and y "
               "(0 = centred windows only)")
          .Add(&O::texture, "texture", {0, 255},
               "leave pixels whose window's standard deviation of the matched signal (luma, "
               "the prefiltered response or ncc's ranks) is below this without estimate (0 = off)")
          .Add(&O::speckle_size, "speckle_size", {0, 1 << 20},
               "remove regions of similar disparity (|step| <= 1) smaller than this (0 = off)")
          .Add(&O::fill_holes, "fill_holes",
               "fill invalid pixels with the background (smaller) neighbouring disparity")
          .Add(&O::rank_window, "rank_window", {0, 11},
               "ncc: correlate the rank transform of luma over this odd window (3..11) "
               "instead of luma (0 = luma, the study's plain ZNCC)");
  return table;
}

// The parameters a cost does not use: they keep their defaults.
std::vector<std::string> UnusedParams(LocalCost cost) {
  switch (cost) {
    case LocalCost::kSad:
    case LocalCost::kSsd:
      return {"census_width", "census_height", "rank_window"};
    case LocalCost::kNcc:
      return {"use_color", "prefilter_cap", "truncation", "census_width", "census_height"};
    case LocalCost::kCensus:
      return {"use_color", "prefilter_cap", "truncation", "rank_window"};
  }
  return {};
}

}  // namespace

LocalMatcherOptions LocalDefaults(LocalCost cost) {
  LocalMatcherOptions o;
  o.cost = cost;
  if (cost == LocalCost::kNcc || cost == LocalCost::kCensus) o.window = 11;
  if (cost == LocalCost::kSsd) {
    // Squared costs: sad's 15 % margin on differences is 1.15^2 - 1 = 32 %
    // on their squares.
    o.uniqueness = 32;
    // Squares let a few outlying pixels (occlusions, specular spots) outweigh
    // the window; clipping each difference bounds them as sad's L1 does.
    // 20 (about 2/3 of the prefilter cap) was chosen on v2 and 2003 teddy
    // and cones, Books held out (README, "Every matcher beyond v2"). It also
    // keeps 9x9 window sums below 65535, the engine's fast 16-bit path.
    o.truncation = 20;
  }
  // NCC and census match luma itself: the Sobel prefilter applies to SAD/SSD only.
  if (cost == LocalCost::kNcc || cost == LocalCost::kCensus) o.prefilter_cap = 0;
  if (cost == LocalCost::kNcc) {
    // The ZNCC of raw luma lost to sad by 4-7 points on 2003 teddy and cones
    // (16.92 / 11.72 against 10.69 / 5.01): one high-contrast edge dominates
    // a window's correlation (object borders fatten), and on weak texture
    // it is matched at full weight. Ranks over 5x5 bound both. The window
    // (11), the rank window (5) and the speckle size (100) were chosen by
    // the mean over v2 and 2003 teddy and cones among rank windows 3 / 5 / 7,
    // windows 9 / 11 / 13 and speckle sizes 0 / 100 / 150 / 200; Books was
    // held out (README, "Every matcher beyond v2").
    o.rank_window = 5;
    o.speckle_size = 100;
  }
  return o;
}

std::string LocalMatcherOptions::Check() const {
  if (std::string why = LocalParams().Check(*this); !why.empty()) return why;
  if (cost == LocalCost::kCensus && census_width * census_height > 65)
    return "census window " + std::to_string(census_width) + "x" + std::to_string(census_height) +
           " holds more than 65 pixels (64 comparison bits)";
  if (use_color && (cost == LocalCost::kCensus || cost == LocalCost::kNcc))
    return "use_color applies to sad and ssd only";
  if (prefilter_cap > 0 && (cost == LocalCost::kCensus || cost == LocalCost::kNcc))
    return "prefilter_cap=" + std::to_string(prefilter_cap) + " applies to sad and ssd only";
  if (truncation > 0 && (cost == LocalCost::kCensus || cost == LocalCost::kNcc))
    return "truncation=" + std::to_string(truncation) + " applies to sad and ssd only";
  if (std::string why = RankWindowProblem(rank_window); !why.empty()) return why;
  if (rank_window > 0 && cost != LocalCost::kNcc)
    return "rank_window=" + std::to_string(rank_window) + " applies to ncc only";
  if (prefilter_cap > 0 && use_color)
    return "prefilter_cap=" + std::to_string(prefilter_cap) + " works on luma: set use_color=false";
  return "";
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// What the engine needs of a cost: the raw per-pixel term at disparity d for
// one row (exact integers, so running sums never drift), and a map from the
// window sum of that term to a cost to minimise.
class CostModel {
 public:
  CostModel(const LocalMatcherOptions& o, const cv::Mat& left, const cv::Mat& right)
      : opt_(o), w_(left.cols), h_(left.rows) {
    const int r = o.window / 2;
    n_ = static_cast<double>(o.window) * o.window;
    if (o.use_color) {
      cv::Mat l8, r8;
      left.depth() == CV_8U ? (void)(l8 = left) : left.convertTo(l8, CV_8U, 1.0 / 257);
      right.depth() == CV_8U ? (void)(r8 = right) : right.convertTo(r8, CV_8U, 1.0 / 257);
      if (l8.channels() == 1) {  // grey input: colour degenerates to luma
        left8_ = l8;
        right8_ = r8;
        channels_ = 1;
      } else {
        left8_ = l8;
        right8_ = r8;
        channels_ = 3;
      }
    } else if (o.rank_window > 0) {
      left8_ = RankTransform(core::ToLuma8(left), o.rank_window);
      right8_ = RankTransform(core::ToLuma8(right), o.rank_window);
    } else {
      left8_ = Prefilter(core::ToLuma8(left), o.prefilter_cap);
      right8_ = Prefilter(core::ToLuma8(right), o.prefilter_cap);
      channels_ = 1;
    }
    if (o.cost == LocalCost::kCensus) {
      census_l_ = Census(left8_);
      census_r_ = Census(right8_);
    }
    if (o.cost == LocalCost::kNcc || o.texture > 0) {
      const cv::Mat luma = channels_ == 1 ? left8_ : core::ToLuma8(left8_);
      if (o.cost == LocalCost::kNcc) win_sum_l_ = WindowSums(luma, r, &win_sq_l_);
      if (o.texture > 0) textureless_ = TexturelessMask(luma, r, o.texture);
    }
    if (o.cost == LocalCost::kNcc) win_sum_r_ = WindowSums(right8_, r, &win_sq_r_);
  }

  int width() const { return w_; }

  // Whether the window centred at (x, y) is too textureless to match.
  bool Textureless(int y, int x) const {
    return textureless_[static_cast<size_t>(y) * w_ + x] != 0;
  }
  int height() const { return h_; }

  // Largest value the raw term can take, bounding every column and window
  // sum (NCC's cross term is signed-free but only ever aggregated in int32).
  int MaxRawTerm() const {
    int level = opt_.prefilter_cap > 0 ? 2 * opt_.prefilter_cap : 255;
    if (opt_.truncation > 0) level = std::min(level, opt_.truncation);
    switch (opt_.cost) {
      case LocalCost::kSad:
        return channels_ * level;
      case LocalCost::kSsd:
        return channels_ * level * level;
      case LocalCost::kNcc:
        return 255 * 255;
      case LocalCost::kCensus:
        return opt_.census_width * opt_.census_height - 1;
    }
    return 0;
  }

  // col[x] += raw(y_in, x) - raw(y_out, x) (y_out < 0: add only), where raw
  // is the term between left (x, y) and right (max(x - d, 0), y). Fused so
  // that no raw row is stored; S is uint16_t when every sum fits (wrap-around
  // arithmetic is exact because the final sums are in range), else int32_t.
  template <typename S>
  void UpdateColumns(int y_in, int y_out, int d, S* col) const {
    switch (opt_.cost) {
      case LocalCost::kSad: {
        auto absdiff = [](uint8_t a, uint8_t b) -> uint8_t {
          return a > b ? static_cast<uint8_t>(a - b) : static_cast<uint8_t>(b - a);
        };
        if (opt_.truncation == 0) return UpdateDiff(y_in, y_out, d, col, absdiff);
        const uint8_t t = static_cast<uint8_t>(opt_.truncation);
        return UpdateDiff(y_in, y_out, d, col, [=](uint8_t a, uint8_t b) -> uint8_t {
          return std::min(absdiff(a, b), t);
        });
      }
      case LocalCost::kSsd: {
        if (opt_.truncation == 0)
          return UpdateDiff(y_in, y_out, d, col, [](int a, int b) { return (a - b) * (a - b); });
        const int t = opt_.truncation;
        return UpdateDiff(y_in, y_out, d, col, [t](int a, int b) {
          const int e = std::min(std::abs(a - b), t);
          return e * e;
        });
      }
      case LocalCost::kNcc:
        return UpdateDiff(y_in, y_out, d, col, [](int a, int b) { return a * b; });
      case LocalCost::kCensus: {
        const uint64_t* li = &census_l_[static_cast<size_t>(y_in) * w_];
        const uint64_t* ri = &census_r_[static_cast<size_t>(y_in) * w_];
        const uint64_t* lo = y_out < 0 ? nullptr : &census_l_[static_cast<size_t>(y_out) * w_];
        const uint64_t* ro = y_out < 0 ? nullptr : &census_r_[static_cast<size_t>(y_out) * w_];
        auto op = [](uint64_t a, uint64_t b) { return __builtin_popcountll(a ^ b); };
        return UpdateRow(li, ri, lo, ro, d, col, op);
      }
    }
  }

  // The same update with the disparity innermost, for the pixel engine:
  // col[x * stride + di] += raw(y_in, x, dmin + di) - raw(y_out, x, dmin + di)
  // for di in [0, nd) (y_out < 0: add only). Each pixel's nd terms then read
  // a contiguous run of a reversed right row, so the loop over di vectorises.
  void UpdateColumnsByPixel(int y_in, int y_out, int dmin, int nd, int stride,
                            uint16_t* col) const {
    switch (opt_.cost) {
      case LocalCost::kSad: {
        auto absdiff = [](uint8_t a, uint8_t b) -> uint8_t {
          return a > b ? static_cast<uint8_t>(a - b) : static_cast<uint8_t>(b - a);
        };
        if (opt_.truncation == 0)
          return UpdateDiffByPixel(y_in, y_out, dmin, nd, stride, col, absdiff);
        const uint8_t t = static_cast<uint8_t>(opt_.truncation);
        return UpdateDiffByPixel(
            y_in, y_out, dmin, nd, stride, col,
            [=](uint8_t a, uint8_t b) -> uint8_t { return std::min(absdiff(a, b), t); });
      }
      case LocalCost::kSsd: {
        if (opt_.truncation == 0)
          return UpdateDiffByPixel(y_in, y_out, dmin, nd, stride, col,
                                   [](int a, int b) { return (a - b) * (a - b); });
        const int t = opt_.truncation;
        return UpdateDiffByPixel(y_in, y_out, dmin, nd, stride, col, [t](int a, int b) {
          const int e = std::min(std::abs(a - b), t);
          return e * e;
        });
      }
      case LocalCost::kCensus: {
        auto row = [&](const std::vector<uint64_t>& c, int y) {
          return y < 0 ? nullptr : &c[static_cast<size_t>(y) * w_];
        };
        auto op = [](uint64_t a, uint64_t b) { return __builtin_popcountll(a ^ b); };
        thread_local std::vector<uint64_t> rev_in, rev_out;
        return UpdateRowByPixel(row(census_l_, y_in), row(census_r_, y_in), row(census_l_, y_out),
                                row(census_r_, y_out), 1, 0, dmin, nd, stride, col, op, rev_in,
                                rev_out);
      }
      case LocalCost::kNcc:
        break;
    }
    THIRDEYE_CHECK_MSG(false, "the pixel engine serves sad, ssd and shd only");
  }

  // Costs of row y at disparity d for x >= d from the window sums (x < d is
  // left to the caller).
  void FinalizeRow(int y, int d, const int32_t* sums, float* cost) const {
    if (opt_.cost != LocalCost::kNcc) {
      for (int x = 0; x < w_; ++x) cost[x] = static_cast<float>(sums[x]);
      return;
    }
    for (int x = std::min(d, w_); x < w_; ++x) cost[x] = Finalize(y, x, d, sums[x]);
  }

  // Cost to minimise from the window sum at (x, y) for disparity d.
  float Finalize(int y, int x, int d, int32_t sum) const {
    if (opt_.cost != LocalCost::kNcc) return static_cast<float>(sum);
    const size_t il = static_cast<size_t>(y) * w_ + x;
    const size_t ir = static_cast<size_t>(y) * w_ + (x - d);
    const double sl = win_sum_l_[il], sr = win_sum_r_[ir];
    const double vl = n_ * win_sq_l_[il] - sl * sl;
    const double vr = n_ * win_sq_r_[ir] - sr * sr;
    if (vl <= 0 || vr <= 0) return 1.0f;  // textureless window: no evidence
    // Clamped: at the right border the replicated columns make the window
    // statistics slightly inconsistent with the aggregated cross term.
    const double zncc = std::clamp((n_ * sum - sl * sr) / std::sqrt(vl * vr), -1.0, 1.0);
    return static_cast<float>(1.0 - zncc);
  }

 private:
  template <typename S, typename Op>
  void UpdateDiff(int y_in, int y_out, int d, S* col, Op op) const {
    const uint8_t* li = left8_.ptr<uint8_t>(y_in);
    const uint8_t* ri = right8_.ptr<uint8_t>(y_in);
    const uint8_t* lo = y_out < 0 ? nullptr : left8_.ptr<uint8_t>(y_out);
    const uint8_t* ro = y_out < 0 ? nullptr : right8_.ptr<uint8_t>(y_out);
    if (channels_ == 1) return UpdateRow(li, ri, lo, ro, d, col, op);
    const int c = channels_;
    for (int x = 0; x < w_; ++x) {
      const int xr = std::max(x - d, 0);
      int32_t s = 0;
      for (int k = 0; k < c; ++k) s += op(li[c * x + k], ri[c * xr + k]);
      if (lo)
        for (int k = 0; k < c; ++k) s -= op(lo[c * x + k], ro[c * xr + k]);
      col[x] = static_cast<S>(col[x] + s);
    }
  }

  // One channel: split at x = d (left of it the right image's first column
  // is replicated) so that the main loop is branch-free and vectorises.
  template <typename T, typename S, typename Op>
  void UpdateRow(const T* __restrict li, const T* __restrict ri, const T* __restrict lo,
                 const T* __restrict ro, int d, S* __restrict col, Op op) const {
    const int split = std::min(d, w_);
    if (lo == nullptr) {
      for (int x = 0; x < split; ++x) col[x] = static_cast<S>(col[x] + op(li[x], ri[0]));
      for (int x = split; x < w_; ++x) col[x] = static_cast<S>(col[x] + op(li[x], ri[x - d]));
      return;
    }
    for (int x = 0; x < split; ++x)
      col[x] = static_cast<S>(col[x] + op(li[x], ri[0]) - op(lo[x], ro[0]));
    for (int x = split; x < w_; ++x)
      col[x] = static_cast<S>(col[x] + op(li[x], ri[x - d]) - op(lo[x], ro[x - d]));
  }

  template <typename Op>
  void UpdateDiffByPixel(int y_in, int y_out, int dmin, int nd, int stride, uint16_t* col,
                         Op op) const {
    const uint8_t* li = left8_.ptr<uint8_t>(y_in);
    const uint8_t* ri = right8_.ptr<uint8_t>(y_in);
    const uint8_t* lo = y_out < 0 ? nullptr : left8_.ptr<uint8_t>(y_out);
    const uint8_t* ro = y_out < 0 ? nullptr : right8_.ptr<uint8_t>(y_out);
    thread_local std::vector<uint8_t> rev_in, rev_out;
    // Colour: one pass per channel; the uint16_t sums wrap exactly as the
    // per-pixel channel sum of the other engine does.
    for (int k = 0; k < channels_; ++k)
      UpdateRowByPixel(li, ri, lo, ro, channels_, k, dmin, nd, stride, col, op, rev_in, rev_out);
  }

  // rev[u] = right(max(w - 1 - u, 0)) for u in [0, w + dmax): right pixel
  // x - d (its first column replicated left of the image) is
  // rev[w - 1 - x + d], ascending in d.
  template <typename T>
  void ReverseRow(const T* right, int channels, int channel, int dmax, std::vector<T>& rev) const {
    rev.resize(static_cast<size_t>(w_) + dmax);
    for (int u = 0; u < w_ + dmax; ++u)
      rev[u] = right[static_cast<size_t>(channels) * std::max(w_ - 1 - u, 0) + channel];
  }

  // One channel of interleaved rows (`channels` values per pixel).
  template <typename T, typename Op>
  void UpdateRowByPixel(const T* li, const T* ri, const T* lo, const T* ro, int channels,
                        int channel, int dmin, int nd, int stride, uint16_t* col, Op op,
                        std::vector<T>& rev_in, std::vector<T>& rev_out) const {
    const int dmax = dmin + nd - 1;
    ReverseRow(ri, channels, channel, dmax, rev_in);
    if (lo) ReverseRow(ro, channels, channel, dmax, rev_out);
    for (int x = 0; x < w_; ++x) {
      uint16_t* __restrict c = col + static_cast<size_t>(x) * stride;
      const size_t u = static_cast<size_t>(w_ - 1 - x + dmin);
      const T l = li[static_cast<size_t>(channels) * x + channel];
      const T* __restrict r = rev_in.data() + u;
      if (lo == nullptr) {
        for (int di = 0; di < nd; ++di) c[di] = static_cast<uint16_t>(c[di] + op(l, r[di]));
        continue;
      }
      const T l_out = lo[static_cast<size_t>(channels) * x + channel];
      const T* __restrict r_out = rev_out.data() + u;
      for (int di = 0; di < nd; ++di)
        c[di] = static_cast<uint16_t>(c[di] + op(l, r[di]) - op(l_out, r_out[di]));
    }
  }

  // Horizontal Sobel response clipped to [-cap, cap] and offset into 0..2cap:
  // removes the intensity offset between the views and keeps strong edges
  // from dominating the window (as StereoBM's x-Sobel prefilter does).
  static cv::Mat Prefilter(const cv::Mat& luma, int cap) {
    if (cap <= 0) return luma;
    cv::Mat gx, clipped;
    cv::Sobel(luma, gx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
    cv::max(gx, -cap, gx);
    cv::min(gx, cap, gx);
    gx.convertTo(clipped, CV_8U, 1.0, cap);
    return clipped;
  }

  // Census transform: one bit per window pixel darker than the centre.
  std::vector<uint64_t> Census(const cv::Mat& img) const {
    const int rx = opt_.census_width / 2, ry = opt_.census_height / 2;
    cv::Mat padded;
    cv::copyMakeBorder(img, padded, ry, ry, rx, rx, cv::BORDER_REPLICATE);
    std::vector<uint64_t> out(static_cast<size_t>(w_) * h_);
    core::ParallelFor(
        0, h_,
        [&](int64_t yy) {
          const int y = static_cast<int>(yy);
          // One comparison per offset for the whole row (vectorises over x);
          // bits in raster order of the offsets, as one pixel at a time would.
          uint64_t* __restrict bits = &out[static_cast<size_t>(y) * w_];
          const uint8_t* __restrict centre = padded.ptr<uint8_t>(y + ry) + rx;
          for (int dy = -ry; dy <= ry; ++dy) {
            const uint8_t* __restrict row = padded.ptr<uint8_t>(y + ry + dy) + rx;
            for (int dx = -rx; dx <= rx; ++dx) {
              if (dx == 0 && dy == 0) continue;
              const uint8_t* __restrict nb = row + dx;
              for (int x = 0; x < w_; ++x)
                bits[x] = (bits[x] << 1) | static_cast<uint64_t>(nb[x] < centre[x]);
            }
          }
        },
        8);
    return out;
  }

  // 1 where the standard deviation of `img` over the window (replicated
  // borders) is below `threshold`. The window sums of I and I^2 are exact in
  // int32 (101^2 * 255^2 < 2^31) and running, so this costs O(1) per pixel.
  std::vector<uint8_t> TexturelessMask(const cv::Mat& img, int r, double threshold) const {
    cv::Mat padded;
    cv::copyMakeBorder(img, padded, r, r, r, r, cv::BORDER_REPLICATE);
    const int k = 2 * r + 1, pw = padded.cols;
    std::vector<uint8_t> mask(static_cast<size_t>(w_) * h_);
    std::vector<int32_t> cs(pw, 0), cq(pw, 0);  // column sums over the window's rows
    std::vector<int32_t> row_s(w_), row_q(w_);  // window sums along one row
    auto add_row = [&](int py, int sign) {
      const uint8_t* p = padded.ptr<uint8_t>(py);
      for (int x = 0; x < pw; ++x) {
        cs[x] += sign * p[x];
        cq[x] += sign * p[x] * p[x];
      }
    };
    for (int py = 0; py < k; ++py) add_row(py, 1);
    for (int y = 0; y < h_; ++y) {
      if (y > 0) {
        add_row(y + k - 1, 1);
        add_row(y - 1, -1);
      }
      int32_t s = 0, q = 0;
      for (int x = 0; x < k; ++x) {
        s += cs[x];
        q += cq[x];
      }
      for (int x = 0; x < w_; ++x) {
        row_s[x] = s;
        row_q[x] = q;
        if (x + 1 < w_) {
          s += cs[x + k] - cs[x];
          q += cq[x + k] - cq[x];
        }
      }
      // Apart from the running sums, so that the square roots vectorise.
      uint8_t* __restrict m = &mask[static_cast<size_t>(y) * w_];
      for (int x = 0; x < w_; ++x) {
        const double mean = row_s[x] / n_;
        const float sd = static_cast<float>(std::sqrt(std::max(0.0, row_q[x] / n_ - mean * mean)));
        m[x] = sd < threshold ? 1 : 0;
      }
    }
    return mask;
  }

  // Window sums of I and I^2 with replicated borders, as the engine aggregates.
  std::vector<double> WindowSums(const cv::Mat& img, int r, std::vector<double>* sq) const {
    cv::Mat padded, integral, integral_sq;
    cv::copyMakeBorder(img, padded, r, r, r, r, cv::BORDER_REPLICATE);
    cv::integral(padded, integral, integral_sq, CV_64F, CV_64F);
    std::vector<double> sum(static_cast<size_t>(w_) * h_);
    sq->resize(sum.size());
    const int k = 2 * r + 1;
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        auto box = [&](const cv::Mat& m) {
          return m.at<double>(y + k, x + k) - m.at<double>(y, x + k) - m.at<double>(y + k, x) +
                 m.at<double>(y, x);
        };
        sum[static_cast<size_t>(y) * w_ + x] = box(integral);
        (*sq)[static_cast<size_t>(y) * w_ + x] = box(integral_sq);
      }
    return sum;
  }

  LocalMatcherOptions opt_;
  int w_, h_, channels_ = 1;
  double n_ = 1;
  cv::Mat left8_, right8_;
  std::vector<uint64_t> census_l_, census_r_;
  std::vector<uint8_t> textureless_;
  std::vector<double> win_sum_l_, win_sq_l_, win_sum_r_, win_sq_r_;
};

// out[x] = in[x] + ... + in[x + win - 1] for x in [0, n), by the binary
// decomposition of win: O(log win) vectorised passes over the row instead of
// a serial running sum. `a` and `b` are scratch rows of n + win - 1 values.
template <typename S>
void BoxSumRow(const S* in, int n, int win, S* __restrict out, S* a, S* b) {
  // cur[x] = sum of in[x, x + len), valid for x < avail.
  const S* cur = in;
  int len = 1, offset = 0, avail = n + win - 1;
  bool first = true;
  while (true) {
    if (win & len) {
      const S* __restrict src = cur + offset;
      if (first)
        std::copy(src, src + n, out);
      else
        for (int x = 0; x < n; ++x) out[x] = static_cast<S>(out[x] + src[x]);
      first = false;
      offset += len;
    }
    if (2 * len > win) break;
    avail -= len;
    const S* __restrict c = cur;
    S* __restrict next = a;
    for (int x = 0; x < avail; ++x) next[x] = static_cast<S>(c[x] + c[x + len]);
    cur = a;
    std::swap(a, b);
    len *= 2;
  }
}

// The aggregation types of one run. Costs whose window sums fit below 65535
// run in uint16_t end to end (twice the SIMD lanes of int32/float, half the
// memory); 65535 is then the "no match" value, as +inf is for float costs.
// Integers and the floats they convert to compare alike, so both paths give
// the same disparities.
struct Narrow {
  using Sum = uint16_t;
  using Cost = uint16_t;
  using Index = uint16_t;
  static constexpr Cost kNone = 0xffff;
};
struct Wide {
  using Sum = int32_t;
  using Cost = float;
  using Index = int32_t;
  static constexpr Cost kNone = kInf;
};

// Working rows of one strip (see MatchStrip).
template <typename Types>
struct StripBuffers {
  std::vector<typename Types::Cost> agg, row_cost, vmin, best, second, rbest;
  std::vector<typename Types::Index> bd, rbd;
  std::vector<typename Types::Sum> colsum, padded, scratch_a, scratch_b;
  std::vector<int32_t> sums32;
};

// Winner-take-all over the aggregated costs of rows [y0, y1), writing the
// left disparity (with subpixel refinement) and the right image's integer
// disparity. Window sums are exact integers, so any strip partition gives
// identical results. Inner loops run over x, on restrict pointers, so that
// they vectorise.
template <typename Types>
void MatchStrip(const CostModel& model, const LocalMatcherOptions& opt, int dmin, int dmax, int y0,
                int y1, cv::Mat& left_disp, cv::Mat& right_disp) {
  using S = typename Types::Sum;
  using C = typename Types::Cost;
  using I = typename Types::Index;
  constexpr C kNone = Types::kNone;
  constexpr I kNoIndex = static_cast<I>(-1);
  constexpr bool kNarrow = std::is_same_v<Types, Narrow>;
  const int w = model.width(), h = model.height();
  const int r = opt.window / 2;
  const int win = 2 * r + 1;
  const int nd = dmax - dmin + 1;
  const int sh = opt.shiftable;
  const size_t plane = static_cast<size_t>(nd) * w;
  auto clamp_y = [h](int y) { return std::clamp(y, 0, h - 1); };
  // Rows whose aggregated costs are needed: the strip plus the shiftable halo.
  const int ylo = std::max(y0 - sh, 0), yhi = std::min(y1 + sh, h);
  const int ring = 2 * sh + 1;
  // Buffers live per thread across strips and calls: fresh multi-100 kB
  // vectors would be page-faulted in and zeroed on every strip.
  thread_local StripBuffers<Types> buf;
  buf.agg.resize(static_cast<size_t>(ring) * plane);
  auto agg_row = [&](int y, int di) {
    return &buf.agg[static_cast<size_t>(y % ring) * plane + static_cast<size_t>(di) * w];
  };
  std::vector<S>& colsum = buf.colsum;
  colsum.assign(plane, 0);
  for (auto* v : {&buf.padded, &buf.scratch_a, &buf.scratch_b}) v->resize(w + win - 1);
  buf.sums32.resize(w);
  for (int di = 0; di < nd; ++di) {
    S* col = &colsum[static_cast<size_t>(di) * w];
    for (int k = -r; k <= r; ++k) model.UpdateColumns(clamp_y(ylo + k), -1, dmin + di, col);
  }
  buf.row_cost.resize(sh > 0 ? plane : 0);
  for (auto* v : {&buf.best, &buf.second, &buf.rbest}) v->resize(w);
  buf.vmin.assign(w + 2 * sh, kNone);
  for (auto* v : {&buf.bd, &buf.rbd}) v->resize(w);
  std::vector<C>& row_cost = buf.row_cost;
  std::vector<C>& vmin = buf.vmin;
  std::vector<C>& best = buf.best;
  std::vector<C>& second = buf.second;
  std::vector<C>& rbest = buf.rbest;
  std::vector<I>& bd = buf.bd;
  std::vector<I>& rbd = buf.rbd;
  std::vector<S>& padded = buf.padded;
  std::vector<int32_t>& sums32 = buf.sums32;
  const float uniq = 1.0f + static_cast<float>(opt.uniqueness) / 100.0f;

  // Winner-take-all for both views, fed one disparity's cost row at a time
  // right after it is computed (while it is still in L1).
  auto wta_begin = [&] {
    std::fill(best.begin(), best.end(), kNone);
    std::fill(bd.begin(), bd.end(), kNoIndex);
    std::fill(rbest.begin(), rbest.end(), kNone);
    std::fill(rbd.begin(), rbd.end(), kNoIndex);
  };
  auto wta_update = [&](int di, const C* __restrict c) {
    C* __restrict bst = best.data();
    C* __restrict rbst = rbest.data();
    I* __restrict bdi = bd.data();
    I* __restrict rbdi = rbd.data();
    const I idx = static_cast<I>(di);
    for (int x = 0; x < w; ++x) {
      const bool better = c[x] < bst[x];
      bst[x] = better ? c[x] : bst[x];
      bdi[x] = better ? idx : bdi[x];
    }
    // Right pixel x sees left pixel x + d at disparity d.
    const int d = dmin + di;
    const C* __restrict cd = c + d;
    for (int x = 0; x + d < w; ++x) {
      const bool better = cd[x] < rbst[x];
      rbst[x] = better ? cd[x] : rbst[x];
      rbdi[x] = better ? idx : rbdi[x];
    }
  };

  // Disparity of row y from the aggregated rows around it (for centred
  // windows the winner-take-all has already run during aggregation).
  auto decide = [&](int y) {
    // Costs of row y, [d][x]: the aggregated row itself for centred windows.
    const C* costs = agg_row(y, 0);
    if (sh > 0) {
      wta_begin();
      for (int di = 0; di < nd; ++di) {
        const int d = dmin + di;
        C* __restrict cost = &row_cost[static_cast<size_t>(di) * w];
        // vm (padded by sh entries of kNone on both sides, neutral for min)
        // holds the vertical minimum over the rows within sh.
        C* __restrict vm = vmin.data() + sh;
        // Shiftable windows: the best of the windows centred within `sh`
        // pixels (a separable min filter), so a pixel near a depth edge can
        // use a window that does not straddle it.
        const int ya = std::max(y - sh, ylo), yb = std::min(y + sh, yhi - 1);
        {
          const C* __restrict p = agg_row(ya, di);
          const C* __restrict q = agg_row(std::min(ya + 1, yb), di);
          for (int x = 0; x < w; ++x) vm[x] = std::min(p[x], q[x]);
        }
        for (int yy = ya + 2; yy <= yb; ++yy) {
          const C* __restrict other = agg_row(yy, di);
          for (int x = 0; x < w; ++x) vm[x] = std::min(vm[x], other[x]);
        }
        {
          const C* __restrict lo = vm - 1;
          const C* __restrict hi = vm + 1;
          for (int x = 0; x < w; ++x) cost[x] = std::min(vm[x], std::min(lo[x], hi[x]));
        }
        for (int k = 2; k <= sh; ++k) {
          const C* __restrict lo = vm - k;
          const C* __restrict hi = vm + k;
          for (int x = 0; x < w; ++x) cost[x] = std::min(cost[x], std::min(lo[x], hi[x]));
        }
        // Pixels left of d have no match at d, whatever window they borrow.
        std::fill(cost, cost + std::min(d, w), kNone);
        wta_update(di, cost);
      }
      costs = row_cost.data();
    }
    const C* __restrict bst = best.data();
    const I* __restrict bdi = bd.data();
    const I* __restrict rbdi = rbd.data();
    C* __restrict sec = second.data();
    if (opt.uniqueness > 0) {
      std::fill(sec, sec + w, kNone);
      for (int di = 0; di < nd; ++di)
        BestApartRow(di, costs + static_cast<size_t>(di) * w, bdi, w, sec);
    }
    float* out = left_disp.ptr<float>(y);
    float* rout = right_disp.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      rout[x] = rbdi[x] != kNoIndex ? static_cast<float>(dmin + static_cast<int>(rbdi[x])) : kNaN;
      if (bdi[x] == kNoIndex || bst[x] == kNone) continue;
      const int bi = static_cast<int>(bdi[x]);
      const float b = static_cast<float>(bst[x]);
      if (opt.texture > 0 && model.Textureless(y, x)) continue;
      if (opt.uniqueness > 0 && sec[x] != kNone &&
          !PassesUniqueness(b, static_cast<float>(sec[x]), uniq))
        continue;
      float d = static_cast<float>(dmin + bi);
      if (opt.subpixel && bi > 0 && bi + 1 < nd) {
        const C cm = costs[static_cast<size_t>(bi - 1) * w + x];
        const C cp = costs[static_cast<size_t>(bi + 1) * w + x];
        if (cm != kNone && cp != kNone)
          d += ParabolaOffset(static_cast<float>(cm), b, static_cast<float>(cp));
      }
      out[x] = d;
    }
  };

  for (int y = ylo; y < yhi; ++y) {
    if (y > ylo)
      for (int di = 0; di < nd; ++di)
        model.UpdateColumns(clamp_y(y + r), clamp_y(y - r - 1), dmin + di,
                            &colsum[static_cast<size_t>(di) * w]);
    if (sh == 0) wta_begin();
    for (int di = 0; di < nd; ++di) {
      const int d = dmin + di;
      const S* col = &colsum[static_cast<size_t>(di) * w];
      C* cost = agg_row(y, di);
      // Window sums along the row, border columns replicated.
      std::fill(padded.begin(), padded.begin() + r, col[0]);
      std::copy(col, col + w, padded.begin() + r);
      std::fill(padded.begin() + r + w, padded.end(), col[w - 1]);
      if constexpr (kNarrow) {
        BoxSumRow(padded.data(), w, win, cost, buf.scratch_a.data(), buf.scratch_b.data());
      } else {
        BoxSumRow(padded.data(), w, win, sums32.data(), buf.scratch_a.data(), buf.scratch_b.data());
        model.FinalizeRow(y, d, sums32.data(), cost);
      }
      std::fill(cost, cost + std::min(d, w), kNone);
      if (sh == 0) wta_update(di, cost);
    }
    // Row y - sh now has all the aggregated rows its shiftable window needs.
    const int ready = y - sh;
    if (ready >= y0 && ready < y1) decide(ready);
  }
  // At the bottom of the image the last rows have a clipped halo.
  for (int y = std::max(y0, yhi - sh); y < y1; ++y) decide(y);
}

// Disparities per block of the pixel engine. Pixels' runs of nd costs are
// packed back to back (no padding, so the buffers are no larger than the
// plane engine's); the last block of a run reaches into the next pixel's
// lanes, which every decision masks out, and is written before that pixel's
// own values are (pixels go left to right), with one block of slack at the
// end of each row.
constexpr int kLaneBlock = 32;

// kLaneBlock consecutive disparities of one pixel as one vector (the
// GCC/Clang vector extension: one 512-bit register with AVX-512, two or four
// narrower ones otherwise, the same values either way). Unsigned arithmetic
// wraps modulo 2^16, as the engine's exact running sums require.
using Lanes = uint16_t __attribute__((vector_size(2 * kLaneBlock)));

inline void Load(Lanes& v, const uint16_t* p) { std::memcpy(&v, p, sizeof v); }
inline void Store(uint16_t* p, const Lanes& v) { std::memcpy(p, &v, sizeof v); }

// dst = the minimum over k < n (n >= 1) of src[k] + offset, over len lanes
// (a multiple of kLaneBlock).
inline void MinOfRows(const uint16_t* const* src, int n, size_t offset, int len, uint16_t* dst) {
  for (int i0 = 0; i0 < len; i0 += kLaneBlock) {
    Lanes acc, v;
    Load(acc, src[0] + offset + i0);
    for (int k = 1; k < n; ++k) {
      Load(v, src[k] + offset + i0);
      acc = v < acc ? v : acc;
    }
    Store(dst + i0, acc);
  }
}

// dst = the minimum over k < n (n >= 1) of src + k * step, over len lanes.
inline void MinOfStrided(const uint16_t* src, int n, int step, int len, uint16_t* dst) {
  for (int i0 = 0; i0 < len; i0 += kLaneBlock) {
    Lanes acc, v;
    Load(acc, src + i0);
    for (int k = 1; k < n; ++k) {
      Load(v, src + static_cast<size_t>(k) * step + i0);
      acc = v < acc ? v : acc;
    }
    Store(dst + i0, acc);
  }
}

inline void CopyLanes(const uint16_t* src, int len, uint16_t* dst) {
  for (int i0 = 0; i0 < len; i0 += kLaneBlock) {
    Lanes v;
    Load(v, src + i0);
    Store(dst + i0, v);
  }
}

// n values of `storage` starting on a 64-byte boundary: a vector block that
// straddles two cache lines costs two accesses, and where the heap happens
// to place a row would otherwise decide the speed.
inline uint16_t* Aligned64(std::vector<uint16_t>& storage, size_t n) {
  storage.resize(n + 32);
  const uintptr_t at = reinterpret_cast<uintptr_t>(storage.data());
  return storage.data() + ((64 - at % 64) % 64) / sizeof(uint16_t);
}

// Working rows of one strip of the pixel engine (see MatchStripByPixel).
struct ByPixelBuffers {
  std::vector<uint16_t> colsum, ring, window, run, cost, rbest, rindex;
};

// The pixel-by-pixel engine: sad, ssd and shd whenever every window sum fits below
// 65535. The same costs, winners and tie-breaks as MatchStrip, with the
// disparity innermost: each pixel's nd costs are contiguous uint16_t, so
// column sums, window sums (one add and one subtract per pixel as the window
// slides along the row), shiftable minima and both winner-take-alls are
// vector operations over disparities on data that stays in L1/L2, and no
// cost plane is written out between passes.
void MatchStripByPixel(const CostModel& model, const LocalMatcherOptions& opt, int dmin, int dmax,
                       int y0, int y1, cv::Mat& left_disp, cv::Mat& right_disp) {
  using C = uint16_t;
  constexpr C kNone = 0xffff;
  const int w = model.width(), h = model.height();
  const int r = opt.window / 2;
  const int nd = dmax - dmin + 1;
  const int sh = opt.shiftable;
  const int stride = nd;
  const int blocks_len = (nd + kLaneBlock - 1) / kLaneBlock * kLaneBlock;
  const size_t row_len = static_cast<size_t>(w) * stride + kLaneBlock;
  auto clamp_y = [h](int y) { return std::clamp(y, 0, h - 1); };
  const int ylo = std::max(y0 - sh, 0), yhi = std::min(y1 + sh, h);
  const int ring = 2 * sh + 1;
  thread_local ByPixelBuffers buf;
  C* const colsum = Aligned64(buf.colsum, row_len);
  std::fill(colsum, colsum + row_len, C{0});
  C* const ring_rows = Aligned64(buf.ring, sh > 0 ? static_cast<size_t>(ring) * row_len : 0);
  C* const window_row = Aligned64(buf.window, sh > 0 ? row_len : 0);
  C* const run = Aligned64(buf.run, blocks_len);
  C* const cost_row = Aligned64(buf.cost, blocks_len);
  // The right view's winners, reversed (entry w - 1 - x for right pixel x)
  // so that the right pixels one left pixel reaches are contiguous in d;
  // entries past w - 1 stand for right pixels left of the image and stay
  // unused.
  const size_t right_len = static_cast<size_t>(w) + dmin + blocks_len;
  C* const rbest = Aligned64(buf.rbest, right_len);
  C* const rindex = Aligned64(buf.rindex, right_len);
  for (int k = -r; k <= r; ++k)
    model.UpdateColumnsByPixel(clamp_y(ylo + k), -1, dmin, nd, stride, colsum);
  const float uniq = 1.0f + static_cast<float>(opt.uniqueness) / 100.0f;
  Lanes iota;
  for (int i = 0; i < kLaneBlock; ++i) iota[i] = static_cast<C>(i);

  // No match at d for pixels left of d: lanes di > x - dmin.
  auto mask_left_border = [&](int x, C* c) {
    if (x < dmax) std::fill(c + std::max(x - dmin + 1, 0), c + nd, kNone);
  };

  // Both winner-take-alls for pixel x of row y from its final costs c.
  auto decide_pixel = [&](int y, int x, const C* __restrict c) {
    // Right pixel x - d sees left pixel x at d; its candidates arrive in
    // increasing d, so strict < keeps the first minimum.
    const size_t at = static_cast<size_t>(w - 1 - x + dmin);
    C* rb = rbest + at;
    C* ri = rindex + at;
    for (int i0 = 0; i0 < stride; i0 += kLaneBlock) {
      Lanes cost, best, index;
      Load(cost, c + i0);
      Load(best, rb + i0);
      Load(index, ri + i0);
      const Lanes di = iota + static_cast<C>(i0);
      const auto better = (cost < best) & (di < static_cast<C>(nd));
      best = better ? cost : best;
      index = better ? di : index;
      Store(rb + i0, best);
      Store(ri + i0, index);
    }
    // The smallest (cost, index) key: the first minimum in increasing d.
    uint32_t key = 0xffffffffu;
    for (int di = 0; di < nd; ++di) {
      const uint32_t k = (static_cast<uint32_t>(c[di]) << 16) | static_cast<uint32_t>(di);
      key = k < key ? k : key;
    }
    // Decided without branches on the data (they would mispredict and stall
    // the pipelined pixels): every test is computed, the write is selected.
    const C b = static_cast<C>(key >> 16);
    const int bi = static_cast<int>(key & 0xffffu);
    bool keep = b != kNone;
    if (opt.texture > 0) keep &= !model.Textureless(y, x);
    if (opt.uniqueness > 0) {
      uint32_t sec = kNone;
      for (int di = 0; di < nd; ++di) {
        // Indices within one step of the winner (|di - bi| <= 1) are skipped.
        const uint32_t v = c[di] | (static_cast<unsigned>(di - bi + 1) <= 2u ? 0xffffu : 0u);
        sec = v < sec ? v : sec;
      }
      keep &=
          sec == kNone || PassesUniqueness(static_cast<float>(b), static_cast<float>(sec), uniq);
    }
    float d = static_cast<float>(dmin + bi);
    if (opt.subpixel) {
      // Neighbours read in range whatever bi is; used only when both exist.
      const C cm = c[std::max(bi - 1, 0)], cp = c[std::min(bi + 1, nd - 1)];
      const bool fit = bi > 0 && bi + 1 < nd && cm != kNone && cp != kNone;
      const float offset =
          ParabolaOffset(static_cast<float>(cm), static_cast<float>(b), static_cast<float>(cp));
      d += fit ? offset : 0.0f;
    }
    float& out = left_disp.ptr<float>(y)[x];
    out = keep ? d : out;
  };
  auto begin_row = [&] {
    std::fill(rbest, rbest + right_len, kNone);
    std::fill(rindex, rindex + right_len, kNone);
  };
  auto end_row = [&](int y) {
    float* rout = right_disp.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const C i = rindex[w - 1 - x];
      rout[x] = i != kNone ? static_cast<float>(dmin + i) : kNaN;
    }
  };

  // Window sums of the current row, pixel by pixel (borders replicated, as
  // MatchStrip pads): emit(x, sums), with x < d masked.
  auto window_sums = [&](auto&& emit) {
    std::fill(run, run + blocks_len, C{0});
    for (int k = -r; k <= r; ++k) {
      const C* c = colsum + static_cast<size_t>(std::clamp(k, 0, w - 1)) * stride;
      for (int i0 = 0; i0 < stride; i0 += kLaneBlock) {
        Lanes sum, add;
        Load(sum, run + i0);
        Load(add, c + i0);
        Store(run + i0, sum + add);
      }
    }
    for (int x = 0; x < w; ++x) {
      if (x < dmax) {
        C* masked = cost_row;
        CopyLanes(run, stride, masked);
        mask_left_border(x, masked);
        emit(x, static_cast<const C*>(masked));
      } else {
        emit(x, static_cast<const C*>(run));
      }
      if (x + 1 == w) break;
      const C* in = colsum + static_cast<size_t>(std::min(x + r + 1, w - 1)) * stride;
      const C* out = colsum + static_cast<size_t>(std::max(x - r, 0)) * stride;
      for (int i0 = 0; i0 < stride; i0 += kLaneBlock) {
        Lanes sum, add, sub;
        Load(sum, run + i0);
        Load(add, in + i0);
        Load(sub, out + i0);
        Store(run + i0, sum + add - sub);
      }
    }
  };

  // Shiftable windows: each row's window sums (window_row) are reduced to
  // their minimum over x within sh, kept in a ring of 2 sh + 1 rows; the
  // decided row then takes the minimum of those over the rows within sh.
  auto ring_row = [&](int y) { return ring_rows + static_cast<size_t>(y % ring) * row_len; };
  auto horizontal_min = [&](C* dst) {
    const C* row = window_row;
    for (int x = 0; x < w; ++x) {
      const int xa = std::max(x - sh, 0), xb = std::min(x + sh, w - 1);
      MinOfStrided(row + static_cast<size_t>(xa) * stride, xb - xa + 1, stride, stride,
                   dst + static_cast<size_t>(x) * stride);
    }
  };
  std::vector<const C*> rows(ring);
  auto decide_shiftable = [&](int y) {
    begin_row();
    const int ya = std::max(y - sh, ylo), yb = std::min(y + sh, yhi - 1);
    for (int yy = ya; yy <= yb; ++yy) rows[yy - ya] = ring_row(yy);
    C* c = cost_row;
    for (int x = 0; x < w; ++x) {
      MinOfRows(rows.data(), yb - ya + 1, static_cast<size_t>(x) * stride, stride, c);
      // Pixels left of d have no match at d, whatever window they borrow.
      mask_left_border(x, c);
      decide_pixel(y, x, c);
    }
    end_row(y);
  };

  for (int y = ylo; y < yhi; ++y) {
    if (y > ylo)
      model.UpdateColumnsByPixel(clamp_y(y + r), clamp_y(y - r - 1), dmin, nd, stride, colsum);
    if (sh == 0) {
      begin_row();
      window_sums([&](int x, const C* a) { decide_pixel(y, x, a); });
      end_row(y);
      continue;
    }
    window_sums([&](int x, const C* a) {
      CopyLanes(a, stride, window_row + static_cast<size_t>(x) * stride);
    });
    horizontal_min(ring_row(y));
    // Row y - sh now has all the rows its shiftable window needs.
    const int ready = y - sh;
    if (ready >= y0 && ready < y1) decide_shiftable(ready);
  }
  // At the bottom of the image the last rows have a clipped halo.
  if (sh > 0)
    for (int y = std::max(y0, yhi - sh); y < y1; ++y) decide_shiftable(y);
}

}  // namespace

LocalMatcher::LocalMatcher(const LocalMatcherOptions& options) : options_(options) {
  if (auto why = options_.Check(); !why.empty()) throw core::InputError(why);
}

namespace {

enum class EngineChoice { kFastest, kPlaneByPlane, kPixelByPixel };

void MatchBothByEngine(const LocalMatcherOptions& options, EngineChoice engine,
                       const MatchInput& in, cv::Mat* left, cv::Mat* right) {
  const CostModel model(options, in.left, in.right);
  *left = core::MakeInvalidDisparity(in.left.cols, in.left.rows);
  *right = core::MakeInvalidDisparity(in.left.cols, in.left.rows);
  // Every strip re-aggregates window and shiftable halos: one strip per
  // thread that may run (no halo at all on one thread), none shorter than
  // kMinStrip rows. Window sums are exact integers, so the partition does
  // not change the output.
  constexpr int kMinStrip = 32;
  const int rows = in.left.rows;
  const int threads = core::ActiveThreads();
  const int strip = std::max(kMinStrip, (rows + threads - 1) / threads);
  const int strips = (rows + strip - 1) / strip;
  const int nd = in.max_disparity - in.min_disparity + 1;
  const int64_t max_sum =
      static_cast<int64_t>(model.MaxRawTerm()) * options.window * options.window;
  const bool narrow =
      options.cost != LocalCost::kNcc && max_sum < Narrow::kNone && nd < Narrow::kNone;
  // The pixel engine works in blocks of kLaneBlock disparities: it beats the
  // plane engine when the blocks are full or many (one thread, sad on v2
  // teddy's images: 0.78x at 64 disparities, 0.63x at 96, 0.97x at 68) and
  // loses on short ranges that leave a block part-empty (2.2-2.4x at 16-24
  // disparities, 1.4-1.7x at 36-60; local_bench's BM_SadEngines).
  const bool by_pixel = nd % kLaneBlock == 0 || nd > 2 * kLaneBlock;
  const int dmin = in.min_disparity, dmax = in.max_disparity;
  core::ParallelFor(0, strips, [&](int64_t s) {
    const int y0 = static_cast<int>(s) * strip;
    const int y1 = std::min(y0 + strip, rows);
    if (!narrow)
      MatchStrip<Wide>(model, options, dmin, dmax, y0, y1, *left, *right);
    else if (engine == EngineChoice::kPixelByPixel ||
             (engine == EngineChoice::kFastest && by_pixel))
      MatchStripByPixel(model, options, dmin, dmax, y0, y1, *left, *right);
    else
      MatchStrip<Narrow>(model, options, dmin, dmax, y0, y1, *left, *right);
  });
}

}  // namespace

void LocalMatcher::MatchBoth(const MatchInput& in, cv::Mat* left, cv::Mat* right) const {
  MatchBothByEngine(options_, EngineChoice::kFastest, in, left, right);
}

void LocalMatcher::MatchBothWith(LocalMatcher::Engine engine, const MatchInput& in, cv::Mat* left,
                                 cv::Mat* right) const {
  MatchBothByEngine(
      options_,
      engine == Engine::kPixelByPixel ? EngineChoice::kPixelByPixel : EngineChoice::kPlaneByPlane,
      in, left, right);
}

MatchResult LocalMatcher::Match(const MatchInput& in) const {
  cv::Mat left, right;
  MatchBoth(in, &left, &right);
  if (options_.lr_check)
    core::LeftRightCheck(left, right, static_cast<float>(options_.lr_max_diff));
  if (options_.speckle_size > 0) core::RemoveSpeckles(left, options_.speckle_size, 1.0f);
  if (options_.fill_holes) core::FillHolesByBackground(left);
  MatchResult result;
  result.disparity = left;
  return result;
}

LocalMatcherOptions LocalMatcherOptionsFromParams(LocalCost cost, const core::ParamSet& p) {
  LocalMatcherOptions o = LocalDefaults(cost);
  LocalParams().Read(p, &o);
  return o;
}

namespace {

void RegisterLocal(MatcherRegistry& registry, const std::string& name, LocalCost cost,
                   const std::string& description, const std::string& reference) {
  registry.Register(TableMatcherInfo<LocalMatcher>(
      name, description, reference, true, LocalParams(), LocalDefaults(cost), UnusedParams(cost)));
}

}  // namespace

void RegisterLocalMatchers(MatcherRegistry& registry) {
  const std::string kTaxonomy = "Scharstein & Szeliski, IJCV 2002; the study's section 4.9";
  RegisterLocal(registry, "sad", LocalCost::kSad,
                "sum of absolute differences over a square window, winner-take-all", kTaxonomy);
  RegisterLocal(registry, "ssd", LocalCost::kSsd,
                "sum of squared differences over a square window, winner-take-all", kTaxonomy);
  RegisterLocal(registry, "ncc", LocalCost::kNcc,
                "zero-mean normalised cross-correlation of luma ranks over a square window "
                "(rank_window=0 speckle_size=0: of luma, the study's)",
                kTaxonomy + "; ranks: Zabih & Woodfill, ECCV 1994");
  RegisterLocal(registry, "shd", LocalCost::kCensus,
                "census transform matched by Hamming distance, aggregated over a square window",
                "Zabih & Woodfill, ECCV 1994 (census); the study's eq. 6");
}

}  // namespace thirdeye::matchers
