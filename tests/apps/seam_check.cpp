// seam_check: measures, in the wall images of a CAVE run of cave_lines, where its lines meet
// the seams: the horizontal line's row at the left wall's right edge against the front
// wall's left edge, and the vertical line's column at the front wall's bottom edge against
// the floor's top edge. Both walls of a seam share that edge physically, so the line must
// meet it at the same place on both (within --tolerance pixels, default 2).
// Usage: seam_check LEFT.png FRONT.png FLOOR.png [--tolerance PX]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/image_io.h"

namespace {

bool bright(const glcave::Image& img, int x, int y) {
  const uint8_t* p = &img.rgba[(static_cast<size_t>(y) * img.width + x) * 4];
  return p[0] > 128 && p[1] > 128 && p[2] > 128;
}

// Mean position of the bright pixels along a column (rows) or a row (columns); -1 if none.
double along(const glcave::Image& img, int fixed, bool column) {
  double sum = 0;
  int n = 0, len = column ? img.height : img.width;
  for (int i = 0; i < len; ++i)
    if (column ? bright(img, fixed, i) : bright(img, i, fixed)) sum += i, ++n;
  return n ? sum / n : -1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: seam_check LEFT.png FRONT.png FLOOR.png [--tolerance PX]\n");
    return 2;
  }
  double tol = argc >= 6 && std::string(argv[4]) == "--tolerance" ? std::atof(argv[5]) : 2.0;
  glcave::Image left, front, floor;
  std::string err;
  for (auto [path, img] : {std::pair{argv[1], &left}, {argv[2], &front}, {argv[3], &floor}})
    if (!glcave::readPng(path, img, &err))
      return std::fprintf(stderr, "seam_check: %s\n", err.c_str()), 2;
  // Rows are top first in the images; both walls are 3 m tall at the same resolution.
  double row_left = along(left, left.width - 1, true);
  double row_front = along(front, 0, true);
  double col_front = along(front, front.height - 1, false);
  double col_floor = along(floor, 0, false);
  std::printf("front/left seam: row %.1f on the left wall, %.1f on the front wall\n", row_left,
              row_front);
  std::printf("front/floor seam: column %.1f on the front wall, %.1f on the floor\n", col_front,
              col_floor);
  bool ok = true;
  if (row_left < 0 || row_front < 0 || col_front < 0 || col_floor < 0) {
    std::printf("FAIL: a line does not reach a seam\n");
    ok = false;
  } else {
    if (std::abs(row_left - row_front) > tol) ok = false;
    if (std::abs(col_front - col_floor) > tol) ok = false;
    std::printf("%s: within %.1f px\n", ok ? "ok" : "FAIL", tol);
  }
  return ok ? 0 : 1;
}
