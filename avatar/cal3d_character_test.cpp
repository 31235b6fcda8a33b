#include "avatar/cal3d_character.h"

#include <cal3d/cal3d.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <filesystem>
#include <fstream>

#include "avatar/skin_mesh.h"
#include "avatar/synthetic_cal3d.h"

namespace fs = std::filesystem;
using namespace glcave::avatar;

namespace {

std::string tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("glcave_avatar_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::unique_ptr<Cal3dCharacter> writeAndLoad(const std::string& dir, const CylinderSpec& spec,
                                             bool xml) {
  std::string err;
  EXPECT_TRUE(writeCylinder(dir, "cyl", spec, xml, &err)) << err;
  auto c = Cal3dCharacter::loadCfg(dir + "/cyl.cfg", &err);
  EXPECT_TRUE(c) << err;
  return c;
}

// CalPhysique's skinned vertices of every submesh, in SkinMesh order.
std::vector<glm::vec3> physiqueVertices(Cal3dCharacter& c) {
  std::vector<glm::vec3> out;
  CalModel* m = c.model();
  for (auto* mesh : m->getVectorMesh())
    for (auto* sub : mesh->getVectorSubmesh()) {
      std::vector<float> buf(static_cast<size_t>(sub->getVertexCount()) * 3);
      m->getPhysique()->calculateVertices(sub, buf.data());
      for (size_t i = 0; i < buf.size(); i += 3) out.push_back({buf[i], buf[i + 1], buf[i + 2]});
    }
  return out;
}

}  // namespace

TEST(AvatarCal3d, SyntheticCylinderRoundTripsThroughCalSaverWithItsWeights) {
  for (bool xml : {false, true})
    for (int bones : {2, 3}) {
      CylinderSpec spec;
      spec.bones = bones;
      auto c = writeAndLoad(tempDir("rt"), spec, xml);
      ASSERT_TRUE(c);
      EXPECT_TRUE(c->warnings().empty());
      EXPECT_EQ(c->boneCount(), bones);
      const auto& mesh = c->skinMesh();
      ASSERT_EQ(mesh.vertices.size(), size_t((spec.rings + 1) * spec.around));
      ASSERT_EQ(mesh.parts.size(), 1u);
      EXPECT_EQ(mesh.parts[0].indices.size(), size_t(6 * spec.rings * spec.around));
      for (const auto& v : mesh.vertices) {
        float sum = 0;
        for (int k = 0; k < 4; ++k) {
          if (v.influences.weight[k] == 0) continue;
          EXPECT_NEAR(v.influences.weight[k],
                      cylinderWeight(spec, v.influences.bone[k], v.position.x), 1e-6);
          sum += v.influences.weight[k];
        }
        EXPECT_NEAR(sum, 1, 1e-6);
      }
      EXPECT_EQ(c->animationNames(), std::vector<std::string>{"cyl"});
    }
}

TEST(AvatarCal3d, BindPoseLeavesVerticesInPlace) {
  auto c = writeAndLoad(tempDir("bind"), CylinderSpec{}, false);
  ASSERT_TRUE(c);
  c->update(0);
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  const auto phys = physiqueVertices(*c);
  for (size_t i = 0; i < phys.size(); ++i) {
    EXPECT_NEAR(glm::length(phys[i] - c->skinMesh().vertices[i].position), 0, 1e-5);
    EXPECT_NEAR(glm::length(skinLbs(pal.data(), c->skinMesh().vertices[i].influences,
                                    c->skinMesh().vertices[i].position) -
                            phys[i]),
                0, 1e-5);
  }
}

TEST(AvatarCal3d, CpuLbsOfThePaletteEqualsCalPhysiqueDuringTheAnimation) {
  for (int bones : {2, 3}) {
    CylinderSpec spec;
    spec.bones = bones;
    auto c = writeAndLoad(tempDir("phys"), spec, true);
    ASSERT_TRUE(c);
    std::string err;
    ASSERT_TRUE(c->blendCycle("cyl", 1, 0, &err)) << err;
    for (int f = 0; f < 6; ++f) {
      c->update(0.3f);
      std::vector<Mat3x4> pal;
      c->palette(&pal);
      const auto phys = physiqueVertices(*c);
      float worst = 0, moved = 0;
      for (size_t i = 0; i < phys.size(); ++i) {
        const auto& v = c->skinMesh().vertices[i];
        worst =
            std::max(worst, glm::length(skinLbs(pal.data(), v.influences, v.position) - phys[i]));
        moved = std::max(moved, glm::length(phys[i] - v.position));
      }
      EXPECT_LT(worst, 1e-5f * c->skinMesh().size());
      if (f > 0) {
        EXPECT_GT(moved, 0.1f) << "the animation bends the cylinder";
      }
    }
  }
}

