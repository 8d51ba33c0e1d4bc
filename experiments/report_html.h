// index.html of the report: the verdict, every table, the plots found under
// plots/, the example images of each example frame, time and memory, the
// failures and the runs that produced the records.
#pragma once

#include <string>
#include <vector>

#include "experiments/plan.h"
#include "experiments/report_gather.h"
#include "experiments/report_tables.h"

namespace thirdeye::experiments::report {

// The page for the report in `out_dir` (whose plots/ and examples/ it looks
// into, linking only the images that exist) over the runs in `run_dirs`
// (whose runs/*.json it lists).
std::string ReportHtml(const Plan& plan, const RunRecords& records, const ReportContent& content,
                       const std::vector<std::string>& run_dirs, const std::string& out_dir);

}  // namespace thirdeye::experiments::report
