#include "experiments/report_tables.h"

#include <algorithm>
#include <cmath>

namespace thirdeye::experiments::report {

namespace {

// One row per matcher, opening with its name (not bold).
void StartRows(const std::vector<std::string>& matchers, Table& t) {
  t.rows.assign(matchers.size(), {});
  t.bold.assign(matchers.size(), {});
  for (size_t m = 0; m < matchers.size(); ++m) {
    t.rows[m].push_back(matchers[m]);
    t.bold[m].push_back(false);
  }
}

}  // namespace

Table1 BuildTable1(const ReportData& data, const Table1Stats& stats,
                   const CalibrationSpreads& calibration) {
  const auto& cases = data.cases;
  const auto& matchers = data.matchers;
  Table1 t1;
  t1.csv = "case,lighting,matcher,m_N,var_N,frames,ci_lower,ci_upper,rank,best,p_vs_best" +
           std::string(calibration.Any() ? ",calib_std" : "") + "\n";
  Table& t = t1.table;
  t.header = {"matcher"};
  for (const auto& c : cases) {
    t.header.push_back(c + " m_N");
    t.header.push_back("σ²");
    if (calibration.Has(c)) t.header.push_back("± calib");
  }
  t.header.push_back("mean m_N");
  t.header.push_back("mean rank");
  StartRows(matchers, t);
  for (size_t c = 0; c < cases.size(); ++c)
    for (size_t m = 0; m < matchers.size(); ++m) {
      const MatcherCaseStats& st = stats.cells[c][m];
      const bool none = st.frames == 0;
      const int failed = data.At(cases[c], matchers[m]).failed;
      t.rows[m].push_back(none ? "–" : Fmt(st.mean) + (failed > 0 ? "*" : ""));
      t.rows[m].push_back(none ? "" : Fmt(st.variance));
      t.bold[m].push_back(st.best);
      t.bold[m].push_back(false);
      if (calibration.Has(cases[c])) {
        t.rows[m].push_back(calibration.Cell(cases[c], matchers[m]));
        t.bold[m].push_back(false);
      }
      t1.csv +=
          CsvField(cases[c]) + "," + CsvField(data.lightings[c]) + "," + CsvField(matchers[m]) +
          "," + Fmt(st.mean, 4) + "," + Fmt(st.variance, 4) + "," + std::to_string(st.frames) +
          "," + Fmt(st.ci.lower, 4) + "," + Fmt(st.ci.upper, 4) + "," + Fmt(st.rank, 1) + "," +
          (st.best ? "1" : "0") + "," + Fmt(st.p_vs_best, 4) +
          (calibration.Any() ? "," + Fmt(calibration.Summarize(cases[c], matchers[m]).stddev, 4)
                             : "") +
          "\n";
      t1.json.push_back({{"case", cases[c]},
                         {"matcher", matchers[m]},
                         {"m_N", OrNull(st.mean)},
                         {"var_N", OrNull(st.variance)},
                         {"frames", st.frames},
                         {"ci", {OrNull(st.ci.lower), OrNull(st.ci.upper)}},
                         {"rank", OrNull(st.rank)},
                         {"best", st.best},
                         {"p_vs_best", OrNull(st.p_vs_best)}});
    }
  for (size_t m = 0; m < matchers.size(); ++m) {
    t.rows[m].push_back(Fmt(stats.overall_mean[m]));
    t.bold[m].push_back(static_cast<int>(m) == stats.overall_best);
    t.rows[m].push_back(Fmt(stats.mean_rank[m], 1));
    t.bold[m].push_back(false);
  }
  t1.note =
      "m_N: mean of N(t) over the frames (percent of pixels whose third view is predicted "
      "within tolerance; higher is better); σ²: its variance over the frames with 1/T (the "
      "study's eq. 2-3). Bold: best per case and overall. '*': some frames failed (see "
      "failures.md); means are over the frames that finished (table1.csv: frames). "
      "table1.csv adds 95 % bootstrap intervals and the two-sided Wilcoxon "
      "signed-rank p against the case's best over paired frames (" +
      std::to_string(stats.significant_pairs) + " pairs below 0.05)." +
      (calibration.Any() ? " ± calib: how much m_N moves over rigs drawn from the calibration's "
                           "uncertainty of the third camera (std; calibration.md)."
                         : "") +
      "\n";
  return t1;
}

CsvTable BuildGroundTruthTable(const ReportData& data) {
  const auto& matchers = data.matchers;
  CsvTable gt;
  gt.csv = "case,matcher,bad1_nonocc,density,rank_ground_truth,rank_prediction\n";
  Table& t = gt.table;
  t.header = {"matcher"};
  for (const auto& c : data.gt_cases) {
    t.header.push_back(c + " bad>1");
    t.header.push_back("rank GT");
    t.header.push_back("rank m_N");
  }
  StartRows(matchers, t);
  for (const auto& c : data.gt_cases) {
    std::vector<double> bad(matchers.size()), mn(matchers.size());
    for (size_t m = 0; m < matchers.size(); ++m) {
      bad[m] = Mean(data.At(c, matchers[m]).bad1);
      mn[m] = Mean(data.At(c, matchers[m]).n);
    }
    const auto rg = RankBy(bad, false), rn = RankBy(mn, true);
    for (size_t m = 0; m < matchers.size(); ++m) {
      t.rows[m].push_back(Fmt(bad[m]));
      t.rows[m].push_back(Fmt(rg[m], 1));
      t.rows[m].push_back(Fmt(rn[m], 1));
      t.bold[m].insert(t.bold[m].end(), {rg[m] == 1.0, false, false});
      gt.csv += CsvField(c) + "," + CsvField(matchers[m]) + "," + Fmt(bad[m], 4) + "," +
                Fmt(Mean(data.At(c, matchers[m]).density), 2) + "," + Fmt(rg[m], 1) + "," +
                Fmt(rn[m], 1) + "\n";
    }
  }
  return gt;
}

CsvTable BuildVariantsTable(const ReportData& data) {
  CsvTable var;
  var.csv = "case,matcher,metric,m_N,frames\n";
  if (data.metric_names.size() <= 1) return var;
  var.table.header = {"matcher"};
  for (const auto& c : data.cases)
    for (const auto& metric : data.metric_names) var.table.header.push_back(c + " " + metric);
  for (const auto& m : data.matchers) {
    std::vector<std::string> row = {m};
    for (const auto& c : data.cases)
      for (const auto& metric : data.metric_names) {
        const Series& s = data.At(c, m);
        const auto& v = metric == "primary" ? s.n : s.variants.at(metric);
        row.push_back(Fmt(Mean(v)));
        var.csv += CsvField(c) + "," + CsvField(m) + "," + metric + "," + Fmt(Mean(v), 4) + "," +
                   std::to_string(Finite(v).size()) + "\n";
      }
    var.table.rows.push_back(row);
  }
  return var;
}

CsvTable BuildTimingTable(const ReportData& data) {
  CsvTable timing;
  timing.table.header = {"matcher", "jobs", "match s (mean)", "job CPU s (mean)",
                         "peak RSS MB (max)"};
  timing.csv = "matcher,jobs,match_seconds_mean,cpu_seconds_mean,peak_rss_mb_max\n";
  for (const auto& m : data.matchers) {
    std::vector<double> ms, cpu, rss;
    for (const auto& c : data.cases) {
      const Series& s = data.At(c, m);
      ms.insert(ms.end(), s.match_seconds.begin(), s.match_seconds.end());
      cpu.insert(cpu.end(), s.cpu_seconds.begin(), s.cpu_seconds.end());
      rss.insert(rss.end(), s.peak_rss_mb.begin(), s.peak_rss_mb.end());
    }
    const auto frss = Finite(rss);
    const double max_rss = frss.empty() ? kNaN : *std::max_element(frss.begin(), frss.end());
    timing.table.rows.push_back(
        {m, std::to_string(ms.size()), Fmt(Mean(ms), 3), Fmt(Mean(cpu), 3), Fmt(max_rss, 0)});
    timing.csv += CsvField(m) + "," + std::to_string(ms.size()) + "," + Fmt(Mean(ms), 4) + "," +
                  Fmt(Mean(cpu), 4) + "," + Fmt(max_rss, 1) + "\n";
  }
  return timing;
}

std::string FramesCsv(const Plan& plan, const RunRecords& records) {
  std::string csv = "case,frame,frame_index,matcher,status,n_t,bad1_nonocc,density\n";
  for (size_t j = 0; j < plan.jobs.size(); ++j) {
    const PlannedJob& job = plan.jobs[j];
    const JobOutcome& o = records.outcomes.at(j);
    const Series& s = records.data.At(job.case_name, job.matcher_label);
    const size_t fi = o.frame_index;
    csv += CsvField(job.case_name) + "," + CsvField(job.frame_id) + "," + std::to_string(fi) + "," +
           CsvField(job.matcher_label) + "," + o.status + "," + Fmt(s.n[fi], 4) + "," +
           Fmt(s.bad1[fi], 4) + "," + Fmt(s.density[fi], 2) + "\n";
  }
  return csv;
}

std::string StatusLine(const RunRecords& records) {
  return std::to_string(records.ok) + " of " + std::to_string(records.outcomes.size()) +
         " jobs finished, " + std::to_string(records.failed) + " failed, " +
         std::to_string(records.missing) + " not run yet.\n";
}

ReportContent BuildReportContent(const Plan& plan, const RunRecords& records) {
  const ReportData& data = records.data;
  ReportContent r;
  r.status_line = StatusLine(records);
  r.table1 = BuildTable1(data, ComputeTable1Stats(data), records.calibration);
  r.ground_truth = BuildGroundTruthTable(data);
  r.variants = BuildVariantsTable(data);
  r.timing = BuildTimingTable(data);
  r.frames_csv = FramesCsv(plan, records);
  r.validation = BuildValidation(data);
  r.verdicts = BuildVerdicts(data, r.validation);
  r.disagreement = BuildDisagreement(data, records.disagreement);
  return r;
}

}  // namespace thirdeye::experiments::report
