#include "slave/screen_targets.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/cave_config.h"
#include "slave/wall_view.h"

namespace glcave::slave {
namespace {

using Kind = ScreenTargets::Kind;
constexpr uint32_t kColour0 = 0x8CE0, kColour1 = 0x8CE1, kDepthStencil = 0x821A;

ScreenTargets::Request tex(uint32_t name, int w, int h, bool no_data = true, int level = 0) {
  return {Kind::kTexture, name, level, w, h, no_data, {}};
}

// A 128 x 128 master on a 256 x 256 wall: render targets of the window's (or the viewport's)
// size are allocated at twice it; images with pixels, of other sizes, or on a wall of the
// master's size are not.
TEST(ScreenTargets, OnlyRenderTargetsOfTheWindowsSizeAreScaled) {
  ScreenTargets st;
  const ScreenTargets::Sizes s{128, 128, 0, 0, 256, 256};
  EXPECT_EQ(st.allocate(tex(1, 128, 128), s), std::make_pair(256, 256));
  EXPECT_EQ(st.allocate(tex(2, 128, 128, false), s), std::make_pair(128, 128));  // pixels
  EXPECT_EQ(st.allocate(tex(3, 64, 64), s), std::make_pair(64, 64));
  EXPECT_EQ(st.allocate(tex(4, 128, 128), {128, 128, 0, 0, 128, 128}), std::make_pair(128, 128));
  EXPECT_EQ(st.allocate({Kind::kRenderbuffer, 1, 0, 128, 128, true, {}}, s),
            std::make_pair(256, 256));
  EXPECT_TRUE(st.scaleOf(Kind::kTexture, 1));
  EXPECT_TRUE(st.scaleOf(Kind::kRenderbuffer, 1));
  EXPECT_FALSE(st.scaleOf(Kind::kTexture, 2));
  EXPECT_FALSE(st.scaleOf(Kind::kTexture, 3));
  // The program's viewport on its window (a 3D view beside a panel), and a side-by-side eye's
  // half (the drawable maps onto 320 x 240 of a 640 x 240 wall).
  const ScreenTargets::Sizes half{200, 100, 100, 80, 320, 240};
  EXPECT_EQ(st.allocate(tex(5, 100, 80), half), std::make_pair(160, 192));
  EXPECT_EQ(st.allocate(tex(6, 200, 100), half), std::make_pair(320, 240));
  // Re-allocated with pixels or at another size: no longer scaled.
  st.allocate(tex(1, 128, 128, false), s);
  EXPECT_FALSE(st.scaleOf(Kind::kTexture, 1));
  // Mipmap levels of a scaled texture at the master's level size follow it.
  st.allocate(tex(7, 128, 128), s);
  EXPECT_EQ(st.allocate(tex(7, 64, 64, true, 1), s), std::make_pair(128, 128));
  EXPECT_EQ(st.allocate(tex(7, 1, 1, true, 7), s), std::make_pair(2, 2));
  EXPECT_EQ(st.allocate(tex(7, 30, 30, true, 1), s), std::make_pair(30, 30));
  EXPECT_EQ(st.allocate(tex(3, 32, 32, true, 1), s), std::make_pair(32, 32));
}

// A framebuffer object is scaled only when every attachment is a scaled image of one scale.
TEST(ScreenTargets, AFramebufferIsScaledOnlyWhenAllItsImagesAre) {
  ScreenTargets st;
  const ScreenTargets::Sizes s{128, 128, 0, 0, 256, 256};
  st.allocate(tex(1, 128, 128), s);
  st.allocate(tex(2, 128, 128), s);
  st.allocate({Kind::kRenderbuffer, 1, 0, 128, 128, true, {}}, s);
  st.allocate(tex(3, 512, 512), s);  // a shadow map
  st.attach(10, kColour0, Kind::kTexture, 1);
  st.attach(10, kColour1, Kind::kTexture, 2);
  st.attach(10, kDepthStencil, Kind::kRenderbuffer, 1);
  auto sc = st.framebufferScale(10);
  ASSERT_TRUE(sc);
  EXPECT_EQ(*sc, (ScreenTargets::Scale{128, 128, 256, 256}));
  EXPECT_FALSE(st.framebufferScale(0));  // the window
  // The shadow map's framebuffer shares the depth renderbuffer: the program's numbers.
  st.attach(11, kColour0, Kind::kTexture, 3);
  st.attach(11, kDepthStencil, Kind::kRenderbuffer, 1);
  EXPECT_FALSE(st.framebufferScale(11));
  // An attachment deleted (forgotten) or replaced by an unscaled one unscales it.
  st.attach(10, kColour1, Kind::kTexture, 3);
  EXPECT_FALSE(st.framebufferScale(10));
  st.attach(10, kColour1, Kind::kTexture, 0);  // detached
  EXPECT_TRUE(st.framebufferScale(10));
  st.forget(Kind::kTexture, 1);
  EXPECT_FALSE(st.framebufferScale(10));
  st.forgetFramebuffer(10);
  EXPECT_FALSE(st.framebufferScale(10));
  // Images of two scales in one framebuffer: the program's numbers.
  st.allocate(tex(4, 128, 128), s);
  st.allocate(tex(5, 100, 100), {128, 128, 100, 100, 256, 512});
  st.attach(12, kColour0, Kind::kTexture, 4);
  st.attach(12, kColour1, Kind::kTexture, 5);
  EXPECT_FALSE(st.framebufferScale(12));
  // Rectangles map like the window's viewports: edges rounded, neighbours abut.
  const ScreenTargets::Scale k{128, 128, 256, 384};
  EXPECT_EQ(ScreenTargets::map({0, 0, 128, 128}, k), (cave::Rect{0, 0, 256, 384}));
  EXPECT_EQ(ScreenTargets::map({10, 20, 30, 40}, k), (cave::Rect{20, 60, 60, 120}));
}

// A late join's journal: the read-back of every level of a scaled texture is resampled onto
// the wall's image, once per level for a mutable texture (a second whole-level upload means the
// first was the program's data), every time for an immutable one; only while restoring.
TEST(ScreenTargets, TheJournalsReadBacksOfScaledTexturesAreResampled) {
  ScreenTargets st;
  const ScreenTargets::Sizes s{128, 128, 0, 0, 256, 256};
  st.allocate(tex(1, 128, 128), s);
  st.allocate(tex(2, 64, 64), s);
  ScreenTargets::Request immutable = tex(3, 128, 128);
  immutable.format.immutable = true;
  st.allocate(immutable, s);
  EXPECT_FALSE(st.restoreUpload(1, 0, 0, 0, 128, 128));  // the live stream: data
  st.beginRestore();
  EXPECT_TRUE(st.restoring());
  EXPECT_EQ(st.restoreUpload(1, 0, 0, 0, 128, 128), (ScreenTargets::Scale{128, 128, 256, 256}));
  EXPECT_EQ(st.restoreUpload(1, 1, 0, 0, 64, 64), (ScreenTargets::Scale{64, 64, 128, 128}));
  EXPECT_EQ(st.restoreUpload(1, 7, 0, 0, 1, 1), (ScreenTargets::Scale{1, 1, 2, 2}));
  EXPECT_FALSE(st.restoreUpload(1, 0, 0, 0, 128, 128));  // twice: the first was the program's
  EXPECT_FALSE(st.restoreUpload(1, 2, 0, 0, 16, 16));    // not the whole level
  EXPECT_FALSE(st.restoreUpload(1, 3, 1, 0, 16, 16));
  EXPECT_FALSE(st.restoreUpload(2, 0, 0, 0, 64, 64));  // not scaled
  EXPECT_TRUE(st.restoreUpload(3, 0, 0, 0, 128, 128));
  EXPECT_TRUE(st.restoreUpload(3, 0, 0, 0, 128, 128));  // immutable: cannot be put back
  // A new image of that name (deleted and made again, or re-allocated): none of it came yet.
  st.forget(Kind::kTexture, 1);
  st.allocate(tex(1, 128, 128), s);
  EXPECT_TRUE(st.restoreUpload(1, 0, 0, 0, 128, 128));
  st.endRestore();
  EXPECT_FALSE(st.restoring());
  EXPECT_FALSE(st.restoreUpload(3, 0, 0, 0, 128, 128));
}

// A fake GL: the viewports, scissors and blits the wall view forwards, and the sizes of what
// it allocates; the bound texture and renderbuffer are what the test sets.
struct FakeGl {
  static inline std::vector<std::array<int, 4>> viewports, scissors, sizes;
  static inline std::vector<std::array<int, 8>> blits;
  static inline std::vector<std::array<int, 10>> named_blits;  // read, draw, then the blit's
  static inline std::vector<std::array<float, 5>> viewports_indexed;
  static inline std::vector<std::array<int, 5>> scissors_indexed;
  // glEnable / glDisable (index -1) and glEnablei / glDisablei of GL_SCISSOR_TEST: {index, on}.
  static inline std::vector<std::array<int, 2>> scissor_tests;
  // A GLES driver: the indexed calls only by their OES names (OES_viewport_array).
  static inline bool gles = false;
  static inline int bound_texture = 0, bound_renderbuffer = 0, sub_images = 0;
  static inline uint32_t made = 100, deleted = 0;
  static void viewport(int x, int y, int w, int h) { viewports.push_back({x, y, w, h}); }
  static void scissor(int x, int y, int w, int h) { scissors.push_back({x, y, w, h}); }
  static void viewportIndexed(uint32_t i, float x, float y, float w, float h) {
    viewports_indexed.push_back({float(i), x, y, w, h});
  }
  static void scissorIndexed(uint32_t i, int x, int y, int w, int h) {
    scissors_indexed.push_back({int(i), x, y, w, h});
  }
  static void blitNamed(uint32_t r, uint32_t d, int a, int b, int c, int e, int f, int g, int h,
                        int i, uint32_t, uint32_t) {
    named_blits.push_back({int(r), int(d), a, b, c, e, f, g, h, i});
  }
  static void attachTex(uint32_t, uint32_t, uint32_t, int) {}
  static void bind(uint32_t, uint32_t) {}
  static void enable(uint32_t cap) {
    if (cap == 0x0C11) scissor_tests.push_back({-1, 1});
  }
  static void disable(uint32_t cap) {
    if (cap == 0x0C11) scissor_tests.push_back({-1, 0});
  }
  static void enablei(uint32_t cap, uint32_t i) {
    if (cap == 0x0C11) scissor_tests.push_back({int(i), 1});
  }
  static void disablei(uint32_t cap, uint32_t i) {
    if (cap == 0x0C11) scissor_tests.push_back({int(i), 0});
  }
  static void getIntegerv(uint32_t pname, int* v) {
    *v = pname == 0x8069 ? bound_texture : (pname == 0x8CA7 ? bound_renderbuffer : 0);
  }
  static void texImage(uint32_t, int level, int, int w, int h, int, uint32_t, uint32_t,
                       const void*) {
    sizes.push_back({level, w, h, 0});
  }
  static void storage(uint32_t, uint32_t, int w, int h) { sizes.push_back({0, w, h, 1}); }
  static void attach2d(uint32_t, uint32_t, uint32_t, uint32_t, int) {}
  static void attachRb(uint32_t, uint32_t, uint32_t, uint32_t) {}
  static void blit(int a, int b, int c, int d, int e, int f, int g, int h, uint32_t, uint32_t) {
    blits.push_back({a, b, c, d, e, f, g, h});
  }
  static void subImage(uint32_t, int, int, int, int, int, uint32_t, uint32_t, const void*) {
    ++sub_images;
  }
  static void gen(int n, uint32_t* names) {
    for (int i = 0; i < n; ++i) names[i] = made++;
  }
  static void del(int n, const uint32_t*) { deleted += static_cast<uint32_t>(n); }
  static uint32_t status(uint32_t) { return 0x8CD5; }
  static void buffer(uint32_t) {}
  static void* resolve(const char* n) {
    struct {
      const char* name;
      void* fn;
    } const table[] = {
        {"glViewport", reinterpret_cast<void*>(&viewport)},
        {"glScissor", reinterpret_cast<void*>(&scissor)},
        {"glBindFramebuffer", reinterpret_cast<void*>(&bind)},
        {"glEnable", reinterpret_cast<void*>(&enable)},
        {"glDisable", reinterpret_cast<void*>(&disable)},
        {"glGetIntegerv", reinterpret_cast<void*>(&getIntegerv)},
        {"glTexImage2D", reinterpret_cast<void*>(&texImage)},
        {"glRenderbufferStorage", reinterpret_cast<void*>(&storage)},
        {"glFramebufferTexture2D", reinterpret_cast<void*>(&attach2d)},
        {"glFramebufferRenderbuffer", reinterpret_cast<void*>(&attachRb)},
        {"glBlitFramebuffer", reinterpret_cast<void*>(&blit)},
        {"glTexSubImage2D", reinterpret_cast<void*>(&subImage)},
        {"glGenTextures", reinterpret_cast<void*>(&gen)},
        {"glGenFramebuffers", reinterpret_cast<void*>(&gen)},
        {"glDeleteTextures", reinterpret_cast<void*>(&del)},
        {"glDeleteFramebuffers", reinterpret_cast<void*>(&del)},
        {"glBindTexture", reinterpret_cast<void*>(&bind)},
        {"glCheckFramebufferStatus", reinterpret_cast<void*>(&status)},
        {"glReadBuffer", reinterpret_cast<void*>(&buffer)},
        {"glDrawBuffer", reinterpret_cast<void*>(&buffer)},
        {"glViewportIndexedf", reinterpret_cast<void*>(&viewportIndexed)},
        {"glScissorIndexed", reinterpret_cast<void*>(&scissorIndexed)},
        {"glEnablei", reinterpret_cast<void*>(&enablei)},
        {"glDisablei", reinterpret_cast<void*>(&disablei)},
        {"glBlitNamedFramebuffer", reinterpret_cast<void*>(&blitNamed)},
        {"glFramebufferTexture", reinterpret_cast<void*>(&attachTex)},
        {"glNamedFramebufferTexture", reinterpret_cast<void*>(&attachTex)},
        {"glNamedFramebufferRenderbuffer", reinterpret_cast<void*>(&attachRb)},
    };
    std::string name = n;
    if (gles) {
      for (const char* core : {"glViewportIndexedf", "glScissorIndexed", "glEnablei", "glDisablei"})
        if (name == core) return nullptr;
      if (name.size() > 3 && name.compare(name.size() - 3, 3, "OES") == 0)
        name.resize(name.size() - 3);
    }
    for (const auto& e : table)
      if (name == e.name) return e.fn;
    return nullptr;
  }
  FakeGl() {
    viewports.clear(), scissors.clear(), sizes.clear(), blits.clear();
    named_blits.clear(), viewports_indexed.clear(), scissors_indexed.clear();
    scissor_tests.clear();
    gles = false;
    bound_texture = bound_renderbuffer = sub_images = 0;
    deleted = 0;
  }
};

WallViewConfig wall(const std::string& stereo, int w, int h) {
  const std::string text = R"({"nodes": [{"name": "n", "walls": ["w"]}],
    "walls": [{"name": "w", "lower_left": [-1, 0, -1], "lower_right": [1, 0, -1],
               "upper_left": [-1, 1.5, -1], "resolution": [)" +
                           std::to_string(w) + ", " + std::to_string(h) + R"(], "stereo": ")" +
                           stereo + R"("}]})";
  std::string error;
  auto cave = cave::parseCaveConfig(text, "test.json", &error);
  EXPECT_TRUE(cave) << error;
  auto wv = wallViewFromConfig(*cave, "w", "centre", &error);
  EXPECT_TRUE(wv) << error;
  return *wv;
}

