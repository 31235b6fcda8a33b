#include "common/cave_config.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace glcave::cave {
namespace {

std::string configsDir() {
  // Tests run from the build tree; the examples are in the source tree.
  return std::string(GLCAVE_SOURCE_DIR) + "/configs";
}

TEST(CaveConfig, EveryExampleLoads) {
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(configsDir())) {
    if (e.path().extension() != ".json") continue;
    std::string err;
    auto c = loadCaveConfig(e.path().string(), &err);
    EXPECT_TRUE(c) << err;
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(CaveConfig, ReactorCubeIsReadAsWritten) {
  std::string err;
  auto c = loadCaveConfig(configsDir() + "/reactor-4wall.json", &err);
  ASSERT_TRUE(c) << err;
  ASSERT_EQ(c->walls.size(), 4u);
  const Wall* floor = c->wall("floor");
  ASSERT_TRUE(floor);
  EXPECT_EQ(floor->node, "floor-node");
  EXPECT_EQ(floor->stereo, Stereo::kSeparate);
  EXPECT_NEAR(floor->basis.normal.y, 1.0, 1e-12);  // faces up, into the cube
  EXPECT_NEAR(c->wall("left")->basis.normal.x, 1.0, 1e-12);
  EXPECT_NEAR(c->wall("right")->basis.normal.x, -1.0, 1e-12);
  EXPECT_NEAR(c->wall("front")->basis.normal.z, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(c->eye_separation, 0.065);
  EXPECT_EQ(c->net.port, 42999);
}

TEST(CaveConfig, UnitsAndCaveLibCornerOrderAreConverted) {
  std::string err;
  auto c = loadCaveConfig(configsDir() + "/powerwall-2proj.json", &err);
  ASSERT_TRUE(c) << err;
  const Wall* w = c->wall("left-half");
  EXPECT_NEAR(w->screen.lower_right.x, 0.0, 1e-12);  // given third in CAVELib order
  EXPECT_NEAR(w->screen.upper_left.y, 2.0, 1e-12);   // centimetres to metres
  EXPECT_NEAR(c->eye_separation, 0.065, 1e-12);
  EXPECT_NEAR(c->tracker.position.y, 1.7, 1e-12);
}

// A minimal valid config, with one line replaced to make each mistake.
std::string withWalls(const std::string& walls, const std::string& nodes,
                      const std::string& extra = "") {
  return R"({ "nodes": )" + nodes + R"(, "walls": )" + walls + extra + "}";
}
const std::string kWall =
    R"([{ "name": "front", "lower_left": [-1,0,-1], "lower_right": [1,0,-1], "upper_left": [-1,2,-1], "resolution": [800, 600] }])";
const std::string kNodes = R"([{ "name": "n1", "walls": ["front"] }])";

std::string errorOf(const std::string& text) {
  std::string err;
  auto c = parseCaveConfig(text, "cave.json", &err);
  EXPECT_FALSE(c) << "accepted: " << text;
  EXPECT_EQ(err.find('\n'), std::string::npos) << "more than one line: " << err;
  return err;
}

TEST(CaveConfig, MinimalConfigIsValid) {
  std::string err;
  EXPECT_TRUE(parseCaveConfig(withWalls(kWall, kNodes), "cave.json", &err)) << err;
}

TEST(CaveConfig, TrackedHandsAreRead) {
  std::string err;
  auto c = parseCaveConfig(
      withWalls(kWall, kNodes,
                R"(, "tracker": { "source": "path", "quaternion_order": "wxyz", "hands": {)"
                R"( "left": { "source": "path" },)"
                R"( "right": { "source": "fixed", "position": [0.3, 1.1, -0.4],)"
                R"( "orientation": [0, 0, 1, 0] } } })"),
      "cave.json", &err);
  ASSERT_TRUE(c) << err;
  ASSERT_TRUE(c->left_hand);
  EXPECT_EQ(c->left_hand->source, "path");
  ASSERT_TRUE(c->right_hand);
  EXPECT_NEAR(c->right_hand->position.x, 0.3, 1e-12);
  // The head's quaternion order (w first) holds for the hands: [0, 0, 1, 0] is y by 180°.
  EXPECT_NEAR(std::fabs(c->right_hand->orientation.y), 1, 1e-12);
  auto none = parseCaveConfig(withWalls(kWall, kNodes), "cave.json", &err);
  ASSERT_TRUE(none) << err;
  EXPECT_FALSE(none->left_hand);
  EXPECT_FALSE(none->right_hand);
}

TEST(CaveConfig, EachMistakeGetsOneLineNamingTheKey) {
  struct Case {
    std::string text, want;
  };
  auto wallWith = [](const std::string& corners, const std::string& rest = "") {
    return R"([{ "name": "front", )" + corners + R"(, "resolution": [800, 600])" + rest + "}]";
  };
  const Case cases[] = {
      {withWalls(
           wallWith(R"("lower_left": [0,0,0], "lower_right": [1,0,0], "upper_left": [2,0,0])"),
           kNodes),
       "cave.json: walls[0]: corners are collinear (wall 'front')"},
      {withWalls(
           wallWith(R"("lower_left": [0,0,0], "lower_right": [1,0,0], "upper_left": [0.3,1,0])"),
           kNodes),
       "cave.json: walls[0]: corners are not at a right angle"},
      {withWalls(
           wallWith(R"("lower_left": [-1,0,-1], "lower_right": [1,0,-1], "upper_left": [-1,2,-1])",
                    R"(, "stereo": "wobble")"),
           kNodes),
       "cave.json: walls[0].stereo: 'wobble' is not one of mono, quad-buffer"},
      {withWalls(kWall, R"([{ "name": "n1", "walls": [] }])"),
       "cave.json: walls[0]: wall 'front' is driven by no node"},
      {withWalls(kWall,
                 R"([{ "name": "n1", "walls": ["front"] }, { "name": "n2", "walls": ["front"] }])"),
       "cave.json: nodes[1].walls[0]: wall 'front' is driven by two nodes: 'n1' and 'n2'"},
      {withWalls(kWall, R"([{ "name": "n1", "walls": ["back"] }])"),
       "cave.json: nodes[0].walls[0]: 'back' is not a wall of this config"},
      {R"({ "nodes": )" + kNodes +
           R"(, "walls": [{ "name": "front", "lower_left": [-1,0,-1], "lower_right": [1,0,-1], "upper_left": [-1,2,-1], "resolution": [-800, 600] }]})",
       "cave.json: walls[0].resolution: expected [width, height] in pixels"},
      {withWalls(kWall, kNodes, R"(, "eye_separation": -0.1)"),
       "cave.json: eye_separation: must be 0..0.2 m"},
      {withWalls(kWall, kNodes, R"(, "near": 10, "far": 1)"),
       "cave.json: near: need 0 < near < far"},
      {withWalls(kWall, kNodes, R"(, "units": "furlongs")"),
       "cave.json: units: 'furlongs' is not one of"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "source": "telepathy" })"),
       "cave.json: tracker.source: 'telepathy' is not one of fixed, path, log, hid"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "hands": { "middle": {} } })"),
       "cave.json: tracker.hands.middle: unknown key"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "hands": { "left": { "source": "hid" } } })"),
       "cave.json: tracker.hands.left.source: 'hid' is not supported for hands"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "hands": { "right": { "source": "log" } } })"),
       "cave.json: tracker.hands.right.file: a log source needs a file"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "source": "hid", "profile": "vive" })"),
       "cave.json: tracker.profile: hid: unknown profile 'vive' (known: osvr-hdk)"},
      {withWalls(kWall, kNodes, R"(, "tracker": { "hands": [1] })"),
       "cave.json: tracker.hands: expected an object"},
      {withWalls(kWall, kNodes, R"(, "colour": "blue")"), "cave.json: colour: unknown key"},
      {withWalls(kWall, kNodes, R"(, "net": { "port": 70000 })"),
       "cave.json: net.port: 70000 out of range"},
      {R"({ "walls": [ )", "cave.json:1:"},
      {withWalls(kWall, kNodes,
                 R"(, "program": { "projection": { "fov_y": 200, "near": 1, "far": 9 } })"),
       "cave.json: program.projection.fov_y: need 0 < fov_y < 180 degrees, got 200"},
      {withWalls(kWall, kNodes,
                 R"(, "program": { "projection": { "fov_y": 60, "near": 0, "far": 9 } })"),
       "cave.json: program.projection: need 0 < near < far"},
      {withWalls(kWall, kNodes, R"(, "program": { "mvp_uniforms": "mvp" })"),
       "cave.json: program.mvp_uniforms: expected an array of uniform name patterns"},
      {withWalls(kWall, kNodes, R"(, "program": { "camera": 1 })"),
       "cave.json: program.camera: unknown key"},
  };
  for (const auto& c : cases) {
    std::string err = errorOf(c.text);
    EXPECT_EQ(err.rfind(c.want, 0), 0u) << "got:  " << err << "\nwant: " << c.want;
  }
}

