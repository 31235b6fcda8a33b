#include "vlfplugin/psf_raster.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace glcave::vlf {

PsfFrame PsfFrame::make(const glm::dvec3& dirIn, const Bounds3f& bounds, int n) {
  if (n < 1 || n > 8192) throw std::invalid_argument("PSF resolution must be in [1, 8192]");
  PsfFrame f;
  f.dir = glm::normalize(dirIn);
  const glm::dvec3 a = std::abs(f.dir.x) < 0.6   ? glm::dvec3(1, 0, 0)
                       : std::abs(f.dir.y) < 0.6 ? glm::dvec3(0, 1, 0)
                                                 : glm::dvec3(0, 0, 1);
  f.u = glm::normalize(glm::cross(a, f.dir));
  f.v = glm::cross(f.dir, f.u);
  f.center = glm::dvec3(bounds.center());
  // Bounding sphere, padded so every projected vertex lies strictly inside the grid.
  f.half = std::max(0.5 * static_cast<double>(bounds.diagonal()), 1e-30) * (1.0 + 1e-6);
  f.n = n;
  f.spacing = 2.0 * f.half / n;
  return f;
}

double coplanarTolerance(const PsfFrame& frame) {
  // Snapping moves a vertex by at most half a subpixel per axis; at slope tan(theta) <= 16 that
  // is a depth error below 16 subpixels.
  return 16.0 * frame.spacing / static_cast<double>(1 << kSubpixelBits);
}

