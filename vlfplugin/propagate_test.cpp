#include "vlfplugin/propagate.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

using testing::addBox;
using testing::addMaterial;
using testing::addQuad;
using testing::addSurface;

struct Baked {
  TexelLayout layout;
  LightField field;
  Propagation result;
};

Baked bakeScene(const Scene& s, int frequency, int resolution, PropagateOptions opt) {
  Baked b;
  DirectionSet dirs(frequency);
  const float spacing = s.bounds.diagonal() / float(resolution);
  b.layout = TexelLayout::make(s, 3.0f * spacing);
  b.field = buildLightField(s, dirs, b.layout, resolution, 2);
  opt.threads = 2;
  b.result = propagate(s, dirs, b.layout, b.field, opt);
  return b;
}

// Closed box, every inner face emitting Le with albedo rho, and an emitting occluder inside:
// the exact radiance everywhere inside is Le / (1 - rho), irradiance pi Le / (1 - rho).
TEST(VlfPropagate, WhiteFurnaceConvergesToLeOverOneMinusRho) {
  const float Le = 2.0f, rho = 0.6f;
  Scene s;
  const uint32_t m = addMaterial(s, Color3f(rho), Color3f(Le));
  addBox(s, Point3f(-1.0f), Point3f(1.0f), m, /*inward=*/true);
  addBox(s, Point3f(-0.3f, -1.0f, -0.2f), Point3f(0.4f, 0.1f, 0.3f), m, /*inward=*/false);
  s.finalize();
  PropagateOptions opt;
  opt.iterations = 40;  // rho^40 ~ 1e-9
  const Baked b = bakeScene(s, 3, 48, opt);
  const double expectL = Le / (1.0 - rho);
  double worst = 0.0, worstBack = 0.0;
  int inner = 0, leaking = 0, off = 0;
  for (uint32_t x = 0; x < b.layout.count; ++x) {
    if (b.field.crossingsPerTexel[x] == 0) continue;
    const uint32_t tri = b.layout.triangleOfTexel(x);
    (void)tri;
    const double E = b.result.irradiance[6 * x];
    const double L = Le + rho * E / std::numbers::pi;
    const double err = std::abs(L - expectL) / expectL;
    worst = std::max(worst, err);
    if (err > 1e-4) ++off;
    ++inner;
    // Back sides face outside (or the sealed inside of the occluder): dark, except where a ray
    // passes exactly through an edge junction (floor meets occluder side) and the equal-depth
    // order of the two non-parallel faces is arbitrary: one crossing of the texel's ~60-100.
    const double back = b.result.irradiance[6 * x + 3];
    if (back > 0.0) ++leaking;
    worstBack = std::max(worstBack, back / E);
  }
  EXPECT_GT(inner, 500);
  // Texels away from edge junctions (a misordered crossing there) are exact to float rounding.
  EXPECT_LT(worst, 1.5e-2) << "L = " << expectL;
  EXPECT_LT(off, inner / 40);  // 24 of 1400 measured
  EXPECT_LT(worstBack, 0.02);
  EXPECT_LT(leaking, inner / 50);
  std::printf(
      "furnace: %d texels, worst |L - Le/(1-rho)| / L = %.2e, %d off by > 1e-4; %d back sides "
      "lit, worst %.3f\n",
      inner, worst, off, leaking, worstBack);
  RecordProperty("furnace_worst_relative_error", std::to_string(worst));
}

Scene closedRoomWithLight(float rhoWalls, float rhoBox) {
  Scene s;
  const uint32_t walls = addMaterial(s, Color3f(rhoWalls));
  const uint32_t box = addMaterial(s, Color3f(rhoBox));
  const uint32_t light = addMaterial(s, Color3f(rhoWalls), Color3f(10.0f, 8.0f, 6.0f));
  addBox(s, Point3f(-1.0f), Point3f(1.0f), walls, /*inward=*/true);
  addBox(s, Point3f(-0.5f, -1.0f, -0.4f), Point3f(0.2f, 0.2f, 0.3f), box, /*inward=*/false);
  const uint32_t id = addSurface(s, light);
  addQuad(s, id, {-0.25f, 1.0f, -0.25f}, {0.25f, 1.0f, -0.25f}, {0.25f, 1.0f, 0.25f},
          {-0.25f, 1.0f, 0.25f});  // lies exactly on the ceiling, facing down
  s.finalize();
  return s;
}

TEST(VlfPropagate, ClosedSceneAbsorbsWhatItEmits) {
  const Scene s = closedRoomWithLight(0.5f, 0.8f);
  PropagateOptions opt;
  opt.iterations = 60;
  opt.relativeResidualStop = 1e-7;
  const Baked b = bakeScene(s, 8, 96, opt);
  const auto& r = b.result;
  EXPECT_LT(r.iterations, 60);
  const double balance = (r.absorbed + r.pending) / r.emitted;
  EXPECT_NEAR(balance, 1.0, 0.02) << "emitted " << r.emitted << " absorbed " << r.absorbed;
  std::printf("closed room: %d iterations, (absorbed + pending) / emitted = %.4f\n", r.iterations,
              balance);
  RecordProperty("absorbed_over_emitted", std::to_string(balance));
}

