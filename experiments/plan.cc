#include "experiments/plan.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/hash.h"
#include "eval/prediction_error.h"
#include "experiments/job.h"
#include "io/middlebury.h"
#include "io/yaml_config.h"
#include "matchers/registry.h"
#ifdef THIRDEYE_HAVE_RENDERER
#include "renderer/config.h"
#endif

namespace fs = std::filesystem;

namespace thirdeye::experiments {

namespace {

std::string FrameIndexId(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

}  // namespace

std::vector<std::string> RenderOverrides(const CaseSpec& c, const RenderPart& part) {
  std::vector<std::string> overrides = c.overrides;
  overrides.insert(overrides.end(), part.overrides.begin(), part.overrides.end());
  if (part.frames > 0) overrides.push_back("sequence.frames=" + std::to_string(part.frames));
  return overrides;
}

namespace {

std::string ParamsText(const std::vector<ParamSpec>& specs,
                       const std::map<std::string, std::string>& values) {
  ParamSet params(specs);
  for (const auto& [k, v] : values) params.Set(k, v);
  return params.ToString();
}

nlohmann::json ParamsJson(const ParamSet& params) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : params.values()) j[k] = ParamValueToString(v);
  return j;
}

// A view selection as an id: "ref3_right4_third5", "pair-std_exp0-view3".
std::string SelectionId(const CaseSpec& c, const ViewSelection& v) {
  auto get = [&](const std::string& k, const std::string& def) {
    const auto it = v.values.find(k);
    return it == v.values.end() ? def : it->second;
  };
  if (c.kind == SourceKind::kTsukuba)
    return "ref" + get("ref", "3") + "_right" + get("right", "4") + "_third" + get("third", "5");
  const std::string pair = get("pair", "");
  return "pair-" + (pair.empty() ? std::string("std") : pair) + "_" + get("third_dir", "exp0") +
         "-" + get("third_view", "view3");
}

void AddFrames(const ExperimentConfig& config, size_t case_index, std::vector<PlannedFrame>& out) {
  const CaseSpec& c = config.cases[case_index];
  auto add = [&](std::string id, nlohmann::json locator, const std::string& identity) {
    PlannedFrame f;
    f.case_index = case_index;
    f.id = std::move(id);
    f.ordinal = static_cast<int>(out.size());
    f.locator = std::move(locator);
    // Locators of real sources carry absolute, machine-specific paths: the key
    // uses the path as written (inside `identity`) instead.
    nlohmann::json keyed = f.locator;
    keyed.erase("path");
    f.key = HashHex(identity + "\n" + keyed.dump());
    out.push_back(std::move(f));
  };
  try {
    switch (c.kind) {
      case SourceKind::kRender: {
#ifdef THIRDEYE_HAVE_RENDERER
        for (const RenderPart& part : c.parts) {
          const ConfigMap root = LoadConfigWithOverrides(c.render_config, RenderOverrides(c, part));
          const render::RenderConfig rc = render::ParseRenderConfig(root);
          YAML::Emitter canonical;
          canonical << root.node();
          const std::string prefix = part.name.empty() ? "" : part.name + "_";
          for (int i = 0; i < rc.sequence.frames; ++i)
            add(prefix + FrameIndexId(i), {{"type", "render"}, {"part", part.name}, {"index", i}},
                std::string("render\n") + canonical.c_str());
        }
#else
        throw InputError("this thirdeye was built without the renderer (Embree)", c.where);
#endif
        break;
      }
      case SourceKind::kSynthetic:
        for (int i = 0; i < c.frames; ++i) {
          // The third view's brightness changes from frame to frame as a flicker phase would.
          static constexpr double kGains[] = {1.0, 0.85, 1.12, 0.93, 1.05};
          add(FrameIndexId(i),
              {{"type", "synthetic"},
               {"width", c.width},
               {"height", c.height},
               {"noise", c.noise},
               {"seed", config.seed * 1000 + static_cast<uint64_t>(i) + 1},
               {"third_gain", kGains[i % 5]}},
              "synthetic");
        }
        break;
      case SourceKind::kTripletDir: {
        const auto source = OpenTripletDirectory(c.path);
        const size_t n = c.frames < 0 ? source->NumFrames() : static_cast<size_t>(c.frames);
        if (n > source->NumFrames())
          throw InputError("asks for " + std::to_string(n) + " frames but " + c.path + " holds " +
                               std::to_string(source->NumFrames()),
                           c.where);
        for (size_t i = 0; i < n; ++i)
          add(source->FrameId(i), {{"type", "triplet_dir"}, {"path", c.path}},
              "triplet_dir\n" + c.path_as_written + "\n" + source->FrameId(i));
        break;
      }
      case SourceKind::kTsukuba:
      case SourceKind::kBooks2005: {
        size_t count = 0;
        for (const ViewSelection& v : c.views) {
          if (c.frames > 0 && count == static_cast<size_t>(c.frames)) break;
          nlohmann::json locator = {{"type", ToString(c.kind)}, {"path", c.path}};
          for (const auto& [k, value] : v.values) locator[k] = value;
          std::string identity = ToString(c.kind) + "\n" + c.path_as_written;
          try {
            OpenLocatorSource(locator);  // missing files are reported now, not per job
          } catch (const InputError&) {
            throw;
          } catch (const std::exception& e) {
            throw InputError(std::string("bad view selection: ") + e.what(), c.where);
          }
          add(SelectionId(c, v), locator, identity);
          ++count;
        }
        break;
      }
    }
  } catch (const InputError& e) {
    if (!e.location().file.empty()) throw;
    throw InputError("case '" + c.name + "': " + e.message(), c.where);
  }
}

}  // namespace

