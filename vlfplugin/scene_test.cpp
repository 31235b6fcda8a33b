#include "vlfplugin/scene.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "vlfplugin/test_scenes.h"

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

}  // namespace
}  // namespace glcave::vlf
