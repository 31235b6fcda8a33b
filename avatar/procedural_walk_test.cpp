// The procedural walk (procedural_walk.h) on the package's real human, BCN_Epileptic.X, played by
// Cal3D's CalMixer: the leg joints move over time as the angles say (the thigh and shin vectors
// of the rest pose turned about the lateral axis), the legs half a cycle apart, the rest still.
#include "avatar/procedural_walk.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <glm/gtc/quaternion.hpp>

#include "avatar/assimp_character.h"
#include "avatar/skin_mesh.h"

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

// BCN's upper arms at rest hang down (80 degrees below the horizontal, BcnWalksWithTheBody's
// first line), so the walk swings them as they are.
constexpr float kBcnArmDown = 0.0f;
// How far below the floor a skinned vertex may go (metres).
constexpr float kGroundTolerance = 0.002f;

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

// The whole body (the optional bones of WalkSpec on BCN, as library.js names them).
WalkSpec bcnBodyWalk() {
  WalkSpec s = bcnWalk();
  s.ankle_left = "B_Ankle_Left";
  s.ankle_right = "B_Ankle_Right";
  s.toe_left = "B_Toe_Left";
  s.toe_right = "B_Toe_Right";
  s.pelvis = "B_Root_Pelvis_L";
  s.spine = "B_Spine1";
  s.shoulder_left = "B_UpperArm_Left";
  s.elbow_left = "B_ForeArm_Left";
  s.shoulder_right = "B_UpperArm_Right";
  s.elbow_right = "B_ForeArm_Right";
  s.arm_down_degrees = kBcnArmDown;
  return s;
}

// The yaw of the line from bone a to bone b (y up), degrees, and its pitch.
float yawDeg(const glm::vec3& d) {
  return glm::degrees(std::atan2(-d.z, d.x));
}
float pitchDeg(const glm::vec3& d) {
  return glm::degrees(std::atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z)));
}

