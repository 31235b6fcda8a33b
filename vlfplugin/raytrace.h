// Ray queries on a VLF scene through Embree 3 (Debian libembree-dev): the CPU renderer of a
// baked VLF and the reference path tracer share it.
#pragma once

#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "vlfplugin/scene.h"

namespace glcave::vlf {

struct RayHit {
  uint32_t tri = 0;
  float b1 = 0.0f, b2 = 0.0f;  // barycentric weights of p[1], p[2]
  double t = 0.0;
};

class RayScene {
 public:
  explicit RayScene(const Scene& scene);  // throws std::runtime_error when Embree fails
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;
  // Closest hit with t in (tnear, tfar).
  bool intersect(const glm::dvec3& org, const glm::dvec3& dir, double tnear, double tfar,
                 RayHit* hit) const;
  bool occluded(const glm::dvec3& org, const glm::dvec3& dir, double tnear, double tfar) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glcave::vlf
