// glTF 2.0 input and textured emitters (docs/vlf.md "glTF input", "Textured emitters"): the
// Cornell box written as glTF by vlfplugin/cli/obj_to_gltf.py (stdlib Python, run here) bakes as
// the OBJ does; textured emitters light the scene per texel; bad files give one line each.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <unistd.h>

#include "vlfplugin/bake.h"
#include "vlfplugin/image.h"
#include "vlfplugin/raytrace.h"
#include "vlfplugin/render_cpu.h"
#include "vlfplugin/scene.h"
#include "vlfplugin/shading.h"
#include "vlfplugin/texels.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf {
namespace {

namespace fs = std::filesystem;

const std::string kCornell = std::string(GLCAVE_VLF_SCENES) + "/vlf_cornell_box.obj";

// This process's scratch folder, removed at exit.
std::string dir() {
  struct Scratch {
    std::string path;
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Scratch scratch{[] {
    const fs::path p =
        fs::path(::testing::TempDir()) / ("vlf_gltf_test." + std::to_string(::getpid()));
    fs::create_directories(p);
    return p.string() + "/";
  }()};
  return scratch.path;
}

// Runs obj_to_gltf.py on the Cornell OBJ with extra arguments; returns the output path.
std::string convert(const std::string& name, const std::string& args = "") {
  const std::string out = dir() + name;
  const std::string cmd = "python3 " GLCAVE_OBJ_TO_GLTF " '" + kCornell + "' '" + out + "' " + args;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

Scene load(const std::string& path) {
  std::string error;
  auto s = loadScene(path, &error);
  EXPECT_TRUE(s) << error;
  return s ? *s : Scene{};
}

std::string loadError(const std::string& path) {
  std::string error;
  auto s = loadScene(path, &error);
  EXPECT_FALSE(s) << path << " loaded";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(error.rfind(path, 0), 0u) << "the message names the file: " << error;
  return error;
}

BakeOptions small() {
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 6;
  o.threads = 2;
  return o;
}

// Mean front-side irradiance (rgb) over the texels of the surfaces whose material is `name`.
glm::dvec3 meanIrradiance(const VlfData& d, const std::string& name) {
  glm::dvec3 sum(0.0);
  double area = 0.0;
  for (uint32_t t = 0; t < d.scene.triangles.size(); ++t) {
    if (d.scene.materialOf(d.scene.triangles[t]).name != name) continue;
    const uint32_t T = d.layout.res[t];
    for (uint32_t x = d.layout.offset[t]; x < d.layout.offset[t] + T * T; ++x) {
      const float* e = d.irradiance.data() + 6 * size_t(x);
      sum += double(d.layout.texelArea[t]) * glm::dvec3(e[0], e[1], e[2]);
      area += d.layout.texelArea[t];
    }
  }
  EXPECT_GT(area, 0.0) << name;
  return sum / area;
}

double lightArea(const Scene& s) {
  double a = 0.0;
  for (const Triangle& t : s.triangles)
    if (s.materialOf(t).emissive()) a += t.area();
  return a;
}

TEST(VlfGltf, CornellBoxAsGltfAndGlbMatchesTheObjTriangleForTriangle) {
  const Scene obj = load(kCornell);
  for (const std::string name : {"cornell.gltf", "cornell.glb"}) {
    const Scene g = load(convert(name));
    ASSERT_EQ(g.triangles.size(), obj.triangles.size()) << name;
    EXPECT_EQ(g.duplicatesDropped, obj.duplicatesDropped);
    EXPECT_EQ(g.surfaces.size(), obj.surfaces.size());
    for (size_t t = 0; t < obj.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(g.triangles[t].p[k], obj.triangles[t].p[k]) << name << " triangle " << t;
      EXPECT_EQ(g.triangles[t].surface, obj.triangles[t].surface);
      const Material &a = g.materialOf(g.triangles[t]), &b = obj.materialOf(obj.triangles[t]);
      EXPECT_EQ(a.name, b.name);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a.kd[c], b.kd[c], 1e-6f);
        EXPECT_NEAR(a.ke[c], b.ke[c], 1e-5f);  // Ke = emissiveFactor x emissive strength
        EXPECT_EQ(a.ks[c], 0.0f);
      }
    }
    BakeStats so, sg;
    const VlfData a = bakeScene(obj, small(), &so), b = bakeScene(g, small(), &sg);
    ASSERT_EQ(a.irradiance.size(), b.irradiance.size());
    double peak = 0.0, worst = 0.0;
    for (size_t i = 0; i < a.irradiance.size(); ++i) {
      peak = std::max(peak, double(a.irradiance[i]));
      worst = std::max(worst, double(std::abs(a.irradiance[i] - b.irradiance[i])));
    }
    EXPECT_LE(worst, 1e-5 * peak) << name << ": worst texel difference " << worst << " of " << peak;
    EXPECT_NEAR(sg.emitted, so.emitted, 1e-6 * so.emitted);
    EXPECT_TRUE(b.emission.empty());  // untextured: nothing extra in the .vlf
    std::printf("%s: %zu irradiance floats, worst |glTF - OBJ| %.3g (peak %.4g)\n", name.c_str(),
                a.irradiance.size(), worst, peak);
  }
}

TEST(VlfGltf, NodeTransformsAndAMirroredNodeAreApplied) {
  const Scene obj = load(kCornell);
  const Scene g = load(convert("cornell_transforms.glb", "--transforms"));
  ASSERT_EQ(g.triangles.size(), obj.triangles.size());
  double worst = 0.0;
  for (size_t t = 0; t < obj.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, double(glm::length(g.triangles[t].p[k] - obj.triangles[t].p[k])));
    // Same front side, the mirrored leftWall node included (its winding was reversed).
    EXPECT_GT(glm::dot(g.triangles[t].normal(), obj.triangles[t].normal()), 0.9999f) << t;
  }
  EXPECT_LT(worst, 1e-5);
  const VlfData a = bakeScene(obj, small(), nullptr), b = bakeScene(g, small(), nullptr);
  double worstRelative = 0.0;
  for (const char* m : {"leftWall", "rightWall", "floor", "ceiling", "backWall", "shortBox"}) {
    const glm::dvec3 ea = meanIrradiance(a, m), eb = meanIrradiance(b, m);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(eb[c], ea[c], 1e-3 * ea[c]) << m;
      worstRelative = std::max(worstRelative, std::abs(eb[c] - ea[c]) / ea[c]);
    }
  }
  std::printf(
      "transforms: worst vertex offset %.3g m, worst relative difference of a surface's "
      "mean irradiance %.3g\n",
      worst, worstRelative);
}

