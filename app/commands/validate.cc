// thirdeye validate: does the prediction error rank a set of disparity maps
// the way ground truth does? Reads a manifest of frames, each with its images,
// ground truth and one disparity map per entry (matcher), e.g.
//
//   frames:
//     - id: tsukuba-35
//       left: tsukuba/scene1.row3.col3.ppm
//       third: tsukuba/scene1.row3.col5.ppm
//       third_offset: 2            # or rig: rig.yaml
//       gt: tsukuba/truedisp.row3.col3.pgm
//       gt_scale: 16
//       disparities: {sad: sad.pfm, ncc: ncc.pfm}
//
// Paths are relative to the manifest. N(t) and ground truth score the same map
// (--maps filled | raw | mixed, as evaluation.maps of an experiment). Prints
// per-frame Spearman / Kendall and decisive-pair agreement, their summaries
// with bootstrap intervals, Pearson r, best-entry agreement, the verdict
// (can N(t) be trusted here, and which entry wins by each) and paired
// Wilcoxon tests between entries.
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "commands/commands.h"
#include "core/error.h"
#include "core/log.h"
#include "eval/ground_truth.h"
#include "eval/json.h"
#include "eval/maps.h"
#include "eval/prediction_error.h"
#include "eval/statistics.h"
#include "eval/validation.h"
#include "io/image_io.h"
#include "io/rig_io.h"
#include "io/yaml_config.h"
#include "matchers/registry.h"

namespace fs = std::filesystem;

namespace thirdeye::app {

namespace {

struct ValidateArgs {
  std::string manifest, json;
  std::vector<std::string> sets;
  bool paper_exact = false, fill_holes = false;
  std::string maps = "filled";
  double decisive_gap = 5.0;
  int resamples = 2000;
  uint64_t seed = 1;
};

std::string DecisiveCell(const eval::FrameAgreement& f) {
  if (f.decisive_pairs == 0) return "none";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f of %lld", f.decisive_agreement,
                static_cast<long long>(f.decisive_pairs));
  return buf;
}

std::string OrNone(const std::string& s) { return s.empty() ? "(none in every frame)" : s; }

void Run(const ValidateArgs& a) {
  eval::PredictionErrorOptions options;
  if (a.paper_exact) options = eval::PredictionErrorOptions::PaperExact();
  core::ParamSet params = options.ToParams();
  for (const auto& s : a.sets) {
    const auto [key, value] = matchers::ParseKeyValue(s);
    params.Set(key, value, "validate");
  }
  options = eval::PredictionErrorOptions::FromParams(params);
  if (a.fill_holes)
    spdlog::warn("--fill-holes is deprecated: both scores now use the map --maps names ({})",
                 a.maps);
  const eval::MapsScored scored = eval::ParseMapsScored(a.maps, "--maps");

  const io::ConfigMap root = io::ConfigMap::LoadFile(a.manifest);
  const fs::path base = fs::path(a.manifest).parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (base / p).string();
  };
  std::vector<eval::ValidationEntry> entries;
  std::map<std::string, std::map<std::string, double>> pe_by_entry;  // entry -> frame -> N(t)
  const std::vector<io::ConfigMap> frames = root.GetMapList("frames");
  root.RejectUnknownKeys();
  if (frames.empty()) root.Fail("frames", "the manifest lists no frames");
  for (const io::ConfigMap& f : frames) {
    const std::string id = f.GetString("id");
    const cv::Mat left = io::ReadImage(resolve(f.GetString("left")));
    const cv::Mat third = io::ReadImage(resolve(f.GetString("third")));
    core::TripletGeometry geometry;
    if (f.Has("rig")) {
      const core::Rig rig = io::ReadRig(resolve(f.GetString("rig")));
      if (!rig.triplet) f.Fail("rig", "the rig has no 'triplet' section");
      geometry = *rig.triplet;
    } else {
      const core::Camera cam = core::Camera::Pinhole(left.cols, left.rows, left.cols,
                                                     (left.cols - 1) / 2.0, (left.rows - 1) / 2.0);
      geometry = core::TripletGeometry::Collinear(cam, f.GetDouble("third_offset"));
    }
    const double gt_scale = f.GetDouble("gt_scale", 1.0);
    io::GroundTruth gt;
    gt.disparity_left = io::ReadDisparity(resolve(f.GetString("gt")), gt_scale);
    if (f.Has("gt_right"))
      gt.disparity_right = io::ReadDisparity(resolve(f.GetString("gt_right")), gt_scale);
    if (f.Has("gt_nonocc")) gt.nonocc_left = io::ReadMask(resolve(f.GetString("gt_nonocc")));
    const double disparity_scale = f.GetDouble("disparity_scale", 1.0);
    const io::ConfigMap maps = f.GetMap("disparities");
    f.RejectUnknownKeys();
    const eval::EvaluationMasks masks = eval::MakeEvaluationMasks(gt, left);
    eval::GroundTruthOptions go;
    go.fill_holes = eval::FillHolesForGroundTruth(scored);
    const eval::PredictionErrorFrame prepared(left, third, geometry,
                                              options);  // shared by the maps
    for (const std::string& name : maps.Keys()) {
      const std::string path = resolve(maps.GetString(name));
      const cv::Mat d = io::ReadDisparity(path, disparity_scale);
      if (d.size() != left.size())
        throw core::InputError("disparity map differs in size from the left image",
                               core::InputLocation{path, 0, "", id});
      const double pe = prepared.Score(eval::MapForPredictionError(d, scored)).accurate_percent;
      const double bad =
          eval::ScoreAgainstGroundTruth(d, gt.disparity_left, masks, go).bad1_nonocc();
      entries.push_back({id, name, pe, bad});
      pe_by_entry[name][id] = pe;
      std::printf("%-20s %-16s N(t) %6.2f %%   bad1 nonocc %6.2f %%\n", id.c_str(), name.c_str(),
                  pe, bad);
    }
  }
  eval::ValidationOptions vo;
  vo.bootstrap_resamples = a.resamples;
  vo.seed = a.seed;
  vo.decisive_gap = a.decisive_gap;
  const eval::ValidationReport rep = eval::ValidateMetric(entries, vo);
  std::printf("\n%s\n", eval::Describe(scored).c_str());
  std::printf(
      "per frame (rho, tau between N(t) and -bad1; decisive pairs; best by N(t) / by ground "
      "truth):\n");
  for (const auto& f : rep.frames)
    std::printf("  %-20s rho %+.3f  tau %+.3f  decisive %s  best %s / %s%s\n", f.frame.c_str(),
                f.spearman, f.kendall, DecisiveCell(f).c_str(), f.best_by_prediction.c_str(),
                f.best_by_ground_truth.c_str(), f.same_best ? "" : "  (differ)");
  std::printf("decisive-pair agreement (gap %g points, 95 %% bootstrap over frames): %s\n",
              rep.decisive_gap, eval::DescribeDecisiveAgreement(rep).c_str());
  std::printf("agreement by ground-truth gap (points of bad1: agreement of pairs):");
  for (const auto& b : rep.by_gap) {
    const std::string band = eval::GapBandName(b);
    if (b.pairs)
      std::printf("  %s: %.2f of %lld", band.c_str(), b.agreement, static_cast<long long>(b.pairs));
    else
      std::printf("  %s: none", band.c_str());
  }
  std::printf("\n");
  std::printf(
      "Spearman rho mean %.3f [%.3f, %.3f], Kendall tau mean %.3f [%.3f, %.3f] over %lld "
      "frames (95 %% bootstrap)\n",
      rep.spearman.mean, rep.spearman_interval.lower, rep.spearman_interval.upper, rep.kendall.mean,
      rep.kendall_interval.lower, rep.kendall_interval.upper,
      static_cast<long long>(rep.frames.size()));
  std::printf(
      "Pearson r %.3f over %lld pairs; same best entry in %.0f %% of frames; rho of means "
      "%.3f\n",
      rep.pearson, static_cast<long long>(rep.pairs), 100 * rep.best_agreement,
      rep.spearman_of_means);
  const eval::TrustRule rule;
  std::printf("verdict: %s (rule: %s); best by mean N(t) %s, by mean bad1 %s\n",
              ToString(eval::JudgeTrust(rep, rule)).c_str(), rule.ToString().c_str(),
              OrNone(rep.best_mean_prediction).c_str(), OrNone(rep.best_mean_ground_truth).c_str());

