#include "common/kooima.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace glcave::cave {

std::optional<ScreenBasis> screenBasis(const Screen& s, std::string* error) {
  Vector3d across = s.lower_right - s.lower_left;
  Vector3d upward = s.upper_left - s.lower_left;
  double w = glm::length(across), h = glm::length(upward);
  auto fail = [&](const char* what) -> std::optional<ScreenBasis> {
    if (error) *error = what;
    return std::nullopt;
  };
  if (!(w > 1e-9) || !(h > 1e-9)) return fail("corners coincide (zero width or height)");
  ScreenBasis b;
  b.right = across / w;
  b.up = upward / h;
  double c = glm::dot(b.right, b.up);
  if (std::abs(std::abs(c) - 1) < 1e-9) return fail("corners are collinear");
  if (std::abs(c) > 1e-6)
    return fail("corners are not at a right angle (lower-left to lower-right and to upper-left)");
  b.normal = glm::normalize(glm::cross(b.right, b.up));
  b.width = w;
  b.height = h;
  return b;
}

const char* eyeStatusName(EyeStatus s) {
  switch (s) {
    case EyeStatus::kOk:
      return "ok";
    case EyeStatus::kInScreenPlane:
      return "eye in the screen plane";
    case EyeStatus::kBehindScreen:
      return "eye behind the screen";
  }
  return "?";
}

glm::dmat4 frustumMatrix(const Frustum& f) {
  return glm::frustum(f.left, f.right, f.bottom, f.top, f.near, f.far);
}

EyeProjection projectionFor(const Screen& s, const ScreenBasis& basis, const Point3d& eye,
                            double near, double far) {
  EyeProjection p;
  p.clipFromEye = p.eyeFromTracker = p.clipFromTracker = glm::dmat4(1.0);
  // Vectors from the eye to the corners (Kooima section 2.3).
  Vector3d va = s.lower_left - eye, vb = s.lower_right - eye, vc = s.upper_left - eye;
  double d = -glm::dot(basis.normal, va);  // distance from the eye to the screen plane
  p.distance = d;
  if (std::abs(d) < kMinEyeDistance) {
    p.status = EyeStatus::kInScreenPlane;
    return p;
  }
  if (d < 0) {
    p.status = EyeStatus::kBehindScreen;
    return p;
  }
  double scale = near / d;
  p.frustum = Frustum{glm::dot(basis.right, va) * scale,
                      glm::dot(basis.right, vb) * scale,
                      glm::dot(basis.up, va) * scale,
                      glm::dot(basis.up, vc) * scale,
                      near,
                      far};
  p.clipFromEye = frustumMatrix(p.frustum);
  // M^T rotates tracker space into the screen's basis; then move the eye to the origin.
  glm::dmat4 screenFromTracker(1.0);
  for (int i = 0; i < 3; ++i) {
    screenFromTracker[i][0] = basis.right[i];
    screenFromTracker[i][1] = basis.up[i];
    screenFromTracker[i][2] = basis.normal[i];
  }
  p.eyeFromTracker = screenFromTracker * glm::translate(glm::dmat4(1.0), -eye);
  p.clipFromTracker = p.clipFromEye * p.eyeFromTracker;
  return p;
}

Point3d screenPointFromNdc(const Screen& s, double ndc_x, double ndc_y) {
  return s.lower_left + (ndc_x + 1) / 2 * (s.lower_right - s.lower_left) +
         (ndc_y + 1) / 2 * (s.upper_left - s.lower_left);
}

}  // namespace glcave::cave