TEST(VlfGltf, SplitRedBlueLightLightsTheLeftWallRedAndTheRightWallBlue) {
  const Scene g = load(convert("cornell_split.gltf", "--light-texture split"));
  ASSERT_TRUE(g.hasTexturedEmitters());
  // Le at points of the light: red for u < 0.5 (x left of the light's middle), blue beyond.
  for (uint32_t t = 0; t < g.triangles.size(); ++t) {
    if (!g.materialOf(g.triangles[t]).emissive()) continue;
    for (double b1 : {0.05, 0.3, 0.6}) {
      const double b2 = 0.2;
      const glm::dvec3 p = glm::dvec3(g.triangles[t].p[0]) * (1 - b1 - b2) +
                           glm::dvec3(g.triangles[t].p[1]) * b1 +
                           glm::dvec3(g.triangles[t].p[2]) * b2;
      const Color3f le = g.emission(t, b1, b2);
      if (p.x < -0.02) {
        EXPECT_EQ(le, Color3f(17, 0, 0)) << p.x;
      }
      if (p.x > 0.01) {
        EXPECT_EQ(le, Color3f(0, 0, 17)) << p.x;
      }
    }
  }
  BakeStats st;
  const VlfData d = bakeScene(g, small(), &st);
  ASSERT_FALSE(d.emission.empty());
  const glm::dvec3 left = meanIrradiance(d, "leftWall"), right = meanIrradiance(d, "rightWall");
  std::printf("split light: left wall E = %.4f %.4f %.4f, right wall E = %.4f %.4f %.4f\n", left.x,
              left.y, left.z, right.x, right.y, right.z);
  // Each wall gets more of its near half's colour (the red wall's own reflection adds red to
  // the right wall, so the ratios are not symmetric).
  EXPECT_GT(left.x, 1.3 * left.z);
  EXPECT_GT(right.z, right.x);
  EXPECT_GT(left.x / left.z, 1.5 * right.x / right.z);
  {  // The same with exact direct light (the texture evaluated at each sampled emitter point).
    BakeOptions o = small();
    o.exactDirect = true;
    o.directSamples = 8;
    const VlfData dd = bakeScene(g, o, nullptr);
    const glm::dvec3 l = meanIrradiance(dd, "leftWall"), r = meanIrradiance(dd, "rightWall");
    std::printf(
        "split light, exact direct: left wall E = %.4f %.4f %.4f, right wall E = %.4f "
        "%.4f %.4f\n",
        l.x, l.y, l.z, r.x, r.y, r.z);
    // Exact direct light puts the right wall's R and B about level (the red wall's reflection
    // makes up for the farther red half); the left wall stays clearly red.
    EXPECT_GT(l.x, 1.3 * l.z);
    EXPECT_GT(l.x / l.z, 1.3 * r.x / r.z);
  }
  // Power: pi x the texture-integrated radiance x area; half the light emits (17, 0, 0), half
  // (0, 0, 17): the channel mean is 17 / 3 over the whole area.
  const double expected = std::numbers::pi * lightArea(g) * 17.0 / 3.0;
  EXPECT_NEAR(st.emitted, expected, 1e-5 * expected);
  std::printf("split light: emitted %.6f W, pi x area x mean Le %.6f W\n", st.emitted, expected);
  // And the .vlf keeps the per-texel emission: the shaded light is red on its left.
  const std::string file = dir() + "split.vlf";
  std::string error;
  ASSERT_TRUE(writeVlf(file, d, &error)) << error;
  auto back = readVlf(file, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->emission, d.emission);
  const VlfShading shading(*back);
  int red = 0, blue = 0;
  for (uint32_t t = 0; t < back->scene.triangles.size(); ++t) {
    if (!back->scene.materialOf(back->scene.triangles[t]).emissive()) continue;
    const Triangle& tri = back->scene.triangles[t];
    for (double b1 = 0.02; b1 < 1.0; b1 += 0.07)
      for (double b2 = 0.02; b1 + b2 < 1.0; b2 += 0.07) {
        const double x = tri.p[0].x * (1 - b1 - b2) + tri.p[1].x * b1 + tri.p[2].x * b2;
        const Color3f L = shading.radiance(t, float(b1), float(b2), glm::dvec3(tri.normal()));
        if (x < -0.1) red += L.x > 10.0f * L.z;
        if (x > 0.1) blue += L.z > 10.0f * L.x;
      }
  }
  EXPECT_GT(red, 10);
  EXPECT_GT(blue, 10);
}

TEST(VlfGltf, UniformTextureEqualsTheUntexturedEmitter) {
  const Scene obj = load(kCornell);
  // Without and with exact direct light (emitter points sampled by the texture's mean power,
  // Le evaluated at the point).
  for (const bool direct : {false, true}) {
    BakeOptions o = small();
    o.exactDirect = direct;
    o.directSamples = 8;
    const VlfData ref = bakeScene(obj, o, nullptr);
    for (int v : {255, 128}) {
      const Scene g =
          load(convert("cornell_uniform.glb", "--light-texture uniform:" + std::to_string(v)));
      ASSERT_TRUE(g.hasTexturedEmitters());
      const double c = v / 255.0;
      const double linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
      const VlfData d = bakeScene(g, o, nullptr);
      // Transport is linear in the emission: E(texture v) = decode(v) x E(untextured).
      double peak = 0.0, worst = 0.0;
      for (size_t i = 0; i < ref.irradiance.size(); ++i) {
        peak = std::max(peak, linear * ref.irradiance[i]);
        worst = std::max(worst, std::abs(d.irradiance[i] - linear * ref.irradiance[i]));
      }
      EXPECT_LE(worst, 1e-5 * peak) << "texel value " << v << (direct ? " --direct" : "");
      std::printf("uniform texture %d (linear %.6f)%s: worst texel difference %.3g of %.4g\n", v,
                  linear, direct ? ", exact direct light" : "", worst, peak);
    }
  }
}

