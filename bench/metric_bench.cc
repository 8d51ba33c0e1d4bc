// Cost of the prediction error per megapixel against the cheapest registered
// matcher, on one thread, on Tsukuba (col3 reference, col4 right, col5 third)
// scored with its filled ground-truth map. Every metric benchmark reports
// `ratio_vs_cheapest_matcher` = (metric CPU time) / (CPU time of the fastest
// matcher on the same pair, measured once in this process) and `ms_per_mpx`.
//
//   THIRDEYE_DATA=../shared/data build/bin/metric_bench
//       --benchmark_out=results/bench/metric_bench.json   (one command line)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "core/disparity_ops.h"
#include "core/parallel.h"
#include "eval/prediction_error.h"
#include "io/middlebury.h"
#include "matchers/registry.h"

namespace {

struct Case {
  thirdeye::TripletFrame frame;
  cv::Mat disparity;
  bool ok = false;
};

const Case& Tsukuba() {
  static Case c = [] {
    Case out;
    const char* root = std::getenv("THIRDEYE_DATA");
    const std::string dir =
        std::string(root ? root : "../shared/data") + "/middlebury/2001/tsukuba";
    try {
      out.frame = thirdeye::OpenTsukuba(dir, {3, 4, 5})->LoadFrame(0);
      out.disparity = out.frame.gt.disparity_left.clone();
      thirdeye::FillHolesByBackground(out.disparity);
      out.ok = true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tsukuba not available (%s); set THIRDEYE_DATA\n", e.what());
    }
    return out;
  }();
  return c;
}

template <typename F>
double MedianCpuSeconds(F&& fn, int runs) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const std::clock_t c = std::clock();
    fn();
    t.push_back(static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC);
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

// CPU seconds of the fastest registered matcher (median of 3 runs each).
double CheapestMatcherSeconds() {
  static const double s = [] {
    const Case& c = Tsukuba();
    double best = 1e30;
    std::string name;
    for (const std::string& m : thirdeye::MatcherRegistry::Global().Names()) {
      auto matcher = thirdeye::MatcherRegistry::Global().Create(m, {});
      const double t = MedianCpuSeconds(
          [&] {
            matcher->Match(
                {c.frame.left, c.frame.right, c.frame.min_disparity, c.frame.max_disparity});
          },
          3);
      if (t < best) best = t, name = m;
    }
    std::fprintf(stderr, "cheapest matcher on tsukuba: %s, %.4f CPU-s\n", name.c_str(), best);
    return best;
  }();
  return s;
}

void RunMetric(benchmark::State& state, const thirdeye::PredictionErrorOptions& o) {
  const Case& c = Tsukuba();
  if (!c.ok) {
    state.SkipWithError("tsukuba not found below THIRDEYE_DATA");
    return;
  }
  thirdeye::ThreadLimit one(1);
  const double cheapest = CheapestMatcherSeconds();
  double cpu = 0;
  int64_t n = 0;
  for (auto _ : state) {
    const std::clock_t t = std::clock();
    auto r = thirdeye::ComputePredictionError(c.frame.left, c.frame.third, c.disparity,
                                              c.frame.geometry, o);
    benchmark::DoNotOptimize(r.accurate);
    cpu += static_cast<double>(std::clock() - t) / CLOCKS_PER_SEC;
    ++n;
  }
  const double mpx = c.frame.left.total() / 1e6;
  state.counters["ms_per_mpx"] = 1e3 * (cpu / n) / mpx;
  state.counters["cheapest_matcher_ms_per_mpx"] = 1e3 * cheapest / mpx;
  state.counters["ratio_vs_cheapest_matcher"] = (cpu / n) / cheapest;
}

void BM_PredictionError_Default(benchmark::State& s) { RunMetric(s, {}); }
void BM_PredictionError_PaperExact(benchmark::State& s) {
  RunMetric(s, thirdeye::PredictionErrorOptions::PaperExact());
}

BENCHMARK(BM_PredictionError_Default)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PredictionError_PaperExact)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