using TexImageFn = void (*)(uint32_t, int, int, int, int, int, uint32_t, uint32_t, const void*);
using StorageFn = void (*)(uint32_t, uint32_t, int, int);
using Attach2dFn = void (*)(uint32_t, uint32_t, uint32_t, uint32_t, int);
using AttachRbFn = void (*)(uint32_t, uint32_t, uint32_t, uint32_t);
using BindFn = void (*)(uint32_t, uint32_t);
using RectFn = void (*)(int, int, int, int);
using BlitFn = void (*)(int, int, int, int, int, int, int, int, uint32_t, uint32_t);
using SubImageFn = void (*)(uint32_t, int, int, int, int, int, uint32_t, uint32_t, const void*);
constexpr uint32_t kTex2D = 0x0DE1, kFb = 0x8D40, kDraw = 0x8CA9, kRead = 0x8CA8, kRb = 0x8D41;

// The plugin's pattern, replayed through the wall view: a G-buffer of the master's size
// allocated, attached and drawn at (0, 0, 128, 128), then composited onto the window.
struct Pass {
  WallView view;
  explicit Pass(WallViewConfig cfg) : view(std::move(cfg), FakeGl::resolve) {
    view.masterSize(128, 128);
  }
  template <class F>
  F fn(const char* name) {
    return reinterpret_cast<F>(view.resolve(name));
  }
  void allocate() {
    FakeGl::bound_texture = 5;
    fn<TexImageFn>("glTexImage2D")(kTex2D, 0, 0x8814, 128, 128, 0, 0x1908, 0x1406, nullptr);
    FakeGl::bound_renderbuffer = 6;
    fn<StorageFn>("glRenderbufferStorage")(kRb, 0x88F0, 128, 128);
    fn<BindFn>("glBindFramebuffer")(kFb, 7);
    fn<Attach2dFn>("glFramebufferTexture2D")(kFb, 0x8CE0, kTex2D, 5, 0);
    fn<AttachRbFn>("glFramebufferRenderbuffer")(kFb, 0x821A, kRb, 6);
  }
};