// An MTL map_Ke: a 1 x 1 light quad at height 1 over a 4 x 4 floor, the texture red on the left
// (u < 0.5) and blue on the right; OBJ's v is up the image.
TEST(VlfGltf, MtlMapKeTexturedEmitterLightsTheFloorBelowEachHalf) {
  const std::string d = dir();
  RgbImage tex(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      float* p = tex.at(x, y);
      p[0] = x < 4 ? 1.0f : 0.0f;
      p[2] = x < 4 ? 0.0f : 1.0f;
    }
  std::string error;
  ASSERT_TRUE(writeSrgbPng(d + "mapke.png", tex, &error)) << error;
  std::ofstream(d + "mapke.mtl") << "newmtl floor\nKd 0.5 0.5 0.5\n"
                                    "newmtl lamp\nKd 0 0 0\nKe 5 5 5\nmap_Ke mapke.png\n";
  std::ofstream(d + "mapke.obj") << "mtllib mapke.mtl\n"
                                    "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
                                    "v -0.5 1 -0.5\nv 0.5 1 -0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\n"
                                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                    "g floor\nusemtl floor\nf 1 4 3 2\n"
                                    "g lamp\nusemtl lamp\nf 5/1 6/2 7/3 8/4\n";
  const Scene s = load(d + "mapke.obj");
  ASSERT_TRUE(s.hasTexturedEmitters());
  uint32_t lamp = 0;
  for (uint32_t t = 0; t < s.triangles.size(); ++t)
    if (s.materialOf(s.triangles[t]).emissive()) lamp = t;
  EXPECT_LT(s.triangles[lamp].normal().y, -0.99f);
  // The lamp's left (x < 0) is red, its right blue: emission at points and over triangles.
  BakeOptions o = small();
  o.texel = 0.125;
  BakeStats st;
  const VlfData v = bakeScene(s, o, &st);
  double areaLamp = 0.0;
  for (const Triangle& t : s.triangles)
    if (s.materialOf(t).emissive()) areaLamp += t.area();
  EXPECT_NEAR(st.emitted, std::numbers::pi * areaLamp * 5.0 * (0.5 + 0.5) / 3.0, 1e-5 * st.emitted);
  // Floor under the left half: more red than blue; under the right half the reverse.
  glm::dvec3 left(0.0), right(0.0);
  for (uint32_t t = 0; t < s.triangles.size(); ++t) {
    if (s.materialOf(s.triangles[t]).emissive()) continue;
    const uint32_t T = v.layout.res[t];
    for (uint32_t j = 0; j < T; ++j)
      for (uint32_t i = 0; i + j < T; ++i) {
        const double b1 = (i + 1.0 / 3) / T, b2 = (j + 1.0 / 3) / T;
        const Triangle& tri = s.triangles[t];
        const double x = tri.p[0].x * (1 - b1 - b2) + tri.p[1].x * b1 + tri.p[2].x * b2;
        const float* e =
            v.irradiance.data() + 6 * size_t(v.layout.texelOf(t, float(b1), float(b2)));
        if (std::abs(x) > 0.25 && std::abs(x) < 0.75)
          (x < 0 ? left : right) += glm::dvec3(e[0], e[1], e[2]);
      }
  }
  std::printf("map_Ke floor: left E %.3f %.3f %.3f, right E %.3f %.3f %.3f\n", left.x, left.y,
              left.z, right.x, right.y, right.z);
  EXPECT_GT(left.x, 1.5 * left.z);
  EXPECT_GT(right.z, 1.5 * right.x);
  // The path tracer sees the same texture: looking up at the lamp's left and right halves.
  const RayScene rays(s);
  for (double x : {-0.25, 0.25}) {
    Camera cam;
    cam.eye = {x, 0.5, 0.0};
    cam.target = {x, 1.0, 0.0};
    cam.up = {0, 0, -1};
    cam.fovDegrees = 1.0;
    cam.width = cam.height = 1;
    ReferenceOptions ro;
    ro.samples = 4;
    ro.threads = 1;
    const ReferenceResult r = renderReference(s, rays, cam, ro);
    const float* L = r.mean.at(0, 0);
    EXPECT_FLOAT_EQ(L[0], x < 0 ? 5.0f : 0.0f) << x;
    EXPECT_FLOAT_EQ(L[2], x < 0 ? 0.0f : 5.0f) << x;
  }
}

// A 2 x 2 textured floor (Kd 0.9 as factor) under a white ceiling, a 0.5 x 0.5 lamp between
// them facing down; written as OBJ here (with a map_Kd when `mapKd` names an image) and converted
// to glTF by obj_to_gltf.py --albedo-texture.
std::string albedoRoom(const std::string& name, const std::string& mapKd = "") {
  const std::string d = dir();
  std::ofstream(d + name + ".mtl") << "newmtl floor\nKd 0.9 0.9 0.9\n"
                                   << (mapKd.empty() ? "" : "map_Kd " + mapKd + "\n")
                                   << "newmtl ceiling\nKd 0.8 0.8 0.8\n"
                                      "newmtl light\nKd 0 0 0\nKe 20 20 20\n";
  // Floor UVs as obj_to_gltf.py writes them: u = (x + 1) / 2, v = (z + 1) / 2 (glTF), so the
  // OBJ's vt is (u, 1 - v).
  std::ofstream(d + name + ".obj")
      << "mtllib " << name << ".mtl\n"
      << "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
         "v -1 1.5 -1\nv 1 1.5 -1\nv 1 1.5 1\nv -1 1.5 1\n"
         "v -0.25 1.4 -0.25\nv 0.25 1.4 -0.25\nv 0.25 1.4 0.25\nv -0.25 1.4 0.25\n"
         "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\n"
         "g floor\nusemtl floor\nf 1/1 4/4 3/3\nf 1/1 3/3 2/2\n"
         "g ceiling\nusemtl ceiling\nf 5 6 7\nf 5 7 8\n"
         "g light\nusemtl light\nf 9 10 11\nf 9 11 12\n";
  return d + name + ".obj";
}

