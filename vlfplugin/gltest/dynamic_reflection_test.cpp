// Reflections of dynamic objects (dynamic_reflection.h) and the per-object switch, in baked
// VLF rooms with a planar mirror or a mirror ball, drawn after GlVlfRenderer::draw into a
// caller's framebuffer (headless EGL, llvmpipe).
#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

#include "vlfplugin/gltest/dynamic_test_util.h"

namespace glcave::vlf {
namespace {

using testing::Rig;
using testing::srgbDecode;

constexpr float kMirrorZ = -1.99f;  // the mirror, 1 cm in front of the back wall (z = -2)
constexpr float kMirrorX = 1.2f, kMirrorY0 = 0.3f, kMirrorY1 = 2.0f;

uint32_t mirrorMaterial(Scene& s, float kd, float ks) {
  const uint32_t m = testing::addMaterial(s, Color3f(kd));
  s.materials[m].ks = Color3f(ks);
  s.materials[m].ns = 10000.0f;
  return m;
}

// A closed 4 x 2.5 x 4 m room (Kd 0.5), a 1 m^2 ceiling light, and either a planar mirror
// (Ks 0.85 + Kd 0.03) on the back wall or a mirror ball (Ks 0.9) of radius 0.35 at (-1, 0.6, 0).
Scene mirrorRoom(bool ball) {
  Scene s;
  const uint32_t white = testing::addMaterial(s, Color3f(0.5f));
  testing::addBox(s, Point3f(-2.0f, 0.0f, -2.0f), Point3f(2.0f, 2.5f, 2.0f), white, true);
  const uint32_t light = testing::addMaterial(s, Color3f(0.0f), Color3f(6.0f));
  const uint32_t ls = testing::addSurface(s, light);
  testing::addQuad(s, ls, {-0.5f, 2.49f, -0.5f}, {0.5f, 2.49f, -0.5f}, {0.5f, 2.49f, 0.5f},
                   {-0.5f, 2.49f, 0.5f});
  if (!ball) {
    const uint32_t ms = testing::addSurface(s, mirrorMaterial(s, 0.03f, 0.85f));
    testing::addQuad(s, ms, {-kMirrorX, kMirrorY0, kMirrorZ}, {kMirrorX, kMirrorY0, kMirrorZ},
                     {kMirrorX, kMirrorY1, kMirrorZ}, {-kMirrorX, kMirrorY1, kMirrorZ});
  } else {
    // An octahedron subdivided twice onto the sphere (128 faces, outward).
    const uint32_t bs = testing::addSurface(s, mirrorMaterial(s, 0.0f, 0.9f));
    const glm::vec3 c(-1.0f, 0.6f, 0.0f);
    const float r = 0.35f;
    std::vector<std::array<glm::vec3, 3>> tris;
    const glm::vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) {
          std::array<glm::vec3, 3> t{float(sx) * X, float(sy) * Y, float(sz) * Z};
          if (sx * sy * sz < 0) std::swap(t[1], t[2]);
          tris.push_back(t);
        }
    for (int level = 0; level < 2; ++level) {
      std::vector<std::array<glm::vec3, 3>> next;
      for (const auto& t : tris) {
        const glm::vec3 a = glm::normalize(t[0] + t[1]), b = glm::normalize(t[1] + t[2]),
                        d = glm::normalize(t[2] + t[0]);
        next.push_back({t[0], a, d});
        next.push_back({a, t[1], b});
        next.push_back({d, b, t[2]});
        next.push_back({a, b, d});
      }
      tris = next;
    }
    for (const auto& t : tris)
      s.triangles.push_back(
          Triangle{{c + r * t[0], c + r * t[1], c + r * t[2]}, bs, s.surfaces[bs].material});
  }
  s.finalize();
  return s;
}

VlfData bake(bool ball, bool visibility) {
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 4;
  o.threads = 2;
  o.emitterVisibility = visibility;  // without --direct: its own Embree pass
  o.directSamples = 16;
  return bakeScene(mirrorRoom(ball), o, nullptr);
}

const VlfData& planarRoom() {
  static const VlfData d = bake(false, true);
  return d;
}

Camera roomCamera() {
  Camera c;
  c.eye = {0.3, 1.2, 1.8};
  c.target = {0.0, 1.0, -2.0};
  c.fovDegrees = 60;
  c.width = c.height = 192;
  return c;
}

DynamicView viewOf(const Camera& c) {
  DynamicView v;
  v.camera = c;
  v.nearPlane = 0.05;
  v.farPlane = 20.0;
  return v;
}

DynamicObjectDesc cube(glm::vec3 centre, float half, DynamicVisibility vis) {
  DynamicObjectDesc o;
  o.mesh = makeBoxMesh(glm::vec3(-half), glm::vec3(half));
  o.worldFromObject = glm::translate(glm::mat4(1.0f), centre);
  o.radiance = {0.1f, 0.9f, 0.2f};
  o.visibility = vis;
  o.castsShadow = false;
  return o;
}

bool differs(const RgbImage& a, const RgbImage& b, int x, int y) {
  for (int c = 0; c < 3; ++c)
    if (a.at(x, y)[c] != b.at(x, y)[c]) return true;
  return false;
}

// Pixels whose centre ray meets the mirror's rectangle (nothing else stands in front of it).
bool onMirror(const Camera& cam, int x, int y) {
  const glm::dvec3 r = cam.ray(x + 0.5, y + 0.5);
  if (r.z >= 0) return false;
  const glm::dvec3 p = cam.eye + r * ((kMirrorZ - cam.eye.z) / r.z);
  return std::abs(p.x) < kMirrorX && p.y > kMirrorY0 && p.y < kMirrorY1;
}

// The pixels of the flat mirror (material mirrorMat, the plane z = kMirrorZ) that show the
// object: the pixel and its 4 neighbours differ between before and after, away from the
// textured mirrors' texture edge at x = 0. For each, fn(p, base, k, texel, got): p the point on
// the mirror, base the mirror's own Le + Kd E / pi at its texel (triangle k), got the pixel's
// linear colour.
template <class Fn>
void forObjectOnMirror(const VlfData& d, uint32_t mirrorMat, const Camera& cam,
                       const RgbImage& before, const RgbImage& after, Fn fn) {
  std::vector<uint32_t> mirrorTris;
  for (uint32_t k = 0; k < d.scene.triangles.size(); ++k)
    if (d.scene.triangles[k].material == mirrorMat) mirrorTris.push_back(k);
  for (int y = 1; y + 1 < cam.height; ++y)
    for (int x = 1; x + 1 < cam.width; ++x) {
      bool inside = true;  // this pixel and its 4 neighbours show the object
      for (const auto& [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}})
        inside = inside && differs(after, before, x + dx, y + dy);
      if (!inside || !onMirror(cam, x, y)) continue;
      const glm::dvec3 r = cam.ray(x + 0.5, y + 0.5);
      const glm::dvec3 p = cam.eye + r * ((kMirrorZ - cam.eye.z) / r.z);
      if (std::abs(p.x) < 0.05) continue;  // the texture's edge
      for (uint32_t k : mirrorTris) {
        const Triangle& tri = d.scene.triangles[k];
        const glm::dvec3 a(tri.p[0]), e1 = glm::dvec3(tri.p[1]) - a, e2 = glm::dvec3(tri.p[2]) - a;
        // Barycentrics in the mirror's plane (z constant): solve in x, y.
        const double det = e1.x * e2.y - e2.x * e1.y;
        const double b1 = ((p.x - a.x) * e2.y - e2.x * (p.y - a.y)) / det;
        const double b2 = (e1.x * (p.y - a.y) - (p.x - a.x) * e1.y) / det;
        if (b1 < 0 || b2 < 0 || b1 + b2 > 1) continue;
        const uint32_t texel = d.layout.texelOf(k, float(b1), float(b2));
        const float* E = d.irradiance.data() + 6 * size_t(texel);
        const glm::dvec3 base =
            glm::dvec3(d.emissionOf(k, texel)) +
            glm::dvec3(d.albedoOf(k, texel)) * glm::dvec3(E[0], E[1], E[2]) / 3.14159265358979;
        const float* c = after.at(x, y);
        fn(p, base, k, texel, glm::dvec3(srgbDecode(c[0]), srgbDecode(c[1]), srgbDecode(c[2])));
        break;
      }
    }
}

