// The report's validation of N(t) against ground truth (validation.md/.csv)
// and the verdict that opens validation.md and index.html: per case, can N(t)
// be trusted to rank the matchers, and which matcher wins by N(t) and by
// ground truth.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/validation.h"
#include "experiments/report_parts.h"

namespace thirdeye::experiments::report {

struct ValidationSection {
  Table table;          // one row per (scope, metric)
  std::string csv;      // validation.csv
  nlohmann::json json;  // summary.json "validation"
  // The primary metric's validation per case with ground truth (by case name).
  std::map<std::string, eval::ValidationReport> primary;
  // The primary metric's agreement per case by how far apart ground truth
  // puts the two matchers of a pair (eval::kGapBands): what N(t) resolves.
  Table resolution;
};

// Per case and over all cases, for the primary metric and every variant.
ValidationSection BuildValidation(const ReportData& data);

struct CaseVerdict {
  std::string name, lighting;
  bool has_ground_truth = false;
  eval::Trust trust = eval::Trust::kUndetermined;
  std::string decisive;                                  // DescribeDecisiveAgreement
  std::string spearman;                                  // "0.53 [0.45, 0.61]"
  std::string best_by_prediction, best_by_ground_truth;  // with their m_N / mean bad1
  std::string prediction_winner;                         // the matcher's label alone
  bool same_winner = false;
};

std::vector<CaseVerdict> BuildVerdicts(const ReportData& data, const ValidationSection& v,
                                       const eval::TrustRule& rule = {});
// The verdict section: the rule, the maps compared, a table and one sentence per case.
std::string VerdictMarkdown(const ReportData& data, const std::vector<CaseVerdict>& verdicts,
                            const eval::TrustRule& rule = {});
std::string VerdictHtml(const ReportData& data, const std::vector<CaseVerdict>& verdicts,
                        const eval::TrustRule& rule = {});
// The verdicts for summary.json.
nlohmann::json VerdictsJson(const std::vector<CaseVerdict>& verdicts,
                            const eval::TrustRule& rule = {});
// What the resolution table shows, for its caption.
std::string ResolutionNote();
// validation.md: the verdict, then the validation table and its notes, then
// the resolution table.
std::string ValidationMarkdown(const ReportData& data, const ValidationSection& v,
                               const std::vector<CaseVerdict>& verdicts);

}  // namespace thirdeye::experiments::report
