#include "experiments/report_validation.h"

#include <cmath>

#include "core/error.h"
#include "core/log.h"
#include "eval/json.h"

namespace thirdeye::experiments::report {

namespace {

// The entries of one scope ("all" or a case) for one metric: every frame
// where both the metric and ground truth have a number.
std::vector<eval::ValidationEntry> EntriesOf(const ReportData& d, const std::string& scope,
                                             const std::string& metric) {
  std::vector<eval::ValidationEntry> entries;
  for (const auto& c : d.gt_cases) {
    if (scope != "all" && scope != c) continue;
    for (const auto& m : d.matchers) {
      const Series& s = d.At(c, m);
      const auto& score = metric == "primary" ? s.n : s.variants.at(metric);
      for (size_t f = 0; f < s.n.size(); ++f)
        if (std::isfinite(score[f]) && std::isfinite(s.bad1[f]))
          entries.push_back({c + "/" + d.case_frames.at(c)[f], m, score[f], s.bad1[f]});
    }
  }
  return entries;
}

std::string WithInterval(double mean, const eval::Interval& i, int digits) {
  if (!std::isfinite(mean)) return "";
  return Fmt(mean, digits) + " [" + Fmt(i.lower, digits) + ", " + Fmt(i.upper, digits) + "]";
}

std::vector<std::string> Row(const std::string& scope, const std::string& metric,
                             const eval::ValidationReport& r) {
  return {scope,
          metric,
          std::to_string(r.frames.size()),
          eval::DescribeDecisiveAgreement(r),
          WithInterval(r.spearman.mean, r.spearman_interval, 3),
          WithInterval(r.kendall.mean, r.kendall_interval, 3),
          Fmt(r.pearson, 3),
          Fmt(100 * r.best_agreement, 0) + " %",
          Fmt(r.spearman_of_means, 3),
          Fmt(r.kendall_of_means, 3)};
}

std::string CsvRow(const std::string& scope, const std::string& metric,
                   const eval::ValidationReport& r) {
  const double values[] = {r.decisive_agreement,
                           r.decisive_interval.lower,
                           r.decisive_interval.upper,
                           r.spearman.mean,
                           r.spearman_interval.lower,
                           r.spearman_interval.upper,
                           r.kendall.mean,
                           r.kendall_interval.lower,
                           r.kendall_interval.upper,
                           r.pearson,
                           r.best_agreement,
                           r.spearman_of_means,
                           r.kendall_of_means};
  std::string s = CsvField(scope) + "," + metric + "," + std::to_string(r.frames.size()) + "," +
                  Fmt(r.decisive_gap, 2) + "," + std::to_string(r.decisive_pairs);
  for (double v : values) {
    s += ',';  // not "," + Fmt(): GCC 12 warns (-Wrestrict) on that concatenation
    s += Fmt(v, 4);
  }
  return s + "\n";
}

// The matcher with the best mean of `values` (highest or lowest), as "name (value)".
std::string Winner(const ReportData& d, const std::string& c, bool by_prediction) {
  std::string best;
  double best_value = kNaN;
  for (const auto& m : d.matchers) {
    const double v = Mean(by_prediction ? d.At(c, m).n : d.At(c, m).bad1);
    if (!std::isfinite(v)) continue;
    if (!std::isfinite(best_value) || (by_prediction ? v > best_value : v < best_value)) {
      best = m;
      best_value = v;
    }
  }
  if (best.empty()) return "";
  return best + " (" + Fmt(best_value, 1) + (by_prediction ? ")" : " %)");
}

std::string Name(const std::string& winner) { return winner.substr(0, winner.find(' ')); }

std::string Sentence(const CaseVerdict& v) {
  std::string s = "**" + v.name + "**";
  if (v.lighting != v.name) s += " (" + v.lighting + ")";
  if (!v.has_ground_truth)
    return s + ": no ground truth, so N(t) cannot be checked here; it picks " +
           v.best_by_prediction + ".";
  if (v.trust == eval::Trust::kTrusted)
    s += ": N(t) can be trusted to rank the matchers here";
  else if (v.trust == eval::Trust::kNotTrusted)
    s += ": N(t) cannot be trusted to rank the matchers here";
  else
    s += ": whether N(t) ranks the matchers as ground truth does is undetermined";
  s += " (decisive pairs " + v.decisive + "; Spearman " + v.spearman + "). ";
  if (v.same_winner)
    return s + "N(t) and ground truth pick the same matcher, " + Name(v.best_by_prediction) + ".";
  return s + "N(t) picks " + v.best_by_prediction + ", ground truth " + v.best_by_ground_truth +
         ".";
}

Table VerdictTable(const std::vector<CaseVerdict>& verdicts) {
  Table t;
  t.header = {"case",
              "lighting",
              "N(t) here",
              "decisive-pair agreement [95 % CI], pairs",
              "Spearman mean [95 % CI]",
              "best by N(t) (m_N)",
              "best by ground truth (mean bad1)"};
  for (const auto& v : verdicts) {
    t.rows.push_back({v.name, v.lighting,
                      v.has_ground_truth ? ToString(v.trust) : "no ground truth", v.decisive,
                      v.spearman, v.best_by_prediction, v.best_by_ground_truth});
    t.bold.push_back({false, false, true, false, false, false, false});
  }
  return t;
}

std::string RuleText(const ReportData& d, const eval::TrustRule& rule) {
  return "Rule: N(t) is trusted in a case when " + rule.ToString() +
         " (the primary metric; a pair of matchers on one frame is decisive when their bad > 1 px "
         "differ by at least " +
         Fmt(d.decisive_gap, 1) +
         " points, and a tie in N(t) counts half; 95 % bootstrap intervals over frames). "
         "Undetermined: no decisive pairs. Maps: " +
         eval::Describe(d.maps) + ".";
}

// One row per case: agreement (pairs) in each gap band of the primary metric.
Table ResolutionTable(const ReportData& d, const ValidationSection& v) {
  Table t;
  t.header = {"case"};
  for (const auto& c : d.gt_cases) {
    const auto it = v.primary.find(c);
    if (it == v.primary.end()) continue;
    if (t.header.size() == 1)
      for (const auto& b : it->second.by_gap) t.header.push_back(eval::GapBandName(b) + " points");
    std::vector<std::string> row = {c};
    for (const auto& b : it->second.by_gap)
      row.push_back(b.pairs ? Fmt(b.agreement, 2) + " (" + std::to_string(b.pairs) + ")" : "-");
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace

std::string ResolutionNote() {
  return "Agreement of N(t) with ground truth over the pairs of matchers on one frame whose bad > "
         "1 px differ by the band's points (pairs in brackets; a tie in N(t) counts half, 0.5 is "
         "a coin), pooled over the case's frames. Spearman weighs every pair alike, so a case "
         "whose matchers lie within a few points of each other can miss the Spearman target "
         "while N(t) still orders the clearly separated pairs as ground truth does.";
}

ValidationSection BuildValidation(const ReportData& d) {
  ValidationSection v;
  v.table.header = {"case",
                    "metric",
                    "frames",
                    "decisive pairs (agreement [95 % CI], pairs)",
                    "Spearman (mean [95 % CI])",
                    "Kendall (mean [95 % CI])",
                    "Pearson r",
                    "same best",
                    "Spearman of m_N",
                    "Kendall of m_N"};
  v.csv =
      "case,metric,frames,decisive_gap,decisive_pairs,decisive_agreement,decisive_lower,"
      "decisive_upper,spearman,spearman_lower,spearman_upper,kendall,kendall_lower,"
      "kendall_upper,pearson,best_agreement,spearman_of_means,kendall_of_means\n";
  v.json = nlohmann::json::array();
  std::vector<std::string> scopes = d.gt_cases;
  if (d.gt_cases.size() > 1) scopes.push_back("all");
  for (const auto& scope : scopes)
    for (const auto& metric : d.metric_names) {
      eval::ValidationOptions vo;
      vo.seed = d.seed;
      vo.decisive_gap = d.decisive_gap;
      eval::ValidationReport r;
      try {
        r = eval::ValidateMetric(EntriesOf(d, scope, metric), vo);
      } catch (const core::InputError& e) {
        spdlog::warn("report: no validation for {} / {}: {}", scope, metric, e.message());
        continue;
      }
      v.table.rows.push_back(Row(scope, metric, r));
      v.csv += CsvRow(scope, metric, r);
      nlohmann::json vj = eval::ToJson(r);
      vj["scope"] = scope;
      vj["metric"] = metric;
      v.json.push_back(vj);
      if (metric == "primary" && scope != "all") v.primary[scope] = r;
    }
  v.resolution = ResolutionTable(d, v);
  return v;
}

std::vector<CaseVerdict> BuildVerdicts(const ReportData& d, const ValidationSection& v,
                                       const eval::TrustRule& rule) {
  std::vector<CaseVerdict> out;
  for (size_t c = 0; c < d.cases.size(); ++c) {
    CaseVerdict cv;
    cv.name = d.cases[c];
    cv.lighting = d.lightings[c];
    cv.best_by_prediction = Winner(d, cv.name, true);
    cv.prediction_winner = Name(cv.best_by_prediction);
    const auto it = v.primary.find(cv.name);
    cv.has_ground_truth = it != v.primary.end();
    if (cv.has_ground_truth) {
      const eval::ValidationReport& r = it->second;
      cv.trust = eval::JudgeTrust(r, rule);
      cv.decisive = eval::DescribeDecisiveAgreement(r);
      cv.spearman = WithInterval(r.spearman.mean, r.spearman_interval, 2);
      cv.best_by_ground_truth = Winner(d, cv.name, false);
      cv.same_winner = Name(cv.best_by_prediction) == Name(cv.best_by_ground_truth);
    }
    out.push_back(cv);
  }
  return out;
}

std::string VerdictMarkdown(const ReportData& d, const std::vector<CaseVerdict>& verdicts,
                            const eval::TrustRule& rule) {
  std::string s = "## Verdict: can N(t) be trusted to rank matchers here?\n\n" +
                  VerdictTable(verdicts).Markdown() + "\n";
  for (const auto& v : verdicts) s += "- " + Sentence(v) + "\n";
  return s + "\n" + RuleText(d, rule) + "\n";
}

std::string VerdictHtml(const ReportData& d, const std::vector<CaseVerdict>& verdicts,
                        const eval::TrustRule& rule) {
  std::string s = "<h2>Verdict: can N(t) be trusted to rank matchers here?</h2>\n" +
                  VerdictTable(verdicts).Html() + "<ul>\n";
  for (const auto& v : verdicts) {
    std::string sentence = HtmlEscape(Sentence(v));
    // The Markdown bold of the case name, as HTML.
    for (int k = 0; k < 2; ++k) {
      const auto at = sentence.find("**");
      if (at != std::string::npos) sentence.replace(at, 2, k == 0 ? "<b>" : "</b>");
    }
    s += "<li>" + sentence + "</li>\n";
  }
  return s + "</ul>\n<p>" + HtmlEscape(RuleText(d, rule)) + "</p>\n";
}

nlohmann::json VerdictsJson(const std::vector<CaseVerdict>& verdicts, const eval::TrustRule& rule) {
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& v : verdicts)
    cases.push_back({{"case", v.name},
                     {"trust", v.has_ground_truth ? ToString(v.trust) : "no ground truth"},
                     {"decisive", v.decisive},
                     {"spearman", v.spearman},
                     {"best_by_prediction", v.best_by_prediction},
                     {"best_by_ground_truth", v.best_by_ground_truth}});
  return {{"rule", rule.ToString()}, {"cases", cases}};
}

std::string ValidationMarkdown(const ReportData& d, const ValidationSection& v,
                               const std::vector<CaseVerdict>& verdicts) {
  return "# " + d.experiment +
         ": does the prediction error rank matchers as ground truth does?\n\n" +
         VerdictMarkdown(d, verdicts) + "\n## Agreement with ground truth\n\n" +
         v.table.Markdown() +
         "\nDecisive pairs: over the pairs of matchers on one frame whose bad > 1 px differ by at "
         "least " +
         Fmt(d.decisive_gap, 1) +
         " points, the fraction N(t) orders the same way (ties in N(t) count half; 0.5 is a "
         "coin), pooled over the frames, with a 95 % bootstrap interval over frames. Spearman and "
         "Kendall: per frame, the matchers ranked by N(t) against their ranking by bad > 1 px "
         "(+1 = identical); mean over frames with a 95 % bootstrap interval over frames. 'same "
         "best': frames whose best matcher is the same by both. 'of m_N': the rankings of the "
         "per-case means. " +
         eval::Describe(d.maps) + ".\n" +
         (v.resolution.rows.empty() ? std::string()
                                    : "\n## What N(t) resolves: agreement by ground-truth gap\n\n" +
                                          v.resolution.Markdown() + "\n" + ResolutionNote() + "\n");
}

}  // namespace thirdeye::experiments::report