TEST(WallViewScreenTargets, AScreenSizedPassRunsAtTheWallsResolution) {
  FakeGl gl;
  Pass p(wall("mono", 256, 256));
  p.view.beginFrame({});
  p.allocate();
  ASSERT_EQ(FakeGl::sizes.size(), 2u);
  EXPECT_EQ(FakeGl::sizes[0], (std::array<int, 4>{0, 256, 256, 0}));
  EXPECT_EQ(FakeGl::sizes[1], (std::array<int, 4>{0, 256, 256, 1}));
  EXPECT_EQ(p.view.offscreenScaled(), 2u);
  FakeGl::viewports.clear();
  p.fn<RectFn>("glViewport")(0, 0, 128, 128);
  p.fn<RectFn>("glScissor")(10, 0, 64, 32);
  ASSERT_FALSE(FakeGl::viewports.empty());
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{20, 0, 128, 64}));
  // A copy of the window into the scaled image: the wall's pixels, 1:1.
  p.fn<BindFn>("glBindFramebuffer")(kRead, 0);
  p.fn<BlitFn>("glBlitFramebuffer")(0, 0, 128, 128, 0, 0, 128, 128, 0x4000, 0x2600);
  EXPECT_EQ(FakeGl::blits.back(), (std::array<int, 8>{0, 0, 256, 256, 0, 0, 256, 256}));
  // Back on the window the viewport is the window's mapping again (GL keeps one viewport).
  p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
  p.fn<RectFn>("glViewport")(0, 0, 64, 128);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 128, 256}));
  // Binding the scaled framebuffer object re-applies that viewport by its scale.
  p.fn<BindFn>("glBindFramebuffer")(kDraw, 7);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 128, 256}));
  // An image of another size in it: the program's numbers.
  FakeGl::bound_texture = 8;
  p.fn<TexImageFn>("glTexImage2D")(kTex2D, 0, 0x8814, 64, 64, 0, 0x1908, 0x1406, nullptr);
  p.fn<Attach2dFn>("glFramebufferTexture2D")(kDraw, 0x8CE1, kTex2D, 8, 0);
  EXPECT_EQ(FakeGl::sizes.back(), (std::array<int, 4>{0, 64, 64, 0}));
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 64, 128}));
}

