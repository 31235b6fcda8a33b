#include "slave/eye_passes.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace glcave::slave {
namespace {

// A fake GL with the few name calls the tests use: names come from a counter, and every
// real call is logged.
struct FakeGl {
  static inline unsigned next = 100;
  static inline std::vector<std::string> calls;
  static void genTextures(int n, unsigned* out) {
    calls.push_back("glGenTextures " + std::to_string(n));
    for (int i = 0; i < n; ++i) out[i] = next++;
  }
  static void deleteTextures(int n, const unsigned* names) {
    std::string c = "glDeleteTextures";
    for (int i = 0; i < n; ++i) c += " " + std::to_string(names[i]);
    calls.push_back(c);
  }
  static unsigned createShader(unsigned type) {
    calls.push_back("glCreateShader " + std::to_string(type));
    return next++;
  }
  static void deleteShader(unsigned s) { calls.push_back("glDeleteShader " + std::to_string(s)); }
  static unsigned genLists(int range) {
    calls.push_back("glGenLists " + std::to_string(range));
    unsigned first = next;
    next += static_cast<unsigned>(range);
    return first;
  }
  static void deleteLists(unsigned list, int range) {
    calls.push_back("glDeleteLists " + std::to_string(list) + " " + std::to_string(range));
  }
  static void genQueries(int n, unsigned* out) {
    calls.push_back("glGenQueries " + std::to_string(n));
    for (int i = 0; i < n; ++i) out[i] = next++;
  }
  static void deleteQueries(int n, const unsigned* names) {
    std::string c = "glDeleteQueries";
    for (int i = 0; i < n; ++i) c += " " + std::to_string(names[i]);
    calls.push_back(c);
  }
  static void beginQuery(unsigned target, unsigned id) {
    calls.push_back("glBeginQuery " + std::to_string(target) + " " + std::to_string(id));
  }
  static void conditionalRender(unsigned id, unsigned mode) {
    calls.push_back("glBeginConditionalRender " + std::to_string(id) + " " + std::to_string(mode));
  }
  static void newList(unsigned list, unsigned mode) {
    calls.push_back("glNewList " + std::to_string(list) + " " + std::to_string(mode));
  }
  static void endList() { calls.push_back("glEndList"); }
  static void* resolve(const char* name) {
    if (!std::strcmp(name, "glGenQueries")) return reinterpret_cast<void*>(&genQueries);
    if (!std::strcmp(name, "glDeleteQueries")) return reinterpret_cast<void*>(&deleteQueries);
    if (!std::strcmp(name, "glBeginQuery")) return reinterpret_cast<void*>(&beginQuery);
    if (!std::strcmp(name, "glBeginConditionalRender"))
      return reinterpret_cast<void*>(&conditionalRender);
    if (!std::strcmp(name, "glNewList")) return reinterpret_cast<void*>(&newList);
    if (!std::strcmp(name, "glEndList")) return reinterpret_cast<void*>(&endList);
    if (!std::strcmp(name, "glGenTextures")) return reinterpret_cast<void*>(&genTextures);
    if (!std::strcmp(name, "glDeleteTextures")) return reinterpret_cast<void*>(&deleteTextures);
    if (!std::strcmp(name, "glCreateShader")) return reinterpret_cast<void*>(&createShader);
    if (!std::strcmp(name, "glDeleteShader")) return reinterpret_cast<void*>(&deleteShader);
    if (!std::strcmp(name, "glGenLists")) return reinterpret_cast<void*>(&genLists);
    if (!std::strcmp(name, "glDeleteLists")) return reinterpret_cast<void*>(&deleteLists);
    return nullptr;
  }
  FakeGl() {
    next = 100;
    calls.clear();
  }
};

using GenFn = void (*)(int, unsigned*);
using DelFn = void (*)(int, const unsigned*);
using NewFn = unsigned (*)(unsigned);
using DelOneFn = void (*)(unsigned);
using ListsFn = unsigned (*)(int);
using DelListsFn = void (*)(unsigned, int);

TEST(EyePassNames, OnlyNameCommandsAreWrappedAndAbsentOnesStayAbsent) {
  FakeGl gl;
  EyePassNames p(&FakeGl::resolve);
  EXPECT_NE(p.resolve("glGenTextures"), nullptr);
  EXPECT_NE(p.resolve("glGenTextures"), reinterpret_cast<void*>(&FakeGl::genTextures));
  EXPECT_EQ(p.resolve("glBindTexture"), nullptr);  // not a name command: the caller resolves it
  EXPECT_EQ(p.resolve("glGenBuffers"), nullptr);   // the fake GL lacks it: no wrapper either
}

TEST(EyePassNames, OnePassFramesGoStraightThrough) {
  FakeGl gl;
  EyePassNames p(&FakeGl::resolve);
  auto gen = reinterpret_cast<GenFn>(p.resolve("glGenTextures"));
  auto del = reinterpret_cast<DelFn>(p.resolve("glDeleteTextures"));
  p.beginFrame(1);
  p.beginPass(0);
  unsigned t[2];
  gen(2, t);
  del(2, t);
  p.endFrame();
  EXPECT_EQ(t[0], 100u);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glGenTextures 2", "glDeleteTextures 100 101"}));
}

TEST(EyePassNames, SecondEyeGetsTheFirstEyesNamesAndDeletionsWaitForTheFrameEnd) {
  FakeGl gl;
  EyePassNames p(&FakeGl::resolve);
  auto gen = reinterpret_cast<GenFn>(p.resolve("glGenTextures"));
  auto del = reinterpret_cast<DelFn>(p.resolve("glDeleteTextures"));
  auto shader = reinterpret_cast<NewFn>(p.resolve("glCreateShader"));
  auto del_shader = reinterpret_cast<DelOneFn>(p.resolve("glDeleteShader"));
  auto lists = reinterpret_cast<ListsFn>(p.resolve("glGenLists"));
  auto del_lists = reinterpret_cast<DelListsFn>(p.resolve("glDeleteLists"));
  // One frame's commands as the replayer would run them, once per eye: a transient texture
  // (created, deleted, then a second one created), a shader and a range of lists.
  std::vector<std::vector<unsigned>> seen(2);
  p.beginFrame(2);
  for (int pass = 0; pass < 2; ++pass) {
    p.beginPass(pass);
    unsigned a[1], b[1];
    gen(1, a);
    del(1, a);
    gen(1, b);
    unsigned s = shader(0x8B31);
    unsigned l = lists(3);
    del_shader(s);
    del_lists(l, 3);
    seen[pass] = {a[0], b[0], s, l};
  }
  EXPECT_EQ(seen[0], seen[1]);
  // Created once; deleted once, after both eyes, in the program's order.
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glGenTextures 1", "glGenTextures 1",
                                                "glCreateShader 35633", "glGenLists 3"}));
  p.endFrame();
  EXPECT_EQ(gl.calls,
            (std::vector<std::string>{"glGenTextures 1", "glGenTextures 1", "glCreateShader 35633",
                                      "glGenLists 3", "glDeleteTextures 100", "glDeleteShader 102",
                                      "glDeleteLists 103 3"}));
  EXPECT_EQ(p.stats().creations_replayed, 4u);
  EXPECT_EQ(p.stats().deletions_deferred, 3u);
  EXPECT_EQ(p.stats().log_misses, 0u);
  // The next frame starts afresh: nothing left over from this one's log.
  p.beginFrame(2);
  p.beginPass(0);
  unsigned c[1];
  gen(1, c);
  EXPECT_EQ(c[0], 106u);
  p.endFrame();
}

