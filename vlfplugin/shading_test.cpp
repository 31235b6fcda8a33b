// Tests of the rendering side that need no GPU: slot blending at the extremes, the reference
// path tracer (white furnaces, direct view of an emitter), the VLF's own furnace with mirror and
// glossy materials, scale invariance, long float32 accumulation.
#include "vlfplugin/shading.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "vlfplugin/bake.h"
#include "vlfplugin/propagate.h"
#include "vlfplugin/render_cpu.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

void expectValidBlend(const SlotBlend& b, const char* what, int index) {
  double sum = 0.0;
  for (float w : b.weight) {
    ASSERT_TRUE(std::isfinite(w)) << what << " " << index;
    ASSERT_GE(w, 0.0f) << what << " " << index;
    sum += w;
  }
  EXPECT_NEAR(sum, 1.0, 1e-6) << what << " " << index;
}

TEST(VlfShading, BlendWeightsAtTheExtremes) {
  const DirectionSet dirs(8);
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  int checked = 0;
  // A view direction exactly on every direction of the set, on every spherical triangle's edge
  // midpoints, and on the hemisphere fold z = 0, against normals it is in front of.
  for (size_t i = 0; i < dirs.directions().size(); ++i) {
    const glm::dvec3 v = dirs.directions()[i];
    const SlotBlend b = blendSlots(dirs, v, v);
    expectValidBlend(b, "on a direction", int(i));
    // Exactly on a direction: one corner carries the whole weight.
    EXPECT_NEAR(*std::max_element(b.weight.begin(), b.weight.end()), 1.0f, 1e-6f) << i;
    ++checked;
  }
  for (size_t t = 0; t < dirs.triangles().size(); ++t) {
    const auto& tri = dirs.triangles()[t];
    for (int e = 0; e < 3; ++e) {
      const glm::dvec3 v =
          glm::normalize(dirs.directions()[tri[e]] + dirs.directions()[tri[(e + 1) % 3]]);
      expectValidBlend(blendSlots(dirs, v, v), "on an edge", int(t));
      ++checked;
    }
  }
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 720.0;
    const glm::dvec3 v(std::cos(a), std::sin(a), 0.0);
    expectValidBlend(blendSlots(dirs, v, v), "on the fold", k);
    expectValidBlend(blendSlots(dirs, -v, -v), "on the fold, reversed", k);
    checked += 2;
  }
  // Grazing: the view direction 1e-6 rad above the surface, random normals.
  for (int k = 0; k < 2000; ++k) {
    const glm::dvec3 n = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(g(rng), g(rng), g(rng))));
    const glm::dvec3 v = glm::normalize(t + 1e-6 * n);
    const SlotBlend b = blendSlots(dirs, v, n);
    double sum = 0.0;
    for (float w : b.weight) {
      ASSERT_TRUE(std::isfinite(w));
      ASSERT_GE(w, 0.0f);
      sum += w;
    }
    // Either some corner lies above the horizon (weights sum to 1) or none does (all 0).
    EXPECT_TRUE(std::abs(sum - 1.0) < 1e-6 || sum == 0.0) << sum;
    ++checked;
  }
  std::printf("blend weights checked for %d view directions\n", checked);
}

Scene furnaceScene(float kd, float ks, float ns, float le) {
  Scene s;
  Material m;
  m.name = "furnace";
  m.kd = Color3f(kd);
  m.ks = Color3f(ks);
  m.ns = ns;
  m.ke = Color3f(le);
  s.materials.push_back(m);
  testing::addBox(s, Point3f(-1.0f), Point3f(1.0f), 0, /*inward=*/true);
  s.finalize();
  return s;
}

Camera insideCamera(int size) {
  Camera c;
  c.eye = {0.2, -0.1, 0.3};
  c.target = {-0.6, -0.5, -1.0};
  c.up = {0, 1, 0};
  c.fovDegrees = 100.0;
  c.width = c.height = size;
  return c;
}

