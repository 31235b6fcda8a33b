// The assimp importer on a real skinned human: Debian's assimp-testmodels BCN_Epileptic.X
// (three meshes on one 56-bone skeleton, a jumping animation; BSD-3-clause, the ASSIMP
// Development Team). Every expectation is worked out from assimp's own scene, not from the
// importer: the static mesh through aiProcess_PreTransformVertices, the animation through
// assimp's matrices and quaternion interpolation. Tests that need the package's files say
// SKIPPED with the path when it is not installed.
#include "avatar/assimp_character.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cal3d/cal3d.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include "avatar/ik.h"
#include "avatar/skin_mesh.h"

namespace fs = std::filesystem;
using namespace glcave::avatar;

namespace {

// The package's models folder; the environment's GLCAVE_ASSIMP_MODELS replaces it (to check the
// skip, or to use another copy).
std::string models() {
  const char* e = std::getenv("GLCAVE_ASSIMP_MODELS");
  return e && *e ? e : GLCAVE_ASSIMP_MODELS;
}
const std::string kHuman = models() + "/X/BCN_Epileptic.X";

#define NEED_HUMAN()       \
  if (!fs::exists(kHuman)) \
  GTEST_SKIP() << "missing " << kHuman << " (Debian package assimp-testmodels)"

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

std::unique_ptr<Cal3dCharacter> human(const std::string& opts = "") {
  AssimpOptions o;
  std::string err;
  EXPECT_TRUE(parseAssimpOptions(opts, &o, &err)) << err;
  auto c = loadAssimp(kHuman, o, &err);
  EXPECT_TRUE(c) << err;
  return c;
}

glm::vec3 v3(const aiVector3D& v) {
  return {v.x, v.y, v.z};
}

// The file's animation evaluated by assimp's own types at `ticks`: every node's global
// transform.
void animatedGlobals(const aiScene* s, double ticks, std::map<std::string, aiMatrix4x4>* out,
                     unsigned animation = 0) {
  std::map<std::string, const aiNodeAnim*> ch;
  const aiAnimation* an = s->mAnimations[animation];
  for (unsigned i = 0; i < an->mNumChannels; ++i)
    ch[an->mChannels[i]->mNodeName.C_Str()] = an->mChannels[i];
  std::function<void(const aiNode*, const aiMatrix4x4&)> walk = [&](const aiNode* n,
                                                                    const aiMatrix4x4& parent) {
    aiMatrix4x4 local = n->mTransformation;
    auto it = ch.find(n->mName.C_Str());
    if (it != ch.end()) {
      const aiNodeAnim* c = it->second;
      aiVector3D p = c->mPositionKeys[0].mValue;
      for (unsigned k = 1; k < c->mNumPositionKeys; ++k)
        if (ticks <= c->mPositionKeys[k].mTime) {
          const auto& a = c->mPositionKeys[k - 1];
          const auto& b = c->mPositionKeys[k];
          const float f = static_cast<float>((ticks - a.mTime) / (b.mTime - a.mTime));
          p = a.mValue + (b.mValue - a.mValue) * f;
          break;
        }
      aiQuaternion q = c->mRotationKeys[0].mValue;
      for (unsigned k = 1; k < c->mNumRotationKeys; ++k)
        if (ticks <= c->mRotationKeys[k].mTime) {
          const auto& a = c->mRotationKeys[k - 1];
          const auto& b = c->mRotationKeys[k];
          aiQuaternion::Interpolate(q, a.mValue, b.mValue,
                                    static_cast<float>((ticks - a.mTime) / (b.mTime - a.mTime)));
          break;
        }
      local = aiMatrix4x4(aiVector3D(1, 1, 1), q.Normalize(), p);
    }
    const aiMatrix4x4 g = parent * local;
    (*out)[n->mName.C_Str()] = g;
    for (unsigned i = 0; i < n->mNumChildren; ++i) walk(n->mChildren[i], g);
  };
  walk(s->mRootNode, aiMatrix4x4());
}

// Every skinned vertex of the file, in mesh order, as assimp's matrices put it for `globals`.
std::vector<glm::vec3> assimpSkin(const aiScene* s, const std::map<std::string, aiMatrix4x4>& g) {
  std::vector<glm::vec3> out;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    const aiMesh* m = s->mMeshes[mi];
    std::vector<aiVector3D> p(m->mNumVertices, aiVector3D(0, 0, 0));
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const aiBone* bone = m->mBones[b];
      const aiMatrix4x4 t = g.at(bone->mName.C_Str()) * bone->mOffsetMatrix;
      for (unsigned w = 0; w < bone->mNumWeights; ++w)
        p[bone->mWeights[w].mVertexId] +=
            (t * m->mVertices[bone->mWeights[w].mVertexId]) * bone->mWeights[w].mWeight;
    }
    for (const auto& v : p) out.push_back(v3(v));
  }
  return out;
}

}  // namespace