struct Box2 {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  bool contains(int x, int y, double margin) const {
    return x + 0.5 > x0 - margin && x + 0.5 < x1 + margin && y + 0.5 > y0 - margin &&
           y + 0.5 < y1 + margin;
  }
};
// Screen box of a cube's corners, mirrored by `world` first.
Box2 projectedCube(const Camera& cam, glm::vec3 centre, float half, const glm::mat4& world) {
  Box2 b;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c =
        centre + half * glm::vec3((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
    double x = 0, y = 0;
    EXPECT_TRUE(testing::project(cam, glm::dvec3(world * glm::vec4(c, 1.0f)), &x, &y));
    b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y),
    b.y1 = std::max(b.y1, y);
  }
  return b;
}

TEST(VlfDynamicReflection, FindsThePlanarMirrorAndItsMatrix) {
  std::vector<MirrorPlane> planes;
  std::vector<CurvedMirror> curved;
  findMirrors(mirrorRoom(false), &planes, &curved);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_TRUE(curved.empty());
  EXPECT_NEAR(std::abs(planes[0].normal.z), 1.0f, 1e-6f);
  const glm::vec3 p(0.3f, 1.0f, -0.5f);
  const glm::vec3 q(planes[0].reflection() * glm::vec4(p, 1.0f));
  EXPECT_NEAR(q.z, 2.0f * kMirrorZ - p.z, 1e-5f);
  EXPECT_NEAR(q.x, p.x, 1e-6f);
  planes.clear();
  findMirrors(mirrorRoom(true), &planes, &curved);
  EXPECT_TRUE(planes.empty());
  ASSERT_EQ(curved.size(), 1u);
  EXPECT_NEAR(curved[0].centre.y, 0.6f, 0.02f);
}

