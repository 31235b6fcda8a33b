#include "tools/console/control_desk.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tools/console/console_cmd.h"

namespace glcave::console {
namespace {

struct Recorder {
  std::vector<runctl::RunControl> delivered;
  std::string refuse;  // what deliver answers ("" = done)
  ControlDesk::Deliver deliver() {
    return [this](const runctl::RunControl& c, const ControlRequest&) {
      if (!refuse.empty()) return refuse;
      delivered.push_back(c);
      return std::string();
    };
  }
};

ControlRequest withValue(const std::string& v) {
  ControlRequest r;
  r.value = v;
  return r;
}

TEST(ControlDesk, PauseAndResumeDeliverTheWholeControlOnce) {
  Recorder rec;
  ControlDesk desk({0, 0, 0}, rec.deliver());
  EXPECT_EQ(desk.pause(false), "not paused");
  EXPECT_EQ(desk.pause(true), "");
  EXPECT_EQ(desk.pause(true), "paused already");
  ASSERT_EQ(rec.delivered.size(), 1u);
  EXPECT_TRUE(rec.delivered[0].paused);
  // A delivery that fails leaves the control in force as it was.
  rec.refuse = "cannot write it";
  EXPECT_EQ(desk.pause(false), "cannot write it");
  EXPECT_TRUE(desk.control().paused);
  rec.refuse.clear();
  EXPECT_EQ(desk.pause(false), "");
  EXPECT_FALSE(desk.control().paused);
}

TEST(ControlDesk, RecentreBringsTheReportedHeadToTheCentreLookingAtTheFrontWall) {
  Recorder rec;
  ControlDesk desk({0.5, 0, -0.5}, rec.deliver());
  EXPECT_EQ(desk.recentre(withValue("head")), "no wall has reported a head pose yet");
  ControlRequest r = withValue("head");
  r.head_position = std::array<float, 3>{1.0f, 1.6f, 1.0f};
  const float s = std::sqrt(0.5f);  // turned 90 degrees left (about +y)
  r.head_orientation = {0, s, 0, s};
  ASSERT_EQ(desk.recentre(r), "");
  tracking::Pose head;
  head.position = {1.0, 1.6, 1.0};
  head.orientation = glm::dquat(s, 0, s, 0);
  tracking::Pose moved = desk.control().head.apply(head);
  EXPECT_NEAR(moved.position.x, 0.5, 1e-6);
  EXPECT_NEAR(moved.position.y, 1.6, 1e-6);  // the height is kept
  EXPECT_NEAR(moved.position.z, -0.5, 1e-6);
  glm::dvec3 forward = moved.orientation * glm::dvec3(0, 0, -1);
  EXPECT_NEAR(forward.z, -1, 1e-6);
  EXPECT_EQ(desk.recentre(withValue("reset")), "");
  EXPECT_TRUE(desk.control().head.identity());
  EXPECT_EQ(rec.delivered.size(), 2u);
}

TEST(ControlDesk, StereoTakesTheSwitchableModesAndConfigured) {
  Recorder rec;
  ControlDesk desk({0, 0, 0}, rec.deliver());
  EXPECT_EQ(desk.stereo(withValue("configured")),
            "the walls are in their configured modes already");
  EXPECT_EQ(desk.stereo(withValue("side-by-side")), "");
  EXPECT_EQ(desk.control().stereo, cave::Stereo::kSideBySide);
  EXPECT_EQ(desk.stereo(withValue("side-by-side")), "the walls are in side-by-side already");
  EXPECT_NE(desk.stereo(withValue("separate")).find("is not mono, side-by-side"),
            std::string::npos);
  EXPECT_EQ(desk.stereo(withValue("configured")), "");
  EXPECT_FALSE(desk.control().stereo);
  EXPECT_EQ(rec.delivered.size(), 2u);
}

TEST(ControlDesk, InstallGivesTheButtonsActsAndLeavesRestartAlone) {
  Recorder rec;
  ControlDesk desk({0, 0, 0}, rec.deliver());
  auto controls = standardControls();
  desk.install(controls);
  for (auto& c : controls) {
    if (c.id == "restart") {
      EXPECT_FALSE(c.act);
      EXPECT_FALSE(c.unavailable.empty());
      continue;
    }
    ASSERT_TRUE(c.act) << c.id;
    EXPECT_TRUE(c.unavailable.empty()) << c.id;
  }
  auto stereo = std::find_if(controls.begin(), controls.end(),
                             [](const Control& c) { return c.id == "stereo"; });
  EXPECT_EQ(stereo->current(), "as configured");
  EXPECT_EQ(stereo->act(withValue("anaglyph")), "");
  EXPECT_EQ(stereo->current(), "anaglyph");
}

TEST(ClusterControls, TheStateAndRestartGoAsControlMessages) {
  ControlDesk desk({0, 0, 0}, sendStateToMaster);
  auto controls = standardControls();
  installClusterControls(controls, desk);
  std::vector<noglp::Control> sent;
  ControlRequest r;
  EXPECT_NE(desk.pause(true, r).find("does not hear the stream"), std::string::npos);
  r.send_to_stream = [&](noglp::Control c) {
    sent.push_back(c);
    return std::string();
  };
  ASSERT_EQ(desk.pause(true, r), "");
  r.value = "top-bottom";
  ASSERT_EQ(desk.stereo(r), "");
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[1].kind, noglp::Control::Kind::kState);
  EXPECT_TRUE(sent[1].paused);  // the whole control each time
  EXPECT_EQ(sent[1].stereo, noglp::StereoOverride::kTopBottom);
  auto restart = std::find_if(controls.begin(), controls.end(),
                              [](const Control& c) { return c.id == "restart"; });
  ASSERT_TRUE(restart->act);
  r.node = "front";
  EXPECT_NE(restart->act(r).find("'front' is not reporting"), std::string::npos);
  r.node_boot = 0x1234abcd;
  EXPECT_EQ(restart->act(r), "");
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent[2].kind, noglp::Control::Kind::kRestart);
  EXPECT_EQ(sent[2].node, "front");
  EXPECT_EQ(sent[2].boot, 0x1234abcdu);
}

}  // namespace
}  // namespace glcave::console