// Mean over the floor texels whose centre lies at lo < x < hi of what `f` gives per texel.
template <typename F>
glm::dvec3 floorMean(const VlfData& d, const std::string& material, double lo, double hi, F f) {
  glm::dvec3 sum(0.0);
  int n = 0;
  for (uint32_t t = 0; t < d.scene.triangles.size(); ++t) {
    if (d.scene.materialOf(d.scene.triangles[t]).name != material) continue;
    const Triangle& tri = d.scene.triangles[t];
    const uint32_t T = d.layout.res[t];
    for (uint32_t j = 0; j < T; ++j)
      for (uint32_t i = 0; i + j < T; ++i) {
        const float b1 = float((i + 1.0 / 3) / T), b2 = float((j + 1.0 / 3) / T);
        const double x = tri.p[0].x * (1 - b1 - b2) + tri.p[1].x * b1 + tri.p[2].x * b2;
        if (x <= lo || x >= hi) continue;
        sum += f(t, b1, b2);
        ++n;
      }
  }
  EXPECT_GT(n, 10) << material << " " << lo << ".." << hi;
  return sum / double(std::max(n, 1));
}

// Per-texel albedo (issue 6): the floor's base-colour texture is (255, 128, 128) left of x = 0 and
// (128, 128, 255) right of it (sRGB: 1 and 0.216). The floor's radiance follows the texture (the
// ratio of the halves' radiance is the ratio of their albedos, the green channel, equal on both
// halves, measures how symmetric the VLF's irradiance is), the ceiling above each half takes
// its colour (colour bleeding from the per-texel albedo), the .vlf keeps the albedo per texel,
// and the same image as an MTL map_Kd gives the same bake.
TEST(VlfGltf, TexturedAlbedoFollowsTheTextureAndBleeds) {
  const std::string obj = albedoRoom("albedo_room");
  const std::string gltf = dir() + "albedo_room.gltf";
  const std::string cmd =
      "python3 " GLCAVE_OBJ_TO_GLTF " '" + obj + "' '" + gltf + "' --albedo-texture floor=split";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Scene g = load(gltf);
  ASSERT_TRUE(g.hasTexturedAlbedo());
  BakeOptions o = small();
  o.frequency = 8;
  o.resolution = 64;
  o.iterations = 4;
  BakeStats st;
  const VlfData d = bakeScene(g, o, &st);
  ASSERT_EQ(d.albedo.size(), size_t{3} * d.layout.count);
  const std::string file = dir() + "albedo_room.vlf";
  std::string error;
  ASSERT_TRUE(writeVlf(file, d, &error)) << error;
  auto back = readVlf(file, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->albedo, d.albedo);
  const VlfShading shading(*back);
  auto radiance = [&](uint32_t t, float b1, float b2) {
    return glm::dvec3(shading.radiance(t, b1, b2, glm::dvec3(0, 1, 0)));
  };
  auto irradiance = [&](uint32_t t, float b1, float b2) {
    const float* e = back->irradiance.data() + 6 * size_t(back->layout.texelOf(t, b1, b2));
    return glm::dvec3(e[0], e[1], e[2]);
  };
  const double hi = 1.0, lo = std::pow((128 / 255.0 + 0.055) / 1.055, 2.4);  // sRGB 255, 128
  const glm::dvec3 left = floorMean(*back, "floor", -0.9, -0.15, radiance);
  const glm::dvec3 right = floorMean(*back, "floor", 0.15, 0.9, radiance);
  const glm::dvec3 ratio = left / right;
  std::printf(
      "textured floor: left L %.4f %.4f %.4f, right L %.4f %.4f %.4f; ratio R %.3f (albedo "
      "ratio %.3f), G %.3f (1), B %.3f (%.3f)\n",
      left.x, left.y, left.z, right.x, right.y, right.z, ratio.x, hi / lo, ratio.y, ratio.z,
      lo / hi);
  EXPECT_NEAR(ratio.y, 1.0, 0.05);  // the irradiance's asymmetry: the discretisation error
  EXPECT_NEAR(ratio.x / (hi / lo), 1.0, 0.08);
  EXPECT_NEAR(ratio.z / (lo / hi), 1.0, 0.08);
  // Each texel's radiance is its albedo x E / pi: a floor texel on the left is red, on the
  // right blue.
  for (uint32_t t = 0; t < back->scene.triangles.size(); ++t)
    if (back->scene.materialOf(back->scene.triangles[t]).name == "floor") {
      const Color3f a = back->albedoOf(t, back->layout.texelOf(t, 0.2f, 0.2f));
      EXPECT_TRUE(a.x > 2 * a.z || a.z > 2 * a.x) << a.x << " " << a.z;
    }
  // Colour bleeding: the ceiling over the red half is redder than over the blue half.
  const glm::dvec3 cl = floorMean(*back, "ceiling", -0.9, -0.4, irradiance);
  const glm::dvec3 cr = floorMean(*back, "ceiling", 0.4, 0.9, irradiance);
  std::printf("ceiling E: over the left half %.4f %.4f %.4f, over the right %.4f %.4f %.4f\n", cl.x,
              cl.y, cl.z, cr.x, cr.y, cr.z);
  EXPECT_GT(cl.x / cl.z, 1.2);
  EXPECT_GT(cr.z / cr.x, 1.2);
  // The same image as an MTL map_Kd (nearest, clamp: the same sampler as the converter's).
  const Scene m = load(albedoRoom("albedo_room_mtl", "albedo_room_albedo.png"));
  ASSERT_TRUE(m.hasTexturedAlbedo());
  ASSERT_EQ(m.triangles.size(), g.triangles.size());
  const VlfData dm = bakeScene(m, o, nullptr);
  double peak = 0.0, worst = 0.0, worstAlbedo = 0.0;
  for (size_t i = 0; i < d.irradiance.size(); ++i) {
    peak = std::max(peak, double(d.irradiance[i]));
    worst = std::max(worst, double(std::abs(d.irradiance[i] - dm.irradiance[i])));
  }
  for (size_t i = 0; i < d.albedo.size(); ++i)
    worstAlbedo = std::max(worstAlbedo, double(std::abs(d.albedo[i] - dm.albedo[i])));
  EXPECT_LE(worstAlbedo, 1e-6);
  EXPECT_LE(worst, 1e-5 * peak);
  std::printf("map_Kd vs glTF base colour: worst albedo difference %.3g, irradiance %.3g of %.4g\n",
              worstAlbedo, worst, peak);
}

