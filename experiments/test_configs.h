// Small experiment configs written into a temporary directory, for tests.
#pragma once

#include <fstream>
#include <string>

#include "core/testing.h"

namespace thirdeye::experiments::testing {

// Writes `yaml` as DIR/NAME and returns its path.
inline std::string WriteConfig(const std::string& dir, const std::string& name,
                               const std::string& yaml) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << yaml;
  return path;
}

// Two analytic cases (no renderer), two fast matchers, one variant.
inline std::string SyntheticExperimentYaml(int frames = 2) {
  return "thirdeye_experiment: 1\n"
         "name: tiny\n"
         "seed: 3\n"
         "cases:\n"
         "  - {name: plain, source: synthetic, width: 96, height: 72, frames: " +
         std::to_string(frames) +
         ", noise: 1.0}\n"
         "  - {name: noisy, source: synthetic, width: 96, height: 72, frames: " +
         std::to_string(frames) +
         ", noise: 4.0}\n"
         "matchers: [sad, {name: ssd, label: ssd-w7, params: {window: 7}}]\n"
         "evaluation:\n"
         "  prediction_error: {comparison: gain_sad, tolerance: 8}\n"
         "  variants: {paper: {comparison: sad, tolerance: 10}}\n"
         "outputs: {plots: false}\n";
}

}  // namespace thirdeye::experiments::testing
