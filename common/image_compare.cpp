#include "common/image_compare.h"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace glcave {

namespace {

std::string sizeText(const Image& i) {
  return std::to_string(i.width) + "x" + std::to_string(i.height);
}

bool wellFormed(const Image& i) {
  return i.width >= 0 && i.height >= 0 && i.rgba.size() == size_t(i.width) * size_t(i.height) * 4;
}

}  // namespace

bool compareImages(const Image& a, const Image& b, const CompareOptions& options, ImageDiff* diff,
                   std::string* error) {
  if (!wellFormed(a) || !wellFormed(b)) {
    *error = "malformed image: pixel data does not match its size";
    return false;
  }
  if (a.width != b.width || a.height != b.height) {
    *error = "size mismatch: " + sizeText(a) + " against " + sizeText(b);
    return false;
  }
  const int channels = options.ignore_alpha ? 3 : 4;
  ImageDiff d;
  d.pixels = int64_t(a.width) * a.height;
  uint64_t squared = 0;
  for (size_t p = 0; p < a.rgba.size(); p += 4) {
    int pixel_max = 0;
    for (int c = 0; c < channels; ++c) {
      int e = std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c]));
      if (e > pixel_max) pixel_max = e;
      squared += uint64_t(e * e);
    }
    if (pixel_max > d.max_diff) d.max_diff = pixel_max;
    d.differing_pixels += pixel_max != 0;
    d.pixels_over += pixel_max > options.tolerance;
  }
  if (squared == 0) {
    d.psnr = std::numeric_limits<double>::infinity();
  } else {
    double mse = double(squared) / (double(d.pixels) * channels);
    d.psnr = 10.0 * std::log10(255.0 * 255.0 / mse);
  }
  *diff = d;
  return true;
}

}  // namespace glcave
