// Generalised perspective projection for a screen fixed in tracker space and a tracked eye
// (Robert Kooima, "Generalized Perspective Projection", 2008). All in double precision,
// metres, right-handed tracker space (y up in the CAVE configs).
#pragma once

#include <glm/glm.hpp>

#include <optional>
#include <string>

namespace glcave::cave {

using Point3d = glm::dvec3;
using Vector3d = glm::dvec3;

// A rectangular screen given by three corners: lower-left pa, lower-right pb, upper-left pc
// (Kooima's and Equalizer's order; CAVELib's LL, UL, LR is converted by the config reader).
struct Screen {
  Point3d lower_left;
  Point3d lower_right;
  Point3d upper_left;
};

// The screen's orthonormal basis: right vr, up vu, normal vn (towards the viewer).
struct ScreenBasis {
  Vector3d right, up, normal;
  double width = 0, height = 0;
};
// Nullopt with *error if the corners are coincident, collinear or not at a right angle
// (|cos| above 1e-6).
std::optional<ScreenBasis> screenBasis(const Screen& s, std::string* error = nullptr);

// Off-axis frustum extents on the near plane (glFrustum's l, r, b, t, n, f).
struct Frustum {
  double left, right, bottom, top, near, far;
};

enum class EyeStatus {
  kOk,
  kInScreenPlane,  // |d| below kMinEyeDistance: no finite projection exists
  kBehindScreen,   // the eye is on the back side: the image would be mirrored
};
const char* eyeStatusName(EyeStatus s);

// Eyes closer to the screen plane than this (1 micrometre) count as in the plane.
inline constexpr double kMinEyeDistance = 1e-6;

struct EyeProjection {
  EyeStatus status = EyeStatus::kOk;
  double distance = 0;         // d: the eye's distance to the screen plane (signed)
  Frustum frustum{};           // valid when status == kOk
  glm::dmat4 clipFromEye;      // glFrustum(l, r, b, t, n, f)
  glm::dmat4 eyeFromTracker;   // screen-aligned rotation (M^T) times translation by -eye
  glm::dmat4 clipFromTracker;  // clipFromEye * eyeFromTracker
};

// Kooima's projection for one screen and one eye. When the eye is in the screen plane or
// behind it the status says so and the matrices are left as identity: the caller draws
// nothing on that screen for that eye (and counts it) instead of a mirrored or infinite
// image. near and far must satisfy 0 < near < far.
EyeProjection projectionFor(const Screen& screen, const ScreenBasis& basis, const Point3d& eye,
                            double near, double far);

// glFrustum as a matrix (column-major, OpenGL clip conventions).
glm::dmat4 frustumMatrix(const Frustum& f);

// Where a tracker-space point seen through the screen lands on it: the point of the screen
// (tracker space) that projects to the same normalised device x, y.
Point3d screenPointFromNdc(const Screen& screen, double ndc_x, double ndc_y);

}  // namespace glcave::cave
