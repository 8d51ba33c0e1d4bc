// Running a planned experiment: render the frames this shard owns (cached by
// key), then run every job without a current record, each in its own worker
// process with a time and memory limit, a few at a time. A job's record is
// written atomically when it finishes, so a run killed at any moment resumes
// where it stopped, with nothing lost and nothing run twice.
#pragma once

#include <string>
#include <vector>

#include "experiments/config.h"
#include "experiments/plan.h"

namespace thirdeye::experiments {

struct RunOptions {
  std::string out_dir;
  Shard shard;
  bool dry_run = false;       // print the plan, run nothing
  bool retry_failed = false;  // run failed jobs again (they are kept otherwise)
  int jobs = -1;              // concurrent jobs; -1 = the config's runner.jobs
  // The worker executable (thirdeye itself, run as `run-job DIR ID`). Empty:
  // jobs run one after the other in this process, without isolation.
  std::string worker;
  std::string command_line;  // for the run's metadata
};

struct RunSummary {
  int planned_jobs = 0;  // in the whole plan
  int owned_jobs = 0;    // in this shard
  int already_done = 0;  // found with a current record
  int ran = 0;
  int failed = 0;  // of those that ran
  int rendered_frames = 0;
  double seconds = 0;
};

RunSummary RunExperiment(const ExperimentConfig& config, const RunOptions& options);

// Builds the worker command line (exposed for tests).
// The worker learns where the plan's locator roots are on this machine from
// its command line, so plan.json names none.
std::vector<std::string> WorkerCommand(const std::string& worker, int threads,
                                       const std::string& out_dir, const std::string& job_id,
                                       const LocatorRoots& roots);

}  // namespace thirdeye::experiments