// (a) the reflected blob's centroid is the reflected centroid projected; (b) mirror pixels
// outside the reflection are unchanged (exactly); (c) nothing changes off the mirror.
TEST(VlfDynamicReflection, MirrorShowsTheObjectWhereTheGeometryPutsIt) {
  Rig rig;
  ASSERT_EQ(rig.init(planarRoom(), 192, 192), "");
  const Camera cam = roomCamera();
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  const glm::vec3 centre(0.2f, 1.0f, -0.8f);
  rig.dyn->addObject(cube(centre, 0.15f, DynamicVisibility::ShadowsAndReflectionsOnly));
  const RgbImage after = rig.frame(view, false, true);
  const glm::mat4 R = rig.reflections->planes()[0].reflection();
  const Box2 box = projectedCube(cam, centre, 0.15f, R);
  double sx = 0, sy = 0;
  size_t n = 0, offMirror = 0, outsideBox = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (!differs(after, before, x, y)) continue;
      ++n, sx += x + 0.5, sy += y + 0.5;
      if (!onMirror(cam, x, y)) ++offMirror;
      if (!box.contains(x, y, 1.0)) ++outsideBox;
    }
  ASSERT_GT(n, 60u);
  double px = 0, py = 0;
  ASSERT_TRUE(testing::project(cam, glm::dvec3(R * glm::vec4(centre, 1.0f)), &px, &py));
  std::printf(
      "reflection: %zu pixels, centroid (%.2f, %.2f), reflected centre projects to "
      "(%.2f, %.2f)\n",
      n, sx / double(n), sy / double(n), px, py);
  EXPECT_NEAR(sx / double(n), px, 1.5);
  EXPECT_NEAR(sy / double(n), py, 1.5);
  EXPECT_EQ(offMirror, 0u);
  EXPECT_EQ(outsideBox, 0u);
  // The blob: the mirror's diffuse part + Ks x the object's radiance (green 0.85 x 0.9).
  const float g = srgbDecode(after.at(int(px), int(py))[1]);
  EXPECT_NEAR(g, 0.85f * 0.9f, 0.03f);
}

