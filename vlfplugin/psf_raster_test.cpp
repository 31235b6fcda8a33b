#include "vlfplugin/psf_raster.h"

#include <gtest/gtest.h>

#include "vlfplugin/directions.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

using testing::addBox;
using testing::addMaterial;
using testing::addQuad;
using testing::addSurface;

// A unit square in the z = 0 plane split into a jittered k x k grid of 2 k^2 triangles that share
// bit-identical vertices, plus (fan = true) extra vertices placed exactly on ray centres.
Scene splitSquare(int k, uint64_t seed) {
  Scene s;
  const uint32_t m = addMaterial(s, Color3f(0.5f));
  const uint32_t id = addSurface(s, m);
  std::vector<Point3f> v((k + 1) * (k + 1));
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      const float jx = (i > 0 && i < k) ? float((seed >> 40) % 1000) / 4000.0f / float(k) : 0.0f;
      const float jy = (j > 0 && j < k) ? float((seed >> 20) % 1000) / 4000.0f / float(k) : 0.0f;
      v[i + (k + 1) * j] =
          Point3f(float(i) / float(k) + jx - 0.5f, float(j) / float(k) + jy - 0.5f, 0.0f);
    }
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const auto at = [&](int a, int b) { return v[a + (k + 1) * b]; };
      if ((i + j) % 2)
        addQuad(s, id, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      else
        addQuad(s, id, at(i + 1, j), at(i + 1, j + 1), at(i, j + 1), at(i, j));
    }
  s.finalize();
  return s;
}

void expectCoveredOnce(const Scene& s, const PsfFrame& fr, int* inside) {
  const PsfRays rays = rasterisePsf(s, fr);
  for (int j = 0; j < fr.n; ++j)
    for (int i = 0; i < fr.n; ++i) {
      const size_t r = i + size_t(fr.n) * j;
      const uint32_t hits = rays.start[r + 1] - rays.start[r];
      ASSERT_LE(hits, 1u) << "ray " << i << "," << j << " hit twice";
      // Where the ray meets the z = 0 plane, strictly inside the square: exactly one hit.
      const glm::dvec2 c = fr.rayCenter(i, j);
      const glm::dvec3 o = fr.center + c.x * fr.u + c.y * fr.v;
      const glm::dvec3 p = o - (o.z / fr.dir.z) * fr.dir;
      // Vertices snap to 1/256 of a ray cell: stay that far (stretched by the slant) inside.
      const double margin = 2.0 * fr.spacing / 256.0 / std::abs(fr.dir.z);
      if (std::abs(p.x) < 0.5 - margin && std::abs(p.y) < 0.5 - margin) {
        EXPECT_EQ(hits, 1u) << "ray " << i << "," << j << " missed (leak)";
        ++*inside;
      }
    }
}

TEST(VlfPsfRaster, SharedEdgesCoveredExactlyOnce) {
  const Scene s = splitSquare(6, 7);
  DirectionSet ds(3);
  int inside = 0;
  for (size_t p = 0; p < ds.psfCount(); ++p) {
    if (std::abs(ds.psfDirection(p).z) < 0.2) continue;  // grazing: few rays
    expectCoveredOnce(s, PsfFrame::make(ds.psfDirection(p), s.bounds, 64), &inside);
  }
  EXPECT_GT(inside, 40000);
}

TEST(VlfPsfRaster, EdgesAndVerticesExactlyOnRayCentres) {
  // Axis-aligned direction with the grid chosen so the square's vertices and a k x k grid of
  // shared vertices fall exactly on ray centres: the fill rule alone decides.
  Scene s;
  const uint32_t m = addMaterial(s, Color3f(0.5f));
  const uint32_t id = addSurface(s, m);
  const int k = 4;
  // Bounds diagonal d gives half = d/2 (1+1e-6); use a frame and put vertices at its ray centres.
  addQuad(s, id, {-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f},
          {-0.5f, 0.5f, 0.0f});
  s.finalize();
  PsfFrame fr = PsfFrame::make(glm::dvec3(0, 0, 1), s.bounds, 32);
  fr.half = 1.0;  // spacing 1/16: ray centres at odd multiples of 1/32
  fr.spacing = 2.0 / fr.n;
  s.triangles.clear();
  auto onRay = [&](int i, int j) {
    const glm::dvec2 c = fr.rayCenter(i, j);
    const glm::dvec3 p = fr.center + c.x * fr.u + c.y * fr.v;
    return Point3f(p);
  };
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const int i0 = 8 + 4 * i, j0 = 8 + 4 * j;
      const Point3f c = onRay(i0 + 2, j0 + 2);  // fan of 4 triangles around a ray-centre vertex
      const Point3f q[4] = {onRay(i0, j0), onRay(i0 + 4, j0), onRay(i0 + 4, j0 + 4),
                            onRay(i0, j0 + 4)};
      for (int e = 0; e < 4; ++e) s.triangles.push_back(Triangle{{q[e], q[(e + 1) % 4], c}, id, m});
    }
  const PsfRays rays = rasterisePsf(s, fr);
  int covered = 0;
  for (int j = 0; j < fr.n; ++j)
    for (int i = 0; i < fr.n; ++i) {
      const uint32_t hits = rays.start[i + fr.n * j + 1] - rays.start[i + fr.n * j];
      const bool interior = i > 8 && i < 24 && j > 8 && j < 24;
      const bool boundary = (i >= 8 && i <= 24 && j >= 8 && j <= 24) && !interior;
      ASSERT_LE(hits, 1u) << i << "," << j;
      if (interior) {
        EXPECT_EQ(hits, 1u) << i << "," << j;
      }
      if (!interior && !boundary) {
        EXPECT_EQ(hits, 0u) << i << "," << j;
      }
      covered += int(hits);
    }
  // The 17 x 17 rays of the closed square minus the outer boundary rule: 16 x 16 are owned.
  EXPECT_EQ(covered, 16 * 16);
}