TEST(EyePassNames, ALaterPassThatDivergesFallsBackToRealCreationAndCountsIt) {
  FakeGl gl;
  EyePassNames p(&FakeGl::resolve);
  auto gen = reinterpret_cast<GenFn>(p.resolve("glGenTextures"));
  auto shader = reinterpret_cast<NewFn>(p.resolve("glCreateShader"));
  p.beginFrame(2);
  p.beginPass(0);
  unsigned t[1];
  gen(1, t);
  p.beginPass(1);
  unsigned s = shader(0x8B30);  // not what the first pass did
  EXPECT_EQ(s, 101u);
  EXPECT_EQ(p.stats().log_misses, 1u);
  p.endFrame();
}

// Each eye runs queries of its own: the second pass's glBeginQuery and
// glBeginConditionalRender name a query made for it (once), so a conditional render on the
// previous frame's query reads that eye's result; inside glNewList the program's query is
// compiled in every pass; deleting the program's query deletes the eye's after the frame.
TEST(EyePassNames, LaterPassesRunQueriesOfTheirOwn) {
  FakeGl gl;
  EyePassNames p(&FakeGl::resolve);
  auto gen = reinterpret_cast<GenFn>(p.resolve("glGenQueries"));
  auto del = reinterpret_cast<DelFn>(p.resolve("glDeleteQueries"));
  auto begin = reinterpret_cast<void (*)(unsigned, unsigned)>(p.resolve("glBeginQuery"));
  auto cond = reinterpret_cast<void (*)(unsigned, unsigned)>(p.resolve("glBeginConditionalRender"));
  auto new_list = reinterpret_cast<void (*)(unsigned, unsigned)>(p.resolve("glNewList"));
  auto end_list = reinterpret_cast<void (*)()>(p.resolve("glEndList"));
  ASSERT_TRUE(gen && del && begin && cond && new_list && end_list);
  unsigned q[1];
  for (int frame = 0; frame < 2; ++frame) {
    p.beginFrame(2);
    for (int pass = 0; pass < 2; ++pass) {
      p.beginPass(pass);
      if (frame == 0) gen(1, q);
      cond(q[0], 0x8E13);
      begin(0x8914, q[0]);
      if (frame == 1) {
        new_list(7, 0x1300);
        begin(0x8914, q[0]);
        end_list();
      }
      if (frame == 1) del(1, q);
    }
    p.endFrame();
  }
  EXPECT_EQ(gl.calls,
            (std::vector<std::string>{
                "glGenQueries 1", "glBeginConditionalRender 100 36371", "glBeginQuery 35092 100",
                // the second eye: its own query 101, made once
                "glGenQueries 1", "glBeginConditionalRender 101 36371", "glBeginQuery 35092 101",
                "glBeginConditionalRender 100 36371", "glBeginQuery 35092 100", "glNewList 7 4864",
                "glBeginQuery 35092 100", "glEndList", "glBeginConditionalRender 101 36371",
                "glBeginQuery 35092 101", "glNewList 7 4864", "glBeginQuery 35092 100", "glEndList",
                "glDeleteQueries 100", "glDeleteQueries 101"}));
  EXPECT_EQ(p.stats().eye_queries, 1u);
  // One pass per frame: straight through, and a deleted query's eye queries are gone.
  gl.calls.clear();
  p.beginFrame(1);
  p.beginPass(0);
  begin(0x8914, 100);
  p.endFrame();
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glBeginQuery 35092 100"}));
}

