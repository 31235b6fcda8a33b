// The GPU renderer (GL 3.3 core, headless EGL on llvmpipe) against the CPU renderer of the same
// VLF: same pixel centres, same texels, same direction lookup (in float on the GPU).
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "vlfplugin/bake.h"
#include "vlfplugin/render_cpu.h"
#include "vlfplugin/render_gl.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

// `gpu_image`, when given, gets the GPU's image.
void expectGpuMatchesCpu(const VlfData& d, const Camera& cam, const char* what,
                         RgbImage* gpu_image = nullptr) {
  std::string error;
  auto gpu = GlVlfRenderer::create(d, &error);
  ASSERT_TRUE(gpu) << error;
  RgbImage g;
  GpuTiming t;
  // Three frames: the state one frame leaves behind must not change the next (it did: the
  // direction pass's depth and stencil write masks kept the next frame's clear from clearing).
  for (int frame = 0; frame < 3; ++frame) ASSERT_TRUE(gpu->render(cam, &g, &t, &error)) << error;
  // The paper's separate direction pass gives the same image as the merged final pass.
  RgbImage sep;
  gpu->setSeparatePasses(true);
  ASSERT_TRUE(gpu->render(cam, &sep, &t, &error)) << error;
  EXPECT_LT(compareImages(sep, g).maxError, 1e-6) << what;
  // The depth pre-pass (the default) keeps the image: the same nearest fragment is shaded, once.
  RgbImage noPrepass;
  gpu->setSeparatePasses(false);
  gpu->setDepthPrepass(false);
  ASSERT_TRUE(gpu->render(cam, &noPrepass, &t, &error)) << error;
  gpu->setDepthPrepass(true);
  EXPECT_LT(compareImages(noPrepass, g).maxError, 1e-6) << what << " (depth pre-pass)";
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  const RgbImage c = renderVlfCpu(shading, rays, cam, 2);
  const ImageError e = compareImages(g, c);
  size_t differ = 0;
  for (size_t i = 0; i < g.rgb.size(); i += 3) {
    ASSERT_TRUE(std::isfinite(g.rgb[i]) && g.rgb[i] >= 0.0f) << what << " pixel " << i / 3;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 = std::max(d2, double(std::abs(g.rgb[i + k] - c.rgb[i + k])));
    if (d2 > 0.01 * (c.rgb[i] + c.rgb[i + 1] + c.rgb[i + 2] + 1e-3)) ++differ;
  }
  const size_t pixels = g.rgb.size() / 3;
  EXPECT_GT(e.meanReference, 0.0) << what;
  // Silhouette and texel-boundary pixels may land on the other side on the GPU (float
  // barycentrics); everything else agrees.
  EXPECT_LT(e.rmse, 0.03 * e.meanReference) << what;
  EXPECT_LT(differ, pixels / 100) << what;
  std::printf("%s: GPU (%s) vs CPU: RMSE %.3g (mean %.3g), %zu of %zu pixels differ by > 1%%\n",
              what, gpu->rendererName().c_str(), e.rmse, e.meanReference, differ, pixels);
  if (gpu_image) *gpu_image = g;
}

// A 4 x 4 m floor under a 1 m² lamp 1 m above it, and a 2 x 1 texture (red for u < 0.5, blue
// beyond) that the materials may name; `set_uv` gives each triangle its texture coordinates.
Scene splitTextureScene(const Material& floor, const Material& lamp,
                        const std::function<void(Triangle&)>& set_uv) {
  Scene s;
  s.materials = {floor, lamp};
  Texture t;
  t.name = "split";
  t.width = 2;
  t.height = 1;
  t.rgb = {1, 0, 0, 0, 0, 1};
  s.textures.push_back(t);
  s.surfaces = {Surface{"floor", 0}, Surface{"lamp", 1}};
  auto quad = [&](uint32_t surface, Point3f a, Point3f b, Point3f c, Point3f d) {
    const uint32_t m = s.surfaces[surface].material;
    Triangle t0{{a, b, c}, surface, m}, t1{{a, c, d}, surface, m};
    set_uv(t0);
    set_uv(t1);
    s.triangles.push_back(t0);
    s.triangles.push_back(t1);
  };
  quad(0, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2});
  quad(1, {-0.5f, 1, -0.5f}, {0.5f, 1, -0.5f}, {0.5f, 1, 0.5f}, {-0.5f, 1, 0.5f});
  s.finalize();
  return s;
}