TEST(AvatarWalk, BcnWalksWithTheBody) {
  if (!fs::exists(humanPath()))
    GTEST_SKIP() << "missing " << humanPath() << " (Debian package assimp-testmodels)";
  auto c = groundedHuman();
  ASSERT_TRUE(c);
  const WalkSpec spec = bcnBodyWalk();
  std::string err;
  auto bone = [&](const char* n) {
    const int id = c->boneId(n);
    EXPECT_GE(id, 0) << n;
    return id;
  };
  const int pelvis = bone("B_Root_Pelvis_L"), hip[2] = {bone("B_Hip_Left"), bone("B_Hip_Right")},
            ankle[2] = {bone("B_Ankle_Left"), bone("B_Ankle_Right")},
            toe[2] = {bone("B_Toe_Left"), bone("B_Toe_Right")},
            shoulder[2] = {bone("B_UpperArm_Left"), bone("B_UpperArm_Right")},
            elbow[2] = {bone("B_ForeArm_Left"), bone("B_ForeArm_Right")},
            hand[2] = {bone("B_Hand_Left"), bone("B_Hand_Right")};
  auto at = [&](int id) { return c->boneTranslationAbsolute(id); };
  const glm::vec3 pelvisRest = at(pelvis);
  float footPitchRest[2], restArmDown[2];
  for (int l = 0; l < 2; ++l) {
    footPitchRest[l] = pitchDeg(at(toe[l]) - at(ankle[l]));
    restArmDown[l] = pitchDeg(at(elbow[l]) - at(shoulder[l]));
  }
  std::printf("walk: rest upper arms pitched %.1f and %.1f degrees (below the horizontal < 0)\n",
              restArmDown[0], restArmDown[1]);
  // The rest pose's lowest vertex (grounded: y = 0).
  std::vector<Mat3x4> pal;
  std::vector<glm::vec3> pos, nrm;
  auto lowest = [&]() {
    c->palette(&pal);
    skinOnCpu(c->skinMesh(), pal, Skinning::Lbs, &pos, &nrm);
    float m = 1e9f;
    for (const glm::vec3& p : pos) m = std::min(m, p.y);
    return m;
  };
  c->update(0.0f);
  const float restLowest = lowest();
  ASSERT_TRUE(addProceduralWalk(c.get(), spec, &err)) << err;
  ASSERT_TRUE(c->blendCycle("walk", 1.0f, 0.0f, &err)) << err;
  c->update(0.0f);
  const int n = 2 * spec.keys;  // frames a cycle: half a key apart
  const float dt = spec.period / float(n);
  std::vector<glm::vec3> pel;
  std::vector<float> legZ[2], armZ[2];
  double worstBob = 0.0, worstSide = 0.0, worstRoll = 0.0, heelLowest = 1e9, allLowest = 1e9;
  float chestVsHips = 0.0f;
  for (int f = 0; f <= 2 * n; ++f) {  // two cycles
    const float t = dt * float(f);
    if (f > 0) c->update(dt);
    const LegAngles a = walkAngles(spec, t);
    const glm::vec3 pv = at(pelvis);
    pel.push_back(pv);
    if (f % 2 == 0) {  // at the keys the offsets are the angles' (between: Cal3D's lerp)
      worstBob = std::max(worstBob, double(std::fabs((pelvisRest.y - pv.y) - a.pelvis_drop)));
      worstSide = std::max(worstSide, double(std::fabs((pv.x - pelvisRest.x) - a.pelvis_side)));
    }
    for (int l = 0; l < 2; ++l) {
      legZ[l].push_back(at(ankle[l]).z - at(hip[l]).z);
      armZ[l].push_back(at(hand[l]).z - at(shoulder[l]).z);
    }
    const float low = lowest();
    allLowest = std::min(allLowest, double(low));
    // Heel strikes: the left at a quarter cycle, the right at three quarters.
    if (f % (n / 4) == 0 && (f / (n / 4)) % 2 == 1) {
      heelLowest = std::min(heelLowest, double(low));
      const int l = (f / (n / 4)) % 4 == 1 ? 0 : 1, o = 1 - l;  // l strikes, o pushes off
      const float up = pitchDeg(at(toe[l]) - at(ankle[l])) - footPitchRest[l];
      const float down = pitchDeg(at(toe[o]) - at(ankle[o])) - footPitchRest[o];
      worstRoll = std::max({worstRoll, double(std::fabs(up - spec.heel_degrees)),
                            double(std::fabs(down + spec.toe_off_degrees))});
      if (f == n / 4) {  // the left thigh forward: hips' left side forward, the chest's back
        const float hips = yawDeg(at(hip[0]) - at(hip[1]));
        const float chest = yawDeg(at(shoulder[0]) - at(shoulder[1]));
        chestVsHips = chest - hips;
        EXPECT_LT(hips, -0.5f * spec.pelvis_yaw_degrees) << "hips' yaw " << hips;
        EXPECT_GT(chest, 0.0f) << "chest's yaw " << chest;
      }
    }
  }
  // The bob's period is half a cycle (its values repeat after T/2, not after T/4); the sway's a
  // whole one (it changes sign after T/2).
  double bobRepeat = 0.0, swayAnti = 0.0, bobQuarter = 0.0;
  for (int f = 0; f + n / 2 <= 2 * n; ++f) {
    bobRepeat = std::max(bobRepeat, double(std::fabs(pel[size_t(f + n / 2)].y - pel[size_t(f)].y)));
    swayAnti = std::max(swayAnti, double(std::fabs(pel[size_t(f + n / 2)].x - pelvisRest.x +
                                                   pel[size_t(f)].x - pelvisRest.x)));
    if (f + n / 4 <= 2 * n)
      bobQuarter =
          std::max(bobQuarter, double(std::fabs(pel[size_t(f + n / 4)].y - pel[size_t(f)].y)));
  }
  // Arms against the same side's leg: the correlation of hand-ahead-of-shoulder with
  // ankle-ahead-of-hip over the two cycles.
  double corr[2];
  float handSwing[2];
  for (int l = 0; l < 2; ++l) {
    double ma = 0, mb = 0;
    const size_t m = legZ[l].size();
    for (size_t i = 0; i < m; ++i) ma += legZ[l][i], mb += armZ[l][i];
    ma /= double(m), mb /= double(m);
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < m; ++i) {
      const double da = legZ[l][i] - ma, db = armZ[l][i] - mb;
      sab += da * db, saa += da * da, sbb += db * db;
    }
    corr[l] = sab / std::sqrt(saa * sbb);
    const auto mm = std::minmax_element(armZ[l].begin(), armZ[l].end());
    handSwing[l] = *mm.second - *mm.first;
  }
  std::printf(
      "walk (body): pelvis drop and sway off the angles by %.2g and %.2g m at the keys; bob "
      "repeats after T/2 within %.2g m, changes by %.3f m after T/4; sway antisymmetric after "
      "T/2 within %.2g m; foot pitch at heel strike / toe-off off the spec by %.2f deg; "
      "chest turned %.1f deg against the hips at left heel strike; arm-leg correlation %.3f "
      "(left) %.3f (right), the hands swinging %.3f and %.3f m; lowest vertex %.4f m at rest, %.4f "
      "m at heel strikes, %.4f m over the "
      "cycle\n",
      worstBob, worstSide, bobRepeat, bobQuarter, swayAnti, worstRoll, chestVsHips, corr[0],
      corr[1], double(handSwing[0]), double(handSwing[1]), double(restLowest), heelLowest,
      allLowest);
  EXPECT_LT(worstBob, 2e-4);
  EXPECT_LT(worstSide, 2e-4);
  EXPECT_LT(bobRepeat, 1e-3);
  EXPECT_GT(bobQuarter, 0.8 * spec.bob);
  EXPECT_LT(swayAnti, 1e-3);
  EXPECT_LT(worstRoll, 0.5);
  for (int l = 0; l < 2; ++l) {
    EXPECT_LT(corr[l], -0.8);  // in phase would be near +1
    EXPECT_GT(handSwing[l], 0.15f) << "the hand's swing";
  }
  EXPECT_NEAR(restLowest, 0.0f, 1e-3f);
  EXPECT_GT(heelLowest, -kGroundTolerance);
  EXPECT_GT(allLowest, -kGroundTolerance);
}

