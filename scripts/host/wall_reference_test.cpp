// glcave-host --wall-view's clip matrix (wall_reference.h): where it puts the wall's corners
// for each eye, the world placement, and its one-line errors.
#include "scripts/host/wall_reference.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::host {
namespace {

// A 2 x 2 m wall 1 m in front of a head at (0, 1, 0), its centre straight ahead.
std::string writeConfig(const std::string& name, const std::string& tracker,
                        const std::string& world = R"({"origin": [0, 0, 0], "scale": 1})") {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << R"({"nodes": [{"name": "n", "walls": ["front"]}],
    "walls": [{"name": "front", "lower_left": [-1, 0, -1], "lower_right": [1, 0, -1],
               "upper_left": [-1, 2, -1], "resolution": [64, 64]}],
    "eye_separation": 0.1, "tracker": )"
                      << tracker << R"(, "world": )" << world << "}";
  return path.string();
}

glm::vec3 ndc(const std::array<float, 16>& clip, glm::vec3 p) {
  const glm::vec4 c = glm::make_mat4(clip.data()) * glm::vec4(p, 1.0f);
  return glm::vec3(c) / c.w;
}

TEST(WallView, CornersOfTheWallAreTheCornersOfTheFrustumForEachEye) {
  const std::string cfg =
      writeConfig("glcave_wall_view_a.json", R"({"source": "fixed", "position": [0, 1, 0]})");
  std::string err;
  for (const char* eye : {"centre", "left", "right"}) {
    auto clip = wallClipFromSpec(cfg + ":front:" + eye, &err);
    ASSERT_TRUE(clip) << err;
    // world.origin 0: the program's eye space is tracker space; the wall's corners are its
    // frustum's corners whatever the eye, and any point of the wall lands where it is on the
    // wall (the frustum is off-axis), its centre in the middle.
    EXPECT_NEAR(ndc(*clip, {-1, 0, -1}).x, -1.0, 1e-5) << eye;
    EXPECT_NEAR(ndc(*clip, {-1, 0, -1}).y, -1.0, 1e-5) << eye;
    EXPECT_NEAR(ndc(*clip, {1, 2, -1}).x, 1.0, 1e-5) << eye;
    EXPECT_NEAR(ndc(*clip, {1, 2, -1}).y, 1.0, 1e-5) << eye;
    const float centre = ndc(*clip, {0, 1, -1}).x;
    EXPECT_NEAR(centre, 0.0, 1e-5) << eye;
    // A point 1 m behind the wall straight ahead of the head: on the wall halfway between the
    // eye and it: left of the centre for the left eye, right of it for the right (uncrossed
    // disparity, half of each eye's 0.05 m offset over the wall's 1 m half width).
    const float far = ndc(*clip, {0, 1, -2}).x;
    const double expect = std::string(eye) == "centre" ? 0.0
                          : std::string(eye) == "left" ? -0.025
                                                       : 0.025;
    EXPECT_NEAR(far, expect, 1e-5) << eye;
  }
}

TEST(WallView, TheHeadsOrientationTurnsTheEyesAndWorldOriginMovesTheScene) {
  // Turned 90 degrees about y, the eyes lie along z: a point straight ahead shows no parallax.
  const std::string turned = writeConfig(
      "glcave_wall_view_b.json",
      R"({"source": "fixed", "position": [0, 1, 0], "orientation": [0.7071068, 0, 0.7071068, 0],
          "quaternion_order": "wxyz"})");
  std::string err;
  auto l = wallClipFromSpec(turned + ":front:left", &err);
  ASSERT_TRUE(l) << err;
  EXPECT_NEAR(ndc(*l, {0, 1, -2}).x, 0.0, 1e-5);
  // world.origin (0, 1, 0): the program's eye-space origin sits at the head, so its point
  // (0, 0, -1) is the wall's centre.
  const std::string moved =
      writeConfig("glcave_wall_view_c.json", R"({"source": "fixed", "position": [0, 1, 0]})",
                  R"({"origin": [0, 1, 0], "scale": 1})");
  auto c = wallClipFromSpec(moved + ":front:centre", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_NEAR(ndc(*c, {0, 0, -1}).x, 0.0, 1e-5);
  EXPECT_NEAR(ndc(*c, {0, 0, -1}).y, 0.0, 1e-5);
}

TEST(WallView, BadSpecsAreOneLineErrors) {
  const std::string cfg =
      writeConfig("glcave_wall_view_d.json", R"({"source": "fixed", "position": [0, 1, 0]})");
  const std::string path = writeConfig("glcave_wall_view_e.json", R"({"source": "path"})");
  const std::string behind =
      writeConfig("glcave_wall_view_f.json", R"({"source": "fixed", "position": [0, 1, -2]})");
  const std::pair<std::string, std::string> cases[] = {
      {"front", "expected CONFIG:WALL:EYE"},
      {cfg + ":front:", "expected CONFIG:WALL:EYE"},
      {cfg + ":front:middle", "eye 'middle' is not left, right or centre"},
      {cfg + "x:front:left", "cannot open"},
      {cfg + ":ceiling:left", "has no wall 'ceiling'"},
      {path + ":front:left", "the tracker source is 'path'"},
      {behind + ":front:left", "eye behind the screen"},
  };
  for (const auto& [spec, text] : cases) {
    std::string err;
    EXPECT_FALSE(wallClipFromSpec(spec, &err)) << spec;
    EXPECT_NE(err.find("--wall-view " + spec + ": "), std::string::npos) << err;
    EXPECT_NE(err.find(text), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace glcave::host