// A small, fast bake (f = 4, N = 64, 4 iterations, 2 threads).
VlfData bakeSmall(const Scene& s) {
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 4;
  o.threads = 2;
  return bakeScene(s, o, nullptr);
}

// Pixels of `g` from row y0 down that `red` or `blue` picks, in the left and the right half
// (columns within `gap` of the centre skipped), printed under `what`.
struct SplitCount {
  int redLeft = 0, redRight = 0, blueLeft = 0, blueRight = 0;
};
SplitCount countSplit(const RgbImage& g, int y0, int gap,
                      const std::function<bool(const float*)>& red,
                      const std::function<bool(const float*)>& blue, const char* what) {
  SplitCount n;
  for (int y = y0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (std::abs(x - g.width / 2) < gap) continue;
      const float* p = g.at(x, y);
      (x < g.width / 2 ? n.redLeft : n.redRight) += red(p);
      (x < g.width / 2 ? n.blueLeft : n.blueRight) += blue(p);
    }
  std::printf("%s on the GPU: red pixels left %d right %d, blue left %d right %d\n", what,
              n.redLeft, n.redRight, n.blueLeft, n.blueRight);
  return n;
}

TEST(VlfGpu, CornellBoxMatchesCpu) {
  std::string error;
  auto scene = loadObj(GLCAVE_CORNELL_OBJ, &error);
  if (!scene) GTEST_SKIP() << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 8;
  o.threads = 2;
  const VlfData d = bakeScene(*scene, o, nullptr);
  Camera cam;  // the default camera, 256 x 256
  expectGpuMatchesCpu(d, cam, "cornell");
}

