#include "slave/wall_view.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "common/cave_config.h"

namespace glcave::slave {
namespace {

// A fake GL that logs the framebuffer bindings and blits the wall view forwards.
struct FakeBlitGl {
  static inline std::vector<std::array<int, 8>> blits;
  static void bindFramebuffer(uint32_t, uint32_t) {}
  static void blit(int a, int b, int c, int d, int e, int f, int g, int h, uint32_t, uint32_t) {
    blits.push_back({a, b, c, d, e, f, g, h});
  }
  static void* resolve(const char* name) {
    if (!std::strcmp(name, "glBindFramebuffer")) return reinterpret_cast<void*>(&bindFramebuffer);
    if (!std::strcmp(name, "glBlitFramebuffer")) return reinterpret_cast<void*>(&blit);
    return nullptr;
  }
  FakeBlitGl() { blits.clear(); }
};

using BindFn = void (*)(uint32_t, uint32_t);
using BlitFn = void (*)(int, int, int, int, int, int, int, int, uint32_t, uint32_t);
constexpr uint32_t kFramebuffer = 0x8D40, kDraw = 0x8CA9, kRead = 0x8CA8, kColour = 0x4000;

// One 640 x 240 wall in front of the eye, in `stereo`.
WallViewConfig wallConfig(const std::string& stereo) {
  const std::string text = R"({"nodes": [{"name": "n", "walls": ["w"]}],
    "walls": [{"name": "w", "lower_left": [-1, 0, -1], "lower_right": [1, 0, -1],
               "upper_left": [-1, 1.5, -1], "resolution": [640, 240], "stereo": ")" +
                           stereo + R"("}]})";
  std::string error;
  auto cave = cave::parseCaveConfig(text, "test.json", &error);
  EXPECT_TRUE(cave) << error;
  auto wv = wallViewFromConfig(*cave, "w", "centre", &error);
  EXPECT_TRUE(wv) << error;
  return *wv;
}

// The operator's stereo switch: a wall one slave draws takes the mode; a slave of one eye
// draws the centre for mono and keeps its eye otherwise; a quad-buffer window keeps its mode;
// no override puts the configured mode back.
TEST(WallView, StereoSwitchChangesThePassesOnlyWhereOneSlaveCanDrawThem) {
  using cave::Eye;
  using cave::Stereo;
  WallView mono(wallConfig("mono"), FakeBlitGl::resolve);
  EXPECT_TRUE(mono.switchable());
  EXPECT_EQ(mono.passEyes(), std::vector<Eye>{Eye::kCentre});
  EXPECT_TRUE(mono.setStereo(Stereo::kSideBySide));
  EXPECT_EQ(mono.passEyes(), (std::vector<Eye>{Eye::kLeft, Eye::kRight}));
  EXPECT_EQ(mono.config().wall.stereo, Stereo::kSideBySide);
  EXPECT_FALSE(mono.setStereo(Stereo::kSideBySide));  // no change
  EXPECT_TRUE(mono.setStereo(Stereo::kAnaglyph));
  EXPECT_EQ(mono.passEyes().size(), 2u);
  EXPECT_TRUE(mono.setStereo(std::nullopt));
  EXPECT_EQ(mono.passEyes(), std::vector<Eye>{Eye::kCentre});
  EXPECT_EQ(mono.config().wall.stereo, Stereo::kMono);

  WallView sbs(wallConfig("side-by-side"), FakeBlitGl::resolve);
  EXPECT_TRUE(sbs.setStereo(Stereo::kMono));
  EXPECT_EQ(sbs.passEyes(), std::vector<Eye>{Eye::kCentre});

  WallViewConfig left = wallConfig("separate");
  left.eye = Eye::kLeft;
  WallView one_eye(left, FakeBlitGl::resolve);
  EXPECT_FALSE(one_eye.switchable());
  EXPECT_FALSE(one_eye.setStereo(Stereo::kTopBottom));
  EXPECT_EQ(one_eye.passEyes(), std::vector<Eye>{Eye::kLeft});
  EXPECT_TRUE(one_eye.setStereo(Stereo::kMono));
  EXPECT_EQ(one_eye.passEyes(), std::vector<Eye>{Eye::kCentre});
  EXPECT_TRUE(one_eye.setStereo(std::nullopt));
  EXPECT_EQ(one_eye.passEyes(), std::vector<Eye>{Eye::kLeft});

  WallView quad(wallConfig("quad-buffer"), FakeBlitGl::resolve);
  EXPECT_FALSE(quad.switchable());
  EXPECT_FALSE(quad.setStereo(Stereo::kSideBySide));
  EXPECT_EQ(quad.config().wall.stereo, Stereo::kQuadBuffer);
}

