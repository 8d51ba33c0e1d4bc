#include "eval/json.h"

#include <cmath>
#include <sstream>

namespace thirdeye::eval {

namespace {

// NaN and infinities have no JSON form: they become null.
nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::string ThresholdName(double t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

}  // namespace

nlohmann::json ToJson(const PredictionErrorOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  const core::ParamSet params = o.ToParams();
  for (const auto& [key, value] : params.values())
    std::visit([&](const auto& v) { j[key] = v; }, value);
  if (o.pixel_set == PixelSet::kMask) j["pixels"] = "mask";
  return j;
}

nlohmann::json ToJson(const PredictionErrorResult& r) {
  nlohmann::json j;
  j["schema_version"] = kEvalSchemaVersion;
  j["accurate_percent"] = Num(r.accurate_percent);
  j["counted"] = r.counted;
  j["accurate"] = r.accurate;
  j["invalid_disparity"] = r.invalid_disparity;
  j["outside_third"] = r.outside_third;
  j["incomplete_window"] = r.incomplete_window;
  j["uninformative"] = r.uninformative;
  j["mean_error"] = Num(r.mean_error);
  j["rms_error"] = Num(r.rms_error);
  j["covered_fraction"] = Num(r.covered_fraction);
  if (!r.gain.empty()) {
    j["gain"] = r.gain;
    j["offset"] = r.offset;
  }
  return j;
}

nlohmann::json ToJson(const GroundTruthScores& s) {
  nlohmann::json j;
  j["schema_version"] = kEvalSchemaVersion;
  j["density"] = Num(s.density);
  j["holes_filled"] = s.holes_filled;
  const std::pair<const char*, const RegionScores*> regions[] = {
      {"nonocc", &s.nonocc}, {"all", &s.all}, {"disc", &s.disc}, {"textureless", &s.textureless}};
  for (const auto& [name, r] : regions) {
    const std::string suffix = std::string("_") + name;
    for (size_t i = 0; i < kBadThresholds.size(); ++i) {
      const std::string t = ThresholdName(kBadThresholds[i]);
      j["bad" + t + suffix] = Num(r->bad[i]);
      j["bad" + t + "_estimated" + suffix] = Num(r->bad_estimated[i]);
    }
    j["mae" + suffix] = Num(r->mae);
    j["rms" + suffix] = Num(r->rms);
    j["density" + suffix] = Num(r->density);
    j["pixels" + suffix] = r->pixels;
  }
  return j;
}

nlohmann::json ToJson(const Summary& s) {
  return {{"count", s.count},        {"mean", Num(s.mean)}, {"variance", Num(s.variance)},
          {"median", Num(s.median)}, {"min", Num(s.min)},   {"max", Num(s.max)}};
}

nlohmann::json ToJson(const Interval& i) {
  return {{"lower", Num(i.lower)}, {"upper", Num(i.upper)}};
}

nlohmann::json ToJson(const WilcoxonResult& w) {
  return {{"n", w.n},
          {"w_plus", w.w_plus},
          {"w_minus", w.w_minus},
          {"statistic", w.statistic},
          {"p_value", Num(w.p_value)},
          {"exact", w.exact}};
}

nlohmann::json ToJson(const ValidationReport& r) {
  nlohmann::json j;
  j["schema_version"] = kEvalSchemaVersion;
  j["spearman"] = ToJson(r.spearman);
  j["spearman"]["interval"] = ToJson(r.spearman_interval);
  j["kendall"] = ToJson(r.kendall);
  j["kendall"]["interval"] = ToJson(r.kendall_interval);
  j["pearson"] = Num(r.pearson);
  j["pairs"] = r.pairs;
  j["best_agreement"] = Num(r.best_agreement);
  j["spearman_of_means"] = Num(r.spearman_of_means);
  j["kendall_of_means"] = Num(r.kendall_of_means);
  j["best_mean_prediction"] = r.best_mean_prediction;
  j["best_mean_ground_truth"] = r.best_mean_ground_truth;
  j["decisive"] = {{"gap", r.decisive_gap},
                   {"pairs", r.decisive_pairs},
                   {"agreement", Num(r.decisive_agreement)},
                   {"interval", ToJson(r.decisive_interval)}};
  j["by_gap"] = nlohmann::json::array();
  for (const auto& b : r.by_gap)
    j["by_gap"].push_back(
        {{"from", b.from}, {"to", Num(b.to)}, {"pairs", b.pairs}, {"agreement", Num(b.agreement)}});
  j["entries"] = r.entries;
  j["frames"] = nlohmann::json::array();
  for (const auto& f : r.frames)
    j["frames"].push_back({{"frame", f.frame},
                           {"entries", f.entries},
                           {"spearman", Num(f.spearman)},
                           {"kendall", Num(f.kendall)},
                           {"best_by_prediction", f.best_by_prediction},
                           {"best_by_ground_truth", f.best_by_ground_truth},
                           {"same_best", f.same_best},
                           {"decisive_pairs", f.decisive_pairs},
                           {"decisive_agreement", Num(f.decisive_agreement)}});
  return j;
}

}  // namespace thirdeye::eval