// skinOnCpu, what the VLF's shadow and reflection passes draw: twisting the child bone 90°
// about the cylinder's axis shrinks the joint ring to r cos 45° under LBS and keeps r under
// DQS, and DQS's normals there still point away from the axis.
TEST(AvatarCal3d, CpuSkinningFollowsTheModeLbsCollapsesDqsKeepsTheJoint) {
  CylinderSpec spec;  // 2 bones, joint at x = 1, ring 10 of 20 on it (weights 0.5/0.5)
  auto c = writeAndLoad(tempDir("cpuskin"), spec, false);
  ASSERT_TRUE(c);
  c->update(0);
  c->setBoneRotationLocal(1, glm::angleAxis(glm::radians(90.f), glm::vec3(1, 0, 0)));
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  const SkinMesh& m = c->skinMesh();
  std::vector<glm::vec3> lp, ln, dp, dn;
  skinOnCpu(m, pal, Skinning::Lbs, &lp, &ln);
  skinOnCpu(m, pal, Skinning::Dqs, &dp, &dn);
  ASSERT_EQ(lp.size(), m.vertices.size());
  ASSERT_EQ(dn.size(), m.vertices.size());
  std::vector<DualQuat> dq;
  for (const auto& b : pal) dq.push_back(DualQuat::fromRigid(b));
  int ring = 0;
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const SkinVertex& v = m.vertices[i];
    EXPECT_LT(glm::length(dp[i] - skinDqs(dq.data(), v.influences, v.position)), 1e-6f);
    EXPECT_LT(glm::length(lp[i] - skinLbs(pal.data(), v.influences, v.position)), 1e-6f);
    EXPECT_NEAR(glm::length(ln[i]), 1, 1e-5f);
    EXPECT_NEAR(glm::length(dn[i]), 1, 1e-5f);
    if (std::fabs(v.position.x - 1) > 1e-4f || std::fabs(v.normal.x) > 1e-3f) continue;
    ++ring;  // a side vertex of the joint ring
    const glm::vec2 lr(lp[i].y, lp[i].z), dr(dp[i].y, dp[i].z);
    EXPECT_NEAR(glm::length(lr), spec.radius * std::cos(glm::radians(45.f)), 1e-4f);
    EXPECT_NEAR(glm::length(dr), spec.radius, 1e-4f);
    EXPECT_GT(glm::dot(glm::vec2(dn[i].y, dn[i].z), glm::normalize(dr)), 0.999f);
  }
  EXPECT_GE(ring, spec.around);
  // An empty palette leaves the bind pose.
  skinOnCpu(m, {}, Skinning::Dqs, &dp, &dn);
  EXPECT_EQ(dp[0], m.vertices[0].position);
}

TEST(AvatarCal3d, QuaternionConventionMatchesCal3d) {
  const CalQuaternion q(0.1f, -0.3f, 0.5f, 0.8f);
  const float n = std::sqrt(0.01f + 0.09f + 0.25f + 0.64f);
  CalQuaternion u(q.x / n, q.y / n, q.z / n, q.w / n);
  CalVector v(0.3f, 1.2f, -0.7f);
  v *= u;
  const glm::vec3 g = fromCal(u.x, u.y, u.z, u.w) * glm::vec3(0.3f, 1.2f, -0.7f);
  EXPECT_NEAR(g.x, v.x, 1e-5);
  EXPECT_NEAR(g.y, v.y, 1e-5);
  EXPECT_NEAR(g.z, v.z, 1e-5);
}

TEST(AvatarCal3d, SharedBaseAssetLoadsWithItsQuirksReported) {
  const std::string dir = std::string(GLCAVE_ASSETS) + "/cal3d-base";
  if (!fs::exists(dir + "/base.xsf")) {
    GTEST_SKIP() << "missing " << dir;
  }
  Cal3dCharacter::Files f;
  f.skeleton = dir + "/base.xsf";
  f.meshes = {dir + "/base.xmf"};
  f.animations = {dir + "/base.xaf"};
  f.materials = {dir + "/base.xrf"};
  std::string err;
  auto c = Cal3dCharacter::load(f, &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->boneCount(), 19);
  ASSERT_EQ(c->warnings().size(), 2u);
  EXPECT_NE(c->warnings()[0].find("header says NUMBONES=\"12\" but the file has 19 bones"),
            std::string::npos)
      << c->warnings()[0];
  EXPECT_NE(c->warnings()[1].find("texture 'texture.tga' not found"), std::string::npos)
      << c->warnings()[1];
  EXPECT_EQ(c->skinMesh().vertices.size(), 24u);
  ASSERT_TRUE(c->blendCycle("base", 1, 0, &err)) << err;
  c->update(0.5f);
  // Tracks of bones 1 and 2 put them where the file's keys say (relative to their parent).
  const glm::quat r1 = c->boneRotationLocal(1);
  const glm::quat want = fromCal(0.0340203f, 0, 0, 0.999421f);
  EXPECT_NEAR(std::fabs(glm::dot(r1, want)), 1, 1e-4);
}

