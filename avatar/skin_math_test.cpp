#include "avatar/skin_math.h"

#include <gtest/gtest.h>

using namespace glcave::avatar;

TEST(AvatarSkinMath, DualQuaternionOfARigidMatrixTransformsTheSame) {
  const glm::quat r = glm::normalize(glm::quat(0.3f, -0.5f, 0.7f, 0.2f));
  const glm::vec3 t(1.5f, -2, 0.25f);
  const Mat3x4 m = Mat3x4::fromRotationTranslation(glm::mat3_cast(r), t);
  const DualQuat q = DualQuat::fromRigid(m);
  for (const glm::vec3 p : {glm::vec3(0), glm::vec3(1, 2, 3), glm::vec3(-4, 0.5f, 2)}) {
    EXPECT_LT(glm::length(q.transformPoint(p) - m.transformPoint(p)), 1e-5f);
    EXPECT_LT(glm::length(q.transformPoint(p) - (r * p + t)), 1e-5f);
  }
  EXPECT_LT(glm::length(q.translation() - t), 1e-5f);
}

TEST(AvatarSkinMath, OneInfluenceIsRigidForBothMethods) {
  const Mat3x4 m = Mat3x4::fromRotationTranslation(
      glm::mat3_cast(glm::angleAxis(1.0f, glm::vec3(0, 0, 1))), glm::vec3(0, 1, 0));
  const DualQuat q = DualQuat::fromRigid(m);
  Influences in;
  in.weight = {1, 0, 0, 0};
  const glm::vec3 p(2, 0, 1);
  EXPECT_LT(glm::length(skinLbs(&m, in, p) - m.transformPoint(p)), 1e-6f);
  EXPECT_LT(glm::length(skinDqs(&q, in, p) - m.transformPoint(p)), 1e-5f);
  in.weight = {0, 0, 0, 0};  // no influence: stays
  EXPECT_EQ(skinLbs(&m, in, p), p);
  EXPECT_EQ(skinDqs(&q, in, p), p);
}

TEST(AvatarSkinMath, AntipodalQuaternionsBlendAsTheSameRotation) {
  // Two bones with the same transform, one stored as -q: without the fix the blend is 0.
  DualQuat a = DualQuat::fromRotationTranslation(glm::angleAxis(2.5f, glm::vec3(1, 0, 0)),
                                                 glm::vec3(0.5f, 0, 0));
  DualQuat b = a;
  b.real = -b.real;
  b.dual = -b.dual;
  const DualQuat pal[2] = {a, b};
  Influences in;
  in.bone = {0, 1, 0, 0};
  in.weight = {0.5f, 0.5f, 0, 0};
  const glm::vec3 p(0.2f, 1, -0.3f);
  EXPECT_LT(glm::length(skinDqs(pal, in, p) - a.transformPoint(p)), 1e-5f);
}

TEST(AvatarSkinMath, DqsKeepsTheDistanceToTheAxisWhereLbsShrinks) {
  // Half-way between identity and a 180 degree twist about x.
  const Mat3x4 pal[2] = {
      Mat3x4(), Mat3x4::fromRotationTranslation(
                    glm::mat3_cast(glm::angleAxis(3.14159265f, glm::vec3(1, 0, 0))), glm::vec3(0))};
  const DualQuat dq[2] = {DualQuat::fromRigid(pal[0]), DualQuat::fromRigid(pal[1])};
  Influences in;
  in.bone = {0, 1, 0, 0};
  in.weight = {0.5f, 0.5f, 0, 0};
  const glm::vec3 p(0, 1, 0);
  EXPECT_LT(glm::length(glm::vec2(skinLbs(pal, in, p).y, skinLbs(pal, in, p).z)), 1e-5f);
  EXPECT_NEAR(glm::length(glm::vec2(skinDqs(dq, in, p).y, skinDqs(dq, in, p).z)), 1, 1e-5f);
}

TEST(AvatarSkinMath, PolygonArea) {
  const glm::vec3 sq[4] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
  EXPECT_NEAR(polygonArea(sq, 4, glm::vec3(1, 0, 0)), 1, 1e-6f);
}
