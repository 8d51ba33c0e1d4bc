// Render configurations from YAML (configs/render/*.yaml; the keys are
// documented in docs/renderer.md). Every map is read key by key through
// ConfigMap, so a misspelled key is an error naming file, line and the
// accepted keys; `--set a.b.c=value` overrides any key before parsing.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "io/yaml_config.h"
#include "renderer/lighting.h"
#include "renderer/render.h"

namespace thirdeye::renderer {

// The whole render configuration; builds the scene (room, windows, doors,
// objects, procedural placement from the seed, lights).
RenderConfig ParseRenderConfig(const io::ConfigMap& root);
RenderConfig LoadRenderConfig(const std::string& path,
                              const std::vector<std::string>& overrides = {});

// Parts shared with the calibration captures.
RigSpec ParseRigSpec(const io::ConfigMap& map);
// The keys of a `sensor:` map over `base` (the keys not given keep its values).
SensorOptions ParseSensorOptions(const io::ConfigMap& map, SensorOptions base = {});

// The `lighting:` map as a typed description (no scene is touched); the
// scene's lights come from BuildLighting (renderer/lighting.h).
LightingSpec ParseLighting(const io::ConfigMap& map);
Rgb ParseColor(const io::ConfigMap& map, const std::string& key, const Rgb& fallback);

}  // namespace thirdeye::renderer