TEST(AvatarAssimp, RealHumanLoadsWithItsBonesAndWeights) {
  NEED_HUMAN();
  auto c = human();
  ASSERT_TRUE(c);
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(kHuman, assimpImportFlags());
  ASSERT_TRUE(s) << imp.GetErrorString();
  // Vertices: all three meshes; bones: every node a mesh names, and their ancestors below
  // the scene root.
  size_t vertices = 0, weights = 0;
  std::set<const aiNode*> skeleton;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    vertices += s->mMeshes[mi]->mNumVertices;
    for (unsigned b = 0; b < s->mMeshes[mi]->mNumBones; ++b) {
      weights += s->mMeshes[mi]->mBones[b]->mNumWeights;
      for (const aiNode* n = s->mRootNode->FindNode(s->mMeshes[mi]->mBones[b]->mName);
           n != s->mRootNode; n = n->mParent)
        skeleton.insert(n);
    }
  }
  std::printf("BCN_Epileptic.X: %zu vertices, %d bones, %zu weights, %zu parts, warnings %zu\n",
              c->skinMesh().vertices.size(), c->boneCount(), weights, c->skinMesh().parts.size(),
              c->warnings().size());
  for (const auto& w : c->warnings()) std::printf("  %s\n", w.c_str());
  EXPECT_EQ(s->mNumMeshes, 3u);
  EXPECT_EQ(c->skinMesh().vertices.size(), vertices);
  EXPECT_EQ(vertices, 1170u + 1196u + 648u);
  EXPECT_EQ(c->boneCount(), static_cast<int>(skeleton.size()));
  EXPECT_EQ(c->skinMesh().parts.size(), 3u);
  size_t influences = 0;
  for (const auto& v : c->skinMesh().vertices) {
    float sum = 0;
    int n = 0;
    for (int k = 0; k < 4; ++k)
      if (v.influences.weight[k] > 0) {
        sum += v.influences.weight[k], ++n;
        EXPECT_GE(v.influences.bone[k], 0);
        EXPECT_LT(v.influences.bone[k], c->boneCount());
      }
    influences += static_cast<size_t>(n);
    EXPECT_GE(n, 1);
    EXPECT_NEAR(sum, 1.f, 1e-5f);
  }
  EXPECT_EQ(influences, weights);  // at most 3 per vertex in this file: none dropped
  // The arms: upper arm, forearm, hand, a chain.
  for (const char* side : {"Left", "Right"}) {
    const int up = c->boneId(std::string("B_UpperArm_") + side),
              fore = c->boneId(std::string("B_ForeArm_") + side),
              hand = c->boneId(std::string("B_Hand_") + side);
    ASSERT_GE(up, 0);
    EXPECT_EQ(c->boneParent(fore), up);
    EXPECT_EQ(c->boneParent(hand), fore);
  }
  ASSERT_EQ(c->animationNames().size(), 1u);
  EXPECT_EQ(c->animationNames()[0], "Epileptisch");
  EXPECT_NEAR(c->coreModel()->getCoreAnimation(0)->getDuration(), 15840.0 / 4800, 1e-4);
}