// A constant base-colour texture V equals the factor-only material with Kd x decode(V): 255
// exactly the untextured bake, 128 the bake with Kd scaled by 0.216.
TEST(VlfGltf, UniformAlbedoTextureEqualsTheFactorOnlyMaterial) {
  const std::string obj = albedoRoom("uniform_room");
  BakeOptions o = small();
  for (int v : {255, 128}) {
    const std::string gltf = dir() + "uniform_room" + std::to_string(v) + ".glb";
    const std::string cmd = "python3 " GLCAVE_OBJ_TO_GLTF " '" + obj + "' '" + gltf +
                            "' --albedo-texture floor=uniform:" + std::to_string(v);
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const Scene g = load(gltf);
    ASSERT_TRUE(g.hasTexturedAlbedo());
    const double c = v / 255.0;
    const double linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    Scene plain = load(obj);
    for (Material& mat : plain.materials)
      if (mat.name == "floor") mat.kd *= float(linear);
    const VlfData a = bakeScene(plain, o, nullptr), b = bakeScene(g, o, nullptr);
    ASSERT_EQ(a.irradiance.size(), b.irradiance.size());
    double peak = 0.0, worst = 0.0;
    for (size_t i = 0; i < a.irradiance.size(); ++i) {
      peak = std::max(peak, double(a.irradiance[i]));
      worst = std::max(worst, double(std::abs(a.irradiance[i] - b.irradiance[i])));
    }
    EXPECT_LE(worst, 1e-5 * peak) << v;
    double worstAlbedo = 0.0;
    for (uint32_t t = 0; t < b.scene.triangles.size(); ++t)
      for (uint32_t x = b.layout.offset[t];
           x < b.layout.offset[t] + b.layout.res[t] * b.layout.res[t]; ++x)
        for (int k = 0; k < 3; ++k)
          worstAlbedo =
              std::max(worstAlbedo, double(std::abs(b.albedoOf(t, x)[k] - a.albedoOf(t, x)[k])));
    EXPECT_LE(worstAlbedo, 1e-6) << v;
    std::printf(
        "uniform albedo texture %d: worst texel albedo difference %.3g, irradiance %.3g of %.4g\n",
        v, worstAlbedo, worst, peak);
  }
}

