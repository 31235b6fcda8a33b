// stereo_check: checks a wall image drawn in one slave with two eye passes against the two
// images of the same wall drawn by one slave per eye ("separate" stereo), pixel for pixel:
//   side-by-side  COMBINED is 2W x H: its left half is LEFT, its right half RIGHT
//   top-bottom    COMBINED is W x 2H: its top half is LEFT, its bottom half RIGHT
//   anaglyph      COMBINED is W x H: its red channel is LEFT's, green and blue RIGHT's
// Alpha is not compared. Prints the largest channel difference and how many pixels differ;
// exit 0 when every pixel is within --tolerance (default 0) or at most --max-differing pixels
// (default 0) are not, 1 otherwise, 2 on bad arguments or unreadable images. (An eye drawn
// into the upper half goes through a viewport offset by half the wall: llvmpipe's float
// viewport transform can then flip the coverage of a pixel exactly on a triangle's edge.)
// Usage: stereo_check MODE COMBINED.png LEFT.png RIGHT.png [--tolerance N] [--max-differing N]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/image_io.h"

namespace {

int channel(const glcave::Image& img, int x, int y, int c) {
  return img.rgba[(static_cast<size_t>(y) * img.width + x) * 4 + c];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: stereo_check side-by-side|top-bottom|anaglyph COMBINED.png LEFT.png "
                 "RIGHT.png [--tolerance N]\n");
    return 2;
  }
  std::string mode = argv[1];
  int tol = 0;
  long max_differing = 0;
  for (int i = 5; i + 1 < argc; i += 2) {
    std::string o = argv[i];
    if (o == "--tolerance") {
      tol = std::atoi(argv[i + 1]);
    } else if (o == "--max-differing") {
      max_differing = std::atol(argv[i + 1]);
    } else {
      std::fprintf(stderr, "stereo_check: unknown option %s\n", o.c_str());
      return 2;
    }
  }
  glcave::Image all, left, right;
  std::string err;
  for (auto [path, img] : {std::pair{argv[2], &all}, {argv[3], &left}, {argv[4], &right}}) {
    if (!glcave::readPng(path, img, &err)) {
      std::fprintf(stderr, "stereo_check: %s\n", err.c_str());
      return 2;
    }
  }
  int w = left.width, h = left.height;
  if (right.width != w || right.height != h) {
    std::fprintf(stderr, "stereo_check: %s is %dx%d but %s is %dx%d\n", argv[3], w, h, argv[4],
                 right.width, right.height);
    return 2;
  }
  int want_w = mode == "side-by-side" ? 2 * w : w, want_h = mode == "top-bottom" ? 2 * h : h;
  if (mode != "side-by-side" && mode != "top-bottom" && mode != "anaglyph") {
    std::fprintf(stderr, "stereo_check: unknown mode '%s'\n", mode.c_str());
    return 2;
  }
  if (all.width != want_w || all.height != want_h) {
    std::fprintf(stderr, "stereo_check: %s is %dx%d; %s with %dx%d eyes needs %dx%d\n", argv[2],
                 all.width, all.height, mode.c_str(), w, h, want_w, want_h);
    return 2;
  }
  int max_diff = 0;
  long differing = 0, over = 0;
  for (int y = 0; y < want_h; ++y) {
    for (int x = 0; x < want_w; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c) {
        int expect;
        if (mode == "side-by-side")
          expect = x < w ? channel(left, x, y, c) : channel(right, x - w, y, c);
        else if (mode == "top-bottom")  // images are stored top row first
          expect = y < h ? channel(left, x, y, c) : channel(right, x, y - h, c);
        else
          expect = c == 0 ? channel(left, x, y, c) : channel(right, x, y, c);
        d = std::max(d, std::abs(channel(all, x, y, c) - expect));
      }
      max_diff = std::max(max_diff, d);
      differing += d > 0;
      over += d > tol;
    }
  }
  std::printf("%s: max channel difference %d, %ld of %d pixels differ\n", mode.c_str(), max_diff,
              differing, want_w * want_h);
  return over <= max_differing ? 0 : 1;
}
