#include "eval/validation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "eval/json.h"

namespace thirdeye::eval {
namespace {

TEST(Validation, IdenticalRankingsAgreeFully) {
  // Higher prediction score where the ground-truth error is lower.
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 2}, {"f1", "b", 80, 5}, {"f1", "c", 70, 9},
      {"f2", "a", 85, 3}, {"f2", "b", 75, 4}, {"f2", "c", 50, 20},
  };
  const ValidationReport r = ValidateMetric(e);
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(r.spearman.mean, 1.0);
  EXPECT_DOUBLE_EQ(r.kendall.mean, 1.0);
  EXPECT_DOUBLE_EQ(r.spearman_interval.lower, 1.0);
  EXPECT_DOUBLE_EQ(r.best_agreement, 1.0);
  EXPECT_EQ(r.frames[0].best_by_prediction, "a");
  EXPECT_GT(r.pearson, 0.8);
  EXPECT_EQ(r.pairs, 6);
  EXPECT_DOUBLE_EQ(r.spearman_of_means, 1.0);
  EXPECT_EQ(r.entries, (std::vector<std::string>{"a", "b", "c"}));
}

TEST(Validation, DisagreementIsMeasured) {
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 9}, {"f1", "b", 80, 5}, {"f1", "c", 70, 2},   // reversed
      {"f2", "a", 85, 3}, {"f2", "b", 75, 4}, {"f2", "c", 50, 20},  // agrees
      {"f3", "a", 60, 1}, {"f3", "b", 70, 2}, {"f3", "c", 50, 3},   // a and b swapped
  };
  const ValidationReport r = ValidateMetric(e);
  EXPECT_DOUBLE_EQ(r.frames[0].spearman, -1.0);
  EXPECT_DOUBLE_EQ(r.frames[1].spearman, 1.0);
  EXPECT_DOUBLE_EQ(r.frames[2].spearman, 0.5);
  EXPECT_NEAR(r.frames[2].kendall, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.spearman.mean, 0.5 / 3, 1e-12);
  EXPECT_FALSE(r.frames[0].same_best);
  EXPECT_NEAR(r.best_agreement, 1.0 / 3.0, 1e-12);
  EXPECT_LE(r.spearman_interval.lower, r.spearman.mean);
  EXPECT_GE(r.spearman_interval.upper, r.spearman.mean);
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["schema_version"], kEvalSchemaVersion);
  EXPECT_EQ(j["frames"].size(), 3u);
}

TEST(Validation, DecisivePairsHandComputed) {
  // f1: pairs with |bad1 difference| >= 5: a-b (a better, N(t) agrees), a-c
  // (agrees), b-c (b better, N(t) prefers c), b-d (d better, N(t) prefers b),
  // c-d (d better, N(t) prefers c); a-d differ by 2 only. 2 of 5 = 0.4.
  // f2: one pair, tied in N(t): 0.5. Pooled (2 + 0.5) / 6.
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 2}, {"f1", "b", 80, 10}, {"f1", "c", 85, 20},
      {"f1", "d", 70, 4}, {"f2", "a", 50, 0},  {"f2", "b", 50, 30},
  };
  const ValidationReport r = ValidateMetric(e);
  EXPECT_EQ(r.frames[0].decisive_pairs, 5);
  EXPECT_DOUBLE_EQ(r.frames[0].decisive_agreement, 0.4);
  EXPECT_EQ(r.frames[1].decisive_pairs, 1);
  EXPECT_DOUBLE_EQ(r.frames[1].decisive_agreement, 0.5);
  EXPECT_EQ(r.decisive_pairs, 6);
  EXPECT_DOUBLE_EQ(r.decisive_gap, 5.0);
  EXPECT_NEAR(r.decisive_agreement, 2.5 / 6, 1e-12);
  // Resampling the two frames gives 0.4, 2.5/6 or 0.5 (0.5 only when f2 is drawn twice).
  EXPECT_GE(r.decisive_interval.lower, 0.4 - 1e-12);
  EXPECT_LE(r.decisive_interval.upper, 0.5 + 1e-12);
  EXPECT_EQ(DescribeDecisiveAgreement(r).substr(0, 4), "0.42");
  EXPECT_NE(DescribeDecisiveAgreement(r).find("6 pairs"), std::string::npos);
  EXPECT_EQ(ToJson(r)["decisive"]["pairs"], 6);
}

