#include "eval/validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"

namespace thirdeye::eval {

std::string ValidationOptions::Check() const {
  std::ostringstream why;
  if (bootstrap_resamples < 1)
    why << "bootstrap_resamples must be >= 1";
  else if (!(level > 0 && level < 1))
    why << "level must lie in (0, 1)";
  else if (!(decisive_gap >= 0 && std::isfinite(decisive_gap)))
    why << "decisive_gap must be a finite number of points >= 0";
  return why.str();
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Agreement summed over the decisive pairs of one frame (1 per pair ordered
// as ground truth orders it, 0.5 per tie in the prediction score).
struct PairTally {
  int64_t pairs = 0;
  double agree = 0;
};

// The same over the pairs whose ground-truth errors differ by [gap, below).
PairTally TallyPairs(const std::vector<const ValidationEntry*>& es, double gap,
                     double below = std::numeric_limits<double>::infinity()) {
  PairTally t;
  for (size_t i = 0; i < es.size(); ++i)
    for (size_t k = i + 1; k < es.size(); ++k) {
      const ValidationEntry *a = es[i], *b = es[k];
      const double apart = std::abs(a->ground_truth_error - b->ground_truth_error);
      if (!(apart >= gap && apart < below)) continue;
      if (b->ground_truth_error < a->ground_truth_error) std::swap(a, b);  // a is better by GT
      ++t.pairs;
      if (a->prediction_score > b->prediction_score)
        t.agree += 1;
      else if (a->prediction_score == b->prediction_score)
        t.agree += 0.5;
    }
  return t;
}

// Pooled agreement over the frames with decisive pairs, bootstrapped over those frames.
void SummarizeDecisivePairs(const std::vector<PairTally>& tallies, const ValidationOptions& o,
                            ValidationReport& rep) {
  rep.decisive_gap = o.decisive_gap;
  std::vector<PairTally> with_pairs;
  for (const auto& t : tallies)
    if (t.pairs > 0) with_pairs.push_back(t);
  rep.decisive_pairs = 0;
  double agree = 0;
  for (const auto& t : with_pairs) {
    rep.decisive_pairs += t.pairs;
    agree += t.agree;
  }
  if (with_pairs.empty()) {
    rep.decisive_agreement = kNaN;
    rep.decisive_interval = {kNaN, kNaN};
    return;
  }
  rep.decisive_agreement = agree / rep.decisive_pairs;
  rep.decisive_interval = BootstrapInterval(
      static_cast<int64_t>(with_pairs.size()),
      [&](const std::vector<int64_t>& idx) {
        int64_t n = 0;
        double a = 0;
        for (int64_t i : idx) {
          n += with_pairs[i].pairs;
          a += with_pairs[i].agree;
        }
        return a / n;
      },
      o.bootstrap_resamples, o.level, o.seed + 2);
}

}  // namespace

ValidationReport ValidateMetric(const std::vector<ValidationEntry>& all,
                                const ValidationOptions& o) {
  if (auto why = o.Check(); !why.empty()) throw core::InputError("validation options: " + why);
  std::vector<std::string> frame_order;
  std::map<std::string, std::vector<const ValidationEntry*>> by_frame;
  ValidationReport rep;
  for (const auto& e : all) {
    if (!by_frame.count(e.frame)) frame_order.push_back(e.frame);
    for (const auto* other : by_frame[e.frame])
      if (other->entry == e.entry)
        throw core::InputError("entry '" + e.entry + "' appears twice in frame '" + e.frame + "'");
    by_frame[e.frame].push_back(&e);
    if (std::find(rep.entries.begin(), rep.entries.end(), e.entry) == rep.entries.end())
      rep.entries.push_back(e.entry);
  }

  std::vector<double> rhos, taus, pe_all, gt_all;
  std::vector<PairTally> tallies;
  for (size_t b = 0; b < std::size(kGapBands); ++b) {
    ValidationReport::GapBand band;
    band.from = kGapBands[b];
    band.to =
        b + 1 < std::size(kGapBands) ? kGapBands[b + 1] : std::numeric_limits<double>::infinity();
    rep.by_gap.push_back(band);
  }
  std::vector<double> band_agree(rep.by_gap.size(), 0.0);
  int64_t same_best = 0;
  for (const auto& f : frame_order) {
    const auto& es = by_frame[f];
    if (es.size() < 2) continue;
    FrameAgreement a;
    a.frame = f;
    a.entries = static_cast<int64_t>(es.size());
    std::vector<double> pe, neg_gt;
    const ValidationEntry *best_pe = es[0], *best_gt = es[0];
    for (const auto* e : es) {
      pe.push_back(e->prediction_score);
      neg_gt.push_back(-e->ground_truth_error);
      pe_all.push_back(e->prediction_score);
      gt_all.push_back(-e->ground_truth_error);
      if (e->prediction_score > best_pe->prediction_score) best_pe = e;
      if (e->ground_truth_error < best_gt->ground_truth_error) best_gt = e;
    }
    a.spearman = SpearmanRho(pe, neg_gt);
    a.kendall = KendallTauB(pe, neg_gt);
    a.best_by_prediction = best_pe->entry;
    a.best_by_ground_truth = best_gt->entry;
    a.same_best = best_pe == best_gt;
    same_best += a.same_best;
    const PairTally tally = TallyPairs(es, o.decisive_gap);
    a.decisive_pairs = tally.pairs;
    a.decisive_agreement = tally.pairs ? tally.agree / tally.pairs : kNaN;
    tallies.push_back(tally);
    for (size_t b = 0; b < rep.by_gap.size(); ++b) {
      const PairTally band = TallyPairs(es, rep.by_gap[b].from, rep.by_gap[b].to);
      rep.by_gap[b].pairs += band.pairs;
      band_agree[b] += band.agree;
    }
    if (std::isfinite(a.spearman)) rhos.push_back(a.spearman);
    if (std::isfinite(a.kendall)) taus.push_back(a.kendall);
    rep.frames.push_back(a);
  }
  if (rep.frames.empty())
    throw core::InputError("validation needs at least one frame with two or more entries");
  if (!rhos.empty()) {
    rep.spearman = Summarize(rhos);
    rep.spearman_interval = BootstrapMeanInterval(rhos, o.bootstrap_resamples, o.level, o.seed);
  }
  if (!taus.empty()) {
    rep.kendall = Summarize(taus);
    rep.kendall_interval = BootstrapMeanInterval(taus, o.bootstrap_resamples, o.level, o.seed + 1);
  }
  rep.pearson = PearsonR(pe_all, gt_all);
  rep.pairs = static_cast<int64_t>(pe_all.size());
  rep.best_agreement = double(same_best) / rep.frames.size();
  SummarizeDecisivePairs(tallies, o, rep);
  for (size_t b = 0; b < rep.by_gap.size(); ++b)
    rep.by_gap[b].agreement = rep.by_gap[b].pairs ? band_agree[b] / rep.by_gap[b].pairs : kNaN;

  // Means over frames of the entries present in every counted frame.
  std::vector<double> mean_pe, mean_gt;
  std::vector<std::string> mean_names;
  for (const auto& name : rep.entries) {
    double spe = 0, sgt = 0;
    size_t n = 0;
    for (const auto& fa : rep.frames)
      for (const auto* e : by_frame[fa.frame])
        if (e->entry == name) {
          spe += e->prediction_score;
          sgt += e->ground_truth_error;
          ++n;
        }
    if (n != rep.frames.size()) continue;
    mean_pe.push_back(spe / n);
    mean_gt.push_back(-sgt / n);
    mean_names.push_back(name);
  }
  if (!mean_names.empty()) {
    rep.best_mean_prediction =
        mean_names[std::max_element(mean_pe.begin(), mean_pe.end()) - mean_pe.begin()];
    rep.best_mean_ground_truth =
        mean_names[std::max_element(mean_gt.begin(), mean_gt.end()) - mean_gt.begin()];
  }
  rep.spearman_of_means = mean_pe.size() >= 2 ? SpearmanRho(mean_pe, mean_gt) : std::nan("");
  rep.kendall_of_means = mean_pe.size() >= 2 ? KendallTauB(mean_pe, mean_gt) : std::nan("");
  return rep;
}

namespace {
std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
// 5 -> "5", 2.5 -> "2.5"
std::string Short(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

std::string GapBandName(const ValidationReport::GapBand& band) {
  auto whole = [](double v) { return std::to_string(static_cast<long long>(v)); };
  return std::isfinite(band.to) ? whole(band.from) + "-" + whole(band.to)
                                : ">= " + whole(band.from);
}

std::string DescribeDecisiveAgreement(const ValidationReport& r) {
  if (r.decisive_pairs == 0 || !std::isfinite(r.decisive_agreement))
    return "no decisive pairs (gap " + Short(r.decisive_gap) + " points)";
  std::string s = Fixed(r.decisive_agreement, 2);
  if (std::isfinite(r.decisive_interval.lower))
    s += " [" + Fixed(r.decisive_interval.lower, 2) + ", " + Fixed(r.decisive_interval.upper, 2) +
         "]";
  return s + ", " + std::to_string(r.decisive_pairs) + (r.decisive_pairs == 1 ? " pair" : " pairs");
}

std::string TrustRule::ToString() const {
  return "decisive-pair agreement >= " + Short(min_decisive_agreement) +
         " and mean per-frame Spearman >= " + Short(min_spearman);
}

std::string ToString(Trust t) {
  switch (t) {
    case Trust::kTrusted:
      return "trusted";
    case Trust::kNotTrusted:
      return "not trusted";
    case Trust::kUndetermined:
      return "undetermined";
  }
  return "?";
}

Trust JudgeTrust(const ValidationReport& r, const TrustRule& rule) {
  if (r.decisive_pairs == 0 || !std::isfinite(r.decisive_agreement) || r.spearman.count == 0)
    return Trust::kUndetermined;
  return r.decisive_agreement >= rule.min_decisive_agreement && r.spearman.mean >= rule.min_spearman
             ? Trust::kTrusted
             : Trust::kNotTrusted;
}

}  // namespace thirdeye::eval
