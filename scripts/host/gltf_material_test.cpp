// Tangents derived for normal maps (gltf_material.cpp): the direction of +u, and the
// handedness that makes cross(n, t) * w point up the image (-v), glTF's convention.
#include <gtest/gtest.h>

#include "scripts/host/gltf_scene.h"

namespace glcave::host {
namespace {

// A quad in the z = 0 plane facing +z; uv[i] at corners (-1,-1), (1,-1), (1,1), (-1,1).
MeshData quad(const glm::vec2 (&uv)[4]) {
  MeshData m;
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.texcoords[0].assign(uv, uv + 4);
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

void expectTangent(const glm::vec4& t, glm::vec3 dir, float w) {
  EXPECT_NEAR(t.x, dir.x, 1e-5f);
  EXPECT_NEAR(t.y, dir.y, 1e-5f);
  EXPECT_NEAR(t.z, dir.z, 1e-5f);
  EXPECT_EQ(t.w, w);
}

TEST(Tangents, ImageUprightOnTheQuad) {
  // u along +x, v down the image along -y (make_host_assets.py's quad): t = +x, b = +y.
  auto t = deriveTangents(quad({{0, 1}, {1, 1}, {1, 0}, {0, 0}}), 0);
  ASSERT_EQ(t.size(), 4u);
  for (const auto& v : t) expectTangent(v, {1, 0, 0}, 1);
}

TEST(Tangents, ImageTurnedAQuarter) {
  // u along +y, v along +x: t = +y, the image's up (-v) is -x = cross(+z, +y): w = +1.
  auto t = deriveTangents(quad({{0, 0}, {0, 1}, {1, 1}, {1, 0}}), 0);
  for (const auto& v : t) expectTangent(v, {0, 1, 0}, 1);
}

TEST(Tangents, MirroredImageIsLeftHanded) {
  // u along -x: t = -x; the up stays +y, but cross(+z, -x) = -y: w = -1.
  auto t = deriveTangents(quad({{1, 1}, {0, 1}, {0, 0}, {1, 0}}), 0);
  for (const auto& v : t) expectTangent(v, {-1, 0, 0}, -1);
}

TEST(Tangents, NoTextureAreaStillGivesAPerpendicularUnitTangent) {
  auto t = deriveTangents(quad({{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}}), 0);
  for (const auto& v : t) {
    EXPECT_NEAR(glm::length(glm::vec3(v)), 1.0f, 1e-5f);
    EXPECT_NEAR(v.z, 0.0f, 1e-5f);
  }
}

}  // namespace
}  // namespace glcave::host
