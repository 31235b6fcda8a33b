#include "common/kooima.h"

#include <gtest/gtest.h>

#include <cmath>

namespace glcave::cave {
namespace {

bool allFinite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

ScreenBasis basisOf(const Screen& s) {
  std::string err;
  auto b = screenBasis(s, &err);
  EXPECT_TRUE(b) << err;
  return b.value_or(ScreenBasis{});
}

TEST(Kooima, PublishedExample) {
  // Kooima's example: a 3 x 1.5 screen 18 units away, eye at (-1.25, 0, 0), near 1.
  Screen s{{-1.5, -0.75, -18}, {1.5, -0.75, -18}, {-1.5, 0.75, -18}};
  auto p = projectionFor(s, basisOf(s), {-1.25, 0, 0}, 1, 100);
  ASSERT_EQ(p.status, EyeStatus::kOk);
  EXPECT_NEAR(p.distance, 18, 1e-12);
  EXPECT_NEAR(p.frustum.left, -0.013889, 1e-6);
  EXPECT_NEAR(p.frustum.right, 0.152778, 1e-6);
  EXPECT_NEAR(p.frustum.bottom, -0.041667, 1e-6);
  EXPECT_NEAR(p.frustum.top, 0.041667, 1e-6);
}

// The ReaCTor-style 3 m cube: the viewer stands on the floor (y = 0) at its centre.
Screen front() {
  return {{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
}
Screen left() {
  return {{-1.5, 0, 1.5}, {-1.5, 0, -1.5}, {-1.5, 3, 1.5}};
}
Screen floorScreen() {
  return {{-1.5, 0, 1.5}, {1.5, 0, 1.5}, {-1.5, 0, -1.5}};
}

glm::dvec3 ndcOf(const EyeProjection& p, const Point3d& x) {
  glm::dvec4 c = p.clipFromTracker * glm::dvec4(x, 1.0);
  return glm::dvec3(c) / c.w;
}

TEST(Kooima, SeamPointsLandOnTheSamePhysicalPlaceFromBothWalls) {
  const Point3d heads[] = {{0, 1.7, 0}, {0.7, 1.2, -0.4}, {-1.1, 2.1, 1.0}};
  for (const Point3d& eye : heads) {
    auto pf = projectionFor(front(), basisOf(front()), eye, 0.05, 100);
    auto pl = projectionFor(left(), basisOf(left()), eye, 0.05, 100);
    auto pg = projectionFor(floorScreen(), basisOf(floorScreen()), eye, 0.05, 100);
    for (double y = 0.1; y < 3; y += 0.4) {
      Point3d edge{-1.5, y, -1.5};  // the front/left edge
      glm::dvec3 a = ndcOf(pf, edge), b = ndcOf(pl, edge);
      EXPECT_NEAR(a.x, -1, 1e-9);   // left edge of the front wall
      EXPECT_NEAR(b.x, 1, 1e-9);    // right edge of the left wall
      EXPECT_NEAR(a.y, b.y, 1e-9);  // same height on both
      EXPECT_LT(glm::length(screenPointFromNdc(front(), a.x, a.y) - edge), 1e-5);
      EXPECT_LT(glm::length(screenPointFromNdc(left(), b.x, b.y) - edge), 1e-5);
    }
    for (double x = -1.4; x < 1.5; x += 0.4) {
      Point3d edge{x, 0, -1.5};  // the front/floor edge
      glm::dvec3 a = ndcOf(pf, edge), g = ndcOf(pg, edge);
      EXPECT_NEAR(a.y, -1, 1e-9);
      EXPECT_NEAR(g.y, 1, 1e-9);
      EXPECT_LT(glm::length(screenPointFromNdc(front(), a.x, a.y) - edge), 1e-5);
      EXPECT_LT(glm::length(screenPointFromNdc(floorScreen(), g.x, g.y) - edge), 1e-5);
    }
  }
}

TEST(Kooima, OffCentreHeadGivesTheExpectedAsymmetricFrustum) {
  // Head 0.5 m right of centre, 1.5 m from the front wall, at wall mid-height.
  auto p = projectionFor(front(), basisOf(front()), {0.5, 1.5, 0}, 1.5, 10);
  ASSERT_EQ(p.status, EyeStatus::kOk);
  // n/d = 1: the extents are the wall's edges relative to the eye.
  EXPECT_NEAR(p.frustum.left, -2.0, 1e-12);
  EXPECT_NEAR(p.frustum.right, 1.0, 1e-12);
  EXPECT_NEAR(p.frustum.bottom, -1.5, 1e-12);
  EXPECT_NEAR(p.frustum.top, 1.5, 1e-12);
}

TEST(Kooima, ExtremesStayFiniteWithTheDocumentedBehaviour) {
  Screen s = front();
  ScreenBasis b = basisOf(s);
  // 1 mm in front of the wall: huge but finite extents.
  auto near_wall = projectionFor(s, b, {0, 1.5, -1.499}, 0.05, 100);
  EXPECT_EQ(near_wall.status, EyeStatus::kOk);
  EXPECT_TRUE(allFinite(near_wall.clipFromTracker));
  EXPECT_NEAR(near_wall.frustum.right, 1.5 * 0.05 / 0.001, 1e-6);
  // In the plane and behind: nothing is drawn, and no NaN anywhere.
  auto in_plane = projectionFor(s, b, {0, 1.5, -1.5}, 0.05, 100);
  EXPECT_EQ(in_plane.status, EyeStatus::kInScreenPlane);
  EXPECT_TRUE(allFinite(in_plane.clipFromTracker));
  auto behind = projectionFor(s, b, {0, 1.5, -2.0}, 0.05, 100);
  EXPECT_EQ(behind.status, EyeStatus::kBehindScreen);
  EXPECT_TRUE(allFinite(behind.clipFromTracker));
  // 1e6 m away: tiny extents, still finite, and the wall's centre still maps to the centre.
  auto far_eye = projectionFor(s, b, {0, 1.5, 1e6}, 0.05, 1e7);
  ASSERT_EQ(far_eye.status, EyeStatus::kOk);
  EXPECT_TRUE(allFinite(far_eye.clipFromTracker));
  glm::dvec3 c = ndcOf(far_eye, {0, 1.5, -1.5});
  EXPECT_NEAR(c.x, 0, 1e-6);
  EXPECT_NEAR(c.y, 0, 1e-6);
  // near and far at 1e-4 and 1e6.
  auto wide = projectionFor(s, b, {0.3, 1.6, 0.2}, 1e-4, 1e6);
  ASSERT_EQ(wide.status, EyeStatus::kOk);
  EXPECT_TRUE(allFinite(wide.clipFromTracker));
  glm::dvec3 corner = ndcOf(wide, s.upper_left);
  EXPECT_NEAR(corner.x, -1, 1e-9);
  EXPECT_NEAR(corner.y, 1, 1e-9);
  EXPECT_TRUE(std::isfinite(corner.z));
}

TEST(Kooima, BadCornersAreRefused) {
  std::string err;
  EXPECT_FALSE(screenBasis({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, &err));
  EXPECT_EQ(err, "corners are collinear");
  EXPECT_FALSE(screenBasis({{0, 0, 0}, {1, 0, 0}, {0.2, 1, 0}}, &err));
  EXPECT_NE(err.find("right angle"), std::string::npos);
  EXPECT_FALSE(screenBasis({{0, 0, 0}, {0, 0, 0}, {0, 1, 0}}, &err));
  EXPECT_NE(err.find("coincide"), std::string::npos);
}

}  // namespace
}  // namespace glcave::cave
