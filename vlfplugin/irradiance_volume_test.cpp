// The SH irradiance volume derived from a VLF: projection on known functions, the sign
// convention, deringing, validity and leaks, the file, and the volume against the VLF's own
// gather and against the path tracer.
#include "vlfplugin/irradiance_volume.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>
#include <zlib.h>

#include "vlfplugin/bake.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 randomUnit(uint64_t& s) {
  auto u = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) * (1.0 / 9007199254740992.0);
  };
  const double z = 2.0 * u() - 1.0, phi = 2.0 * kPi * u();
  const double r = std::sqrt(1.0 - z * z);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

TEST(IrradianceSh, BasisIsOrthonormalOnTheQuadrature) {
  const SphereQuadrature q = SphereQuadrature::icosahedral(16);
  double total = 0.0;
  for (double w : q.weight) total += w;
  EXPECT_NEAR(total, 4.0 * kPi, 1e-9);
  double gram[kShCount][kShCount] = {};
  for (size_t i = 0; i < q.dirs.size(); ++i) {
    const auto y = shBasis(q.dirs[i]);
    for (int a = 0; a < kShCount; ++a)
      for (int b = 0; b < kShCount; ++b) gram[a][b] += q.weight[i] * y[a] * y[b];
  }
  for (int a = 0; a < kShCount; ++a)
    for (int b = 0; b < kShCount; ++b) EXPECT_NEAR(gram[a][b], a == b ? 1.0 : 0.0, 2e-3) << a << b;
}

TEST(IrradianceSh, ConstantRadianceGivesPiLForEveryNormal) {
  // The icosahedral set is invariant under the icosahedral rotations, which leave no harmonic of
  // bands 1..5 invariant: the quadrature integrates them to zero, so this is exact to rounding.
  for (int f : {1, 4, 8}) {
    const SphereQuadrature q = SphereQuadrature::icosahedral(f);
    const glm::dvec3 L(0.7, 1.3, 2.0);
    const ShRgb e =
        irradianceFromRadiance(projectRadiance(q, std::vector<glm::dvec3>(q.dirs.size(), L)));
    uint64_t s = 7;
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec3 E = evalIrradianceSh(e, randomUnit(s));
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(E[c] / (kPi * L[c]) - 1.0));
    }
    EXPECT_LT(worst, 1e-12) << "f = " << f;
  }
}

TEST(IrradianceSh, ClampedCosineLobe) {
  // L(w) = max(0, w.a): L_lm = A_l Y_lm(a) (its zonal coefficients are sqrt(4 pi/(2l+1)) A_l...
  // rotated), and E(n = a) = sum_l A_l^2 (2l+1)/(4 pi) = 2.078 against the exact 2 pi / 3.
  const SphereQuadrature q = SphereQuadrature::icosahedral(32);
  uint64_t s = 11;
  for (int trial = 0; trial < 3; ++trial) {
    const glm::dvec3 a = randomUnit(s);
    std::vector<glm::dvec3> L(q.dirs.size());
    for (size_t i = 0; i < q.dirs.size(); ++i)
      L[i] = glm::dvec3(std::max(0.0, glm::dot(q.dirs[i], a)));
    const ShRgb l = projectRadiance(q, L);
    const auto y = shBasis(a);
    for (int k = 0; k < kShCount; ++k)
      EXPECT_NEAR(l.c[k].x, shBandFactor(shBand(k)) * y[k], 2e-3) << "k " << k;
    const glm::dvec3 E = evalIrradianceSh(irradianceFromRadiance(l), a);
    const double sh =
        (kPi * kPi + 3.0 * 4.0 * kPi * kPi / 9.0 + 5.0 * kPi * kPi / 16.0) / (4.0 * kPi);
    EXPECT_NEAR(E.x, sh, 5e-3);
    EXPECT_NEAR(E.x / (2.0 * kPi / 3.0), 0.992, 3e-3);  // 0.8 % below the exact irradiance
  }
}