// Closed box, every face emitting Le with albedo rho = Kd + Ks: radiance Le / (1 - rho) in every
// direction, for diffuse, glossy and mirror reflection alike.
TEST(VlfReference, WhiteFurnacesConvergeToLeOverOneMinusRho) {
  struct Case {
    const char* name;
    float kd, ks, ns;
  } cases[] = {{"diffuse", 0.5f, 0.0f, 0.0f},
               {"glossy", 0.2f, 0.4f, 30.0f},
               {"mirror", 0.1f, 0.5f, 10000.0f}};
  for (const Case& c : cases)
    for (bool nee : {false, true}) {
      const Scene s = furnaceScene(c.kd, c.ks, c.ns, 1.0f);
      const RayScene rays(s);
      ReferenceOptions o;
      o.nextEvent = nee;
      o.samples = 1024;
      o.threads = 2;
      // Looking at the middle of a face: next-event estimation from points near an edge has the
      // area-sampling 1/d^2 tail (unbiased, but its sample mean converges slowly and from below),
      // which a first hit away from the edges avoids.
      Camera cam;
      cam.eye = {0, 0, 0.5};
      cam.target = {0, 0, -1};
      cam.fovDegrees = 20;
      cam.width = cam.height = 8;
      const ReferenceResult r = renderReference(s, rays, cam, o);
      const double expect = 1.0 / (1.0 - (c.kd + c.ks));
      double worst = 0.0, meanErr = 0.0, se = 0.0;
      // Grey scene: the three channels are the same numbers; use the red one.
      for (size_t i = 0; i < r.mean.rgb.size(); i += 3) {
        const double err = r.mean.rgb[i] - expect;
        meanErr += err;
        se += double(r.standardError.rgb[i]) * r.standardError.rgb[i];
        worst = std::max(worst, std::abs(err) / expect);
      }
      const double n = double(r.mean.rgb.size() / 3);
      meanErr /= n;
      const double seOfMean = std::sqrt(se) / n;
      // Without next-event estimation the estimator is bounded here: tight. With it, the
      // 1/d^2 tail near edges (second and later vertices) leaves the sample mean a little low.
      EXPECT_LT(std::abs(meanErr), (nee ? 0.02 : 0.01) * expect) << c.name << " nee " << nee;
      EXPECT_LT(worst, nee ? 0.35 : 0.08) << c.name << " nee " << nee;
      if (!nee) {
        EXPECT_LT(std::abs(meanErr), 4.0 * seOfMean) << c.name;
      }
      std::printf(
          "reference furnace %s, next-event %s: expect %.4f, mean error %.2e (standard error of "
          "the mean %.1e), worst pixel %.2f%%\n",
          c.name, nee ? "on" : "off", expect, meanErr, seOfMean, 100.0 * worst);
    }
}

TEST(VlfReference, EmitterSeenDirectlyIsExact) {
  Scene s;
  const uint32_t m = testing::addMaterial(s, Color3f(0.0f), Color3f(3.0f, 2.0f, 1.0f));
  testing::addQuad(s, testing::addSurface(s, m), {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0});
  s.finalize();
  const RayScene rays(s);
  Camera c;
  c.eye = {0, 0, 2};
  c.target = {0, 0, 0};
  c.fovDegrees = 30;
  c.width = c.height = 8;
  ReferenceOptions o;
  o.samples = 4;
  const ReferenceResult r = renderReference(s, rays, c, o);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      EXPECT_FLOAT_EQ(r.mean.at(x, y)[0], 3.0f);
      EXPECT_FLOAT_EQ(r.mean.at(x, y)[2], 1.0f);
      EXPECT_EQ(r.standardError.at(x, y)[0], 0.0f);
    }
}

RgbImage bakeAndRender(const Scene& s, const BakeOptions& o, const Camera& c) {
  const VlfData d = bakeScene(s, o, nullptr);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  return renderVlfCpu(shading, rays, c, 2);
}

// The VLF's own furnace with mirror and glossy (and diffuse) reflection: the radiance tiles and
// the diffuse atlas together give Le / (1 - rho) in every pixel.
TEST(VlfShading, FurnaceWithMirrorAndGlossyTiles) {
  for (float ns : {30.0f, 10000.0f}) {
    const Scene s = furnaceScene(0.3f, 0.3f, ns, 1.0f);
    BakeOptions o;
    o.frequency = 4;
    o.resolution = 48;
    o.iterations = 30;
    o.threads = 2;
    const RgbImage im = bakeAndRender(s, o, insideCamera(32));
    double worst = 0.0;
    for (float v : im.rgb) worst = std::max(worst, std::abs(v - 2.5) / 2.5);
    EXPECT_LT(worst, 0.03) << "Ns " << ns;
    std::printf("VLF furnace Ns %.0f: worst |L - 2.5| / 2.5 = %.2e\n", ns, worst);
  }
}

