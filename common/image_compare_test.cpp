#include "common/image_compare.h"

#include <gtest/gtest.h>

#include <cmath>

namespace glcave {
namespace {

Image solid(int w, int h, uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
  Image i;
  i.width = w;
  i.height = h;
  for (int k = 0; k < w * h; ++k) i.rgba.insert(i.rgba.end(), {r, g, b, a});
  return i;
}

TEST(ImageCompare, IdenticalImagesHaveInfinitePsnr) {
  Image a = solid(8, 4, 10, 20, 30, 255);
  ImageDiff d;
  std::string error;
  ASSERT_TRUE(compareImages(a, a, {}, &d, &error)) << error;
  EXPECT_EQ(d.max_diff, 0);
  EXPECT_EQ(d.differing_pixels, 0);
  EXPECT_EQ(d.pixels, 32);
  EXPECT_TRUE(std::isinf(d.psnr) && d.psnr > 0);
}

TEST(ImageCompare, OnePixelDifferent) {
  Image a = solid(10, 10, 100, 100, 100, 255);
  Image b = a;
  b.rgba[(3 * 10 + 4) * 4 + 1] = 110;  // pixel (4, 3), green +10
  ImageDiff d;
  std::string error;
  ASSERT_TRUE(compareImages(a, b, {}, &d, &error)) << error;
  EXPECT_EQ(d.max_diff, 10);
  EXPECT_EQ(d.differing_pixels, 1);
  // MSE = 100 / (100 pixels * 4 channels) = 0.25
  EXPECT_NEAR(d.psnr, 10 * std::log10(255.0 * 255.0 / 0.25), 1e-9);
}

TEST(ImageCompare, IgnoreAlpha) {
  Image a = solid(2, 2, 1, 2, 3, 255);
  Image b = solid(2, 2, 1, 2, 3, 0);
  ImageDiff d;
  std::string error;
  ASSERT_TRUE(compareImages(a, b, {}, &d, &error));
  EXPECT_EQ(d.max_diff, 255);
  EXPECT_EQ(d.differing_pixels, 4);
  ASSERT_TRUE(compareImages(a, b, {.ignore_alpha = true}, &d, &error));
  EXPECT_EQ(d.max_diff, 0);
  EXPECT_TRUE(std::isinf(d.psnr));
}

TEST(ImageCompare, PixelsOverCountOnlyDifferencesPastTheTolerance) {
  Image a = solid(4, 4, 100, 100, 100, 255);
  Image b = a;
  b.rgba[0] = 101;        // pixel 0: off by 1
  b.rgba[4 * 5 + 2] = 0;  // pixel 5: off by 100 (an edge pixel covered in one, not the other)
  ImageDiff d;
  std::string error;
  ASSERT_TRUE(compareImages(a, b, {}, &d, &error)) << error;
  EXPECT_EQ(d.differing_pixels, 2);
  EXPECT_EQ(d.pixels_over, 2);
  ASSERT_TRUE(compareImages(a, b, {.tolerance = 1}, &d, &error)) << error;
  EXPECT_EQ(d.differing_pixels, 2);
  EXPECT_EQ(d.pixels_over, 1);
  EXPECT_EQ(d.max_diff, 100);
  ASSERT_TRUE(compareImages(a, b, {.tolerance = 100}, &d, &error)) << error;
  EXPECT_EQ(d.pixels_over, 0);
}

TEST(ImageCompare, SizeMismatchIsAnError) {
  ImageDiff d;
  std::string error;
  EXPECT_FALSE(compareImages(solid(4, 4, 0, 0, 0, 0), solid(4, 5, 0, 0, 0, 0), {}, &d, &error));
  EXPECT_EQ(error, "size mismatch: 4x4 against 4x5");
}

}  // namespace
}  // namespace glcave