// The stencil and the clip plane: a reflection that runs past the mirror's edge is cut there,
// and an object behind the mirror (in the 1 cm gap to the wall) is not reflected at all.
TEST(VlfDynamicReflection, ReflectionStaysInsideTheMirrorAndInFrontOfIt) {
  Rig rig;
  ASSERT_EQ(rig.init(planarRoom(), 192, 192), "");
  const Camera cam = roomCamera();
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  const glm::vec3 edge(1.45f, 1.0f, -1.0f);  // seen across the mirror's edge (x 1.2)
  rig.dyn->addObject(cube(edge, 0.15f, DynamicVisibility::ShadowsAndReflectionsOnly));
  const RgbImage after = rig.frame(view, false, true);
  const Box2 box = projectedCube(cam, edge, 0.15f, rig.reflections->planes()[0].reflection());
  size_t changed = 0, offMirror = 0, boxOffMirror = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const bool d = differs(after, before, x, y), m = onMirror(cam, x, y);
      changed += d;
      offMirror += d && !m;
      boxOffMirror += box.contains(x, y, -1.0) && !m;
    }
  EXPECT_GT(changed, 20u);
  EXPECT_GT(boxOffMirror, 20u);  // where an unmasked reflection would have shown
  EXPECT_EQ(offMirror, 0u);
  // Behind the mirror's plane (z -1.998 .. -1.992): nothing; in front (z -1.90): reflected.
  for (const auto& [z, expectChange] : {std::pair{-1.995f, false}, std::pair{-1.90f, true}}) {
    Rig r2;
    ASSERT_EQ(r2.init(planarRoom(), 192, 192), "");
    DynamicObjectDesc slab =
        cube({0.0f, 1.0f, z}, 0.2f, DynamicVisibility::ShadowsAndReflectionsOnly);
    slab.mesh = makeBoxMesh({-0.2f, -0.2f, -0.003f}, {0.2f, 0.2f, 0.003f});
    r2.dyn->addObject(slab);
    const RgbImage a2 = r2.frame(view, false, true);
    size_t n = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) n += differs(a2, before, x, y);
    if (expectChange) {
      EXPECT_GT(n, 100u) << "z " << z;
    } else {
      EXPECT_EQ(n, 0u) << "z " << z;
    }
  }
}

// The per-object switch: drawn directly, the object covers its own pixels; seen only in its
// shadows and reflections, those pixels stay the VLF's, and the reflection and the shadow are
// there in both cases.
TEST(VlfDynamicReflection, PerObjectSwitchDirectOrShadowsAndReflectionsOnly) {
  const Camera cam = roomCamera();
  const DynamicView view = viewOf(cam);
  const glm::vec3 centre(-0.8f, 1.0f, -1.0f);
  for (const DynamicVisibility vis :
       {DynamicVisibility::Direct, DynamicVisibility::ShadowsAndReflectionsOnly}) {
    Rig rig;
    ASSERT_EQ(rig.init(planarRoom(), 192, 192), "");
    const RgbImage before = rig.frame(view, true, true);
    DynamicObjectDesc o = cube(centre, 0.15f, vis);
    o.castsShadow = true;
    rig.dyn->addObject(o);
    const RgbImage after = rig.frame(view, true, true);
    const glm::mat4 R = rig.reflections->planes()[0].reflection();
    const Box2 own = projectedCube(cam, centre, 0.15f, glm::mat4(1.0f));
    const Box2 refl = projectedCube(cam, centre, 0.15f, R);
    ASSERT_TRUE(own.x1 + 2 < refl.x0 || refl.x1 + 2 < own.x0) << "the test needs them apart";
    double cx = 0, cy = 0, rx = 0, ry = 0;
    ASSERT_TRUE(testing::project(cam, centre, &cx, &cy));
    ASSERT_TRUE(testing::project(cam, glm::dvec3(R * glm::vec4(centre, 1.0f)), &rx, &ry));
    size_t ownChanged = 0, shadowChanged = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        if (!differs(after, before, x, y)) continue;
        if (own.contains(x, y, 0.0)) ++ownChanged;
        const glm::dvec3 r = cam.ray(x + 0.5, y + 0.5);
        if (!own.contains(x, y, 1.0) && !refl.contains(x, y, 1.0) && r.y < 0 &&
            (cam.eye + r * (-cam.eye.y / r.y)).z > -2.0)
          ++shadowChanged;  // a floor pixel darkened by the shadow
      }
    EXPECT_TRUE(differs(after, before, int(rx), int(ry))) << "reflection missing";
    EXPECT_GT(shadowChanged, 30u) << "shadow missing";
    if (vis == DynamicVisibility::Direct) {
      const float enc = after.at(int(cx), int(cy))[1];  // sRGB of the object's green 0.9
      EXPECT_NEAR(srgbDecode(enc), 0.9f, 1e-4f);
      EXPECT_GT(ownChanged, 150u);
    } else {
      EXPECT_FALSE(differs(after, before, int(cx), int(cy)));
      EXPECT_EQ(ownChanged, 0u);
    }
  }
}

