#include "avatar/procedural_walk.h"

#include <cal3d/cal3d.h>
#include <cal3d/corekeyframe.h>
#include <cal3d/coretrack.h>

#include <cmath>
#include <vector>

#include <glm/gtc/quaternion.hpp>

namespace glcave::avatar {
namespace {

constexpr float kPi = 3.14159265358979f;

glm::quat restLocal(CalCoreBone* b) {
  const CalQuaternion& q = b->getRotation();
  return fromCal(q.x, q.y, q.z, q.w);
}
CalQuaternion toCalQ(const glm::quat& g) {  // the inverse of fromCal
  return CalQuaternion(-g.x, -g.y, -g.z, g.w);
}

}  // namespace

LegAngles walkAngles(const WalkSpec& s, float t) {
  auto leg = [&](float phase, float* hip, float* knee) {
    const float a = 2.0f * kPi * (t / s.period + phase);
    *hip = s.hip_degrees * std::sin(a);
    // The knee bends while the thigh swings forward (the hip's rate > 0), most at mid-swing.
    const float c = std::cos(a);
    *knee = c > 0.0f ? s.knee_degrees * c * c : 0.0f;
  };
  LegAngles r{};
  leg(0.0f, &r.hip_left, &r.knee_left);
  leg(0.5f, &r.hip_right, &r.knee_right);
  return r;
}

bool addProceduralWalk(Cal3dCharacter* ch, const WalkSpec& s, std::string* error) {
  if (!(s.period > 0.05f && s.period < 60.0f))
    return *error = "walk: period " + std::to_string(s.period) + " s is not in (0.05, 60)", false;
  if (s.keys < 4 || s.keys > 1000)
    return *error = "walk: keys " + std::to_string(s.keys) + " is not in 4..1000", false;
  const glm::vec3 lateral = glm::cross(s.up, s.forward);
  if (!(glm::length(lateral) > 1e-6f)) return *error = "walk: forward is parallel to up", false;
  const glm::vec3 axis = glm::normalize(lateral);
  const std::string names[4] = {s.hip_left, s.knee_left, s.hip_right, s.knee_right};
  int ids[4];
  for (int k = 0; k < 4; ++k) {
    ids[k] = ch->boneId(names[k]);
    if (ids[k] < 0) return *error = "walk: no bone '" + names[k] + "' in the skeleton", false;
  }
  for (int leg = 0; leg < 2; ++leg) {
    bool below = false;
    for (int b = ch->boneParent(ids[2 * leg + 1]); b >= 0; b = ch->boneParent(b))
      below = below || b == ids[2 * leg];
    if (!below)
      return *error = "walk: bone '" + names[2 * leg + 1] + "' is not below '" + names[2 * leg] +
                      "' in the skeleton",
             false;
  }
  // Rest pose, model space (glm: abs = parentAbs * local).
  CalCoreSkeleton* sk = ch->coreModel()->getCoreSkeleton();
  auto& bones = sk->getVectorCoreBone();
  std::vector<glm::quat> abs(bones.size());
  for (size_t i = 0; i < bones.size(); ++i) {  // parents come before their children
    const int p = bones[i]->getParentId();
    abs[i] = (p >= 0 ? abs[size_t(p)] : glm::quat(1, 0, 0, 0)) * restLocal(bones[i]);
  }
  // A bone turned by phi about the model's axis relative to its (turned) parent: its new local
  // rotation is P^-1 R(phi) P L, P the parent's rest absolute rotation, L its rest local one
  // (abs' = R(theta_parent + phi) abs_rest along the chain). The hip swings forward for
  // hip > 0: a rotation by -hip about the lateral axis moves a leg hanging along -up towards
  // +forward; the knee bends the shin back (+knee).
  auto* anim = new CalCoreAnimation();
  anim->setDuration(s.period);
  for (int k = 0; k < 4; ++k) {
    CalCoreBone* b = bones[size_t(ids[k])];
    const int p = b->getParentId();
    const glm::quat P = p >= 0 ? abs[size_t(p)] : glm::quat(1, 0, 0, 0), L = restLocal(b);
    auto* track = new CalCoreTrack();
    track->create();
    track->setCoreBoneId(ids[k]);
    for (int j = 0; j <= s.keys; ++j) {  // the last key equals the first: a closed loop
      const float t = s.period * float(j) / float(s.keys);
      const LegAngles a = walkAngles(s, t);
      const float deg = k == 0   ? -a.hip_left
                        : k == 1 ? a.knee_left
                        : k == 2 ? -a.hip_right
                                 : a.knee_right;
      const glm::quat R = glm::angleAxis(glm::radians(deg), axis);
      auto* key = new CalCoreKeyframe();
      key->create();
      key->setTime(t);
      key->setTranslation(b->getTranslation());
      key->setRotation(toCalQ(glm::normalize(glm::inverse(P) * R * P * L)));
      track->addCoreKeyframe(key);
    }
    anim->addCoreTrack(track);
  }
  return ch->addAnimation(s.name, anim, error);
}

}  // namespace glcave::avatar
