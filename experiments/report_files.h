// The report's files beside index.html: Markdown, CSV and TeX renderings of
// the tables, the failures and summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/plan.h"
#include "experiments/report_gather.h"
#include "experiments/report_tables.h"

namespace thirdeye::experiments::report {

// table1.tex: a booktabs tabular of the table, bold cells in \textbf, "–" as "--".
std::string TableTex(const std::string& experiment, const Table& table);
// failures.md: one line per failed job, "None." without any.
std::string FailuresMarkdown(const std::string& experiment,
                             const std::vector<JobFailure>& failures);
nlohmann::json SummaryJson(const Plan& plan, const RunRecords& records,
                           const ReportContent& content);

// Writes table1.{md,csv,tex}, frames.csv, timing.csv, failures.md and
// summary.json, and where their data exist calibration.{md,csv},
// ground_truth.{md,csv}, validation.{md,csv}, disagreement.{md,csv} and
// variants.{md,csv} into `out_dir`.
void WriteReportFiles(const std::string& out_dir, const Plan& plan, const RunRecords& records,
                      const ReportContent& content);

}  // namespace thirdeye::experiments::report
