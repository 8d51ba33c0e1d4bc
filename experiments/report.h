// The report of an experiment: the study's Table 1 (m_N and sigma^2 of every
// matcher in every case, best marked, paired tests against the best), the
// ground-truth table and the validation of the metric wherever ground truth
// exists, the prediction-error variants, timing, failures, plots and an
// index.html. Built from the job records of one or more run directories of
// the same plan (the shards of a run), so it can be regenerated at any time.
#pragma once

#include <string>
#include <vector>

namespace thirdeye::experiments {

struct ReportOptions {
  std::string out_dir;      // where the report goes ("" = the first run directory)
  bool plots = true;        // run the plotting script (python3 + matplotlib)
  std::string plot_script;  // "" = FindPlotScript's search (report_parts.h)
};

struct ReportSummary {
  int jobs = 0;  // in the plan
  int ok = 0, failed = 0, missing = 0;
  bool plots_written = false;
  std::string out_dir;
};

// Throws InputError when a directory is not a run directory or the plans of
// the directories differ (naming them).
ReportSummary WriteReport(const std::vector<std::string>& run_dirs, const ReportOptions& options);

}  // namespace thirdeye::experiments
