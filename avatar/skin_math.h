// Skinning math, the CPU reference the GLSL shaders are tested against: rigid bone transforms
// as 3x4 matrices (linear blend skinning, the matrix palette) and as unit dual quaternions
// (Kavan, Collins, Zara, O'Sullivan 2007, "Skinning with dual quaternions"), with the
// antipodality fix and the normalisation of section 3 of that paper.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace glcave::avatar {

// A rigid transform as the three rows of [R | t]: p' = R p + t. 48 bytes, what LBS uploads.
struct Mat3x4 {
  glm::vec4 row[3] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  static Mat3x4 fromRotationTranslation(const glm::mat3& r, const glm::vec3& t);
  static Mat3x4 fromMat4(const glm::mat4& m);
  glm::vec3 transformPoint(const glm::vec3& p) const;
  glm::vec3 transformVector(const glm::vec3& v) const;
  glm::mat3 rotation() const;
  glm::vec3 translation() const { return {row[0].w, row[1].w, row[2].w}; }
};

// A unit dual quaternion q = real + eps * dual, real the rotation, dual = 0.5 * t * real.
// Stored as two (x, y, z, w) vec4s: 32 bytes, what DQS uploads.
struct DualQuat {
  glm::vec4 real{0, 0, 0, 1};  // x, y, z, w
  glm::vec4 dual{0, 0, 0, 0};
  static DualQuat fromRotationTranslation(const glm::quat& r, const glm::vec3& t);
  // From a rigid matrix (its rotation part must be orthonormal; no scale).
  static DualQuat fromRigid(const Mat3x4& m);
  glm::vec3 transformPoint(const glm::vec3& p) const;  // assumes unit
  glm::vec3 transformVector(const glm::vec3& v) const;
  glm::vec3 translation() const;
};

// How a character's vertices are skinned: linear blend (LBS) or dual quaternion (DQS).
enum class Skinning { Lbs, Dqs };
const char* skinningName(Skinning s);

// Up to four influences of one vertex; weights of unused slots are 0.
struct Influences {
  std::array<int, 4> bone{0, 0, 0, 0};
  std::array<float, 4> weight{0, 0, 0, 0};
};

// Linear blend skinning: p' = sum_i w_i M_i p. A vertex with no weight stays where it is.
glm::vec3 skinLbs(const Mat3x4* palette, const Influences& in, const glm::vec3& p);
// Dual-quaternion skinning: b = sum_i w_i s_i q_i with s_i = -1 when q_i's real part points
// away from the first influence's (antipodality), c = b / |b.real|, p' = c p c*.
glm::vec3 skinDqs(const DualQuat* palette, const Influences& in, const glm::vec3& p);
// The blended, normalised c of skinDqs (the identity for a vertex without weights): a normal
// is skinned by its rotation, c.transformVector(n).
DualQuat blendDqs(const DualQuat* palette, const Influences& in);

// Area of a closed planar polygon projected on the plane through the origin with `normal`.
float polygonArea(const glm::vec3* points, int count, const glm::vec3& normal);

}  // namespace glcave::avatar