TEST(IrradianceSh, DirectionalSourceHasTheKnownClampedCosineError) {
  // A unit directional source: E(theta) = max(cos, 0) exactly; bands 0..2 give
  // 3/32 + cos/2 + 15 cos^2/32: 1.0625 facing it (+6.25 %), 0.09375 at 90 degrees and a minimum
  // of -1/24... = -0.0396 at cos = -8/15 (the ringing the clamp removes).
  const glm::dvec3 a = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  ShRgb l;
  addDirectionalSource(&l, a, glm::dvec3(1.0));
  const ShRgb e = irradianceFromRadiance(l);
  IrradianceEval raw;
  raw.clampZero = false;
  glm::dvec3 t = glm::normalize(glm::cross(a, glm::dvec3(1, 0, 0)));
  double minimum = 1e9;
  for (int i = 0; i <= 3000; ++i) {
    const double c = -1.0 + 2.0 * i / 3000.0;
    const glm::dvec3 n = c * a + std::sqrt(std::max(0.0, 1.0 - c * c)) * t;
    const double E = evalIrradianceSh(e, n, raw).x;
    EXPECT_NEAR(E, 3.0 / 32.0 + c / 2.0 + 15.0 * c * c / 32.0, 1e-12);
    minimum = std::min(minimum, E);
    EXPECT_GE(evalIrradianceSh(e, n).x, 0.0);  // clamped by default
  }
  EXPECT_NEAR(evalIrradianceSh(e, a, raw).x, 1.0625, 1e-12);
  EXPECT_NEAR(minimum, 3.0 / 32.0 - 16.0 / 120.0, 1e-6);  // -0.0396
  // Deringing windows on this worst case (a delta): negative lobes and error against max(cos, 0).
  for (ShWindow w : {ShWindow::kNone, ShWindow::kHanning, ShWindow::kLanczos}) {
    IrradianceEval how;
    how.window = w;
    how.clampZero = false;
    int negative = 0;
    double rms = 0.0, worst = 0.0;
    for (int i = 0; i <= 1000; ++i) {
      const double c = -1.0 + 2.0 * i / 1000.0;
      const glm::dvec3 n = c * a + std::sqrt(std::max(0.0, 1.0 - c * c)) * t;
      const double E = evalIrradianceSh(e, n, how).x;
      negative += E < 0.0;
      const double d = E - std::max(0.0, c);
      rms += d * d;
      worst = std::max(worst, std::abs(d));
    }
    std::printf(
        "directional source, window %s: %d of 1001 normals negative, RMS error %.4f, "
        "max %.4f (of E_max 1)\n",
        shWindowName(w), negative, std::sqrt(rms / 1001), worst);
    EXPECT_GT(negative, 0);  // no window of 3 bands removes a delta's ringing: clamping does
  }
}

TEST(IrradianceSh, SignConventionLightFromPlusX) {
  ShRgb l;
  addDirectionalSource(&l, glm::dvec3(1, 0, 0), glm::dvec3(1.0));
  const ShRgb e = irradianceFromRadiance(l);
  EXPECT_GT(l.c[3].x, 0.0);  // Y11 = 0.4886 x
  EXPECT_NEAR(l.c[1].x, 0.0, 1e-15);
  EXPECT_NEAR(l.c[2].x, 0.0, 1e-15);
  EXPECT_GT(evalIrradianceSh(e, {1, 0, 0}).x, 1.0);
  EXPECT_NEAR(evalIrradianceSh(e, {-1, 0, 0}).x, 0.0625, 1e-12);  // 2/32: band 2's ringing
  IrradianceEval raw;
  raw.clampZero = false;
  EXPECT_GT(evalIrradianceSh(e, {1, 0, 0}, raw).x, evalIrradianceSh(e, {-1, 0, 0}, raw).x + 0.9);
  // Same for +Y and +Z, each lit side brighter than its opposite.
  for (const glm::dvec3 d : {glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)}) {
    ShRgb m;
    addDirectionalSource(&m, d, glm::dvec3(1.0));
    const ShRgb em = irradianceFromRadiance(m);
    EXPECT_NEAR(evalIrradianceSh(em, d).x, 1.0625, 1e-12);
    EXPECT_NEAR(evalIrradianceSh(em, -d, raw).x, 0.0625, 1e-12);
  }
}