  nlohmann::json j;
  j["schema_version"] = eval::kEvalSchemaVersion;
  j["options"] = eval::ToJson(options);
  j["maps"] = ToString(scored);
  j["validation"] = eval::ToJson(rep);
  j["verdict"] = {{"trust", ToString(eval::JudgeTrust(rep, rule))},
                  {"rule", rule.ToString()},
                  {"best_by_prediction", rep.best_mean_prediction},
                  {"best_by_ground_truth", rep.best_mean_ground_truth}};
  // Paired tests between entries over the frames both have.
  std::vector<std::string> names;
  for (const auto& [name, by_frame] : pe_by_entry) names.push_back(name);
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t k = i + 1; k < names.size(); ++k) {
      std::vector<double> x, y;
      for (const auto& [frame, v] : pe_by_entry[names[i]])
        if (auto it = pe_by_entry[names[k]].find(frame); it != pe_by_entry[names[k]].end()) {
          x.push_back(v);
          y.push_back(it->second);
        }
      if (x.size() < 2) continue;
      const eval::WilcoxonResult w = eval::WilcoxonSignedRank(x, y);
      std::printf("Wilcoxon %s vs %s: W+ %.1f W- %.1f p %.4f (%s, n %lld)\n", names[i].c_str(),
                  names[k].c_str(), w.w_plus, w.w_minus, w.p_value, w.exact ? "exact" : "normal",
                  static_cast<long long>(w.n));
      j["wilcoxon"].push_back({{"a", names[i]}, {"b", names[k]}, {"test", eval::ToJson(w)}});
    }
  if (!a.json.empty()) {
    io::WriteFileAtomically(a.json, j.dump(2) + "\n");
    std::printf("wrote %s\n", a.json.c_str());
  }
}

}  // namespace

void AddValidateCommand(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  auto* cmd = app.add_subcommand(
      "validate", "Rank agreement between prediction error and ground truth over a set of maps");
  cmd->add_option("--manifest", a->manifest, "YAML listing frames, ground truth and disparity maps")
      ->required();
  cmd->add_option("--set", a->sets, "prediction-error option key=value (see 'evaluate --help')");
  cmd->add_flag("--paper-exact", a->paper_exact, "use the paper's variant as the starting point");
  cmd->add_option("--maps", a->maps,
                  "which map both scores use: filled (holes filled by background), raw, or mixed "
                  "(N(t) raw, ground truth filled)")
      ->capture_default_str();
  cmd->add_option("--decisive-gap", a->decisive_gap,
                  "ground-truth bad1 difference (points) that makes a pair of entries decisive")
      ->capture_default_str();
  cmd->add_flag("--fill-holes", a->fill_holes,
                "deprecated: the maps are filled by default (--maps filled)");
  cmd->add_option("--bootstrap", a->resamples, "bootstrap resamples")->capture_default_str();
  cmd->add_option("--seed", a->seed, "bootstrap seed")->capture_default_str();
  cmd->add_option("--json", a->json, "write the statistics as JSON");
  cmd->callback([a] { Run(*a); });
}

}  // namespace thirdeye::app