// Exact direct light: in a closed box where every face emits Le, the direct irradiance is pi Le
// on every inner side, and the bake with only indirect light through the VLF still converges to
// the furnace radiance.
TEST(VlfShading, ExactDirectLightInAFurnace) {
  const Scene s = furnaceScene(0.5f, 0.0f, 0.0f, 1.0f);
  const TexelLayout layout = TexelLayout::make(s, 0.25f);
  const std::vector<float> E = directIrradiance(s, layout, 64, 2);
  double sum = 0.0, back = 0.0;
  for (uint32_t x = 0; x < layout.count; ++x) sum += E[6 * x], back += E[6 * x + 3];
  const double mean = sum / layout.count, pi = 3.14159265358979323846;
  EXPECT_NEAR(mean, pi, 0.005 * pi);
  EXPECT_EQ(back, 0.0);  // the outside of the box sees no emitter
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 30;
  o.threads = 2;
  o.exactDirect = true;
  o.directSamples = 64;
  const RgbImage im = bakeAndRender(s, o, insideCamera(16));
  double avg = 0.0;
  for (float v : im.rgb) avg += v;
  avg /= double(im.rgb.size());
  EXPECT_NEAR(avg, 2.0, 0.02);
  std::printf("exact direct: mean E %.4f (pi %.4f); furnace mean radiance %.4f (2)\n", mean, pi,
              avg);
}

Scene scaled(const Scene& in, float k) {
  Scene s = in;
  for (Triangle& t : s.triangles)
    for (Point3f& p : t.p) p *= k;
  s.finalize();
  return s;
}

TEST(VlfShading, ScaledSceneGivesTheSameImage) {
  std::string error;
  auto cornell = loadObj(GLCAVE_CORNELL_OBJ, &error);
  if (!cornell) GTEST_SKIP() << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 8;
  o.threads = 2;
  Camera c;
  c.width = c.height = 64;
  const RgbImage base = bakeAndRender(*cornell, o, c);
  for (float k : {1e-3f, 1e4f}) {
    Camera ck = c;
    ck.eye *= k;
    ck.target *= k;
    const RgbImage im = bakeAndRender(scaled(*cornell, k), o, ck);
    const ImageError e = compareImages(im, base);
    size_t differ = 0;
    for (size_t i = 0; i < im.rgb.size(); ++i)
      differ += std::abs(im.rgb[i] - base.rgb[i]) > 1e-3f * (base.rgb[i] + 1e-2f) ? 1 : 0;
    // Snapping is relative to the ray spacing, so the bake is the same up to float rounding;
    // a few pixels on silhouettes may pick the neighbouring texel.
    EXPECT_LT(e.rmse, 0.01 * e.meanReference) << "scale " << k;
    EXPECT_LT(differ, im.rgb.size() / 100) << "scale " << k;
    std::printf("scale %g: RMSE %.3g (mean %.3g), %zu of %zu values differ by > 0.1%%\n", k, e.rmse,
                e.meanReference, differ, im.rgb.size());
  }
}

