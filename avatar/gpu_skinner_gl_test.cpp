// The skinning shaders on headless EGL (Mesa llvmpipe): GPU positions read back through
// transform feedback against libcal3d's CalPhysique and the CPU reference, and the
// twisted-cylinder test (LBS loses volume at the joint, DQS keeps it).
#include <cal3d/cal3d.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "avatar/assimp_character.h"
#include "avatar/cal3d_character.h"
#include "avatar/gltf_skin.h"
#include "avatar/gpu_skinner.h"
#include "avatar/synthetic_cal3d.h"
#include "common/image_io.h"
#include "slave/display.h"

#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <tuple>

namespace fs = std::filesystem;
using namespace glcave::avatar;

namespace {

class AvatarGl : public ::testing::Test {
 protected:
  void SetUp() override {
    glcave::slave::DisplayConfig dc;
    dc.width = 64;
    dc.height = 64;
    std::string err;
    display_ = glcave::slave::Display::create(dc, &err);
    ASSERT_TRUE(display_) << err;
  }
  GpuSkinner::GetProc proc() {
    return [this](const char* n) { return display_->getProcAddress(n); };
  }
  // Poses `c` at time 0, hands its palette to `s` and draws it alone, seen from `eye` looking
  // at `target` (45 degrees, square); the frame read back.
  template <class Character>
  glcave::Image drawPosed(Character& c, GpuSkinner& s, glm::vec3 eye, glm::vec3 target) {
    c.update(0);
    std::vector<Mat3x4> pal;
    c.palette(&pal);
    s.setPalette(pal);
    auto clear = reinterpret_cast<void (*)(unsigned)>(display_->getProcAddress("glClear"));
    clear(0x4000 | 0x100);
    const glm::mat4 clip = glm::perspective(glm::radians(45.f), 1.f, 0.1f, 10.f) *
                           glm::lookAt(eye, target, glm::vec3(0, 1, 0));
    s.draw(clip, glm::mat4(1), eye);
    return display_->readFrame();
  }
  std::unique_ptr<glcave::slave::Display> display_;
};

std::unique_ptr<Cal3dCharacter> cylinder(const CylinderSpec& spec, bool xml) {
  const fs::path d =
      fs::temp_directory_path() / ("glcave_avatar_gl_" + std::to_string(getpid()) + "_" +
                                   std::to_string(spec.bones) + (xml ? "x" : "b"));
  std::string err;
  EXPECT_TRUE(writeCylinder(d.string(), "cyl", spec, xml, &err)) << err;
  auto c = Cal3dCharacter::loadCfg((d / "cyl.cfg").string(), &err);
  EXPECT_TRUE(c) << err;
  return c;
}

std::vector<glm::vec3> physique(Cal3dCharacter& c) {
  std::vector<glm::vec3> out;
  for (auto* mesh : c.model()->getVectorMesh())
    for (auto* sub : mesh->getVectorSubmesh()) {
      std::vector<float> buf(static_cast<size_t>(sub->getVertexCount()) * 3);
      c.model()->getPhysique()->calculateVertices(sub, buf.data());
      for (size_t i = 0; i < buf.size(); i += 3) out.push_back({buf[i], buf[i + 1], buf[i + 2]});
    }
  return out;
}

// A glTF skin's base-colour texture: a quad of one joint, uv (0,0) at its upper left (glTF's
// first image row is v = 0), a 2x2 image red | green over blue | white. Drawn face on, each
// quarter shows its texel times the factor (0.5 in blue: the blue texel comes out dark) under
// the head light; a missing image, a texture on TEXCOORD_1 and a textured primitive with no
// TEXCOORD_0 load with one warning each and draw the factor alone.
TEST_F(AvatarGl, GltfBaseColourTextureDrawsUpright) {
  const fs::path d =
      fs::temp_directory_path() / ("glcave_avatar_gltex_" + std::to_string(getpid()));
  fs::create_directories(d);
  std::string err;
  glcave::Image tex;
  tex.width = tex.height = 2;
  tex.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  ASSERT_TRUE(glcave::writePng((d / "quad.png").string(), tex, &err)) << err;
  // POSITION (4 x vec3), NORMAL, TEXCOORD_0 (4 x vec2), JOINTS_0 (4 x u16 vec4), WEIGHTS_0,
  // inverse bind (identity), indices (6 x u16).
  std::vector<float> f = {-1, 1, 0, 1, 1, 0, -1, -1, 0, 1, -1, 0,  // positions
                          0,  0, 1, 0, 0, 1, 0,  0,  1, 0, 0,  1,  // normals
                          0,  0, 1, 0, 0, 1, 1,  1};               // uv
  for (int v = 0; v < 4; ++v) f.insert(f.end(), {1, 0, 0, 0});     // weights
  f.insert(f.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  std::vector<uint16_t> u(16, 0);
  u.insert(u.end(), {0, 2, 1, 1, 2, 3});
  std::ofstream bin(d / "quad.bin", std::ios::binary);
  bin.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size() * 4));
  bin.write(reinterpret_cast<const char*>(u.data()), static_cast<std::streamsize>(u.size() * 2));
  bin.close();
  const size_t fb = f.size() * 4;  // 336 bytes of floats, then 32 of joints, 12 of indices
  auto gltf = [&](const std::string& name, const std::string& image, int texcoord, bool uv) {
    std::string attrs = R"("POSITION":0,"NORMAL":1,"JOINTS_0":3,"WEIGHTS_0":4)";
    if (uv) attrs += R"(,"TEXCOORD_0":2)";
    const std::string json =
        R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
"nodes":[{"name":"root"},{"mesh":0,"skin":0}],
"meshes":[{"primitives":[{"attributes":{)" +
        attrs + R"(},"indices":6,"material":0}]}],
"materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,1,0.5,1],"baseColorTexture":{"index":0,"texCoord":)" +
        std::to_string(texcoord) + R"(}}}],
"textures":[{"source":0}],"images":[{"uri":")" +
        image + R"("}],
"skins":[{"joints":[0],"inverseBindMatrices":5}],
"buffers":[{"byteLength":)" +
        std::to_string(fb + 44) + R"(,"uri":"quad.bin"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},
{"buffer":0,"byteOffset":96,"byteLength":32},{"buffer":0,"byteOffset":)" +
        std::to_string(fb) + R"(,"byteLength":32},
{"buffer":0,"byteOffset":128,"byteLength":64},{"buffer":0,"byteOffset":192,"byteLength":64},
{"buffer":0,"byteOffset":)" +
        std::to_string(fb + 32) + R"(,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},
{"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},
{"bufferView":3,"componentType":5123,"count":4,"type":"VEC4"},
{"bufferView":4,"componentType":5126,"count":4,"type":"VEC4"},
{"bufferView":5,"componentType":5126,"count":1,"type":"MAT4"},
{"bufferView":6,"componentType":5123,"count":6,"type":"SCALAR"}]})";
    std::ofstream(d / name) << json;
    return (d / name).string();
  };
  // The colours at the centres of the quarters (upper left, upper right, lower left, lower
  // right of the frame) and the loader's warnings.
  auto draw = [&](const std::string& path, std::vector<std::string>* warnings) {
    auto c = GltfCharacter::load(path, &err);
    EXPECT_TRUE(c) << err;
    if (!c) return std::vector<glm::ivec3>{};
    *warnings = c->warnings();
    auto s = GpuSkinner::create(proc(), c->skinMesh(), 0, &err);
    EXPECT_TRUE(s) << err;
    for (const auto& w : s->warnings()) warnings->push_back(w);
    const auto img = drawPosed(*c, *s, glm::vec3(0, 0, 2.2f), glm::vec3(0));  // rows top down
    std::vector<glm::ivec3> out;
    for (auto [x, y] : {std::pair{16, 16}, {48, 16}, {16, 48}, {48, 48}}) {
      const uint8_t* p = &img.rgba[(static_cast<size_t>(y) * img.width + x) * 4];
      out.push_back({p[0], p[1], p[2]});
    }
    return out;
  };
  std::vector<std::string> w;
  auto q = draw(gltf("ok.gltf", "quad.png", 0, true), &w);
  ASSERT_EQ(q.size(), 4u);
  EXPECT_TRUE(w.empty()) << w[0];
  EXPECT_GT(q[0].r, 180);  // red, upper left
  EXPECT_LT(q[0].g + q[0].b, 40);
  EXPECT_GT(q[1].g, 180);  // green, upper right
  EXPECT_LT(q[1].r + q[1].b, 40);
  EXPECT_GT(q[2].b, 90);  // blue times 0.5, lower left
  EXPECT_LT(q[2].b, 140);
  EXPECT_LT(q[2].r + q[2].g, 40);
  EXPECT_GT(q[3].r, 180);  // white times (1, 1, 0.5), lower right
  EXPECT_GT(q[3].g, 180);
  EXPECT_NEAR(q[3].b, q[3].r / 2, 12);
  for (auto [file, image, texcoord, uv, says] :
       {std::tuple{"missing.gltf", "nothere.png", 0, true, "image 0 (nothere.png): cannot read"},
        std::tuple{"uv1.gltf", "quad.png", 1, true,
                   "material 0: baseColorTexture reads TEXCOORD_1"},
        std::tuple{"nouv.gltf", "quad.png", 0, false, "is textured but has no TEXCOORD_0"}}) {
    q = draw(gltf(file, image, texcoord, uv), &w);
    ASSERT_EQ(w.size(), 1u) << file;
    EXPECT_NE(w[0].find(says), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("drawing with the base colour factor"), std::string::npos) << w[0];
    for (const auto& c : q) {  // the factor (1, 1, 0.5) everywhere
      EXPECT_GT(c.r, 180) << file;
      EXPECT_NEAR(c.b, c.r / 2, 12) << file;
    }
  }
}

}  // namespace

TEST_F(AvatarGl, LbsOnTheGpuEqualsCalPhysique) {
  for (int bones : {2, 3})
    for (int max_bones : {0, 2}) {  // 2: forces the split into several palettes
      CylinderSpec spec;
      spec.bones = bones;
      auto c = cylinder(spec, bones == 3);
      ASSERT_TRUE(c);
      std::string err;
      auto s = GpuSkinner::create(proc(), c->skinMesh(), max_bones, &err);
      ASSERT_TRUE(s) << err;
      if (max_bones == 2) {
        EXPECT_GT(s->batches().size(), bones == 3 ? 1u : 0u);
      }
      ASSERT_TRUE(c->blendCycle("cyl", 1, 0, &err)) << err;
      const float size = c->skinMesh().size();
      for (int f = 0; f < 5; ++f) {
        c->update(0.35f);
        std::vector<Mat3x4> pal;
        c->palette(&pal);
        s->setPalette(pal);
        std::vector<glm::vec3> gpu;
        ASSERT_TRUE(s->capture(&gpu, nullptr, &err)) << err;
        const auto cpu = physique(*c);
        float worst = 0;
        size_t k = 0;
        for (const auto& b : s->batches())
          for (uint32_t src : b.source) worst = std::max(worst, glm::length(gpu[k++] - cpu[src]));
        EXPECT_LT(worst, 1e-4f * size) << bones << " bones, frame " << f;
      }
    }
}

TEST_F(AvatarGl, PalettesSplitToFitAndStillSkinRight) {
  // 8 bones, palettes of at most 12: one batch; the limit is what a GL allows.
  CylinderSpec spec;
  spec.bones = 8;
  spec.rings = 32;
  spec.blend = 0.1f;
  auto c = cylinder(spec, false);
  ASSERT_TRUE(c);
  std::string err;
  // Forcing 12 on 8 bones gives one batch; a mesh of 8 bones under a limit of 12 needs none.
  auto s = GpuSkinner::create(proc(), c->skinMesh(), 12, &err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->batches().size(), 1u);
  // Splitting by hand at 3 bones per palette: several batches, each within its limit.
  std::vector<PaletteBatch> batches;
  ASSERT_TRUE(splitPalettes(c->skinMesh(), 3, &batches, &err)) << err;
  EXPECT_GT(batches.size(), 2u);
  for (const auto& b : batches) EXPECT_LE(b.bones.size(), 3u);
  EXPECT_FALSE(splitPalettes(c->skinMesh(), 1, &batches, &err));
  EXPECT_NE(err.find("needs 2 bones, the palette holds 1"), std::string::npos) << err;
  EXPECT_GE(s->maxBones(), 12);
}

TEST_F(AvatarGl, DqsOnTheGpuEqualsTheCpuReference) {
  CylinderSpec spec;
  spec.bones = 3;
  auto c = cylinder(spec, false);
  ASSERT_TRUE(c);
  std::string err;
  auto s = GpuSkinner::create(proc(), c->skinMesh(), 12, &err);
  ASSERT_TRUE(s) << err;
  s->setSkinning(Skinning::Dqs);
  ASSERT_TRUE(c->blendCycle("cyl", 1, 0, &err)) << err;
  c->update(0.8f);
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  s->setPalette(pal);
  std::vector<DualQuat> dq;
  for (const auto& m : pal) dq.push_back(DualQuat::fromRigid(m));
  std::vector<glm::vec3> gpu;
  ASSERT_TRUE(s->capture(&gpu, nullptr, &err)) << err;
  size_t k = 0;
  float worst = 0;
  for (const auto& b : s->batches())
    for (uint32_t src : b.source) {
      const auto& v = c->skinMesh().vertices[src];
      worst = std::max(worst, glm::length(gpu[k++] - skinDqs(dq.data(), v.influences, v.position)));
    }
  EXPECT_LT(worst, 1e-4f * c->skinMesh().size());
}

// Kavan et al. 2007, figure 1: twisting the child bone about the cylinder's axis collapses
// the joint's cross-section under LBS (radius * cos(twist / 2)); DQS keeps it.
TEST_F(AvatarGl, TwistedCylinderLbsCollapsesDqsKeepsTheCrossSection) {
  CylinderSpec spec;  // 2 bones, joint at x = 1, ring 10 of 20 lies on it (weights 0.5/0.5)
  auto c = cylinder(spec, false);
  ASSERT_TRUE(c);
  std::string err;
  auto s = GpuSkinner::create(proc(), c->skinMesh(), 0, &err);
  ASSERT_TRUE(s) << err;
  const float rest = static_cast<float>(spec.around) / 2 * spec.radius * spec.radius *
                     std::sin(2 * static_cast<float>(M_PI) / static_cast<float>(spec.around));
  std::printf("twist   LBS area   DQS area   (rest %.5f, ring at the joint, x = 1)\n", rest);
  for (int deg = 0; deg <= 180; deg += 30) {
    c->update(0);
    const float a = static_cast<float>(deg) * static_cast<float>(M_PI) / 180;
    c->setBoneRotationLocal(1, glm::angleAxis(a, glm::vec3(1, 0, 0)));
    std::vector<Mat3x4> pal;
    c->palette(&pal);
    s->setPalette(pal);
    float area[2];
    for (Skinning m : {Skinning::Lbs, Skinning::Dqs}) {
      s->setSkinning(m);
      std::vector<glm::vec3> gpu;
      ASSERT_TRUE(s->capture(&gpu, nullptr, &err)) << err;
      std::vector<glm::vec3> ring(static_cast<size_t>(spec.around));
      size_t k = 0;
      for (const auto& b : s->batches())
        for (uint32_t src : b.source) {
          const int r = static_cast<int>(src) / spec.around;
          if (r == spec.rings / 2) ring[src % spec.around] = gpu[k] - glm::vec3(1, 0, 0);
          ++k;
        }
      area[static_cast<int>(m)] = polygonArea(ring.data(), spec.around, glm::vec3(1, 0, 0));
    }
    std::printf("%4d°   %9.5f  %9.5f\n", deg, area[0], area[1]);
    const float c2 = std::cos(a / 2);
    EXPECT_NEAR(area[0], rest * c2 * c2, 0.01f * rest) << deg;  // LBS: r cos(a/2)
    EXPECT_NEAR(area[1], rest, 0.02f * rest) << deg;            // DQS: within 2 %
  }
}

TEST_F(AvatarGl, ShaderReplacementCompilesOrSaysWhy) {
  auto c = cylinder(CylinderSpec{}, false);
  ASSERT_TRUE(c);
  std::string err;
  auto s = GpuSkinner::create(proc(), c->skinMesh(), 0, &err);
  ASSERT_TRUE(s) << err;
  EXPECT_FALSE(s->setShader("fragment", "#version 330 core\nvoid main() { nonsense; }\n", &err));
  EXPECT_NE(err.find("fragment shader (lbs, draw) does not compile"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos);
  EXPECT_FALSE(s->setShader("geometry", "", &err));
  EXPECT_TRUE(s->setShader(
      "fragment", "#version 330 core\nout vec4 color;\nvoid main() { color = vec4(1, 0, 0, 1); }\n",
      &err))
      << err;
  EXPECT_TRUE(s->setShader("vertex",
                           "void main() { vec3 p, n; glcaveSkin(p, n);"
                           " gl_Position = u_clipFromWorld * u_worldFromModel * vec4(p, 1.0); }\n",
                           &err))
      << err;
}

TEST_F(AvatarGl, SharedAssetsSkinOnTheGpu) {
  const std::string gltf = std::string(GLCAVE_ASSETS) + "/gltf/SimpleSkin.gltf";
  const std::string base = std::string(GLCAVE_ASSETS) + "/cal3d-base";
  if (!fs::exists(gltf) || !fs::exists(base)) {
    GTEST_SKIP() << "missing " << GLCAVE_ASSETS;
  }
  std::string err;
  auto g = GltfCharacter::load(gltf, &err);
  ASSERT_TRUE(g) << err;
  auto s = GpuSkinner::create(proc(), g->skinMesh(), 0, &err);
  ASSERT_TRUE(s) << err;
  for (float t : {0.5f, 1.0f, 3.75f}) {
    g->poseAt(0, t);
    std::vector<Mat3x4> pal;
    g->palette(&pal);
    s->setPalette(pal);
    std::vector<DualQuat> dq;
    for (const auto& m : pal) dq.push_back(DualQuat::fromRigid(m));
    for (Skinning m : {Skinning::Lbs, Skinning::Dqs}) {
      s->setSkinning(m);
      std::vector<glm::vec3> gpu;
      ASSERT_TRUE(s->capture(&gpu, nullptr, &err)) << err;
      size_t k = 0;
      for (const auto& b : s->batches())
        for (uint32_t src : b.source) {
          const auto& v = g->skinMesh().vertices[src];
          const glm::vec3 want = m == Skinning::Lbs ? skinLbs(pal.data(), v.influences, v.position)
                                                    : skinDqs(dq.data(), v.influences, v.position);
          EXPECT_LT(glm::length(gpu[k++] - want), 1e-4f * g->skinMesh().size());
        }
    }
  }
  // base.xmf: 24 vertices without influences stay where they are in either mode.
  Cal3dCharacter::Files f{base + "/base.xsf", {base + "/base.xmf"}, {base + "/base.xaf"}, {}, 1};
  auto c = Cal3dCharacter::load(f, &err);
  ASSERT_TRUE(c) << err;
  auto cs = GpuSkinner::create(proc(), c->skinMesh(), 0, &err);
  ASSERT_TRUE(cs) << err;
  ASSERT_TRUE(c->blendCycle("base", 1, 0, &err));
  c->update(0.3f);
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  cs->setPalette(pal);
  for (Skinning m : {Skinning::Lbs, Skinning::Dqs}) {
    cs->setSkinning(m);
    std::vector<glm::vec3> gpu;
    ASSERT_TRUE(cs->capture(&gpu, nullptr, &err)) << err;
    const auto cpu = physique(*c);
    size_t k = 0;
    for (const auto& b : cs->batches())
      for (uint32_t src : b.source) EXPECT_LT(glm::length(gpu[k++] - cpu[src]), 1e-3f);
  }
}

// A colour map named by the Cal3D material is drawn; one that does not decode is a warning
// and the part keeps its diffuse colour (200, 150, 100).
TEST_F(AvatarGl, TexturedCharacterDrawsItsColourMap) {
  const fs::path d = fs::temp_directory_path() / ("glcave_avatar_tex_" + std::to_string(getpid()));
  fs::create_directories(d);
  glcave::Image green;
  green.width = green.height = 4;
  for (int i = 0; i < 16; ++i) green.rgba.insert(green.rgba.end(), {0, 255, 0, 255});
  std::string err;
  ASSERT_TRUE(glcave::writePng((d / "green.png").string(), green, &err)) << err;
  std::ofstream(d / "broken.png") << "not a png at all";
  auto centre = [&](const std::string& tex, std::vector<std::string>* warnings) {
    CylinderSpec spec;
    spec.texture = tex;
    const std::string name = "t" + tex.substr(0, tex.find('.'));
    EXPECT_TRUE(writeCylinder(d.string(), name, spec, false, &err)) << err;
    auto c = Cal3dCharacter::loadCfg((d / (name + ".cfg")).string(), &err);
    EXPECT_TRUE(c) << err;
    auto s = GpuSkinner::create(proc(), c->skinMesh(), 0, &err);
    EXPECT_TRUE(s) << err;
    *warnings = s->warnings();
    const auto img = drawPosed(*c, *s, glm::vec3(1, 0, 3), glm::vec3(1, 0, 0));
    const uint8_t* p =
        &img.rgba[(static_cast<size_t>(img.height / 2) * img.width + img.width / 2) * 4];
    return glm::ivec3(p[0], p[1], p[2]);
  };
  std::vector<std::string> w;
  const glm::ivec3 textured = centre("green.png", &w);
  EXPECT_TRUE(w.empty());
  EXPECT_GT(textured.g, 100);
  EXPECT_LT(textured.r, 10);
  const glm::ivec3 plain = centre("broken.png", &w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("broken.png: cannot decode the texture"), std::string::npos) << w[0];
  EXPECT_GT(plain.r, plain.g);
  EXPECT_GT(plain.r, 100);
}

// The real human of assimp-testmodels (BCN_Epileptic.X through loadAssimp: 3014 vertices, 54
// bones), jumping: the GPU's LBS equals CalPhysique and its DQS the CPU reference at six
// times of the animation, with one palette and with palettes of at most 16 bones.
TEST_F(AvatarGl, RealHumanFromAssimpSkinsOnTheGpuAsOnTheCpu) {
  const char* env = std::getenv("GLCAVE_ASSIMP_MODELS");  // as in assimp_character_test.cpp
  const std::string file =
      std::string(env && *env ? env : GLCAVE_ASSIMP_MODELS) + "/X/BCN_Epileptic.X";
  if (!fs::exists(file)) {
    GTEST_SKIP() << "missing " << file << " (Debian package assimp-testmodels)";
  }
  std::string err;
  AssimpOptions o;
  o.ground = true;
  auto c = loadAssimp(file, o, &err);
  ASSERT_TRUE(c) << err;
  ASSERT_TRUE(c->blendCycle("Epileptisch", 1, 0, &err)) << err;
  c->update(0);
  for (int max_bones : {0, 16}) {
    auto s = GpuSkinner::create(proc(), c->skinMesh(), max_bones, &err);
    ASSERT_TRUE(s) << err;
    if (max_bones == 16) {
      EXPECT_GT(s->batches().size(), 3u);
    }
    const float size = c->skinMesh().size();
    float worst_lbs = 0, worst_dqs = 0, lbs_vs_dqs = 0;
    for (int f = 0; f < 6; ++f) {
      c->update(0.53f);
      std::vector<Mat3x4> pal;
      c->palette(&pal);
      s->setPalette(pal);
      std::vector<DualQuat> dq;
      for (const auto& m : pal) dq.push_back(DualQuat::fromRigid(m));
      const auto cpu = physique(*c);
      std::vector<glm::vec3> lbs, dqs;
      s->setSkinning(Skinning::Lbs);
      ASSERT_TRUE(s->capture(&lbs, nullptr, &err)) << err;
      s->setSkinning(Skinning::Dqs);
      ASSERT_TRUE(s->capture(&dqs, nullptr, &err)) << err;
      ASSERT_EQ(lbs.size(), dqs.size());
      size_t k = 0;
      for (const auto& b : s->batches())
        for (uint32_t src : b.source) {
          const auto& v = c->skinMesh().vertices[src];
          worst_lbs = std::max(worst_lbs, glm::length(lbs[k] - cpu[src]));
          worst_dqs = std::max(worst_dqs,
                               glm::length(dqs[k] - skinDqs(dq.data(), v.influences, v.position)));
          lbs_vs_dqs = std::max(lbs_vs_dqs, glm::length(lbs[k] - dqs[k]));
          ++k;
        }
    }
    std::printf(
        "BCN_Epileptic.X, %zu batches: GPU LBS vs CalPhysique %.3g m, GPU DQS vs CPU "
        "%.3g m, LBS vs DQS %.3g m (size %.3g m)\n",
        s->batches().size(), worst_lbs, worst_dqs, lbs_vs_dqs, size);
    EXPECT_LT(worst_lbs, 1e-4f * size);
    EXPECT_LT(worst_dqs, 1e-4f * size);
    EXPECT_GT(lbs_vs_dqs, 0);  // the two methods are both there, and differ
  }
}