// Skeleton posed at its bind pose (every bone at the inverse of its bone space): Cal3D's
// CalPhysique and the GPU skinner's palette give the mesh as assimp draws it without bones
// (aiProcess_PreTransformVertices: each mesh moved by its node; in this file the nodes turn
// the bind mesh to lie along z, while the rest pose of the skeleton stands up along y).
TEST(AvatarAssimp, BindPoseEqualsTheFilesStaticMesh) {
  NEED_HUMAN();
  auto c = human();
  ASSERT_TRUE(c);
  CalSkeleton* sk = c->model()->getSkeleton();
  auto& bones = sk->getVectorBone();
  for (size_t i = 0; i < bones.size(); ++i) {  // parents come first
    CalCoreBone* cb = bones[i]->getCoreBone();
    const CalQuaternion& rbs = cb->getRotationBoneSpace();
    const glm::quat r_bs = fromCal(rbs.x, rbs.y, rbs.z, rbs.w);
    const CalVector& tb = cb->getTranslationBoneSpace();
    const glm::quat r_abs = glm::inverse(r_bs);
    const glm::vec3 t_abs = -(r_abs * glm::vec3(tb.x, tb.y, tb.z));
    const int parent = cb->getParentId();
    glm::quat pr(1, 0, 0, 0);
    glm::vec3 pt(0);
    if (parent >= 0) pr = c->boneRotationAbsolute(parent), pt = c->boneTranslationAbsolute(parent);
    const glm::quat rl = glm::inverse(pr) * r_abs;
    const glm::vec3 tl = glm::inverse(pr) * (t_abs - pt);
    bones[i]->setTranslation(CalVector(tl.x, tl.y, tl.z));
    bones[i]->setRotation(CalQuaternion(-rl.x, -rl.y, -rl.z, rl.w));
    bones[i]->calculateState();
  }
  Assimp::Importer imp;
  imp.SetPropertyBool(AI_CONFIG_PP_PTV_KEEP_HIERARCHY, true);  // one mesh each, in order
  const aiScene* s = imp.ReadFile(kHuman, assimpImportFlags() | aiProcess_PreTransformVertices);
  ASSERT_TRUE(s) << imp.GetErrorString();
  std::vector<glm::vec3> flat;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    EXPECT_EQ(s->mMeshes[mi]->mNumBones, 0u);
    for (unsigned v = 0; v < s->mMeshes[mi]->mNumVertices; ++v)
      flat.push_back(v3(s->mMeshes[mi]->mVertices[v]));
  }
  const auto phys = physique(*c);
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  std::vector<glm::vec3> gpu_ref, normals;
  skinOnCpu(c->skinMesh(), pal, Skinning::Lbs, &gpu_ref, &normals);
  ASSERT_EQ(phys.size(), flat.size());
  ASSERT_EQ(gpu_ref.size(), flat.size());
  float worst_phys = 0, worst_pal = 0;
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (size_t i = 0; i < flat.size(); ++i) {
    worst_phys = std::max(worst_phys, glm::length(phys[i] - flat[i]));
    worst_pal = std::max(worst_pal, glm::length(gpu_ref[i] - flat[i]));
    lo = glm::min(lo, flat[i]), hi = glm::max(hi, flat[i]);
  }
  std::printf("bind pose vs static mesh: CalPhysique %.3g, palette %.3g (extent %.3g %.3g %.3g)\n",
              worst_phys, worst_pal, hi.x - lo.x, hi.y - lo.y, hi.z - lo.z);
  EXPECT_LT(worst_phys, 1e-4f);
  EXPECT_LT(worst_pal, 1e-4f);
  EXPECT_GT(hi.z - lo.z, 1.5f);  // the bind mesh lies along z
}

// The jump, through CalMixer, against assimp's own evaluation of the file's keys (linear
// positions, assimp's quaternion interpolation) and skinning (offset matrices).
TEST(AvatarAssimp, AnimationFollowsTheFilesKeys) {
  NEED_HUMAN();
  auto c = human();
  ASSERT_TRUE(c);
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(kHuman, assimpImportFlags());
  ASSERT_TRUE(s);
  std::string err;
  ASSERT_TRUE(c->blendCycle("Epileptisch", 1, 0, &err)) << err;
  c->update(0);
  double t = 0;
  float moved = 0;
  for (double next : {0.0, 0.41, 0.97, 1.65, 2.2, 3.05}) {
    c->update(static_cast<float>(next - t));
    t = next;
    std::map<std::string, aiMatrix4x4> g;
    animatedGlobals(s, t * s->mAnimations[0]->mTicksPerSecond, &g);
    const auto want = assimpSkin(s, g);
    const auto got = physique(*c);
    ASSERT_EQ(got.size(), want.size());
    float worst = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      worst = std::max(worst, glm::length(got[i] - want[i]));
      moved = std::max(moved, glm::length(want[i] - c->skinMesh().vertices[i].position));
    }
    std::printf("t = %.2f s: largest difference to assimp %.3g m\n", t, worst);
    EXPECT_LT(worst, 1e-3f) << "t = " << t;
  }
  EXPECT_GT(moved, 0.3f);  // it does jump
}