// Per-texel colour in the dynamic layer (issue 6): the mirror room with a 2 x 1 texture, red
// (x < 0) and blue (x > 0), on the ceiling light (emission) and on the mirror (its Kd 0.1 and a
// faint Ke 0.3 as factors, Ks 0.85). (1) The light's reflection in the mirror (the VLF's tiles)
// is red on its left, blue on its right. (2) A reflected object's pixels are the mirror texel's
// own Le + Kd E / pi (per texel, from the .vlf) + Ks x the object's radiance: red-based on the
// mirror's left half, blue-based on its right, matching the prediction from the baked texel;
// the material's Kd and Ke (what the layer drew before) would give the same grey base on both.
TEST(VlfDynamicReflection, TexturedMirrorAndLightArePerTexelInTheReflection) {
  Scene s = mirrorRoom(false);
  Texture t;
  t.width = 2;
  t.height = 1;
  t.rgb = {1, 0, 0, 0, 0, 1};
  t.wrapS = t.wrapT = Texture::Wrap::Clamp;
  s.textures.push_back(t);
  uint32_t mirrorMat = 0, lightMat = 0;
  for (uint32_t m = 0; m < s.materials.size(); ++m) {
    if (s.materials[m].mirror()) mirrorMat = m;
    if (s.materials[m].emissive()) lightMat = m;
  }
  s.materials[lightMat].emissionTexture = 0;
  Material& mm = s.materials[mirrorMat];
  mm.kd = Color3f(0.1f);
  mm.ke = Color3f(0.3f);
  mm.albedoTexture = mm.emissionTexture = 0;
  for (Triangle& tri : s.triangles)
    for (int k = 0; k < 3; ++k) {
      if (tri.material == lightMat) tri.uv[k] = {tri.p[k].x + 0.5f, tri.p[k].z + 0.5f};
      if (tri.material == mirrorMat)
        tri.uv[k] = tri.uvAlbedo[k] = {(tri.p[k].x + kMirrorX) / (2 * kMirrorX), 0.5f};
    }
  BakeOptions o;
  o.frequency = 8;
  o.resolution = 64;
  o.iterations = 4;
  o.threads = 2;
  const VlfData d = bakeScene(s, o, nullptr);
  ASSERT_FALSE(d.albedo.empty());
  ASSERT_FALSE(d.emission.empty());
  Rig rig;
  ASSERT_EQ(rig.init(d, 192, 192), "");
  Camera cam;
  cam.eye = {0.0, 0.7, 1.5};
  cam.target = {0.0, 1.3, -2.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 192;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  // (1) Mirror pixels whose reflected ray meets the light's left (x < -0.15) or right part.
  glm::dvec3 redSide(0.0), blueSide(0.0);
  int nRed = 0, nBlue = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (!onMirror(cam, x, y)) continue;
      glm::dvec3 r = cam.ray(x + 0.5, y + 0.5);
      const glm::dvec3 p = cam.eye + r * ((kMirrorZ - cam.eye.z) / r.z);
      r.z = -r.z;
      if (r.y <= 0) continue;
      const glm::dvec3 q = p + r * ((2.49 - p.y) / r.y);
      if (std::abs(q.z) > 0.35 || std::abs(q.x) > 0.4 || std::abs(q.x) < 0.15) continue;
      const float* c = before.at(x, y);
      const glm::dvec3 L(srgbDecode(c[0]), srgbDecode(c[1]), srgbDecode(c[2]));
      (q.x < 0 ? redSide : blueSide) += L;
      (q.x < 0 ? nRed : nBlue) += 1;
    }
  ASSERT_GT(nRed, 10);
  ASSERT_GT(nBlue, 10);
  redSide /= double(nRed), blueSide /= double(nBlue);
  std::printf(
      "light in the mirror: %d pixels of its red half, mean %.3f %.3f %.3f; %d of its blue half, "
      "%.3f %.3f %.3f\n",
      nRed, redSide.x, redSide.y, redSide.z, nBlue, blueSide.x, blueSide.y, blueSide.z);
  EXPECT_GT(redSide.x, 1.5 * redSide.z);
  EXPECT_GT(blueSide.z, 1.5 * blueSide.x);
  // (2) An object reflected across the mirror's middle.
  DynamicObjectDesc obj =
      cube({0.0f, 0.9f, -1.2f}, 0.2f, DynamicVisibility::ShadowsAndReflectionsOnly);
  obj.radiance = {0.3f, 0.3f, 0.3f};
  rig.dyn->addObject(obj);
  const RgbImage after = rig.frame(view, false, true);
  int n = 0, close = 0, left = 0, right = 0;
  double worst = 0.0;
  forObjectOnMirror(
      d, mirrorMat, cam, before, after,
      [&](const glm::dvec3& p, const glm::dvec3& base, uint32_t, uint32_t, const glm::dvec3& got) {
        const glm::dvec3 expect = base + 0.85 * glm::dvec3(obj.radiance);
        const double err = glm::length(got - expect);
        worst = std::max(worst, err);
        ++n;
        close += err < 0.01;
        (p.x < 0 ? left : right) += p.x < 0 ? got.x > got.z + 0.1 : got.z > got.x + 0.1;
      });
  std::printf(
      "object in the textured mirror: %d pixels, %d within 0.01 of Le + Kd E / pi + Ks L per "
      "texel (worst %.4f); red-based on the left %d, blue-based on the right %d\n",
      n, close, worst, left, right);
  ASSERT_GT(n, 100);
  EXPECT_GE(close, n * 95 / 100);
  EXPECT_GT(left, n / 3);
  EXPECT_GT(right, n / 3);
}

