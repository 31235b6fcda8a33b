// Image comparison for frame dumps (master against slave, slave against a reference):
// per-image largest channel difference, PSNR and the number of differing pixels.
#pragma once

#include <cstdint>
#include <string>

#include "common/image_io.h"

namespace glcave {

struct ImageDiff {
  int max_diff = 0;              // largest |a - b| over every compared channel, 0..255
  double psnr = 0;               // dB over the compared channels; +inf when identical
  int64_t differing_pixels = 0;  // pixels with any compared channel different
  int64_t pixels_over = 0;       // pixels with a compared channel differing by more than
                                 // CompareOptions::tolerance
  int64_t pixels = 0;            // width * height
};

struct CompareOptions {
  // Compare only R, G, B: a master whose visual has no alpha reads 255 where a slave's RGBA
  // framebuffer keeps what the program wrote.
  bool ignore_alpha = false;
  // The channel difference a pixel may have and not count in ImageDiff::pixels_over.
  int tolerance = 0;
};

// Compares two RGBA8 images of the same size. PSNR = 10 log10(255^2 / MSE) with the MSE over
// every compared channel of every pixel. Returns false with a one-line *error on a size
// mismatch (or a malformed image).
bool compareImages(const Image& a, const Image& b, const CompareOptions& options, ImageDiff* diff,
                   std::string* error);

}  // namespace glcave
