// Tests of the rendering side that need no GPU: slot blending at the extremes, the reference
// path tracer (white furnaces, direct view of an emitter), the VLF's own furnace with mirror and
// glossy materials, scale invariance, long float32 accumulation.
#include "vlfplugin/shading.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "vlfplugin/bake.h"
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

}  // namespace
}  // namespace glcave::vlf
