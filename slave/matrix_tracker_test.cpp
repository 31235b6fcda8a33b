#include "slave/matrix_tracker.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "common/kooima.h"

namespace glcave::slave {
namespace {

void expectNear(const glm::dmat4& a, const glm::dmat4& b, double eps = 1e-12) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], eps) << "[" << c << "][" << r << "]";
}

TEST(MatrixTracker, ClassifiesTheProjectionsProgramsBuild) {
  EXPECT_EQ(classifyProjection(glm::frustum(-1.0, 1.0, -1.0, 1.0, 1.0, 10.0)),
            ProjectionKind::kPerspective);
  EXPECT_EQ(classifyProjection(glm::perspective(0.8, 1.5, 0.1, 100.0)),
            ProjectionKind::kPerspective);
  EXPECT_EQ(classifyProjection(glm::ortho(0.0, 640.0, 0.0, 480.0, -1.0, 1.0)),
            ProjectionKind::kOrthographic);
  EXPECT_EQ(classifyProjection(glm::dmat4(1.0)), ProjectionKind::kOrthographic);
  glm::dmat4 odd(1.0);
  odd[0][3] = 0.5;
  EXPECT_EQ(classifyProjection(odd), ProjectionKind::kOther);
}

TEST(MatrixTracker, FollowsGlxgearsStyleCalls) {
  // glxgears' reshape: projection = frustum; then modelview translate/rotate per gear.
  MatrixTracker t;
  t.matrixMode(MatrixMode::kProjection);
  t.loadIdentity();
  t.frustum(-1, 1, -0.75, 0.75, 5, 60);
  t.matrixMode(MatrixMode::kModelView);
  t.loadIdentity();
  t.translate(0, 0, -40);
  t.push();
  t.rotate(20, 1, 0, 0);
  t.push();
  t.translate(-3, -2, 0);
  glm::dmat4 want = glm::translate(
      glm::rotate(glm::translate(glm::dmat4(1.0), {0, 0, -40}), glm::radians(20.0), {1, 0, 0}),
      {-3, -2, 0});
  expectNear(t.current(), want);
  t.pop();
  t.pop();
  expectNear(t.current(), glm::translate(glm::dmat4(1.0), {0, 0, -40}));
  EXPECT_EQ(t.projectionKind(), ProjectionKind::kPerspective);
  expectNear(t.current(MatrixMode::kProjection), glm::frustum(-1.0, 1.0, -0.75, 0.75, 5.0, 60.0));
  EXPECT_EQ(t.stackErrors(), 0u);
}

TEST(MatrixTracker, StackLimitsAndBadCallsAreCountedNotApplied) {
  MatrixTracker t;
  t.pop();  // underflow
  EXPECT_EQ(t.stackErrors(), 1u);
  for (int i = 0; i < 40; ++i) t.push();  // modelview holds 32
  EXPECT_EQ(t.stackErrors(), 1u + 9u);
  t.translate(1, 2, 3);
  t.frustum(1, 1, 0, 1, 1, 2);  // l == r: GL_INVALID_VALUE
  expectNear(t.current(), glm::translate(glm::dmat4(1.0), {1, 2, 3}));
  t.rotate(30, 0, 0, 0);  // zero axis: unchanged
  expectNear(t.current(), glm::translate(glm::dmat4(1.0), {1, 2, 3}));
}

TEST(MatrixTracker, PerspectiveIsReplacedOrthographicHudIsKept) {
  cave::Screen front{{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
  auto basis = cave::screenBasis(front);
  ASSERT_TRUE(basis);
  auto eye = cave::projectionFor(front, *basis, {0.2, 1.7, 0.1}, 0.05, 100);
  glm::dmat4 wall = eye.clipFromTracker * trackerFromAppEye({0, 1.7, 0}, 1.0);

  MatrixTracker t;
  t.matrixMode(MatrixMode::kProjection);
  t.loadMatrix(glm::perspective(glm::radians(45.0), 1.33, 0.1, 100.0));
  expectNear(t.projectionForWall(wall), wall);
  t.push();
  t.loadIdentity();
  t.ortho(0, 640, 0, 480, -1, 1);  // a HUD pass
  expectNear(t.projectionForWall(wall), glm::ortho(0.0, 640.0, 0.0, 480.0, -1.0, 1.0));
  t.pop();
  expectNear(t.projectionForWall(wall), wall);
}

TEST(MatrixTracker, ProgramUnitsAndOriginMapIntoTrackerSpace) {
  // A program in centimetres whose camera sits 1.7 m above the CAVE floor: a point 100 units
  // in front of its camera is 1 m in front of the CAVE origin at eye height.
  glm::dmat4 m = trackerFromAppEye({0, 1.7, 0}, 100.0);
  glm::dvec4 p = m * glm::dvec4(0, 0, -100, 1);
  EXPECT_NEAR(p.x, 0, 1e-12);
  EXPECT_NEAR(p.y, 1.7, 1e-12);
  EXPECT_NEAR(p.z, -1, 1e-12);
}

}  // namespace
}  // namespace glcave::slave
