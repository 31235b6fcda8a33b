// Soft shadows of dynamic objects (dynamic_shadow.h) in a baked VLF, drawn into a caller's
// framebuffer after GlVlfRenderer::draw (headless EGL, llvmpipe).
#include <algorithm>
#include <cstdio>
#include <vector>

#include "vlfplugin/gltest/dynamic_test_util.h"

namespace glcave::vlf {
namespace {

using testing::Rig;
using testing::srgbDecode;

constexpr float kLightY = 2.49f, kLightHalf = 0.25f;  // a 0.5 m square emitter facing down
constexpr float kRoomHalf = 2.0f, kRoomH = 2.5f;

// A closed room (Kd 0.5), a square ceiling light, and a static table top (x 0.6..1.9,
// z -0.5..0.5, y = 1) that puts the floor around (1.5, 0, 0) in full static shadow.
Scene shadowRoom() {
  Scene s;
  const uint32_t white = testing::addMaterial(s, Color3f(0.5f));
  testing::addBox(s, Point3f(-kRoomHalf, 0.0f, -kRoomHalf), Point3f(kRoomHalf, kRoomH, kRoomHalf),
                  white, true);
  const uint32_t light = testing::addMaterial(s, Color3f(0.0f), Color3f(8.0f));
  const uint32_t ls = testing::addSurface(s, light);
  const float h = kLightHalf;
  // Counter-clockwise seen from below: the front (emitting) side faces down.
  testing::addQuad(s, ls, {-h, kLightY, -h}, {h, kLightY, -h}, {h, kLightY, h}, {-h, kLightY, h});
  const uint32_t table = testing::addSurface(s, white);
  testing::addQuad(s, table, {0.6f, 1.0f, -0.5f}, {0.6f, 1.0f, 0.5f}, {1.9f, 1.0f, 0.5f},
                   {1.9f, 1.0f, -0.5f});
  s.finalize();
  return s;
}

const VlfData& bakedRoom() {
  static const VlfData d = [] {
    BakeOptions o;
    o.frequency = 4;
    o.resolution = 64;
    o.iterations = 6;
    o.threads = 2;
    o.texel = 0.08;
    o.exactDirect = true;
    o.directSamples = 48;
    o.emitterVisibility = true;
    return bakeScene(shadowRoom(), o, nullptr);
  }();
  return d;
}

// The floor texel under world point (x, 0, z) and the VLF's irradiance / emitter factor there.
struct FloorTexel {
  uint32_t texel = 0;
  float E = 0.0f, F = 0.0f;
};
FloorTexel floorTexel(const VlfData& d, float x, float z) {
  for (uint32_t t = 0; t < d.scene.triangles.size(); ++t) {
    const Triangle& tr = d.scene.triangles[t];
    if (std::abs(tr.normal().y - 1.0f) > 1e-4f || std::abs(tr.p[0].y) > 1e-4f) continue;
    // Barycentrics in the xz plane.
    const glm::vec2 a(tr.p[0].x, tr.p[0].z), b(tr.p[1].x, tr.p[1].z), c(tr.p[2].x, tr.p[2].z),
        p(x, z);
    const glm::vec2 e1 = b - a, e2 = c - a, q = p - a;
    const float det = e1.x * e2.y - e1.y * e2.x;
    const float b1 = (q.x * e2.y - q.y * e2.x) / det, b2 = (e1.x * q.y - e1.y * q.x) / det;
    if (b1 < 0 || b2 < 0 || b1 + b2 > 1) continue;
    FloorTexel f;
    f.texel = d.layout.texelOf(t, b1, b2);
    f.E = d.irradiance[6 * size_t(f.texel)];  // front side, red
    f.F = d.emitters.at(0, f.texel, 0, d.layout.count);
    return f;
  }
  ADD_FAILURE() << "no floor triangle under " << x << ", " << z;
  return {};
}

DynamicView viewOf(const Camera& c) {
  DynamicView v;
  v.camera = c;
  v.nearPlane = 0.05;
  v.farPlane = 20.0;
  return v;
}

// The world point on the floor (y = 0) seen through pixel (x, y)'s centre.
glm::dvec3 floorHit(const Camera& c, int x, int y) {
  const glm::dvec3 r = c.ray(x + 0.5, y + 0.5);
  return c.eye + r * (-c.eye.y / r.y);
}

TEST(VlfDynamicShadow, BakeStoresEmitterShareOfDirectLight) {
  const VlfData& d = bakedRoom();
  ASSERT_EQ(d.emitters.surfaces.size(), 1u);
  // One emitter: its Ke x factor is the whole exact direct light of every texel side, so it
  // never exceeds the total irradiance; under the table it is exactly 0.
  const FloorTexel lit = floorTexel(d, -1.0f, 0.0f), hidden = floorTexel(d, 1.5f, 0.0f);
  EXPECT_GT(lit.F, 0.0f);
  EXPECT_LE(8.0f * lit.F, lit.E * 1.0001f);
  EXPECT_EQ(hidden.F, 0.0f);
  EXPECT_GT(hidden.E, 0.0f);  // indirect light reaches it
  const auto em = shadowEmitters(d);
  ASSERT_EQ(em.size(), 1u);
  EXPECT_NEAR(em[0].size.x, 0.5f, 1e-5f);
  EXPECT_NEAR(em[0].size.y, 0.5f, 1e-5f);
  EXPECT_NEAR(em[0].normal.y, -1.0f, 1e-6f);
}

DynamicObjectDesc flatOccluder(float half) {
  DynamicObjectDesc o;
  o.mesh = makeQuadMesh({-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half});
  o.visibility = DynamicVisibility::ShadowsAndReflectionsOnly;  // seen only in its shadow
  o.reflected = false;
  return o;
}

// (a) The penumbra's 10%-90% width on the floor, from the visibility images, against
// 0.8 x w with w = light size x (d_receiver - d_blocker) / d_blocker (a box-filtered straight
// edge of a square light ramps linearly over w), for a 0.8 m square occluder at 3 heights.
TEST(VlfDynamicShadow, PenumbraWidthGrowsWithOccluderDistanceAsPredicted) {
  Rig rig;
  DynamicShadowOptions so;
  so.mapSize = 1024;
  ASSERT_EQ(rig.init(bakedRoom(), 512, 512, so), "");
  const int id = rig.dyn->addObject(flatOccluder(0.4f));
  Camera cam;  // straight down on the shadow's +x edge, x 0.2 .. 1.3 across the image
  cam.eye = {0.75, 1.0, 0.0};
  cam.target = {0.75, 0.0, 0.0};
  cam.up = {0.0, 0.0, -1.0};
  cam.fovDegrees = 2.0 * glm::degrees(std::atan(0.55));
  cam.width = cam.height = 512;
  const DynamicView view = viewOf(cam);
  double last = 0.0;
  for (const float h : {0.3f, 0.7f, 1.2f}) {
    rig.dyn->object(id).worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0, h, 0));
    const RgbImage v = rig.visibility(view);
    // V along the row through z = 0, averaged over 32 rows (z within +-3.5 cm).
    std::vector<double> V(size_t(cam.width)), X(size_t(cam.width));
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      for (int y = 240; y < 272; ++y) sum += v.at(x, y)[0];
      V[size_t(x)] = sum / 32.0;
      X[size_t(x)] = floorHit(cam, x, 256).x;
    }
    auto crossing = [&](double level) {
      for (size_t x = 1; x < V.size(); ++x)
        if (V[x] >= level && V[x - 1] < level)
          return X[x - 1] + (X[x] - X[x - 1]) * (level - V[x - 1]) / (V[x] - V[x - 1]);
      return -1.0;
    };
    EXPECT_LT(V.front(), 0.02) << "umbra at the left edge, h " << h;
    EXPECT_GT(V.back(), 0.98) << "lit at the right edge, h " << h;
    const double x10 = crossing(0.1), x90 = crossing(0.9);
    ASSERT_GT(x10, 0.0);
    ASSERT_GT(x90, x10);
    const double measured = x90 - x10;
    const double zR = kLightY, zB = kLightY - h;
    const double w = 2.0 * kLightHalf * (zR - zB) / zB, predicted = 0.8 * w;
    std::printf("occluder at %.1f m: penumbra 10-90%% %.4f m, predicted 0.8 w = %.4f m (%+.1f%%)\n",
                double(h), measured, predicted, 100.0 * (measured / predicted - 1.0));
    EXPECT_NEAR(measured, predicted, 0.15 * predicted) << "h " << h;
    // The edge's middle where the geometry puts it: the occluder's edge projected from the
    // light's centre.
    EXPECT_NEAR(0.5 * (x10 + x90), 0.4 * zR / zB, 0.1 * predicted + 0.004) << "h " << h;
    EXPECT_GT(measured, last);
    last = measured;
  }
}

