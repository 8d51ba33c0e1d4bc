#include "experiments/report_html.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "eval/maps.h"

namespace fs = std::filesystem;

namespace thirdeye::experiments::report {

namespace {

std::string PageHead(const Plan& plan, const std::string& status_line) {
  return "<!doctype html>\n<html><head><meta charset=utf-8><title>thirdeye: " +
         HtmlEscape(plan.experiment) +
         "</title>\n<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 "
         "1em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid "
         "#ccc;padding:2px 6px;text-align:right}td.l{text-align:left}th{background:#eee}"
         "img{max-width:100%}figure{display:inline-block;margin:4px;text-align:center;font-size:"
         "small}figure img{width:220px}.ex "
         "td{vertical-align:top}</style></head><body>\n<h1>thirdeye: " +
         HtmlEscape(plan.experiment) + "</h1>\n<p>" + HtmlEscape(plan.description) + "</p>\n<p>" +
         HtmlEscape(status_line) + " Plan " + HtmlEscape(plan.fingerprint) + ".</p>\n";
}

// A figure of plots/`file`, or nothing when the plot was not written.
std::string PlotFigure(const fs::path& out, const std::string& file, const std::string& caption) {
  if (!fs::exists(out / "plots" / file)) return "";
  return "<figure><img style='width:auto;max-width:100%' src='plots/" + file + "'><figcaption>" +
         HtmlEscape(caption) + "</figcaption></figure>\n";
}

// Per example frame its inputs, then one row per matcher of its maps.
std::string ExamplesSection(const Plan& plan, const std::vector<std::string>& matchers,
                            const std::string& out_dir) {
  std::string html = "<h2>Examples</h2>\n";
  for (const PlannedJob& job : plan.jobs) {
    if (!plan.FrameOf(job).example || job.matcher != 0) continue;
    const std::string &c = job.case_name, &f = job.frame_id;
    const fs::path frame_dir = fs::path(ExampleDir(out_dir, job)).parent_path();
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
  return html;
}

std::string FailuresSection(const std::vector<JobFailure>& failures) {
  std::string html = "<h2>Failed jobs</h2>\n";
  if (failures.empty()) html += "<p>None.</p>\n";
  for (const auto& x : failures)
    html += "<p><code>" + HtmlEscape(x.id) + "</code>: " + HtmlEscape(x.error) + "</p>\n";
  return html;
}

// One line per run summary (DIR/runs/*.json) of every run directory.
std::string RunsSection(const std::vector<std::string>& run_dirs) {
  std::string html = "<h2>Runs</h2>\n<ul>\n";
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
  return html + "</ul>\n";
}

}  // namespace

std::string ReportHtml(const Plan& plan, const RunRecords& records, const ReportContent& content,
                       const std::vector<std::string>& run_dirs, const std::string& out_dir) {
  const ReportData& data = records.data;
  const fs::path out = out_dir;
  std::string html = PageHead(plan, content.status_line);
  html += VerdictHtml(data, content.verdicts);
  html += "<h2>Table 1: m<sub>N</sub> and &sigma;<sup>2</sup> of N(t)</h2>\n" +
          content.table1.table.Html() + "<p>" + HtmlEscape(content.table1.note) + "</p>\n";
  html += PlotFigure(out, "mn_bar.png", "m_N per case with 95 % bootstrap intervals");
  for (const auto& c : data.cases)
    html += PlotFigure(out, "nt_" + c + ".png", "N(t) over the frames of " + c);
  if (!data.gt_cases.empty()) {
    html += "<h2>Ground truth</h2>\n" + content.ground_truth.table.Html() +
            "<h2>Validation of the metric</h2>\n" + content.validation.table.Html() + "<p>" +
            HtmlEscape(eval::Describe(data.maps)) + ".</p>\n";
    if (!content.validation.resolution.rows.empty())
      html += "<h3>What N(t) resolves: agreement by ground-truth gap</h3>\n" +
              content.validation.resolution.Html() + "<p>" + HtmlEscape(ResolutionNote()) +
              "</p>\n";
    for (const auto& c : data.gt_cases)
      html += PlotFigure(out, "validation_" + c + ".png", "N(t) against bad > 1 px, " + c);
    if (content.disagreement.any) {
      std::map<std::string, std::string> prediction_winner;
      for (const auto& v : content.verdicts) prediction_winner[v.name] = v.prediction_winner;
      html += DisagreementHtml(content.disagreement, plan, out_dir, prediction_winner);
    }
  }
  if (data.metric_names.size() > 1)
    html += "<h2>Prediction-error variants</h2>\n" + content.variants.table.Html();
  html += ExamplesSection(plan, data.matchers, out_dir);
  html += "<h2>Time and memory per job</h2>\n" + content.timing.table.Html();
  html += FailuresSection(records.failures);
  html += RunsSection(run_dirs);
  return html + "</body></html>\n";
}

}  // namespace thirdeye::experiments::report
