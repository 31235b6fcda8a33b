// Rigid bodies for scripted scenes (issue 8: the library's falling books): a Bullet discrete
// dynamics world of boxes, static (mass 0) or dynamic, stepped at a fixed internal rate so a
// scene's result does not depend on its frame times' jitter more than Bullet's interpolation.
// Units: metres, kilograms, seconds; y up, gravity -9.81 by default.
#pragma once

#include <memory>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace glcave::physics {

struct BoxDesc {
  glm::vec3 halfExtents{0.5f};
  float mass = 1.0f;  // 0: static (never moves)
  glm::vec3 position{0.0f};
  glm::quat rotation{1, 0, 0, 0};
  float friction = 0.6f;
  float restitution = 0.1f;
};

class RigidWorld {
 public:
  explicit RigidWorld(glm::vec3 gravity = {0.0f, -9.81f, 0.0f});
  ~RigidWorld();
  RigidWorld(const RigidWorld&) = delete;
  RigidWorld& operator=(const RigidWorld&) = delete;

  // The new body's id (0, 1, ...), or -1 with a one-line *error (a half extent not finite or
  // <= 0, a negative or non-finite mass, a zero quaternion).
  int addBox(const BoxDesc& desc, std::string* error);
  // Sets a dynamic body's velocities (world space; angular in rad/s) and wakes it.
  void setVelocity(int id, glm::vec3 linear, glm::vec3 angular);
  // Advances by dt seconds (0..1) in fixed sub-steps of `fixedStep` (at most 64 of them).
  void step(double dt, double fixedStep = 1.0 / 240.0);
  glm::vec3 position(int id) const;
  glm::quat rotation(int id) const;
  glm::vec3 linearVelocity(int id) const;
  bool sleeping(int id) const;
  int bodyCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glcave::physics
