#include "common/stereo.h"

#include <gtest/gtest.h>

namespace glcave::cave {
namespace {

TEST(Stereo, EyesSitOnTheHeadsRightAxis) {
  tracking::Pose head{{0, 1.7, 0}, glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 1, 0))};
  // Turned 90 degrees to the left (now looking down -x): +90 about y takes +x to -z.
  glm::dvec3 l = eyePosition(head, Eye::kLeft, 0.065), r = eyePosition(head, Eye::kRight, 0.065);
  EXPECT_NEAR(glm::length(r - l), 0.065, 1e-12);
  EXPECT_NEAR(r.z, -0.0325, 1e-12);
  EXPECT_NEAR(l.z, 0.0325, 1e-12);
  EXPECT_NEAR((l + r).y / 2, 1.7, 1e-12);
  EXPECT_EQ(eyePosition(head, Eye::kCentre, 0.065), head.position);
}

TEST(Stereo, EyeAreasByMode) {
  EXPECT_EQ(eyesFor(Stereo::kMono).size(), 1u);
  EXPECT_EQ(eyesFor(Stereo::kSeparate).size(), 2u);
  EXPECT_EQ(eyeArea(Stereo::kSideBySide, Eye::kLeft, 1921, 1080), (Rect{0, 0, 960, 1080}));
  EXPECT_EQ(eyeArea(Stereo::kSideBySide, Eye::kRight, 1921, 1080), (Rect{960, 0, 961, 1080}));
  EXPECT_EQ(eyeArea(Stereo::kTopBottom, Eye::kLeft, 800, 601), (Rect{0, 301, 800, 300}));
  EXPECT_EQ(eyeArea(Stereo::kTopBottom, Eye::kRight, 800, 601), (Rect{0, 0, 800, 301}));
  EXPECT_EQ(eyeArea(Stereo::kQuadBuffer, Eye::kRight, 800, 600), (Rect{0, 0, 800, 600}));
}

TEST(Stereo, ViewportsMapProportionallyAndStayAbutting) {
  Rect wall{0, 0, 1024, 1024};
  EXPECT_EQ(mapViewport({0, 0, 300, 300}, 300, 300, wall), wall);
  // Two program viewports side by side (a split-screen program) stay edge to edge.
  Rect a = mapViewport({0, 0, 150, 300}, 300, 300, wall);
  Rect b = mapViewport({150, 0, 150, 300}, 300, 300, wall);
  EXPECT_EQ(a.x + a.width, b.x);
  EXPECT_EQ(a.width + b.width, 1024);
  // Into the right half of a side-by-side wall.
  Rect half = eyeArea(Stereo::kSideBySide, Eye::kRight, 2048, 1024);
  EXPECT_EQ(mapViewport({0, 0, 640, 480}, 640, 480, half), half);
  EXPECT_EQ(mapViewport({320, 240, 320, 240}, 640, 480, half), (Rect{1536, 512, 512, 512}));
}

TEST(Stereo, AnaglyphMasks) {
  EXPECT_EQ(anaglyphMask(Eye::kLeft), (std::array<bool, 4>{true, false, false, true}));
  EXPECT_EQ(anaglyphMask(Eye::kRight), (std::array<bool, 4>{false, true, true, true}));
}

}  // namespace
}  // namespace glcave::cave
