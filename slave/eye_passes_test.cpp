#include "slave/eye_passes.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace glcave::slave
