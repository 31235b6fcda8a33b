#include "avatar/gltf_skin.h"
#include "avatar/ik.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace glcave::avatar;

namespace {
const std::string kSimpleSkin = std::string(GLCAVE_ASSETS) + "/gltf/SimpleSkin.gltf";

float zAngleDegrees(const glm::quat& q) {  // rotations of SimpleSkin are about +z
  return 2 * std::atan2(q.z, q.w) * 180 / static_cast<float>(M_PI);
}
}  // namespace

TEST(AvatarGltf, SimpleSkinLoadsWithTwoJoints) {
  if (!std::filesystem::exists(kSimpleSkin)) {
    GTEST_SKIP() << "missing " << kSimpleSkin;
  }
  std::string err;
  auto c = GltfCharacter::load(kSimpleSkin, &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->jointCount(), 2);
  EXPECT_EQ(c->skinMesh().vertices.size(), 10u);
  EXPECT_EQ(c->skinMesh().parts.at(0).indices.size(), 24u);
  EXPECT_EQ(c->animationNames(), std::vector<std::string>{"animation0"});
  EXPECT_FLOAT_EQ(c->animationDuration(0), 5.5f);
}

// The file's keys (accessor 6, decoded): rotations of node 2 about z of 0, 45, 90, 90, 45,
// 0, 0, -45, -90, -90, -45, 0 degrees at t = 0, 0.5, ..., 5.5 s (0.383/0.924 is 45.03°).
TEST(AvatarGltf, SimpleSkinJointRotationsMatchTheKeys) {
  if (!std::filesystem::exists(kSimpleSkin)) {
    GTEST_SKIP() << "missing " << kSimpleSkin;
  }
  std::string err;
  auto c = GltfCharacter::load(kSimpleSkin, &err);
  ASSERT_TRUE(c) << err;
  const float keys[12] = {0, 45.03f, 90, 90, 45.03f, 0, 0, -45.03f, -90, -90, -45.03f, 0};
  for (int k = 0; k < 12; ++k) {
    c->poseAt(0, 0.5f * static_cast<float>(k));
    EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), keys[k], 0.02f) << "key " << k;
  }
  // Between keys: slerp, so half-way between 0 and 45 is 22.5.
  c->poseAt(0, 0.25f);
  EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), 22.51f, 0.02f);
  c->poseAt(0, 3.75f);
  EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), -67.5f, 0.05f);
  // Skinning: the top vertex (0.5, 2, 0), all on joint 1 (node 2 at y = 1), turns 90° about
  // (0, 1, 0) at t = 1: to (-1, 1.5, 0).
  c->poseAt(0, 1);
  std::vector<Mat3x4> pal;
  c->palette(&pal);
  const auto& v = c->skinMesh().vertices[9];
  ASSERT_EQ(v.position, glm::vec3(0.5f, 2, 0));
  const glm::vec3 p = skinLbs(pal.data(), v.influences, v.position);
  EXPECT_LT(glm::length(p - glm::vec3(-1, 1.5f, 0)), 1e-3f) << p.x << " " << p.y;
  // The mixer plays the same animation: a cycle at full weight at t = 1 s.
  ASSERT_TRUE(c->blendCycle("animation0", 1, 0, &err)) << err;
  c->update(1.0f);
  EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), 90, 0.02f);
  c->update(2.0f);  // t = 3
  EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), 0, 0.02f);
  c->update(3.0f);  // t = 6: loops to 0.5
  EXPECT_NEAR(zAngleDegrees(c->nodeRotation(2)), 45.03f, 0.05f);
  EXPECT_FALSE(c->blendCycle("walk", 1, 0, &err));
  EXPECT_EQ(err, "no animation 'walk' (loaded: animation0)");
}

