// ENCC: enhanced correlation coefficient (Psarakis & Evangelidis, ICCV 2005).
// Zero-mean normalised windows make the score invariant to gain and bias;
// for each integer disparity the right window is linearly interpolated with
// its neighbour one pixel further, and the correlation is maximised over the
// interpolation parameter in closed form. The maximum gives the score and
// the parameter the subpixel position: no parabola fit is needed.
#pragma once

#include <string>

#include "matchers/matcher.h"

namespace thirdeye::matchers {

class MatcherRegistry;

struct EnccOptions {
  int window = 9;  // side of the square correlation window (odd)
  // Gaussian pre-smoothing (pixels): removes aliasing so that the linear
  // interpolation between neighbouring windows, which the closed form
  // assumes, holds; 0 = off.
  double prefilter_sigma = 0.6;
  bool subpixel = true;    // apply the closed-form subpixel step
  double max_step = 1.5;   // subpixel steps of larger magnitude are not applied
  double uniqueness = 30;  // percent margin over any non-adjacent disparity (0 = off)
  bool lr_check = true;    // invalidate pixels failing the left-right check
  double lr_max_diff = 1;  // largest disagreement kept, pixels
  // Regions of similar disparity smaller than this many pixels are removed
  // after the left-right check (0 = off, the paper's method). 50 was chosen
  // by the mean over v2 and 2003 teddy and cones among 0 / 50 / 100 / 150 /
  // 200; Books was held out (README, "Every matcher beyond v2").
  int speckle_size = 50;
  // Correlate the rank transform of luma over this odd window
  // (blocks/rank_transform.h) instead of luma; 0 = luma, the paper's. Off by
  // default: it helps on 2003 as for ncc, but ranks are piecewise constant,
  // so the linear interpolation the closed form assumes fails for them and
  // the v2 half-pixel target is missed on tsukuba.
  int rank_window = 0;

  std::string Check() const;  // "" when valid
};

// The closed form for one pixel and disparity. `rho` = <l, r_d>, `rho1` =
// <l, r_(d+1)>, `a` = <r_d, r_(d+1)> (unit zero-mean windows), `lambda` =
// |r_(d+1)| / |r_d| (before normalisation). The best interpolated window is
// (1 - t) r_d + t r_(d+1), i.e. disparity d + t.
struct EnccStep {
  double score;  // the enhanced correlation, >= rho
  double t;      // 0 when the maximum is not a positive correlation
};
EnccStep EnccClosedForm(double rho, double rho1, double a, double lambda);

class EnccMatcher final : public Matcher {
 public:
  explicit EnccMatcher(const EnccOptions& options);
  MatchResult Match(const MatchInput& input) const override;

 private:
  EnccOptions options_;
};

void RegisterEnccMatcher(MatcherRegistry& registry);

}  // namespace thirdeye::matchers
