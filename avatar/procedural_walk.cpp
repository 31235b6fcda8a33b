#include "avatar/procedural_walk.h"

#include <cal3d/cal3d.h>
#include <cal3d/corekeyframe.h>
#include <cal3d/coretrack.h>

#include <algorithm>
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
glm::vec3 fromCalV(const CalVector& v) {
  return {v.x, v.y, v.z};
}

// What a bone of the walk is (its track's rotation comes from walkAngles by this role).
enum Role {
  kHipL,
  kKneeL,
  kHipR,
  kKneeR,
  kAnkleL,
  kAnkleR,
  kToeL,
  kToeR,
  kPelvis,
  kSpine,
  kShoulderL,
  kElbowL,
  kShoulderR,
  kElbowR,
  kRoles
};

}  // namespace

LegAngles walkAngles(const WalkSpec& s, float t) {
  LegAngles r{};
  const float aL = 2.0f * kPi * t / s.period;
  auto leg = [&](float a, float* hip, float* knee, float* toe_up, float* toes) {
    *hip = s.hip_degrees * std::sin(a);
    // The knee bends while the thigh swings forward (the hip's rate > 0), most at mid-swing.
    const float c = std::cos(a);
    *knee = c > 0.0f ? s.knee_degrees * c * c : 0.0f;
    // Heel strike at the thigh's most forward (sin a = 1): toes up; mid-stance and mid-swing
    // (sin a = 0): flat; toe-off at its most back (sin a = -1): toes down, the toes level.
    const float sn = std::sin(a);
    *toe_up = (sn > 0.0f ? s.heel_degrees : -s.toe_off_degrees) * sn * sn;
    *toes = std::max(0.0f, -*toe_up);
  };
  leg(aL, &r.hip_left, &r.knee_left, &r.toe_up_left, &r.toes_left);
  leg(aL + kPi, &r.hip_right, &r.knee_right, &r.toe_up_right, &r.toes_right);
  const float sn = std::sin(aL), c = std::cos(aL);
  r.pelvis_yaw = s.pelvis_yaw_degrees * sn;    // the left side forward with the left thigh
  r.pelvis_list = -s.pelvis_list_degrees * c;  // the left side down in the left leg's swing
  r.pelvis_drop = s.bob * sn * sn;             // lowest at both heel strikes: period T/2
  r.pelvis_side = -s.sway * c;                 // over the left foot at its mid-stance
  r.spine = -s.spine_degrees * sn;             // against the pelvis
  r.arm_left = -s.arm_degrees * sn;            // with the right leg
  r.arm_right = s.arm_degrees * sn;
  r.elbow_left = s.elbow_degrees + s.elbow_swing_degrees * 0.5f * (1.0f - sn);
  r.elbow_right = s.elbow_degrees + s.elbow_swing_degrees * 0.5f * (1.0f + sn);
  return r;
}