TEST(CaveConfig, ProgramCameraIsRead) {
  std::string err;
  auto c = parseCaveConfig(
      withWalls(
          kWall, kNodes,
          R"(, "program": { "mvp_uniforms": ["u_MVP"], "projection": { "fov_y": 60, "near": 1, "far": 1024 } })"),
      "cave.json", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->program.mvp_uniforms, std::vector<std::string>{"u_MVP"});
  EXPECT_FALSE(c->program.projection_uniforms.empty());  // the default patterns stay
  EXPECT_TRUE(c->program.has_projection);
  EXPECT_DOUBLE_EQ(c->program.fov_y_deg, 60);
  EXPECT_DOUBLE_EQ(c->program.far, 1024);
}

TEST(CaveConfig, GlobMatchIsCaseInsensitiveWithStarAndQuestionMark) {
  EXPECT_TRUE(globMatch("*projection*", "ProjectionMatrix"));
  EXPECT_TRUE(globMatch("*modelviewprojection*", "u_ModelViewProjectionMatrix"));
  EXPECT_TRUE(globMatch("*proj", "uProj"));
  EXPECT_FALSE(globMatch("*proj", "uProjection"));
  EXPECT_TRUE(globMatch("u_?vp", "u_mvp"));
  EXPECT_FALSE(globMatch("u_?vp", "u_vp"));
  EXPECT_TRUE(globMatch("*", ""));
  EXPECT_FALSE(globMatch("a*b*c", "aXbY"));
  EXPECT_TRUE(globMatch("a*b*c", "aXbYbZc"));
}