TEST(VlfPsfRaster, CrossingsDepthOrderedWithSides) {
  Scene s;
  addBox(s, Point3f(-1.0f), Point3f(1.0f), addMaterial(s, Color3f(0.5f)), /*inward=*/false);
  s.finalize();
  DirectionSet ds(2);
  for (size_t p = 0; p < ds.psfCount(); ++p) {
    const PsfRays rays = rasterisePsf(s, PsfFrame::make(ds.psfDirection(p), s.bounds, 24));
    for (size_t r = 0; r < rays.rayCount(); ++r) {
      const uint32_t n = rays.start[r + 1] - rays.start[r];
      ASSERT_TRUE(n == 0 || n == 2) << "convex box: in and out";
      if (n != 2) continue;
      const Crossing& in = rays.hits[rays.start[r]];
      const Crossing& out = rays.hits[rays.start[r] + 1];
      EXPECT_LE(in.depth, out.depth);
      EXPECT_TRUE(in.frontForward);    // outward normals: enter through the front
      EXPECT_FALSE(out.frontForward);  // leave through the back
    }
  }
}

// An emitter quad lying exactly on the ceiling of a room (same plane, bit-identical y): seen
// from below the emitter comes first, from above the ceiling, whatever the triangle order.
void checkEmitterOnCeiling(bool emitterFirstInList) {
  Scene s;
  const uint32_t white = addMaterial(s, Color3f(0.7f));
  const uint32_t light = addMaterial(s, Color3f(0.7f), Color3f(10.0f));
  auto addEmitter = [&] {
    const uint32_t id = addSurface(s, light);
    // Normal down (-y): counter-clockwise seen from below.
    addQuad(s, id, {-0.3f, 1.0f, -0.3f}, {0.3f, 1.0f, -0.3f}, {0.3f, 1.0f, 0.3f},
            {-0.3f, 1.0f, 0.3f});
  };
  if (emitterFirstInList) addEmitter();
  addBox(s, Point3f(-1.0f), Point3f(1.0f), white, /*inward=*/true);
  if (!emitterFirstInList) addEmitter();
  s.finalize();
  ASSERT_LT(s.triangles[emitterFirstInList ? 0 : s.triangles.size() - 1].normal().y, -0.99f);
  DirectionSet ds(2);
  int checked = 0;
  for (size_t p = 0; p < ds.psfCount(); ++p) {
    const glm::dvec3 d = ds.psfDirection(p);
    if (std::abs(d.y) < 0.1) continue;
    const PsfRays rays = rasterisePsf(s, PsfFrame::make(d, s.bounds, 32));
    for (size_t r = 0; r < rays.rayCount(); ++r) {
      int emitterAt = -1, ceilingAt = -1;
      for (uint32_t k = rays.start[r]; k < rays.start[r + 1]; ++k) {
        const Triangle& t = s.triangles[rays.hits[k].tri];
        if (s.materialOf(t).emissive())
          emitterAt = int(k);
        else if (t.p[0].y == 1.0f && t.p[1].y == 1.0f && t.p[2].y == 1.0f)
          ceilingAt = int(k);
      }
      if (emitterAt < 0 || ceilingAt < 0) continue;
      ++checked;
      EXPECT_EQ(std::abs(emitterAt - ceilingAt), 1);
      if (d.y > 0) {
        EXPECT_LT(emitterAt, ceilingAt) << "going up: the emitter first";
      } else {
        EXPECT_GT(emitterAt, ceilingAt) << "going down: the ceiling first";
      }
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(VlfPsfRaster, EmitterOnCeilingOrderedBySurfaceRule) {
  checkEmitterOnCeiling(false);
  checkEmitterOnCeiling(true);
}

}  // namespace
}  // namespace glcave::vlf