namespace {

// Only a triplet directory's rig can carry a calibration covariance, so only
// its jobs' numbers depend on the spread's settings (and other keys stay as
// they were before the spread existed).
std::string CalibrationSpreadKey(const EvaluationSpec& e, const nlohmann::json& locator) {
  if (locator.value("type", "") != "triplet_dir") return "";
  return "\ncalibration_spread samples=" + std::to_string(e.calibration_samples) +
         " seed=" + std::to_string(e.calibration_seed);
}

}  // namespace

Plan MakePlan(const ExperimentConfig& config) {
  Plan plan;
  plan.config = config;
  for (size_t c = 0; c < config.cases.size(); ++c) {
    const size_t first = plan.frames.size();
    AddFrames(config, c, plan.frames);
    for (size_t i = first; i < plan.frames.size(); ++i)
      plan.frames[i].example = static_cast<int>(i - first) < config.outputs.example_frames;
  }
  for (size_t i = 0; i < plan.frames.size(); ++i) plan.frames[i].ordinal = static_cast<int>(i);

  // Evaluation settings that change a job's numbers.
  std::string evaluation =
      "pe=" + ParamsText(PredictionErrorOptions::Specs(), config.evaluation.prediction_error);
  for (const auto& [name, values] : config.evaluation.variants)
    evaluation += "\nvariant " + name + "=" + ParamsText(PredictionErrorOptions::Specs(), values);
  evaluation += "\nmaps=" + ToString(config.evaluation.maps);

  const auto& registry = MatcherRegistry::Global();
  std::string all_keys;
  for (size_t f = 0; f < plan.frames.size(); ++f) {
    const PlannedFrame& frame = plan.frames[f];
    for (size_t m = 0; m < config.matchers.size(); ++m) {
      const MatcherEntry& entry = config.matchers[m];
      PlannedJob job;
      job.id = config.cases[frame.case_index].name + "/" + frame.id + "/" + entry.label;
      job.frame = f;
      job.matcher = m;
      job.key = HashHex("record v" + std::to_string(kRecordVersion) + "\nframe " + frame.key +
                        "\nmatcher " + entry.name + " " +
                        registry.Params(entry.name, entry.params).ToString() + "\n" + evaluation +
                        CalibrationSpreadKey(config.evaluation, frame.locator));
      all_keys += job.id + " " + job.key + "\n";
      plan.jobs.push_back(std::move(job));
    }
  }
  plan.fingerprint = HashHex(all_keys);
  return plan;
}

