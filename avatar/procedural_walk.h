// A procedural walk cycle for a skinned human that has none (BCN_Epileptic.X, the package's only
// real human, has only a jump; docs/avatar.md "A walk for BCN"): a CalCoreAnimation built in
// memory, so that CalMixer plays it like a file's animation (blendCycle by its name). The legs
// swing at the hips and bend at the knees, half a period apart; optionally (each by bone name,
// empty = not animated) the feet roll (heel strike, toe-off), the pelvis bobs, sways, turns and
// lists, the spine counter-rotates, the arms swing opposite the legs at the shoulders and bend at
// the elbows. Every other bone keeps its rest pose (no track).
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

  // Optional bones (empty: that part does not move). Each must be in the skeleton; an ankle
  // must be below its knee, a toe below its ankle, an elbow below its shoulder.
  // The feet: the bone that turns at the ankle (the foot) and at the ball (the toes).
  // BCN: B_Ankle_Left/Right, B_Toe_Left/Right.
  std::string ankle_left, ankle_right, toe_left, toe_right;
  float heel_degrees = 15.0f;     // toes up at heel strike (the foot's pitch in model space)
  float toe_off_degrees = 20.0f;  // toes down at toe-off (the toes stay level)
  // The pelvis: the bone above both legs and the spine (BCN: B_Root_Pelvis_L).
  std::string pelvis;
  float bob = 0.02f;                // metres the pelvis drops at heel strike (period: half a cycle)
  float sway = 0.02f;               // metres it moves over the stance foot, each side
  float pelvis_yaw_degrees = 4.0f;  // its turn about up, the forward leg's side forward
  float pelvis_list_degrees = 3.0f;  // its roll about forward, the swing leg's side down
  // The spine: one bone above the pelvis (BCN: B_Spine1); it turns against the pelvis by
  // spine_degrees (relative to the pelvis) and undoes the pelvis's list.
  std::string spine;
  float spine_degrees = 8.0f;
  // The arms: the bone that turns at the shoulder (the upper arm) and at the elbow (the forearm).
  // BCN: B_UpperArm_Left, B_ForeArm_Left, B_UpperArm_Right, B_ForeArm_Right.
  std::string shoulder_left, elbow_left, shoulder_right, elbow_right;
  float arm_degrees = 15.0f;          // the upper arm's swing, opposite the same side's thigh
  float elbow_degrees = 10.0f;        // the elbow's bend with the arm back
  float elbow_swing_degrees = 20.0f;  // more bend with the arm forward
  // The upper arm's rest pose relative to hanging down, turned down first about the forward
  // axis (the left arm's sense; 0 for arms that hang at rest, as BCN's; about 90 for a T pose).
  float arm_down_degrees = 0.0f;

  // Model space: the way the character faces and its up axis (the lateral axis is up x
  // forward, the character's left for +z forward and +y up).
  glm::vec3 forward{0, 0, 1}, up{0, 1, 0};
  int keys = 48;  // keyframes per cycle (Cal3D interpolates between them)
};

// The angles at time t (seconds; periodic), degrees, and the pelvis's offsets, metres: hip > 0
// swings the thigh forward, knee >= 0 bends the shin back; toe_up > 0 pitches the foot toes up
// in model space (< 0: toes down); the toes' own pitch relative to the foot; pelvis yaw > 0 turns
// its left side forward, list > 0 raises its left side, drop >= 0 lowers it, side > 0 moves it
// left; spine > 0 turns the chest's left side forward, relative to the pelvis; arm > 0 swings the
// upper arm forward, elbow >= 0 bends the forearm forward. The left leg's phase is 0, the right
// leg's half a period; each arm swings with the other side's leg.
struct LegAngles {
  float hip_left, knee_left, hip_right, knee_right;
  float toe_up_left, toe_up_right, toes_left, toes_right;
  float pelvis_yaw, pelvis_list, pelvis_drop, pelvis_side;
  float spine;
  float arm_left, elbow_left, arm_right, elbow_right;
};
LegAngles walkAngles(const WalkSpec& spec, float t);

// Builds the cycle from the character's rest pose and adds it (Cal3dCharacter::addAnimation).
// False with one line in *error: a bone name that is not in the skeleton, a knee that is not
// below its hip (an ankle below its knee, a toe below its ankle, an elbow below its shoulder), a
// toe or elbow without its ankle or shoulder, a bone named twice, a period or key count out of
// range, forward parallel to up, a name taken.
bool addProceduralWalk(Cal3dCharacter* character, const WalkSpec& spec, std::string* error);

}  // namespace glcave::avatar