// A late join: the journal allocates the G-buffer as the program did (scaled), then uploads the
// master's read-back of its pixels at 128 x 128. The wall uploads them into a texture of that
// size and blits it onto its 256 x 256 image, which stays scaled; the same upload in the live
// stream (or a second one in the journal) makes the texture data at the master's size.
TEST(WallViewScreenTargets, AJournalsReadBackIsResampledOntoTheWallsImage) {
  FakeGl gl;
  Pass p(wall("mono", 256, 256));
  p.view.beginFrame({});
  p.allocate();
  const std::vector<float> pixels(128 * 128 * 4, 0.5f);
  auto upload = p.fn<SubImageFn>("glTexSubImage2D");
  p.view.restoring(true);
  FakeGl::bound_texture = 5;
  upload(kTex2D, 0, 0, 0, 128, 128, 0x1908, 0x1406, pixels.data());
  EXPECT_EQ(FakeGl::sub_images, 0);  // not into the wall's image as it is
  EXPECT_EQ(FakeGl::sizes.back(), (std::array<int, 4>{0, 128, 128, 0}));  // the source texture
  ASSERT_FALSE(FakeGl::blits.empty());
  EXPECT_EQ(FakeGl::blits.back(), (std::array<int, 8>{0, 0, 128, 128, 0, 0, 256, 256}));
  EXPECT_EQ(FakeGl::deleted, 3u);  // its texture and two framebuffers
  EXPECT_EQ(p.view.offscreenRestored(), 1u);
  EXPECT_EQ(p.view.offscreenUnscaled(), 0u);
  // Still scaled: the pass draws at the wall's size.
  p.fn<BindFn>("glBindFramebuffer")(kFb, 7);
  p.fn<RectFn>("glViewport")(0, 0, 128, 128);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  // A second whole-level upload in one journal: the first was the program's data.
  upload(kTex2D, 0, 0, 0, 128, 128, 0x1908, 0x1406, pixels.data());
  EXPECT_EQ(FakeGl::sub_images, 1);
  EXPECT_EQ(FakeGl::sizes.back(), (std::array<int, 4>{0, 128, 128, 0}));
  EXPECT_EQ(p.view.offscreenRestored(), 1u);
  EXPECT_EQ(p.view.offscreenUnscaled(), 1u);
  p.view.restoring(false);
  // In the live stream an upload into a scaled texture makes it data at the master's size.
  FakeGl::bound_texture = 9;
  p.fn<TexImageFn>("glTexImage2D")(kTex2D, 0, 0x8058, 128, 128, 0, 0x1908, 0x1401, nullptr);
  EXPECT_EQ(FakeGl::sizes.back(), (std::array<int, 4>{0, 256, 256, 0}));
  const size_t blits = FakeGl::blits.size();
  upload(kTex2D, 0, 0, 0, 128, 128, 0x1908, 0x1401, pixels.data());
  EXPECT_EQ(FakeGl::blits.size(), blits);
  EXPECT_EQ(FakeGl::sizes.back(), (std::array<int, 4>{0, 128, 128, 0}));
  EXPECT_EQ(FakeGl::sub_images, 2);
  EXPECT_EQ(p.view.offscreenRestored(), 1u);
}

