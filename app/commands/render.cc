// thirdeye render CONFIG --out DIR [--frames N] [--set key=value]...
// Renders synthetic triplets with ground truth (or, for a config with
// `mode: calibration`, checkerboard captures with the true rig).
#include "renderer/render.h"

#include <memory>
#include <string>
#include <vector>

#include "commands/commands.h"
#include "core/log.h"
#include "renderer/calibration_captures.h"
#include "renderer/config.h"

namespace thirdeye::app {

void AddRenderCommand(CLI::App& app) {
  struct Options {
    std::string config, out;
    int frames = -1;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render synthetic triplets with exact ground truth from a scene config\n"
      "(configs/render/*.yaml), or checkerboard captures for a config with mode: calibration");
  cmd->add_option("config", o->config, "render config (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (a triplet directory)")->required();
  cmd->add_option("--frames", o->frames,
                  "frames (or calibration captures) to render; default: the config's count")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", o->sets, "override a config key, e.g. --set rig.width=400 (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->callback([o] {
    const ConfigMap root = LoadConfigWithOverrides(o->config, o->sets);
    if (root.Has("mode") && root.GetString("mode") == "calibration") {
      render::RenderCalibrationCaptures(render::ParseCalibrationConfig(root), o->out, o->frames);
      ExitCode() = 0;
      return;
    }
    const render::RenderConfig config = render::ParseRenderConfig(root);
    const auto stats = render::RenderSequence(config, o->out, o->frames);
    double seconds = 0;
    int64_t rays = 0;
    for (const auto& s : stats) {
      seconds += s.seconds;
      rays += s.rays.Total();
    }
    spdlog::info("render: {} frames into {} in {:.1f} s, {:.1f} M rays/s", stats.size(), o->out,
                 seconds, seconds > 0 ? rays / seconds * 1e-6 : 0.0);
    ExitCode() = 0;
  });
}

}  // namespace thirdeye::app