// A closed room emitting Le = 1 on every inner side, Kd = 0: L = 1 from every direction, so the
// volume gives E = pi everywhere in the room.
TEST(IrradianceVolume, EmissiveFurnaceGivesPiEverywhere) {
  Scene s;
  const uint32_t m = testing::addMaterial(s, Color3f(0.0f), Color3f(1.0f));
  testing::addBox(s, {-1, -1, -1}, {1, 1, 1}, m, true);
  s.finalize();
  BakeOptions o;
  o.frequency = 2;
  o.resolution = 32;
  o.iterations = 2;
  o.threads = 2;
  const VlfData d = bakeScene(s, o, nullptr);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  IrradianceVolumeOptions vo;
  vo.resolution = {4, 5, 3};
  vo.threads = 2;
  IrradianceBuildStats st;
  const IrradianceVolume v = buildIrradianceVolume(shading, rays, vo, &st);
  EXPECT_EQ(v.voxels(), 60u);
  EXPECT_EQ(v.validCount(), 60u);
  EXPECT_EQ(v.bytes(), 60u * 34 * 4);
  uint64_t seed = 3;
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 p = 0.99 * randomUnit(seed) * 0.9;
    const glm::dvec3 E = evalIrradianceVolume(v, p, randomUnit(seed));
    EXPECT_NEAR(E.x, kPi, 1e-4);
    EXPECT_NEAR(E.z, kPi, 1e-4);
  }
}

// Two closed rooms side by side, a 0.1 m thick gap between them: room B (x 1.1..2.1) lit by a
// ceiling emitter, room A (x 0..1) has no light at all, so any light in A is a leak.
Scene twoRooms() {
  Scene s;
  const uint32_t wall = testing::addMaterial(s, Color3f(0.6f));
  const uint32_t lamp = testing::addMaterial(s, Color3f(0.0f), Color3f(20.0f));
  testing::addBox(s, {0, 0, 0}, {1, 1, 1}, wall, true);
  testing::addBox(s, {1.1f, 0, 0}, {2.1f, 1, 1}, wall, true);
  // Emitter facing down, 2 cm under room B's ceiling.
  const uint32_t id = testing::addSurface(s, lamp);
  testing::addQuad(s, id, {1.4f, 0.98f, 0.3f}, {1.8f, 0.98f, 0.3f}, {1.8f, 0.98f, 0.7f},
                   {1.4f, 0.98f, 0.7f});
  s.finalize();
  return s;
}

TEST(IrradianceVolume, NoLightThroughTheWallBetweenTwoRooms) {
  const Scene scene = twoRooms();
  ASSERT_LT(scene.triangles[24].normal().y, 0.0f);  // the lamp faces down
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 6;
  o.threads = 2;
  const VlfData d = bakeScene(scene, o, nullptr);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  const glm::dvec3 nearWall(0.95, 0.5, 0.5), towardsWall(1, 0, 0);
  IrradianceVolumeOptions vo;
  vo.threads = 2;
  // x voxel 0.35 m: centres 0.875 (room A) and 1.225 (room B) around the point at x = 0.95; both
  // valid, so validity alone lets B's light in; the visibility test keeps it out.
  vo.resolution = {6, 3, 3};
  const IrradianceVolume v6 = buildIrradianceVolume(shading, rays, vo);
  EXPECT_EQ(v6.validCount(), v6.voxels());
  const glm::dvec3 leak = evalIrradianceVolume(v6, nearWall, towardsWall);
  IrradianceEval vis;
  vis.visibility = &rays;
  const glm::dvec3 sealed = evalIrradianceVolume(v6, nearWall, towardsWall, vis);
  const glm::dvec3 litB = evalIrradianceVolume(v6, {1.6, 0.5, 0.5}, {0, 1, 0}, vis);
  IrradianceEval wall;
  wall.wallTest = true;
  const glm::dvec3 walled = evalIrradianceVolume(v6, nearWall, towardsWall, wall);
  std::printf(
      "two rooms, 6x3x3: E at x 0.95 facing the wall: %.4f (validity only), %.4f "
      "(visibility test), %.4f (axis wall test); room B under the lamp %.3f\n",
      leak.x, sealed.x, walled.x, litB.x);
  EXPECT_GT(leak.x, 0.05 * litB.x);  // the leak the test guards against is real here
  EXPECT_EQ(sealed.x, 0.0);
  EXPECT_EQ(walled.x, 0.0);
  EXPECT_GT(litB.x, 1.0);
  EXPECT_NEAR(evalIrradianceVolume(v6, {1.6, 0.5, 0.5}, {0, 1, 0}, wall).x, litB.x, 1e-9);
  // Along the whole wall, on room A's side, at 200 points 1..9 cm from it: nothing from B with
  // either test.
  uint64_t seed = 5;
  for (int i = 0; i < 200; ++i) {
    const double y = 0.05 + 0.9 * double(i % 20) / 19.0, z = 0.05 + 0.9 * double(i / 20) / 9.0;
    const glm::dvec3 n = randomUnit(seed);
    const double dx = 0.01 + 0.08 * double(i % 7) / 6.0;
    EXPECT_EQ(evalIrradianceVolume(v6, {1.0 - dx, y, z}, n, wall).x, 0.0) << y << " " << z;
    EXPECT_EQ(evalIrradianceVolume(v6, {1.0 - dx, y, z}, n, vis).x, 0.0) << y << " " << z;
  }
  // x voxel 0.3 m: a centre at x 1.05 lies in the gap between the walls and sees back faces
  // only (validity 0); the point's other neighbour is in A: no leak with validity alone.
  vo.resolution = {7, 3, 3};
  const IrradianceVolume v7 = buildIrradianceVolume(shading, rays, vo);
  EXPECT_EQ(v7.validCount(), v7.voxels() - 9);  // the 3 x 3 voxels of the gap column
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(v7.validity(v7.index(3, j, k)), 0.0f);
  EXPECT_EQ(evalIrradianceVolume(v7, nearWall, towardsWall).x, 0.0);
  EXPECT_GT(evalIrradianceVolume(v7, {1.6, 0.5, 0.5}, {0, 1, 0}).x, 1.0);
}

