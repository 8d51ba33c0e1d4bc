// Shared by the fuzz targets: the contract they check is that a reader given
// any bytes either succeeds or throws thirdeye::InputError. Any other
// exception escapes LLVMFuzzerTestOneInput and aborts, so libFuzzer records
// it as a crash, as it does for sanitizer reports.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace thirdeye::fuzz {

// A scratch directory of this process (parallel fuzzers do not collide),
// removed at a normal exit; after a crash it stays for inspection.
inline const std::filesystem::path& ScratchDir() {
  struct Scratch {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("thirdeye-fuzz-" + std::to_string(::getpid()));
    Scratch() { std::filesystem::create_directories(path); }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Scratch scratch;
  return scratch.path;
}

inline void WriteBytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Splits the input at lines "#@@" so that one input can stand for several
// files (e.g. rig.yaml and frame.yaml); missing parts are empty.
inline std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size, size_t parts) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  constexpr std::string_view kSeparator = "\n#@@\n";
  while (out.size() + 1 < parts) {
    const size_t at = rest.find(kSeparator);
    if (at == std::string_view::npos) break;
    out.push_back(rest.substr(0, at + 1));
    rest.remove_prefix(at + kSeparator.size());
  }
  out.push_back(rest);
  out.resize(parts);
  return out;
}

}  // namespace thirdeye::fuzz
