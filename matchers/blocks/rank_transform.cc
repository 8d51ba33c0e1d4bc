#include "matchers/blocks/rank_transform.h"

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "core/error.h"

namespace thirdeye::matchers {

std::string RankWindowProblem(int side) {
  if (side != 0 && (side < 3 || side % 2 == 0))
    return "rank_window=" + std::to_string(side) + " must be 0 (off) or odd and >= 3";
  return "";
}

cv::Mat RankTransform(const cv::Mat& luma8, int side) {
  if (luma8.type() != CV_8UC1)
    throw core::InputError("RankTransform: expected an 8-bit single-channel image");
  if (side < 3 || side > 11 || side % 2 == 0)
    throw core::InputError("RankTransform: window side " + std::to_string(side) +
                           " must be odd and in [3, 11]");
  const int r = side / 2, w = luma8.cols, h = luma8.rows;
  cv::Mat padded;
  cv::copyMakeBorder(luma8, padded, r, r, r, r, cv::BORDER_REPLICATE);
  cv::Mat out(h, w, CV_8U, cv::Scalar(0));
  // One neighbour offset at a time over whole rows, so the comparisons
  // vectorise; the centre itself counts as one tie, removed at the end.
  for (int y = 0; y < h; ++y) {
    const uint8_t* __restrict c = padded.ptr<uint8_t>(y + r) + r;
    uint8_t* __restrict o = out.ptr<uint8_t>(y);
    for (int dy = -r; dy <= r; ++dy) {
      const uint8_t* row = padded.ptr<uint8_t>(y + r + dy) + r;
      for (int dx = -r; dx <= r; ++dx) {
        const uint8_t* __restrict n = row + dx;
        for (int x = 0; x < w; ++x)
          o[x] = static_cast<uint8_t>(o[x] + (n[x] < c[x] ? 2 : 0) + (n[x] == c[x] ? 1 : 0));
      }
    }
    for (int x = 0; x < w; ++x) o[x] = static_cast<uint8_t>(o[x] - 1);
  }
  return out;
}

}  // namespace thirdeye::matchers
