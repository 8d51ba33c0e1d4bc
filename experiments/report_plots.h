// The report's plots: the plotting script (python3 + matplotlib) run on the
// files written into the report directory; it writes plots/*.png there.
#pragma once

#include <string>

namespace thirdeye::experiments::report {

// Runs the script (FindPlotScript(script_path), report_parts.h) on `out_dir`
// with /usr/bin/python3, python3 on PATH, or $THIRDEYE_PYTHON. Returns whether
// it succeeded; a missing script or a failing run is logged, since the tables
// stand without the plots.
bool WritePlots(const std::string& out_dir, const std::string& script_path = "");

}  // namespace thirdeye::experiments::report