TEST(VlfGltf, MetallicRoughnessMapsToMirrorAndGlossy) {
  const std::string d = dir();
  // One triangle, positions and texture coordinates (0,0) (1,0) (0,1) in a data URI buffer.
  const float data[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1};
  std::string b64;
  {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(data);
    static const char* A = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < 60; i += 3) {
      const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
      b64 += {A[(v >> 18) & 63], A[(v >> 12) & 63], A[(v >> 6) & 63], A[v & 63]};
    }
  }
  auto write = [&](const std::string& name, const std::string& material, int mode,
                   const std::string& extra = "") {
    std::ofstream(d + name)
        << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
        << R"("meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},)"
        << R"("material":0,"mode":)" << mode << R"(}]}],"materials":[)" << material
        << R"(],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
        << R"("min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5126,"count":3,)"
        << R"("type":"VEC2"}],"bufferViews":[{"buffer":0,"byteLength":36},)"
        << R"({"buffer":0,"byteOffset":36,"byteLength":24}],)" << extra
        << R"("buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,)" << b64
        << R"("}]})";
    return d + name;
  };
  const Scene mirror = load(write(
      "mirror.gltf",
      R"({"pbrMetallicRoughness":{"baseColorFactor":[0.9,0.8,0.7,1],"metallicFactor":1,"roughnessFactor":0}})",
      4));
  ASSERT_EQ(mirror.triangles.size(), 1u);
  const Material& m = mirror.materialOf(mirror.triangles[0]);
  EXPECT_TRUE(m.mirror());
  EXPECT_EQ(m.kd, Color3f(0.0f));
  EXPECT_NEAR(m.ks.x, 0.9f, 1e-6f);
  const Scene glossy = load(write(
      "glossy.gltf",
      R"({"pbrMetallicRoughness":{"baseColorFactor":[0.5,0.5,0.5,1],"metallicFactor":0.5,"roughnessFactor":0.5}})",
      4));
  const Material& gm = glossy.materialOf(glossy.triangles[0]);
  EXPECT_FALSE(gm.mirror());
  EXPECT_TRUE(gm.specular());
  EXPECT_NEAR(gm.kd.x, 0.25f, 1e-6f);
  EXPECT_NEAR(gm.ks.x, 0.25f, 1e-6f);
  EXPECT_NEAR(gm.ns, 7.5f, 1e-4f);  // alpha = 0.25: 1 / (2 alpha^2) - 1/2
  // A base-colour texture is the albedo per point: a 2 x 1 image, white left, black right,
  // nearest-filtered; the UV triangle u + v <= 1 has 3/4 of its area on the white half.
  RgbImage half(2, 1);
  half.at(0, 0)[0] = half.at(0, 0)[1] = half.at(0, 0)[2] = 1.0f;
  std::string error;
  ASSERT_TRUE(writeSrgbPng(d + "half.png", half, &error)) << error;
  const std::string nearest =
      R"("samplers":[{"magFilter":9728}],"textures":[{"source":0,"sampler":0}],)"
      R"("images":[{"uri":"half.png"}],)";
  const Scene textured =
      load(write("based.gltf",
                 R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":0,)"
                 R"("baseColorTexture":{"index":0}}})",
                 4, nearest));
  const Material& tm = textured.materialOf(textured.triangles[0]);
  ASSERT_TRUE(textured.hasTexturedAlbedo());
  EXPECT_GE(tm.albedoTexture, 0);
  EXPECT_EQ(textured.textures[size_t(tm.albedoTexture)].filter, Texture::Filter::Nearest);
  // No minFilter in the sampler: mipmaps, as glcave-host's default LINEAR_MIPMAP_LINEAR.
  EXPECT_TRUE(textured.textures[size_t(tm.albedoTexture)].mipmaps);
  for (const auto& [minFilter, mipmaps] : {std::pair{9728, false}, std::pair{9729, false},
                                           std::pair{9984, true}, std::pair{9987, true}}) {
    const Scene sampled = load(
        write("sampled.gltf",
              R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":0,)"
              R"("baseColorTexture":{"index":0}}})",
              4,
              R"("samplers":[{"magFilter":9728,"minFilter":)" + std::to_string(minFilter) +
                  R"(}],"textures":[{"source":0,"sampler":0}],"images":[{"uri":"half.png"}],)"));
    const Material& sm = sampled.materialOf(sampled.triangles[0]);
    ASSERT_GE(sm.albedoTexture, 0);
    EXPECT_EQ(sampled.textures[size_t(sm.albedoTexture)].mipmaps, mipmaps) << minFilter;
  }
  EXPECT_NEAR(tm.kd.x, 0.8f, 1e-6f);  // the factor; the texture multiplies it per point
  EXPECT_FALSE(tm.specular());
  const glm::dvec2 whole[3] = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NEAR(textured.meanAlbedo(0, whole).x, 0.6, 1e-6);
  EXPECT_NEAR(textured.meanAlbedo(0, whole).z, 0.6, 1e-6);
  EXPECT_EQ(textured.albedo(0, 0.1, 0.1), Color3f(0.8f));  // u 0.1: white
  EXPECT_EQ(textured.albedo(0, 0.8, 0.1), Color3f(0.0f));  // u 0.8: black
  // Metallic 0.5 with the texture: Kd per point = 0.8 x 0.5 x texel, Ks the primitive's mean
  // base colour x 0.5 = 0.8 x 0.75 x 0.5.
  const Scene metal = load(
      write("metal.gltf",
            R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":0.5,)"
            R"("roughnessFactor":0.5,"baseColorTexture":{"index":0}}})",
            4, nearest));
  const Material& mm = metal.materialOf(metal.triangles[0]);
  EXPECT_NEAR(mm.ks.x, 0.3f, 1e-6f);
  EXPECT_NEAR(mm.kd.x, 0.4f, 1e-6f);
  EXPECT_NEAR(metal.albedo(0, 0.1, 0.1).x, 0.4f, 1e-6f);
  EXPECT_EQ(metal.albedo(0, 0.8, 0.1), Color3f(0.0f));
  // ... and Ks per point = 0.8 x 0.5 x texel (Material::specularTexture; issue 6), its exact mean
  // over the triangle the material's Ks.
  ASSERT_TRUE(metal.hasTexturedSpecular());
  EXPECT_GE(mm.specularTexture, 0);
  EXPECT_NEAR(mm.ksFactor.x, 0.4f, 1e-6f);
  EXPECT_NEAR(metal.specular(0, 0.1, 0.1).x, 0.4f, 1e-6f);
  EXPECT_EQ(metal.specular(0, 0.8, 0.1), Color3f(0.0f));
  EXPECT_NEAR(metal.meanSpecular(0, whole).x, 0.3, 1e-6);
  // A pure metal (metallic 1, roughness 0) with the texture: no diffuse albedo texture, Ks the
  // texture per point and per texel (the exact footprint mean: texels left of u = 0.5 are 0.8,
  // right of it 0, those across it between), area-weighted over the texels the mean 0.6.
  const Scene pure =
      load(write("pure.gltf",
                 R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":1,)"
                 R"("roughnessFactor":0,"baseColorTexture":{"index":0}}})",
                 4, nearest));
  const Material& pm = pure.materialOf(pure.triangles[0]);
  EXPECT_TRUE(pm.mirror());
  EXPECT_EQ(pm.kd, Color3f(0.0f));
  EXPECT_FALSE(pure.hasTexturedAlbedo());
  ASSERT_TRUE(pure.hasTexturedSpecular());
  EXPECT_NEAR(pm.ks.x, 0.6f, 1e-6f);
  EXPECT_NEAR(pure.specular(0, 0.1, 0.1).x, 0.8f, 1e-6f);
  EXPECT_EQ(pure.specular(0, 0.8, 0.1), Color3f(0.0f));
  const TexelLayout layout = TexelLayout::make(pure, 0.1f);
  const std::vector<float> ks = texelSpecular(pure, layout);
  ASSERT_EQ(ks.size(), size_t{3} * layout.count);
  double weighted = 0.0;
  int white = 0, black = 0;
  for (uint32_t x = 0; x < layout.count; ++x) {
    EXPECT_TRUE(ks[3 * x] >= 0.0f && ks[3 * x] <= 0.8f + 1e-6f) << x;
    weighted += ks[3 * x] / double(layout.count);
    white += std::abs(ks[3 * x] - 0.8f) < 1e-6f;
    black += ks[3 * x] == 0.0f;
  }
  EXPECT_NEAR(weighted, 0.6, 1e-6);
  EXPECT_GT(white, 10);
  EXPECT_GT(black, 10);
  // The same image as emissive texture (factor 1, strength 4): Le per point, mean 4 x 0.75.
  const Scene lit =
      load(write("lit.gltf",
                 R"({"pbrMetallicRoughness":{"metallicFactor":0},"emissiveFactor":[1,1,1],)"
                 R"("emissiveTexture":{"index":0},)"
                 R"("extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":4}}})",
                 4, nearest));
  EXPECT_NEAR(lit.meanEmission(0).x, 3.0, 1e-9);
  EXPECT_EQ(lit.emission(0, 0.1, 0.1), Color3f(4.0f));  // u 0.1: white
  EXPECT_EQ(lit.emission(0, 0.8, 0.1), Color3f(0.0f));  // u 0.8: black
  // Without a sampler glTF's default filter is linear: between the texel centres u 0.25
  // (white) and 0.75 (black) the emission falls linearly, and wraps (repeat) beyond.
  const Scene smooth =
      load(write("smooth.gltf",
                 R"({"pbrMetallicRoughness":{"metallicFactor":0},"emissiveFactor":[1,1,1],)"
                 R"("emissiveTexture":{"index":0}})",
                 4, R"("textures":[{"source":0}],"images":[{"uri":"half.png"}],)"));
  EXPECT_NEAR(smooth.emission(0, 0.25, 0.1).x, 1.0f, 1e-6f);
  EXPECT_NEAR(smooth.emission(0, 0.5, 0.1).x, 0.5f, 1e-6f);
  EXPECT_NEAR(smooth.emission(0, 0.6, 0.1).x, 0.3f, 1e-6f);
  EXPECT_NEAR(smooth.emission(0, 0.1, 0.1).x, 0.7f, 1e-6f);  // u -0.25 wraps to black
  // An accessor claiming 1e15 elements: one line, no allocation of them.
  {
    std::ifstream in(write("huge.gltf", R"({"name":"h"})", 4));
    std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t at = json.find(R"("count":3,"type":"VEC3")");
    ASSERT_NE(at, std::string::npos);
    json.replace(at, 9, R"("count":1000000000000000)");
    std::ofstream(d + "huge.gltf") << json;
    const std::string e = loadError(d + "huge.gltf");
    std::printf("huge accessor: %s\n", e.c_str());
  }
  // A non-triangle primitive: one line naming the primitive and its mode.
  const std::string points = write("points.gltf", R"({"name":"p"})", 0);
  const std::string e = loadError(points);
  EXPECT_NE(e.find("mode 0 (points)"), std::string::npos) << e;
  EXPECT_NE(e.find("only triangle primitives"), std::string::npos) << e;
}

