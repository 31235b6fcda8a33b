#include "avatar/ik.h"

#include <algorithm>
#include <cmath>

namespace glcave::avatar {

namespace {
glm::vec3 anyPerpendicular(const glm::vec3& v) {
  const glm::vec3 a = std::fabs(v.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(v, a));
}
glm::vec3 perpendicularPart(const glm::vec3& v, const glm::vec3& unit) {
  return v - glm::dot(v, unit) * unit;
}
}  // namespace

glm::quat rotationBetween(const glm::vec3& a_in, const glm::vec3& b_in,
                          const glm::vec3& fallback_axis) {
  const float la = glm::length(a_in), lb = glm::length(b_in);
  if (la < 1e-12f || lb < 1e-12f) return glm::quat(1, 0, 0, 0);
  const glm::vec3 a = a_in / la, b = b_in / lb;
  const float c = glm::dot(a, b);
  if (c < -1 + 1e-6f) {
    glm::vec3 axis = perpendicularPart(fallback_axis, a);
    axis = glm::length(axis) > 1e-6f ? glm::normalize(axis) : anyPerpendicular(a);
    return glm::angleAxis(static_cast<float>(M_PI), axis);
  }
  const glm::vec3 x = glm::cross(a, b);
  return glm::normalize(glm::quat(1 + c, x.x, x.y, x.z));
}

TwoBoneIk::Result TwoBoneIk::solve(const glm::vec3& root, const glm::vec3& mid,
                                   const glm::vec3& end, const glm::vec3& target,
                                   const glm::vec3& pole) {
  Result r;
  const float l1 = glm::length(mid - root), l2 = glm::length(end - mid);
  const float reach = l1 + l2, tiny = 1e-6f * std::max(reach, 1e-6f);
  const glm::vec3 to = target - root;
  const float dist = glm::length(to);

  // Direction to the target; at the shoulder, the last one (or where the hand points now).
  glm::vec3 dir;
  if (dist > 1e-4f * reach) {
    dir = to / dist;
  } else if (have_last_) {
    dir = last_dir_;
  } else {
    const glm::vec3 h = end - root, e = mid - root;
    dir = glm::length(h) > tiny   ? glm::normalize(h)
          : glm::length(e) > tiny ? glm::normalize(e)
                                  : glm::vec3(1, 0, 0);
  }

  // Bend direction: the pole's part perpendicular to dir; where the pole nears dir it fades
  // into the last bend (sine below 0.1), then into the current elbow's side.
  glm::vec3 fallback = have_last_ ? perpendicularPart(last_bend_, dir) : glm::vec3(0);
  if (glm::length(fallback) < 1e-3f) fallback = perpendicularPart(mid - root, dir);
  fallback = glm::length(fallback) > tiny ? glm::normalize(fallback) : anyPerpendicular(dir);
  const float pole_len = glm::length(pole);
  glm::vec3 bend = fallback;
  if (pole_len > 0) {
    const glm::vec3 pp = perpendicularPart(pole, dir) / pole_len;
    const float s = glm::length(pp);  // sine of the angle between pole and dir
    if (s >= 0.1f) {
      bend = pp / s;
    } else if (s > 0) {
      const glm::vec3 mix = (s / 0.1f) * (pp / s) + (1 - s / 0.1f) * fallback;
      if (glm::length(mix) > 1e-3f) bend = glm::normalize(mix);
    }
  }

  // Law of cosines on the clamped distance.
  const float lo = std::fabs(l1 - l2);
  r.reachable = dist >= lo - 1e-6f * reach && dist <= reach + 1e-6f * reach;
  const float d = std::max(std::clamp(dist, lo, reach), tiny);
  const float cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.f, 1.f);
  const float sin_a = std::sqrt(std::max(0.f, 1 - cos_a * cos_a));
  r.mid = root + l1 * (cos_a * dir + sin_a * bend);
  r.end = root + d * dir;

  r.root_delta = rotationBetween(mid - root, r.mid - root, glm::cross(dir, bend));
  const glm::vec3 forearm = r.root_delta * (end - mid);
  r.mid_delta = rotationBetween(forearm, r.end - r.mid, glm::cross(dir, bend));

  have_last_ = true;
  last_dir_ = dir;
  last_bend_ = bend;
  return r;
}

}  // namespace glcave::avatar