// ---- EyeBuffers (quad-buffer stereo): which buffer each program call reaches per eye

// A fake GL of the buffer calls: framebuffer bindings are kept (so the wrappers can ask
// which one is bound) and every call is logged with its enums in hex.
struct FakeBufferGl {
  static inline std::vector<std::string> calls;
  static inline unsigned draw_fb = 0, read_fb = 0;
  static inline unsigned default_fb = 0;  // 0: a stereo window; else the stand-in FBO
  static std::string hex(unsigned v) {
    char b[16];
    std::snprintf(b, sizeof b, "%x", v);
    return b;
  }
  static void drawBuffer(unsigned b) { calls.push_back("glDrawBuffer " + hex(b)); }
  static void drawBuffers(int n, const unsigned* b) {
    std::string c = "glDrawBuffers";
    for (int i = 0; i < n; ++i) c += " " + hex(b[i]);
    calls.push_back(c);
  }
  static void readBuffer(unsigned b) { calls.push_back("glReadBuffer " + hex(b)); }
  static void namedDrawBuffer(unsigned fb, unsigned b) {
    calls.push_back("glNamedFramebufferDrawBuffer " + std::to_string(fb) + " " + hex(b));
  }
  static void namedReadBuffer(unsigned fb, unsigned b) {
    calls.push_back("glNamedFramebufferReadBuffer " + std::to_string(fb) + " " + hex(b));
  }
  static void bindFramebuffer(unsigned target, unsigned fb) {
    calls.push_back("glBindFramebuffer " + hex(target) + " " + std::to_string(fb));
    if (target != 0x8CA8) draw_fb = fb;  // GL_FRAMEBUFFER and GL_DRAW_FRAMEBUFFER
    if (target != 0x8CA9) read_fb = fb;  // GL_FRAMEBUFFER and GL_READ_FRAMEBUFFER
  }
  static void getIntegerv(unsigned name, int* v) {
    if (name == 0x8CA6) *v = static_cast<int>(draw_fb);
    if (name == 0x8CAA) *v = static_cast<int>(read_fb);
  }
  static void blitNamed(unsigned read, unsigned draw, int, int, int, int, int, int, int, int,
                        unsigned, unsigned) {
    calls.push_back("glBlitNamedFramebuffer " + std::to_string(read) + " " + std::to_string(draw));
  }
  static void clearNamedfv(unsigned fb, unsigned buffer, int drawbuffer, const float*) {
    calls.push_back("glClearNamedFramebufferfv " + std::to_string(fb) + " " + hex(buffer) + " " +
                    std::to_string(drawbuffer));
  }
  static void* resolve(const char* name) {
    struct Entry {
      const char* name;
      void* fn;
    };
    const Entry entries[] = {
        {"glDrawBuffer", reinterpret_cast<void*>(&drawBuffer)},
        {"glDrawBuffers", reinterpret_cast<void*>(&drawBuffers)},
        {"glReadBuffer", reinterpret_cast<void*>(&readBuffer)},
        {"glNamedFramebufferDrawBuffer", reinterpret_cast<void*>(&namedDrawBuffer)},
        {"glNamedFramebufferReadBuffer", reinterpret_cast<void*>(&namedReadBuffer)},
        {"glBindFramebuffer", reinterpret_cast<void*>(&bindFramebuffer)},
        {"glGetIntegerv", reinterpret_cast<void*>(&getIntegerv)},
        {"glBlitNamedFramebuffer", reinterpret_cast<void*>(&blitNamed)},
        {"glClearNamedFramebufferfv", reinterpret_cast<void*>(&clearNamedfv)},
    };
    for (const auto& e : entries)
      if (!std::strcmp(e.name, name)) return e.fn;
    return nullptr;
  }
  explicit FakeBufferGl(unsigned fb0) {
    calls.clear();
    default_fb = fb0;
    draw_fb = read_fb = fb0;  // the display binds its framebuffer 0 first
  }
};