// Bad input: one line naming the file, no crash.
TEST(AvatarCal3d, BadInputGivesOneClearLine) {
  const std::string dir = tempDir("bad");
  std::string err;
  ASSERT_TRUE(writeCylinder(dir, "cyl", CylinderSpec{}, false, &err)) << err;
  auto truncate = [&](const std::string& src, const std::string& dst, double frac) {
    std::ifstream in(dir + "/" + src, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir + "/" + dst, std::ios::binary)
        .write(bytes.data(),
               static_cast<std::streamsize>(static_cast<double>(bytes.size()) * frac));
  };
  auto cfg = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  struct Case {
    std::string cfg_text, want;
  };
  truncate("cyl.cmf", "half.cmf", 0.5);
  truncate("cyl.cmf", "head.cmf", 0.02);
  truncate("cyl.caf", "half.caf", 0.5);
  truncate("cyl.csf", "half.csf", 0.5);
  std::ofstream(dir + "/empty.cmf").flush();
  const std::vector<Case> cases = {
      {"skeleton=cyl.csf\nmesh=missing.cmf\n", "mesh file 'missing.cmf' not found"},
      {"skeleton=nothere.csf\n", "skeleton file 'nothere.csf' not found"},
      {"skeleton=cyl.csf\nanimation=gone.caf\n", "animation file 'gone.caf' not found"},
      {"skeleton=cyl.csf\nmesh=half.cmf\n", "half.cmf: cannot load the mesh (truncated"},
      {"skeleton=cyl.csf\nmesh=head.cmf\n", "head.cmf: cannot load the mesh (truncated"},
      {"skeleton=cyl.csf\nmesh=empty.cmf\n", "empty.cmf: mesh file is empty"},
      {"skeleton=cyl.csf\nanimation=half.caf\n", "half.caf: cannot load the animation"},
      {"skeleton=half.csf\n", "half.csf: cannot load the skeleton"},
      {"skeleton=cyl.csf\nmesh=cyl.caf\n", "not a Cal3D mesh file"},
      {"mesh=cyl.cmf\n", "names no skeleton"},
      {"skeleton=cyl.csf\nbogus=1\n", "cfg:2: unknown key 'bogus'"},
      {"skeleton=cyl.csf\nscale=-2\n", "scale '-2' is not a positive number"},
      {"skeleton=cyl.csf\njust words\n", "expected key=value"},
  };
  int n = 0;
  for (const auto& k : cases) {
    const std::string path = cfg("case" + std::to_string(n++) + ".cfg", k.cfg_text);
    err.clear();
    EXPECT_FALSE(Cal3dCharacter::loadCfg(path, &err)) << k.cfg_text;
    std::printf("  refused: %s\n", err.c_str());
    EXPECT_NE(err.find(k.want), std::string::npos) << "got: " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
  EXPECT_FALSE(Cal3dCharacter::loadCfg(dir + "/none.cfg", &err));
  EXPECT_NE(err.find("cannot open the model file"), std::string::npos) << err;
  // A mesh written for a bigger skeleton.
  CylinderSpec three;
  three.bones = 3;
  ASSERT_TRUE(writeCylinder(dir, "three", three, false, &err)) << err;
  EXPECT_FALSE(Cal3dCharacter::loadCfg(cfg("mix.cfg", "skeleton=cyl.csf\nmesh=three.cmf\n"), &err));
  EXPECT_NE(err.find("names bone 2, the skeleton"), std::string::npos) << err;
  // Unknown animation names are an error, not a crash.
  auto c = Cal3dCharacter::loadCfg(dir + "/cyl.cfg", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_FALSE(c->blendCycle("walk", 1, 0, &err));
  EXPECT_EQ(err, "no animation 'walk' (loaded: cyl)");
}