bool addProceduralWalk(Cal3dCharacter* ch, const WalkSpec& s, std::string* error) {
  if (!(s.period > 0.05f && s.period < 60.0f))
    return *error = "walk: period " + std::to_string(s.period) + " s is not in (0.05, 60)", false;
  if (s.keys < 4 || s.keys > 1000)
    return *error = "walk: keys " + std::to_string(s.keys) + " is not in 4..1000", false;
  const glm::vec3 lateral = glm::cross(s.up, s.forward);
  if (!(glm::length(lateral) > 1e-6f)) return *error = "walk: forward is parallel to up", false;
  const glm::vec3 lat = glm::normalize(lateral), upn = glm::normalize(s.up),
                  fwd = glm::cross(lat, upn);
  const std::string names[kRoles] = {s.hip_left,       s.knee_left,   s.hip_right,     s.knee_right,
                                     s.ankle_left,     s.ankle_right, s.toe_left,      s.toe_right,
                                     s.pelvis,         s.spine,       s.shoulder_left, s.elbow_left,
                                     s.shoulder_right, s.elbow_right};
  int ids[kRoles];
  for (int k = 0; k < kRoles; ++k) {
    ids[k] = -1;
    if (names[k].empty() && k < 4) return *error = "walk: a leg bone has no name", false;
    if (names[k].empty()) continue;
    ids[k] = ch->boneId(names[k]);
    if (ids[k] < 0) return *error = "walk: no bone '" + names[k] + "' in the skeleton", false;
    for (int j = 0; j < k; ++j)
      if (ids[j] == ids[k]) return *error = "walk: bone '" + names[k] + "' is named twice", false;
  }
  // A child bone needs its parent joint of the walk, and must be below it in the skeleton.
  const int chains[][2] = {{kHipL, kKneeL},       {kHipR, kKneeR},      {kKneeL, kAnkleL},
                           {kKneeR, kAnkleR},     {kAnkleL, kToeL},     {kAnkleR, kToeR},
                           {kShoulderL, kElbowL}, {kShoulderR, kElbowR}};
  for (const auto& c : chains) {
    const int above = ids[c[0]], below = ids[c[1]];
    if (below < 0) continue;
    if (above < 0)
      return *error = "walk: bone '" + names[c[1]] + "' needs a bone above it at the " +
                      (c[0] == kAnkleL || c[0] == kAnkleR ? "ankle" : "shoulder"),
             false;
    bool under = false;
    for (int b = ch->boneParent(below); b >= 0; b = ch->boneParent(b)) under = under || b == above;
    if (!under)
      return *error = "walk: bone '" + names[c[1]] + "' is not below '" + names[c[0]] +
                      "' in the skeleton",
             false;
  }
  // Rest pose, model space (glm: abs = parentAbs * local).
  CalCoreSkeleton* sk = ch->coreModel()->getCoreSkeleton();
  auto& bones = sk->getVectorCoreBone();
  std::vector<glm::quat> abs(bones.size());
  std::vector<int> role(bones.size(), -1);
  for (size_t i = 0; i < bones.size(); ++i) {  // parents come before their children
    const int p = bones[i]->getParentId();
    abs[i] = (p >= 0 ? abs[size_t(p)] : glm::quat(1, 0, 0, 0)) * restLocal(bones[i]);
  }
  for (int k = 0; k < kRoles; ++k)
    if (ids[k] >= 0) role[size_t(ids[k])] = k;
  // Each animated bone b gets a turn E_b, a rotation in the rest pose's model frame applied after
  // its parent's: abs'_b = D_p E_b abs_b with D_p the parent's turn in model space (D of a bone
  // without a track is its parent's), so its new local rotation is P^-1 E_b P L, P the parent's
  // rest absolute rotation, L its rest local one. The pelvis's translation moves by its offset
  // in model space, taken into its turned parent's frame. docs/avatar.md has the E of each bone.
  auto turn = [&](int k, const LegAngles& a) {
    auto R = [](float deg, const glm::vec3& axis) {
      return glm::angleAxis(glm::radians(deg), axis);
    };
    const float down = s.arm_down_degrees;
    switch (k) {
      case kHipL:
        return R(-a.hip_left, lat);
      case kHipR:
        return R(-a.hip_right, lat);
      case kKneeL:
        return R(a.knee_left, lat);
      case kKneeR:
        return R(a.knee_right, lat);
      case kAnkleL:
        return R(a.hip_left - a.knee_left - a.toe_up_left, lat);
      case kAnkleR:
        return R(a.hip_right - a.knee_right - a.toe_up_right, lat);
      case kToeL:
        return R(-a.toes_left, lat);
      case kToeR:
        return R(-a.toes_right, lat);
      case kPelvis:
        return R(-a.pelvis_yaw, upn) * R(a.pelvis_list, fwd);
      case kSpine:
        return R(-a.pelvis_list, fwd) * R(-a.spine, upn);
      case kShoulderL:
        return R(-a.arm_left, lat) * R(-down, fwd);
      case kShoulderR:
        return R(-a.arm_right, lat) * R(down, fwd);
      case kElbowL:
        return R(down, fwd) * R(-a.elbow_left, lat) * R(-down, fwd);
      case kElbowR:
        return R(-down, fwd) * R(-a.elbow_right, lat) * R(down, fwd);
      default:
        return glm::quat(1, 0, 0, 0);
    }
  };
  auto* anim = new CalCoreAnimation();
  anim->setDuration(s.period);
  std::vector<CalCoreTrack*> tracks(kRoles, nullptr);
  for (int k = 0; k < kRoles; ++k) {
    if (ids[k] < 0) continue;
    tracks[size_t(k)] = new CalCoreTrack();
    tracks[size_t(k)]->create();
    tracks[size_t(k)]->setCoreBoneId(ids[k]);
  }
  std::vector<glm::quat> D(bones.size());
  for (int j = 0; j <= s.keys; ++j) {  // the last key equals the first: a closed loop
    const float t = s.period * float(j) / float(s.keys);
    const LegAngles a = walkAngles(s, t);
    for (size_t i = 0; i < bones.size(); ++i) {
      const int p = bones[i]->getParentId();
      const glm::quat Dp = p >= 0 ? D[size_t(p)] : glm::quat(1, 0, 0, 0);
      const int k = role[i];
      if (k < 0) {
        D[i] = Dp;
        continue;
      }
      const glm::quat E = turn(k, a);
      D[i] = Dp * E;
      const glm::quat P = p >= 0 ? abs[size_t(p)] : glm::quat(1, 0, 0, 0), L = restLocal(bones[i]);
      glm::vec3 T = fromCalV(bones[i]->getTranslation());
      if (k == kPelvis) T += glm::inverse(Dp * P) * (-a.pelvis_drop * upn + a.pelvis_side * lat);
      auto* key = new CalCoreKeyframe();
      key->create();
      key->setTime(t);
      key->setTranslation(CalVector(T.x, T.y, T.z));
      key->setRotation(toCalQ(glm::normalize(glm::inverse(P) * E * P * L)));
      tracks[size_t(k)]->addCoreKeyframe(key);
    }
  }
  for (CalCoreTrack* tr : tracks)
    if (tr) anim->addCoreTrack(tr);
  return ch->addAnimation(s.name, anim, error);
}

}  // namespace glcave::avatar