struct BufferCalls {  // the program's entry points, through EyeBuffers
  explicit BufferCalls(EyeBuffers& b)
      : draw(reinterpret_cast<void (*)(unsigned)>(b.resolve("glDrawBuffer"))),
        draws(reinterpret_cast<void (*)(int, const unsigned*)>(b.resolve("glDrawBuffers"))),
        read(reinterpret_cast<void (*)(unsigned)>(b.resolve("glReadBuffer"))),
        named_draw(reinterpret_cast<void (*)(unsigned, unsigned)>(
            b.resolve("glNamedFramebufferDrawBuffer"))),
        bind(reinterpret_cast<void (*)(unsigned, unsigned)>(b.resolve("glBindFramebuffer"))),
        blit(reinterpret_cast<void (*)(unsigned, unsigned, int, int, int, int, int, int, int, int,
                                       unsigned, unsigned)>(b.resolve("glBlitNamedFramebuffer"))),
        clear(reinterpret_cast<void (*)(unsigned, unsigned, int, const float*)>(
            b.resolve("glClearNamedFramebufferfv"))) {}
  void (*draw)(unsigned);
  void (*draws)(int, const unsigned*);
  void (*read)(unsigned);
  void (*named_draw)(unsigned, unsigned);
  void (*bind)(unsigned, unsigned);
  void (*blit)(unsigned, unsigned, int, int, int, int, int, int, int, int, unsigned, unsigned);
  void (*clear)(unsigned, unsigned, int, const float*);
};

