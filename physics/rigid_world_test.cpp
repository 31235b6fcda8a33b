#include "physics/rigid_world.h"

#include <gtest/gtest.h>

#include <cmath>

using glcave::physics::BoxDesc;
using glcave::physics::RigidWorld;

namespace {
int floorBox(RigidWorld* w) {
  std::string e;
  BoxDesc f;
  f.halfExtents = {5, 0.5f, 5};
  f.mass = 0;
  f.position = {0, -0.5f, 0};
  return w->addBox(f, &e);
}
}  // namespace

// Free fall follows y = y0 - g t^2 / 2 (no contact yet), then the box rests on the floor at its
// half height, asleep.
TEST(RigidWorld, BoxFallsWithGravityAndRestsOnTheFloor) {
  RigidWorld w;
  ASSERT_EQ(floorBox(&w), 0);
  std::string e;
  BoxDesc b;
  b.halfExtents = {0.1f, 0.15f, 0.02f};
  b.position = {0, 2, 0};
  const int id = w.addBox(b, &e);
  ASSERT_EQ(id, 1) << e;
  for (int i = 0; i < 15; ++i) w.step(1.0 / 60.0);  // 0.25 s
  EXPECT_NEAR(w.position(id).y, 2.0 - 0.5 * 9.81 * 0.25 * 0.25, 0.01);
  for (int i = 0; i < 300; ++i) w.step(1.0 / 60.0);
  // Resting on one of its faces: the height is one of its half extents (a thin book falls flat).
  const float y = w.position(id).y;
  EXPECT_TRUE(std::abs(y - 0.02f) < 0.01f || std::abs(y - 0.1f) < 0.01f ||
              std::abs(y - 0.15f) < 0.01f)
      << y;
  EXPECT_LT(glm::length(w.linearVelocity(id)), 0.05f);
  EXPECT_NEAR(w.position(0).y, -0.5f, 1e-6f);  // static
}

// A book standing on a shelf edge, pushed outward, leaves the shelf and lands on the floor.
TEST(RigidWorld, PushedBookFallsOffTheShelf) {
  RigidWorld w;
  floorBox(&w);
  std::string e;
  BoxDesc shelf;
  shelf.halfExtents = {0.2f, 0.015f, 1};
  shelf.mass = 0;
  shelf.position = {0, 1.5f, 0};
  ASSERT_GE(w.addBox(shelf, &e), 0);
  BoxDesc book;
  book.halfExtents = {0.12f, 0.15f, 0.025f};
  book.mass = 0.5f;
  book.position = {0.05f, 1.5f + 0.015f + 0.15f, 0};
  const int id = w.addBox(book, &e);
  for (int i = 0; i < 30; ++i) w.step(1.0 / 60.0);
  EXPECT_NEAR(w.position(id).y, 1.665f, 0.01f);  // standing still on the board
  w.setVelocity(id, {1.2f, 0, 0}, {0, 0, -3});
  for (int i = 0; i < 240; ++i) w.step(1.0 / 60.0);
  EXPECT_LT(w.position(id).y, 0.2f);
  EXPECT_GT(w.position(id).x, 0.2f);
}

TEST(RigidWorld, BadBoxesGiveOneLine) {
  RigidWorld w;
  std::string e;
  BoxDesc b;
  b.halfExtents = {0.1f, -1, 0.1f};
  EXPECT_EQ(w.addBox(b, &e), -1);
  EXPECT_NE(e.find("half extents"), std::string::npos);
  b.halfExtents = {0.1f, 0.1f, 0.1f};
  b.mass = -1;
  EXPECT_EQ(w.addBox(b, &e), -1);
  EXPECT_NE(e.find("mass"), std::string::npos);
  b.mass = 1;
  b.rotation = glm::quat(0, 0, 0, 0);
  EXPECT_EQ(w.addBox(b, &e), -1);
  EXPECT_NE(e.find("quaternion"), std::string::npos);
  b.rotation = glm::quat(1, 0, 0, 0);
  b.position.x = NAN;
  EXPECT_EQ(w.addBox(b, &e), -1);
  EXPECT_EQ(w.bodyCount(), 0);
}
