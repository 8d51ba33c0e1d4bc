// Speed of the local matchers against OpenCV's StereoBM on Middlebury teddy,
// in the same process and on one thread each. Every benchmark reports the
// counter `ratio_vs_stereobm` = (our time) / (StereoBM 9x9 time, 64 disparities),
// from wall-clock medians, and `cpu_ratio_vs_stereobm` from process CPU time
// (the steadier figure when other jobs share the machine). Notes, profile and
// the figures the README quotes: results/bench/local_bench.md.
//
//   build/bin/local_bench --benchmark_repetitions=5 --benchmark_out=results/bench/local_bench.json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/image.h"
#include "core/parallel.h"
#include "io/middlebury.h"
#include "matchers/local.h"
#include "matchers/registry.h"

namespace thirdeye::bench {
namespace {

struct Pair {
  cv::Mat left, right, left8, right8;
  bool ok = false;
};

const Pair& Teddy() {
  static Pair p = [] {
    Pair out;
    const char* root = std::getenv("THIRDEYE_DATA");
    const std::string dir = std::string(root ? root : "../shared/data") + "/middlebury/v2/teddy";
    try {
      const io::TripletFrame f = io::OpenMiddleburyV2(dir)->LoadFrame(0);
      out.left = f.left;
      out.right = f.right;
      out.left8 = core::ToLuma8(f.left);
      out.right8 = core::ToLuma8(f.right);
      out.ok = true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "teddy not available (%s); set THIRDEYE_DATA\n", e.what());
    }
    return out;
  }();
  return p;
}

struct Seconds {
  double wall = 0, cpu = 0;
};

// Medians of wall-clock and process CPU time over `runs` calls.
template <typename F>
Seconds MedianSeconds(F&& fn, int runs) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < runs; ++i) {
    const auto a = std::chrono::steady_clock::now();
    const std::clock_t c = std::clock();
    fn();
    cpu.push_back(static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  auto median = [](std::vector<double>& t) {
    std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
    return t[t.size() / 2];
  };
  return {median(wall), median(cpu)};
}

Seconds StereoBmSeconds() {
  static const Seconds s = [] {
    const Pair& p = Teddy();
    auto bm = cv::StereoBM::create(64, 9);
    cv::Mat out;
    return MedianSeconds([&] { bm->compute(p.left8, p.right8, out); }, 31);
  }();
  return s;
}

void RunMatcher(benchmark::State& state, const std::string& name,
                const std::map<std::string, std::string>& params) {
  const Pair& p = Teddy();
  if (!p.ok) {
    state.SkipWithError("teddy not found below THIRDEYE_DATA");
    return;
  }
  cv::setNumThreads(1);
  core::ThreadLimit one(1);
  const Seconds bm = StereoBmSeconds();
  auto m = matchers::MatcherRegistry::Global().Create(name, params);
  double wall = 0, cpu = 0;
  int64_t n = 0;
  for (auto _ : state) {
    const auto a = std::chrono::steady_clock::now();
    const std::clock_t c = std::clock();
    auto r = m->Match({p.left, p.right, 0, 63});
    benchmark::DoNotOptimize(r.disparity.data);
    cpu += static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    ++n;
  }
  state.counters["stereobm_s"] = bm.wall;
  state.counters["stereobm_cpu_s"] = bm.cpu;
  state.counters["ratio_vs_stereobm"] = (wall / n) / bm.wall;
  state.counters["cpu_ratio_vs_stereobm"] = (cpu / n) / bm.cpu;
}

void BM_StereoBM_9x9(benchmark::State& state) {
  const Pair& p = Teddy();
  if (!p.ok) {
    state.SkipWithError("teddy not found below THIRDEYE_DATA");
    return;
  }
  cv::setNumThreads(1);
  auto bm = cv::StereoBM::create(64, 9);
  cv::Mat out;
  for (auto _ : state) bm->compute(p.left8, p.right8, out);
}

void BM_Sad_9x9(benchmark::State& s) { RunMatcher(s, "sad", {}); }
// The same window and range as StereoBM with the extras off: the bare engine.
void BM_Sad_9x9_Plain(benchmark::State& s) {
  RunMatcher(s, "sad", {{"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}});
}
void BM_Shd(benchmark::State& s) { RunMatcher(s, "shd", {}); }
void BM_Shd_9x9_Plain(benchmark::State& s) {
  RunMatcher(s, "shd",
             {{"window", "9"}, {"shiftable", "0"}, {"uniqueness", "0"}, {"texture", "0"}});
}
void BM_Ncc(benchmark::State& s) { RunMatcher(s, "ncc", {}); }

// Which engine MatchBoth should take for a range: sad at its defaults on
// teddy's images over range(0) disparities, the pixel engine's CPU time over
// the plane engine's, the two timed alternately in this process
// (`pixel_over_plane`; MatchBoth takes the pixel engine where it is < 1).
void BM_SadEngines(benchmark::State& state) {
  const Pair& p = Teddy();
  if (!p.ok) {
    state.SkipWithError("teddy not found below THIRDEYE_DATA");
    return;
  }
  core::ThreadLimit one(1);
  const matchers::LocalMatcher m(matchers::LocalDefaults(matchers::LocalCost::kSad));
  const matchers::MatchInput in{p.left, p.right, 0, static_cast<int>(state.range(0)) - 1};
  double pixel = 0, plane = 0;
  cv::Mat l, r;
  for (auto _ : state) {
    std::clock_t c = std::clock();
    m.MatchBothWith(matchers::LocalMatcher::Engine::kPixelByPixel, in, &l, &r);
    pixel += static_cast<double>(std::clock() - c);
    c = std::clock();
    m.MatchBothWith(matchers::LocalMatcher::Engine::kPlaneByPlane, in, &l, &r);
    plane += static_cast<double>(std::clock() - c);
  }
  state.counters["pixel_over_plane"] = pixel / plane;
}

BENCHMARK(BM_StereoBM_9x9)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sad_9x9)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SadEngines)
    ->Arg(16)
    ->Arg(20)
    ->Arg(36)
    ->Arg(60)
    ->Arg(64)
    ->Arg(68)
    ->Arg(80)
    ->Arg(96)
    ->Arg(128)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sad_9x9_Plain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shd_9x9_Plain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ncc)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace thirdeye::bench

BENCHMARK_MAIN();