constexpr unsigned kFrontLeft = 0x0400, kFrontRight = 0x0401, kBackLeft = 0x0402,
                   kBackRight = 0x0403, kFront = 0x0404, kBack = 0x0405, kLeft = 0x0406,
                   kRight = 0x0407, kFrontAndBack = 0x0408, kAux0 = 0x0409, kColor0 = 0x8CE0;

TEST(EyeBuffers, EveryBufferNameGoesToTheEyesBuffer) {
  struct Case {
    unsigned program, window_left, window_right, fbo_left, fbo_right;
  };
  const unsigned drop = EyeBuffers::kDrop;
  const Case cases[] = {
      {kBack, kBackLeft, kBackRight, kColor0, kColor0 + 1},
      {kBackLeft, kBackLeft, kBackRight, kColor0, kColor0 + 1},
      {kFront, kFrontLeft, kFrontRight, kColor0, kColor0 + 1},
      {kFrontLeft, kFrontLeft, kFrontRight, kColor0, kColor0 + 1},
      {kLeft, kLeft, kRight, kColor0, kColor0 + 1},
      {kFrontAndBack, kLeft, kRight, kColor0, kColor0 + 1},
      // the master's mono window has no right buffers: dropped, as GL refused them there
      {kBackRight, drop, drop, drop, drop},
      {kFrontRight, drop, drop, drop, drop},
      {kRight, drop, drop, drop, drop},
      {0, 0, 0, 0, 0},  // GL_NONE
      {kAux0, kAux0, kAux0, kAux0, kAux0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.program);
    EXPECT_EQ(EyeBuffers::eyeBuffer(c.program, 0, false), c.window_left);
    EXPECT_EQ(EyeBuffers::eyeBuffer(c.program, 1, false), c.window_right);
    EXPECT_EQ(EyeBuffers::eyeBuffer(c.program, 0, true), c.fbo_left);
    EXPECT_EQ(EyeBuffers::eyeBuffer(c.program, 1, true), c.fbo_right);
  }
}

TEST(EyeBuffers, StereoWindowEachPassDrawsIntoItsEyesBuffers) {
  FakeBufferGl gl(0);
  EyeBuffers b(&FakeBufferGl::resolve, [] { return FakeBufferGl::default_fb; });
  BufferCalls p(b);
  ASSERT_TRUE(p.draw && p.draws && p.read && p.bind);
  const std::vector<std::string> set_left = {"glBindFramebuffer 8d40 0", "glDrawBuffer 402",
                                             "glReadBuffer 402", "glBindFramebuffer 8ca9 0",
                                             "glBindFramebuffer 8ca8 0"};
  // Frame 1, left eye: the window's GL_BACK is GL_BACK_LEFT, the program's GL_FRONT the
  // front left buffer.
  b.beginPass(0, 0);
  EXPECT_EQ(gl.calls, set_left);
  gl.calls.clear();
  p.draw(kFront);
  p.read(kBack);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glDrawBuffer 400", "glReadBuffer 402"}));
  // Right eye: from the state the frame began with (GL_BACK, not the pass's GL_FRONT).
  gl.calls.clear();
  b.beginPass(1, 1);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glBindFramebuffer 8d40 0", "glDrawBuffer 403",
                                                "glReadBuffer 403", "glBindFramebuffer 8ca9 0",
                                                "glBindFramebuffer 8ca8 0"}));
  gl.calls.clear();
  p.draw(kFront);
  const unsigned two[] = {kBackLeft, kFrontLeft};
  p.draws(2, two);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glDrawBuffer 401", "glDrawBuffers 403 401"}));
  // Frame 2 starts from where frame 1 ended (the program's glDrawBuffers).
  gl.calls.clear();
  b.beginPass(0, 0);
  EXPECT_EQ(gl.calls[1], "glDrawBuffers 402 400");
  EXPECT_EQ(b.stats().mapped, 4u);
  EXPECT_EQ(b.stats().dropped, 0u);
}

