// Pre-detected board points: OpenCV FileStorage files of frame_<n> nodes and
// mrgingham/mrcal corners.vnl, read directly and through LoadObservations.
// The format is picked from the first byte, as a user's file extension would.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "calib/detect.h"
#include "calib/sources.h"
#include "core/error.h"

namespace {

const char* ExtensionFor(std::string_view text) {
  if (text.starts_with("%YAML")) return ".yml";
  if (text.starts_with("<?xml")) return ".xml";
  if (text.starts_with("{")) return ".json";
  return ".vnl";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace thirdeye::calib;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string ext = ExtensionFor(text);
  const auto path = thirdeye::fuzz::ScratchDir() / ("points" + ext);
  thirdeye::fuzz::WriteBytes(path, text);
  BoardSpec board;
  board.cols = 2;
  board.rows = 2;
  try {
    if (ext == ".vnl") {
      (void)ReadCornersVnl(path.string(), "", board.NumPoints());
    } else {
      (void)ReadOpenCVPointsFile(path.string(), board.NumPoints());
    }
  } catch (const thirdeye::InputError&) {
  }
  try {
    CameraSource cam0{"cam0", "", path.string(), "frame*-cam0.jpg", {64, 48}};
    CameraSource cam1{"cam1", "", path.string(), "frame*-cam1.jpg", {64, 48}};
    const LoadedObservations obs = LoadObservations({cam0, cam1}, board, DetectionOptions{});
    if (obs.data.NumCameras() != 2) __builtin_trap();
  } catch (const thirdeye::InputError&) {
  }
  return 0;
}
