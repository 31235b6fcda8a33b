// The procedural walk (procedural_walk.h) on the package's real human, BCN_Epileptic.X, played by
// Cal3D's CalMixer: the leg joints move over time as the angles say (the thigh and shin vectors
// of the rest pose turned about the lateral axis), the legs half a cycle apart, the rest still.
#include "avatar/procedural_walk.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <glm/gtc/quaternion.hpp>

#include "avatar/assimp_character.h"

namespace fs = std::filesystem;

namespace glcave::avatar {
namespace {

std::string humanPath() {
  const char* e = std::getenv("GLCAVE_ASSIMP_MODELS");
  return std::string(e && *e ? e : GLCAVE_ASSIMP_MODELS) + "/X/BCN_Epileptic.X";
}

WalkSpec bcnWalk() {
  WalkSpec s;
  s.hip_left = "B_Hip_Left";
  s.knee_left = "B_Knee_Left";
  s.hip_right = "B_Hip_Right";
  s.knee_right = "B_Knee_Right";
  return s;
}

std::unique_ptr<Cal3dCharacter> groundedHuman() {
  AssimpOptions o;
  o.ground = true;
  std::string err;
  auto c = loadAssimp(humanPath(), o, &err);
  EXPECT_TRUE(c) << err;
  return c;
}

TEST(AvatarWalk, BcnWalksAsTheAnglesSay) {
  if (!fs::exists(humanPath()))
    GTEST_SKIP() << "missing " << humanPath() << " (Debian package assimp-testmodels)";
  auto c = groundedHuman();
  ASSERT_TRUE(c);
  const WalkSpec spec = bcnWalk();
  std::string err;
  ASSERT_TRUE(addProceduralWalk(c.get(), spec, &err)) << err;
  const char* joints[2][3] = {{"B_Hip_Left", "B_Knee_Left", "B_Ankle_Left"},
                              {"B_Hip_Right", "B_Knee_Right", "B_Ankle_Right"}};
  int id[2][3];
  glm::vec3 rest[2][3];
  for (int l = 0; l < 2; ++l)
    for (int j = 0; j < 3; ++j) {
      id[l][j] = c->boneId(joints[l][j]);
      ASSERT_GE(id[l][j], 0) << joints[l][j];
      rest[l][j] = c->boneTranslationAbsolute(id[l][j]);
    }
  const int head = c->boneId("B_Neck");
  ASSERT_GE(head, 0);
  const glm::vec3 headRest = c->boneTranslationAbsolute(head);
  // The rest legs hang down (ground: y up, facing +z).
  for (int l = 0; l < 2; ++l) ASSERT_LT(rest[l][2].y, rest[l][1].y);
  ASSERT_TRUE(c->blendCycle("walk", 1.0f, 0.0f, &err)) << err;
  c->update(0.0f);  // CalMixer's first update after the first blend poses time 0
  const glm::vec3 lateral(1, 0, 0);
  // Half a key apart: at the keys (even f) the pose is the angles' exactly; between them Cal3D
  // slerps between two keys, a little off the curve.
  const float dt = spec.period / float(2 * spec.keys);
  double worstKey = 0.0, worstMid = 0.0;
  float minZ[2] = {1e9f, 1e9f}, maxZ[2] = {-1e9f, -1e9f}, quarterGap = 0.0f;
  for (int f = 0; f <= 4 * spec.keys; ++f) {  // two cycles
    double& worst = f % 2 == 0 ? worstKey : worstMid;
    const float t = dt * float(f);
    if (f > 0) c->update(dt);
    const LegAngles a = walkAngles(spec, t);
    const float hip[2] = {a.hip_left, a.hip_right}, knee[2] = {a.knee_left, a.knee_right};
    for (int l = 0; l < 2; ++l) {
      const glm::quat Rh = glm::angleAxis(glm::radians(-hip[l]), lateral);
      const glm::quat Rs = glm::angleAxis(glm::radians(-hip[l] + knee[l]), lateral);
      const glm::vec3 h = c->boneTranslationAbsolute(id[l][0]);
      const glm::vec3 k = c->boneTranslationAbsolute(id[l][1]);
      const glm::vec3 an = c->boneTranslationAbsolute(id[l][2]);
      const glm::vec3 kExp = h + Rh * (rest[l][1] - rest[l][0]);
      const glm::vec3 aExp = kExp + Rs * (rest[l][2] - rest[l][1]);
      worst = std::max({worst, double(glm::length(h - rest[l][0])), double(glm::length(k - kExp)),
                        double(glm::length(an - aExp))});
      minZ[l] = std::min(minZ[l], an.z - h.z);
      maxZ[l] = std::max(maxZ[l], an.z - h.z);
    }
    worst = std::max(worst, double(glm::length(c->boneTranslationAbsolute(head) - headRest)));
    if (f == spec.keys /
                 2)  // a quarter cycle: the left thigh at its most forward, the right at its back
      quarterGap = c->boneTranslationAbsolute(id[0][2]).z - c->boneTranslationAbsolute(id[1][2]).z;
  }
  std::printf(
      "walk: joints off the angles' prediction by at most %.2g m at the keys, %.2g m between "
      "them, over two cycles; ankle ahead of "
      "the hip from %.3f to %.3f m (left), %.3f to %.3f m (right); at a quarter cycle the left "
      "ankle %.3f m ahead of the right\n",
      worstKey, worstMid, minZ[0], maxZ[0], minZ[1], maxZ[1], quarterGap);
  EXPECT_LT(worstKey, 2e-4);
  EXPECT_LT(worstMid, 3e-3);
  for (int l = 0; l < 2; ++l) {
    EXPECT_GT(maxZ[l], 0.2f);
    EXPECT_LT(minZ[l], -0.2f);
  }
  EXPECT_GT(quarterGap, 0.4f);
}

TEST(AvatarWalk, BadSpecsGiveOneLine) {
  if (!fs::exists(humanPath()))
    GTEST_SKIP() << "missing " << humanPath() << " (Debian package assimp-testmodels)";
  auto c = groundedHuman();
  ASSERT_TRUE(c);
  struct Case {
    WalkSpec spec;
    std::string says;
  };
  std::vector<Case> cases;
  WalkSpec s = bcnWalk();
  s.knee_left = "B_Shin_Left";
  cases.push_back({s, "walk: no bone 'B_Shin_Left' in the skeleton"});
  s = bcnWalk();
  std::swap(s.hip_right, s.knee_right);
  cases.push_back({s, "walk: bone 'B_Hip_Right' is not below 'B_Knee_Right' in the skeleton"});
  s = bcnWalk();
  s.period = 0;
  cases.push_back({s, "walk: period 0.000000 s is not in (0.05, 60)"});
  s = bcnWalk();
  s.keys = 2;
  cases.push_back({s, "walk: keys 2 is not in 4..1000"});
  s = bcnWalk();
  s.forward = {0, 2, 0};
  cases.push_back({s, "walk: forward is parallel to up"});
  s = bcnWalk();
  s.name = "Epileptisch";
  cases.push_back({s, "an animation 'Epileptisch' is there already"});
  for (const Case& k : cases) {
    std::string err;
    EXPECT_FALSE(addProceduralWalk(c.get(), k.spec, &err));
    EXPECT_EQ(err, k.says);
  }
  // None of them added anything; a good one still does.
  EXPECT_EQ(c->animationNames().size(), 1u);
  std::string err;
  EXPECT_TRUE(addProceduralWalk(c.get(), bcnWalk(), &err)) << err;
  EXPECT_EQ(c->animationNames().size(), 2u);
}

}  // namespace
}  // namespace glcave::avatar