TEST(VlfShading, Float32MatchesFloat64OverALongAccumulation) {
  // rho = 0.95: 300 iterations before the residual is ~2e-7 of the first.
  Scene s;
  const uint32_t walls = testing::addMaterial(s, Color3f(0.95f));
  const uint32_t light = testing::addMaterial(s, Color3f(0.95f), Color3f(5.0f));
  testing::addBox(s, Point3f(-1.0f), Point3f(1.0f), walls, true);
  testing::addQuad(s, testing::addSurface(s, light), {-0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, -0.3f},
                   {0.3f, 0.99f, 0.3f}, {-0.3f, 0.99f, 0.3f});
  s.finalize();
  BakeOptions o;
  o.frequency = 2;
  o.resolution = 32;
  o.iterations = 300;
  o.threads = 2;
  const VlfData f = bakeScene(s, o, nullptr);
  o.doubleAccumulation = true;
  const VlfData d = bakeScene(s, o, nullptr);
  double worst = 0.0, maxE = 0.0;
  for (float e : d.irradiance) maxE = std::max(maxE, double(e));
  for (size_t i = 0; i < d.irradiance.size(); ++i)
    if (d.irradiance[i] > 1e-3 * maxE)
      worst =
          std::max(worst, std::abs(double(f.irradiance[i]) - d.irradiance[i]) / d.irradiance[i]);
  EXPECT_LT(worst, 1e-3);
  std::printf("float32 vs float64 over 300 iterations (rho 0.95): worst relative %.2e\n", worst);
  RecordProperty("float_vs_double_300_iterations", std::to_string(worst));
}

// The halves (x < 0, x > 0) of the metal floor of testing::metalFloorScene seen from above: the
// mean VLF (CPU render) and reference radiance over the floor pixels away from x = 0.
struct MetalHalves {
  glm::dvec3 vlf[2]{}, reference[2]{}, standardError[2]{};
  int pixels[2] = {0, 0};
  bool pure = true;  // single-colour texels with none of the other colour, and no green, in the VLF
};
MetalHalves metalHalves(const Scene& s, bool textured) {
  BakeOptions o;
  o.frequency = 8;
  o.resolution = 64;
  o.iterations = 16;
  o.threads = 2;
  const VlfData d = bakeScene(s, o, nullptr);
  EXPECT_EQ(d.specular.size(), textured ? size_t{3} * d.layout.count : 0u);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  Camera cam;
  cam.eye = {0.0, 0.8, 1.9};
  cam.target = {0.0, 0.2, -0.5};
  cam.fovDegrees = 70;
  cam.width = cam.height = 64;
  const RgbImage v = renderVlfCpu(shading, rays, cam, 2);
  ReferenceOptions ro;
  ro.samples = 64;
  ro.threads = 2;
  const ReferenceResult r = renderReference(s, RayScene(s), cam, ro);
  MetalHalves m;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      RayHit h;
      const glm::dvec3 dir = cam.ray(x + 0.5, y + 0.5);
      if (!rays.intersect(cam.eye, dir, 0.0, 1e30, &h) || d.scene.triangles[h.tri].surface != 0)
        continue;
      const double hx = cam.eye.x + h.t * dir.x;
      // Texels across x = 0 blend the two colours (the exact footprint mean): the floor's
      // texels are strips of width 4 / T in x, so |x| < 0.1 + 4 / T is left out (on both scenes).
      if (std::abs(hx) < 0.1 + 4.0 / d.layout.res[0]) continue;
      const Color3f k = d.specularOf(h.tri, d.layout.texelOf(h.tri, h.b1, h.b2));
      if (textured && k.x > 0.0f && k.z > 0.0f) m.pure = false;
      const int half = hx < 0.0 ? 0 : 1;
      const float* pv = v.at(x, y);
      const float* pr = r.mean.at(x, y);
      const float* ps = r.standardError.at(x, y);
      m.vlf[half] += glm::dvec3(pv[0], pv[1], pv[2]);
      m.reference[half] += glm::dvec3(pr[0], pr[1], pr[2]);
      m.standardError[half] += glm::dvec3(ps[0] * ps[0], ps[1] * ps[1], ps[2] * ps[2]);
      ++m.pixels[half];
      if (pv[half == 0 ? 2 : 0] != 0.0f || pv[1] != 0.0f) m.pure = false;
    }
  for (int half = 0; half < 2; ++half) {
    m.vlf[half] /= std::max(m.pixels[half], 1);
    m.reference[half] /= std::max(m.pixels[half], 1);
    m.standardError[half] = glm::sqrt(m.standardError[half]) / double(std::max(m.pixels[half], 1));
    std::printf(
        "%s metal, %s half (%d floor pixels): VLF %.4f %.4f %.4f, reference %.4f %.4f "
        "%.4f (standard error %.2g %.2g)\n",
        textured ? "textured" : "untextured", half ? "right" : "left", m.pixels[half],
        m.vlf[half].x, m.vlf[half].y, m.vlf[half].z, m.reference[half].x, m.reference[half].y,
        m.reference[half].z, m.standardError[half].x, m.standardError[half].z);
  }
  return m;
}