TEST(VlfGpu, MirrorRoomMatchesCpuIncludingGrazingViews) {
  std::string error;
  auto scene = loadObj(GLCAVE_VLF_SCENES "/vlf_mirror_room.obj", &error);
  ASSERT_TRUE(scene) << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 6;
  o.threads = 2;
  const VlfData d = bakeScene(*scene, o, nullptr);
  ASSERT_GT(d.tiles.rows(), 0u);
  Camera cam;
  cam.eye = {0.3, 1.3, 1.8};
  cam.target = {0.0, 1.0, -2.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 128;
  expectGpuMatchesCpu(d, cam, "mirror room");
  // Grazing: the eye 2 mm above the glossy floor, and 2 mm off the mirror's plane.
  cam.eye = {0.0, 0.002, 1.5};
  cam.target = {0.0, 0.002, -2.0};
  expectGpuMatchesCpu(d, cam, "grazing floor");
  cam.eye = {-1.5, 1.2, -1.988};
  cam.target = {1.5, 1.0, -1.988};
  expectGpuMatchesCpu(d, cam, "grazing mirror");
}

// A textured emitter (docs/vlf.md "Textured emitters"): the atlas holds each texel's own Le, so
// the GPU shows the lamp red on its left and blue on its right, as the CPU renderer does.
TEST(VlfGpu, TexturedEmitterMatchesCpu) {
  Material floor{"floor", Color3f(0.5f), Color3f(0.0f), Color3f(0.0f), 0.0f, -1};
  Material lamp{"lamp", Color3f(0.0f), Color3f(5.0f), Color3f(0.0f), 0.0f, 0};
  const Scene s = splitTextureScene(floor, lamp, [](Triangle& tri) {
    for (int k = 0; k < 3; ++k) tri.uv[k] = {tri.p[k].x + 0.5f, tri.p[k].z + 0.5f};
  });
  ASSERT_TRUE(s.hasTexturedEmitters());
  const VlfData d = bakeSmall(s);
  ASSERT_FALSE(d.emission.empty());
  Camera cam;
  cam.eye = {0.0, 0.3, 1.2};
  cam.target = {0.0, 1.0, 0.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 96;
  RgbImage g;
  expectGpuMatchesCpu(d, cam, "textured emitter", &g);
  const auto [redLeft, redRight, blueLeft, blueRight] = countSplit(
      g, 0, 0, [](const float* p) { return p[0] > 4.0f && p[2] < 0.1f; },
      [](const float* p) { return p[2] > 4.0f && p[0] < 0.1f; }, "textured emitter");
  EXPECT_GT(redLeft, 100);
  EXPECT_GT(blueRight, 100);
  EXPECT_EQ(redRight, 0);
  EXPECT_EQ(blueLeft, 0);
}

// A floor with a per-texel albedo (2 x 1 texture: red for x < 0, blue beyond, Kd 0.8 as factor)
// under a white lamp: the GPU atlas holds each texel's own Kd E / pi, as the CPU renderer.
TEST(VlfGpu, TexturedAlbedoMatchesCpu) {
  Material floor{"floor", Color3f(0.8f), Color3f(0.0f), Color3f(0.0f), 0.0f, -1, 0};
  Material lamp{"lamp", Color3f(0.0f), Color3f(5.0f), Color3f(0.0f), 0.0f, -1, -1};
  const Scene s = splitTextureScene(floor, lamp, [](Triangle& tri) {
    for (int k = 0; k < 3; ++k)
      tri.uvAlbedo[k] = {(tri.p[k].x + 2.0f) / 4.0f, (tri.p[k].z + 2.0f) / 4.0f};
  });
  ASSERT_TRUE(s.hasTexturedAlbedo());
  const VlfData d = bakeSmall(s);
  ASSERT_FALSE(d.albedo.empty());
  Camera cam;
  cam.eye = {0.0, 0.8, 1.6};
  cam.target = {0.0, 0.0, 0.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 96;
  RgbImage g;
  expectGpuMatchesCpu(d, cam, "textured albedo", &g);
  // The floor below the lamp.
  const auto [redLeft, redRight, blueLeft, blueRight] = countSplit(
      g, g.height / 2, 3, [](const float* p) { return p[0] > 0.02f && p[2] == 0.0f; },
      [](const float* p) { return p[2] > 0.02f && p[0] == 0.0f; }, "textured albedo");
  EXPECT_GT(redLeft, 500);
  EXPECT_GT(blueRight, 500);
  EXPECT_EQ(redRight, 0);
  EXPECT_EQ(blueLeft, 0);
}

// A textured metal (issue 6): the mirror floor's Ks is 0.9 x a red | blue texture per texel
// (testing::metalFloorScene); the radiance tiles carry each texel's own Ks, so the GPU shows the
// reflection red on the left half and blue on the right, as the CPU renderer.
TEST(VlfGpu, TexturedMetalMatchesCpu) {
  const Scene s = testing::metalFloorScene(true);
  const VlfData d = bakeSmall(s);
  ASSERT_FALSE(d.specular.empty());
  Camera cam;
  cam.eye = {0.0, 0.8, 1.9};
  cam.target = {0.0, 0.2, -0.5};
  cam.fovDegrees = 70;
  cam.width = cam.height = 96;
  RgbImage g;
  expectGpuMatchesCpu(d, cam, "textured metal", &g);
  // The floor: the lower half of the image.
  const auto [redLeft, redRight, blueLeft, blueRight] = countSplit(
      g, g.height / 2, 12, [](const float* p) { return p[0] > 0.01f && p[2] == 0.0f; },
      [](const float* p) { return p[2] > 0.01f && p[0] == 0.0f; }, "textured metal");
  EXPECT_GT(redLeft, 500);
  EXPECT_GT(blueRight, 500);
  EXPECT_EQ(redRight, 0);
  EXPECT_EQ(blueLeft, 0);
}

// The direction lookup over the whole sphere of view directions: a closed, emitting mirror box
// turned off the axes (so no direction of the set lies in a wall's plane, where float and double
// may disagree about the horizon), its radiance tiles replaced by a colour per PSF that does not
// depend on the texel: every pixel is then the blend of three PSF colours by the lookup's
// weights alone, and any wrong base face, triangle or weight shows. Seen from inside through
// six 90° cameras, GPU (one pass and the paper's passes) against the CPU's double lookup.
TEST(VlfGpu, DirectionLookupMatchesCpuOverTheWholeSphere) {
  for (int frequency : {4, 8}) {
    Scene s;
    Material m;
    m.name = "emitting mirror";
    m.kd = Color3f(0.0f);
    m.ke = Color3f(1.0f);
    m.ks = Color3f(0.5f);
    m.ns = 2 * Material::kMirrorNs;
    s.materials.push_back(m);
    const glm::dmat3 R =
        glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))));
    auto at = [&](double x, double y, double z) {
      return Point3f(glm::vec3(R * glm::dvec3(x, y, z)));
    };
    const Point3f v[8] = {at(-1, -1, -1), at(1, -1, -1), at(1, 1, -1), at(-1, 1, -1),
                          at(-1, -1, 1),  at(1, -1, 1),  at(1, 1, 1),  at(-1, 1, 1)};
    // Inward quads (counter-clockwise seen from inside).
    const int faces[6][4] = {{1, 2, 3, 0}, {7, 6, 5, 4}, {4, 5, 1, 0},
                             {2, 6, 7, 3}, {3, 7, 4, 0}, {5, 6, 2, 1}};
    for (const auto& f : faces) {
      s.surfaces.push_back(Surface{"wall" + std::to_string(s.surfaces.size()), 0});
      const uint32_t id = uint32_t(s.surfaces.size() - 1);
      s.triangles.push_back(Triangle{{v[f[0]], v[f[1]], v[f[2]]}, id, 0});
      s.triangles.push_back(Triangle{{v[f[0]], v[f[2]], v[f[3]]}, id, 0});
    }
    s.finalize();
    BakeOptions o;
    o.frequency = frequency;
    o.resolution = 32;
    o.iterations = 2;
    o.threads = 2;
    VlfData d = bakeScene(s, o, nullptr);
    ASSERT_GT(d.tiles.rows(), 0u);
    for (uint32_t t = 0; t < d.scene.triangles.size(); ++t) ASSERT_TRUE(d.tiles.has(t, 0));
    const size_t P = d.tiles.psfs;
    for (size_t i = 0; i < d.tiles.data.size(); ++i) {
      const uint32_t psf = uint32_t((i / 3) % P), c = uint32_t(i % 3);
      const uint32_t h = (psf * 2654435761u) ^ (c * 40503u + 0x9e3779b9u);
      d.tiles.data[i] = float((h >> 8) % 1000u) / 1000.0f;
    }
    std::string error;
    auto gpu = GlVlfRenderer::create(d, &error);
    ASSERT_TRUE(gpu) << error;
    const VlfShading shading(d);
    const RayScene rays(d.scene);
    const glm::dvec3 looks[6][2] = {{{1, 0, 0}, {0, 1, 0}}, {{-1, 0, 0}, {0, 1, 0}},
                                    {{0, 1, 0}, {0, 0, 1}}, {{0, -1, 0}, {0, 0, 1}},
                                    {{0, 0, 1}, {0, 1, 0}}, {{0, 0, -1}, {0, 1, 0}}};
    double worst = 0.0, worstSeparate = 0.0;
    size_t pixels = 0;
    for (const auto& look : looks) {
      Camera cam;
      cam.eye = {0.01, -0.02, 0.03};
      cam.target = cam.eye + look[0];
      cam.up = look[1];
      cam.fovDegrees = 90;
      cam.width = cam.height = 64;
      RgbImage g, sep;
      GpuTiming t;
      gpu->setSeparatePasses(false);
      ASSERT_TRUE(gpu->render(cam, &g, &t, &error)) << error;
      gpu->setSeparatePasses(true);
      ASSERT_TRUE(gpu->render(cam, &sep, &t, &error)) << error;
      const RgbImage c = renderVlfCpu(shading, rays, cam, 2);
      for (size_t i = 0; i < g.rgb.size(); ++i) {
        worst = std::max(worst, double(std::abs(g.rgb[i] - c.rgb[i])));
        worstSeparate = std::max(worstSeparate, double(std::abs(sep.rgb[i] - g.rgb[i])));
      }
      pixels += g.rgb.size() / 3;
    }
    // Le 1 plus a blend of colours in [0, 1): a wrong lookup is off by ~0.1 to 1.
    std::printf(
        "f = %d: %zu view directions, worst GPU-CPU difference %.3g, separate passes %.3g\n",
        frequency, pixels, worst, worstSeparate);
    EXPECT_LT(worst, 1e-4) << "f = " << frequency;
    EXPECT_LT(worstSeparate, 1e-6) << "f = " << frequency;
  }
}

}  // namespace
}  // namespace glcave::vlf