// A textured metal mirror (a glTF metallic material's specular texture, Material::specularTexture:
// Ks 0.2 on its left half, 0.9 on its right; Material::ks is their mean 0.55, as scene_gltf sets
// it): a reflected object's pixels are the mirror texel's Le + Kd E / pi + that texel's own Ks x
// the object's radiance (VlfData::specularOf), so the object's share on the left is 0.2 / 0.9 of
// the right's. With the material's mean Ks (what the layer used before) both halves would get
// 0.55: the left too bright, the right too dark.
TEST(VlfDynamicReflection, TexturedMetalMirrorTakesEachTexelsKs) {
  Scene s = mirrorRoom(false);
  Texture t;
  t.width = 2;
  t.height = 1;
  t.rgb = {0.2f, 0.2f, 0.2f, 0.9f, 0.9f, 0.9f};
  t.wrapS = t.wrapT = Texture::Wrap::Clamp;
  s.textures.push_back(t);
  uint32_t mirrorMat = 0;
  for (uint32_t m = 0; m < s.materials.size(); ++m)
    if (s.materials[m].mirror()) mirrorMat = m;
  Material& mm = s.materials[mirrorMat];
  mm.kd = Color3f(0.03f);
  mm.ks = Color3f(0.55f);
  mm.ksFactor = Color3f(1.0f);
  mm.specularTexture = 0;
  for (Triangle& tri : s.triangles)
    if (tri.material == mirrorMat)
      for (int k = 0; k < 3; ++k)
        tri.uvAlbedo[k] = {(tri.p[k].x + kMirrorX) / (2 * kMirrorX), 0.5f};
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 4;
  o.threads = 2;
  const VlfData d = bakeScene(s, o, nullptr);
  ASSERT_FALSE(d.specular.empty());
  Rig rig;
  ASSERT_EQ(rig.init(d, 192, 192), "");
  Camera cam;
  cam.eye = {0.0, 0.9, 1.5};
  cam.target = {0.0, 1.0, -2.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 192;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  DynamicObjectDesc obj =
      cube({0.0f, 1.0f, -1.2f}, 0.25f, DynamicVisibility::ShadowsAndReflectionsOnly);
  obj.radiance = {0.4f, 0.4f, 0.4f};
  rig.dyn->addObject(obj);
  const RgbImage after = rig.frame(view, false, true);
  int n = 0, close = 0, nLeft = 0, nRight = 0;
  double worst = 0.0, shareLeft = 0.0, shareRight = 0.0;
  forObjectOnMirror(d, mirrorMat, cam, before, after,
                    [&](const glm::dvec3& p, const glm::dvec3& base, uint32_t k, uint32_t texel,
                        const glm::dvec3& got) {
                      const glm::dvec3 ks(d.specularOf(k, texel));
                      const glm::dvec3 expect = base + ks * glm::dvec3(obj.radiance);
                      const double err = glm::length(got - expect);
                      worst = std::max(worst, err);
                      ++n;
                      close += err < 0.01;
                      const double share =
                          (got.y - base.y) / double(obj.radiance.y);  // the Ks it shows
                      if (p.x < 0)
                        shareLeft += share, ++nLeft;
                      else
                        shareRight += share, ++nRight;
                    });
  ASSERT_GT(nLeft, 30);
  ASSERT_GT(nRight, 30);
  shareLeft /= nLeft, shareRight /= nRight;
  std::printf(
      "object in the textured metal mirror: %d pixels, %d within 0.01 of Le + Kd E / pi + Ks L "
      "with the texel's Ks (worst %.4f); Ks seen: left %.3f (%d px), right %.3f (%d px), ratio "
      "%.3f\n",
      n, close, worst, shareLeft, nLeft, shareRight, nRight, shareRight / shareLeft);
  EXPECT_GE(close, n * 95 / 100);
  EXPECT_NEAR(shareLeft, 0.2, 0.03);
  EXPECT_NEAR(shareRight, 0.9, 0.03);
  // The high-Ks half shows the object brighter by the Ks ratio 0.9 / 0.2 = 4.5 (within 0.3, about
  // 7 %); with the mean Ks the ratio would be 1.
  EXPECT_NEAR(shareRight / shareLeft, 0.9 / 0.2, 0.3);
}

// A curved mirror: the environment map of the object at the ball's centre, sampled by the
// reflected view vector, puts the object's image on the ball's side facing it, at its height.
TEST(VlfDynamicReflection, CurvedMirrorShowsTheObjectOnTheSideFacingIt) {
  const VlfData d = bake(true, false);
  Rig rig;
  ASSERT_EQ(rig.init(d, 160, 160), "");
  ASSERT_EQ(rig.reflections->curved().size(), 1u);
  Camera cam;
  cam.eye = {-1.0, 0.6, 1.6};
  cam.target = {-1.0, 0.6, 0.0};
  cam.fovDegrees = 40;
  cam.width = cam.height = 160;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  rig.dyn->addObject(
      cube({-0.2f, 0.6f, 0.2f}, 0.12f, DynamicVisibility::ShadowsAndReflectionsOnly));
  const RgbImage after = rig.frame(view, false, true);
  double bx = 0, by = 0;
  ASSERT_TRUE(testing::project(cam, {-1.0, 0.6, 0.0}, &bx, &by));
  const double rPx = 0.35 / 1.6 / std::tan(glm::radians(20.0)) * 80.0;  // the ball's radius
  double sx = 0, sy = 0;
  size_t n = 0, outside = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (!differs(after, before, x, y)) continue;
      ++n, sx += x + 0.5, sy += y + 0.5;
      if (std::hypot(x + 0.5 - bx, y + 0.5 - by) > 1.1 * rPx) ++outside;
    }
  ASSERT_GT(n, 20u);
  std::printf(
      "mirror ball: %zu pixels, centroid (%.1f, %.1f), ball centre (%.1f, %.1f), radius "
      "%.1f px\n",
      n, sx / double(n), sy / double(n), bx, by, rPx);
  EXPECT_EQ(outside, 0u);
  EXPECT_GT(sx / double(n), bx + 0.3 * rPx);    // the side facing the object (+x)
  EXPECT_NEAR(sy / double(n), by, 0.25 * rPx);  // at its height
}

