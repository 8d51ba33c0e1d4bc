#include "eval/validation.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/json.h"

namespace thirdeye {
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

TEST(Validation, BadInput) {
  EXPECT_THROW(ValidateMetric({}), InputError);
  EXPECT_THROW(ValidateMetric({{"f", "a", 1, 1}}), InputError);  // one entry only
  EXPECT_THROW(ValidateMetric({{"f", "a", 1, 1}, {"f", "a", 2, 2}}), InputError);
  ValidationOptions o;
  o.level = 1.5;
  EXPECT_FALSE(o.Check().empty());
}

}  // namespace
}  // namespace thirdeye