struct CornellFixture {
  VlfData data;
  std::unique_ptr<VlfShading> shading;
  std::unique_ptr<RayScene> rays;
};

const CornellFixture& cornell() {
  static CornellFixture* f = [] {
    std::string error;
    auto scene = loadObj(GLCAVE_VLF_SCENES "/vlf_cornell_box.obj", &error);
    if (!scene) {
      ADD_FAILURE() << error;
      std::abort();
    }
    BakeOptions o;
    o.frequency = 8;
    o.resolution = 64;
    o.iterations = 10;
    o.threads = 2;
    o.exactDirect = true;
    o.directSamples = 16;
    auto* c = new CornellFixture;
    c->data = bakeScene(*scene, o, nullptr);
    c->shading = std::make_unique<VlfShading>(c->data);
    c->rays = std::make_unique<RayScene>(c->data.scene);
    return c;
  }();
  return *f;
}

TEST(IrradianceVolume, CornellVoxelsInsideTheBoxesAreInvalid) {
  const CornellFixture& c = cornell();
  IrradianceVolumeOptions vo;
  vo.resolution = {12, 12, 12};
  vo.threads = 2;
  IrradianceBuildStats st;
  const IrradianceVolume v = buildIrradianceVolume(*c.shading, *c.rays, vo, &st);
  // Every voxel whose centre is inside the short or the tall box is invalid; the room's air valid.
  size_t insideBoxes = 0, wrong = 0;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i) {
        const glm::dvec3 p = v.centre(i, j, k);
        // Is p enclosed? Count back-face hits over 6 axis rays.
        int back = 0;
        for (const glm::dvec3 d :
             {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0),
              glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1)}) {
          RayHit h;
          if (c.rays->intersect(p, d, 0.0, 1e30, &h) &&
              glm::dot(glm::dvec3(c.data.scene.triangles[h.tri].normal()), -d) < 0.0)
            ++back;
        }
        // The boxes have no bottom faces (the OBJ's duplicates dropped): the floor closes them.
        const bool enclosed = back >= 5;
        insideBoxes += enclosed;
        if (enclosed != (v.validity(v.index(i, j, k)) == 0.0f)) ++wrong;
      }
  std::printf(
      "cornell 12^3: %zu invalid voxels, %zu enclosed by the boxes, %zu disagree; build "
      "%.2f s, %llu rays\n",
      st.invalid, insideBoxes, wrong, st.seconds, (unsigned long long)st.rays);
  EXPECT_GT(insideBoxes, 20u);
  EXPECT_LE(wrong, 4u);  // centres within a few degrees of a box's edge may go either way
}

