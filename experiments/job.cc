#include "experiments/job.h"

#include <fnmatch.h>
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <thread>
#include <vector>

#include "eval/disagreement.h"
#include "eval/ground_truth.h"
#include "eval/json.h"
#include "eval/maps.h"
#include "eval/prediction_error.h"
#include "experiments/calibration.h"
#include "experiments/plan.h"
#include "io/image_io.h"
#include "io/middlebury.h"
#include "io/synthetic.h"
#include "io/visualize.h"
#include "matchers/registry.h"

namespace fs = std::filesystem;

namespace thirdeye::experiments {

namespace {

std::string Str(const nlohmann::json& j, const char* key, const std::string& def = "") {
  return j.contains(key) ? j.at(key).get<std::string>() : def;
}

int Int(const nlohmann::json& j, const char* key, int def) {
  return j.contains(key) ? std::stoi(j.at(key).get<std::string>()) : def;
}

// The faults of THIRDEYE_FAULT_INJECT, for the runner's isolation tests.
void MaybeInjectFault(const std::string& job_id) {
  const char* spec = std::getenv("THIRDEYE_FAULT_INJECT");
  if (!spec || !*spec) return;
  const std::string s = spec;
  const auto colon = s.find(':');
  if (colon == std::string::npos) return;
  const std::string kind = s.substr(0, colon), glob = s.substr(colon + 1);
  if (fnmatch(glob.c_str(), job_id.c_str(), 0) != 0) return;
  if (kind == "crash") std::raise(SIGSEGV);
  if (kind == "hang")
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  if (kind == "oom") {
    std::vector<std::unique_ptr<char[]>> hog;
    for (;;) {
      hog.emplace_back(new char[64 << 20]);
      for (size_t i = 0; i < (64u << 20); i += 4096) hog.back()[i] = 1;
    }
  }
}

double CpuSeconds(const rusage& u) {
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

PredictionErrorOptions OptionsFrom(const nlohmann::json& values) {
  ParamSet params(PredictionErrorOptions::Specs());
  for (const auto& [k, v] : values.items()) params.Set(k, v.get<std::string>(), "the evaluation");
  return PredictionErrorOptions::FromParams(params);
}

nlohmann::json BaseRecord(const nlohmann::json& job) {
  return {{"schema", "thirdeye_job"},    {"version", kRecordVersion}, {"id", job.at("id")},
          {"key", job.at("key")},        {"case", job.at("case")},    {"frame", job.at("frame")},
          {"matcher", job.at("matcher")}};
}

// Where N(t) and ground truth disagree, by cause (eval/disagreement.h), for
// the primary prediction error; with `picture_dir`, also disagreement.png
// there. Forward warping has no per-pixel verdict in the reference frame: the
// record says so instead.
nlohmann::json ScoreDisagreement(const TripletFrame& frame, const cv::Mat& scored,
                                 const cv::Mat& raw, const EvaluationMasks& masks,
                                 const PredictionErrorOptions& options,
                                 const PredictionErrorResult& pe, const std::string& picture_dir) {
  if (options.variant != WarpVariant::kInverse)
    return {{"skipped", "forward warping has no per-pixel verdict in the reference frame"}};
  DisagreementInput in;
  in.reference = frame.left;
  in.third = frame.third;
  in.disparity = scored;
  in.raw_disparity = raw;
  in.gt_disparity = frame.gt.disparity_left;
  in.masks = masks;
  in.visible_third = frame.gt.visible_third;
  in.geometry = frame.geometry;
  in.options = options;
  const DisagreementResult r = ClassifyDisagreement(in, pe, !picture_dir.empty());
  if (!picture_dir.empty()) {
    fs::create_directories(picture_dir);
    WriteImage((fs::path(picture_dir) / "disagreement.png").string(),
               DisagreementPicture(frame.left, r));
  }
  return ToJson(r);
}

}  // namespace

std::unique_ptr<TripletSource> OpenLocatorSource(const nlohmann::json& locator) {
  const std::string type = Str(locator, "type");
  const std::string path = Str(locator, "path");
  if (type == "triplet_dir") return OpenTripletDirectory(path);
  if (type == "tsukuba") {
    TsukubaViews v;
    v.ref = Int(locator, "ref", v.ref);
    v.right = Int(locator, "right", v.right);
    v.third = Int(locator, "third", v.third);
    return OpenTsukuba(path, v);
  }
  if (type == "books2005") {
    BooksViews v;
    v.pair_dir = Str(locator, "pair", v.pair_dir);
    v.third_view = Str(locator, "third_view", v.third_view);
    v.third_dir = Str(locator, "third_dir", v.third_dir);
    return OpenBooks2005(path, v);
  }
  throw InputError("frame locator of type '" + type + "' has no source");
}

TripletFrame LoadJobFrame(const std::string& out_dir, const nlohmann::json& job) {
  const nlohmann::json& locator = job.at("locator");
  const std::string type = Str(locator, "type");
  const std::string frame_id = job.at("frame").get<std::string>();
  TripletFrame frame;
  if (type == "render") {
    const int index = locator.at("index").get<int>();
    char dir_name[16];
    std::snprintf(dir_name, sizeof dir_name, "%06d", index);
    frame = LoadTripletFrame(
        RenderedCaseDir(out_dir, job.at("case").get<std::string>(), Str(locator, "part")), dir_name,
        /*with_depth=*/false);
  } else if (type == "synthetic") {
    SyntheticTripletOptions o;
    o.width = locator.at("width").get<int>();
    o.height = locator.at("height").get<int>();
    o.noise_stddev = locator.at("noise").get<double>();
    o.seed = locator.at("seed").get<uint64_t>();
    o.third_gain = locator.at("third_gain").get<double>();
    frame = MakeSyntheticTriplet(o);
  } else if (type == "triplet_dir") {
    frame = LoadTripletFrame(Str(locator, "path"), frame_id, /*with_depth=*/false);
  } else {
    frame = OpenLocatorSource(locator)->LoadFrame(0);
  }
  frame.id = frame_id;
  return frame;
}

nlohmann::json FailedRecord(const nlohmann::json& job, const std::string& reason) {
  nlohmann::json r = BaseRecord(job);
  r["status"] = "failed";
  r["error"] = reason;
  return r;
}

void WriteRecord(const std::string& out_dir, const nlohmann::json& job,
                 const nlohmann::json& record) {
  const std::string path = RecordPath(out_dir, job);
  fs::create_directories(fs::path(path).parent_path());
  WriteFileAtomically(path, record.dump(1) + "\n");
}

nlohmann::json ReadCurrentRecord(const std::string& out_dir, const nlohmann::json& job) {
  std::ifstream in(RecordPath(out_dir, job));
  if (!in) return nullptr;
  try {
    nlohmann::json r = nlohmann::json::parse(in);
    if (r.value("schema", "") == "thirdeye_job" && r.value("key", "") == job.at("key")) return r;
  } catch (const nlohmann::json::exception&) {
    // A record that does not parse is not a result: the job runs again.
  }
  return nullptr;
}

const nlohmann::json& FindJob(const nlohmann::json& plan, const std::string& id) {
  for (const auto& job : plan.at("jobs"))
    if (job.at("id") == id) return job;
  throw InputError("no job '" + id + "' in the plan");
}

nlohmann::json RunJob(const std::string& out_dir, const nlohmann::json& plan,
                      const nlohmann::json& job) {
  const auto t0 = std::chrono::steady_clock::now();
  rusage usage0{};
  getrusage(RUSAGE_SELF, &usage0);
  nlohmann::json record = BaseRecord(job);
  const std::string id = job.at("id");
  try {
    MaybeInjectFault(id);
    const TripletFrame frame = LoadJobFrame(out_dir, job);
    if (!frame.HasThird())
      throw InputError("the frame has no third view: the prediction error needs one",
                       {"", 0, "", id});
    const nlohmann::json& m = plan.at("matchers").at(job.at("matcher_index").get<size_t>());
    std::map<std::string, std::string> overrides;
    for (const auto& [k, v] : m.at("overrides").items()) overrides[k] = v.get<std::string>();
    const auto matcher = MatcherRegistry::Global().Create(m.at("name"), overrides);

    const auto m0 = std::chrono::steady_clock::now();
    const MatchResult result =
        matcher->Match({frame.left, frame.right, frame.min_disparity, frame.max_disparity});
    record["match_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();

    const nlohmann::json& evaluation = plan.at("evaluation");
    const MapsScored maps =
        ParseMapsScored(evaluation.at("maps").get<std::string>(), "evaluation.maps");
    record["maps"] = ToString(maps);
    // Every prediction error scores the map ground truth scores (evaluation.maps).
    const cv::Mat scored = MapForPredictionError(result.disparity, maps);
    PredictionErrorOptions primary = OptionsFrom(evaluation.at("prediction_error"));
    const bool example = job.value("example", false);
    // The masks also locate N(t)'s disagreements with ground truth pixel by pixel.
    primary.keep_images = example || frame.gt.HasDisparity();
    const PredictionErrorResult pe =
        ComputePredictionError(frame.left, frame.third, scored, frame.geometry, primary);
    nlohmann::json pe_json = ToJson(pe);
    record["prediction_error"] = pe_json;
    record["calibration_spread"] = ScoreCalibrationSpread(job, evaluation, frame, scored, primary);
    nlohmann::json variants = nlohmann::json::object();
    for (const auto& [name, values] : evaluation.at("variants").items())
      variants[name] = ToJson(ComputePredictionError(frame.left, frame.third, scored,
                                                     frame.geometry, OptionsFrom(values)));
    record["variants"] = variants;
    int64_t finite = 0;
    for (int y = 0; y < result.disparity.rows; ++y)
      for (int x = 0; x < result.disparity.cols; ++x)
        finite += std::isfinite(result.disparity.at<float>(y, x));
    record["density"] = static_cast<double>(finite) / result.disparity.total();
    if (frame.gt.HasDisparity()) {
      GroundTruthOptions g;
      g.fill_holes = FillHolesForGroundTruth(maps);
      const EvaluationMasks masks = MakeEvaluationMasks(frame.gt, frame.left);
      record["ground_truth"] =
          ToJson(ScoreAgainstGroundTruth(result.disparity, frame.gt.disparity_left, masks, g));
      const std::string picture_dir = example ? ExampleDir(out_dir, job) : "";
      record["disagreement"] =
          ScoreDisagreement(frame, scored, result.disparity, masks, primary, pe, picture_dir);
    } else {
      record["ground_truth"] = nullptr;
      record["disagreement"] = nullptr;
    }
    record["disparity_range"] = {frame.min_disparity, frame.max_disparity};
    record["size"] = {frame.left.cols, frame.left.rows};

    if (plan.at("outputs").at("disparities").get<bool>()) {
      const std::string path = DisparityPath(out_dir, job);
      fs::create_directories(fs::path(path).parent_path());
      WritePfm(path, result.disparity);
    }
    if (example) {
      const std::string dir = ExampleDir(out_dir, job);
      WritePredictionImages(pe, dir);
      WriteImage((fs::path(dir) / "disparity.png").string(),
                 ColorizeDisparity(result.disparity, frame.min_disparity, frame.max_disparity));
      // The frame's own pictures, shared by its matchers (atomic, identical writes).
      const fs::path frame_dir = fs::path(dir).parent_path();
      WriteImage((frame_dir / "left.png").string(), frame.left);
      WriteImage((frame_dir / "third.png").string(), frame.third);
      if (frame.gt.HasDisparity())
        WriteImage(
            (frame_dir / "gt_disparity.png").string(),
            ColorizeDisparity(frame.gt.disparity_left, frame.min_disparity, frame.max_disparity));
    }
    record["status"] = "ok";
  } catch (const InputError& e) {
    record["status"] = "failed";
    record["error"] = e.what();
  } catch (const std::bad_alloc&) {
    record["status"] = "failed";
    record["error"] = "out of memory";
  } catch (const std::exception& e) {
    // A bug rather than bad input, but one job's bug must not stop the others.
    record["status"] = "failed";
    record["error"] = std::string("internal error: ") + e.what();
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  record["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  record["cpu_seconds"] = CpuSeconds(usage) - CpuSeconds(usage0);
  // Of the whole process: the job's own peak when it runs in its own process.
  record["peak_rss_mb"] = usage.ru_maxrss / 1024.0;  // Linux reports KiB
  WriteRecord(out_dir, job, record);
  return record;
}

}  // namespace thirdeye::experiments
