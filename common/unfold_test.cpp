#include "common/unfold.h"

#include <gtest/gtest.h>

namespace glcave::cave {
namespace {

Image solid(int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  Image img{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h * 4)};
  for (size_t i = 0; i < img.rgba.size(); i += 4) {
    img.rgba[i] = r, img.rgba[i + 1] = g, img.rgba[i + 2] = b, img.rgba[i + 3] = 255;
  }
  return img;
}

std::array<uint8_t, 3> at(const Image& img, int x, int y) {
  size_t i = (static_cast<size_t>(y) * img.width + x) * 4;
  return {img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]};
}

TEST(Unfold, FourWallCubeLayout) {
  std::map<std::string, Image> walls = {{"front", solid(10, 10, 255, 0, 0)},
                                        {"left", solid(10, 10, 0, 255, 0)},
                                        {"right", solid(10, 10, 0, 0, 255)},
                                        {"floor", solid(10, 10, 255, 255, 0)},
                                        {"tv", solid(4, 4, 1, 1, 1)}};
  std::string ignored;
  Image u = unfoldCave(walls, &ignored);
  EXPECT_EQ(ignored, "tv");
  ASSERT_EQ(u.width, 30);
  ASSERT_EQ(u.height, 20);                                          // no ceiling: two rows
  EXPECT_EQ(at(u, 5, 5), (std::array<uint8_t, 3>{0, 255, 0}));      // left
  EXPECT_EQ(at(u, 15, 5), (std::array<uint8_t, 3>{255, 0, 0}));     // front
  EXPECT_EQ(at(u, 25, 5), (std::array<uint8_t, 3>{0, 0, 255}));     // right
  EXPECT_EQ(at(u, 15, 15), (std::array<uint8_t, 3>{255, 255, 0}));  // floor under the front
  EXPECT_EQ(at(u, 5, 15), (std::array<uint8_t, 3>{40, 40, 40}));    // nothing there
}

TEST(Unfold, CeilingAddsARowAndSmallerImagesAreCentred) {
  std::map<std::string, Image> walls = {{"front", solid(8, 8, 255, 0, 0)},
                                        {"ceiling", solid(4, 4, 9, 9, 9)}};
  Image u = unfoldCave(walls);
  ASSERT_EQ(u.width, 24);
  ASSERT_EQ(u.height, 24);
  EXPECT_EQ(at(u, 12, 4), (std::array<uint8_t, 3>{9, 9, 9}));    // ceiling, centred in its cell
  EXPECT_EQ(at(u, 8, 0), (std::array<uint8_t, 3>{40, 40, 40}));  // around the smaller image
  EXPECT_EQ(at(u, 12, 12), (std::array<uint8_t, 3>{255, 0, 0}));
  EXPECT_TRUE(unfoldCave({}).rgba.empty());
}

}  // namespace
}  // namespace glcave::cave