TEST(AvatarGltf, BadSkinsAreRefusedWithOneLine) {
  if (!std::filesystem::exists(kSimpleSkin)) {
    GTEST_SKIP() << "missing " << kSimpleSkin;
  }
  std::ifstream in(kSimpleSkin);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto dir =
      std::filesystem::temp_directory_path() / ("glcave_avatar_gltf_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    const auto p = (dir / name).string();
    std::ofstream(p) << t;
    return p;
  };
  struct Case {
    std::string file, want;
  };
  const std::vector<Case> cases = {
      {variant("eight.gltf", "\"WEIGHTS_0\" : 3",
               "\"WEIGHTS_0\" : 3, \"JOINTS_1\" : 2, \"WEIGHTS_1\" : 3"),
       "has JOINTS_1/WEIGHTS_1: more than 4 joints per vertex, the avatar supports 4"},
      {variant("noskin.gltf", "\"skin\" : 0,", "\"skins_removed\" : 0,"), ""},
      {variant("joint.gltf", "\"joints\" : [ 1, 2 ]", "\"joints\" : [ 1, 7 ]"),
       "skin 0 names node 7"},
      {variant("trunc.gltf", "\"byteLength\" : 168", "\"byteLength\" : 16"), "Failed to decode"},
      {variant("short.gltf", "\"byteLength\" : 120", "\"byteLength\" : 60"),
       "accessor 1 reaches past its buffer"},
      {(dir / "nothere.gltf").string(), "nothere.gltf"},
  };
  for (const auto& k : cases) {
    std::string err;
    EXPECT_FALSE(GltfCharacter::load(k.file, &err)) << k.file;
    std::printf("  refused: %s\n", err.c_str());
    EXPECT_FALSE(err.empty());
    EXPECT_NE(err.find(k.want), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

namespace {
std::string base64(const std::vector<uint8_t>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = static_cast<uint32_t>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<uint32_t>(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= in[i + 2];
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}
template <class T>
void append(std::vector<uint8_t>* b, const std::vector<T>& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(v.data());
  b->insert(b->end(), p, p + v.size() * sizeof(T));
}
}  // namespace

// A glTF arm written here: joints 0 (shoulder), 1 (elbow), 2 (hand) 0.3 m apart along +x, one
// vertex on each. The arm IK (the same template Cal3D characters use) puts the hand joint on
// reachable targets within 1 mm, and the skinned hand vertex with it.
TEST(AvatarGltf, ArmIkOnAGltfSkin) {
  std::vector<uint8_t> buf;
  const std::vector<float> pos = {0, 0, 0, 0.3f, 0, 0, 0.6f, 0, 0};
  const std::vector<uint16_t> joints = {0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
  const std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  std::vector<float> ibm;
  for (float x : {0.f, -0.3f, -0.6f})
    ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, 0, 0, 1});
  const std::vector<uint16_t> idx = {0, 1, 2};
  append(&buf, pos);      // 0..36
  append(&buf, joints);   // 36..60
  append(&buf, weights);  // 60..108
  append(&buf, ibm);      // 108..300
  append(&buf, idx);      // 300..306
  const std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,3]}],
"nodes":[{"name":"shoulder","children":[1]},{"name":"elbow","translation":[0.3,0,0],"children":[2]},
{"name":"hand","translation":[0.3,0,0]},{"mesh":0,"skin":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2},"indices":4}]}],
"skins":[{"joints":[0,1,2],"inverseBindMatrices":3}],
"buffers":[{"byteLength":306,"uri":"data:application/octet-stream;base64,)" +
                           base64(buf) + R"("}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},
{"buffer":0,"byteOffset":60,"byteLength":48},{"buffer":0,"byteOffset":108,"byteLength":192},
{"buffer":0,"byteOffset":300,"byteLength":6}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[0.6,0,0]},
{"bufferView":1,"componentType":5123,"count":3,"type":"VEC4"},
{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"},
{"bufferView":3,"componentType":5126,"count":3,"type":"MAT4"},
{"bufferView":4,"componentType":5123,"count":3,"type":"SCALAR"}]})";
  const auto path = std::filesystem::temp_directory_path() /
                    ("glcave_avatar_arm_" + std::to_string(getpid()) + ".gltf");
  std::ofstream(path) << json;
  std::string err;
  auto c = GltfCharacter::load(path.string(), &err);
  ASSERT_TRUE(c) << err;
  ASSERT_EQ(c->jointCount(), 3);
  EXPECT_EQ(c->jointId("hand"), 2);
  TwoBoneIk ik;
  for (const glm::vec3 t :
       {glm::vec3(0.3f, 0.3f, 0), glm::vec3(0.1f, -0.4f, 0.2f), glm::vec3(0, 0, 0.55f)}) {
    c->update(0);
    const auto r = applyArmIk(*c, 0, 1, 2, t, glm::vec3(0, 0, -1), ik);
    EXPECT_TRUE(r.reachable);
    EXPECT_LT(glm::length(c->boneTranslationAbsolute(2) - t), 1e-3f);
    std::vector<Mat3x4> pal;
    c->palette(&pal);
    const auto& v = c->skinMesh().vertices[2];
    EXPECT_LT(glm::length(skinLbs(pal.data(), v.influences, v.position) - t), 1e-3f);
  }
}
