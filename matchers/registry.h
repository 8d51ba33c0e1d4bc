// One registry of matchers: names, one-line descriptions, documented
// parameters with defaults, and factories. Implementations register in
// builtin.cc (explicitly, so static linking never drops them).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/params.h"
#include "matchers/matcher.h"

namespace thirdeye {

struct MatcherInfo {
  std::string name;         // lower-case, as in the study ("sad", "gc", ...)
  std::string description;  // one line
  std::string reference;    // the paper
  std::vector<ParamSpec> params;
  bool dense = true;  // false for semi-dense methods (NaN where unmatched)
  // Builds the matcher from a complete parameter set; throws InputError when
  // the combination of values is invalid (the options struct's Check()).
  std::function<std::unique_ptr<Matcher>(const ParamSet&)> create;
};

class MatcherRegistry {
 public:
  // The registry with every built-in matcher.
  static const MatcherRegistry& Global();

  void Register(MatcherInfo info);
  bool Has(const std::string& name) const;
  // Throws InputError listing the known names when `name` is unknown.
  const MatcherInfo& Info(const std::string& name) const;
  std::vector<std::string> Names() const;  // registration order

  // Defaults of `name` overridden by key=value pairs.
  ParamSet Params(const std::string& name,
                  const std::map<std::string, std::string>& overrides = {}) const;
  std::unique_ptr<Matcher> Create(const std::string& name,
                                  const std::map<std::string, std::string>& overrides = {}) const;

 private:
  std::vector<MatcherInfo> infos_;
};

// Splits "key=value" (for --set); throws InputError on a missing '='.
std::pair<std::string, std::string> ParseKeyValue(const std::string& text);

// Called once by MatcherRegistry::Global(); each family adds its matchers here.
void RegisterBuiltinMatchers(MatcherRegistry& registry);

}  // namespace thirdeye
