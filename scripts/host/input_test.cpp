#include "scripts/host/input.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace glcave::host {
namespace {

TEST(Events, ParsesKeysMouseAndWheel) {
  std::string err;
  auto ev = parseEvents(
      "# a comment\n"
      "{\"t\": 0, \"type\": \"keydown\", \"key\": \"a\", \"mods\": [\"shift\"]}\n"
      "\n"
      "{\"t\": 0.5, \"type\": \"mousemove\", \"x\": 10, \"y\": 20}\n"
      "{\"t\": 0.5, \"type\": \"mousedown\", \"button\": \"right\"}\n"
      "{\"t\": 1, \"type\": \"wheel\", \"dy\": -2}\n",
      "ev.jsonl", &err);
  ASSERT_TRUE(ev) << err;
  ASSERT_EQ(ev->size(), 4u);
  EXPECT_EQ((*ev)[0].key, "A");  // letters are named in upper case
  EXPECT_EQ((*ev)[0].mods, kShift);
  EXPECT_EQ((*ev)[1].x, 10);
  EXPECT_TRUE(std::isnan((*ev)[2].x));  // no position: the mouse stays where it is
  EXPECT_EQ((*ev)[2].button, "right");
  EXPECT_EQ((*ev)[3].dy, -2);
  EXPECT_EQ(eventArgsJson((*ev)[3], 1, 2), "{\"dx\":0.0,\"dy\":-2.0,\"x\":1.0,\"y\":2.0}");
}

TEST(Events, MalformedLinesNameFileAndLine) {
  struct Case {
    const char* text;
    const char* want;
  } cases[] = {
      {"{\"t\": 0, \"type\": \"keydown\", \"key\": \"A\"\n", "ev:1: not a JSON object"},
      {"\n{\"type\": \"keydown\", \"key\": \"A\"}\n", "ev:2: \"t\" must be a number"},
      {"{\"t\": 0, \"type\": \"keypress\", \"key\": \"A\"}\n",
       "ev:1: unknown event type 'keypress'"},
      {"{\"t\": 0, \"type\": \"keydown\", \"key\": \"Hyper\"}\n",
       "ev:1: 'Hyper' is not a key name"},
      {"{\"t\": 1, \"type\": \"keyup\", \"key\": \"A\"}\n{\"t\": 0.5, \"type\": \"keyup\", "
       "\"key\": \"A\"}",
       "ev:2: \"t\" goes back in time"},
      {"{\"t\": 0, \"type\": \"mousemove\", \"x\": 1}\n", "ev:1: \"x\" and \"y\" must be numbers"},
      {"{\"t\": 0, \"type\": \"mousedown\", \"button\": \"fourth\"}\n",
       "ev:1: mousedown: \"button\" must be left, right or middle"},
      {"{\"t\": 0, \"type\": \"keydown\", \"key\": \"A\", \"when\": 3}\n",
       "ev:1: unknown key 'when'"},
      {"{\"t\": 0, \"type\": \"keydown\", \"key\": \"A\", \"mods\": [\"meta\"]}\n",
       "ev:1: \"mods\": '\"meta\"' is not shift"},
  };
  for (const auto& c : cases) {
    std::string err;
    EXPECT_FALSE(parseEvents(c.text, "ev", &err)) << c.text;
    EXPECT_EQ(err.rfind(c.want, 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos);
  }
  std::string err;
  EXPECT_FALSE(loadEvents("/nonexistent/ev.jsonl", &err));
  EXPECT_EQ(err, "/nonexistent/ev.jsonl: cannot open the events file");
}

TEST(Keys, NamesOfGlfwCodes) {
  EXPECT_STREQ(keyName('A'), "A");
  EXPECT_STREQ(keyName('7'), "7");
  EXPECT_STREQ(keyName(256), "Escape");
  EXPECT_STREQ(keyName(265), "Up");
  EXPECT_STREQ(keyName(301), "F12");
  EXPECT_EQ(keyName(1000), nullptr);
  EXPECT_TRUE(knownKeyName("Space"));
  EXPECT_FALSE(knownKeyName("space"));
}

TEST(Tracker, FixedCircleAndLogSources) {
  std::string err;
  auto f = openTracker("left=fixed:0.1,1.2,-0.3", &err);
  ASSERT_TRUE(f) << err;
  EXPECT_EQ(f->name, "left");
  EXPECT_DOUBLE_EQ(f->source->at(0).position.z, -0.3);
  auto c = openTracker("circle", &err);
  ASSERT_TRUE(c) << err;
  EXPECT_EQ(c->name, "head");
  EXPECT_NE(c->source->at(0).position, c->source->at(2000000).position);  // it walks
  std::string path = testing::TempDir() + "/poses.csv";
  std::ofstream(path) << "t,x,y,z,qx,qy,qz,qw\n0,0,1,0,0,0,0,1\n1,2,1,0,0,0,0,1\n";
  auto l = openTracker("head=log:" + path, &err);
  ASSERT_TRUE(l) << err;
  EXPECT_NEAR(l->source->at(500000).position.x, 1.0, 1e-9);  // interpolated halfway
}

TEST(Tracker, FromTheCaveConfigsTrackerSection) {
  std::string err;
  // The demo CAVE walks the demo path.
  auto demo = openTracker("config:" GLCAVE_SOURCE_DIR "/configs/demo-4wall.json", &err);
  ASSERT_TRUE(demo) << err;
  auto circle = openTracker("circle", &err);
  EXPECT_EQ(demo->source->at(1234567).position, circle->source->at(1234567).position);
  // A fixed tracker and a log relative to the config.
  std::string dir = testing::TempDir();
  std::ofstream(dir + "/fixed.json")
      << R"({"name": "t", "nodes": [{"name": "local", "walls": ["front"]}], "walls": [{"name": "front", "lower_left": [-1, 0, -1],
             "lower_right": [1, 0, -1], "upper_left": [-1, 2, -1], "resolution": [64, 64]}],
             "tracker": {"source": "fixed", "position": [0.5, 1.5, 0.25]}})";
  auto fixed = openTracker("right=config:" + dir + "/fixed.json", &err);
  ASSERT_TRUE(fixed) << err;
  EXPECT_EQ(fixed->name, "right");
  EXPECT_DOUBLE_EQ(fixed->source->at(0).position.x, 0.5);
  std::ofstream(dir + "/p.csv") << "0,0,1,2,0,0,0,1\n";
  std::ofstream(dir + "/log.json")
      << R"({"name": "t", "nodes": [{"name": "local", "walls": ["front"]}], "walls": [{"name": "front", "lower_left": [-1, 0, -1],
             "lower_right": [1, 0, -1], "upper_left": [-1, 2, -1], "resolution": [64, 64]}],
             "tracker": {"source": "log", "file": "p.csv"}})";
  auto log = openTracker("config:" + dir + "/log.json", &err);
  ASSERT_TRUE(log) << err;
  EXPECT_DOUBLE_EQ(log->source->at(0).position.z, 2);
  std::ofstream(dir + "/hid.json")
      << R"({"name": "t", "nodes": [{"name": "local", "walls": ["front"]}], "walls": [{"name": "front", "lower_left": [-1, 0, -1],
             "lower_right": [1, 0, -1], "upper_left": [-1, 2, -1], "resolution": [64, 64]}],
             "tracker": {"source": "hid"}})";
  // A HID tracker of the config: no such device here, one line saying so.
  EXPECT_FALSE(openTracker("config:" + dir + "/hid.json", &err));
  EXPECT_NE(err.find("hid osvr-hdk: no device 1532:0b00 found"), std::string::npos) << err;
  EXPECT_FALSE(openTracker("hid:osvr-hdk:/dev/null", &err));
  EXPECT_NE(err.find("cannot open /dev/null (not a hidraw device"), std::string::npos) << err;
  EXPECT_FALSE(openTracker("hid:wiimote", &err));
  EXPECT_NE(err.find("unknown profile 'wiimote'"), std::string::npos) << err;
  EXPECT_FALSE(openTracker("hid:osvr-hdk@1,2", &err));
  EXPECT_NE(err.find("expected hid:PROFILE"), std::string::npos) << err;
}

TEST(Tracker, BadSpecsAreOneLine) {
  std::string err;
  EXPECT_FALSE(openTracker("nose=circle", &err));
  EXPECT_EQ(err, "--tracker nose=circle: 'nose' is not head, left or right");
  EXPECT_FALSE(openTracker("fixed:1,2", &err));
  EXPECT_NE(err.find("expected fixed:X,Y,Z"), std::string::npos);
  EXPECT_FALSE(openTracker("log:/nonexistent.csv", &err));
  EXPECT_NE(err.find("/nonexistent.csv"), std::string::npos);
  EXPECT_FALSE(openTracker("hid", &err));
  EXPECT_NE(err.find("expected PROFILE or PROFILE:/dev/hidrawN"), std::string::npos) << err;
  EXPECT_FALSE(openTracker("tablet:1", &err));
  EXPECT_NE(err.find("expected [head=|left=|right=]"), std::string::npos);
}

}  // namespace
}  // namespace glcave::host
