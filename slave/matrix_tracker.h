// Follows a fixed-function program's matrix stacks as the slave replays it, so the wall can
// substitute its own head-tracked projection (CAVE issue: "the slave tracks the program's
// matrix stacks as it replays and substitutes the wall/eye projection"). Pure arithmetic in
// double precision: the replayer feeds it the matrix calls and loads what it answers.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace glcave::slave {

enum class MatrixMode { kModelView, kProjection, kTexture };

// What a projection matrix looks like.
enum class ProjectionKind {
  kPerspective,   // w' = -z (glFrustum, gluPerspective, ...): replaced on the walls
  kOrthographic,  // w' = 1 (glOrtho, 2D HUD passes): kept as the program set it
  kOther,         // anything else: kept, and counted
};
ProjectionKind classifyProjection(const glm::dmat4& m);

class MatrixTracker {
 public:
  MatrixTracker();

  void matrixMode(MatrixMode mode) { mode_ = mode; }
  MatrixMode mode() const { return mode_; }
  void loadIdentity() { top() = glm::dmat4(1.0); }
  void loadMatrix(const glm::dmat4& m) { top() = m; }
  void multMatrix(const glm::dmat4& m) { top() = top() * m; }
  void translate(double x, double y, double z);
  void rotate(double angle_degrees, double x, double y, double z);
  void scale(double x, double y, double z);
  void frustum(double l, double r, double b, double t, double n, double f);
  void ortho(double l, double r, double b, double t, double n, double f);
  // GL's stack limits: an overflow or underflow changes nothing and is counted (GL raises
  // GL_STACK_OVERFLOW / GL_STACK_UNDERFLOW and ignores the call).
  void push();
  void pop();

  const glm::dmat4& current(MatrixMode mode) const { return stack(mode).back(); }
  const glm::dmat4& current() const { return current(mode_); }

  // What the wall loads as GL's projection matrix: the program's own when it is not a
  // perspective one; otherwise wallClipFromAppEye (the wall's clipFromTracker for the eye,
  // times the program-eye to tracker mapping).
  glm::dmat4 projectionForWall(const glm::dmat4& wall_clip_from_app_eye) const;
  ProjectionKind projectionKind() const {
    return classifyProjection(current(MatrixMode::kProjection));
  }

  uint64_t stackErrors() const { return stack_errors_; }

 private:
  std::vector<glm::dmat4>& stack(MatrixMode m) { return stacks_[static_cast<int>(m)]; }
  const std::vector<glm::dmat4>& stack(MatrixMode m) const { return stacks_[static_cast<int>(m)]; }
  glm::dmat4& top() { return stack(mode_).back(); }

  MatrixMode mode_ = MatrixMode::kModelView;
  std::vector<glm::dmat4> stacks_[3];
  uint64_t stack_errors_ = 0;
};

// The program's eye space mapped into tracker space: its camera sits at the CAVE's origin
// (plus world_origin, in tracker metres) and `world_scale` program units make a metre.
glm::dmat4 trackerFromAppEye(const glm::dvec3& world_origin, double world_scale);

}  // namespace glcave::slave
