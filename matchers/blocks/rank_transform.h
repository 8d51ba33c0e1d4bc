// Rank transform (Zabih & Woodfill, ECCV 1994): each pixel is replaced by
// how many pixels of the window centred on it are darker. It keeps only the
// order of intensities, so a matcher fed ranks is invariant to any monotone
// change of brightness, and one bright outlier (a specular spot, the far
// side of a depth edge) moves a rank by at most one step instead of
// dominating a window sum or a correlation.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace thirdeye::matchers {

// "" when `side` is a valid rank window for a matcher option (0 = off, else
// odd and >= 3; the upper bound is the option's range), else why not.
std::string RankWindowProblem(int side);

// Mid-ranks of an 8-bit single-channel image over a side x side window
// (odd, 3..11), borders replicated: 2 * #darker + #equal neighbours, in
// [0, 2 * (side * side - 1)] (at most 240, so CV_8U). Counting ties as half
// a step puts a flat patch at the middle value, with no spread, instead of
// at 0, so that flat windows stay flat for the matcher.
cv::Mat RankTransform(const cv::Mat& luma8, int side);

}  // namespace thirdeye::matchers