// The lowest skinned vertex over one cycle (metres; the grounded rest pose's is 0) and at the
// heel strikes (a quarter and three quarters of the cycle).
void lowestOverCycle(const WalkSpec& spec, float* all, float* strikes) {
  auto c = groundedHuman();
  ASSERT_TRUE(c);
  std::string err;
  ASSERT_TRUE(addProceduralWalk(c.get(), spec, &err)) << err;
  ASSERT_TRUE(c->blendCycle("walk", 1.0f, 0.0f, &err)) << err;
  c->update(0.0f);
  std::vector<Mat3x4> pal;
  std::vector<glm::vec3> pos, nrm;
  *all = *strikes = 1e9f;
  const int n = 2 * spec.keys;
  for (int f = 0; f <= n; ++f) {
    if (f > 0) c->update(spec.period / float(n));
    c->palette(&pal);
    skinOnCpu(c->skinMesh(), pal, Skinning::Lbs, &pos, &nrm);
    float m = 1e9f;
    for (const glm::vec3& p : pos) m = std::min(m, p.y);
    *all = std::min(*all, m);
    if (f == n / 4 || f == 3 * n / 4) *strikes = std::min(*strikes, m);
  }
}

// library.js's BCN walk (1.7 s, 15 degree hips, 35 degree knees, its body items: bob 0.01 m,
// heel and toe-off 8 degrees): the feet stay on the floor within the tolerance all through the
// cycle. (The walk does not put the feet on the floor itself: with the defaults' 0.02 m and 15 and
// 20 degrees on 15 degree hips, the toes at toe-off go 0.034 m below it; docs/avatar.md.)
TEST(AvatarWalk, LibraryWalkKeepsTheFeetOnTheFloor) {
  if (!fs::exists(humanPath()))
    GTEST_SKIP() << "missing " << humanPath() << " (Debian package assimp-testmodels)";
  WalkSpec s = bcnBodyWalk();
  s.shoulder_left = s.elbow_left = s.shoulder_right = s.elbow_right = "";
  s.period = 1.7f;
  s.hip_degrees = 15.0f;
  s.knee_degrees = 35.0f;
  s.bob = 0.01f;
  s.heel_degrees = s.toe_off_degrees = 8.0f;
  float all = 1e9f, strikes = 1e9f;
  lowestOverCycle(s, &all, &strikes);
  std::printf(
      "library walk: bob %.3f heel %.1f toeoff %.1f: lowest vertex %.4f m over the cycle, %.4f m "
      "at heel strikes\n",
      s.bob, s.heel_degrees, s.toe_off_degrees, all, strikes);
  EXPECT_GT(all, -kGroundTolerance);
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
  s = bcnBodyWalk();
  s.ankle_left = "B_Spine2";
  cases.push_back({s, "walk: bone 'B_Spine2' is not below 'B_Knee_Left' in the skeleton"});
  s = bcnBodyWalk();
  s.shoulder_right = "";
  cases.push_back({s, "walk: bone 'B_ForeArm_Right' needs a bone above it at the shoulder"});
  s = bcnBodyWalk();
  s.spine = "B_Hip_Left";
  cases.push_back({s, "walk: bone 'B_Hip_Left' is named twice"});
  s = bcnBodyWalk();
  s.pelvis = "B_Pelvis";
  cases.push_back({s, "walk: no bone 'B_Pelvis' in the skeleton"});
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
  // Without arms (or any optional bone) it still walks: the legs-only walk above.
}

}  // namespace
}  // namespace glcave::avatar