using ViewportIndexedFn = void (*)(uint32_t, float, float, float, float);
using ViewportIndexedvFn = void (*)(uint32_t, const float*);
using ViewportArrayFn = void (*)(uint32_t, int, const float*);
using ScissorIndexedFn = void (*)(uint32_t, int, int, int, int);
using ScissorIndexedvFn = void (*)(uint32_t, const int*);
using ScissorArrayFn = void (*)(uint32_t, int, const int*);
using BlitNamedFn = void (*)(uint32_t, uint32_t, int, int, int, int, int, int, int, int, uint32_t,
                             uint32_t);
using AttachTexFn = void (*)(uint32_t, uint32_t, uint32_t, int);
using NamedAttachTexFn = void (*)(uint32_t, uint32_t, uint32_t, int);
using NamedAttachRbFn = void (*)(uint32_t, uint32_t, uint32_t, uint32_t);

// A side-by-side wall's right eye (256 x 256 of 512 x 256) from a 128 x 128 master: the
// window maps by 2 into x 256..512, a screen-sized framebuffer object by 2 from (0, 0), so the
// two mappings are told apart.
void rightEye(Pass& p) {
  p.view.beginPass({}, cave::Eye::kLeft, 0);
  p.view.beginPass({}, cave::Eye::kRight, 1);
}

TEST(WallViewScreenTargets, IndexedViewportsAndScissorsMapLikeGlViewportAndGlScissor) {
  FakeGl gl;
  Pass p(wall("side-by-side", 512, 256));
  rightEye(p);
  p.allocate();  // framebuffer object 7 of screen-sized images, bound
  auto vi = p.fn<ViewportIndexedFn>("glViewportIndexedf");
  auto viv = p.fn<ViewportIndexedvFn>("glViewportIndexedfv");
  auto va = p.fn<ViewportArrayFn>("glViewportArrayv");
  auto si = p.fn<ScissorIndexedFn>("glScissorIndexed");
  auto siv = p.fn<ScissorIndexedvFn>("glScissorIndexedv");
  auto sa = p.fn<ScissorArrayFn>("glScissorArrayv");
  ASSERT_NE(reinterpret_cast<void*>(vi), reinterpret_cast<void*>(&FakeGl::viewportIndexed));
  ASSERT_NE(reinterpret_cast<void*>(si), reinterpret_cast<void*>(&FakeGl::scissorIndexed));
  using V = std::array<float, 5>;
  using S = std::array<int, 5>;
  // On the scaled framebuffer object: by its scale.
  vi(1, 0, 0, 64, 64);
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{1, 0, 0, 128, 128}));
  const float v2[4] = {10.5f, 10, 20, 20};
  viv(2, v2);
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{2, 21, 20, 40, 40}));
  const float v34[8] = {0, 0, 128, 64, 64, 64, 64, 64};
  va(3, 2, v34);
  ASSERT_GE(FakeGl::viewports_indexed.size(), 4u);
  EXPECT_EQ(FakeGl::viewports_indexed[FakeGl::viewports_indexed.size() - 2],
            (V{3, 0, 0, 256, 128}));
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{4, 128, 128, 128, 128}));
  si(1, 10, 0, 64, 32);
  EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{1, 20, 0, 128, 64}));
  const int s2[4] = {0, 0, 32, 32};
  siv(2, s2);
  EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{2, 0, 0, 64, 64}));
  const int s34[8] = {0, 0, 8, 8, 64, 0, 64, 128};
  sa(3, 2, s34);
  EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{4, 128, 0, 128, 256}));
  // Past GL_MAX_VIEWPORTS (16 when GL does not say): GL's error, passed on as it is, not kept.
  vi(20, 0, 0, 64, 64);
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{20, 0, 0, 64, 64}));
  // On the window (the right eye's half): every index again, by the window's mapping; the
  // scissors within the eye's half (the scissor test is off: the whole half).
  FakeGl::viewports_indexed.clear(), FakeGl::scissors_indexed.clear();
  p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
  ASSERT_EQ(FakeGl::viewports_indexed.size(), 4u);
  EXPECT_EQ(FakeGl::viewports_indexed[0], (V{1, 256, 0, 128, 128}));
  EXPECT_EQ(FakeGl::viewports_indexed[1], (V{2, 277, 20, 40, 40}));
  ASSERT_EQ(FakeGl::scissors_indexed.size(), 4u);
  EXPECT_EQ(FakeGl::scissors_indexed[0], (S{1, 256, 0, 256, 256}));
  p.fn<void (*)(uint32_t)>("glEnable")(0x0C11);  // the program's scissor test: within the half
  FakeGl::scissors_indexed.clear();
  si(1, 10, 0, 64, 32);
  ASSERT_EQ(FakeGl::scissors_indexed.size(), 4u);
  EXPECT_EQ(FakeGl::scissors_indexed[0], (S{1, 276, 0, 128, 64}));
  // On a framebuffer object of another image: the program's numbers.
  FakeGl::bound_texture = 8;
  p.fn<TexImageFn>("glTexImage2D")(kTex2D, 0, 0x8058, 64, 64, 0, 0x1908, 0x1401, nullptr);
  p.fn<BindFn>("glBindFramebuffer")(kFb, 9);
  p.fn<Attach2dFn>("glFramebufferTexture2D")(kFb, 0x8CE0, kTex2D, 8, 0);
  FakeGl::viewports_indexed.clear();
  vi(1, 0, 0, 64, 64);
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{1, 0, 0, 64, 64}));
  // glViewport and glScissor set every index: no index is put back after them.
  p.fn<RectFn>("glViewport")(0, 0, 32, 32);
  p.fn<RectFn>("glScissor")(0, 0, 32, 32);
  FakeGl::viewports_indexed.clear(), FakeGl::scissors_indexed.clear();
  p.fn<BindFn>("glBindFramebuffer")(kFb, 7);
  EXPECT_TRUE(FakeGl::viewports_indexed.empty());
  EXPECT_TRUE(FakeGl::scissors_indexed.empty());
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 64, 64}));
}