// With ground, the rest pose stands on y = 0, about 1.8 m tall, facing +z with its left
// hand at +x (a right-handed body: assimp turned the .x file's left-handed coordinates).
TEST(AvatarAssimp, GroundedRestPoseStandsUprightFacingPlusZ) {
  NEED_HUMAN();
  auto c = human("ground");
  ASSERT_TRUE(c);
  c->update(0);
  const auto p = physique(*c);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const auto& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
  std::printf("grounded rest pose: %.3f..%.3f x, %.3f..%.3f y, %.3f..%.3f z\n", lo.x, hi.x, lo.y,
              hi.y, lo.z, hi.z);
  EXPECT_NEAR(lo.y, 0, 1e-4f);
  EXPECT_GT(hi.y, 1.7f);
  EXPECT_LT(hi.y, 1.9f);
  const glm::vec3 neck = c->boneTranslationAbsolute(c->boneId("B_Neck"));
  EXPECT_GT(c->boneTranslationAbsolute(c->boneId("B_Eye_Left")).z, neck.z + 0.05f);
  EXPECT_GT(c->boneTranslationAbsolute(c->boneId("B_Hand_Left")).x, 0.15f);
  EXPECT_LT(c->boneTranslationAbsolute(c->boneId("B_Hand_Right")).x, -0.15f);
  EXPECT_NEAR(c->boneTranslationAbsolute(c->boneId("B_UpperArm_Left")).y, 1.45f, 0.05f);
  // up=z turns a z-up file: here the standing body then lies along -z; scale halves it.
  auto z = human("up=z,scale=0.5");
  ASSERT_TRUE(z);
  z->update(0);
  glm::vec3 zlo(1e9f), zhi(-1e9f);
  for (const auto& v : physique(*z)) zlo = glm::min(zlo, v), zhi = glm::max(zhi, v);
  EXPECT_NEAR(zhi.z - zlo.z, 0.5f * (hi.y - lo.y), 1e-3f);
  EXPECT_NEAR(zhi.y - zlo.y, 0.5f * (hi.z - lo.z), 1e-3f);
}

// The arm chain of docs/avatar.md's bone map (B_UpperArm_*, B_ForeArm_*, B_Hand_*) reaches
// targets while the jump plays: the hand bone, and the skinned hand, within 1 mm.
TEST(AvatarAssimp, ArmBonesReachIkTargetsOverTheAnimation) {
  NEED_HUMAN();
  auto c = human("ground");
  ASSERT_TRUE(c);
  std::string err;
  ASSERT_TRUE(c->blendCycle("Epileptisch", 1, 0, &err)) << err;
  for (const char* side : {"Left", "Right"}) {
    const int up = c->boneId(std::string("B_UpperArm_") + side),
              fore = c->boneId(std::string("B_ForeArm_") + side),
              hand = c->boneId(std::string("B_Hand_") + side);
    const float sign = std::string(side) == "Left" ? 1.f : -1.f;
    TwoBoneIk ik;
    for (int f = 0; f < 25; ++f) {
      c->update(0.1f);
      const glm::vec3 shoulder = c->boneTranslationAbsolute(up);
      // Reachable targets in front of and beside the shoulder (the arm is 0.51 m long).
      const float a = 0.25f * static_cast<float>(f);
      const glm::vec3 target = shoulder + glm::vec3(sign * 0.15f, -0.1f + 0.2f * std::sin(a),
                                                    0.25f + 0.05f * std::cos(a));
      const auto r = applyArmIk(*c, up, fore, hand, target, glm::vec3(sign, -1, 0), ik);
      EXPECT_TRUE(r.reachable);
      EXPECT_LT(glm::length(c->boneTranslationAbsolute(hand) - target), 1e-3f)
          << side << " frame " << f;
      // The skinning follows: the hand's palette matrix takes the hand bone's bind-pose
      // origin (from its bone space) to the target.
      std::vector<Mat3x4> pal;
      c->palette(&pal);
      CalCoreBone* cb = c->coreModel()->getCoreSkeleton()->getCoreBone(hand);
      const CalQuaternion& rbs = cb->getRotationBoneSpace();
      const CalVector& tbs = cb->getTranslationBoneSpace();
      const glm::vec3 bind_origin =
          -(glm::inverse(fromCal(rbs.x, rbs.y, rbs.z, rbs.w)) * glm::vec3(tbs.x, tbs.y, tbs.z));
      EXPECT_LT(glm::length(pal[static_cast<size_t>(hand)].transformPoint(bind_origin) - target),
                1e-3f);
    }
  }
}

