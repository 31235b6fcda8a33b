#include "scripts/host/scene_graph.h"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

namespace glcave::host {
namespace {

TEST(SceneGraph, WorldIsParentTimesLocal) {
  SceneGraph g;
  int a = g.create("a"), b = g.create("b");
  ASSERT_TRUE(g.setParent(a, SceneGraph::kRoot, nullptr));
  ASSERT_TRUE(g.setParent(b, a, nullptr));
  g.setTranslation(a, {1, 0, 0});
  glm::quat q = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  g.setRotation(a, {q.x, q.y, q.z, q.w});
  g.setScale(a, glm::vec3(2));
  g.setTranslation(b, {0, 0, 1});
  glm::vec3 p = glm::vec3(g.world(b)[3]);
  // b at local z=1, scaled by 2, rotated 90 degrees about y (z -> x), moved by 1 in x.
  EXPECT_NEAR(p.x, 3, 1e-5);
  EXPECT_NEAR(p.y, 0, 1e-5);
  EXPECT_NEAR(p.z, 0, 1e-5);
}

TEST(SceneGraph, CollectsReachableVisibleNodes) {
  SceneGraph g;
  int a = g.create("a"), b = g.create("b"), c = g.create("c");
  g.setParent(a, SceneGraph::kRoot, nullptr);
  g.setParent(b, a, nullptr);
  g.addMesh(a, 0);
  g.addMesh(b, 1);
  g.addMesh(c, 2);  // c is not attached: not drawn
  LightData l;
  l.type = LightData::kSpot;
  g.setLight(b, l);
  g.setTranslation(b, {0, 2, 0});
  std::vector<SceneGraph::Draw> d;
  std::vector<SceneGraph::Lit> lit;
  g.collect(&d, &lit);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].mesh, 0);
  EXPECT_EQ(d[1].mesh, 1);
  ASSERT_EQ(lit.size(), 1u);
  EXPECT_EQ(lit[0].position, glm::vec3(0, 2, 0));
  EXPECT_EQ(lit[0].direction, glm::vec3(0, 0, -1));
  g.setVisible(a, false);  // hides its subtree
  d.clear();
  lit.clear();
  g.collect(&d, &lit);
  EXPECT_TRUE(d.empty());
  EXPECT_TRUE(lit.empty());
}

TEST(SceneGraph, RefusesCyclesAndReparentsCleanly) {
  SceneGraph g;
  int a = g.create("a"), b = g.create("b");
  g.setParent(a, SceneGraph::kRoot, nullptr);
  g.setParent(b, a, nullptr);
  std::string err;
  EXPECT_FALSE(g.setParent(a, b, &err));
  EXPECT_NE(err.find("a cycle"), std::string::npos);
  EXPECT_FALSE(g.setParent(SceneGraph::kRoot, a, &err));
  EXPECT_TRUE(g.setParent(b, SceneGraph::kRoot, nullptr));
  EXPECT_TRUE(g.children(a).empty());
  EXPECT_EQ(g.children(SceneGraph::kRoot).size(), 2u);
  EXPECT_EQ(g.find(SceneGraph::kRoot, "b"), b);
  EXPECT_EQ(g.find(a, "b"), -1);
}

}  // namespace
}  // namespace glcave::host
