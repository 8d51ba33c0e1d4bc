#include "experiments/report_gather.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "experiments/job.h"

namespace fs = std::filesystem;

namespace thirdeye::experiments::report {

namespace {

// The plan's names, with every series sized to its case's frames and empty.
ReportData EmptyData(const Plan& plan) {
  ReportData data;
  data.experiment = plan.experiment;
  for (size_t c = 0; c < plan.cases.size(); ++c) {
    data.cases.push_back(plan.cases[c].name);
    data.lightings.push_back(plan.cases[c].lighting);
    data.case_frames[data.cases.back()] = plan.CaseFrames(c);
  }
  for (const auto& m : plan.matchers) data.matchers.push_back(m.label);
  data.metric_names = {"primary"};
  for (const auto& [name, v] : plan.evaluation.variants) data.metric_names.push_back(name);
  data.seed = plan.seed;
  data.maps = plan.evaluation.maps;
  data.decisive_gap = plan.evaluation.decisive_gap;
  for (const auto& c : data.cases)
    for (const auto& m : data.matchers) {
      Series& s = data.series[{c, m}];
      const size_t n = data.case_frames[c].size();
      s.n.assign(n, kNaN);
      s.bad1.assign(n, kNaN);
      s.density.assign(n, kNaN);
      for (size_t v = 1; v < data.metric_names.size(); ++v)
        s.variants[data.metric_names[v]].assign(n, kNaN);
    }
  return data;
}

// Takes the numbers of an ok record for frame `fi` of its series.
void AddOkRecord(const nlohmann::json& record, const std::vector<std::string>& metric_names,
                 size_t fi, Series& s, bool* has_ground_truth) {
  s.n[fi] = JsonNumber(record.at("prediction_error"), "accurate_percent");
  s.density[fi] = 100 * JsonNumber(record, "density");
  *has_ground_truth = record.contains("ground_truth") && !record.at("ground_truth").is_null();
  if (*has_ground_truth) s.bad1[fi] = JsonNumber(record.at("ground_truth"), "bad1_nonocc");
  for (size_t v = 1; v < metric_names.size(); ++v)
    s.variants[metric_names[v]][fi] =
        JsonNumber(record.at("variants").at(metric_names[v]), "accurate_percent");
  s.match_seconds.push_back(JsonNumber(record, "match_seconds"));
  s.cpu_seconds.push_back(JsonNumber(record, "cpu_seconds"));
  s.peak_rss_mb.push_back(JsonNumber(record, "peak_rss_mb"));
}

}  // namespace

RunRecords GatherRecords(const Plan& plan, const std::vector<std::string>& run_dirs) {
  RunRecords out;
  out.data = EmptyData(plan);
  ReportData& data = out.data;
  std::set<std::string> has_gt;  // cases
  for (const PlannedJob& job : plan.jobs) {
    nlohmann::json record;
    JobOutcome outcome;
    for (const auto& d : run_dirs) {
      nlohmann::json r = ReadCurrentRecord(d, job);
      if (r.is_null()) continue;
      if (record.is_null() || r.value("status", "") == "ok") {
        record = r;
        outcome.from_dir = d;
      }
      if (record.value("status", "") == "ok") break;
    }
    const std::string &c = job.case_name, &m = job.matcher_label;
    const auto& ids = data.case_frames[c];
    outcome.frame_index = std::find(ids.begin(), ids.end(), job.frame_id) - ids.begin();
    outcome.status = record.is_null() ? "missing" : record.value("status", "failed");
    Series& s = data.series[{c, m}];
    if (outcome.status == "ok") {
      ++out.ok;
      bool gt = false;
      AddOkRecord(record, data.metric_names, outcome.frame_index, s, &gt);
      if (gt) has_gt.insert(c);
      AddDisagreement(record, out.disagreement[c]);
      out.calibration.Add(record, c, m, outcome.frame_index);
    } else if (outcome.status == "missing") {
      ++out.missing;
    } else {
      ++out.failed;
      ++s.failed;
      out.failures.push_back({job.id, record.value("error", "")});
    }
    out.outcomes.push_back(outcome);
  }
  for (const auto& c : data.cases)
    if (has_gt.count(c)) data.gt_cases.push_back(c);
  return out;
}

void CopyExamples(const Plan& plan, const RunRecords& records, const std::string& out_dir) {
  for (size_t j = 0; j < plan.jobs.size(); ++j) {
    const PlannedJob& job = plan.jobs[j];
    const JobOutcome& outcome = records.outcomes.at(j);
    if (outcome.status != "ok" || !plan.FrameOf(job).example) continue;
    const fs::path ex = ExampleDir(outcome.from_dir, job);
    if (!fs::exists(ex) || fs::weakly_canonical(outcome.from_dir) == fs::weakly_canonical(out_dir))
      continue;
    const fs::path dest = ExampleDir(out_dir, job);
    fs::create_directories(dest.parent_path());
    fs::copy(ex.parent_path(), dest.parent_path(),
             fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
}

}  // namespace thirdeye::experiments::report