TEST(AvatarAssimp, BadFilesAndOptionsGiveOneClearLine) {
  const fs::path d =
      fs::temp_directory_path() / ("glcave_avatar_assimp_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "empty.x").close();
  std::ofstream(d / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(d / "junk.x") << "xof 0303txt 0032\nFrame {{{ this is not a frame\n";
  std::vector<std::pair<std::string, std::string>> cases = {
      {(d / "nothere.x").string(), "nothere.x: file not found"},
      {(d / "empty.x").string(), "empty.x: file is empty or not a regular file"},
      {(d / "tri.obj").string(), "tri.obj: no skinned mesh (none of its 1 meshes has bones)"},
      {(d / "junk.x").string(), "junk.x: assimp cannot read it: "}};
  if (fs::exists(kHuman)) {  // the real file cut in half
    std::ifstream in(kHuman, std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(d / "half.x", std::ios::binary) << all.substr(0, all.size() / 2);
    cases.push_back({(d / "half.x").string(), "half.x: assimp cannot read it: "});
  }
  for (const auto& [file, says] : cases) {
    std::string err;
    EXPECT_FALSE(loadAssimp(file, AssimpOptions{}, &err)) << file;
    EXPECT_NE(err.find(says), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    std::printf("%s\n", err.c_str());
  }
  AssimpOptions o;
  std::string err;
  EXPECT_TRUE(parseAssimpOptions(" up=z , scale=0.01,ground", &o, &err)) << err;
  EXPECT_EQ(o.up, "z");
  EXPECT_FLOAT_EQ(o.scale, 0.01f);
  EXPECT_TRUE(o.ground);
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"up=x", "option up='x': expected y or z"},
           {"scale=-1", "option scale='-1': expected a positive number"},
           {"scale=2cm", "option scale='2cm': expected a positive number"},
           {"ground=yes", "option ground='yes': expected 0 or 1"},
           {"flip", "unknown option 'flip' (expected up=y|z, scale=S, ground)"}}) {
    EXPECT_FALSE(parseAssimpOptions(text, &o, &err)) << text;
    EXPECT_NE(err.find(says), std::string::npos) << err;
  }
  EXPECT_TRUE(isAssimpSkinFormat("a/B.X"));
  EXPECT_TRUE(isAssimpSkinFormat("b.fbx"));
  EXPECT_FALSE(isAssimpSkinFormat("model.obj"));  // OBJ carries no skin
  fs::remove_all(d);
}

// Cal3dCharacter::fromCore, the in-memory route, on a core model built here: a vertex with
// five influences keeps the four strongest for the GPU, renormalised to sum 1 (so LBS does not
// pull it toward the origin), with a warning naming the mesh.
TEST(AvatarAssimp, FromCoreKeepsFourInfluencesRenormalised) {
  CalCoreSkeletonPtr skel = new CalCoreSkeleton();
  for (int i = 0; i < 5; ++i) {
    auto* b = new CalCoreBone("b" + std::to_string(i));
    b->setParentId(-1);
    b->setTranslation(CalVector(0, 0, 0));
    b->setRotation(CalQuaternion(0, 0, 0, 1));
    b->setTranslationBoneSpace(CalVector(0, 0, 0));
    b->setRotationBoneSpace(CalQuaternion(0, 0, 0, 1));
    b->setCoreSkeleton(skel.get());
    skel->mapCoreBoneName(skel->addCoreBone(b), b->getName());
  }
  skel->calculateState();
  auto* sub = new CalCoreSubmesh();
  sub->reserve(3, 0, 1, 0);
  sub->setLodCount(0);
  for (int i = 0; i < 3; ++i) {
    CalCoreSubmesh::Vertex v;
    v.position = CalVector(static_cast<float>(i == 1), static_cast<float>(i == 2), 0);
    v.normal = CalVector(0, 0, 1);
    v.collapseId = -1;
    v.faceCollapseCount = 0;
    if (i == 0)
      for (int b = 0; b < 5; ++b)
        v.vectorInfluence.push_back({b, 0.1f + 0.05f * static_cast<float>(b)});
    else
      v.vectorInfluence.push_back({0, 1.f});
    sub->setVertex(i, v);
  }
  sub->setFace(0, {{0, 1, 2}});
  sub->setCoreMaterialThreadId(-1);
  CalCoreMeshPtr mesh = new CalCoreMesh();
  mesh->addCoreSubmesh(sub);
  auto core = std::make_unique<CalCoreModel>("five");
  core->setCoreSkeleton(skel.get());
  core->addCoreMesh(mesh.get());
  Cal3dCharacter::InMemory what;
  what.mesh_names = {"five.mesh"};
  auto c = Cal3dCharacter::fromCore(std::move(core), what);
  ASSERT_TRUE(c);
  const Influences& in = c->skinMesh().vertices[0].influences;
  float sum = 0;
  for (int k = 0; k < 4; ++k) sum += in.weight[k];
  EXPECT_NEAR(sum, 1.f, 1e-6f);
  EXPECT_EQ(in.bone[0], 4);                       // the strongest first; bone 0 (0.1) dropped
  EXPECT_NEAR(in.weight[0], 0.3f / 0.9f, 1e-6f);  // of 0.15 + 0.2 + 0.25 + 0.3
  for (int k = 0; k < 4; ++k) EXPECT_NE(in.bone[k], 0);
  ASSERT_EQ(c->warnings().size(), 1u);
  EXPECT_NE(c->warnings()[0].find("five.mesh: a vertex has 5 influences, the GPU uses the 4 "
                                  "strongest, renormalised"),
            std::string::npos)
      << c->warnings()[0];
  // With every bone at identity the LBS of the four kept leaves the vertex where it is.
  std::vector<Mat3x4> pal;
  c->update(0);
  c->palette(&pal);
  EXPECT_LT(glm::length(skinLbs(pal.data(), in, c->skinMesh().vertices[0].position) -
                        c->skinMesh().vertices[0].position),
            1e-6f);
}

// A second file of the package, not a human: Testwuson.X, a bison (3205 vertices, 38 bones) with
// three animations. Its walk through CalMixer against assimp's own evaluation, as above: the
// loader is not fitted to one file.
TEST(AvatarAssimp, SecondFileWalksAsAssimpSays) {
  const std::string file = models() + "/X/Testwuson.X";
  if (!fs::exists(file))
    GTEST_SKIP() << "missing " << file << " (Debian package assimp-testmodels)";
  std::string err;
  auto c = loadAssimp(file, AssimpOptions{}, &err);
  ASSERT_TRUE(c) << err;
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(file, assimpImportFlags());
  ASSERT_TRUE(s);
  size_t vertices = 0;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) vertices += s->mMeshes[mi]->mNumVertices;
  EXPECT_EQ(c->skinMesh().vertices.size(), vertices);
  const auto names = c->animationNames();
  ASSERT_EQ(names.size(), s->mNumAnimations);
  unsigned walk = 0;
  for (unsigned a = 0; a < s->mNumAnimations; ++a)
    if (std::string(s->mAnimations[a]->mName.C_Str()) == "Wuson_Walk") walk = a;
  ASSERT_EQ(names[walk], "Wuson_Walk");
  std::printf("Testwuson.X: %zu vertices, %d bones, animations", vertices, c->boneCount());
  for (const auto& n : names) std::printf(" %s", n.c_str());
  std::printf("\n");
  ASSERT_TRUE(c->blendCycle("Wuson_Walk", 1, 0, &err)) << err;
  c->update(0);
  const double tps =
      s->mAnimations[walk]->mTicksPerSecond > 0 ? s->mAnimations[walk]->mTicksPerSecond : 25;
  const double duration = s->mAnimations[walk]->mDuration / tps;
  double t = 0;
  float moved = 0;
  for (double f : {0.1, 0.3, 0.55, 0.8}) {
    const double next = f * duration;
    c->update(static_cast<float>(next - t));
    t = next;
    std::map<std::string, aiMatrix4x4> g;
    animatedGlobals(s, t * tps, &g, walk);
    const auto want = assimpSkin(s, g);
    const auto got = physique(*c);
    ASSERT_EQ(got.size(), want.size());
    float worst = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      worst = std::max(worst, glm::length(got[i] - want[i]));
      moved = std::max(moved, glm::length(want[i] - c->skinMesh().vertices[i].position));
    }
    std::printf("Wuson_Walk t = %.2f s of %.2f: largest difference to assimp %.3g\n", t, duration,
                worst);
    EXPECT_LT(worst, 1e-4f * c->skinMesh().size()) << "t = " << t;
  }
  EXPECT_GT(moved, 0.01f * c->skinMesh().size());
}