// One triangle (0,0,0) (1,0,0) (0,1,0) with two texture coordinate sets, a base-colour and an
// emissive texture (`grid.png`, linear, repeat) whose references are `baseRef` and `emissiveRef`.
std::string uvTriangle(const std::string& name, const glm::dvec2 (&uv0)[3],
                       const glm::dvec2 (&uv1)[3], const std::string& baseRef,
                       const std::string& emissiveRef) {
  std::vector<float> data = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (const auto* uv : {uv0, uv1})
    for (int k = 0; k < 3; ++k) data.insert(data.end(), {float(uv[k].x), float(uv[k].y)});
  std::string b64;
  const unsigned char* p = reinterpret_cast<const unsigned char*>(data.data());
  static const char* A = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const size_t bytes = data.size() * 4;  // 84, a multiple of 3
  for (size_t i = 0; i < bytes; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    b64 += {A[(v >> 18) & 63], A[(v >> 12) & 63], A[(v >> 6) & 63], A[v & 63]};
  }
  const std::string path = dir() + name;
  std::ofstream(path)
      << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      << R"("meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1,)"
      << R"("TEXCOORD_1":2},"material":0}]}],"materials":[{"pbrMetallicRoughness":)"
      << R"({"metallicFactor":0,"baseColorTexture":)" << baseRef
      << R"(},"emissiveFactor":[1,1,1],"emissiveTexture":)" << emissiveRef << R"(}],)"
      << R"("textures":[{"source":0}],"images":[{"uri":"grid.png"}],)"
      << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
      << R"("min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5126,"count":3,)"
      << R"("type":"VEC2"},{"bufferView":2,"componentType":5126,"count":3,"type":"VEC2"}],)"
      << R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,)"
      << R"("byteLength":24},{"buffer":0,"byteOffset":60,"byteLength":24}],)"
      << R"("buffers":[{"byteLength":84,"uri":"data:application/octet-stream;base64,)" << b64
      << R"("}]})";
  return path;
}

// KHR_texture_transform (offset, rotation, scale, texCoord) on the base-colour and emissive
// textures: the same per-texel albedo and emission as the same texture at UVs transformed
// beforehand (uv' = T(offset) R(rotation) S(scale) uv, R = [[cos, sin], [-sin, cos]]).
TEST(VlfGltf, TextureTransformEqualsPreTransformedUvs) {
  RgbImage grid(4, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) grid.at(x, y)[c] = float((x * 5 + y * 3 + c * 7) % 11) / 10.0f;
  std::string error;
  ASSERT_TRUE(writeSrgbPng(dir() + "grid.png", grid, &error)) << error;
  const glm::dvec2 a[3] = {{0, 0}, {1, 0}, {0, 1}}, b[3] = {{0.1, 0.2}, {0.9, 0.3}, {0.4, 0.8}};
  auto transform = [](const glm::dvec2(&in)[3], glm::dvec2 offset, double r, glm::dvec2 scale,
                      glm::dvec2(&out)[3]) {
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 s = in[k] * scale;
      out[k] = {std::cos(r) * s.x + std::sin(r) * s.y + offset.x,
                -std::sin(r) * s.x + std::cos(r) * s.y + offset.y};
    }
  };
  // Base colour: TEXCOORD_0 under offset (0.3, -0.2), rotation 0.5, scale (2, 0.7); emissive:
  // the reference names TEXCOORD_0, the extension's texCoord 1 replaces it, under offset
  // (-1.5, 0.25), rotation -2, scale (0.5, 3). UVs beyond 0..1 wrap (repeat).
  glm::dvec2 ta[3], tb[3];
  transform(a, {0.3, -0.2}, 0.5, {2, 0.7}, ta);
  transform(b, {-1.5, 0.25}, -2.0, {0.5, 3}, tb);
  const Scene transformed = load(uvTriangle(
      "transformed.gltf", a, b,
      R"({"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.3,-0.2],"rotation":0.5,"scale":[2,0.7]}}})",
      R"({"index":0,"texCoord":0,"extensions":{"KHR_texture_transform":{"offset":[-1.5,0.25],"rotation":-2,"scale":[0.5,3],"texCoord":1}}})"));
  const Scene pre = load(
      uvTriangle("pretransformed.gltf", ta, tb, R"({"index":0})", R"({"index":0,"texCoord":1})"));
  const Scene plain =
      load(uvTriangle("untransformed.gltf", a, b, R"({"index":0})", R"({"index":0,"texCoord":1})"));
  ASSERT_EQ(transformed.triangles.size(), 1u);
  ASSERT_EQ(pre.triangles.size(), 1u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(transformed.triangles[0].uvAlbedo[k].x, ta[k].x, 1e-6) << k;
    EXPECT_NEAR(transformed.triangles[0].uvAlbedo[k].y, ta[k].y, 1e-6) << k;
    EXPECT_NEAR(transformed.triangles[0].uv[k].x, tb[k].x, 1e-6) << k;
    EXPECT_NEAR(transformed.triangles[0].uv[k].y, tb[k].y, 1e-6) << k;
  }
  // Per texel (16 x 16 texels over the triangle): albedo and emission as the bake computes them.
  const TexelLayout layout = TexelLayout::make(transformed, 1.0f / 16.0f);
  ASSERT_GT(layout.count, 100u);
  auto maxDiff = [](const std::vector<float>& x, const std::vector<float>& y) {
    EXPECT_EQ(x.size(), y.size());
    double m = 0.0;
    for (size_t i = 0; i < std::min(x.size(), y.size()); ++i)
      m = std::max(m, double(std::abs(x[i] - y[i])));
    return m;
  };
  const double albedo = maxDiff(texelAlbedo(transformed, layout), texelAlbedo(pre, layout));
  const double emission = maxDiff(texelEmission(transformed, layout), texelEmission(pre, layout));
  // Without the transform the texels differ (the test can fail).
  const double albedoPlain = maxDiff(texelAlbedo(plain, layout), texelAlbedo(pre, layout));
  const double emissionPlain = maxDiff(texelEmission(plain, layout), texelEmission(pre, layout));
  std::printf(
      "KHR_texture_transform: %u texels, albedo max difference %.3g (untransformed %.3g), "
      "emission %.3g (untransformed %.3g)\n",
      layout.count, albedo, albedoPlain, emission, emissionPlain);
  EXPECT_LT(albedo, 1e-5);
  EXPECT_LT(emission, 1e-5);
  EXPECT_GT(albedoPlain, 0.05);
  EXPECT_GT(emissionPlain, 0.05);
  // Bad extension values: one line each, naming the material, the texture and the field.
  const struct {
    const char* ext;
    const char* field;
  } bad[] = {{R"({"offset":[1]})", "offset"},
             {R"({"scale":[1,"a"]})", "scale"},
             {R"({"rotation":"x"})", "rotation"},
             {R"({"texCoord":-1})", "texCoord"},
             {R"({"texCoord":0.5})", "texCoord"}};
  for (const auto& [ext, field] : bad) {
    const std::string e = loadError(
        uvTriangle("bad_transform.gltf", a, b,
                   std::string(R"({"index":0,"extensions":{"KHR_texture_transform":)") + ext + "}}",
                   R"({"index":0})"));
    EXPECT_NE(e.find("baseColorTexture KHR_texture_transform"), std::string::npos) << e;
    EXPECT_NE(e.find(field), std::string::npos) << e;
    std::printf("bad KHR_texture_transform %s: %s\n", ext, e.c_str());
  }
  // A transform that carries the UVs beyond +-1e6 is refused like such UVs.
  const std::string far = loadError(uvTriangle(
      "far_transform.gltf", a, b,
      R"({"index":0,"extensions":{"KHR_texture_transform":{"scale":[1e7,1]}}})", R"({"index":0})"));
  EXPECT_NE(far.find("beyond"), std::string::npos) << far;
}

