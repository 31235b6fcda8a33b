// Analytic two-bone IK (shoulder, elbow, hand) in model space, by the law of cosines: the
// hand goes to the target when it is within reach; otherwise the arm points at it, fully
// stretched (too far) or folded as much as its lengths allow (too near), which is the pose
// closest to it. The elbow bends toward a pole direction. Degenerate inputs keep the last
// frame's choice, so poses stay finite and continuous: a target at the shoulder keeps the
// last direction, a pole parallel to the target direction fades to the last bend plane.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace glcave::avatar {

class TwoBoneIk {
 public:
  struct Result {
    glm::quat root_delta{1, 0, 0, 0};  // model-space rotation to apply to the shoulder
    glm::quat mid_delta{1, 0, 0, 0};   // then to the elbow (after the shoulder's)
    glm::vec3 mid{0}, end{0};          // the solved elbow and hand positions
    bool reachable = true;
  };
  // root, mid, end: shoulder, elbow and hand positions of the current pose.
  Result solve(const glm::vec3& root, const glm::vec3& mid, const glm::vec3& end,
               const glm::vec3& target, const glm::vec3& pole);
  void reset() { have_last_ = false; }

 private:
  bool have_last_ = false;
  glm::vec3 last_dir_{0}, last_bend_{0};
};

// The shortest rotation taking direction a to b; for opposite directions, half a turn about
// `fallback_axis` made perpendicular to a.
glm::quat rotationBetween(const glm::vec3& a, const glm::vec3& b, const glm::vec3& fallback_axis);

// Solves and applies IK to a character's arm (shoulder, elbow, hand bone ids; the elbow a
// child of the shoulder, the hand of the elbow). Target and pole in model space. Works on
// any character with boneTranslationAbsolute, boneRotationAbsolute and
// setBoneRotationAbsolute (Cal3dCharacter, GltfCharacter).
template <class Character>
TwoBoneIk::Result applyArmIk(Character& c, int shoulder, int elbow, int hand,
                             const glm::vec3& target, const glm::vec3& pole, TwoBoneIk& ik) {
  const TwoBoneIk::Result r =
      ik.solve(c.boneTranslationAbsolute(shoulder), c.boneTranslationAbsolute(elbow),
               c.boneTranslationAbsolute(hand), target, pole);
  c.setBoneRotationAbsolute(shoulder, r.root_delta * c.boneRotationAbsolute(shoulder));
  c.setBoneRotationAbsolute(elbow, r.mid_delta * c.boneRotationAbsolute(elbow));
  return r;
}

}  // namespace glcave::avatar
