// The first stage of the report: the job records of one or more run
// directories of a plan (the shards of a run), read once into the series the
// tables are built from, with each job's outcome and the failures. Nothing is
// written here; CopyExamples brings the example images of merged shards into
// the report directory.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "experiments/calibration.h"
#include "experiments/plan.h"
#include "experiments/report_disagreement.h"
#include "experiments/report_parts.h"

namespace thirdeye::experiments::report {

struct JobFailure {
  std::string id, error;
};

// What the records say of one job of the plan.
struct JobOutcome {
  std::string status;      // the record's status ("ok", "failed"), or "missing" without one
  std::string from_dir;    // the run directory whose record counts ("" when missing)
  size_t frame_index = 0;  // of the job's frame within its case
};

struct RunRecords {
  ReportData data;                   // the plan's names and the series of the ok records
  std::vector<JobOutcome> outcomes;  // one per job of the plan, in plan order
  int ok = 0, failed = 0, missing = 0;
  std::vector<JobFailure> failures;                        // in plan order
  std::map<std::string, DisagreementTotals> disagreement;  // by case
  CalibrationSpreads calibration;
};

// Reads every job's current record; the first directory holding an ok record
// wins, else the first holding any.
RunRecords GatherRecords(const Plan& plan, const std::vector<std::string>& run_dirs);

// Copies the example images of ok jobs whose record came from another
// directory than `out_dir` (merged shards) into `out_dir`.
void CopyExamples(const Plan& plan, const RunRecords& records, const std::string& out_dir);

}  // namespace thirdeye::experiments::report
