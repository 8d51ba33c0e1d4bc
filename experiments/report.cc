#include "experiments/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/hash.h"
#include "core/log.h"
#include "eval/json.h"
#include "eval/statistics.h"
#include "eval/validation.h"
#include "experiments/calibration.h"
#include "experiments/job.h"
#include "experiments/plan.h"
#include "experiments/report_disagreement.h"
#include "experiments/report_parts.h"
#include "experiments/report_validation.h"
#include "io/image_io.h"

namespace fs = std::filesystem;

namespace thirdeye::experiments {

using report::CsvField;
using report::Finite;
using report::Fmt;
using report::HtmlEscape;
using report::JsonNumber;
using report::kNaN;
using report::Mean;
using report::OrNull;
using report::Series;
using report::Table;

namespace {

std::string TexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}

// Average ranks of the finite values (1 = first in `better` order), NaN elsewhere.
std::vector<double> RankBy(const std::vector<double>& values, bool higher_is_better) {
  std::vector<double> keys;
  std::vector<size_t> idx;
  for (size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) {
      keys.push_back(higher_is_better ? -values[i] : values[i]);
      idx.push_back(i);
    }
  std::vector<double> out(values.size(), kNaN);
  if (keys.empty()) return out;
  const auto r = Ranks(keys);
  for (size_t k = 0; k < idx.size(); ++k) out[idx[k]] = r[k];
  return out;
}

void WriteText(const fs::path& path, const std::string& text) {
  WriteFileAtomically(path.string(), text);
}

}  // namespace