// Index 0 set by glViewportIndexedf / glScissorIndexed is that index only: the other indices
// keep the program's last glViewport / glScissor.
TEST(WallViewScreenTargets, IndexZeroAloneLeavesTheOtherIndicesAlone) {
  FakeGl gl;
  Pass p(wall("mono", 256, 256));
  p.view.beginFrame({});
  using V = std::array<float, 5>;
  using S = std::array<int, 5>;
  p.fn<RectFn>("glViewport")(0, 0, 128, 128);
  p.fn<RectFn>("glScissor")(8, 8, 16, 16);
  p.fn<ViewportIndexedFn>("glViewportIndexedf")(0, 0, 0, 64, 64);
  p.fn<ScissorIndexedFn>("glScissorIndexed")(0, 0, 0, 32, 32);
  EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{0, 0, 0, 128, 128}));
  EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{0, 0, 0, 64, 64}));
  // Re-applied (a framebuffer object of other images and back): every index from glViewport /
  // glScissor, then index 0 alone.
  p.allocate();
  FakeGl::viewports.clear(), FakeGl::scissors.clear();
  FakeGl::viewports_indexed.clear(), FakeGl::scissors_indexed.clear();
  p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
  ASSERT_FALSE(FakeGl::viewports.empty());
  ASSERT_FALSE(FakeGl::scissors.empty());
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{16, 16, 32, 32}));
  EXPECT_EQ(FakeGl::viewports_indexed, (std::vector<V>{{0, 0, 0, 128, 128}}));
  EXPECT_EQ(FakeGl::scissors_indexed, (std::vector<S>{{0, 0, 0, 64, 64}}));
}

// GL_SCISSOR_TEST per index (glEnablei / glDisablei, and their OES / EXT / NV spellings): on
// the window of a side-by-side wall every index stays scissored to the eye's half, and an
// index whose test the program enabled alone gets its rectangle within the half; on a
// framebuffer object (and on the next eye's pass) each index's test is the program's again.
TEST(WallViewScreenTargets, PerIndexScissorTestsAreTheProgramsWithinTheEyesHalf) {
  FakeGl gl;
  Pass p(wall("side-by-side", 512, 256));
  p.view.beginPass({}, cave::Eye::kLeft, 0);
  auto enablei = p.fn<void (*)(uint32_t, uint32_t)>("glEnablei");
  auto disablei = p.fn<void (*)(uint32_t, uint32_t)>("glDisablei");
  ASSERT_NE(reinterpret_cast<void*>(enablei), reinterpret_cast<void*>(&FakeGl::enablei));
  ASSERT_NE(reinterpret_cast<void*>(disablei), reinterpret_cast<void*>(&FakeGl::disablei));
  for (const char* alias : {"glEnableiOES", "glEnableiEXT", "glEnableiNV", "glEnableIndexedEXT"})
    EXPECT_EQ(p.view.resolve(alias), reinterpret_cast<void*>(enablei)) << alias;
  for (const char* alias :
       {"glDisableiOES", "glDisableiEXT", "glDisableiNV", "glDisableIndexedEXT"})
    EXPECT_EQ(p.view.resolve(alias), reinterpret_cast<void*>(disablei)) << alias;
  using S = std::array<int, 5>;
  constexpr uint32_t kScissorTest = 0x0C11;
  p.fn<RectFn>("glScissor")(10, 0, 64, 32);  // every index; the test is off
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{0, 0, 256, 256}));
  FakeGl::scissor_tests.clear(), FakeGl::scissors_indexed.clear();
  enablei(kScissorTest, 1);
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{0, 0, 256, 256}));  // index 0: the half
  ASSERT_FALSE(FakeGl::scissors_indexed.empty());
  EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{1, 20, 0, 128, 64}));
  disablei(kScissorTest, 0);  // the half stays scissored
  for (const auto& t : FakeGl::scissor_tests) EXPECT_EQ(t[1], 1) << "index " << t[0];
  // On the screen-sized framebuffer object: the program's tests, index by index.
  p.allocate();  // binds it
  ASSERT_GE(FakeGl::scissor_tests.size(), 2u);
  EXPECT_EQ(FakeGl::scissor_tests[FakeGl::scissor_tests.size() - 2], (std::array<int, 2>{-1, 0}));
  EXPECT_EQ(FakeGl::scissor_tests.back(), (std::array<int, 2>{1, 1}));
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{20, 0, 128, 64}));
  FakeGl::scissor_tests.clear();
  disablei(kScissorTest, 1);
  enablei(kScissorTest, 2);
  EXPECT_EQ(FakeGl::scissor_tests, (std::vector<std::array<int, 2>>{{1, 0}, {2, 1}}));
  // The next frame's right eye starts from the frame's start (the window, index 2's test alone
  // on), whatever the left eye's pass changed.
  p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
  p.view.beginPass({}, cave::Eye::kLeft, 0);
  p.fn<void (*)(uint32_t)>("glEnable")(kScissorTest);
  FakeGl::scissor_tests.clear(), FakeGl::scissors_indexed.clear();
  p.view.beginPass({}, cave::Eye::kRight, 1);
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{256, 0, 256, 256}));
  EXPECT_EQ(FakeGl::scissors_indexed,
            (std::vector<S>{{0, 256, 0, 256, 256}, {1, 256, 0, 256, 256}, {2, 276, 0, 128, 64}}));
  EXPECT_EQ(FakeGl::scissor_tests, (std::vector<std::array<int, 2>>{{-1, 1}}));
  // glEnable sets every index: glScissor's rectangle within the half.
  FakeGl::scissors_indexed.clear();
  p.fn<void (*)(uint32_t)>("glEnable")(kScissorTest);
  EXPECT_EQ(FakeGl::scissors.back(), (std::array<int, 4>{276, 0, 128, 64}));
  EXPECT_TRUE(FakeGl::scissors_indexed.empty());
  // An index past GL_MAX_VIEWPORTS: GL's error, passed on, not kept.
  FakeGl::scissor_tests.clear();
  enablei(kScissorTest, 40);
  EXPECT_EQ(FakeGl::scissor_tests, (std::vector<std::array<int, 2>>{{40, 1}}));
}