TEST(EyeBuffers, FramebufferObjectsAndRightBuffersPassOrDrop) {
  FakeBufferGl gl(0);
  EyeBuffers b(&FakeBufferGl::resolve, [] { return FakeBufferGl::default_fb; });
  BufferCalls p(b);
  b.beginPass(0, 1);
  gl.calls.clear();
  // The program's own framebuffer object: its attachments as they are.
  p.bind(0x8D40, 5);
  p.draw(kColor0 + 2);
  p.read(kColor0 + 1);
  // A right buffer on the master's mono window was an error there: dropped.
  p.bind(0x8D40, 0);
  p.draw(kBackRight);
  const unsigned with_right[] = {kBackLeft, kRight};
  p.draws(2, with_right);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glBindFramebuffer 8d40 5", "glDrawBuffer 8ce2",
                                                "glReadBuffer 8ce1", "glBindFramebuffer 8d40 0"}));
  EXPECT_EQ(b.stats().dropped, 2u);
  // Framebuffer 0 kept what it had: the right eye's back buffer, and with the FBO bound a
  // new pass sets framebuffer 0's buffers and binds the FBO back.
  p.bind(0x8D40, 5);
  gl.calls.clear();
  b.beginPass(1, 1);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glBindFramebuffer 8d40 0", "glDrawBuffer 403",
                                                "glReadBuffer 403", "glBindFramebuffer 8ca9 5",
                                                "glBindFramebuffer 8ca8 5"}));
}

TEST(EyeBuffers, StandInFramebufferTakesFramebufferZerosCalls) {
  FakeBufferGl gl(7);  // --emulate-quad-buffer: FBO 7 stands for framebuffer 0
  EyeBuffers b(&FakeBufferGl::resolve, [] { return FakeBufferGl::default_fb; });
  BufferCalls p(b);
  ASSERT_TRUE(p.named_draw && p.blit && p.clear);
  b.beginPass(0, 0);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glBindFramebuffer 8d40 7", "glDrawBuffer 8ce0",
                                                "glReadBuffer 8ce0", "glBindFramebuffer 8ca9 7",
                                                "glBindFramebuffer 8ca8 7"}));
  gl.calls.clear();
  p.bind(0x8D40, 3);
  p.bind(0x8CA9, 0);                                // the program's window: the stand-in
  const unsigned both[] = {kFrontLeft, kBackLeft};  // one attachment: named once
  p.draws(2, both);
  p.blit(3, 0, 0, 0, 1, 1, 0, 0, 1, 1, 0x4000, 0x2600);
  p.clear(0, 0x1800, 0, nullptr);
  EXPECT_EQ(gl.calls,
            (std::vector<std::string>{"glBindFramebuffer 8d40 3", "glBindFramebuffer 8ca9 7",
                                      "glDrawBuffers 8ce0 0", "glBlitNamedFramebuffer 3 7",
                                      "glClearNamedFramebufferfv 7 1800 0"}));
  b.beginPass(1, 1);
  gl.calls.clear();
  p.named_draw(0, kBack);
  p.named_draw(3, kColor0);
  EXPECT_EQ(gl.calls, (std::vector<std::string>{"glNamedFramebufferDrawBuffer 7 8ce1",
                                                "glNamedFramebufferDrawBuffer 3 8ce0"}));
}

TEST(EyeBuffers, EachContextKeepsItsOwnWindowBuffers) {
  FakeBufferGl gl(0);
  EyeBuffers b(&FakeBufferGl::resolve, [] { return FakeBufferGl::default_fb; });
  BufferCalls p(b);
  b.beginPass(0, 1);
  p.draw(kFront);  // context 0 draws to the front buffer
  gl.calls.clear();
  b.makeCurrent(1);  // a new context: its framebuffer 0 draws to GL_BACK
  EXPECT_EQ(gl.calls[1], "glDrawBuffer 403");
  gl.calls.clear();
  b.makeCurrent(0);  // set for this eye already: nothing to do
  b.makeCurrent(1);
  EXPECT_TRUE(gl.calls.empty());
  b.beginPass(0, 0);  // the next frame, context 1 current
  EXPECT_EQ(gl.calls[1], "glDrawBuffer 402");
  gl.calls.clear();
  b.makeCurrent(0);
  EXPECT_EQ(gl.calls[1], "glDrawBuffer 400");
}

}  // namespace
}  // namespace glcave::slave
