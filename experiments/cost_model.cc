#include "experiments/cost_model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

#include "core/error.h"
#include "experiments/job.h"
#ifdef THIRDEYE_HAVE_RENDERER
#include "io/yaml_config.h"
#include "renderer/config.h"
#endif

namespace thirdeye::experiments {

const CostModel& MeasuredCostModel() {
  // Fitted by `python3 scripts/fit-cost-model.py results/quick results/middlebury`
  // on the job records and run metadata of those committed runs (2-thread AMD
  // EPYC VM, two jobs at a time): 210 jobs on 400x300 renders with 20
  // disparity levels and 224 jobs on Tsukuba (384x288, 17 and 33 levels) and
  // Books (463x370, 79 levels). Worker start-up comes from results/middlebury
  // (no renders), the renderer's cost from what results/quick leaves over
  // (8 samples per pixel). Refit and paste when matchers or the machine change.
  static const CostModel model = [] {
    CostModel m;
    m.worker_start_s = 0.05702;
    m.job_fixed_s = 0.04272;
    m.eval_s_per_mp = 0.1654;
    m.render_s_per_mp_sample = 1.643;
    // The quick renders (focal 300 px, baseline 0.12 m) span disparities 1-20.
    m.render_near_depth_m = 300 * 0.12 / 19.0;
    m.matchers = {
        {"bp", {0, 0.05851}},        {"elas", {0.4346, 4.451e-05}}, {"encc", {0.4216, 0.04041}},
        {"fbs", {2.835, 0.04507}},   {"gc", {6.219, 0.6575}},       {"gcs", {0, 0.05685}},
        {"gem", {0.1815, 0.02038}},  {"lgbs", {0.1296, 0.01816}},   {"msa", {12.97, 0.8518}},
        {"ncc", {0.2867, 0.005792}}, {"sad", {0.1492, 0.001172}},   {"sfa", {13.35, 0.09202}},
        {"shd", {0.1794, 0.001061}}, {"ssd", {0.1703, 0.002367}},
    };
    return m;
  }();
  return model;
}

namespace {

double Megapixels(const FrameCostInput& frame) { return frame.width * 1e-6 * frame.height; }

}  // namespace

double JobSeconds(const CostModel& model, const FrameCostInput& frame, const std::string& matcher,
                  int evaluations) {
  const auto it = model.matchers.find(matcher);
  if (it == model.matchers.end())
    throw InputError("the cost model has no measured cost for matcher '" + matcher +
                     "' (add it to experiments/cost_model.cc with scripts/fit-cost-model.py)");
  const double mp = Megapixels(frame);
  const MatcherCost& c = it->second;
  return model.worker_start_s + model.job_fixed_s + model.eval_s_per_mp * mp * evaluations +
         mp * (c.per_mp + c.per_mp_level * frame.levels);
}

double RenderSeconds(const CostModel& model, const FrameCostInput& frame) {
  return model.render_s_per_mp_sample * Megapixels(frame) * frame.samples_per_pixel * 3;
}

double ListScheduleSeconds(const std::vector<double>& job_seconds, int slots) {
  // Each slot's finishing time; the next job goes to the one free first.
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (int i = 0; i < std::max(1, slots); ++i) free_at.push(0.0);
  double makespan = 0;
  for (double s : job_seconds) {
    const double end = free_at.top() + s;
    free_at.pop();
    free_at.push(end);
    makespan = std::max(makespan, end);
  }
  return makespan;
}

namespace {

#ifdef THIRDEYE_HAVE_RENDERER
FrameCostInput RenderedFrameCost(const CostModel& model, const CaseSpec& c,
                                 const std::string& part_name) {
  for (const RenderPart& part : c.parts) {
    if (part.name != part_name) continue;
    const render::RenderConfig rc = render::ParseRenderConfig(
        LoadConfigWithOverrides(c.render_config, RenderOverrides(c, part)));
    FrameCostInput f;
    f.width = rc.rig.width;
    f.height = rc.rig.height;
    f.levels = static_cast<int>(
        std::ceil(rc.rig.focal_px * rc.rig.baseline_m / model.render_near_depth_m) + 1);
    f.samples_per_pixel = rc.integrator.samples_per_pixel;
    return f;
  }
  throw InputError("case '" + c.name + "' has no part '" + part_name + "'", c.where);
}
#endif

FrameCostInput LoadedFrameCost(const nlohmann::json& job) {
  const TripletFrame frame = LoadJobFrame("", job);
  FrameCostInput f;
  f.width = frame.left.cols;
  f.height = frame.left.rows;
  f.levels = frame.max_disparity - frame.min_disparity + 1;
  return f;
}

}  // namespace

std::vector<FrameCostInput> PlanFrameCosts(const Plan& plan, const nlohmann::json& plan_json) {
  const CostModel& model = MeasuredCostModel();
  std::vector<const nlohmann::json*> first_job(plan.frames.size(), nullptr);
  for (size_t j = 0; j < plan.jobs.size(); ++j)
    if (!first_job[plan.jobs[j].frame]) first_job[plan.jobs[j].frame] = &plan_json.at("jobs")[j];
  std::vector<FrameCostInput> costs;
  std::map<std::string, FrameCostInput> rendered;  // one parse per case part
  for (size_t i = 0; i < plan.frames.size(); ++i) {
    const PlannedFrame& frame = plan.frames[i];
    const CaseSpec& c = plan.config.cases[frame.case_index];
    if (c.kind != SourceKind::kRender) {
      costs.push_back(first_job[i] ? LoadedFrameCost(*first_job[i]) : FrameCostInput{});
      continue;
    }
#ifdef THIRDEYE_HAVE_RENDERER
    const std::string part = frame.locator.value("part", "");
    const std::string key = c.name + "/" + part;
    if (!rendered.count(key)) rendered[key] = RenderedFrameCost(model, c, part);
    costs.push_back(rendered[key]);
#else
    (void)model;
    throw InputError("this thirdeye was built without the renderer (Embree)", c.where);
#endif
  }
  return costs;
}

CostEstimate EstimateShard(const Plan& plan, const std::vector<FrameCostInput>& frames,
                           const CostModel& model, const Shard& shard, int slots) {
  CostEstimate e;
  const int evaluations = 1 + static_cast<int>(plan.config.evaluation.variants.size());
  for (const PlannedFrame& f : plan.frames)
    if (shard.Owns(f)) {
      ++e.frames;
      if (frames[f.ordinal].samples_per_pixel > 0)
        e.render_core_s += RenderSeconds(model, frames[f.ordinal]);
    }
  std::vector<double> seconds;
  for (const PlannedJob& job : plan.jobs) {
    const PlannedFrame& f = plan.frames[job.frame];
    if (!shard.Owns(f)) continue;
    seconds.push_back(
        JobSeconds(model, frames[f.ordinal], plan.config.matchers[job.matcher].name, evaluations));
    e.job_core_s += seconds.back();
  }
  e.jobs = static_cast<int>(seconds.size());
  // The renderer uses every core of the shard before the first job starts.
  e.wall_s = e.render_core_s / std::max(1, slots) + ListScheduleSeconds(seconds, slots);
  return e;
}

}  // namespace thirdeye::experiments