TEST(Validation, AgreementByGapHandComputed) {
  // The frames of DecisivePairsHandComputed. f1: a-d (gap 2, agrees) in 2-3;
  // a-b (8, agrees) and b-d (6, reversed) in 5-10; a-c (18, agrees), b-c (10,
  // reversed) and c-d (16, reversed) in >= 10, with f2's tie (30): 1.5 of 4.
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 2}, {"f1", "b", 80, 10}, {"f1", "c", 85, 20},
      {"f1", "d", 70, 4}, {"f2", "a", 50, 0},  {"f2", "b", 50, 30},
  };
  const ValidationReport r = ValidateMetric(e);
  ASSERT_EQ(r.by_gap.size(), std::size(kGapBands));
  const int64_t pairs[] = {0, 0, 1, 0, 2, 4};
  for (size_t b = 0; b < r.by_gap.size(); ++b) {
    EXPECT_EQ(r.by_gap[b].from, kGapBands[b]);
    EXPECT_EQ(r.by_gap[b].pairs, pairs[b]) << "band " << b;
  }
  EXPECT_TRUE(std::isnan(r.by_gap[0].agreement));
  EXPECT_DOUBLE_EQ(r.by_gap[2].agreement, 1.0);
  EXPECT_DOUBLE_EQ(r.by_gap[4].agreement, 0.5);
  EXPECT_DOUBLE_EQ(r.by_gap[5].agreement, 1.5 / 4);
  EXPECT_TRUE(std::isinf(r.by_gap[5].to));
  // The bands from the decisive gap up hold exactly the decisive pairs.
  EXPECT_EQ(r.by_gap[4].pairs + r.by_gap[5].pairs, r.decisive_pairs);
  EXPECT_EQ(ToJson(r)["by_gap"][4]["pairs"], 2);
  EXPECT_TRUE(ToJson(r)["by_gap"][5]["to"].is_null());
  EXPECT_EQ(GapBandName(r.by_gap[2]), "2-3");
  EXPECT_EQ(GapBandName(r.by_gap[5]), ">= 10");
}

TEST(Validation, DecisivePairsOfACoinGiveOneHalf) {
  // One frame orders its decisive pair as ground truth does, the other reverses it.
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 1}, {"f1", "b", 80, 20}, {"f2", "a", 70, 1}, {"f2", "b", 80, 20}};
  const ValidationReport r = ValidateMetric(e);
  EXPECT_EQ(r.decisive_pairs, 2);
  EXPECT_DOUBLE_EQ(r.decisive_agreement, 0.5);
  EXPECT_LE(r.decisive_interval.lower, 0.5);
  EXPECT_GE(r.decisive_interval.upper, 0.5);
  EXPECT_EQ(JudgeTrust(r), Trust::kNotTrusted);
}

TEST(Validation, NoDecisivePairsSaysSo) {
  // Ground-truth errors all within 5 points of each other (5.9 - 1 = 4.9).
  std::vector<ValidationEntry> e = {{"f1", "a", 90, 1}, {"f1", "b", 80, 3}, {"f1", "c", 70, 5.9}};
  const ValidationReport r = ValidateMetric(e);
  EXPECT_EQ(r.decisive_pairs, 0);
  EXPECT_TRUE(std::isnan(r.decisive_agreement));
  EXPECT_TRUE(std::isnan(r.frames[0].decisive_agreement));
  EXPECT_EQ(DescribeDecisiveAgreement(r), "no decisive pairs (gap 5 points)");
  EXPECT_TRUE(ToJson(r)["decisive"]["agreement"].is_null());
  EXPECT_EQ(JudgeTrust(r), Trust::kUndetermined);
  // A smaller gap makes them decisive: a-b differ by exactly 2 (counted), b-c by 2.9, a-c by 4.9.
  ValidationOptions o;
  o.decisive_gap = 2;
  const ValidationReport r2 = ValidateMetric(e, o);
  EXPECT_EQ(r2.decisive_pairs, 3);
  EXPECT_DOUBLE_EQ(r2.decisive_agreement, 1.0);
  EXPECT_EQ(DescribeDecisiveAgreement(r2), "1.00 [1.00, 1.00], 3 pairs");
}

TEST(Validation, TrustNeedsBothFigures) {
  std::vector<ValidationEntry> e = {
      {"f1", "a", 90, 2}, {"f1", "b", 80, 10}, {"f1", "c", 70, 30},
      {"f2", "a", 85, 3}, {"f2", "b", 75, 12}, {"f2", "c", 50, 40},
  };
  const ValidationReport r = ValidateMetric(e);
  EXPECT_EQ(JudgeTrust(r), Trust::kTrusted);
  EXPECT_EQ(r.best_mean_prediction, "a");
  EXPECT_EQ(r.best_mean_ground_truth, "a");
  TrustRule strict;
  strict.min_spearman = 1.01;
  EXPECT_EQ(JudgeTrust(r, strict), Trust::kNotTrusted);
  EXPECT_EQ(TrustRule{}.ToString(),
            "decisive-pair agreement >= 0.9 and mean per-frame Spearman >= 0.8");
}

TEST(Validation, BadInput) {
  EXPECT_THROW(ValidateMetric({}), core::InputError);
  EXPECT_THROW(ValidateMetric({{"f", "a", 1, 1}}), core::InputError);  // one entry only
  EXPECT_THROW(ValidateMetric({{"f", "a", 1, 1}, {"f", "a", 2, 2}}), core::InputError);
  ValidationOptions o;
  o.level = 1.5;
  EXPECT_FALSE(o.Check().empty());
  ValidationOptions g;
  g.decisive_gap = -1;
  EXPECT_NE(g.Check().find("decisive_gap"), std::string::npos);
  EXPECT_THROW(ValidateMetric({{"f", "a", 1, 1}, {"f", "b", 2, 2}}, g), core::InputError);
}

}  // namespace
}  // namespace thirdeye::eval