ReportSummary WriteReport(const std::vector<std::string>& run_dirs, const ReportOptions& options) {
  if (run_dirs.empty()) throw InputError("report: no run directory given");
  std::vector<Plan> plans;
  for (const auto& d : run_dirs) plans.push_back(ReadPlan(d));
  for (size_t i = 1; i < plans.size(); ++i)
    if (plans[i].fingerprint != plans[0].fingerprint)
      throw InputError("the runs are of different plans (" + run_dirs[0] + " has " +
                           plans[0].fingerprint + ", " + run_dirs[i] + " has " +
                           plans[i].fingerprint + "): merge only shards of one config",
                       {run_dirs[i], 0, "", ""});
  const Plan& plan = plans[0];
  ReportSummary summary;
  summary.out_dir = options.out_dir.empty() ? run_dirs[0] : options.out_dir;
  const fs::path out = summary.out_dir;
  fs::create_directories(out);

  std::vector<std::string> cases, lightings, matchers;
  std::map<std::string, std::vector<std::string>> case_frames;
  for (size_t c = 0; c < plan.cases.size(); ++c) {
    cases.push_back(plan.cases[c].name);
    lightings.push_back(plan.cases[c].lighting);
    case_frames[cases.back()] = plan.CaseFrames(c);
  }
  for (const auto& m : plan.matchers) matchers.push_back(m.label);
  std::vector<std::string> variant_names;
  for (const auto& [name, v] : plan.evaluation.variants) variant_names.push_back(name);
  const uint64_t seed = plan.seed;

  // Gather the records: the first directory holding a current ok record wins.
  std::map<std::pair<std::string, std::string>, Series> series;  // (case, matcher)
  for (const auto& c : cases)
    for (const auto& m : matchers) {
      Series& s = series[{c, m}];
      const size_t n = case_frames[c].size();
      s.n.assign(n, kNaN);
      s.bad1.assign(n, kNaN);
      s.density.assign(n, kNaN);
      for (const auto& v : variant_names) s.variants[v].assign(n, kNaN);
    }
  std::vector<nlohmann::json> failures;
  std::string frames_csv = "case,frame,frame_index,matcher,status,n_t,bad1_nonocc,density\n";
  bool any_gt = false;
  std::set<std::string> gt_cases;
  std::map<std::string, report::DisagreementTotals> disagreement;  // by case
  report::CalibrationSpreads calibration;
  for (const PlannedJob& job : plan.jobs) {
    ++summary.jobs;
    nlohmann::json record;
    std::string from_dir;
    for (const auto& d : run_dirs) {
      nlohmann::json r = ReadCurrentRecord(d, job);
      if (r.is_null()) continue;
      if (record.is_null() || r.value("status", "") == "ok") {
        record = r;
        from_dir = d;
      }
      if (record.value("status", "") == "ok") break;
    }
    const std::string &c = job.case_name, &m = job.matcher_label, &f = job.frame_id;
    const auto& ids = case_frames[c];
    const size_t fi = std::find(ids.begin(), ids.end(), f) - ids.begin();
    std::string status = record.is_null() ? "missing" : record.value("status", "failed");
    if (status == "ok") {
      ++summary.ok;
      Series& s = series[{c, m}];
      s.n[fi] = JsonNumber(record.at("prediction_error"), "accurate_percent");
      s.density[fi] = 100 * JsonNumber(record, "density");
      if (record.contains("ground_truth") && !record.at("ground_truth").is_null()) {
        s.bad1[fi] = JsonNumber(record.at("ground_truth"), "bad1_nonocc");
        any_gt = true;
        gt_cases.insert(c);
      }
      for (const auto& v : variant_names)
        s.variants[v][fi] = JsonNumber(record.at("variants").at(v), "accurate_percent");
      report::AddDisagreement(record, disagreement[c]);
      calibration.Add(record, c, m, fi);
      s.match_seconds.push_back(JsonNumber(record, "match_seconds"));
      s.cpu_seconds.push_back(JsonNumber(record, "cpu_seconds"));
      s.peak_rss_mb.push_back(JsonNumber(record, "peak_rss_mb"));
      // Example images of merged shards live in their own directories.
      const fs::path ex = ExampleDir(from_dir, job);
      if (plan.FrameOf(job).example && fs::exists(ex) &&
          fs::weakly_canonical(from_dir) != fs::weakly_canonical(out)) {
        const fs::path dest = ExampleDir(out.string(), job);
        fs::create_directories(dest.parent_path());
        fs::copy(ex.parent_path(), dest.parent_path(),
                 fs::copy_options::recursive | fs::copy_options::overwrite_existing);
      }
    } else if (status == "missing") {
      ++summary.missing;
    } else {
      ++summary.failed;
      ++series[{c, m}].failed;
      failures.push_back({{"id", job.id}, {"error", record.value("error", "")}});
    }
    const Series& s = series[{c, m}];
    frames_csv += CsvField(c) + "," + CsvField(f) + "," + std::to_string(fi) + "," + CsvField(m) +
                  "," + status + "," + Fmt(s.n[fi], 4) + "," + Fmt(s.bad1[fi], 4) + "," +
                  Fmt(s.density[fi], 2) + "\n";
  }

  // ---- Table 1: m_N and sigma^2 per case, best marked, tests against the best.
  nlohmann::json table1_json = nlohmann::json::array();
  std::string table1_csv =
      "case,lighting,matcher,m_N,var_N,frames,ci_lower,ci_upper,rank,best,p_vs_best" +
      std::string(calibration.Any() ? ",calib_std" : "") + "\n";
  Table t1;
  t1.header = {"matcher"};
  for (size_t c = 0; c < cases.size(); ++c) {
    t1.header.push_back(cases[c] + " m_N");
    t1.header.push_back("σ²");
    if (calibration.Has(cases[c])) t1.header.push_back("± calib");
  }
  t1.header.push_back("mean m_N");
  t1.header.push_back("mean rank");
  t1.rows.assign(matchers.size(), {});
  t1.bold.assign(matchers.size(), {});
  std::vector<double> rank_sum(matchers.size(), 0), mean_sum(matchers.size(), 0);
  std::vector<int> cases_present(matchers.size(), 0);
  int significant_pairs = 0;
  for (size_t c = 0; c < cases.size(); ++c) {
    std::vector<double> means(matchers.size(), kNaN);
    for (size_t m = 0; m < matchers.size(); ++m) means[m] = Mean(series[{cases[c], matchers[m]}].n);
    const auto ranks = RankBy(means, true);
    size_t best = 0;
    for (size_t m = 0; m < matchers.size(); ++m)
      if (std::isfinite(means[m]) && (!std::isfinite(means[best]) || means[m] > means[best]))
        best = m;
    for (size_t m = 0; m < matchers.size(); ++m) {
      const Series& s = series[{cases[c], matchers[m]}];
      const auto values = Finite(s.n);
      Summary sum;
      Interval ci{kNaN, kNaN};
      double p = kNaN;
      if (!values.empty()) {
        sum = Summarize(values);
        if (values.size() >= 2)
          ci = BootstrapMeanInterval(values, 2000, 0.95,
                                     seed ^ Fnv1a64(cases[c] + "/" + matchers[m]));
        // Paired over the frames both have.
        std::vector<double> x, y;
        const Series& b = series[{cases[c], matchers[best]}];
        for (size_t f = 0; f < s.n.size(); ++f)
          if (std::isfinite(s.n[f]) && std::isfinite(b.n[f])) {
            x.push_back(s.n[f]);
            y.push_back(b.n[f]);
          }
        if (m != best && !x.empty()) {
          p = WilcoxonSignedRank(x, y).p_value;
          significant_pairs += p < 0.05;
        }
        rank_sum[m] += ranks[m];
        mean_sum[m] += sum.mean;
        ++cases_present[m];
      }
      const bool is_best = m == best && std::isfinite(means[best]);
      t1.rows[m].push_back(values.empty() ? "–" : Fmt(sum.mean) + (s.failed > 0 ? "*" : ""));
      t1.rows[m].push_back(values.empty() ? "" : Fmt(sum.variance));
      t1.bold[m].push_back(is_best);
      t1.bold[m].push_back(false);
      if (calibration.Has(cases[c])) {
        t1.rows[m].push_back(calibration.Cell(cases[c], matchers[m]));
        t1.bold[m].push_back(false);
      }
      table1_csv +=
          CsvField(cases[c]) + "," + CsvField(lightings[c]) + "," + CsvField(matchers[m]) + "," +
          (values.empty() ? "" : Fmt(sum.mean, 4)) + "," +
          (values.empty() ? "" : Fmt(sum.variance, 4)) + "," + std::to_string(values.size()) + "," +
          Fmt(ci.lower, 4) + "," + Fmt(ci.upper, 4) + "," + Fmt(ranks[m], 1) + "," +
          (is_best ? "1" : "0") + "," + Fmt(p, 4) +
          (calibration.Any() ? "," + Fmt(calibration.Summarize(cases[c], matchers[m]).stddev, 4)
                             : "") +
          "\n";
      table1_json.push_back({{"case", cases[c]},
                             {"matcher", matchers[m]},
                             {"m_N", OrNull(values.empty() ? kNaN : sum.mean)},
                             {"var_N", OrNull(values.empty() ? kNaN : sum.variance)},
                             {"frames", values.size()},
                             {"ci", {OrNull(ci.lower), OrNull(ci.upper)}},
                             {"rank", OrNull(ranks[m])},
                             {"best", is_best},
                             {"p_vs_best", OrNull(p)}});
    }
  }
  std::vector<double> overall(matchers.size(), kNaN);
  for (size_t m = 0; m < matchers.size(); ++m)
    if (cases_present[m] == static_cast<int>(cases.size())) overall[m] = mean_sum[m] / cases.size();
  size_t overall_best = 0;
  for (size_t m = 0; m < matchers.size(); ++m)
    if (std::isfinite(overall[m]) &&
        (!std::isfinite(overall[overall_best]) || overall[m] > overall[overall_best]))
      overall_best = m;
  std::vector<size_t> order(matchers.size());
  for (size_t m = 0; m < matchers.size(); ++m) {
    order[m] = m;
    t1.rows[m].insert(t1.rows[m].begin(), matchers[m]);
    t1.bold[m].insert(t1.bold[m].begin(), false);
    t1.rows[m].push_back(Fmt(overall[m]));
    t1.bold[m].push_back(m == overall_best && std::isfinite(overall[m]));
    t1.rows[m].push_back(cases_present[m] ? Fmt(rank_sum[m] / cases_present[m], 1) : "");
    t1.bold[m].push_back(false);
  }
  const std::string table1_note =
      "m_N: mean of N(t) over the frames (percent of pixels whose third view is predicted "
      "within tolerance; higher is better); σ²: its variance over the frames with 1/T (the "
      "study's eq. 2-3). Bold: best per case and overall. '*': some frames failed (see "
      "failures.md); means are over the frames that finished (table1.csv: frames). "
      "table1.csv adds 95 % bootstrap intervals and the two-sided Wilcoxon "
      "signed-rank p against the case's best over paired frames (" +
      std::to_string(significant_pairs) + " pairs below 0.05)." +
      (calibration.Any() ? " ± calib: how much m_N moves over rigs drawn from the calibration's "
                           "uncertainty of the third camera (std; calibration.md)."
                         : "") +
      "\n";

  // ---- Ground truth and the validation of the metric.
  Table gt;
  gt.header = {"matcher"};
  std::string gt_csv = "case,matcher,bad1_nonocc,density,rank_ground_truth,rank_prediction\n";
  std::vector<std::string> gt_case_list;
  for (const auto& c : cases)
    if (gt_cases.count(c)) gt_case_list.push_back(c);
  for (const auto& c : gt_case_list) {
    gt.header.push_back(c + " bad>1");
    gt.header.push_back("rank GT");
    gt.header.push_back("rank m_N");
  }
  gt.rows.assign(matchers.size(), {});
  gt.bold.assign(matchers.size(), {});
  for (size_t m = 0; m < matchers.size(); ++m) {
    gt.rows[m].push_back(matchers[m]);
    gt.bold[m].push_back(false);
  }
  for (const auto& c : gt_case_list) {
    std::vector<double> bad(matchers.size()), mn(matchers.size());
    for (size_t m = 0; m < matchers.size(); ++m) {
      bad[m] = Mean(series[{c, matchers[m]}].bad1);
      mn[m] = Mean(series[{c, matchers[m]}].n);
    }
    const auto rg = RankBy(bad, false), rn = RankBy(mn, true);
    for (size_t m = 0; m < matchers.size(); ++m) {
      gt.rows[m].push_back(Fmt(bad[m]));
      gt.rows[m].push_back(Fmt(rg[m], 1));
      gt.rows[m].push_back(Fmt(rn[m], 1));
      gt.bold[m].insert(gt.bold[m].end(), {rg[m] == 1.0, false, false});
      gt_csv += CsvField(c) + "," + CsvField(matchers[m]) + "," + Fmt(bad[m], 4) + "," +
                Fmt(Mean(series[{c, matchers[m]}].density), 2) + "," + Fmt(rg[m], 1) + "," +
                Fmt(rn[m], 1) + "\n";
    }
  }

  std::vector<std::string> metric_names = {"primary"};
  metric_names.insert(metric_names.end(), variant_names.begin(), variant_names.end());
  report::ReportData data;
  data.experiment = plan.experiment;
  data.cases = cases;
  data.lightings = lightings;
  data.matchers = matchers;
  data.gt_cases = gt_case_list;
  data.metric_names = metric_names;
  data.case_frames = case_frames;
  data.series = series;
  data.seed = seed;
  data.maps = plan.evaluation.maps;
  data.decisive_gap = plan.evaluation.decisive_gap;
  const report::ValidationSection validation = report::BuildValidation(data);
  const auto verdicts = report::BuildVerdicts(data, validation);
  const report::DisagreementSection disagreement_section =
      report::BuildDisagreement(data, disagreement);
  std::map<std::string, std::string> prediction_winner;
  for (const auto& v : verdicts) prediction_winner[v.name] = v.prediction_winner;

  // ---- Prediction-error variants side by side.
  Table var;
  std::string var_csv = "case,matcher,metric,m_N,frames\n";
  if (!variant_names.empty()) {
    var.header = {"matcher"};
    for (const auto& c : cases)
      for (const auto& metric : metric_names) var.header.push_back(c + " " + metric);
    for (size_t m = 0; m < matchers.size(); ++m) {
      std::vector<std::string> row = {matchers[m]};
      for (const auto& c : cases)
        for (const auto& metric : metric_names) {
          const Series& s = series[{c, matchers[m]}];
          const auto& v = metric == "primary" ? s.n : s.variants.at(metric);
          row.push_back(Fmt(Mean(v)));
          var_csv += CsvField(c) + "," + CsvField(matchers[m]) + "," + metric + "," +
                     Fmt(Mean(v), 4) + "," + std::to_string(Finite(v).size()) + "\n";
        }
      var.rows.push_back(row);
    }
  }

  // ---- Timing (not part of the deterministic tables).
  Table timing;
  timing.header = {"matcher", "jobs", "match s (mean)", "job CPU s (mean)", "peak RSS MB (max)"};
  std::string timing_csv = "matcher,jobs,match_seconds_mean,cpu_seconds_mean,peak_rss_mb_max\n";
  for (const auto& m : matchers) {
    std::vector<double> ms, cpu, rss;
    for (const auto& c : cases) {
      const Series& s = series[{c, m}];
      ms.insert(ms.end(), s.match_seconds.begin(), s.match_seconds.end());
      cpu.insert(cpu.end(), s.cpu_seconds.begin(), s.cpu_seconds.end());
      rss.insert(rss.end(), s.peak_rss_mb.begin(), s.peak_rss_mb.end());
    }
    const auto frss = Finite(rss);
    const double max_rss = frss.empty() ? kNaN : *std::max_element(frss.begin(), frss.end());
    timing.rows.push_back(
        {m, std::to_string(ms.size()), Fmt(Mean(ms), 3), Fmt(Mean(cpu), 3), Fmt(max_rss, 0)});
    timing_csv += CsvField(m) + "," + std::to_string(ms.size()) + "," + Fmt(Mean(ms), 4) + "," +
                  Fmt(Mean(cpu), 4) + "," + Fmt(max_rss, 1) + "\n";
  }

  // ---- Files.
  const std::string& experiment = plan.experiment;
  std::string status_line = std::to_string(summary.ok) + " of " + std::to_string(summary.jobs) +
                            " jobs finished, " + std::to_string(summary.failed) + " failed, " +
                            std::to_string(summary.missing) + " not run yet.\n";
  std::string md =
      "# " + experiment + ": Table 1\n\n" + status_line + "\n" + t1.Markdown() + "\n" + table1_note;
  WriteText(out / "table1.md", md);
  WriteText(out / "table1.csv", table1_csv);
  if (calibration.Any()) {
    WriteText(out / "calibration.md", calibration.Markdown(experiment, cases, matchers));
    WriteText(out / "calibration.csv", calibration.Csv(cases, matchers));
  }
  {
    std::string tex = "% thirdeye report: " + experiment + " (generated)\n\\begin{tabular}{l";
    for (size_t i = 1; i < t1.header.size(); ++i) tex += "r";
    tex += "}\n\\toprule\n";
    for (size_t i = 0; i < t1.header.size(); ++i)
      tex += (i ? " & " : "") + TexEscape(t1.header[i] == "σ²" ? "$\\sigma^2$" : t1.header[i]);
    tex += " \\\\\n\\midrule\n";
    for (size_t r = 0; r < t1.rows.size(); ++r) {
      for (size_t i = 0; i < t1.rows[r].size(); ++i) {
        const std::string cell = t1.rows[r][i] == "–" ? "--" : TexEscape(t1.rows[r][i]);
        tex +=
            (i ? " & " : "") + (t1.bold[r][i] && !cell.empty() ? "\\textbf{" + cell + "}" : cell);
      }
      tex += " \\\\\n";
    }
    tex += "\\bottomrule\n\\end{tabular}\n";
    WriteText(out / "table1.tex", tex);
  }
  WriteText(out / "frames.csv", frames_csv);
  if (any_gt) {
    WriteText(out / "ground_truth.md", "# " + experiment +
                                           ": ground truth (bad > 1 px, non-occluded, %)\n\n" +
                                           gt.Markdown() +
                                           "\nRanks: 1 = best; 'rank m_N' is the rank by the "
                                           "prediction error in the same case.\n");
    WriteText(out / "ground_truth.csv", gt_csv);
    WriteText(out / "validation.md", report::ValidationMarkdown(data, validation, verdicts));
    WriteText(out / "validation.csv", validation.csv);
    if (disagreement_section.any) {
      WriteText(out / "disagreement.md", report::DisagreementMarkdown(data, disagreement_section));
      WriteText(out / "disagreement.csv", disagreement_section.csv);
    }
  }
  if (!variant_names.empty()) {
    WriteText(out / "variants.md",
              "# " + experiment + ": m_N by prediction-error variant\n\n" + var.Markdown());
    WriteText(out / "variants.csv", var_csv);
  }
  WriteText(out / "timing.csv", timing_csv);
  {
    std::string f = "# " + experiment + ": failed jobs\n\n";
    if (failures.empty()) f += "None.\n";
    for (const auto& x : failures)
      f += "- `" + x.at("id").get<std::string>() + "`: " + x.at("error").get<std::string>() + "\n";
    WriteText(out / "failures.md", f);
  }
  nlohmann::json summary_json = {
      {"experiment", experiment}, {"fingerprint", plan.fingerprint},
      {"jobs", summary.jobs},     {"ok", summary.ok},
      {"failed", summary.failed}, {"missing", summary.missing},
      {"cases", cases},           {"matchers", matchers},
      {"table1", table1_json},    {"validation", validation.json},
      {"failures", failures},     {"verdict", report::VerdictsJson(verdicts)}};
  WriteText(out / "summary.json", summary_json.dump(1) + "\n");

  // ---- Plots (matplotlib), then the page that shows everything.
  if (options.plots && plan.outputs.plots) {
    std::string script;
    try {
      script = report::FindPlotScript(options.plot_script);
    } catch (const InputError& e) {
      // The tables stand without the plots; the message says how to get them.
      spdlog::error("report: no plots: {}", e.what());
    }
    if (!script.empty()) {
      // Debian's python3-matplotlib belongs to /usr/bin/python3, which a
      // python3 earlier on PATH (pyenv, conda) may hide; THIRDEYE_PYTHON wins.
      std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
      if (const char* p = std::getenv("THIRDEYE_PYTHON"); p && *p) python = p;
      const std::string cmd = python + " '" + script + "' '" + out.string() + "'";
      const int rc = std::system(cmd.c_str());
      summary.plots_written = rc == 0;
      if (rc != 0)
        spdlog::warn("report: plotting failed ({}); tables are complete without the plots", cmd);
    }
  }

  std::string html =
      "<!doctype html>\n<html><head><meta charset=utf-8><title>thirdeye: " +
      HtmlEscape(experiment) +
      "</title>\n<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 "
      "1em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid "
      "#ccc;padding:2px 6px;text-align:right}td.l{text-align:left}th{background:#eee}"
      "img{max-width:100%}figure{display:inline-block;margin:4px;text-align:center;font-size:"
      "small}figure img{width:220px}.ex "
      "td{vertical-align:top}</style></head><body>\n<h1>thirdeye: " +
      HtmlEscape(experiment) + "</h1>\n<p>" + HtmlEscape(plan.description) + "</p>\n<p>" +
      HtmlEscape(status_line) + " Plan " + HtmlEscape(plan.fingerprint) + ".</p>\n";
  html += report::VerdictHtml(data, verdicts);
  html += "<h2>Table 1: m<sub>N</sub> and &sigma;<sup>2</sup> of N(t)</h2>\n" + t1.Html() + "<p>" +
          HtmlEscape(table1_note) + "</p>\n";
  const fs::path plots = out / "plots";
  auto plot = [&](const std::string& file, const std::string& caption) {
    if (fs::exists(plots / file))
      html += "<figure><img style='width:auto;max-width:100%' src='plots/" + file +
              "'><figcaption>" + HtmlEscape(caption) + "</figcaption></figure>\n";
  };
  plot("mn_bar.png", "m_N per case with 95 % bootstrap intervals");
  for (const auto& c : cases) plot("nt_" + c + ".png", "N(t) over the frames of " + c);
  if (any_gt) {
    html += "<h2>Ground truth</h2>\n" + gt.Html() + "<h2>Validation of the metric</h2>\n" +
            validation.table.Html() + "<p>" + HtmlEscape(Describe(data.maps)) + ".</p>\n";
    for (const auto& c : gt_case_list)
      plot("validation_" + c + ".png", "N(t) against bad > 1 px, " + c);
    if (disagreement_section.any)
      html += report::DisagreementHtml(disagreement_section, plan, out.string(), prediction_winner);
  }
  if (!variant_names.empty()) html += "<h2>Prediction-error variants</h2>\n" + var.Html();
  html += "<h2>Examples</h2>\n";
  for (const PlannedJob& job : plan.jobs) {
    if (!plan.FrameOf(job).example || job.matcher != 0) continue;
    const std::string &c = job.case_name, &f = job.frame_id;
    const fs::path frame_dir = fs::path(ExampleDir(out.string(), job)).parent_path();
    const std::string rel = "examples/" + c + "/" + f + "/";
    html += "<h3>" + HtmlEscape(c) + ", frame " + HtmlEscape(f) + "</h3>\n<div>";
    for (const char* img : {"left.png", "third.png", "gt_disparity.png"})
      if (fs::exists(frame_dir / img))
        html +=
            "<figure><img src='" + rel + img + "'><figcaption>" + img + "</figcaption></figure>";
    html +=
        "</div>\n<table class=ex><tr><th>matcher</th><th>disparity</th><th>synthesized third "
        "view</th><th>error</th><th>accurate</th><th>disagreement with ground truth</th></tr>\n";
    for (const auto& m : matchers) {
      if (!fs::exists(frame_dir / m)) continue;
      html += "<tr><td class=l>" + HtmlEscape(m) + "</td>";
      for (const char* img : {"disparity.png", "synthesized.png", "error.png", "accurate.png"})
        html += "<td><img style='width:220px' src='" + rel + m + "/" + img + "'></td>";
      html += fs::exists(frame_dir / m / "disagreement.png")
                  ? "<td><img style='width:440px' src='" + rel + m + "/disagreement.png'></td>"
                  : "<td></td>";
      html += "</tr>\n";
    }
    html += "</table>\n";
  }
  html += "<h2>Time and memory per job</h2>\n" + timing.Html();
  html += "<h2>Failed jobs</h2>\n";
  if (failures.empty()) html += "<p>None.</p>\n";
  for (const auto& x : failures)
    html +=
        "<p><code>" + HtmlEscape(x.at("id")) + "</code>: " + HtmlEscape(x.at("error")) + "</p>\n";
  html += "<h2>Runs</h2>\n<ul>\n";
  for (const auto& d : run_dirs) {
    const fs::path runs = fs::path(d) / "runs";
    if (!fs::is_directory(runs)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(runs)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& p : files) {
      std::ifstream in(p);
      try {
        const nlohmann::json r = nlohmann::json::parse(in);
        html += "<li>" + HtmlEscape(r.value("started_utc", "")) + ": shard " +
                HtmlEscape(r.value("shard", "")) + ", " + std::to_string(r.value("jobs_ran", 0)) +
                " jobs in " + Fmt(r.value("seconds", 0.0), 0) + " s on " +
                HtmlEscape(r.value("machine", "")) + ", commit " +
                HtmlEscape(r.value("thirdeye_commit", "")) + "</li>\n";
      } catch (const nlohmann::json::exception&) {
      }
    }
  }
  html += "</ul>\n</body></html>\n";
  WriteText(out / "index.html", html);
  return summary;
}

}  // namespace thirdeye::experiments
