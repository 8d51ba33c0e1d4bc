// Validating the prediction error against ground truth: does ranking the
// entries of a frame (matchers, or degraded maps) by N(t) agree with ranking
// them by the ground-truth bad-pixel rate?
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/statistics.h"

namespace thirdeye {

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
  std::string Check() const;
};

struct FrameAgreement {
  std::string frame;
  int64_t entries = 0;
  // Between prediction_score and -ground_truth_error, so +1 = same ranking.
  double spearman = 0, kendall = 0;
  std::string best_by_prediction, best_by_ground_truth;
  bool same_best = false;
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
  std::vector<std::string> entries;  // in first-seen order
};

// Throws InputError if there are no frames with at least two entries, or an
// entry appears twice in one frame.
ValidationReport ValidateMetric(const std::vector<ValidationEntry>& entries,
                                const ValidationOptions& options = {});

}  // namespace thirdeye