TEST(VlfGltf, BadFilesGiveOneLineEach) {
  const std::string d = dir();
  // Truncated .gltf and .glb: the first half of a good file.
  for (const std::string ext : {".gltf", ".glb"}) {
    const std::string good = convert("good_cut" + ext), name = "bad_cut" + ext;
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(d + name, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    const std::string e = loadError(d + name);
    std::printf("truncated %s: %s\n", name.c_str(), e.c_str());
  }
  // A missing buffer: the .bin next to the .gltf removed.
  {
    const std::string g = convert("nobuffer.gltf");
    fs::remove(d + "nobuffer.bin");
    const std::string e = loadError(g);
    EXPECT_NE(e.find("nobuffer.bin"), std::string::npos) << e;
    std::printf("missing buffer: %s\n", e.c_str());
  }
  // A missing emissive texture image.
  {
    const std::string g = convert("noimage.gltf", "--light-texture split");
    fs::remove(d + "noimage_light.png");
    const std::string e = loadError(g);
    EXPECT_NE(e.find("emissiveTexture"), std::string::npos) << e;
    EXPECT_NE(e.find("noimage_light.png"), std::string::npos) << e;
    std::printf("missing emissive image: %s\n", e.c_str());
  }
  // A non-triangle primitive written by the converter (lines).
  {
    const std::string e = loadError(convert("lines.glb", "--mode 1"));
    EXPECT_NE(e.find("mode 1 (lines)"), std::string::npos) << e;
    std::printf("lines primitive: %s\n", e.c_str());
  }
  // A missing map_Ke image of an MTL.
  {
    std::ofstream(d + "nomap.mtl") << "newmtl lamp\nKe 1 1 1\nmap_Ke gone.png\n";
    std::ofstream(d + "nomap.obj") << "mtllib nomap.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
                                      "usemtl lamp\nf 1/1 2/1 3/1\n";
    const std::string e = loadError(d + "nomap.obj");
    EXPECT_NE(e.find("map_Ke"), std::string::npos) << e;
    EXPECT_NE(e.find("gone.png"), std::string::npos) << e;
  }
  // A file that is not there.
  loadError(d + "absent.glb");
}

// Every prefix length and many single-byte corruptions of a .glb (with an embedded emissive PNG):
// each loads or fails with one line naming the file; none crashes.
TEST(VlfGltf, CutAndCorruptedGlbNeverCrash) {
  const std::string good = convert("fuzz_good.glb", "--light-texture split");
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  const std::string bad = dir() + "fuzz.glb";
  int loaded = 0, refused = 0;
  auto check = [&](const std::string& b) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << b;
    std::string error;
    auto s = loadScene(bad, &error);
    if (s) {
      ++loaded;
      return;
    }
    ++refused;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    EXPECT_EQ(error.rfind(bad, 0), 0u) << error;
  };
  for (size_t n = 0; n < bytes.size(); n += 37) check(bytes.substr(0, n));
  uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int k = 0; k < 300; ++k) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    std::string b = bytes;
    b[size_t(x % b.size())] = char(x >> 40);
    check(b);
  }
  std::printf("cut and corrupted .glb: %d loaded, %d refused with one line\n", loaded, refused);
  EXPECT_GT(refused, int(bytes.size() / 37));
}

}  // namespace
}  // namespace glcave::vlf
