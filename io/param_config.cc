#include "io/param_config.h"

#include "core/log.h"

namespace thirdeye {

bool HoldsParam(const ConfigMap& map, const ParamSpec& spec) {
  return map.Has(spec.name) || (!spec.old_name.empty() && map.Has(spec.old_name));
}

ParamValue ReadParamValue(const ConfigMap& map, const ParamSpec& spec) {
  std::string key = spec.name;
  if (!map.Has(key) && !spec.old_name.empty() && map.Has(spec.old_name)) {
    key = spec.old_name;
    spdlog::warn("{}: now spelled '{}' (the old key '{}' is still read)", map.Where(key).ToString(),
                 spec.name, key);
  }
  ParamValue value;
  switch (spec.type) {
    case ParamSpec::Type::kBool:
      value = map.GetBool(key);
      break;
    case ParamSpec::Type::kInt:
      value = map.GetInt(key);
      break;
    case ParamSpec::Type::kDouble:
      value = map.GetDouble(key);
      break;
    case ParamSpec::Type::kString:
      value = map.GetString(key);
      break;
  }
  if (std::string why = CheckParamValue(spec, value); !why.empty()) map.Fail(key, why);
  return value;
}

}  // namespace thirdeye