// The same on a curved mirror: the ball (Kd 0, so a reflected pixel is Ks x the object's
// radiance alone) made a textured metal, Ks 0.9 on its upper hemisphere and 0.2 on its lower
// (the material's mean 0.55), a tall object beside it: where the object shows, the pixel's green
// over the object's is the Ks of the hemisphere its ray meets.
TEST(VlfDynamicReflection, TexturedMetalBallTakesEachTexelsKs) {
  Scene s = mirrorRoom(true);
  Texture t;
  t.width = 2;
  t.height = 1;
  t.rgb = {0.2f, 0.2f, 0.2f, 0.9f, 0.9f, 0.9f};
  t.wrapS = t.wrapT = Texture::Wrap::Clamp;
  s.textures.push_back(t);
  const glm::dvec3 c(-1.0, 0.6, 0.0);
  const double radius = 0.35;
  for (Triangle& tri : s.triangles) {
    Material& m = s.materials[tri.material];
    if (!m.mirror()) continue;
    m.ks = Color3f(0.55f);
    m.ksFactor = Color3f(1.0f);
    m.specularTexture = 0;
    const float cy = (tri.p[0].y + tri.p[1].y + tri.p[2].y) / 3.0f;
    for (int k = 0; k < 3; ++k) tri.uvAlbedo[k] = {cy > float(c.y) ? 0.75f : 0.25f, 0.5f};
  }
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 4;
  o.threads = 2;
  const VlfData d = bakeScene(s, o, nullptr);
  ASSERT_FALSE(d.specular.empty());
  Rig rig;
  ASSERT_EQ(rig.init(d, 160, 160), "");
  ASSERT_EQ(rig.reflections->curved().size(), 1u);
  Camera cam;
  cam.eye = {-1.0, 0.6, 1.6};
  cam.target = {-1.0, 0.6, 0.0};
  cam.fovDegrees = 40;
  cam.width = cam.height = 160;
  const DynamicView view = viewOf(cam);
  const RgbImage before = rig.frame(view, false, true);
  DynamicObjectDesc obj =
      cube({-0.2f, 0.6f, 0.2f}, 0.3f, DynamicVisibility::ShadowsAndReflectionsOnly);
  rig.dyn->addObject(obj);
  const RgbImage after = rig.frame(view, false, true);
  double up = 0, down = 0;
  int nUp = 0, nDown = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (!differs(after, before, x, y)) continue;
      // Where the pixel's ray meets the (true) sphere; the faceted ball is within 2 cm of it.
      const glm::dvec3 r = cam.ray(x + 0.5, y + 0.5), oc = cam.eye - c;
      const double b = glm::dot(oc, r), q = glm::dot(oc, oc) - radius * radius;
      if (b * b - q < 0) continue;
      const glm::dvec3 hit = cam.eye + r * (-b - std::sqrt(b * b - q));
      if (std::abs(hit.y - c.y) < 0.05) continue;  // near the equator: either hemisphere
      const double ks = srgbDecode(after.at(x, y)[1]) / double(obj.radiance.y);
      if (hit.y > c.y)
        up += ks, ++nUp;
      else
        down += ks, ++nDown;
    }
  ASSERT_GT(nUp, 10);
  ASSERT_GT(nDown, 10);
  up /= nUp, down /= nDown;
  std::printf("textured metal ball: Ks seen %.3f on %d upper pixels, %.3f on %d lower\n", up, nUp,
              down, nDown);
  EXPECT_NEAR(up, 0.9, 0.03);
  EXPECT_NEAR(down, 0.2, 0.03);
}

}  // namespace
}  // namespace glcave::vlf
