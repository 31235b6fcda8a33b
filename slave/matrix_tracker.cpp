#include "slave/matrix_tracker.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace glcave::slave {
namespace {
// GL's minimum stack depths: 32 modelview, 2 projection, 2 texture; Mesa allows 32 for
// projection and 10 for texture. The tracker uses Mesa's limits, the slave's GL.
constexpr size_t kDepth[3] = {32, 32, 10};
}  // namespace

ProjectionKind classifyProjection(const glm::dmat4& m) {
  // Column-major: m[c][r]. Perspective: last row (0, 0, -1, 0) up to scale.
  const double eps = 1e-9;
  bool last_row_zero_xy = std::abs(m[0][3]) < eps && std::abs(m[1][3]) < eps;
  if (last_row_zero_xy && m[2][3] < -eps && std::abs(m[3][3]) < eps)
    return ProjectionKind::kPerspective;
  if (last_row_zero_xy && std::abs(m[2][3]) < eps && std::abs(m[3][3] - 1) < eps)
    return ProjectionKind::kOrthographic;
  return ProjectionKind::kOther;
}

MatrixTracker::MatrixTracker() {
  for (auto& s : stacks_) s.assign(1, glm::dmat4(1.0));
}

void MatrixTracker::translate(double x, double y, double z) {
  top() = glm::translate(top(), glm::dvec3(x, y, z));
}

void MatrixTracker::rotate(double angle, double x, double y, double z) {
  glm::dvec3 axis(x, y, z);
  double len = glm::length(axis);
  if (!(len > 0)) return;  // GL leaves the matrix as it is for a zero axis
  top() = glm::rotate(top(), glm::radians(angle), axis / len);
}

void MatrixTracker::scale(double x, double y, double z) {
  top() = glm::scale(top(), glm::dvec3(x, y, z));
}

void MatrixTracker::frustum(double l, double r, double b, double t, double n, double f) {
  if (l == r || b == t || n <= 0 || f <= 0 || n == f) {
    ++stack_errors_;  // GL_INVALID_VALUE: ignored
    return;
  }
  top() = top() * glm::frustum(l, r, b, t, n, f);
}

void MatrixTracker::ortho(double l, double r, double b, double t, double n, double f) {
  if (l == r || b == t || n == f) {
    ++stack_errors_;
    return;
  }
  top() = top() * glm::ortho(l, r, b, t, n, f);
}

void MatrixTracker::push() {
  auto& s = stack(mode_);
  if (s.size() >= kDepth[static_cast<int>(mode_)]) {
    ++stack_errors_;
    return;
  }
  s.push_back(s.back());
}

void MatrixTracker::pop() {
  auto& s = stack(mode_);
  if (s.size() <= 1) {
    ++stack_errors_;
    return;
  }
  s.pop_back();
}

glm::dmat4 MatrixTracker::projectionForWall(const glm::dmat4& wall) const {
  const glm::dmat4& app = current(MatrixMode::kProjection);
  return classifyProjection(app) == ProjectionKind::kPerspective ? wall : app;
}

glm::dmat4 trackerFromAppEye(const glm::dvec3& world_origin, double world_scale) {
  return glm::translate(glm::dmat4(1.0), world_origin) *
         glm::scale(glm::dmat4(1.0), glm::dvec3(1.0 / world_scale));
}

}  // namespace glcave::slave
