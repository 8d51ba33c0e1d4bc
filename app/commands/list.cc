// thirdeye list: the registered matchers with their parameters.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands/commands.h"
#include "matchers/registry.h"

namespace thirdeye::app {

namespace {

const char* TypeName(ParamSpec::Type t) {
  switch (t) {
    case ParamSpec::Type::kBool:
      return "bool";
    case ParamSpec::Type::kInt:
      return "int";
    case ParamSpec::Type::kDouble:
      return "float";
    case ParamSpec::Type::kString:
      return "choice";
  }
  return "";
}

std::string Range(const ParamSpec& s) {
  if (s.type == ParamSpec::Type::kString) {
    std::string out;
    for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
    return out;
  }
  if (s.type == ParamSpec::Type::kBool) return "true|false";
  return RangeText(s, 10);
}

}  // namespace

void AddListCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("list", "List the matchers and their parameters");
  auto json = std::make_shared<bool>(false);
  auto names_only = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print as JSON");
  cmd->add_flag("--names", *names_only, "print only the names, one per line");
  cmd->callback([json, names_only] {
    const auto& reg = MatcherRegistry::Global();
    if (*names_only) {
      for (const auto& n : reg.Names()) std::printf("%s\n", n.c_str());
      return;
    }
    if (*json) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& n : reg.Names()) {
        const MatcherInfo& info = reg.Info(n);
        nlohmann::json params = nlohmann::json::array();
        for (const auto& p : info.params)
          params.push_back({{"name", p.name},
                            {"type", TypeName(p.type)},
                            {"default", ParamValueToString(p.default_value)},
                            {"range", Range(p)},
                            {"description", p.description}});
        out.push_back({{"name", info.name},
                       {"description", info.description},
                       {"reference", info.reference},
                       {"dense", info.dense},
                       {"params", params}});
      }
      std::printf("%s\n", out.dump(2).c_str());
      return;
    }
    for (const auto& n : reg.Names()) {
      const MatcherInfo& info = reg.Info(n);
      std::printf("%-6s %s%s\n       %s\n", info.name.c_str(), info.description.c_str(),
                  info.dense ? "" : " (semi-dense)", info.reference.c_str());
      for (const auto& p : info.params)
        std::printf("         %-16s %-6s %-8s %-18s %s\n", p.name.c_str(), TypeName(p.type),
                    ParamValueToString(p.default_value).c_str(), Range(p).c_str(),
                    p.description.c_str());
      std::printf("\n");
    }
  });
}

}  // namespace thirdeye::app
