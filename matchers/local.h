// Local window matchers of the study (section 4.9): SAD, SSD, zero-mean NCC
// and SHD (census transform + Hamming distance). One engine serves all four
// (in two layouts, see MatchBothWith): a per-disparity raw term
// aggregated over a square window with running column sums (cost independent
// of the window size), winner-take-all, parabola subpixel refinement,
// left-right consistency check and optional hole filling. Rows are processed
// in independent strips in parallel.
#pragma once

#include <string>

#include "core/params.h"
#include "matchers/matcher.h"

namespace thirdeye::matchers {

enum class LocalCost { kSad, kSsd, kNcc, kCensus };

// The defaults are the registered sad's; ssd, ncc and shd start from
// LocalDefaults(cost) (local.cc), the one place their defaults differ.
struct LocalMatcherOptions {
  LocalCost cost = LocalCost::kSad;
  int window = 9;        // aggregation window side (odd)
  int census_width = 9;  // census transform window (odd, width*height <= 65)
  int census_height = 7;
  bool use_color = false;  // SAD/SSD over RGB instead of luma
  // SAD/SSD on the x-Sobel response clipped to +-cap (0 = raw luma).
  int prefilter_cap = 31;
  // SAD/SSD: each pixel's difference is clipped to this before it is summed
  // or squared (the taxonomy's truncated costs), so that a few outliers
  // (occlusions, specularities) cannot outweigh a window; 0 = off.
  int truncation = 0;
  bool subpixel = true;  // parabola fit through the costs at d-1, d, d+1
  bool lr_check = true;  // invalidate pixels failing the left-right check
  double lr_max_diff = 1.0;
  // Percent; > 0 rejects a match whose runner-up (|d' - d| > 1) costs less
  // than (1 + uniqueness/100) times the best (StereoBM's uniquenessRatio).
  double uniqueness = 15;
  // Regions of similar disparity smaller than this many pixels are removed
  // (after the left-right check, before filling); 0 = off.
  int speckle_size = 0;
  // Shiftable windows (taxonomy section 4.2): the aggregated cost is the
  // minimum over windows centred up to this many pixels away in x and y.
  int shiftable = 2;
  // Windows whose standard deviation of the matched signal (luma, the
  // prefiltered response, or ncc's ranks) is below this are too textureless
  // to match: no estimate (filled later if requested). Ranks of a flat patch
  // are flat too, but sensor noise spreads them, so on ranks it rarely fires.
  double texture = 2;
  bool fill_holes = false;  // fill invalid pixels by background (FillHolesByBackground)
  // ncc: correlate the rank transform of luma over this odd window
  // (blocks/rank_transform.h) instead of luma itself; 0 = luma, the study's
  // plain ZNCC. Ranks keep only the order of intensities: one bright edge or
  // specularity can no longer dominate a window's correlation, and the match
  // becomes invariant to any monotone brightness change, not only to gain.
  int rank_window = 0;

  std::string Check() const;
};

// The defaults of the registered matcher with this cost.
LocalMatcherOptions LocalDefaults(LocalCost cost);

class LocalMatcher final : public Matcher {
 public:
  explicit LocalMatcher(const LocalMatcherOptions& options);
  MatchResult Match(const MatchInput& input) const override;

  // Both disparity maps without left-right check or filling (for tests and
  // for methods that build on them): left map, and the right image's map.
  void MatchBoth(const MatchInput& input, cv::Mat* left, cv::Mat* right) const;

  // The same two maps from one engine: plane by plane (one disparity's cost
  // row across the image at a time), or pixel by pixel (each pixel's costs
  // over d together; only where the window sums fit in 16 bits, else plane
  // by plane). MatchBoth takes the faster for the range. Tests check that
  // both agree bit for bit.
  enum class Engine { kPlaneByPlane, kPixelByPixel };
  void MatchBothWith(Engine engine, const MatchInput& input, cv::Mat* left, cv::Mat* right) const;

 private:
  LocalMatcherOptions options_;
};

LocalMatcherOptions LocalMatcherOptionsFromParams(LocalCost cost, const core::ParamSet& params);

}  // namespace thirdeye::matchers
