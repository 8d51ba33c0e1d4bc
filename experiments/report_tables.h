// The report's tables as data: cells (rendered as Markdown, HTML or TeX by
// the writers), CSV text and JSON, built from the gathered records without
// touching the file system.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/report_disagreement.h"
#include "experiments/report_gather.h"
#include "experiments/report_parts.h"
#include "experiments/report_statistics.h"
#include "experiments/report_validation.h"

namespace thirdeye::experiments::report {

// A table and its CSV file.
struct CsvTable {
  Table table;
  std::string csv;
};

// Table 1: m_N and σ² per case (and ± calib where the case has a spread),
// mean m_N and mean rank; table1.csv adds intervals, ranks and p values.
struct Table1 {
  Table table;
  std::string csv;
  nlohmann::json json = nlohmann::json::array();  // summary.json "table1"
  std::string note;                               // under the table
};
Table1 BuildTable1(const ReportData& data, const Table1Stats& stats,
                   const CalibrationSpreads& calibration);

// Bad > 1 px per matcher in each case with ground truth, its rank and the rank by m_N.
CsvTable BuildGroundTruthTable(const ReportData& data);
// m_N of every metric (primary and variants) per case; empty without variants.
CsvTable BuildVariantsTable(const ReportData& data);
// Time and memory per matcher over all its ok jobs (not deterministic).
CsvTable BuildTimingTable(const ReportData& data);
// frames.csv: one line per job with its status and numbers.
std::string FramesCsv(const Plan& plan, const RunRecords& records);
// "K of N jobs finished, F failed, M not run yet.\n"
std::string StatusLine(const RunRecords& records);

// Everything the report's files and page show.
struct ReportContent {
  std::string status_line;
  Table1 table1;
  CsvTable ground_truth, variants, timing;
  std::string frames_csv;
  ValidationSection validation;
  std::vector<CaseVerdict> verdicts;
  DisagreementSection disagreement;
};
ReportContent BuildReportContent(const Plan& plan, const RunRecords& records);

}  // namespace thirdeye::experiments::report
