// A procedural walk cycle for a skinned human that has none (BCN_Epileptic.X, the package's only
// real human, has only a jump; docs/avatar.md "A walk for BCN"): a CalCoreAnimation built in
// memory that swings each hip and bends each knee about the model's lateral axis, the legs half
// a period apart, so that CalMixer plays it like a file's animation (blendCycle by its name).
// Every other bone keeps its rest pose (no track).
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "avatar/cal3d_character.h"

namespace glcave::avatar {

struct WalkSpec {
  std::string name = "walk";
  // The leg chains by bone name: the bone that turns at the hip (the thigh) and the one that
  // turns at the knee (the shin). BCN: B_Hip_Left, B_Knee_Left, B_Hip_Right, B_Knee_Right.
  std::string hip_left, knee_left, hip_right, knee_right;
  float period = 1.1f;         // seconds per cycle (two steps)
  float hip_degrees = 22.0f;   // the thigh's swing, forward and back of the rest pose
  float knee_degrees = 45.0f;  // the knee's largest bend, in the swing phase
  // Model space: the way the character faces and its up axis (the lateral axis is up x
  // forward, the character's left for +z forward and +y up).
  glm::vec3 forward{0, 0, 1}, up{0, 1, 0};
  int keys = 48;  // keyframes per cycle (Cal3D interpolates between them)
};

// The angles at time t (seconds; periodic), degrees: hip > 0 swings the thigh forward, knee >= 0
// bends the shin back. The left leg's phase is 0, the right leg's half a period.
struct LegAngles {
  float hip_left, knee_left, hip_right, knee_right;
};
LegAngles walkAngles(const WalkSpec& spec, float t);

// Builds the cycle from the character's rest pose and adds it (Cal3dCharacter::addAnimation).
// False with one line in *error: a bone name that is not in the skeleton, a knee that is not
// below its hip in the skeleton, a period or key count out of range, forward parallel to up, a
// name taken.
bool addProceduralWalk(Cal3dCharacter* character, const WalkSpec& spec, std::string* error);

}  // namespace glcave::avatar