TEST(CaveConfig, ConsoleSectionIsReadAndChecked) {
  std::string err;
  auto c = parseCaveConfig(
      withWalls(kWall, kNodes,
                R"(, "console": { "listen": "127.0.0.1:8080", "status": "239.255.42.100:43000",
                    "key": "s3cret-key", "liveness_ms": 1500, "interval_ms": 100,
                    "thumbnail": 64 })"),
      "cave.json", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->console.listen, "127.0.0.1:8080");
  EXPECT_EQ(c->console.status, "239.255.42.100:43000");
  EXPECT_EQ(c->console.key, "s3cret-key");
  EXPECT_EQ(c->console.liveness_ms, 1500);
  EXPECT_EQ(c->console.interval_ms, 100);
  EXPECT_EQ(c->console.thumbnail, 64);
  // Without the section: no reports, loopback page, no token.
  c = parseCaveConfig(withWalls(kWall, kNodes), "cave.json", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->console.status, "");
  EXPECT_EQ(c->console.listen, "127.0.0.1:0");
  EXPECT_EQ(c->console.key, "");
  struct Case {
    std::string console, want;
  };
  const Case cases[] = {
      {R"("x")", "cave.json: console: expected an object"},
      {R"({ "colour": 1 })", "cave.json: console.colour: unknown key"},
      {R"({ "status": "front:9000" })",
       "cave.json: console.status: 'front:9000' is not a.b.c.d:port"},
      {R"({ "status": "10.0.0.1:0" })", "cave.json: console.status: '10.0.0.1:0' has port 0"},
      {R"({ "listen": 8080 })", "cave.json: console.listen: expected a string"},
      {R"({ "key": "short" })", "cave.json: console.key: need 8..128 characters, got 5"},
      {R"({ "key": "has space in it" })", "cave.json: console.key: use letters, digits"},
      {R"({ "liveness_ms": 10 })", "cave.json: console.liveness_ms: 10 out of range 200..60000"},
      {R"({ "interval_ms": 1.5 })", "cave.json: console.interval_ms: expected an integer"},
      {R"({ "interval_ms": 1000, "liveness_ms": 1500 })",
       "cave.json: console.liveness_ms: must be at least twice console.interval_ms"},
      {R"({ "thumbnail": 8 })", "cave.json: console.thumbnail: use 0 (none) or 16..128 pixels"},
      {R"({ "thumbnail": 400 })", "cave.json: console.thumbnail: 400 out of range 0..128"},
  };
  for (const auto& k : cases) {
    std::string e = errorOf(withWalls(kWall, kNodes, R"(, "console": )" + k.console));
    EXPECT_EQ(e.rfind(k.want, 0), 0u) << "got:  " << e << "\nwant: " << k.want;
  }
}

TEST(CaveConfig, MissingFileIsNamed) {
  std::string err;
  EXPECT_FALSE(loadCaveConfig("/nonexistent/cave.json", &err));
  EXPECT_EQ(err, "/nonexistent/cave.json: cannot open the CAVE config file");
}

}  // namespace
}  // namespace glcave::cave