// A GLES driver has the indexed calls only as OES_viewport_array's (glViewportIndexedfOES ...):
// the wall view forwards to those, and maps the OES (and NV) spellings as the desktop ones.
TEST(WallViewScreenTargets, TheGlesSpellingsMapAsTheDesktopOnes) {
  FakeGl gl;
  FakeGl::gles = true;
  Pass p(wall("side-by-side", 512, 256));
  rightEye(p);
  using V = std::array<float, 5>;
  using S = std::array<int, 5>;
  for (const char* sfx : {"", "OES", "NV"}) {
    SCOPED_TRACE(sfx);
    auto name = [&](const char* base) { return std::string(base) + sfx; };
    auto vi = p.fn<ViewportIndexedFn>(name("glViewportIndexedf").c_str());
    auto viv = p.fn<ViewportIndexedvFn>(name("glViewportIndexedfv").c_str());
    auto va = p.fn<ViewportArrayFn>(name("glViewportArrayv").c_str());
    auto si = p.fn<ScissorIndexedFn>(name("glScissorIndexed").c_str());
    auto siv = p.fn<ScissorIndexedvFn>(name("glScissorIndexedv").c_str());
    auto sa = p.fn<ScissorArrayFn>(name("glScissorArrayv").c_str());
    auto ei = p.fn<void (*)(uint32_t, uint32_t)>(name("glEnablei").c_str());
    ASSERT_TRUE(vi && viv && va && si && siv && sa && ei);
    ASSERT_NE(reinterpret_cast<void*>(vi), reinterpret_cast<void*>(&FakeGl::viewportIndexed));
    // The window: the right eye's half, by 2.
    p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
    FakeGl::viewports_indexed.clear(), FakeGl::scissors_indexed.clear();
    vi(1, 0, 0, 64, 64);
    const float v2[4] = {8, 8, 16, 16};
    viv(2, v2);
    const float v3[4] = {64, 0, 64, 128};
    va(3, 1, v3);
    EXPECT_EQ(FakeGl::viewports_indexed,
              (std::vector<V>{{1, 256, 0, 128, 128}, {2, 272, 16, 32, 32}, {3, 384, 0, 128, 256}}));
    ei(0x0C11, 1);
    FakeGl::scissors_indexed.clear();
    si(1, 0, 0, 32, 32);
    EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{1, 256, 0, 64, 64}));
    const int s2[4] = {0, 0, 16, 16};
    siv(2, s2);  // its test is off: the whole half
    EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{2, 256, 0, 256, 256}));
    sa(1, 1, s2);
    EXPECT_EQ(FakeGl::scissors_indexed.back(), (S{2, 256, 0, 256, 256}));
    EXPECT_EQ(FakeGl::scissors_indexed[FakeGl::scissors_indexed.size() - 2],
              (S{1, 256, 0, 32, 32}));
    // A screen-sized framebuffer object: by its scale from (0, 0).
    p.allocate();
    FakeGl::viewports_indexed.clear();
    vi(1, 0, 0, 64, 64);
    EXPECT_EQ(FakeGl::viewports_indexed.back(), (V{1, 0, 0, 128, 128}));
    FakeGl::scissors_indexed.clear();
    si(1, 0, 0, 32, 32);
    EXPECT_EQ(FakeGl::scissors_indexed, (std::vector<S>{{1, 0, 0, 64, 64}, {2, 0, 0, 32, 32}}));
    p.fn<void (*)(uint32_t)>("glDisable")(0x0C11);
    p.fn<RectFn>("glViewport")(0, 0, 128, 128);
    p.fn<RectFn>("glScissor")(0, 0, 128, 128);
  }
}

