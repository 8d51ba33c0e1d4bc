#include "eval/validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"

namespace thirdeye {

std::string ValidationOptions::Check() const {
  std::ostringstream why;
  if (bootstrap_resamples < 1)
    why << "bootstrap_resamples must be >= 1";
  else if (!(level > 0 && level < 1))
    why << "level must lie in (0, 1)";
  return why.str();
}

ValidationReport ValidateMetric(const std::vector<ValidationEntry>& all,
                                const ValidationOptions& o) {
  if (auto why = o.Check(); !why.empty()) throw InputError("validation options: " + why);
  std::vector<std::string> frame_order;
  std::map<std::string, std::vector<const ValidationEntry*>> by_frame;
  ValidationReport rep;
  for (const auto& e : all) {
    if (!by_frame.count(e.frame)) frame_order.push_back(e.frame);
    for (const auto* other : by_frame[e.frame])
      if (other->entry == e.entry)
        throw InputError("entry '" + e.entry + "' appears twice in frame '" + e.frame + "'");
    by_frame[e.frame].push_back(&e);
    if (std::find(rep.entries.begin(), rep.entries.end(), e.entry) == rep.entries.end())
      rep.entries.push_back(e.entry);
  }

  std::vector<double> rhos, taus, pe_all, gt_all;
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
    if (std::isfinite(a.spearman)) rhos.push_back(a.spearman);
    if (std::isfinite(a.kendall)) taus.push_back(a.kendall);
    rep.frames.push_back(a);
  }
  if (rep.frames.empty())
    throw InputError("validation needs at least one frame with two or more entries");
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

  // Means over frames of the entries present in every counted frame.
  std::vector<double> mean_pe, mean_gt;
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
  }
  rep.spearman_of_means = mean_pe.size() >= 2 ? SpearmanRho(mean_pe, mean_gt) : std::nan("");
  rep.kendall_of_means = mean_pe.size() >= 2 ? KendallTauB(mean_pe, mean_gt) : std::nan("");
  return rep;
}

}  // namespace thirdeye
