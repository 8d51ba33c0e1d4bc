// Calibration targets: chessboards (inner corners) and OpenCV's asymmetric
// circle grids, with their points in the board frame (z = 0, metres).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace thirdeye::calib {

enum class PatternKind { kChessboard, kAsymmetricCircles };

// "chessboard" or "acircles"; throws InputError listing the accepted names.
PatternKind ParsePatternKind(const std::string& name);
std::string PatternKindName(PatternKind kind);

struct BoardSpec {
  PatternKind kind = PatternKind::kChessboard;
  // Chessboard: inner corners per row (cols) and per column (rows), as OpenCV's
  // patternSize. Circle grid: circles per row and number of rows.
  int cols = 9, rows = 6;
  // Chessboard: square side; circle grid: the spacing s of OpenCV's layout,
  // point (row i, column j) = ((2j + i % 2) s, i s, 0).
  double square_m = 0.025;

  int NumPoints() const { return cols * rows; }
  cv::Size PatternSize() const { return {cols, rows}; }
  // Row-major: point k = (row k / cols, column k % cols).
  std::vector<cv::Point3f> ObjectPoints() const;
  // Empty when usable, otherwise what is wrong.
  std::string Check() const;
};

// "9x6" -> cols 9, rows 6. Throws InputError naming `what` on bad text.
void ParseBoardSize(const std::string& text, BoardSpec& board, const std::string& what = "--board");

}  // namespace thirdeye::calib