// Textured metal (issue 6): a mirror floor whose Ks is 0.9 x a red | blue texture
// (testing::metalFloorScene) reflects the lit back wall, the ceiling and the lamp red on its left
// half and blue on its right, in the VLF (each texel's reflection scaled by its own Ks at
// propagation, so the radiance tiles carry it) and in the path-traced reference. The halves'
// means agree with the reference within 15 % (the lamp's sharp image near x = 0 left out), and
// the VLF's error on each half is its error on the untextured metal (Ks 0.45 0 0.45) within 5 %.
// The
// untextured metal's per-texel Ks is its material's, and propagating with it explicitly gives
// bit for bit the per-material result.
TEST(VlfShading, TexturedMetalReflectsPerTexelAndMatchesTheReference) {
  const Scene s = testing::metalFloorScene(true);
  ASSERT_TRUE(s.hasTexturedSpecular());
  EXPECT_EQ(s.specular(0, 0.2, 0.1), Color3f(0.9f, 0.0f, 0.0f));  // x = -2 + 4 b2 = -1.6
  EXPECT_EQ(s.specular(0, 0.1, 0.8), Color3f(0.0f, 0.0f, 0.9f));  // x = 1.2
  const MetalHalves t = metalHalves(s, true);
  const MetalHalves u = metalHalves(testing::metalFloorScene(false), false);
  EXPECT_TRUE(t.pure) << "a texel reflected with another texel's Ks";
  for (int half = 0; half < 2; ++half) {
    ASSERT_GT(t.pixels[half], 300);
    const int c = half == 0 ? 0 : 2, other = 2 - c;  // the half's colour channel, the other one
    const double ratio = t.vlf[half][c] / t.reference[half][c];
    const double untextured = u.vlf[half][c] / u.reference[half][c];
    std::printf(
        "%s half: VLF / reference %.3f textured, %.3f untextured; the other colour: "
        "VLF %.2g, reference %.2g\n",
        half ? "right" : "left", ratio, untextured, t.vlf[half][other], t.reference[half][other]);
    EXPECT_GT(t.vlf[half][c], 0.05);
    EXPECT_LT(t.reference[half][other], 1e-6);  // the reference: the other colour absent too
    EXPECT_NEAR(ratio, 1.0, 0.15);              // the reference's standard error is about 4 %
    EXPECT_NEAR(ratio / untextured, 1.0, 0.05);
  }
  // The untextured metal: per-texel Ks is the material's Ks exactly, and propagating with it
  // given per texel equals the per-material propagation bit for bit (one thread: a deterministic
  // summation order).
  const Scene un = testing::metalFloorScene(false);
  EXPECT_FALSE(un.hasTexturedSpecular());
  const DirectionSet dirs(4);
  const TexelLayout layout = TexelLayout::make(un, 0.25f, 256, 0.5f);
  const std::vector<float> ks = texelSpecular(un, layout);
  for (uint32_t tri = 0; tri < un.triangles.size(); ++tri)
    for (uint32_t x = layout.offset[tri];
         x < layout.offset[tri] + layout.res[tri] * layout.res[tri]; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(ks[3 * x + c], un.materialOf(un.triangles[tri]).ks[c]);
  const LightField field = buildLightField(un, dirs, layout, 48, 2);
  PropagateOptions po;
  po.iterations = 3;
  po.threads = 1;  // with more, the order of the per-thread partial sums may differ per run
  const Propagation a = propagate(un, dirs, layout, field, po);
  po.texelSpecular = &ks;
  const Propagation b = propagate(un, dirs, layout, field, po);
  ASSERT_FALSE(a.directional.empty());
  EXPECT_EQ(a.irradiance, b.irradiance);
  EXPECT_EQ(a.directional, b.directional);
  EXPECT_EQ(a.absorbed, b.absorbed);
}

}  // namespace
}  // namespace glcave::vlf
