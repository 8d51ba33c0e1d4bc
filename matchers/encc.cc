#include "matchers/encc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/disparity_ops.h"
#include "core/error.h"
#include "core/image.h"
#include "core/parallel.h"
#include "matchers/blocks/rank_transform.h"
#include "matchers/blocks/uniqueness.h"
#include "matchers/blocks/winner_take_all.h"
#include "matchers/registry.h"

namespace thirdeye::matchers {

namespace {

const core::ParamTable<EnccOptions>& EnccParams() {
  using O = EnccOptions;
  static const auto table =
      core::ParamTable<O>()
          .Add(&O::window, "window", {3, 101, 2}, "side of the square correlation window (odd)")
          .Add(&O::prefilter_sigma, "prefilter_sigma", {0, 10},
               "Gaussian pre-smoothing of both images, pixels (0 = off)")
          .Add(&O::subpixel, "subpixel", "apply the closed-form subpixel step")
          .Add(&O::max_step, "max_step", {0.01, 10},
               "subpixel steps of at least this magnitude are not applied, pixels")
          .Add(&O::uniqueness, "uniqueness", {0, 1000},
               "percent margin of the best score's distance to 1 over any non-adjacent "
               "disparity (0 = off)")
          .Add(&O::lr_check, "lr_check", "invalidate pixels failing the left-right check")
          .Add(&O::lr_max_diff, "lr_max_diff", {0, 1000}, "largest left-right disagreement kept")
          .Add(&O::speckle_size, "speckle_size", {0, 1 << 20},
               "remove regions of similar disparity (|step| <= 1) smaller than this (0 = off, "
               "the paper's)")
          .Add(&O::rank_window, "rank_window", {0, 11},
               "correlate the rank transform of luma over this odd window (3..11) instead of "
               "luma (0 = luma, the paper's)");
  return table;
}

}  // namespace

std::string EnccOptions::Check() const {
  if (std::string why = EnccParams().Check(*this); !why.empty()) return why;
  if (std::string why = RankWindowProblem(rank_window); !why.empty()) return why;
  return "";
}

EnccStep EnccClosedForm(double rho, double rho1, double a, double lambda) {
  // Correlation of l with (1 - t) r_d + t r_(d+1) is maximal where the
  // combination points along the projection of l onto span(r_d, r_(d+1)):
  // coefficients proportional to (rho - a rho1, rho1 - a rho).
  const double num = rho1 - a * rho;
  const double den = lambda * (rho - a * rho1) + num;
  const double gram = 1 - a * a;
  if (!(den > 0) || !(gram > 1e-9)) return {rho, 0.0};  // the maximum is not a positive match
  const double score2 = (rho * rho + rho1 * rho1 - 2 * a * rho * rho1) / gram;
  return {std::sqrt(std::max(score2, 0.0)), num / den};
}

EnccMatcher::EnccMatcher(const EnccOptions& options) : options_(options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw core::InputError("encc: " + problem);
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat WindowSums(const cv::Mat& m, int window) {
  cv::Mat out;
  cv::boxFilter(m, out, CV_64F, cv::Size(window, window), cv::Point(-1, -1), false,
                cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

MatchResult EnccMatcher::Match(const MatchInput& in) const {
  ValidateMatchInput(in);
  const EnccOptions& opt = options_;
  const int width = in.left.cols, height = in.left.rows;
  const int dmin = in.min_disparity, dmax = in.max_disparity, nd = dmax - dmin + 1;
  const int h = opt.window / 2;
  const double n = static_cast<double>(opt.window) * opt.window;
  // Below this sum of squared deviations a window is flat: no correlation.
  const double flat = n * 0.01;

  // Images padded so that every window used (right windows up to one pixel
  // beyond dmax) lies inside: sums at interior positions never see a border.
  const int pad_left = h + dmax + 2;
  cv::Mat lf, rf;
  if (opt.rank_window > 0) {
    RankTransform(core::ToLuma8(in.left), opt.rank_window).convertTo(lf, CV_64F);
    RankTransform(core::ToLuma8(in.right), opt.rank_window).convertTo(rf, CV_64F);
  } else {
    core::ToLumaFloat(in.left).convertTo(lf, CV_64F);
    core::ToLumaFloat(in.right).convertTo(rf, CV_64F);
  }
  if (opt.prefilter_sigma > 0) {
    cv::GaussianBlur(lf, lf, cv::Size(0, 0), opt.prefilter_sigma);
    cv::GaussianBlur(rf, rf, cv::Size(0, 0), opt.prefilter_sigma);
  }
  cv::Mat lp, rp;
  cv::copyMakeBorder(lf, lp, h, h, pad_left, h, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(rf, rp, h, h, pad_left, h, cv::BORDER_REPLICATE);
  const cv::Mat sl = WindowSums(lp, opt.window), sll = WindowSums(lp.mul(lp), opt.window);
  const cv::Mat sr = WindowSums(rp, opt.window), srr = WindowSums(rp.mul(rp), opt.window);
  cv::Mat rp_prev = rp.clone();  // rp_prev(x) = rp(x - 1)
  rp(cv::Rect(0, 0, rp.cols - 1, rp.rows)).copyTo(rp_prev(cv::Rect(1, 0, rp.cols - 1, rp.rows)));
  const cv::Mat srr1 = WindowSums(rp.mul(rp_prev), opt.window);

  // Norm of the zero-mean window, 0 when flat; padded coordinates.
  auto norm_of = [&](const cv::Mat& s, const cv::Mat& ss, int yp, int xp) {
    const double v = ss.at<double>(yp, xp) - s.at<double>(yp, xp) * s.at<double>(yp, xp) / n;
    return v > flat ? std::sqrt(v) : 0.0;
  };

  // Correlation volume rho[k](y, x) of left pixel x with the right window at
  // x - (dmin + k), for k = 0..nd (the last slice only as a neighbour).
  std::vector<cv::Mat> rho(nd + 1);
  core::ParallelFor(0, nd + 1, [&](int64_t k) {
    const int d = dmin + static_cast<int>(k);
    cv::Mat prod(lp.size(), CV_64F, cv::Scalar(0));
    for (int yp = 0; yp < lp.rows; ++yp) {
      const double* l = lp.ptr<double>(yp);
      const double* r = rp.ptr<double>(yp);
      double* p = prod.ptr<double>(yp);
      for (int xp = d; xp < lp.cols; ++xp) p[xp] = l[xp] * r[xp - d];
    }
    const cv::Mat slr = WindowSums(prod, opt.window);
    cv::Mat out(height, width, CV_32FC1, cv::Scalar(kNaN));
    for (int y = 0; y < height; ++y) {
      const int yp = y + h;
      float* o = out.ptr<float>(y);
      for (int x = std::max(0, d - 1); x < width; ++x) {
        const int xp = x + pad_left;
        const double nl = norm_of(sl, sll, yp, xp), nr = norm_of(sr, srr, yp, xp - d);
        if (nl == 0 || nr == 0) {
          o[x] = 0;
          continue;
        }
        const double cov =
            slr.at<double>(yp, xp) - sl.at<double>(yp, xp) * sr.at<double>(yp, xp - d) / n;
        o[x] = static_cast<float>(std::clamp(cov / (nl * nr), -1.0, 1.0));
      }
    }
    rho[k] = out;
  });

  cv::Mat left(height, width, CV_32FC1, cv::Scalar(kNaN));
  cv::Mat right(height, width, CV_32FC1, cv::Scalar(kNaN));
  const float lo = static_cast<float>(dmin) - 0.5f, hi = static_cast<float>(dmax) + 0.5f;
  core::ParallelFor(
      0, height,
      [&](int64_t y64) {
        const int y = static_cast<int>(y64), yp = y + h;
        float* out = left.ptr<float>(y);
        std::vector<EnccStep> steps(nd);
        for (int x = 0; x < width; ++x) {
          if (norm_of(sl, sll, yp, x + pad_left) == 0) continue;  // flat: no estimate
          auto encc_at = [&](int k) {
            const int d = dmin + k, xr = x - d + pad_left;  // right window centre, padded
            const double r0 = rho[k].at<float>(y, x), r1 = rho[k + 1].at<float>(y, x);
            const double n0 = norm_of(sr, srr, yp, xr), n1 = norm_of(sr, srr, yp, xr - 1);
            if (n0 == 0 || n1 == 0) return EnccStep{r0, 0.0};
            const double cov =
                srr1.at<double>(yp, xr) - sr.at<double>(yp, xr) * sr.at<double>(yp, xr - 1) / n;
            return EnccClosedForm(r0, r1, std::clamp(cov / (n0 * n1), -1.0, 1.0), n1 / n0);
          };
          const int kmax = std::min(nd - 1, x - dmin);
          const Winner<double> win = WinnerTakeAll(
              kmax + 1, -std::numeric_limits<double>::infinity(),
              [&](int k) {
                steps[k] = encc_at(k);
                return steps[k].score;
              },
              std::greater<>());
          if (win.index < 0) continue;
          const int best_d = dmin + win.index;
          const double best = win.value, best_t = steps[win.index].t;
          if (opt.uniqueness > 0) {
            // Any clearly different disparity must score clearly worse.
            const double second = BestApart(
                kmax + 1, win.index, -std::numeric_limits<double>::infinity(),
                [&](int k) { return steps[k].score; }, std::greater<>());
            if (!PassesUniqueness(1 - best, 1 - second, 1 + opt.uniqueness / 100)) continue;
          }
          float d = static_cast<float>(best_d);
          if (opt.subpixel && std::abs(best_t) < opt.max_step) d += static_cast<float>(best_t);
          out[x] = std::clamp(d, lo, hi);
        }
        // The right image's integer map from the same correlations.
        float* out_r = right.ptr<float>(y);
        for (int xr = 0; xr < width; ++xr) {
          const Winner<float> win = RightWinnerTakeAll(
              xr, dmin, nd, width, -2.0f, [&](int k, int x) { return rho[k].at<float>(y, x); },
              std::greater<>());
          if (win.index >= 0 && win.value > 0) out_r[xr] = static_cast<float>(dmin + win.index);
        }
      },
      4);
  if (opt.lr_check) core::LeftRightCheck(left, right, static_cast<float>(opt.lr_max_diff));
  if (opt.speckle_size > 0) core::RemoveSpeckles(left, opt.speckle_size, 1.0f);
  MatchResult result;
  result.disparity = left;
  return result;
}

void RegisterEnccMatcher(MatcherRegistry& registry) {
  registry.Register(TableMatcherInfo<EnccMatcher>(
      "encc",
      "enhanced correlation coefficient: interpolated zero-mean NCC, closed-form subpixel "
      "(speckle_size=0: the paper's method)",
      "Psarakis & Evangelidis, ICCV 2005", true, EnccParams(), EnccOptions{}));
}

}  // namespace thirdeye::matchers
