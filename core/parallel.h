// Parallel loops over rows or items, on TBB. Work is split so that results
// never depend on the number of threads (each index is handled independently).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

namespace thirdeye::core {

// Runs fn(i) for i in [begin, end), in parallel, in chunks of at least grain.
void ParallelFor(int64_t begin, int64_t end, const std::function<void(int64_t)>& fn,
                 int64_t grain = 1);

// Runs fn(lo, hi) over sub-ranges covering [begin, end).
void ParallelForRange(int64_t begin, int64_t end, const std::function<void(int64_t, int64_t)>& fn,
                      int64_t grain = 1);

// Limits the threads used by all parallel loops while the object lives
// (0 = all hardware threads).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

int HardwareThreads();

// The threads parallel loops may use now: the innermost ThreadLimit in
// force, else every hardware thread.
int ActiveThreads();

}  // namespace thirdeye::core
