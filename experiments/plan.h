// The job plan of an experiment: every (case, frame, matcher) with the keys
// that identify what produced it. The plan is a pure function of the config
// (and the files it names), so every shard of a run, on any machine, computes
// the same plan; DIR/plan.json holds it for the job processes and the report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/config.h"

namespace thirdeye::experiments {

// Bumped when a job's record changes meaning, so old records are recomputed.
// 2: N(t) on the map ground truth scores (evaluation.maps), and the
// pixel-by-pixel disagreement with ground truth.
inline constexpr int kRecordVersion = 2;

struct PlannedFrame {
  size_t case_index = 0;
  std::string id;          // unique within the case, safe as a directory name
  int ordinal = 0;         // position over all frames of the experiment
  nlohmann::json locator;  // how a job opens the frame (type plus source-specific keys)
  std::string key;         // hash of everything that determines the frame's images
  bool example = false;    // gets synthesized views and error maps in the report
};

struct PlannedJob {
  std::string id;  // "<case>/<frame>/<matcher label>"
  size_t frame = 0;
  size_t matcher = 0;
  std::string key;  // frame key + matcher parameters + evaluation settings
};

struct Plan {
  ExperimentConfig config;
  std::vector<PlannedFrame> frames;
  std::vector<PlannedJob> jobs;
  std::string fingerprint;  // hash of all job keys: equal plans, mergeable shards

  nlohmann::json ToJson() const;
};

// Expands the cases into frames (parsing render configs, listing triplet
// directories) and the frames into jobs.
Plan MakePlan(const ExperimentConfig& config);

// "I/N" with 1 <= I <= N: frame k belongs to shard (k mod N) + 1, so all
// matchers of a frame run in one shard and each frame is rendered once.
struct Shard {
  int index = 1, count = 1;
  bool Owns(const PlannedFrame& frame) const { return frame.ordinal % count == index - 1; }
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
};
Shard ParseShard(const std::string& text);  // throws InputError naming --shard

// Where a job's files live under the output directory.
std::string RecordPath(const std::string& out_dir, const nlohmann::json& job);
std::string DisparityPath(const std::string& out_dir, const nlohmann::json& job);
std::string ExampleDir(const std::string& out_dir, const nlohmann::json& job);
std::string LogPath(const std::string& out_dir, const nlohmann::json& job);
// The cache directory of a rendered case or part (a triplet directory).
std::string RenderedCaseDir(const std::string& out_dir, const std::string& case_name,
                            const std::string& part = "");
// The render overrides of one part of a case (case, part, frame count).
std::vector<std::string> RenderOverrides(const CaseSpec& c, const RenderPart& part);

// Reads DIR/plan.json; throws InputError naming the file when absent or unreadable.
nlohmann::json ReadPlanJson(const std::string& out_dir);

}  // namespace thirdeye::experiments
