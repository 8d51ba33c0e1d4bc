#include "core/error.h"

#include <sstream>

namespace thirdeye {

std::string InputLocation::ToString() const {
  std::ostringstream out;
  bool any = false;
  if (!file.empty()) {
    out << file;
    if (line > 0) out << ":" << line;
    any = true;
  }
  if (!frame.empty()) {
    out << (any ? ": " : "") << "frame " << frame;
    any = true;
  }
  if (!key.empty()) {
    out << (any ? ": " : "") << "key '" << key << "'";
    any = true;
  }
  return out.str();
}

namespace {
std::string Compose(const std::string& message, const InputLocation& loc) {
  const std::string where = loc.ToString();
  return where.empty() ? message : where + ": " + message;
}
}  // namespace

InputError::InputError(const std::string& message, InputLocation location)
    : std::runtime_error(Compose(message, location)),
      location_(std::move(location)),
      message_(message) {}

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& message) {
  std::ostringstream out;
  out << "internal check failed: " << condition << " at " << file << ":" << line;
  if (!message.empty()) out << " (" << message << ")";
  throw std::logic_error(out.str());
}

}  // namespace thirdeye
