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
  static void* resolve(const char* name) {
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

}  // namespace
}  // namespace glcave::slave