// Per-texel albedo (an 8 x 8 checker of 0.3 and 1.0 times Kd on the walls, UVs from the
// positions): every texel reflects its own albedo and the power balance still closes; the walls
// absorb more than with the checker's bright value everywhere and less than with its dark one.
TEST(VlfPropagate, ClosedSceneWithTexturedAlbedoAbsorbsWhatItEmits) {
  Scene s = closedRoomWithLight(0.8f, 0.8f);
  Texture t;
  t.width = t.height = 8;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float c = (x + y) % 2 ? 0.3f : 1.0f;
      t.rgb.insert(t.rgb.end(), {c, c, c});
    }
  s.textures.push_back(t);
  s.materials[0].albedoTexture = 0;  // the walls
  for (Triangle& tri : s.triangles)
    for (int k = 0; k < 3; ++k)
      tri.uvAlbedo[k] = glm::vec2(tri.p[k].x + tri.p[k].z, tri.p[k].y + tri.p[k].z) * 0.5f;
  PropagateOptions opt;
  opt.iterations = 60;
  opt.relativeResidualStop = 1e-7;
  const Baked b = bakeScene(s, 8, 96, opt);
  const auto& r = b.result;
  const double balance = (r.absorbed + r.pending) / r.emitted;
  EXPECT_NEAR(balance, 1.0, 0.02) << "emitted " << r.emitted << " absorbed " << r.absorbed;
  // The walls' texels take both checker values.
  const std::vector<float> kd = texelAlbedo(s, b.layout);
  float lo = 1.0f, hi = 0.0f;
  for (uint32_t x = 0; x < b.layout.count; ++x)
    if (s.materialOf(s.triangles[b.layout.triangleOfTexel(x)]).albedoTexture == 0)
      lo = std::min(lo, kd[3 * size_t(x)]), hi = std::max(hi, kd[3 * size_t(x)]);
  EXPECT_LT(lo, 0.8f * 0.4f);
  EXPECT_GT(hi, 0.8f * 0.9f);
  // Total received power lies between the uniformly dark and uniformly bright rooms'.
  double received = 0.0, dark = 0.0, bright = 0.0;
  for (double v : r.received) received += v;
  for (double v : bakeScene(closedRoomWithLight(0.8f * 0.3f, 0.8f), 8, 96, opt).result.received)
    dark += v;
  for (double v : bakeScene(closedRoomWithLight(0.8f, 0.8f), 8, 96, opt).result.received)
    bright += v;
  EXPECT_GT(received, 1.05 * dark);
  EXPECT_LT(received, 0.95 * bright);
  std::printf(
      "textured closed room: %d iterations, (absorbed + pending) / emitted = %.4f, wall texel "
      "albedo %.3f..%.3f, received %.2f (dark walls %.2f, bright %.2f)\n",
      r.iterations, balance, lo, hi, received, dark, bright);
}

TEST(VlfPropagate, ResidualFallsByRhoPerIteration) {
  const float rho = 0.7f;
  const Scene s = closedRoomWithLight(rho, rho);
  PropagateOptions opt;
  opt.iterations = 12;
  const Baked b = bakeScene(s, 4, 48, opt);
  const auto& rec = b.result.received;
  ASSERT_EQ(rec.size(), 12u);
  for (size_t k = 2; k < rec.size(); ++k) EXPECT_NEAR(rec[k] / rec[k - 1], rho, 0.01) << k;
  std::printf("residual ratios (rho %.2f):", rho);
  for (size_t k = 1; k < rec.size(); ++k) std::printf(" %.4f", rec[k] / rec[k - 1]);
  std::printf("\n");
}

TEST(VlfPropagate, Float32AccumulationMatchesDouble) {
  const Scene s = closedRoomWithLight(0.5f, 0.8f);
  DirectionSet dirs(4);
  const int n = 64;
  const TexelLayout layout = TexelLayout::make(s, 4.0f * s.bounds.diagonal() / float(n));
  const LightField lf = buildLightField(s, dirs, layout, n, 2);
  PropagateOptions opt;
  opt.iterations = 20;
  opt.threads = 2;
  const Propagation f = propagate(s, dirs, layout, lf, opt);
  opt.accumulation = Accumulation::Float64;
  const Propagation d = propagate(s, dirs, layout, lf, opt);
  double worst = 0.0, maxE = 0.0;
  for (float e : d.irradiance) maxE = std::max(maxE, double(e));
  for (size_t i = 0; i < d.irradiance.size(); ++i) {
    if (d.irradiance[i] < 1e-3 * maxE) continue;
    worst = std::max(worst, std::abs(double(f.irradiance[i]) - d.irradiance[i]) / d.irradiance[i]);
  }
  EXPECT_LT(worst, 1e-5);
  std::printf("float32 vs float64 accumulation: worst relative difference %.2e\n", worst);
  RecordProperty("float_vs_double_worst_relative", std::to_string(worst));
}

TEST(VlfPropagate, TexelLayoutCoversEachTriangle) {
  Scene s;
  const uint32_t m = addMaterial(s, Color3f(0.5f));
  addQuad(s, addSurface(s, m), {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  s.finalize();
  const TexelLayout L = TexelLayout::make(s, 0.25f);
  ASSERT_EQ(L.res[0], 4u);  // ceil(sqrt(2 * 0.5) / 0.25)
  // Every cell of a fine barycentric grid maps into the triangle's T^2 texels, all used.
  std::vector<int> used(L.count, 0);
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i + j < 200; ++i)
      ++used.at(L.texelOf(0, (float(i) + 0.3f) / 200.0f, (float(j) + 0.3f) / 200.0f));
  for (uint32_t x = 0; x < L.res[0] * L.res[0]; ++x) EXPECT_GT(used[x], 0) << x;
}

}  // namespace
}  // namespace glcave::vlf
