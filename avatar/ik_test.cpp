#include "avatar/ik.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "avatar/cal3d_character.h"
#include "avatar/synthetic_cal3d.h"

using namespace glcave::avatar;

namespace {

// An arm: shoulder at the origin, 0.3 m upper arm, 0.28 m forearm, hanging down.
const glm::vec3 kRoot(0), kMid(0, -0.3f, 0), kEnd(0, -0.58f, 0);
const glm::vec3 kPole(0, 0, -1);  // elbow bends backwards

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Where the solved rotations put the elbow and hand (not the solver's own positions).
void applied(const TwoBoneIk::Result& r, glm::vec3* mid, glm::vec3* end) {
  *mid = kRoot + r.root_delta * (kMid - kRoot);
  *end = *mid + r.mid_delta * (r.root_delta * (kEnd - kMid));
}

}  // namespace

TEST(AvatarIk, ReachableTargetsAreReachedWithinAMillimetre) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  int tried = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 t(u(rng) * 0.6f, u(rng) * 0.6f, u(rng) * 0.6f);
    const float d = glm::length(t);
    if (d < 0.03f || d > 0.579f) continue;  // within [|l1 - l2|, l1 + l2]
    ++tried;
    TwoBoneIk ik;
    const auto r = ik.solve(kRoot, kMid, kEnd, t, kPole);
    EXPECT_TRUE(r.reachable);
    glm::vec3 mid, end;
    applied(r, &mid, &end);
    EXPECT_LT(glm::length(end - t), 1e-3f) << "target " << t.x << " " << t.y << " " << t.z;
    EXPECT_NEAR(glm::length(mid - kRoot), 0.3f, 1e-5f);
    EXPECT_NEAR(glm::length(end - mid), 0.28f, 1e-5f);
  }
  EXPECT_GT(tried, 500);
}

TEST(AvatarIk, ElbowBendsTowardThePole) {
  TwoBoneIk ik;
  const auto r = ik.solve(kRoot, kMid, kEnd, glm::vec3(0, -0.4f, 0), kPole);
  EXPECT_LT(r.mid.z, -0.1f);
  EXPECT_NEAR(r.mid.x, 0, 1e-5f);
}

TEST(AvatarIk, UnreachableTargetsGiveTheClosestPose) {
  TwoBoneIk ik;
  // Too far: the arm points straight at it.
  const glm::vec3 far(1, 1, 0);
  auto r = ik.solve(kRoot, kMid, kEnd, far, kPole);
  EXPECT_FALSE(r.reachable);
  glm::vec3 mid, end;
  applied(r, &mid, &end);
  EXPECT_LT(glm::length(end - 0.58f * glm::normalize(far)), 1e-4f);
  EXPECT_NEAR(glm::length(end - far), glm::length(far) - 0.58f, 1e-4f);
  // Too near (closer than |l1 - l2| = 2 cm): folded, the hand 2 cm out toward it.
  const glm::vec3 near(0.005f, 0, 0);
  r = ik.solve(kRoot, kMid, kEnd, near, kPole);
  EXPECT_FALSE(r.reachable);
  applied(r, &mid, &end);
  EXPECT_TRUE(finite(end) && finite(mid));
  EXPECT_LT(glm::length(end - glm::vec3(0.02f, 0, 0)), 1e-4f);
}

// Degenerate cases swept over frames: every pose finite, no frame-to-frame jump larger than
// a bound proportional to the target's own step.
TEST(AvatarIk, DegenerateCasesStayFiniteAndContinuous) {
  struct Sweep {
    const char* name;
    std::function<glm::vec3(float)> target, pole;
  };
  const std::vector<Sweep> sweeps = {
      // Out through full extension and back.
      {"full extension", [](float s) { return glm::vec3(0.4f + 0.4f * s, -0.2f, 0); },
       [](float) { return kPole; }},
      // Into the shoulder and held there.
      {"target at the shoulder",
       [](float s) {
         return glm::vec3(0.3f * std::max(0.f, 1 - 2 * s), -0.1f * std::max(0.f, 1 - 2 * s), 0);
       },
       [](float) { return kPole; }},
      // The pole turning onto the target direction and staying there.
      {"pole parallel", [](float) { return glm::vec3(0, -0.4f, 0); },
       [](float s) {
         const float a = std::min(1.f, s * 1.5f) * static_cast<float>(M_PI) / 2;
         return glm::vec3(0, -std::sin(a), -std::cos(a));
       }},
  };
  // Largest elbow or hand move between consecutive frames, over `frames` frames.
  auto worstStep = [](const Sweep& sw, int frames) {
    TwoBoneIk ik;
    glm::vec3 prev_mid(0), prev_end(0);
    float worst = 0;
    for (int f = 0; f <= frames; ++f) {
      const float s = static_cast<float>(f) / static_cast<float>(frames);
      const auto r = ik.solve(kRoot, kMid, kEnd, sw.target(s), sw.pole(s));
      glm::vec3 mid, end;
      applied(r, &mid, &end);
      if (!finite(mid) || !finite(end)) return -1.f;
      if (f > 0)
        worst = std::max(worst, std::max(glm::length(mid - prev_mid), glm::length(end - prev_end)));
      prev_mid = mid, prev_end = end;
    }
    return worst;
  };
  for (const auto& sw : sweeps) {
    // Continuous: sampling 16 times finer shrinks the largest step (a flip would not shrink;
    // near the fold limit the pose goes as a square root, so the step shrinks by ~4).
    const float coarse = worstStep(sw, 400), fine = worstStep(sw, 6400);
    ASSERT_GE(coarse, 0) << sw.name << ": not finite";
    ASSERT_GE(fine, 0) << sw.name << ": not finite";
    EXPECT_TRUE(fine < 0.7f * coarse || fine < 1e-3f)
        << sw.name << ": largest step " << coarse << " m at 400 frames, " << fine << " m at 6400";
    EXPECT_LT(coarse, 0.1f) << sw.name;
  }
}

TEST(AvatarIk, ArmOfACal3dCharacterReachesTheTarget) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("glcave_avatar_ik_" + std::to_string(getpid()));
  CylinderSpec spec;
  spec.bones = 3;  // bone0 shoulder, bone1 elbow, bone2 hand; 2/3 m each
  std::string err;
  ASSERT_TRUE(writeCylinder(dir.string(), "arm", spec, false, &err)) << err;
  auto c = Cal3dCharacter::loadCfg((dir / "arm.cfg").string(), &err);
  ASSERT_TRUE(c) << err;
  ASSERT_TRUE(c->blendCycle("arm", 1, 0, &err)) << err;
  TwoBoneIk ik;
  for (int f = 0; f < 20; ++f) {
    c->update(0.1f);  // the animation bends the arm; IK overrides it every frame
    const glm::vec3 target(0.6f, 0.5f + 0.02f * static_cast<float>(f), 0.3f);
    const auto r = applyArmIk(*c, 0, 1, 2, target, glm::vec3(0, 0, 1), ik);
    EXPECT_TRUE(r.reachable);
    EXPECT_LT(glm::length(c->boneTranslationAbsolute(2) - target), 1e-3f) << "frame " << f;
    // Skinning follows the bones: the palette moves the hand bone's bind origin there.
    std::vector<Mat3x4> pal;
    c->palette(&pal);
    EXPECT_LT(glm::length(pal[2].transformPoint(glm::vec3(4.f / 3, 0, 0)) - target), 1e-3f);
  }
}
