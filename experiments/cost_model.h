// What an experiment costs before it runs: core-seconds per job and per
// rendered frame from constants measured on this project's committed runs,
// and the wall time of a shard from its jobs in the order the runner starts
// them. `thirdeye run --dry-run` prints it; docs/experiments.md compares it
// with measured runs.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "experiments/plan.h"

namespace thirdeye::experiments {

// One matcher's single-thread match time:
// MP^mp_exponent * (per_mp + per_mp_level * levels). The exponent is above 1
// for matchers whose work per pixel grows with the image (segments, graph-cut
// and message-passing iterations).
struct MatcherCost {
  double per_mp = 0;        // seconds per megapixel, whatever the disparity range
  double per_mp_level = 0;  // seconds per megapixel and disparity level
  double mp_exponent = 1;
};

struct CostModel {
  double worker_start_s = 0;  // per job: the worker process starting and reading the plan
  double job_fixed_s = 0;     // per job: loading the frame, writing the record
  double eval_s_per_mp = 0;   // per prediction-error evaluation (primary and each variant)
  // Rendering, per megapixel and view (three views a frame): a part for ground
  // truth, sensor and cache whatever the samples, and one per sample per pixel.
  double render_s_per_mp = 0;
  double render_s_per_mp_sample = 0;
  // A rendered frame's disparity levels are known only once it is rendered:
  // estimated as focal_px * baseline_m / render_near_depth_m + 1.
  double render_near_depth_m = 1;
  std::map<std::string, MatcherCost> matchers;
};

// The constants measured on this project's runs (their provenance is in
// cost_model.cc, beside the numbers).
const CostModel& MeasuredCostModel();

// What the cost of one frame depends on.
struct FrameCostInput {
  int width = 0, height = 0;
  int levels = 1;             // max - min disparity + 1
  int samples_per_pixel = 0;  // > 0: the frame must be rendered first
};

// Single-thread seconds of one job; throws InputError for a matcher the model
// has no cost for.
double JobSeconds(const CostModel& model, const FrameCostInput& frame, const std::string& matcher,
                  int evaluations);
double RenderSeconds(const CostModel& model, const FrameCostInput& frame);

// The makespan of jobs started in this order on `slots` slots, each as soon
// as a slot is free (what the runner does).
double ListScheduleSeconds(const std::vector<double>& job_seconds, int slots);

struct CostEstimate {
  int frames = 0, jobs = 0;
  double render_core_s = 0, job_core_s = 0;
  double wall_s = 0;  // with the given slots: renders spread over them, then the jobs
  double CoreHours() const { return (render_core_s + job_core_s) / 3600.0; }
};

// The frames of a plan as the cost model sees them: render configs are
// parsed, real sources opened (the first job of each frame names it).
std::vector<FrameCostInput> PlanFrameCosts(const ExperimentConfig& config, const Plan& plan);

// The estimate for the frames of `shard` (all jobs, done or not) on `slots`.
CostEstimate EstimateShard(const Plan& plan, const std::vector<FrameCostInput>& frames,
                           const CostModel& model, const Shard& shard, int slots);

}  // namespace thirdeye::experiments