// A program that copies the window's pixels into a texture (to read them in a later pass, as
// the VLF plugin's shadow receivers do) must get the pixels the wall drew for that rectangle:
// the source of a blit from the window maps like a viewport, into the eye's half; into a
// framebuffer object the destination keeps the program's numbers.
TEST(WallView, BlitFromTheWindowReadsTheEyesPartOfTheWall) {
  FakeBlitGl gl;
  WallView view(wallConfig("side-by-side"), FakeBlitGl::resolve);
  view.masterSize(320, 240);
  auto bind = reinterpret_cast<BindFn>(view.resolve("glBindFramebuffer"));
  auto blit = reinterpret_cast<BlitFn>(view.resolve("glBlitFramebuffer"));
  tracking::Pose head;
  head.position = {0, 0.75, 0};
  for (int pass = 0; pass < 2; ++pass) {
    view.beginPass(head, pass == 0 ? cave::Eye::kLeft : cave::Eye::kRight, pass);
    bind(kRead, 0);
    bind(kDraw, 7);
    blit(0, 0, 320, 240, 0, 0, 320, 240, kColour, 0x2600);
    // Half the window, mirrored in y: still half the eye's part, still mirrored.
    blit(160, 240, 320, 0, 0, 0, 160, 240, kColour, 0x2600);
  }
  ASSERT_EQ(FakeBlitGl::blits.size(), 4u);
  EXPECT_EQ(FakeBlitGl::blits[0], (std::array<int, 8>{0, 0, 320, 240, 0, 0, 320, 240}));
  EXPECT_EQ(FakeBlitGl::blits[1], (std::array<int, 8>{160, 240, 320, 0, 0, 0, 160, 240}));
  EXPECT_EQ(FakeBlitGl::blits[2], (std::array<int, 8>{320, 0, 640, 240, 0, 0, 320, 240}));
  EXPECT_EQ(FakeBlitGl::blits[3], (std::array<int, 8>{480, 240, 640, 0, 0, 0, 160, 240}));
}

TEST(WallView, BlitScalesWithTheWallAndLeavesFramebufferObjectsAlone) {
  FakeBlitGl gl;
  WallView view(wallConfig("mono"), FakeBlitGl::resolve);
  view.masterSize(320, 120);  // the wall is twice the master's size
  auto bind = reinterpret_cast<BindFn>(view.resolve("glBindFramebuffer"));
  auto blit = reinterpret_cast<BlitFn>(view.resolve("glBlitFramebuffer"));
  tracking::Pose head;
  head.position = {0, 0.75, 0};
  view.beginFrame(head);
  bind(kRead, 0);
  bind(kDraw, 5);
  blit(10, 20, 110, 70, 0, 0, 100, 50, kColour, 0x2600);  // window -> FBO: source mapped
  bind(kFramebuffer, 0);
  blit(0, 0, 320, 120, 0, 0, 320, 120, kColour, 0x2600);  // window -> window: both mapped
  bind(kRead, 5);
  blit(0, 0, 100, 50, 0, 0, 320, 120, kColour, 0x2600);  // FBO -> window: destination mapped
  bind(kDraw, 6);
  blit(0, 0, 100, 50, 0, 0, 100, 50, kColour, 0x2600);  // FBO -> FBO: as the program said
  ASSERT_EQ(FakeBlitGl::blits.size(), 4u);
  EXPECT_EQ(FakeBlitGl::blits[0], (std::array<int, 8>{20, 40, 220, 140, 0, 0, 100, 50}));
  EXPECT_EQ(FakeBlitGl::blits[1], (std::array<int, 8>{0, 0, 640, 240, 0, 0, 640, 240}));
  EXPECT_EQ(FakeBlitGl::blits[2], (std::array<int, 8>{0, 0, 100, 50, 0, 0, 640, 240}));
  EXPECT_EQ(FakeBlitGl::blits[3], (std::array<int, 8>{0, 0, 100, 50, 0, 0, 100, 50}));
}

}  // namespace
}  // namespace glcave::slave
