#include "geomocap/features/contour.h"

#include <cassert>

namespace geomocap::features {
namespace {

// Clockwise on screen (y down), starting east.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kWest = 4;

}  // namespace

void TraceOuterContour(const cv::Mat& mask, const RunSilhouette& s, std::vector<cv::Point>* contour) {
  assert(mask.type() == CV_8UC1 && mask.size() == s.image_size);
  contour->clear();
  if (s.empty()) return;
  const int w = mask.cols;
  const int h = mask.rows;
  auto inside = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && mask.ptr<uint8_t>(y)[x] != 0;
  };

  const cv::Point start(s.runs.front().x0, s.runs.front().y);
  contour->push_back(start);
  // The start pixel's west, north-west, north and north-east neighbours are background (it
  // is the first pixel in row-major order), so the search starts just after west.
  int back = kWest;
  cv::Point current = start;
  int first_move = -1;
  // A contour visits each pixel at most four times (once per side), which bounds the loop.
  const long limit = 4 * s.area + 8;
  for (long step = 0; step < limit; ++step) {
    int move = -1;
    for (int k = 1; k <= 8; ++k) {
      const int dir = (back + k) & 7;
      if (inside(current.x + kDx[dir], current.y + kDy[dir])) {
        move = dir;
        break;
      }
    }
    if (move < 0) return;  // isolated pixel
    if (current == start) {
      // Jacob's criterion: back at the start and about to repeat the first move. The start
      // was pushed again on re-entry; drop that copy. A return to the start that leaves in
      // another direction is a genuine second visit (the start sits on a thin part).
      if (first_move < 0) {
        first_move = move;
      } else if (move == first_move) {
        contour->pop_back();
        return;
      }
    }
    current = cv::Point(current.x + kDx[move], current.y + kDy[move]);
    contour->push_back(current);
    // The neighbour examined just before `move` was background; seen from the new pixel it
    // lies at move - 2 (straight moves) or move - 3 (diagonal moves).
    back = (move & 1) ? (move + 5) & 7 : (move + 6) & 7;
  }
}

}  // namespace geomocap::features