TEST(IrradianceVolume, CornellAgainstTheVlfsOwnIrradianceAt1000Points) {
  const CornellFixture& c = cornell();
  // Gather over the f = 16 icosahedral set (2562 directions): the VLF's radiance leaving the
  // surfaces hit; the bake's 642 directions (f = 8) alias the small emitter (docs/vlf.md).
  const SphereQuadrature q = SphereQuadrature::icosahedral(16);
  IrradianceEval how;  // clamp at zero, no window
  const auto pts = freeSpacePoints(*c.shading, *c.rays, q, c.data.scene.bounds, 1000, 5, 0.25, how);
  ASSERT_EQ(pts.size(), 1000u);
  double mean[2] = {0.0, 0.0};
  for (int n : {8, 16}) {
    IrradianceVolumeOptions vo;
    vo.resolution = {n, n, n};
    vo.gatherFrequency = 16;
    vo.threads = 2;
    IrradianceBuildStats st;
    const IrradianceVolume v = buildIrradianceVolume(*c.shading, *c.rays, vo, &st);
    const IrradianceError e = compareIrradiance(v, pts, how);
    IrradianceEval vis = how;
    vis.visibility = c.rays.get();
    const IrradianceError ev = compareIrradiance(v, pts, vis);
    IrradianceEval wall = how;
    wall.wallTest = true;
    const IrradianceError ew = compareIrradiance(v, pts, wall);
    std::printf(
        "cornell %d^3 (%zu KiB, %.2f s): vs the VLF's own gather at %zu points: mean %.4f "
        "p95 %.4f max %.4f, %zu negative unclamped; with the visibility test mean %.4f "
        "max %.4f; with the axis wall test mean %.4f max %.4f\n",
        n, size_t(v.bytes() / 1024), st.seconds, e.points, e.mean, e.p95, e.max, e.negative,
        ev.mean, ev.max, ew.mean, ew.max);
    mean[n == 16] = e.mean;
    // Bounds: trilinear interpolation over voxels of 1/8 and 1/16 of the room in a field lit by
    // one small emitter (measured 8^3: mean 0.17, 16^3: 0.08); the max is one point beside the
    // emitter, above the top row of voxel centres, where the clamped lookup sees the emitter
    // head-on and the point sees it edge-on (measured about 10 and 21).
    EXPECT_LT(e.mean, n == 8 ? 0.25 : 0.12);
    EXPECT_LT(e.p95, n == 8 ? 1.0 : 0.4);
  }
  EXPECT_LT(mean[1], 0.7 * mean[0]);  // finer voxels, smaller error
}

TEST(IrradianceVolume, CornellAgainstThePathTracerAt20Points) {
  const CornellFixture& c = cornell();
  IrradianceVolumeOptions vo;
  vo.resolution = {16, 16, 16};
  vo.gatherFrequency = 16;
  vo.threads = 2;
  const IrradianceVolume v = buildIrradianceVolume(*c.shading, *c.rays, vo);
  const SphereQuadrature q = SphereQuadrature::icosahedral(16);
  IrradianceEval how;
  auto pts = freeSpacePoints(*c.shading, *c.rays, q, c.data.scene.bounds, 20, 77, 0.25, how);
  ASSERT_EQ(pts.size(), 20u);
  std::vector<IrradianceErrorPoint> ref = pts;
  double meanE = 0.0;
  std::vector<ReferenceIrradiance> r(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    r[i] = referenceIrradiance(c.data.scene, *c.rays, pts[i].p, pts[i].n, 16384, 1, 100 + i, 2);
    ref[i].truth = r[i].e;
    meanE += (r[i].e.x + r[i].e.y + r[i].e.z) / 3.0;
  }
  // Noise relative as the errors are (standard error by collapsed strata).
  double noise = 0.0;
  for (const auto& x : r)
    noise = std::max(noise, (x.standardError.x + x.standardError.y + x.standardError.z) /
                                std::max(x.e.x + x.e.y + x.e.z, 0.1 * meanE / 20.0 * 3.0));
  const IrradianceError e = compareIrradiance(v, ref, how);
  // The same 20 points: the VLF's own gather against the path tracer (what the volume adds is
  // the interpolation on top of that).
  double gatherMean = 0.0, gatherMax = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double a = (pts[i].truth.x + pts[i].truth.y + pts[i].truth.z) / 3.0;
    const double b = (ref[i].truth.x + ref[i].truth.y + ref[i].truth.z) / 3.0;
    const double rel = std::abs(a - b) / std::max(b, 0.1 * meanE / 20.0);
    gatherMean += rel / 20.0;
    gatherMax = std::max(gatherMax, rel);
  }
  std::printf(
      "cornell 16^3 vs path tracer at 20 points: mean %.4f max %.4f (reference noise "
      "<= %.4f relative); direct VLF gather vs path tracer: mean %.4f max %.4f\n",
      e.mean, e.max, noise, gatherMean, gatherMax);
  EXPECT_LT(noise, 0.05);
  EXPECT_LT(e.mean, 0.15);
  EXPECT_LT(e.max, 0.5);
}

