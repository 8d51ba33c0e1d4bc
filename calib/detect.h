// Finding the calibration board in images, and reading points that another
// tool already detected (OpenCV FileStorage per-frame nodes, mrgingham/mrcal
// corners.vnl). Every source yields points keyed by a frame key, so that the
// cameras' observations of one board pose can be matched up.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/board.h"

namespace thirdeye::calib {

struct DetectionOptions {
  // Chessboards: findChessboardCornersSB first, then the classic detector
  // refined with cornerSubPix when SB fails.
  bool classic_fallback = true;
  int subpix_half_window = 5;  // cornerSubPix window is (2w+1)^2
  // Reorder points that came out rotated by 180 degrees (see DetectBoard).
  bool fix_flips = true;
  // Chessboards: refine every corner to the saddle point of the smoothed
  // intensity (RefineSaddlePoints); the detectors' own estimates carry a
  // radial bias of a few hundredths of a pixel on rendered captures.
  bool saddle_refinement = true;

  std::string Check() const;
};

struct Detection {
  bool found = false;
  std::vector<cv::Point2f> points;  // board.NumPoints(), in ObjectPoints() order
  std::string method;               // "sb", "classic+subpix", "circles"
  bool flipped = false;             // the order was reversed by the flip check
  double sharpness_px = 0;          // chessboards: mean edge width (smaller = sharper)
  int saddle_kept = 0;              // corners the saddle refinement left as detected
  std::string reason;               // why it was not found / rejected
};

// Finds the board in a grey or colour 8-bit image. The flip check: for
// chessboards whose 180-degree rotation swaps colours (cols + rows odd) the
// first square (corners 0, 1, cols, cols+1) must be the light one; otherwise
// the first point must lie above-left of the last one in the image.
Detection DetectBoard(const cv::Mat& image, const BoardSpec& board,
                      const DetectionOptions& options);

// Saddle-point refinement of chessboard corners: the intensity smoothed by a
// Gaussian of `smoothing_px` is fitted by a quadratic over a Gaussian-weighted
// window of `window_sigma_px` centred on the estimate, the estimate moves to
// the quadratic's saddle point, and this repeats until it moves less than
// `tolerance_px`. The fixed point is the centre of point symmetry of the
// corner, so the estimate is unbiased for any straight-edged corner whatever
// the edges' angles, blur, tone curve or contrast. On small boards both scales
// shrink so that their sum is a quarter of the spacing to the nearest grid
// neighbour.
struct SaddleOptions {
  double smoothing_px = 1.0;
  double window_sigma_px = 1.5;
  double tolerance_px = 1e-4;
  int max_iterations = 20;
  double max_shift_px = 1.5;  // farther from the detector's estimate: keep the estimate
  // sqrt(-det Hessian) of the fit, grey levels per px^2; below it there is no
  // corner (a sharp 8-bit corner has about 30, a blurred faint one 3).
  double min_saddle_curvature = 0.5;
};

// Refines points (a cols x rows grid in row-major order, as DetectBoard
// returns) in place. Returns how many points kept the detector's estimate
// because the fit was not a saddle, left the image or moved too far.
int RefineSaddlePoints(const cv::Mat& grey, int cols, int rows, std::vector<cv::Point2f>& points,
                       const SaddleOptions& options = {});

// One image of a glob with its detection.
struct ImageDetection {
  std::string path;
  std::string frame_key;  // what the wildcard matched, e.g. "01" for left01.jpg of left*.jpg
  cv::Size image_size;
  Detection detection;
};

// Sorted files matching a shell glob; InputError when nothing matches.
std::vector<std::string> GlobFiles(const std::string& pattern);
// The part of a path's file name matched by the wildcards of the pattern's
// file name (prefix before the first '*' and suffix after the last removed).
std::string FrameKeyFromGlob(const std::string& pattern, const std::string& path);

// Detects the board in every image of the glob (in parallel, order kept).
// Throws InputError when images disagree in size.
std::vector<ImageDetection> DetectInImages(const std::string& glob, const BoardSpec& board,
                                           const DetectionOptions& options);

// OpenCV FileStorage (json/yaml/xml) with nodes frame_<n>, each 2*num_points
// floats (x, y, ...); keys are "<n>". InputError names file and node when a
// node has the wrong size.
std::map<std::string, std::vector<cv::Point2f>> ReadOpenCVPointsFile(const std::string& path,
                                                                     int num_points);

// mrgingham/mrcal corners.vnl ("# filename x y [level]" rows, "- -" for an
// image without a board). Rows whose file name matches `filename_glob` (all
// when empty) are kept; keys come from FrameKeyFromGlob. Points with level
// "-" (mrgingham's "not detected") are rejected as a whole image.
std::map<std::string, std::vector<cv::Point2f>> ReadCornersVnl(const std::string& path,
                                                               const std::string& filename_glob,
                                                               int num_points);

}  // namespace thirdeye::calib
