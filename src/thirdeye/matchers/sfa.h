// SFA: segment-based stereo with a self-adapting dissimilarity and belief
// propagation over segments (Klaus, Sormann & Karner, ICPR 2006,
// "Segment-based stereo matching using belief propagation and a
// self-adapting dissimilarity measure"; the study's section 4.4).
//
// Steps: mean-shift colour segmentation of the left image; a cost volume
// (1 - w) * SAD + w * gradient difference over a small window, with the weight
// w chosen among a few values to maximise the number of left-right
// cross-checked pixels; a robust disparity plane per segment with enough of
// those reliable pixels; refinement of the plane set by assigning segments to
// their cheapest plane and refitting planes over the grouped segments; and
// min-sum loopy belief propagation on the segment adjacency graph with the
// planes as labels and a Potts penalty weighted by the shared border length.
// Fronto-parallel planes join the refined set; a final per-pixel pass lets
// pixels next to a segment border take a neighbouring segment's plane when it
// matches them better (segments that straddle a depth edge).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "thirdeye/core/params.h"
#include "thirdeye/matchers/matcher.h"

namespace thirdeye {

class MatcherRegistry;

struct SfaOptions {
  // Mean-shift segmentation (EDISON-style parameters of the paper).
  double spatial_radius = 7.0;  // hs, pixels
  double colour_radius = 6.5;   // hr, 8-bit colour units
  int min_segment_size = 20;    // smaller regions merge into their most similar neighbour
  int max_segment_size = 0;     // larger regions are split into tiles (0 = never)

  // Self-adapting dissimilarity.
  int window = 3;           // aggregation window side (odd) of the segment costs
  int reliable_window = 3;  // the same for the cross-checked winner-take-all
  int weight_steps = 11;    // candidate weights w = k / (steps - 1), k = 0..steps-1
  // Per-pixel cost cap: robustness to occlusions. A lower cap helps venus
  // (1.72 % bad at 15, 0.94 at 9.5) but hurts tsukuba and loses the slanted
  // synthetic plane (too close to the cost of its interpolated noise).
  // With truncation_factor > 0 the cap is that multiple of the median cost of
  // the cross-checked matches instead (2.3 was tried: worse on tsukuba/teddy).
  double cost_truncation = 15;
  double truncation_factor = 0;

  // Plane fitting.
  double min_reliable_fraction = 0.3;  // of a segment's pixels, to fit its own plane
  int min_reliable_pixels = 8;
  int refine_iterations = 3;         // assign-and-refit rounds of the plane set
  double plane_merge_tolerance = 0;  // pixels: closer refined planes become one (0 = off)
  // Fronto-parallel planes at every integer disparity join the refined set, so
  // that segments without a trustworthy fit of their own still find a level surface.
  bool fronto_planes = true;

  // Belief propagation over segments.
  double smoothness = 4.0;  // Potts penalty per shared border pixel, in cost units
  // The penalty falls as exp(-colour distance / colour_sigma) between the mean
  // colours of the two segments (0 = border length only).
  double colour_sigma = 0;
  int bp_iterations = 40;

  // Final per-pixel pass: a pixel within this many pixels of another segment
  // takes the plane of its own or a nearby segment with the lowest matching
  // cost (segments that straddle a depth edge; 0 = off)...
  int border_radius = 1;
  // ...when that cost is lower than its own plane's by more than this.
  double border_margin = 0;

  std::string Check() const;
};

// Colour segmentation: mean-shift filtering, connected regions of equal
// (within one 8-bit level) filtered colour, small regions merged into their
// most similar neighbour. `image` is 8-bit RGB or grey. Returns CV_32SC1
// labels 0..count-1 in raster order of first appearance; `count` receives
// the number of segments.
cv::Mat MeanShiftSegments(const cv::Mat& image, double spatial_radius, double colour_radius,
                          int min_segment_size, int* count);

// d = a x + b y + c in pixel coordinates of the left image.
struct DisparityPlane {
  double a = 0, b = 0, c = 0;
  double At(double x, double y) const { return a * x + b * y + c; }
};

// Robust plane through (x, y, d) samples: the horizontal and vertical slants
// are the modes of the disparity differences of sample pairs on rows and
// columns, the offset the mode of the remaining residual, then a least-squares
// fit on the inliers (|residual| <= 1). nullopt for fewer than 3 samples.
std::optional<DisparityPlane> FitDisparityPlane(const std::vector<cv::Point3f>& samples);

// Intermediate results of one match, for tests and diagnostics.
struct SfaDetails {
  cv::Mat segments;        // CV_32SC1 segment labels
  cv::Mat reliable;        // CV_32FC1 cross-checked disparities, NaN elsewhere
  cv::Mat cheapest_plane;  // CV_32FC1, every segment on its cheapest plane (no smoothness)
  float weight = 0;        // the chosen gradient weight w
  int num_planes = 0;      // labels of the belief propagation
};

class SfaMatcher final : public Matcher {
 public:
  explicit SfaMatcher(const SfaOptions& options);
  MatchResult Match(const MatchInput& input) const override;
  MatchResult Match(const MatchInput& input, SfaDetails* details) const;

 private:
  SfaOptions options_;
};

SfaOptions SfaOptionsFromParams(const ParamSet& params);
void RegisterSfaMatcher(MatcherRegistry& registry);

}  // namespace thirdeye
