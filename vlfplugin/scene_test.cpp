#include "vlfplugin/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "vlfplugin/image.h"
#include "vlfplugin/test_scenes.h"
#include "vlfplugin/texels.h"

namespace glcave::vlf {
namespace {

TEST(VlfScene, LoadsCornellBox) {
  if (!std::filesystem::exists(GLCAVE_CORNELL_OBJ))
    GTEST_SKIP() << "missing " << GLCAVE_CORNELL_OBJ << " (../shared/assets)";
  std::string error, warning;
  auto scene = loadObj(GLCAVE_CORNELL_OBJ, &error, &warning);
  ASSERT_TRUE(scene) << error;
  // 18 quads; both boxes' "bottom" faces repeat their front faces' vertices: dropped as a
  // duplicate.
  EXPECT_EQ(scene->triangles.size(), 32u);
  EXPECT_EQ(scene->duplicatesDropped, 4u);
  EXPECT_EQ(scene->degenerateRefused, 0u);
  EXPECT_EQ(scene->emissiveTriangleCount(), 2u);
  int emitters = 0;
  for (const Triangle& t : scene->triangles) {
    const Material& m = scene->materialOf(t);
    if (!m.emissive()) continue;
    ++emitters;
    EXPECT_EQ(m.name, "light");
    EXPECT_FLOAT_EQ(m.ke.x, 17.0f);
    EXPECT_FLOAT_EQ(m.ke.y, 12.0f);
    EXPECT_FLOAT_EQ(m.ke.z, 4.0f);
    EXPECT_FLOAT_EQ(t.p[0].y, 1.98f);
    EXPECT_LT(t.normal().y, -0.999f);  // faces down into the box
  }
  EXPECT_EQ(emitters, 2);
  for (const Material& m : scene->materials) EXPECT_FALSE(m.specular()) << m.name;
  EXPECT_NEAR(scene->bounds.lo.x, -1.02f, 1e-6f);
  EXPECT_NEAR(scene->bounds.hi.y, 1.99f, 1e-6f);
  EXPECT_NEAR(scene->bounds.lo.z, -1.04f, 1e-6f);
  EXPECT_GE(scene->surfaces.size(), 8u);
}

TEST(VlfScene, RefusesDegenerateTrianglesWithAWarning) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
      "f 1 2 3\n"   // fine
      "f 1 2 4\n"   // collinear: zero area
      "f 1 1 3\n";  // repeated vertex
  std::string error, warning;
  auto scene = loadObj(testing::writeTemp("degenerate.obj", obj), &error, &warning);
  ASSERT_TRUE(scene) << error;
  EXPECT_EQ(scene->triangles.size(), 1u);
  EXPECT_EQ(scene->degenerateRefused, 2u);
  EXPECT_NE(warning.find("refused 2 degenerate"), std::string::npos) << warning;
}

TEST(VlfScene, MaterialModelFromMtl) {
  testing::writeTemp("spec.mtl", "newmtl shiny\nKd 0.2 0.3 0.4\nKs 0.5 0.5 0.5\nNs 80\n");
  auto scene = loadObj(testing::writeTemp("spec.obj",
                                          "mtllib spec.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                          "usemtl shiny\nf 1 2 3\n"),
                       nullptr);
  ASSERT_TRUE(scene);
  const Material& m = scene->materialOf(scene->triangles[0]);
  EXPECT_TRUE(m.specular());
  EXPECT_FALSE(m.emissive());
  EXPECT_FLOAT_EQ(m.kd.z, 0.4f);
  EXPECT_FLOAT_EQ(m.ns, 80.0f);
}

TEST(VlfScene, OneLineErrors) {
  std::string error;
  EXPECT_FALSE(loadObj("/nonexistent/box.obj", &error));
  EXPECT_NE(error.find("/nonexistent/box.obj: "), std::string::npos);
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;

  const std::string bad = testing::writeTemp("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  EXPECT_FALSE(loadObj(bad, &error));
  EXPECT_NE(error.find(bad + ": "), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;

  const std::string empty = testing::writeTemp("empty.obj", "# nothing\nv 0 0 0\n");
  EXPECT_FALSE(loadObj(empty, &error));
  EXPECT_NE(error.find("no (non-degenerate) triangles"), std::string::npos) << error;
}

// Texture sampling (docs/vlf.md "Texture filtering"): wrap modes, the two filters and the exact
// footprint mean.
Texture grey(int w, int h, const std::vector<float>& values, Texture::Filter f,
             Texture::Wrap wrap) {
  Texture t;
  t.width = w;
  t.height = h;
  for (float v : values) t.rgb.insert(t.rgb.end(), {v, v, v});
  t.filter = f;
  t.wrapS = t.wrapT = wrap;
  return t;
}

TEST(VlfTexture, WrapModesOutsideZeroToOne) {
  using W = Texture::Wrap;
  using F = Texture::Filter;
  const std::vector<float> row = {0.0f, 0.25f, 0.5f, 1.0f};  // 4 x 1
  struct Case {
    float u;
    float repeat, clamp, mirror;
  };
  // Nearest: u -0.1 is texel -1 (repeat: 3; clamp: 0; mirror: 0), u 1.3 texel 5 (1; 3; 2),
  // u -1.6 texel -7 (1; 0; 1), u 2.9 texel 11 (3; 3; 3 -> 11 mod 8 = 3).
  for (const Case& c : {Case{-0.1f, 1.0f, 0.0f, 0.0f}, Case{1.3f, 0.25f, 1.0f, 0.5f},
                        Case{-1.6f, 0.25f, 0.0f, 0.25f}, Case{2.9f, 1.0f, 1.0f, 1.0f}}) {
    EXPECT_EQ(grey(4, 1, row, F::Nearest, W::Repeat).at({c.u, 0.5f}).x, c.repeat) << c.u;
    EXPECT_EQ(grey(4, 1, row, F::Nearest, W::Clamp).at({c.u, 0.5f}).x, c.clamp) << c.u;
    EXPECT_EQ(grey(4, 1, row, F::Nearest, W::Mirror).at({c.u, 0.5f}).x, c.mirror) << c.u;
  }
  // Linear: at u 0 (between texel -1 and texel 0): repeat the mean of texels 3 and 0, clamp and
  // mirror texel 0; at texel centres the texel; u 1.3 clamps to the last texel; mirrored repeat
  // at u 1.25 (x - 1/2 = 4.5): halfway between texel 4 (mirrored to 3) and 5 (to 2).
  const Texture lr = grey(4, 1, row, F::Linear, W::Repeat);
  const Texture lc = grey(4, 1, row, F::Linear, W::Clamp);
  const Texture lm = grey(4, 1, row, F::Linear, W::Mirror);
  EXPECT_NEAR(lr.at({0.0f, 0.5f}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(lc.at({0.0f, 0.5f}).x, 0.0f, 1e-6f);
  EXPECT_NEAR(lm.at({0.0f, 0.5f}).x, 0.0f, 1e-6f);
  EXPECT_NEAR(lr.at({0.375f, 0.5f}).x, 0.25f, 1e-6f);  // texel 1's centre
  EXPECT_NEAR(lr.at({0.5f, 0.5f}).x, 0.375f, 1e-6f);   // between texels 1 and 2
  EXPECT_NEAR(lc.at({1.3f, 0.5f}).x, 1.0f, 1e-6f);
  EXPECT_NEAR(lr.at({1.375f, 0.5f}).x, 0.25f, 1e-6f);   // repeat: texel 5 -> 1
  EXPECT_NEAR(lm.at({1.25f, 0.5f}).x, 0.75f, 1e-6f);    // texels 4 -> 3 (1.0), 5 -> 2 (0.5)
  EXPECT_NEAR(lm.at({-0.375f, 0.5f}).x, 0.25f, 1e-6f);  // texel -2 -> 1
}

// A footprint of millions of texels (a 2 x 2 checker of 0.2 and 0.8 repeated 2048 times each
// way: 16.7 M cells) takes meanOver's sampled fallback. Its 128^2 centroids fall on the
// checker's period, so texel samples all see one colour (the alias a non-mipmapped minFilter
// gives); a sampler that asks for mipmaps reads the mip level of the samples' spacing and gets
// the checker's mean. A small footprint stays the exact integral either way.
TEST(VlfTexture, MipmappedSamplerKeepsTheSampledFallbackFromAliasing) {
  for (auto f : {Texture::Filter::Nearest, Texture::Filter::Linear}) {
    Texture t = grey(2, 2, {0.2f, 0.8f, 0.8f, 0.2f}, f, Texture::Wrap::Repeat);
    const glm::dvec2 huge[3] = {{0, 0}, {2048, 0}, {0, 2048}};
    t.mipmaps = false;
    const double aliased = t.meanOver(huge).x;
    t.mipmaps = true;
    const double mipmapped = t.meanOver(huge).x;
    std::printf("filter %d: single-texel samples %.4f, mipmapped %.6f (checker mean 0.5)\n", int(f),
                aliased, mipmapped);
    EXPECT_GT(std::abs(aliased - 0.5), 0.1) << int(f);  // 0.2 (nearest), 0.37 (linear)
    EXPECT_NEAR(mipmapped, 0.5, 1e-6) << int(f);
    const glm::dvec2 small[3] = {{0.1, 0.2}, {3.3, 0.4}, {0.7, 2.9}};
    t.mipmaps = false;
    const double exact = t.meanOver(small).x;
    t.mipmaps = true;
    EXPECT_EQ(t.meanOver(small).x, exact) << int(f);
  }
  // A mip texel is the mean of its block: level 1 of the checker is 0.5 everywhere.
  const Texture c =
      grey(2, 2, {0.2f, 0.8f, 0.8f, 0.2f}, Texture::Filter::Nearest, Texture::Wrap::Repeat);
  EXPECT_NEAR(c.mipTexel(1, 0, 0).x, 0.5f, 1e-6f);
  EXPECT_NEAR(c.mipTexel(1, -3, 7).x, 0.5f, 1e-6f);
  EXPECT_EQ(c.mipTexel(0, 1, 0).x, 0.8f);
}

// The footprint mean is the exact integral of the filtered function: against a dense midpoint
// sum over the same triangle, for both filters and wrap modes, a triangle reaching outside 0..1.
TEST(VlfTexture, MeanOverATriangleIsTheExactIntegral) {
  std::vector<float> v;
  uint64_t seed = 7;
  for (int i = 0; i < 5 * 3; ++i) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    v.push_back(float((seed >> 40) % 1000) / 1000.0f);
  }
  const glm::dvec2 uv[3] = {{-0.3, 0.1}, {1.2, -0.2}, {0.4, 1.35}};
  for (auto f : {Texture::Filter::Nearest, Texture::Filter::Linear})
    for (auto w : {Texture::Wrap::Repeat, Texture::Wrap::Clamp, Texture::Wrap::Mirror}) {
      const Texture t = grey(5, 3, v, f, w);
      const double exact = t.meanOver(uv).x;
      const int n = 600;  // n^2 equal-area sub-triangles, their centroids
      double sum = 0.0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i + j < n; ++i)
          for (int up = 0; up < 2; ++up) {
            if (up && i + j >= n - 1) continue;
            const double a = (i + (up ? 2.0 : 1.0) / 3.0) / n, b = (j + (up ? 2.0 : 1.0) / 3.0) / n;
            const glm::dvec2 p = uv[0] + a * (uv[1] - uv[0]) + b * (uv[2] - uv[0]);
            sum += t.at(glm::vec2(p)).x;
          }
      const double numeric = sum / (double(n) * n);
      // Midpoint error: the nearest function's jumps cut ~ perimeter / h of the n^2 cells.
      EXPECT_NEAR(exact, numeric, f == Texture::Filter::Linear ? 2e-5 : 2e-3)
          << int(f) << " " << int(w);
    }
}

// A high-frequency checker (64 x 64 cells of 0.2 and 0.8) over a 2 x 2 floor, mapped rotated
// and scaled (not aligned with the VLF texels), texels of about 8 x 8 checker cells: every
// texel's albedo is near the checker's mean 0.5 (the footprint box filter; what is left is the
// part-cells along the texel's edges), where sampling each texel's centre gives up to 0.2 or 0.8.
TEST(VlfTexture, HighFrequencyCheckerAveragesToItsMeanPerTexel) {
  for (auto f : {Texture::Filter::Nearest, Texture::Filter::Linear}) {
    Scene s;
    const uint32_t m = testing::addMaterial(s, Color3f(1.0f));
    Texture t;
    t.width = t.height = 64;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const float c = (x + y) % 2 ? 0.8f : 0.2f;
        t.rgb.insert(t.rgb.end(), {c, c, c});
      }
    t.filter = f;
    s.textures.push_back(t);
    s.materials[m].albedoTexture = 0;
    const uint32_t id = testing::addSurface(s, m);
    testing::addQuad(s, id, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1});
    for (Triangle& tri : s.triangles)
      for (int k = 0; k < 3; ++k)
        tri.uvAlbedo[k] = glm::vec2(0.45f * tri.p[k].x + 0.1f * tri.p[k].z + 0.507f,
                                    -0.1f * tri.p[k].x + 0.45f * tri.p[k].z + 0.493f);
    s.finalize();
    const TexelLayout layout = TexelLayout::make(s, 0.25f);  // 8 per triangle leg: 8 cells
    const std::vector<float> albedo = texelAlbedo(s, layout);
    double worst = 0.0, worstCentre = 0.0;
    for (uint32_t x = 0; x < layout.count; ++x) {
      worst = std::max(worst, std::abs(albedo[3 * size_t(x)] - 0.5));
    }
    for (uint32_t tri = 0; tri < 2; ++tri)
      for (uint32_t j = 0; j < 8; ++j)
        for (uint32_t i = 0; i + j < 8; ++i) {
          const double b1 = (i + 1.0 / 3) / 8, b2 = (j + 1.0 / 3) / 8;
          worstCentre = std::max(worstCentre, std::abs(s.albedo(tri, b1, b2).x - 0.5));
        }
    std::printf("checker %s: %u texels, worst |texel albedo - 0.5| = %.4f (centre samples %.3f)\n",
                f == Texture::Filter::Linear ? "linear" : "nearest", layout.count, worst,
                worstCentre);
    EXPECT_LT(worst, 0.02);
    EXPECT_GT(worstCentre, 0.1);
  }
}

// map_Kd: Kd x the image per point, v flipped; a face without vt under it is refused.
TEST(VlfScene, MtlMapKdIsTheAlbedoPerPoint) {
  const std::string d = ::testing::TempDir();
  // A 2 x 1 image: white left, black right.
  RgbImage half(2, 1);
  half.at(0, 0)[0] = half.at(0, 0)[1] = half.at(0, 0)[2] = 1.0f;
  std::string error;
  ASSERT_TRUE(writeSrgbPng(d + "mapkd.png", half, &error)) << error;
  std::ofstream(d + "mapkd.mtl") << "newmtl tex\nKd 0.5 0.5 0.5\nmap_Kd mapkd.png\n"
                                    "newmtl bare\nmap_Kd -clamp on mapkd.png\n";
  const std::string obj =
      testing::writeTemp("mapkd.obj",
                         "mtllib mapkd.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                         "usemtl tex\nf 1/1 2/2 3/3\n");
  auto s = loadObj(obj, &error);
  ASSERT_TRUE(s) << error;
  ASSERT_TRUE(s->hasTexturedAlbedo());
  EXPECT_EQ(s->albedo(0, 0.1, 0.1), Color3f(0.5f));
  EXPECT_EQ(s->albedo(0, 0.8, 0.1), Color3f(0.0f));
  const glm::dvec2 whole[3] = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NEAR(s->meanAlbedo(0, whole).x, 0.375, 1e-6);  // 3/4 of the triangle on white
  // A map_Kd without Kd counts as Kd 1; a face without vt is refused with one line.
  const std::string bare = testing::writeTemp(
      "mapkd_bare.obj", "mtllib mapkd.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl bare\nf 1 2 3\n");
  EXPECT_FALSE(loadObj(bare, &error));
  EXPECT_NE(error.find("map_Kd but the face has no texture coordinates"), std::string::npos)
      << error;
  const std::string bareUv =
      testing::writeTemp("mapkd_bare_uv.obj",
                         "mtllib mapkd.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                         "usemtl bare\nf 1/1 2/2 3/3\n");
  auto b = loadObj(bareUv, &error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(b->albedo(0, 0.1, 0.1), Color3f(1.0f));
  // -clamp on: clamp to edge (u 1.3 is the right texel, black; repeat would give u 0.3, white).
  const Texture& bt = b->textures[size_t(b->materialOf(b->triangles[0]).albedoTexture)];
  EXPECT_EQ(bt.wrapS, Texture::Wrap::Clamp);
  EXPECT_EQ(bt.filter, Texture::Filter::Nearest);
  EXPECT_EQ(bt.at({1.3f, 0.5f}), Color3f(0.0f));
  EXPECT_EQ(s->textures[size_t(s->materialOf(s->triangles[0]).albedoTexture)].at({1.3f, 0.5f}),
            Color3f(1.0f));
  std::ofstream(d + "mapkd_missing.mtl") << "newmtl tex\nKd 1 1 1\nmap_Kd nothere.png\n";
  const std::string missing =
      testing::writeTemp("mapkd_missing.obj",
                         "mtllib mapkd_missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                         "vt 0 0\nvt 1 0\nvt 0 1\nusemtl tex\nf 1/1 2/2 3/3\n");
  EXPECT_FALSE(loadObj(missing, &error));
  EXPECT_NE(error.find("map_Kd image"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

}  // namespace
}  // namespace glcave::vlf
