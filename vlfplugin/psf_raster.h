// Parallel subfield (PSF) rasterisation: for one direction, an N x N grid of parallel rays over the
// scene's bounding sphere; every triangle is rasterised orthographically with exact integer edge
// functions and a top-left fill rule, so a shared edge with bit-identical vertices is covered by
// exactly one of its triangles. Each ray gets its crossings ordered along +dir.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vlfplugin/scene.h"

namespace glcave::vlf {

struct PsfFrame {
  glm::dvec3 dir, u, v;  // orthonormal, right-handed: u x v = dir
  glm::dvec3 center;     // bounds centre; depth 0 and ray (n/2, n/2) corner pass through it
  double half = 1.0;     // the grid covers [-half, half]^2 in (u, v)
  double spacing = 1.0;  // 2 half / n
  int n = 1;
  static PsfFrame make(const glm::dvec3& dir, const Bounds3f& bounds, int n);
  glm::dvec2 rayCenter(int i, int j) const {
    return {-half + (i + 0.5) * spacing, -half + (j + 0.5) * spacing};
  }
};

struct Crossing {
  uint32_t tri = 0;
  uint32_t surface = 0;
  double depth = 0.0;          // along dir from the frame centre
  float b1 = 0.0f, b2 = 0.0f;  // barycentric weights of the triangle's p[1], p[2] at the hit
  bool frontForward = false;   // a ray travelling along +dir meets the triangle's front side
};

struct PsfRays {
  int n = 0;
  std::vector<uint32_t> start;  // n*n + 1 offsets into hits; ray r = i + n j
  std::vector<Crossing> hits;
  size_t rayCount() const { return start.empty() ? 0 : start.size() - 1; }
};

// Subpixel bits of the fixed-point grid vertices are snapped to.
inline constexpr int kSubpixelBits = 8;

// Crossings of parallel faces closer than coplanarTolerance() along a ray (16/256 of the ray
// spacing; parallel faces nearer than that count as coplanar) are one group, ordered by the
// surface rule: rank faces by (emissive, surface id, triangle); the rank-0 face is the base and a
// face of rank r is treated as displaced r infinitesimal steps off it along the base's front normal
// (an emitter on a ceiling hangs below it; a box bottom on a floor stands on it).
double coplanarTolerance(const PsfFrame& frame);

PsfRays rasterisePsf(const Scene& scene, const PsfFrame& frame);

}  // namespace glcave::vlf