// glBlitNamedFramebuffer names its framebuffers: each rectangle maps by its own one's mapping
// whatever is bound; DSA attachments (glNamedFramebufferTexture / Renderbuffer) and
// glFramebufferTexture make a framebuffer object screen-sized as the bound 2D calls do.
TEST(WallViewScreenTargets, NamedBlitsAndDsaAttachmentsMapByTheirFramebuffers) {
  FakeGl gl;
  Pass p(wall("side-by-side", 512, 256));
  rightEye(p);
  p.allocate();  // texture 5, renderbuffer 6 (screen-sized), framebuffer object 7
  p.fn<BindFn>("glBindFramebuffer")(kFb, 0);
  auto blit = p.fn<BlitNamedFn>("glBlitNamedFramebuffer");
  ASSERT_NE(reinterpret_cast<void*>(blit), reinterpret_cast<void*>(&FakeGl::blitNamed));
  // The window's right half into the scaled image, then back mirrored.
  blit(0, 7, 0, 0, 128, 128, 0, 0, 128, 128, 0x4000, 0x2600);
  ASSERT_FALSE(FakeGl::named_blits.empty());
  EXPECT_EQ(FakeGl::named_blits.back(),
            (std::array<int, 10>{0, 7, 256, 0, 512, 256, 0, 0, 256, 256}));
  blit(7, 0, 0, 0, 64, 64, 128, 0, 0, 128, 0x4000, 0x2600);
  EXPECT_EQ(FakeGl::named_blits.back(),
            (std::array<int, 10>{7, 0, 0, 0, 128, 128, 512, 0, 256, 256}));
  // A framebuffer object of other images keeps the program's numbers.
  blit(7, 30, 0, 0, 128, 128, 0, 0, 128, 128, 0x4000, 0x2600);
  EXPECT_EQ(FakeGl::named_blits.back(),
            (std::array<int, 10>{7, 30, 0, 0, 256, 256, 0, 0, 128, 128}));
  // DSA attachments onto framebuffer object 11 while the window is bound: 11 is scaled.
  p.fn<NamedAttachTexFn>("glNamedFramebufferTexture")(11, 0x8CE0, 5, 0);
  p.fn<NamedAttachRbFn>("glNamedFramebufferRenderbuffer")(11, 0x821A, kRb, 6);
  blit(11, 11, 0, 0, 64, 64, 64, 64, 128, 128, 0x4000, 0x2600);
  EXPECT_EQ(FakeGl::named_blits.back(),
            (std::array<int, 10>{11, 11, 0, 0, 128, 128, 128, 128, 256, 256}));
  p.fn<BindFn>("glBindFramebuffer")(kFb, 11);
  p.fn<RectFn>("glViewport")(0, 0, 128, 128);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  // Detaching the colour image by name while it is bound: a framebuffer object of the
  // renderbuffer alone stays scaled; attaching an image of another size makes it the
  // program's numbers, and the bound viewport follows at once.
  p.fn<NamedAttachTexFn>("glNamedFramebufferTexture")(11, 0x8CE0, 0, 0);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  FakeGl::bound_texture = 8;
  p.fn<TexImageFn>("glTexImage2D")(kTex2D, 0, 0x8058, 64, 64, 0, 0x1908, 0x1401, nullptr);
  p.fn<NamedAttachTexFn>("glNamedFramebufferTexture")(11, 0x8CE1, 8, 0);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 128, 128}));
  // glFramebufferTexture (no 2D) on the bound draw framebuffer: scaled like the 2D call.
  p.fn<BindFn>("glBindFramebuffer")(kDraw, 12);
  p.fn<AttachTexFn>("glFramebufferTexture")(kDraw, 0x8CE0, 5, 0);
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
  p.fn<AttachTexFn>("glFramebufferTexture")(kDraw, 0x8CE0, 0, 0);  // detached: no image left
  EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 128, 128}));
}

TEST(WallViewScreenTargets, SideBySideEyesGetTheirHalfsSizeAndTheSwitchTurnsItOff) {
  {
    FakeGl gl;
    Pass p(wall("side-by-side", 512, 256));
    p.view.beginPass({}, cave::Eye::kLeft, 0);
    p.allocate();
    EXPECT_EQ(FakeGl::sizes[0], (std::array<int, 4>{0, 256, 256, 0}));
    p.view.beginPass({}, cave::Eye::kRight, 1);
    p.allocate();  // uploads run in every pass
    EXPECT_EQ(FakeGl::sizes[2], (std::array<int, 4>{0, 256, 256, 0}));
    p.fn<RectFn>("glViewport")(0, 0, 128, 128);
    EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 256, 256}));
    // The right eye's copy of the window comes from its half.
    p.fn<BindFn>("glBindFramebuffer")(kRead, 0);
    p.fn<BlitFn>("glBlitFramebuffer")(0, 0, 128, 128, 0, 0, 128, 128, 0x4000, 0x2600);
    EXPECT_EQ(FakeGl::blits.back(), (std::array<int, 8>{256, 0, 512, 256, 0, 0, 256, 256}));
  }
  {
    FakeGl gl;
    WallViewConfig cfg = wall("mono", 256, 256);
    cfg.scale_offscreen = false;
    Pass p(cfg);
    p.view.beginFrame({});
    EXPECT_EQ(p.view.resolve("glTexImage2D"), reinterpret_cast<void*>(&FakeGl::texImage));
    p.allocate();
    EXPECT_EQ(FakeGl::sizes[0], (std::array<int, 4>{0, 128, 128, 0}));
    p.fn<RectFn>("glViewport")(0, 0, 128, 128);
    EXPECT_EQ(FakeGl::viewports.back(), (std::array<int, 4>{0, 0, 128, 128}));
    EXPECT_EQ(p.view.offscreenScaled(), 0u);
  }
}

// The switch: GLCAVE_SCALE_OFFSCREEN=0 in the slave's environment (glcave-slave
// --no-scale-offscreen sets the same field).
TEST(WallViewScreenTargets, TheEnvironmentTurnsItOff) {
  ::setenv("GLCAVE_SCALE_OFFSCREEN", "0", 1);
  EXPECT_FALSE(wall("mono", 256, 256).scale_offscreen);
  ::setenv("GLCAVE_SCALE_OFFSCREEN", "1", 1);
  EXPECT_TRUE(wall("mono", 256, 256).scale_offscreen);
  ::unsetenv("GLCAVE_SCALE_OFFSCREEN");
  EXPECT_TRUE(wall("mono", 256, 256).scale_offscreen);
}

}  // namespace
}  // namespace glcave::slave
