#include "experiments/plan.h"

#include <gtest/gtest.h>

#include <set>

#include "core/testing.h"
#include "experiments/test_configs.h"

namespace thirdeye::experiments {
namespace {

using testing::SyntheticExperimentYaml;
using testing::WriteConfig;

ExperimentConfig TinyConfig(const std::string& name, int frames = 3) {
  return LoadExperimentConfig(
      WriteConfig(thirdeye::testing::TempDir(name), "e.yaml", SyntheticExperimentYaml(frames)));
}

TEST(Plan, OneJobPerCaseFrameAndMatcherWithStableKeys) {
  const ExperimentConfig config = TinyConfig("plan_jobs");
  const Plan a = MakePlan(config), b = MakePlan(config);
  ASSERT_EQ(a.frames.size(), 6u);
  ASSERT_EQ(a.jobs.size(), 12u);
  EXPECT_EQ(a.jobs[0].id, "plain/000000/sad");
  EXPECT_EQ(a.jobs[3].id, "plain/000001/ssd-w7");
  std::set<std::string> keys, ids;
  for (size_t i = 0; i < a.jobs.size(); ++i) {
    EXPECT_EQ(a.jobs[i].key, b.jobs[i].key);
    keys.insert(a.jobs[i].key);
    ids.insert(a.jobs[i].id);
  }
  EXPECT_EQ(keys.size(), a.jobs.size());
  EXPECT_EQ(ids.size(), a.jobs.size());
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  // The first frame of each case is the example.
  EXPECT_TRUE(a.frames[0].example);
  EXPECT_FALSE(a.frames[1].example);
  EXPECT_TRUE(a.frames[3].example);
}

TEST(Plan, KeysChangeWithWhatProducedTheResult) {
  const std::string dir = thirdeye::testing::TempDir("plan_keys");
  const std::string path = WriteConfig(dir, "e.yaml", SyntheticExperimentYaml());
  const Plan base = MakePlan(LoadExperimentConfig(path));
  LoadOptions o;
  o.overrides = {"matchers.1.params.window=9"};
  const Plan other_param = MakePlan(LoadExperimentConfig(path, o));
  for (size_t i = 0; i < base.jobs.size(); ++i) {
    const bool is_ssd = base.jobs[i].matcher == 1;
    EXPECT_EQ(base.jobs[i].key != other_param.jobs[i].key, is_ssd) << base.jobs[i].id;
  }
  o.overrides = {"evaluation.prediction_error.tolerance=6"};
  const Plan other_metric = MakePlan(LoadExperimentConfig(path, o));
  for (size_t i = 0; i < base.jobs.size(); ++i)
    EXPECT_NE(base.jobs[i].key, other_metric.jobs[i].key);
  EXPECT_NE(base.fingerprint, other_metric.fingerprint);
  // Runner settings do not change results, so they do not change keys.
  o.overrides = {"runner.jobs=1", "runner.time_limit_s=5"};
  EXPECT_EQ(MakePlan(LoadExperimentConfig(path, o)).fingerprint, base.fingerprint);
}

TEST(Plan, ShardsPartitionTheFramesAndKeepAFramesJobsTogether) {
  const Plan plan = MakePlan(TinyConfig("plan_shards", 5));
  for (int n : {1, 2, 3, 7}) {
    std::vector<int> owners(plan.frames.size(), 0);
    for (int i = 1; i <= n; ++i) {
      const Shard s = ParseShard(std::to_string(i) + "/" + std::to_string(n));
      for (size_t f = 0; f < plan.frames.size(); ++f) owners[f] += s.Owns(plan.frames[f]);
    }
    for (int count : owners) EXPECT_EQ(count, 1) << n;
  }
  for (const char* bad : {"0/3", "4/3", "1/0", "x", "1/3x", "-1/2", "2"})
    EXPECT_THROW(ParseShard(bad), InputError) << bad;
}

TEST(Plan, JsonCarriesWhatAJobNeeds) {
  const Plan plan = MakePlan(TinyConfig("plan_json", 1));
  const nlohmann::json j = plan.ToJson();
  EXPECT_EQ(j.at("fingerprint"), plan.fingerprint);
  ASSERT_EQ(j.at("jobs").size(), plan.jobs.size());
  const auto& job = j.at("jobs").at(1);
  EXPECT_EQ(job.at("matcher"), "ssd-w7");
  EXPECT_EQ(job.at("locator").at("type"), "synthetic");
  EXPECT_EQ(j.at("matchers").at(1).at("params").at("window"), "7");
  EXPECT_EQ(j.at("evaluation").at("variants").at("paper").at("tolerance"), "10");
  EXPECT_EQ(RecordPath("/r", job), "/r/jobs/plain/000000/ssd-w7.json");
}

}  // namespace
}  // namespace thirdeye::experiments
