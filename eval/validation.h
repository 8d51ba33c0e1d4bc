// Validating the prediction error against ground truth: does ranking the
// entries of a frame (matchers, or degraded maps) by N(t) agree with ranking
// them by the ground-truth bad-pixel rate? Beside the rank correlations,
// decisive-pair agreement asks the question a user cares about: when ground
// truth clearly separates two matchers, does N(t) order them the same way?
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/statistics.h"

namespace thirdeye::eval {

// One scored disparity map: which frame, which matcher (or ladder rung), its
// prediction score (N(t), higher = better) and its ground-truth error
// (bad-pixel percent, lower = better).
struct ValidationEntry {
  std::string frame;
  std::string entry;
  double prediction_score = 0;
  double ground_truth_error = 0;
};

struct ValidationOptions {
  int bootstrap_resamples = 2000;
  double level = 0.95;
  uint64_t seed = 1;
  // Two entries of one frame form a decisive pair when their ground-truth
  // errors differ by at least this many points (percentage points of bad1).
  // Pairs closer than that are within what the cases can tell apart.
  double decisive_gap = 5.0;
  std::string Check() const;
};

struct FrameAgreement {
  std::string frame;
  int64_t entries = 0;
  // Between prediction_score and -ground_truth_error, so +1 = same ranking.
  double spearman = 0, kendall = 0;
  std::string best_by_prediction, best_by_ground_truth;
  bool same_best = false;
  // Decisive pairs of this frame and the fraction N(t) orders as ground truth
  // does (a tie in N(t) counts half); NaN without decisive pairs.
  int64_t decisive_pairs = 0;
  double decisive_agreement = 0;
};

struct ValidationReport {
  std::vector<FrameAgreement> frames;
  // Over frames (frames with an undefined correlation are left out), with
  // bootstrap intervals over frames.
  Summary spearman, kendall;
  Interval spearman_interval, kendall_interval;
  // Over all (entry, frame) pairs, prediction score vs -ground-truth error.
  double pearson = 0;
  int64_t pairs = 0;
  // Fraction of frames whose best entry is the same by both.
  double best_agreement = 0;
  // Ranking of the entries by their mean scores over frames (entries present
  // in every frame): m_N against mean ground-truth error.
  double spearman_of_means = 0, kendall_of_means = 0;
  // The entries with the best mean scores over those frames (empty when no
  // entry is in every frame): highest mean N(t), lowest mean ground-truth error.
  std::string best_mean_prediction, best_mean_ground_truth;
  std::vector<std::string> entries;  // in first-seen order
  // Decisive-pair agreement pooled over the frames (every decisive pair
  // weighs the same), with a bootstrap interval over the frames that have
  // decisive pairs; NaN (and 0 pairs) when no frame has one.
  double decisive_gap = 0;
  int64_t decisive_pairs = 0;
  double decisive_agreement = 0;
  Interval decisive_interval;
  // The metric's resolution: agreement over the pairs of one frame whose
  // ground-truth errors differ by [from, to) points, pooled over frames, for
  // the bands kGapBands. Pairs that ground truth barely separates are where
  // Spearman, which weighs every pair, can fall while decisive pairs hold.
  struct GapBand {
    double from = 0, to = 0;
    int64_t pairs = 0;
    double agreement = 0;  // NaN without pairs
  };
  std::vector<GapBand> by_gap;
};

// The lower edges of the gap bands of ValidationReport::by_gap, in points of
// bad1; the last band is open above.
inline constexpr double kGapBands[] = {0, 1, 2, 3, 5, 10};

// A band as "2-3" or ">= 10".
std::string GapBandName(const ValidationReport::GapBand& band);

// Throws InputError if there are no frames with at least two entries, or an
// entry appears twice in one frame.
ValidationReport ValidateMetric(const std::vector<ValidationEntry>& entries,
                                const ValidationOptions& options = {});

// "0.83 [0.70, 0.95], 42 pairs", or "no decisive pairs (gap 5 points)": a
// fraction is never printed for an empty set of pairs.
std::string DescribeDecisiveAgreement(const ValidationReport& report);

// When N(t) can be trusted to rank matchers as ground truth does: decisive-pair
// agreement and mean per-frame Spearman both at least their thresholds.
struct TrustRule {
  double min_decisive_agreement = 0.9;
  double min_spearman = 0.8;
  std::string ToString() const;  // the rule in words, for reports
};
enum class Trust { kTrusted, kNotTrusted, kUndetermined };
std::string ToString(Trust trust);  // "trusted", "not trusted", "undetermined"
// Undetermined when there are no decisive pairs or no defined Spearman.
Trust JudgeTrust(const ValidationReport& report, const TrustRule& rule = {});

}  // namespace thirdeye::eval
