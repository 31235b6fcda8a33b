// VLF direction set: an icosahedron subdivided at frequency f, projected to the unit sphere.
// 10f^2+2 directions, 20f^2 spherical triangles, 5f^2+1 bi-directional PSF directions (one per
// antipodal pair, the one in the upper hemisphere by the fold rule of psfRepresentative()).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace glcave::vlf {

struct DirectionLookup {
  std::array<uint32_t, 3> psf;   // PSF indices of the containing triangle's corners
  std::array<bool, 3> reversed;  // corner direction is the PSF direction negated
  std::array<double, 3> weight;  // barycentric weights: finite, >= 0, summing to 1
  uint32_t triangle;             // spherical triangle index
};

class DirectionSet {
 public:
  explicit DirectionSet(int frequency);

  int frequency() const { return f_; }
  const std::vector<glm::dvec3>& directions() const { return dirs_; }  // all 10f^2+2
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return tris_; }
  size_t psfCount() const { return psfDirection_.size(); }
  const glm::dvec3& psfDirection(size_t psf) const { return dirs_[psfDirection_[psf]]; }
  uint32_t psfOf(uint32_t direction) const { return psfOf_[direction]; }
  bool isReversed(uint32_t direction) const { return reversed_[direction]; }

  // The spherical triangle containing v (any length > 0): solves [d1 d2 d3] w = v with the
  // triangle's precomputed double inverse, accepts w >= 0 (up to rounding), clamps, normalises.
  DirectionLookup lookup(const glm::dvec3& v) const;

  // Of d and -d, true for the one kept as PSF direction: z > 0, or on the fold z == 0 then y > 0,
  // then x > 0.
  static bool psfRepresentative(const glm::dvec3& d);
  // Inverses of the 20 base faces' corner matrices (lookup's first step; the GPU repeats it).
  const std::vector<glm::dmat3>& baseInverses() const { return baseInverse_; }

 private:
  glm::dvec3 solve(uint32_t tri, const glm::dvec3& v) const;
  int f_;
  std::vector<glm::dvec3> dirs_;
  std::vector<std::array<uint32_t, 3>> tris_;  // 20 base faces x f^2, in face order
  std::vector<glm::dmat3> inverse_;            // per triangle: inverse of [d1 d2 d3]
  std::vector<uint32_t> psfDirection_, psfOf_;
  std::vector<bool> reversed_;
  std::array<std::array<uint32_t, 3>, 20> baseFaces_{};
  std::vector<glm::dvec3> baseVerts_;
  std::vector<glm::dmat3> baseInverse_;
};

}  // namespace glcave::vlf