// (b) The floor under the static table is in full static shadow (emitter factor 0): an occluder
// moved over it, between the table and the floor (on the light's side of the point, x 1.1..1.3,
// where the rays from (1.5, 0, 0) to the light cross y = 0.5), changes none of its pixels.
TEST(VlfDynamicShadow, PointInStaticShadowIsNotDarkenedAgain) {
  Rig rig;
  ASSERT_EQ(rig.init(bakedRoom(), 256, 256), "");
  const VlfData& d = bakedRoom();
  Camera cam;
  cam.eye = {1.5, 0.5, 1.9};
  cam.target = {1.5, 0.0, 0.0};
  cam.fovDegrees = 50;
  cam.width = cam.height = 256;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, false);
  DynamicObjectDesc o;
  o.mesh = makeBoxMesh({-0.2f, -0.025f, -0.2f}, {0.2f, 0.025f, 0.2f});
  o.visibility = DynamicVisibility::ShadowsAndReflectionsOnly;
  o.reflected = false;
  const int id = rig.dyn->addObject(o);
  // The pixels whose floor point is within 15 cm of (1.5, 0, 0), all in full static shadow.
  std::vector<std::pair<int, int>> region;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const glm::dvec3 p = floorHit(cam, x, y);
      if (std::abs(p.x - 1.5) < 0.15 && std::abs(p.z) < 0.15) {
        region.emplace_back(x, y);
        ASSERT_EQ(floorTexel(d, float(p.x), float(p.z)).F, 0.0f) << p.x << " " << p.z;
      }
    }
  ASSERT_GT(region.size(), 200u);
  double px = 0, py = 0;
  ASSERT_TRUE(testing::project(cam, {1.5, 0.0, 0.0}, &px, &py));
  for (const double dx : {-0.1, 0.0, 0.1}) {
    rig.dyn->object(id).worldFromObject =
        glm::translate(glm::mat4(1.0f), glm::vec3(float(1.2 + dx), 0.5f, 0.0f));
    // The occluder does block the emitter there (the check could fail without the factor)...
    const RgbImage vis = rig.visibility(view);
    EXPECT_LT(vis.at(int(px), int(py))[0], 0.5f) << "dx " << dx;
    // ...and yet no pixel of the statically shadowed floor changes.
    const RgbImage after = rig.frame(view, true, false);
    double worst = 0.0;
    for (const auto& [x, y] : region)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, double(std::abs(after.at(x, y)[c] - before.at(x, y)[c])));
    EXPECT_EQ(worst, 0.0) << "dx " << dx;
  }
}