namespace {

struct Raw {
  uint32_t ray;
  Crossing c;
};

inline int64_t edge(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

// Top-left rule for a counter-clockwise triangle: an edge's zero set is included iff the edge
// direction is in the closed-open half plane {dy > 0} U {dy == 0, dx < 0}. The two triangles of a
// shared edge see it in opposite directions, so exactly one includes it.
inline bool ownsEdge(int64_t dx, int64_t dy) {
  return dy > 0 || (dy == 0 && dx < 0);
}

}  // namespace

PsfRays rasterisePsf(const Scene& scene, const PsfFrame& fr) {
  const int n = fr.n;
  const double toFixed = static_cast<double>(1 << kSubpixelBits) / fr.spacing;
  const int64_t half = int64_t{1} << (kSubpixelBits - 1);
  const int64_t one = int64_t{1} << kSubpixelBits;
  std::vector<Raw> raw;
  raw.reserve(scene.triangles.size() * 4);
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Triangle& tri = scene.triangles[t];
    int64_t X[3], Y[3];
    double Z[3];
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 p = glm::dvec3(tri.p[k]) - fr.center;
      X[k] = std::llround((glm::dot(p, fr.u) + fr.half) * toFixed);
      Y[k] = std::llround((glm::dot(p, fr.v) + fr.half) * toFixed);
      Z[k] = glm::dot(p, fr.dir);
    }
    int idx[3] = {0, 1, 2};
    int64_t area = edge(X[0], Y[0], X[1], Y[1], X[2], Y[2]);
    if (area == 0) continue;  // edge-on in this direction: covers no ray
    if (area < 0) {
      std::swap(idx[1], idx[2]);
      area = -area;
    }
    const int64_t ax = X[idx[0]], ay = Y[idx[0]], bx = X[idx[1]], by = Y[idx[1]], cx = X[idx[2]],
                  cy = Y[idx[2]];
    const bool own0 = ownsEdge(cx - bx, cy - by);  // edge b->c, weight of a
    const bool own1 = ownsEdge(ax - cx, ay - cy);  // edge c->a, weight of b
    const bool own2 = ownsEdge(bx - ax, by - ay);  // edge a->b, weight of c
    const int64_t minX = std::min({ax, bx, cx}), maxX = std::max({ax, bx, cx});
    const int64_t minY = std::min({ay, by, cy}), maxY = std::max({ay, by, cy});
    auto firstRay = [&](int64_t lo) {
      return static_cast<int>(std::max<int64_t>(0, (lo - half + one - 1) / one));
    };
    auto lastRay = [&](int64_t hi) {
      return static_cast<int>(std::min<int64_t>(n - 1, (hi - half) / one));
    };
    // Depth is interpolated over the snapped triangle (exact vertex depths, integer weights), so
    // depth order agrees with coverage along shared edges (a closed mesh stays closed). Coplanar
    // faces then differ in depth by up to the snap error times the slope: coplanarTolerance().
    const glm::dvec3 p0(tri.p[0]);
    const glm::dvec3 nrm = glm::cross(glm::dvec3(tri.p[1]) - p0, glm::dvec3(tri.p[2]) - p0);
    const bool frontForward = glm::dot(nrm, fr.dir) < 0.0;
    const double inv = 1.0 / static_cast<double>(area);
    for (int j = firstRay(minY); j <= lastRay(maxY); ++j) {
      const int64_t py = int64_t{j} * one + half;
      for (int i = firstRay(minX); i <= lastRay(maxX); ++i) {
        const int64_t px = int64_t{i} * one + half;
        const int64_t w0 = edge(bx, by, cx, cy, px, py);
        const int64_t w1 = edge(cx, cy, ax, ay, px, py);
        const int64_t w2 = edge(ax, ay, bx, by, px, py);
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        if ((w0 == 0 && !own0) || (w1 == 0 && !own1) || (w2 == 0 && !own2)) continue;
        double w[3];
        w[idx[0]] = static_cast<double>(w0) * inv;
        w[idx[1]] = static_cast<double>(w1) * inv;
        w[idx[2]] = static_cast<double>(w2) * inv;
        Raw r;
        r.ray = static_cast<uint32_t>(i + n * j);
        r.c.tri = t;
        r.c.surface = tri.surface;
        r.c.depth = w[0] * Z[0] + w[1] * Z[1] + w[2] * Z[2];
        r.c.b1 = static_cast<float>(w[1]);
        r.c.b2 = static_cast<float>(w[2]);
        r.c.frontForward = frontForward;
        raw.push_back(r);
      }
    }
  }

  PsfRays out;
  out.n = n;
  const size_t rays = static_cast<size_t>(n) * static_cast<size_t>(n);
  out.start.assign(rays + 1, 0);
  for (const Raw& r : raw) ++out.start[r.ray + 1];
  for (size_t r = 0; r < rays; ++r) out.start[r + 1] += out.start[r];
  out.hits.resize(raw.size());
  {
    std::vector<uint32_t> cursor(out.start.begin(), out.start.end() - 1);
    for (const Raw& r : raw) out.hits[cursor[r.ray]++] = r.c;
  }

  const double tol = coplanarTolerance(fr);
  std::vector<Vector3f> normals;
  normals.reserve(scene.triangles.size());
  for (const Triangle& t : scene.triangles) normals.push_back(t.normal());
  auto priorityLess = [&](const Crossing& a, const Crossing& b) {
    const bool ea = scene.materialOf(scene.triangles[a.tri]).emissive();
    const bool eb = scene.materialOf(scene.triangles[b.tri]).emissive();
    if (ea != eb) return eb;
    if (a.surface != b.surface) return a.surface < b.surface;
    return a.tri < b.tri;
  };
  std::vector<std::pair<int, Crossing>> group;
  for (size_t r = 0; r < rays; ++r) {
    auto* begin = out.hits.data() + out.start[r];
    auto* end = out.hits.data() + out.start[r + 1];
    if (end - begin < 2) continue;
    std::sort(begin, end, [](const Crossing& a, const Crossing& b) {
      return a.depth < b.depth || (a.depth == b.depth && a.tri < b.tri);
    });
    for (auto* g = begin; g < end;) {
      auto* ge = g + 1;
      // Only parallel faces form a coplanar group; a non-parallel face meeting the ray at the
      // same depth (a junction) keeps its depth order.
      while (ge < end && ge->depth - (ge - 1)->depth <= tol &&
             std::abs(glm::dot(normals[g->tri], normals[ge->tri])) > 1.0f - 1e-6f)
        ++ge;
      if (ge - g > 1) {
        // Rank by priority; the rank-0 face is the base and a face of rank k sits k
        // infinitesimal steps off it along the base's front normal: depth offset
        // k * sign(n_base . dir), i.e. -k when the ray meets the base's front side.
        std::sort(g, ge, priorityLess);
        const int side = g->frontForward ? -1 : 1;
        group.clear();
        for (auto* c = g; c < ge; ++c) group.emplace_back(side * static_cast<int>(c - g), *c);
        std::stable_sort(group.begin(), group.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        for (size_t k = 0; k < group.size(); ++k) g[k] = group[k].second;
      }
      g = ge;
    }
  }
  return out;
}

}  // namespace glcave::vlf
