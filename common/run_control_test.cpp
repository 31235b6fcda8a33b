#include "common/run_control.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace glcave::runctl {
namespace {

glm::dquat yaw(double deg) {
  return glm::angleAxis(glm::radians(deg), glm::dvec3(0, 1, 0));
}

TEST(RunControl, FormatParsesBackToTheSameControl) {
  RunControl c;
  c.paused = true;
  c.head.translation = {0.25, -0.5, 1.125};
  c.head.yaw_deg = -30;
  std::string err;
  auto back = parseRunControl(formatRunControl(c), "ctl", &err);
  ASSERT_TRUE(back) << err;
  EXPECT_TRUE(back->paused);
  EXPECT_EQ(back->head.translation, c.head.translation);
  EXPECT_EQ(back->head.yaw_deg, -30);
  EXPECT_FALSE(back->stereo);
  for (auto mode : {cave::Stereo::kMono, cave::Stereo::kSideBySide, cave::Stereo::kTopBottom,
                    cave::Stereo::kAnaglyph}) {
    c.stereo = mode;
    back = parseRunControl(formatRunControl(c), "ctl", &err);
    ASSERT_TRUE(back) << err;
    EXPECT_EQ(*back, c);
    EXPECT_EQ(stereoFromWire(stereoToWire(mode)), mode);
  }
  EXPECT_EQ(stereoToWire(std::nullopt), noglp::StereoOverride::kConfigured);
  EXPECT_EQ(stereoToWire(cave::Stereo::kSeparate), noglp::StereoOverride::kConfigured);
  EXPECT_FALSE(stereoFromWire(noglp::StereoOverride::kConfigured));
  // An empty file is the default: running, no offset.
  back = parseRunControl("# nothing\n\n", "ctl", &err);
  ASSERT_TRUE(back) << err;
  EXPECT_FALSE(back->paused);
  EXPECT_TRUE(back->head.identity());
}

TEST(RunControl, EachMistakeIsOneLineNamingTheLine) {
  struct Case {
    const char* text;
    const char* says;
  } cases[] = {
      {"paused 2\n", "ctl:1: paused: expected 0 or 1"},
      {"paused\n", "ctl:1: paused: expected 0 or 1"},
      {"\nhead_offset 1 2 3\n", "ctl:2: head_offset: expected DX DY DZ YAW"},
      {"head_offset 1 2 x 0\n", "ctl:1: head_offset: 'x' is not a number"},
      {"head_offset 1 2 nan 0\n", "'nan' is not a number"},
      {"head_offset 101 0 0 0\n", "beyond 100 m"},
      {"head_offset 0 0 0 400\n", "yaw outside"},
      {"paused 0\nspeed 3\n", "ctl:2: unknown key 'speed'"},
      {"stereo separate\n", "ctl:1: stereo: expected mono, side-by-side, top-bottom or anaglyph"},
      {"stereo quad-buffer\n", "stereo: expected mono"},
      {"stereo\n", "stereo: expected mono"},
      {"stereo mono anaglyph\n", "stereo: expected mono"},
  };
  for (const auto& c : cases) {
    std::string err;
    EXPECT_FALSE(parseRunControl(c.text, "ctl", &err)) << c.text;
    EXPECT_NE(err.find(c.says), std::string::npos) << c.text << " -> " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

TEST(RunControl, OffsetRotatesThenTranslatesAndComposes) {
  HeadOffset a;
  a.yaw_deg = 90;
  a.translation = {1, 0, 0};
  tracking::Pose p;
  p.position = {0, 1.7, -1};  // a metre in front (-z)
  tracking::Pose q = a.apply(p);
  // +90 degrees about +y turns -z into -x; then 1 m along +x.
  EXPECT_NEAR(q.position.x, 0, 1e-12);
  EXPECT_NEAR(q.position.y, 1.7, 1e-12);
  EXPECT_NEAR(q.position.z, 0, 1e-12);
  glm::dvec3 fwd = q.orientation * glm::dvec3(0, 0, -1);
  EXPECT_NEAR(fwd.x, -1, 1e-12);
  HeadOffset b;
  b.yaw_deg = -45;
  b.translation = {0, 0.1, 2};
  tracking::Pose two = b.apply(a.apply(p)), once = a.followedBy(b).apply(p);
  EXPECT_NEAR(glm::distance(two.position, once.position), 0, 1e-12);
  EXPECT_NEAR(std::fabs(glm::dot(two.orientation, once.orientation)), 1, 1e-12);
}

TEST(RunControl, RecentreBringsTheHeadToTheTargetLookingAtTheFrontWall) {
  for (double y : {0.0, 37.0, -120.0, 179.0}) {
    tracking::Pose head;
    head.position = {0.6, 1.62, 0.9};
    head.orientation = yaw(y) * glm::angleAxis(0.2, glm::dvec3(1, 0, 0));  // a little pitch
    HeadOffset o = recentreOffset(head, {0.1, 5.0, -0.2});
    tracking::Pose q = o.apply(head);
    EXPECT_NEAR(q.position.x, 0.1, 1e-9) << y;
    EXPECT_NEAR(q.position.y, 1.62, 1e-9) << y;  // the height is kept
    EXPECT_NEAR(q.position.z, -0.2, 1e-9) << y;
    glm::dvec3 f = q.orientation * glm::dvec3(0, 0, -1);
    EXPECT_NEAR(f.x, 0, 1e-9) << y;
    EXPECT_LT(f.z, -0.9) << y;  // towards the front wall, the pitch kept
  }
}

TEST(RunControl, WatcherReadsChangesKeepsTheLastGoodFile) {
  std::string path =
      (std::filesystem::temp_directory_path() / ("glcave_runctl_" + std::to_string(getpid())))
          .string();
  std::remove(path.c_str());
  RunControlWatcher w(path);
  std::string err;
  EXPECT_FALSE(w.poll(&err));  // no file yet
  RunControl c;
  c.paused = true;
  ASSERT_TRUE(writeRunControl(path, c, &err)) << err;
  EXPECT_TRUE(w.poll(&err));
  EXPECT_TRUE(w.control().paused);
  EXPECT_FALSE(w.poll(&err));  // unchanged
  std::ofstream(path) << "paused maybe\n";
  err.clear();
  EXPECT_FALSE(w.poll(&err));
  EXPECT_NE(err.find("paused: expected 0 or 1"), std::string::npos) << err;
  EXPECT_TRUE(w.control().paused);  // the last good one
  c.paused = false;
  c.head.yaw_deg = 10;
  ASSERT_TRUE(writeRunControl(path, c, &err)) << err;
  err.clear();
  EXPECT_TRUE(w.poll(&err)) << err;
  EXPECT_FALSE(w.control().paused);
  EXPECT_EQ(w.control().head.yaw_deg, 10);
  c.stereo = cave::Stereo::kTopBottom;  // a change of the stereo switch alone is a change
  ASSERT_TRUE(writeRunControl(path, c, &err)) << err;
  EXPECT_TRUE(w.poll(&err)) << err;
  EXPECT_EQ(w.control().stereo, cave::Stereo::kTopBottom);
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace glcave::runctl