// (c) A lit floor point in the occluder's umbra keeps exactly its indirect light: the pixel goes
// from Kd E / pi to Kd (E - Ke F) / pi, and that is well above zero.
TEST(VlfDynamicShadow, LitPointLosesOnlyTheEmittersDirectShare) {
  Rig rig;
  ASSERT_EQ(rig.init(bakedRoom(), 256, 256), "");
  const VlfData& d = bakedRoom();
  Camera cam;
  cam.eye = {-1.0, 1.2, 1.5};
  cam.target = {-1.0, 0.0, 0.0};
  cam.fovDegrees = 40;
  cam.width = cam.height = 256;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, false);
  DynamicObjectDesc o = flatOccluder(0.4f);
  o.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f, 0.5f, 0.0f));
  rig.dyn->addObject(o);
  const RgbImage after = rig.frame(view, true, false);
  const RgbImage vis = rig.visibility(view);
  double fx = 0, fy = 0;
  ASSERT_TRUE(testing::project(cam, {-1.0, 0.0, 0.0}, &fx, &fy));
  const int x = int(fx), y = int(fy);
  const glm::dvec3 p = floorHit(cam, x, y);
  const FloorTexel t = floorTexel(d, float(p.x), float(p.z));
  EXPECT_EQ(vis.at(x, y)[0], 0.0f);  // umbra: the emitter is hidden completely
  const double kd = 0.5, ke = 8.0, pi = 3.14159265358979323846;
  const double lBefore = srgbDecode(before.at(x, y)[0]), lAfter = srgbDecode(after.at(x, y)[0]);
  const double expectBefore = kd * t.E / pi, expectAfter = kd * (t.E - ke * t.F) / pi;
  std::printf("umbra point: before %.5f (Kd E/pi %.5f), after %.5f (Kd (E - Ke F)/pi %.5f)\n",
              lBefore, expectBefore, lAfter, expectAfter);
  EXPECT_NEAR(lBefore, expectBefore, 1e-4 + 1e-4 * expectBefore);
  EXPECT_NEAR(lAfter, expectAfter, 1e-4 + 1e-4 * expectBefore);
  EXPECT_GT(lAfter, 0.05 * lBefore);  // indirect light stays
  EXPECT_LT(lAfter, 0.7 * lBefore);   // the direct share went
}

// Bad use gives one clear line, no crash: a VLF baked without emitter visibility, no GL
// loader, an emitter index out of range, an object index past its mesh (dropped, not drawn).
TEST(VlfDynamicShadow, BadInputGivesOneLine) {
  std::string e;
  EXPECT_FALSE(DynamicScene::createInCurrentContext(bakedRoom(), nullptr, &e));
  EXPECT_NE(e.find("no GL loader"), std::string::npos) << e;
  VlfData plain = bakedRoom();
  plain.emitters = {};
  Rig rig;
  ASSERT_EQ(rig.init(plain, 32, 32), "");
  e.clear();
  EXPECT_FALSE(DynamicShadows::create(*rig.dyn, {}, &e));
  EXPECT_NE(e.find("--emitter-visibility"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  Rig good;
  ASSERT_EQ(good.init(bakedRoom(), 32, 32), "");
  DynamicObjectDesc o;
  o.mesh = DynamicMesh{{{0, 1, 0}, {1, 1, 0}, {0, 1, 1}}, {0, 1, 2, 0, 1, 7}};  // 7: no vertex
  good.dyn->addObject(o);
  DynamicView v = viewOf(Camera{});
  e.clear();
  EXPECT_FALSE(good.shadows->drawVisibility(v, 3, &e));
  EXPECT_NE(e.find("no emitter 3"), std::string::npos) << e;
  const RgbImage im = good.frame(v, true, true);  // draws the one whole triangle, no GL error
  EXPECT_EQ(im.width, 32);
}

}  // namespace
}  // namespace glcave::vlf