nlohmann::json Plan::ToJson() const {
  const auto& registry = MatcherRegistry::Global();
  nlohmann::json j;
  j["schema"] = "thirdeye_plan";
  j["version"] = 1;
  j["experiment"] = config.name;
  j["description"] = config.description;
  j["config"] = config.file;
  j["seed"] = config.seed;
  j["fingerprint"] = fingerprint;
  nlohmann::json cases = nlohmann::json::array();
  for (size_t c = 0; c < config.cases.size(); ++c) {
    nlohmann::json ids = nlohmann::json::array();
    for (const auto& f : frames)
      if (f.case_index == c) ids.push_back(f.id);
    const CaseSpec& spec = config.cases[c];
    nlohmann::json cj = {{"name", spec.name},
                         {"lighting", spec.lighting},
                         {"source", ToString(spec.kind)},
                         {"frames", ids}};
    if (spec.kind == SourceKind::kRender) {
      cj["render_config"] = spec.render_config;
      cj["overrides"] = spec.overrides;
      nlohmann::json parts = nlohmann::json::array();
      for (const auto& p : spec.parts)
        if (!p.name.empty()) parts.push_back({{"name", p.name}, {"overrides", p.overrides}});
      if (!parts.empty()) cj["parts"] = parts;
    } else if (!spec.path_as_written.empty()) {
      cj["path"] = spec.path_as_written;
    }
    cases.push_back(cj);
  }
  j["cases"] = cases;
  nlohmann::json matchers = nlohmann::json::array();
  for (const auto& m : config.matchers)
    matchers.push_back({{"label", m.label},
                        {"name", m.name},
                        {"overrides", m.params},
                        {"params", ParamsJson(registry.Params(m.name, m.params))},
                        {"reference", registry.Info(m.name).reference}});
  j["matchers"] = matchers;
  nlohmann::json variants = nlohmann::json::object();
  for (const auto& [name, values] : config.evaluation.variants) variants[name] = values;
  j["evaluation"] = {{"prediction_error", config.evaluation.prediction_error},
                     {"variants", variants},
                     {"maps", ToString(config.evaluation.maps)},
                     {"decisive_gap", config.evaluation.decisive_gap},
                     {"calibration_spread",
                      {{"samples", config.evaluation.calibration_samples},
                       {"seed", config.evaluation.calibration_seed}}}};
  j["outputs"] = {{"disparities", config.outputs.disparities},
                  {"example_frames", config.outputs.example_frames},
                  {"plots", config.outputs.plots}};
  nlohmann::json jobs_json = nlohmann::json::array();
  for (const auto& job : jobs) {
    const PlannedFrame& f = frames[job.frame];
    jobs_json.push_back({{"id", job.id},
                         {"key", job.key},
                         {"case", config.cases[f.case_index].name},
                         {"frame", f.id},
                         {"ordinal", f.ordinal},
                         {"frame_key", f.key},
                         {"locator", f.locator},
                         {"matcher", config.matchers[job.matcher].label},
                         {"matcher_index", job.matcher},
                         {"example", f.example}});
  }
  j["jobs"] = jobs_json;
  return j;
}

Shard ParseShard(const std::string& text) {
  Shard s;
  int consumed = 0;
  if (std::sscanf(text.c_str(), "%d/%d%n", &s.index, &s.count, &consumed) != 2 ||
      consumed != static_cast<int>(text.size()) || s.count < 1 || s.index < 1 || s.index > s.count)
    throw InputError("'" + text + "' is not a shard I/N with 1 <= I <= N", {"--shard", 0, "", ""});
  return s;
}

namespace {
fs::path JobBase(const std::string& out_dir, const char* kind, const nlohmann::json& job) {
  return fs::path(out_dir) / kind / job.at("case").get<std::string>() /
         job.at("frame").get<std::string>();
}
}  // namespace

std::string RecordPath(const std::string& out_dir, const nlohmann::json& job) {
  return (JobBase(out_dir, "jobs", job) / (job.at("matcher").get<std::string>() + ".json"))
      .string();
}
std::string DisparityPath(const std::string& out_dir, const nlohmann::json& job) {
  return (JobBase(out_dir, "disparities", job) / (job.at("matcher").get<std::string>() + ".pfm"))
      .string();
}
std::string ExampleDir(const std::string& out_dir, const nlohmann::json& job) {
  return (JobBase(out_dir, "examples", job) / job.at("matcher").get<std::string>()).string();
}
std::string LogPath(const std::string& out_dir, const nlohmann::json& job) {
  return (JobBase(out_dir, "logs", job) / (job.at("matcher").get<std::string>() + ".log")).string();
}
std::string RenderedCaseDir(const std::string& out_dir, const std::string& case_name,
                            const std::string& part) {
  const fs::path dir = fs::path(out_dir) / "frames" / case_name;
  return (part.empty() ? dir : dir / part).string();
}

nlohmann::json ReadPlanJson(const std::string& out_dir) {
  const std::string path = (fs::path(out_dir) / "plan.json").string();
  std::ifstream in(path);
  if (!in)
    throw InputError("no plan.json: not a thirdeye run directory (thirdeye run writes it)",
                     {path, 0, "", ""});
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("schema", "") != "thirdeye_plan" || j.value("version", 0) != 1)
      throw InputError("not a version 1 thirdeye plan", {path, 0, "", ""});
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("malformed plan: ") + e.what(), {path, 0, "", ""});
  }
}

}  // namespace thirdeye::experiments