// ---- the .irv file ----

IrradianceVolume smallVolume() {
  IrradianceVolume v;
  v.n = {3, 2, 2};
  v.lo = {-1, 0, 0};
  v.hi = {1, 1, 2};
  v.gatherDirections = 162;
  v.data.resize(v.voxels() * IrradianceVolume::kFloatsPerVoxel);
  for (size_t i = 0; i < v.data.size(); ++i) v.data[i] = float(i % 29) * 0.25f;
  for (size_t k = 0; k < v.voxels(); ++k) v.data[k * 28 + 27] = k == 4 ? 0.0f : 1.0f;
  v.freeDistance.resize(v.voxels() * 6);
  for (size_t i = 0; i < v.freeDistance.size(); ++i) v.freeDistance[i] = float(i % 5) * 0.25f;
  return v;
}

std::string fileBytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(IrradianceVolumeFile, RoundTrip) {
  const IrradianceVolume v = smallVolume();
  const std::string p = ::testing::TempDir() + "rt.irv";
  std::string error;
  ASSERT_TRUE(writeIrradianceVolume(p, v, &error)) << error;
  EXPECT_EQ(fileBytes(p).size(), 88u + v.bytes() + 4u);
  auto r = readIrradianceVolume(p, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->n, v.n);
  EXPECT_EQ(r->lo, v.lo);
  EXPECT_EQ(r->hi, v.hi);
  EXPECT_EQ(r->gatherDirections, 162u);
  EXPECT_EQ(r->data, v.data);
  EXPECT_EQ(r->freeDistance, v.freeDistance);
  EXPECT_EQ(r->validCount(), v.voxels() - 1);
}

void expectBad(const std::string& name, const std::string& bytes, const std::string& what) {
  const std::string p = testing::writeTemp(name, bytes);
  std::string error;
  EXPECT_FALSE(readIrradianceVolume(p, &error)) << name;
  EXPECT_NE(error.find(p), std::string::npos) << error;
  EXPECT_NE(error.find(what), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(IrradianceVolumeFile, BadFilesGiveOneLineNamingTheFileAndTheProblem) {
  const IrradianceVolume v = smallVolume();
  const std::string p = ::testing::TempDir() + "good.irv";
  std::string error;
  ASSERT_TRUE(writeIrradianceVolume(p, v, &error));
  const std::string good = fileBytes(p);
  auto withU32 = [&](size_t at, uint32_t x) {
    std::string b = good;
    std::memcpy(b.data() + at, &x, 4);
    return b;
  };
  EXPECT_FALSE(readIrradianceVolume(::testing::TempDir() + "missing.irv", &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
  expectBad("empty.irv", "", "truncated");
  expectBad("short.irv", good.substr(0, 50), "truncated");
  expectBad("cut.irv", good.substr(0, good.size() - 9), "truncated");
  expectBad("trailing.irv", good + "xx", "trailing");
  expectBad("magic.irv", "v 0 0 0\n" + good.substr(8), "not an irradiance volume");
  expectBad("version.irv", withU32(8, 7), "version 7");
  expectBad("zero.irv", withU32(16, 0), "bad resolution 0 on axis y");
  expectBad("huge.irv", withU32(20, 5000), "bad resolution 5000");
  expectBad("grown.irv", withU32(12, 4), "payload of");  // sizes no longer match the payload
  expectBad("floats.irv", withU32(76, 28), "floats per voxel");
  std::string far = good;  // a free distance of 2 voxel edges (they are capped at 1)
  const float two = 2.0f;
  std::memcpy(far.data() + 88 + v.data.size() * 4 + 8, &two, 4);
  const uint32_t c =
      uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(far.data()), uInt(far.size() - 4)));
  std::memcpy(far.data() + far.size() - 4, &c, 4);
  expectBad("far.irv", far, "free distance out of [0, 1] in voxel 0");
  std::string flip = good;
  flip[200] = char(flip[200] ^ 0x40);
  expectBad("flip.irv", flip, "checksum mismatch");
  std::string crcFlip = good;
  crcFlip.back() = char(crcFlip.back() ^ 1);
  expectBad("crc.irv", crcFlip, "checksum mismatch");
}

}  // namespace
}  // namespace glcave::vlf
