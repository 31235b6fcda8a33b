// The replayer's decoder on hand-made records: dispatch through a fake resolver, name maps,
// and every kind of bad input (truncated header, unknown id, length past the end, short
// parameters, sizes that break a size rule, bytes left over). No GL needed.
#include "slave/replayer.h"

#include <gtest/gtest.h>

#include <cmath>

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "gl_model.h"
#include "netdriver/recorder_format.h"

namespace glcave::replay {
namespace {

struct Calls {
  std::vector<std::string> log;
  unsigned next_texture = 100;
};
Calls* g_calls = nullptr;

extern "C" void fakeClear(unsigned mask) {
  g_calls->log.push_back("glClear " + std::to_string(mask));
}
extern "C" void fakeGenTextures(int n, unsigned* out) {
  for (int i = 0; i < n; ++i) out[i] = g_calls->next_texture++;
  g_calls->log.push_back("glGenTextures " + std::to_string(n));
}
extern "C" void fakeBindTexture(unsigned target, unsigned tex) {
  g_calls->log.push_back("glBindTexture " + std::to_string(target) + " " + std::to_string(tex));
}
extern "C" void fakeLightfv(unsigned light, unsigned pname, const float* v) {
  g_calls->log.push_back("glLightfv " + std::to_string(light) + " " + std::to_string(pname) + " " +
                         std::to_string(v[0]) + " " + std::to_string(v[3]));
}
extern "C" void fakeShaderSource(unsigned shader, int count, const char* const* s, const int* len) {
  std::string all;
  for (int i = 0; i < count; ++i) all.append(s[i], static_cast<size_t>(len[i]));
  g_calls->log.push_back("glShaderSource " + std::to_string(shader) + " " + all);
}

// The GL_DRAW_INDIRECT_BUFFER and GL_ARRAY_BUFFER bindings the fake reports (0: none bound).
int g_indirect_bound = 0;
int g_array_bound = 7;  // the program's buffer 7
int g_query_bound = 0;  // GL_QUERY_BUFFER_BINDING
extern "C" void fakeGetIntegerv(unsigned pname, int* v) {
  *v = pname == 0x8894 ? g_array_bound : 0;    // GL_ARRAY_BUFFER_BINDING
  if (pname == 0x8F43) *v = g_indirect_bound;  // GL_DRAW_INDIRECT_BUFFER_BINDING
  if (pname == 0x9193) *v = g_query_bound;     // GL_QUERY_BUFFER_BINDING
}
extern "C" void fakeCopyImageSubData(unsigned src, unsigned src_target, int, int, int, int,
                                     unsigned dst, unsigned dst_target, int, int, int, int, int,
                                     int, int) {
  g_calls->log.push_back("glCopyImageSubData " + std::to_string(src) + " " +
                         std::to_string(src_target) + " " + std::to_string(dst) + " " +
                         std::to_string(dst_target));
}
extern "C" void fakeGetQueryObjectuiv(unsigned id, unsigned pname, unsigned* params) {
  g_calls->log.push_back("glGetQueryObjectuiv " + std::to_string(id) + " " + std::to_string(pname) +
                         " @" + std::to_string(reinterpret_cast<uintptr_t>(params)));
}
extern "C" void fakeGenBuffers(int n, unsigned* out) {
  for (int i = 0; i < n; ++i) out[i] = 500 + static_cast<unsigned>(i);
}
extern "C" void fakeBindBuffer(unsigned target, unsigned b) {
  g_calls->log.push_back("glBindBuffer " + std::to_string(target) + " " + std::to_string(b));
}
extern "C" void fakeBufferData(unsigned, long size, const void*, unsigned) {
  g_calls->log.push_back("glBufferData " + std::to_string(size));
}
extern "C" void fakeBufferSubData(unsigned, long off, long size, const void* data) {
  g_calls->log.push_back("glBufferSubData " + std::to_string(off) + " " + std::to_string(size) +
                         " " + std::to_string(static_cast<const unsigned char*>(data)[0]));
}
extern "C" void fakeVertexAttribPointer(unsigned i, int size, unsigned type, unsigned char norm,
                                        int stride, const void* p) {
  g_calls->log.push_back("glVertexAttribPointer " + std::to_string(i) + " " + std::to_string(size) +
                         " " + std::to_string(type) + " " + std::to_string(norm) + " " +
                         std::to_string(stride) + " " +
                         std::to_string(reinterpret_cast<uintptr_t>(p)));
}

// A driver that numbers uniforms its own way: 40 + the length of the name.
extern "C" int fakeGetUniformLocation(unsigned program, const char* name) {
  g_calls->log.push_back("glGetUniformLocation " + std::to_string(program) + " " + name);
  return 40 + static_cast<int>(std::strlen(name));
}
extern "C" void fakeUniform1f(int location, float v) {
  g_calls->log.push_back("glUniform1f " + std::to_string(location) + " " +
                         std::to_string(static_cast<int>(v)));
}
extern "C" void fakeLinkProgram(unsigned) {}
extern "C" void fakeGenVertexArrays(int n, unsigned* out) {
  static unsigned next = 300;
  for (int i = 0; i < n; ++i) out[i] = next++;
}
extern "C" void fakeBindVertexArray(unsigned vao) {
  g_calls->log.push_back("glBindVertexArray " + std::to_string(vao));
}
extern "C" void fakeUseProgram(unsigned program) {
  g_calls->log.push_back("glUseProgram " + std::to_string(program));
}
// The multi-draws log each draw's indices (u16) as "[a b c]", or its offset as "@N".
std::string drawList(const int* count, unsigned type, const void* const* indices, int n,
                     const int* base) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    out += " ";
    if (reinterpret_cast<uintptr_t>(indices[i]) < 0x10000 || type != 0x1403) {
      out += "@" + std::to_string(reinterpret_cast<uintptr_t>(indices[i]));
    } else {
      out += "[";
      for (int j = 0; j < count[i]; ++j)
        out += (j ? " " : "") + std::to_string(static_cast<const uint16_t*>(indices[i])[j]);
      out += "]";
    }
    if (base) out += "+" + std::to_string(base[i]);
  }
  return out;
}
extern "C" void fakeMultiDrawElements(unsigned mode, const int* count, unsigned type,
                                      const void* const* indices, int n) {
  g_calls->log.push_back("glMultiDrawElements " + std::to_string(mode) + " " + std::to_string(n) +
                         drawList(count, type, indices, n, nullptr));
}
extern "C" void fakeMultiDrawElementsBaseVertex(unsigned mode, const int* count, unsigned type,
                                                const void* const* indices, int n,
                                                const int* base) {
  g_calls->log.push_back("glMultiDrawElementsBaseVertex " + std::to_string(mode) + " " +
                         std::to_string(n) + drawList(count, type, indices, n, base));
}
extern "C" void fakeMultiDrawElementsIndirectCount(unsigned mode, unsigned type,
                                                   const void* indirect, long drawcount,
                                                   int maxdrawcount, int stride) {
  g_calls->log.push_back("glMultiDrawElementsIndirectCount " + std::to_string(mode) + " " +
                         std::to_string(type) + " " +
                         std::to_string(reinterpret_cast<uintptr_t>(indirect)) + " " +
                         std::to_string(drawcount) + " " + std::to_string(maxdrawcount) + " " +
                         std::to_string(stride));
}

// Indirect draws log their commands: "@N" for an offset, else "[a b c d]" per command (the
// first 4 words, `stride` bytes apart; 0: 16 or 20).
std::string commandList(const void* indirect, int n, int stride, int cmd_bytes) {
  auto at = reinterpret_cast<uintptr_t>(indirect);
  if (at < 0x10000) return " @" + std::to_string(at);
  std::string out;
  for (int i = 0; i < n; ++i) {
    uint32_t c[4];
    std::memcpy(c, static_cast<const uint8_t*>(indirect) + i * (stride ? stride : cmd_bytes), 16);
    out += " [" + std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]) +
           " " + std::to_string(c[3]) + "]";
  }
  return out;
}
extern "C" void fakeDrawArraysIndirect(unsigned mode, const void* indirect) {
  g_calls->log.push_back("glDrawArraysIndirect " + std::to_string(mode) +
                         commandList(indirect, 1, 0, 16));
}
extern "C" void fakeMultiDrawArraysIndirect(unsigned mode, const void* indirect, int n,
                                            int stride) {
  g_calls->log.push_back("glMultiDrawArraysIndirect " + std::to_string(mode) + " " +
                         std::to_string(n) + commandList(indirect, n, stride, 16));
}
extern "C" void fakeMultiDrawElementsIndirect(unsigned mode, unsigned type, const void* indirect,
                                              int n, int stride) {
  g_calls->log.push_back("glMultiDrawElementsIndirect " + std::to_string(mode) + " " +
                         std::to_string(type) + " " + std::to_string(n) +
                         commandList(indirect, n, stride, 20));
}

void* fakeResolve(const char* name) {
  std::string n = name;
  if (n == "glDrawArraysIndirect") return reinterpret_cast<void*>(&fakeDrawArraysIndirect);
  if (n == "glMultiDrawArraysIndirect")
    return reinterpret_cast<void*>(&fakeMultiDrawArraysIndirect);
  if (n == "glMultiDrawElementsIndirect")
    return reinterpret_cast<void*>(&fakeMultiDrawElementsIndirect);
  if (n == "glGetUniformLocation") return reinterpret_cast<void*>(&fakeGetUniformLocation);
  if (n == "glUniform1f") return reinterpret_cast<void*>(&fakeUniform1f);
  if (n == "glUseProgram") return reinterpret_cast<void*>(&fakeUseProgram);
  if (n == "glMultiDrawElements") return reinterpret_cast<void*>(&fakeMultiDrawElements);
  if (n == "glMultiDrawElementsBaseVertex")
    return reinterpret_cast<void*>(&fakeMultiDrawElementsBaseVertex);
  if (n == "glMultiDrawElementsIndirectCount")
    return reinterpret_cast<void*>(&fakeMultiDrawElementsIndirectCount);
  if (n == "glLinkProgram") return reinterpret_cast<void*>(&fakeLinkProgram);
  if (n == "glGenVertexArrays") return reinterpret_cast<void*>(&fakeGenVertexArrays);
  if (n == "glBindVertexArray") return reinterpret_cast<void*>(&fakeBindVertexArray);
  if (n == "glGetIntegerv") return reinterpret_cast<void*>(&fakeGetIntegerv);
  if (n == "glCopyImageSubData") return reinterpret_cast<void*>(&fakeCopyImageSubData);
  if (n == "glGetQueryObjectuiv") return reinterpret_cast<void*>(&fakeGetQueryObjectuiv);
  if (n == "glGenBuffers") return reinterpret_cast<void*>(&fakeGenBuffers);
  if (n == "glBindBuffer") return reinterpret_cast<void*>(&fakeBindBuffer);
  if (n == "glBufferData") return reinterpret_cast<void*>(&fakeBufferData);
  if (n == "glBufferSubData") return reinterpret_cast<void*>(&fakeBufferSubData);
  if (n == "glVertexAttribPointer") return reinterpret_cast<void*>(&fakeVertexAttribPointer);
  if (n == "glClear") return reinterpret_cast<void*>(&fakeClear);
  if (n == "glGenTextures") return reinterpret_cast<void*>(&fakeGenTextures);
  if (n == "glBindTexture") return reinterpret_cast<void*>(&fakeBindTexture);
  if (n == "glLightfv") return reinterpret_cast<void*>(&fakeLightfv);
  if (n == "glShaderSource") return reinterpret_cast<void*>(&fakeShaderSource);
  return nullptr;
}

// Builds records the way the shim's encoder does.
struct Stream {
  std::vector<uint8_t> bytes;
  size_t start = 0;
  void begin(uint16_t id) {
    start = bytes.size();
    ByteWriter w(bytes);
    w.u16(id);
    w.u16(0);
    w.u32(0);
  }
  void end() {
    ByteWriter(bytes).patchU32(start + 4, static_cast<uint32_t>(bytes.size() - start - 8));
  }
  ByteWriter w() { return ByteWriter(bytes); }
};

class ReplayerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_calls = &calls;
    g_indirect_bound = 0;
    g_array_bound = 7;
    g_query_bound = 0;
  }
  void TearDown() override { g_calls = nullptr; }
  Calls calls;
  Replayer replayer{fakeResolve};
  std::string err;
};

TEST_F(ReplayerTest, DispatchesAndMapsNames) {
  Stream s;
  s.begin(gl::k_glClear);
  s.w().u32(0x4000);
  s.end();
  s.begin(gl::k_glGenTextures);  // the master got names 7 and 9
  s.w().u32(2);
  s.w().u32(8);
  s.w().u32(7);
  s.w().u32(9);
  s.end();
  s.begin(gl::k_glBindTexture);
  s.w().u32(0x0DE1);
  s.w().u32(9);
  s.end();
  s.begin(gl::k_glLightfv);
  s.w().u32(0x4000);
  s.w().u32(0x1203);  // GL_POSITION: 4 floats
  s.w().u32(16);
  for (float f : {1.f, 2.f, 3.f, 0.f}) s.w().f32(f);
  s.end();
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  ASSERT_EQ(calls.log.size(), 4u);
  EXPECT_EQ(calls.log[0], "glClear 16384");
  EXPECT_EQ(calls.log[2], "glBindTexture 3553 101");  // master 9 -> slave 101
  EXPECT_EQ(calls.log[3], "glLightfv 16384 4611 1.000000 0.000000");
  EXPECT_EQ(replayer.names().map(NameKind::k_texture, 7), 100u);
  EXPECT_EQ(replayer.names().map(NameKind::k_texture, 5), 5u);  // unknown: itself
}

TEST_F(ReplayerTest, ShaderSourceStrings) {
  Stream s;
  s.begin(gl::k_glShaderSource);
  s.w().u32(3);  // shader
  s.w().u32(2);  // count
  s.w().u32(4);
  s.w().bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>("void"), 4));
  s.w().u32(7);
  s.w().bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(" main()"), 7));
  s.end();
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  EXPECT_EQ(calls.log.at(0), "glShaderSource 3 void main()");
}

TEST_F(ReplayerTest, TruncatedRecordHeader) {
  Stream s;
  s.begin(gl::k_glClear);
  s.w().u32(1);
  s.end();
  s.bytes.push_back(1);
  s.bytes.push_back(0);
  s.bytes.push_back(0);
  EXPECT_FALSE(replayer.replayFrame(5, s.bytes, &err));
  EXPECT_NE(err.find("frame 5, record 1"), std::string::npos) << err;
  EXPECT_NE(err.find("at offset 12: truncated record header (3 of 8 bytes)"), std::string::npos)
      << err;
  EXPECT_EQ(calls.log.size(), 1u);  // the good record before it ran
}

TEST_F(ReplayerTest, UnknownId) {
  Stream s;
  s.begin(gl::kCommandCount + 1);
  s.end();
  EXPECT_FALSE(replayer.replayFrame(2, s.bytes, &err));
  EXPECT_NE(err.find("unknown command id"), std::string::npos) << err;
  EXPECT_NE(err.find("at offset 0"), std::string::npos) << err;

  Stream local;  // a local (never streamed) command is not accepted either
  local.begin(gl::k_glGetError);
  local.end();
  EXPECT_FALSE(replayer.replayFrame(3, local.bytes, &err));
  EXPECT_NE(err.find("glGetError"), std::string::npos) << err;
}

TEST_F(ReplayerTest, LengthPastTheEnd) {
  Stream s;
  s.begin(gl::k_glClear);
  s.w().u32(1);
  s.end();
  ByteWriter(s.bytes).patchU32(4, 400);
  EXPECT_FALSE(replayer.replayFrame(9, s.bytes, &err));
  EXPECT_NE(err.find("body length 400 runs past the end of the frame (4 bytes left)"),
            std::string::npos)
      << err;
  EXPECT_TRUE(calls.log.empty());
}

TEST_F(ReplayerTest, ShortParametersAndLeftovers) {
  Stream s;
  s.begin(gl::k_glClear);
  s.w().u16(1);  // 2 of 4 bytes
  s.end();
  EXPECT_FALSE(replayer.replayFrame(1, s.bytes, &err));
  EXPECT_NE(err.find("(glClear, id"), std::string::npos) << err;
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;

  Stream t;
  t.begin(gl::k_glClear);
  t.w().u32(1);
  t.w().u32(2);
  t.end();
  EXPECT_FALSE(replayer.replayFrame(1, t.bytes, &err));
  EXPECT_NE(err.find("bytes left over"), std::string::npos) << err;
  EXPECT_TRUE(calls.log.empty());
}

TEST_F(ReplayerTest, SizeRuleMismatchAndHugePointer) {
  Stream s;
  s.begin(gl::k_glLightfv);
  s.w().u32(0x4000);
  s.w().u32(0x1203);  // GL_POSITION needs 16 bytes
  s.w().u32(8);
  s.w().f32(1);
  s.w().f32(2);
  s.end();
  EXPECT_FALSE(replayer.replayFrame(4, s.bytes, &err));
  EXPECT_NE(err.find("params: 8 bytes do not match the size rule"), std::string::npos) << err;

  Stream t;
  t.begin(gl::k_glLightfv);
  t.w().u32(0x4000);
  t.w().u32(0x1203);
  t.w().u32(0x7FFFFFFF);  // far more than the record holds
  t.end();
  EXPECT_FALSE(replayer.replayFrame(4, t.bytes, &err));
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;

  Stream g;  // glGenTextures whose array does not hold n names
  g.begin(gl::k_glGenTextures);
  g.w().u32(3);
  g.w().u32(8);
  g.w().u32(1);
  g.w().u32(2);
  g.end();
  EXPECT_FALSE(replayer.replayFrame(4, g.bytes, &err));
  EXPECT_NE(err.find("textures"), std::string::npos) << err;

  // A count whose size rule (count*16 floats) passes 2^31: computed in int it wrapped to 0,
  // so an empty array passed the check and GL read 2^34 bytes from it (found by the fuzzer).
  Stream u;
  u.begin(gl::k_glUniformMatrix4fv);
  u.w().u32(0);           // location
  u.w().u32(0x10000000);  // count: 2^28 matrices, 2^32 floats
  u.w().u8(0);            // transpose
  u.w().u32(0);           // value: 0 bytes
  u.end();
  EXPECT_FALSE(replayer.replayFrame(4, u.bytes, &err));
  EXPECT_NE(err.find("value: 0 bytes do not match the size rule"), std::string::npos) << err;
  EXPECT_TRUE(calls.log.empty());
}

TEST_F(ReplayerTest, CameraRecordReachesItsHookAndBadOnesAreRefused) {
  std::vector<float> got;
  Replayer::Hooks hooks;
  hooks.camera = [&](const float* view, const float* proj) {
    got.assign(view, view + 16);
    got.insert(got.end(), proj, proj + 16);
  };
  Replayer r(fakeResolve, hooks);
  Stream s;
  s.begin(nd::kRecCamera);
  for (int i = 0; i < 32; ++i) s.w().f32(static_cast<float>(i) * 0.5f);
  s.end();
  ASSERT_TRUE(r.replayFrame(1, s.bytes, &err)) << err;
  ASSERT_EQ(got.size(), 32u);
  EXPECT_FLOAT_EQ(got[0], 0.0f);
  EXPECT_FLOAT_EQ(got[16], 8.0f);
  EXPECT_FLOAT_EQ(got[31], 15.5f);

  Stream short_one;
  short_one.begin(nd::kRecCamera);
  for (int i = 0; i < 31; ++i) short_one.w().f32(1.0f);
  short_one.end();
  EXPECT_FALSE(r.replayFrame(2, short_one.bytes, &err));
  EXPECT_NE(err.find("camera: body is not 128 bytes"), std::string::npos) << err;

  Stream nan_one;
  nan_one.begin(nd::kRecCamera);
  for (int i = 0; i < 32; ++i) nan_one.w().f32(i == 20 ? std::nanf("") : 1.0f);
  nan_one.end();
  got.clear();
  EXPECT_FALSE(r.replayFrame(3, nan_one.bytes, &err));
  EXPECT_NE(err.find("not finite"), std::string::npos) << err;
  EXPECT_TRUE(got.empty());
}

TEST_F(ReplayerTest, SpecialRecordsAndMissingFunctions) {
  std::vector<std::string> seen;
  Replayer::Hooks hooks;
  hooks.drawable_size = [&](uint32_t w, uint32_t h) {
    seen.push_back(std::to_string(w) + "x" + std::to_string(h));
  };
  hooks.create_context = [&](uint32_t c, uint32_t sh) {
    seen.push_back("create " + std::to_string(c) + " " + std::to_string(sh));
    return true;
  };
  Replayer r(fakeResolve, hooks);
  Stream s;
  s.begin(nd::kRecDrawableSize);
  s.w().u32(300);
  s.w().u32(200);
  s.end();
  s.begin(nd::kRecContextCreate);
  s.w().u32(1);
  s.w().u32(0);
  s.end();
  s.begin(gl::k_glFlush);  // the fake GL has no glFlush: skipped, not an error
  s.end();
  ASSERT_TRUE(r.replayFrame(1, s.bytes, &err)) << err;
  EXPECT_EQ(seen, (std::vector<std::string>{"300x200", "create 1 0"}));
  EXPECT_EQ(r.stats().missing_calls, 1u);

  Stream bad;
  bad.begin(nd::kRecDrawableSize);
  bad.w().u32(300);
  bad.end();
  EXPECT_FALSE(r.replayFrame(2, bad.bytes, &err));
  EXPECT_NE(err.find("drawable size"), std::string::npos) << err;
}

}  // namespace
}  // namespace glcave::replay

namespace glcave::replay {
namespace {

// A ClientArray record: the bytes go into the replayer's own buffer at the master's offset,
// the attribute points at it, GL_ARRAY_BUFFER is put back; a BufferWrite goes to the mapped
// name of the master's buffer.
TEST_F(ReplayerTest, ClientArrayAndBufferWrite) {
  Stream s;
  s.begin(nd::kRecClientArray);
  s.w().u32(1);       // attribute 1
  s.w().u32(3);       // size
  s.w().u32(0x1406);  // GL_FLOAT
  s.w().u8(0);
  s.w().u8(0);
  s.w().u16(0);
  s.w().u32(20);   // stride
  s.w().u64(200);  // vertex 10
  s.w().u32(32);
  for (int i = 0; i < 32; ++i) s.w().u8(static_cast<uint8_t>(40 + i));
  s.end();
  s.begin(nd::kRecBufferWrite);
  s.w().u32(3);  // master buffer 3 (no mapping: itself)
  s.w().u64(16);
  s.w().u32(4);
  s.w().u32(0x01020309);
  s.end();
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  std::vector<std::string> want = {
      "glBindBuffer 34962 500",    "glBufferData 232",
      "glBufferSubData 200 32 40", "glVertexAttribPointer 1 3 5126 0 20 0",
      "glBindBuffer 34962 7",      "glBindBuffer 34962 3",
      "glBufferSubData 16 4 9",    "glBindBuffer 34962 7"};
  EXPECT_EQ(calls.log, want);
}

// Bad ClientArray / BufferWrite bodies: one clear error each, nothing called.
TEST_F(ReplayerTest, BadClientArrayAndBufferWrite) {
  auto one = [&](uint16_t id, const std::vector<uint8_t>& body) {
    Stream s;
    s.begin(id);
    for (uint8_t b : body) s.w().u8(b);
    s.end();
    calls.log.clear();
    err.clear();
    EXPECT_FALSE(replayer.replayFrame(9, s.bytes, &err));
    EXPECT_TRUE(calls.log.empty());
    return err;
  };
  // Truncated: 6 bytes of a 32-byte header.
  EXPECT_NE(one(nd::kRecClientArray, {1, 0, 0, 0, 3, 0}).find("client array: body: truncated"),
            std::string::npos)
      << err;
  // An offset tag where bytes must be.
  std::vector<uint8_t> b(28, 0);
  b[0] = 1;
  b.insert(b.end(), {0xFE, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_NE(one(nd::kRecClientArray, b).find("client array: no data bytes"), std::string::npos)
      << err;
  // An unknown array (fixed-function kind 9).
  std::vector<uint8_t> c(28, 0);
  c[1] = 9;
  c[2] = 1;
  c.insert(c.end(), {1, 0, 0, 0, 0xAA});
  EXPECT_NE(one(nd::kRecClientArray, c).find("unknown array"), std::string::npos) << err;
  // BufferWrite: a byte count past the record.
  std::vector<uint8_t> d = {3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 100, 0, 0, 0, 1, 2};
  EXPECT_NE(one(nd::kRecBufferWrite, d).find("buffer write: body: truncated"), std::string::npos)
      << err;
  // BufferWrite: bytes left over.
  std::vector<uint8_t> e = {3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 2};
  EXPECT_NE(one(nd::kRecBufferWrite, e).find("bytes left over"), std::string::npos) << err;
  EXPECT_NE(err.find("frame 9, record 0"), std::string::npos) << err;
}

}  // namespace
}  // namespace glcave::replay

namespace glcave::replay {
namespace {

// Uniform locations: the master's location 2 of "tint" in program 5 is the slave's 44 once a
// UniformLocation record said so; other locations, and other programs, pass unchanged; a
// relink forgets them.
TEST_F(ReplayerTest, UniformLocationsPerProgram) {
  replayer.names().set(NameKind::k_program, 5, 9);  // master program 5 is the slave's 9
  Stream s;
  s.begin(nd::kRecUniformLocation);
  s.w().u32(5);
  s.w().u32(2);
  s.w().u32(5);
  for (char c : std::string("tint")) s.w().u8(static_cast<uint8_t>(c));
  s.w().u8(0);
  s.end();
  auto use = [&](uint32_t program) {
    s.begin(gl::k_glUseProgram);
    s.w().u32(program);
    s.end();
  };
  auto uniform = [&](uint32_t location, float v) {
    s.begin(gl::k_glUniform1f);
    s.w().u32(location);
    s.w().f32(v);
    s.end();
  };
  uniform(2, 1);  // no program in use yet: unchanged
  use(5);
  uniform(2, 2);  // mapped
  uniform(3, 3);  // never reported: unchanged
  use(6);
  uniform(2, 4);  // another program: unchanged
  use(5);
  s.begin(gl::k_glLinkProgram);
  s.w().u32(5);
  s.end();
  uniform(2, 5);  // relinked: forgotten
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  std::vector<std::string> want = {"glGetUniformLocation 9 tint",
                                   "glUniform1f 2 1",
                                   "glUseProgram 9",
                                   "glUniform1f 44 2",
                                   "glUniform1f 3 3",
                                   "glUseProgram 6",
                                   "glUniform1f 2 4",
                                   "glUseProgram 9",
                                   "glUniform1f 2 5"};
  EXPECT_EQ(calls.log, want);
  EXPECT_EQ(replayer.uniformLocation(9, -1), -1);
}

TEST_F(ReplayerTest, BadUniformLocation) {
  Stream s;
  s.begin(nd::kRecUniformLocation);
  s.w().u32(5);
  s.w().u32(2);
  s.w().u32(3);
  for (char c : std::string("abc")) s.w().u8(static_cast<uint8_t>(c));  // no NUL
  s.end();
  EXPECT_FALSE(replayer.replayFrame(4, s.bytes, &err));
  EXPECT_NE(err.find("uniform location: name is not a NUL-terminated string"), std::string::npos)
      << err;
  EXPECT_TRUE(calls.log.empty());
}

}  // namespace
}  // namespace glcave::replay

namespace glcave::replay {
namespace {

// Vertex arrays are per context, textures per share group: contexts 1 and 2 (unshared) both
// call their VAO and their texture 1; context 3 shares context 2's objects.
TEST_F(ReplayerTest, NamesPerContextAndShareGroup) {
  Stream s;
  auto ctx = [&](uint16_t id, std::initializer_list<uint32_t> f) {
    s.begin(id);
    for (uint32_t v : f) s.w().u32(v);
    s.end();
  };
  auto genVao = [&]() {
    s.begin(gl::k_glGenVertexArrays);
    s.w().u32(1);
    s.w().u32(4);
    s.w().u32(1);  // the master's name: 1 in every context
    s.end();
  };
  auto bindVao = [&]() {
    s.begin(gl::k_glBindVertexArray);
    s.w().u32(1);
    s.end();
  };
  auto genTex = [&]() {
    s.begin(gl::k_glGenTextures);
    s.w().u32(1);
    s.w().u32(4);
    s.w().u32(1);
    s.end();
  };
  auto bindTex = [&]() {
    s.begin(gl::k_glBindTexture);
    s.w().u32(0x0DE1);
    s.w().u32(1);
    s.end();
  };
  ctx(nd::kRecContextCreate, {1, 0});
  ctx(nd::kRecMakeCurrent, {1});
  genVao();
  genTex();
  ctx(nd::kRecContextCreate, {2, 0});
  ctx(nd::kRecMakeCurrent, {2});
  genVao();
  genTex();
  ctx(nd::kRecMakeCurrent, {1});
  bindVao();
  bindTex();
  ctx(nd::kRecContextCreate, {3, 2});
  ctx(nd::kRecMakeCurrent, {3});
  bindTex();  // context 2's texture
  ctx(nd::kRecMakeCurrent, {2});
  bindVao();
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  std::vector<std::string> binds;
  for (const auto& l : calls.log)
    if (l.rfind("glBind", 0) == 0) binds.push_back(l);
  std::vector<std::string> want = {"glBindVertexArray 300", "glBindTexture 3553 100",
                                   "glBindTexture 3553 101", "glBindVertexArray 301"};
  EXPECT_EQ(binds, want);
}

// glMultiDrawElements(BaseVertex) records as the shim writes them: the counts, the index
// pointers (u32 form, then offsets or each draw's client indices), drawcount, base vertices.
struct MultiDrawRecord {
  MultiDrawRecord(std::vector<int32_t> c, uint32_t f, std::vector<uint16_t> i,
                  std::vector<uint64_t> o, int32_t n, std::vector<int32_t> b = {}, bool bv = false)
      : counts(std::move(c)),
        form(f),
        indices(std::move(i)),
        offsets(std::move(o)),
        drawcount(n),
        bases(std::move(b)),
        base_vertex(bv) {}
  std::vector<int32_t> counts;
  uint32_t form;
  std::vector<uint16_t> indices;  // client form: every draw's, one after the other
  std::vector<uint64_t> offsets;  // offsets form
  int32_t drawcount;
  std::vector<int32_t> bases;  // BaseVertex only
  bool base_vertex;
  void write(Stream& s) const {
    s.begin(base_vertex ? gl::k_glMultiDrawElementsBaseVertex : gl::k_glMultiDrawElements);
    s.w().u32(0x0004);  // GL_TRIANGLES
    s.w().u32(static_cast<uint32_t>(counts.size() * 4));
    for (int32_t c : counts) s.w().u32(static_cast<uint32_t>(c));
    s.w().u32(0x1403);  // GL_UNSIGNED_SHORT
    bool client = form == nd::kMultiIndicesClient;
    s.w().u32(static_cast<uint32_t>(4 + (client ? indices.size() * 2 : offsets.size() * 8)));
    s.w().u32(form);
    if (client)
      for (uint16_t i : indices) s.w().u16(i);
    else
      for (uint64_t o : offsets) s.w().u64(o);
    s.w().u32(static_cast<uint32_t>(drawcount));
    if (base_vertex) {
      s.w().u32(static_cast<uint32_t>(bases.size() * 4));
      for (int32_t b : bases) s.w().u32(static_cast<uint32_t>(b));
    }
    s.end();
  }
};

TEST_F(ReplayerTest, MultiDrawElementsClientIndicesOffsetsAndBaseVertex) {
  Stream s;
  MultiDrawRecord client{{3, 2}, nd::kMultiIndicesClient, {4, 5, 6, 9, 8}, {}, 2};
  client.write(s);
  MultiDrawRecord offsets{{3, 6}, nd::kMultiIndicesOffsets, {}, {12, 0}, 2};
  offsets.write(s);
  MultiDrawRecord based{{1, 2}, nd::kMultiIndicesClient, {7, 1, 2}, {}, 2, {10, -1}, true};
  based.write(s);
  Stream z;  // drawcount 0, null arrays
  z.begin(gl::k_glMultiDrawElements);
  z.w().u32(4);
  z.w().u32(nd::kPtrNull);
  z.w().u32(0x1403);
  z.w().u32(nd::kPtrNull);
  z.w().u32(0);
  z.end();
  s.bytes.insert(s.bytes.end(), z.bytes.begin(), z.bytes.end());
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  std::vector<std::string> want = {
      "glMultiDrawElements 4 2 [4 5 6] [9 8]", "glMultiDrawElements 4 2 @12 @0",
      "glMultiDrawElementsBaseVertex 4 2 [7]+10 [1 2]+-1", "glMultiDrawElements 4 0"};
  EXPECT_EQ(calls.log, want);
}

// Bad multi-draw records: one clear error each, nothing called.
TEST_F(ReplayerTest, BadMultiDrawElements) {
  auto fails = [&](const MultiDrawRecord& r, const char* what) {
    Stream s;
    r.write(s);
    EXPECT_FALSE(replayer.replayFrame(3, s.bytes, &err)) << what;
    EXPECT_NE(err.find(what), std::string::npos) << err;
    EXPECT_NE(err.find("glMultiDrawElements"), std::string::npos) << err;
  };
  // drawcount past what the record carries: 3 draws, 2 counts.
  fails({{3, 2}, nd::kMultiIndicesClient, {4, 5, 6, 9, 8}, {}, 3},
        "count: 8 bytes do not match the size rule");
  // An index pointer array shorter than drawcount (offsets), and client indices shorter or
  // longer than the counts say.
  fails({{3, 3}, nd::kMultiIndicesOffsets, {}, {0}, 2},
        "indices: 1 element buffer offsets for drawcount 2");
  fails({{3, 3}, nd::kMultiIndicesClient, {1, 2, 3, 4}, {}, 2},
        "indices: 8 bytes of client indices end in draw 1 of 2");
  fails({{3}, nd::kMultiIndicesClient, {1, 2, 3, 4}, {}, 1},
        "indices: 2 bytes of client indices past the last draw's");
  fails({{3}, 7, {1, 2, 3}, {}, 1}, "indices: unknown form 7");
  fails({{1, 1}, nd::kMultiIndicesClient, {1, 2}, {}, 2, {5}, true},
        "basevertex: 4 bytes do not match the size rule");
  // Null index pointers with draws to make, and a form word missing.
  Stream n;
  n.begin(gl::k_glMultiDrawElements);
  n.w().u32(4);
  n.w().u32(4);
  n.w().u32(3);
  n.w().u32(0x1403);
  n.w().u32(nd::kPtrNull);
  n.w().u32(1);
  n.end();
  EXPECT_FALSE(replayer.replayFrame(3, n.bytes, &err));
  EXPECT_NE(err.find("indices (null or an offset where GL reads 1 index pointers)"),
            std::string::npos)
      << err;
  Stream w;
  w.begin(gl::k_glMultiDrawElements);
  w.w().u32(4);
  w.w().u32(4);
  w.w().u32(0);
  w.w().u32(0x1403);
  w.w().u32(2);
  w.w().u16(0);
  w.w().u32(1);
  w.end();
  EXPECT_FALSE(replayer.replayFrame(3, w.bytes, &err));
  EXPECT_NE(err.find("indices: 2 bytes, no form word"), std::string::npos) << err;
  EXPECT_TRUE(calls.log.empty());
}

// The *IndirectCount draws carry two offsets (commands, draw count): client memory for the
// commands is refused.
TEST_F(ReplayerTest, IndirectCountOffsets) {
  // The commands' offset, with no indirect buffer bound, would be read as a client address.
  Stream n;
  n.begin(gl::k_glMultiDrawElementsIndirectCount);
  n.w().u32(4);
  n.w().u32(0x1405);
  n.w().u32(nd::kPtrOffset);
  n.w().u64(20);
  n.w().u64(8);
  n.w().u32(3);
  n.w().u32(20);
  n.end();
  EXPECT_FALSE(replayer.replayFrame(1, n.bytes, &err));
  EXPECT_NE(err.find("indirect: offset 20 with no buffer bound"), std::string::npos) << err;
  EXPECT_TRUE(calls.log.empty());
  g_indirect_bound = 9;  // as on the master
  Stream s;
  s.begin(gl::k_glMultiDrawElementsIndirectCount);
  s.w().u32(4);
  s.w().u32(0x1405);  // GL_UNSIGNED_INT
  s.w().u32(nd::kPtrOffset);
  s.w().u64(20);
  s.w().u64(8);  // drawcount: an offset into the parameter buffer
  s.w().u32(3);
  s.w().u32(20);
  s.end();
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  ASSERT_EQ(calls.log.size(), 1u);
  EXPECT_EQ(calls.log[0], "glMultiDrawElementsIndirectCount 4 5125 20 8 3 20");
  Stream t;
  t.begin(gl::k_glMultiDrawElementsIndirectCount);
  t.w().u32(4);
  t.w().u32(0x1405);
  t.w().u32(4);
  t.w().u32(0);
  t.w().u64(8);
  t.w().u32(3);
  t.w().u32(20);
  t.end();
  EXPECT_FALSE(replayer.replayFrame(2, t.bytes, &err));
  EXPECT_NE(err.find("indirect (client memory is not carried yet)"), std::string::npos) << err;
  Stream u;  // the record ends inside maxdrawcount
  u.begin(gl::k_glMultiDrawElementsIndirectCount);
  u.w().u32(4);
  u.w().u32(0x1405);
  u.w().u32(nd::kPtrOffset);
  u.w().u64(20);
  u.w().u64(8);
  u.w().u16(3);
  u.end();
  EXPECT_FALSE(replayer.replayFrame(2, u.bytes, &err));
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  EXPECT_EQ(calls.log.size(), 1u);
}

// Indirect draws as the shim writes them: the commands an offset into the bound
// GL_DRAW_INDIRECT_BUFFER, or (no indirect buffer bound, compatibility profile) their bytes as
// GL reads them, `stride` apart. `words`: the commands' u32 words (bytes form), else `offset`.
struct IndirectRecord {
  uint16_t id;
  std::vector<uint32_t> words;
  bool bytes;
  uint64_t offset;
  int32_t drawcount;  // multi draws only (-1: a single draw)
  int32_t stride;
  void write(Stream& s) const {
    s.begin(id);
    s.w().u32(0x0004);                                               // GL_TRIANGLES
    if (id == gl::k_glMultiDrawElementsIndirect) s.w().u32(0x1405);  // GL_UNSIGNED_INT
    if (bytes) {
      s.w().u32(static_cast<uint32_t>(words.size() * 4));
      for (uint32_t w : words) s.w().u32(w);
    } else {
      s.w().u32(nd::kPtrOffset);
      s.w().u64(offset);
    }
    if (drawcount >= 0 || id != gl::k_glDrawArraysIndirect) {
      s.w().u32(static_cast<uint32_t>(drawcount));
      s.w().u32(static_cast<uint32_t>(stride));
    }
    s.end();
  }
};

TEST_F(ReplayerTest, IndirectClientCommandsAndOffsets) {
  Stream s;
  IndirectRecord one{gl::k_glDrawArraysIndirect, {3, 1, 5, 0}, true, 0, -1, 0};
  one.write(s);
  // Two arrays commands 24 bytes apart: 24 + 16 bytes, the padding carried.
  IndirectRecord two{
      gl::k_glMultiDrawArraysIndirect, {6, 2, 0, 0, 99, 99, 9, 1, 14, 0}, true, 0, 2, 24};
  two.write(s);
  // Two packed elements commands (20 bytes each).
  IndirectRecord el{
      gl::k_glMultiDrawElementsIndirect, {36, 1, 0, 5, 0, 18, 1, 36, 19, 0}, true, 0, 2, 0};
  el.write(s);
  IndirectRecord none{gl::k_glMultiDrawArraysIndirect, {}, true, 0, 0, 0};  // draws nothing
  none.write(s);
  ASSERT_TRUE(replayer.replayFrame(1, s.bytes, &err)) << err;
  std::vector<std::string> want = {"glDrawArraysIndirect 4 [3 1 5 0]",
                                   "glMultiDrawArraysIndirect 4 2 [6 2 0 0] [9 1 14 0]",
                                   "glMultiDrawElementsIndirect 4 5125 2 [36 1 0 5] [18 1 36 19]",
                                   "glMultiDrawArraysIndirect 4 0"};
  EXPECT_EQ(calls.log, want);
  // With an indirect buffer bound the records carry offsets.
  calls.log.clear();
  g_indirect_bound = 9;
  Stream t;
  IndirectRecord off{gl::k_glMultiDrawElementsIndirect, {}, false, 40, 3, 24};
  off.write(t);
  IndirectRecord off1{gl::k_glDrawArraysIndirect, {}, false, 16, -1, 0};
  off1.write(t);
  ASSERT_TRUE(replayer.replayFrame(2, t.bytes, &err)) << err;
  want = {"glMultiDrawElementsIndirect 4 5125 3 @40", "glDrawArraysIndirect 4 @16"};
  EXPECT_EQ(calls.log, want);
}

// Bad indirect records: one clear error each, nothing called.
TEST_F(ReplayerTest, BadIndirectCommands) {
  auto fails = [&](const IndirectRecord& r, const char* what) {
    Stream s;
    r.write(s);
    EXPECT_FALSE(replayer.replayFrame(3, s.bytes, &err)) << what;
    EXPECT_NE(err.find(what), std::string::npos) << err;
    EXPECT_NE(err.find(gl::kCommands[r.id].name), std::string::npos) << err;
  };
  // Fewer or more command bytes than drawcount and stride say.
  fails({gl::k_glMultiDrawArraysIndirect, {3, 1, 0, 0}, true, 0, 2, 0},
        "indirect: 16 bytes of commands, expected 32 for drawcount 2, stride 0");
  fails({gl::k_glMultiDrawElementsIndirect, {3, 1, 0, 0, 0, 0}, true, 0, 1, 24},
        "indirect: 24 bytes of commands, expected 20 for drawcount 1, stride 24");
  fails({gl::k_glDrawArraysIndirect, {3, 1, 0}, true, 0, -1, 0},
        "indirect: 12 bytes of commands, expected 16 for drawcount 1, stride 0");
  // A stride GL refuses, a negative drawcount: the shim never carries commands for them.
  fails({gl::k_glMultiDrawArraysIndirect, {3, 1, 0, 0, 3, 1, 0, 0}, true, 0, 2, 18},
        "indirect: commands carried for drawcount 2, stride 18");
  fails({gl::k_glMultiDrawArraysIndirect, {}, true, 0, -1, 0},
        "indirect: commands carried for drawcount -1, stride 0");
  // An offset (or null) where no indirect buffer is bound: GL would read client memory there.
  fails({gl::k_glDrawArraysIndirect, {}, false, 16, -1, 0},
        "indirect: an offset or null with no GL_DRAW_INDIRECT_BUFFER bound");
  // Commands carried while an indirect buffer is bound: GL would take the pointer as an offset.
  g_indirect_bound = 4;
  fails({gl::k_glMultiDrawArraysIndirect, {3, 1, 0, 0}, true, 0, 1, 0},
        "indirect: commands carried while a GL_DRAW_INDIRECT_BUFFER is bound");
  g_indirect_bound = 0;
  // The command bytes end past the record.
  Stream t;
  t.begin(gl::k_glDrawArraysIndirect);
  t.w().u32(4);
  t.w().u32(16);
  t.w().u32(3);
  t.w().u32(1);
  t.end();
  EXPECT_FALSE(replayer.replayFrame(3, t.bytes, &err));
  EXPECT_NE(err.find("indirect: truncated"), std::string::npos) << err;
  EXPECT_TRUE(calls.log.empty());
}

// A vertex array pointer that travels as an offset is used as one only while a buffer is
// bound: with none, GL would read the number as a client address. Null is an empty array.
TEST_F(ReplayerTest, AttribOffsetNeedsABoundBuffer) {
  auto record = [](uint64_t offset) {
    Stream s;
    s.begin(gl::k_glVertexAttribPointer);
    s.w().u32(1);       // index
    s.w().u32(3);       // size
    s.w().u32(0x1406);  // GL_FLOAT
    s.w().u8(0);
    s.w().u32(12);
    s.w().u32(nd::kPtrOffset);
    s.w().u64(offset);
    s.end();
    return s.bytes;
  };
  ASSERT_TRUE(replayer.replayFrame(1, record(48), &err)) << err;
  ASSERT_EQ(calls.log.size(), 1u);
  EXPECT_EQ(calls.log[0], "glVertexAttribPointer 1 3 5126 0 12 48");
  g_array_bound = 0;
  EXPECT_FALSE(replayer.replayFrame(2, record(0x7ffe1234), &err));
  EXPECT_NE(err.find("glVertexAttribPointer"), std::string::npos) << err;
  EXPECT_NE(err.find("pointer: offset 2147357236 with no buffer bound"), std::string::npos) << err;
  EXPECT_EQ(calls.log.size(), 1u) << "nothing called for the refused record";
  ASSERT_TRUE(replayer.replayFrame(3, record(0), &err)) << err;
  EXPECT_EQ(calls.log.size(), 2u);
}

// glCopyImageSubData's names are textures, or renderbuffers where their target is
// GL_RENDERBUFFER: each maps in its own kind (the master's 7 is texture 100 and renderbuffer
// 200 on this slave).
TEST_F(ReplayerTest, CopyImageSubDataMapsEachNameByItsTarget) {
  constexpr uint32_t kTexture2D = 0x0DE1, kRenderbuffer = 0x8D41;
  replayer.names().set(NameKind::k_texture, 7, 100);
  replayer.names().set(NameKind::k_renderbuffer, 7, 200);
  replayer.names().set(NameKind::k_texture, 8, 101);
  auto copy = [](uint32_t src, uint32_t src_target, uint32_t dst, uint32_t dst_target) {
    Stream s;
    s.begin(gl::k_glCopyImageSubData);
    s.w().u32(src);
    s.w().u32(src_target);
    for (int i = 0; i < 4; ++i) s.w().u32(0);  // level, x, y, z
    s.w().u32(dst);
    s.w().u32(dst_target);
    for (int i = 0; i < 4; ++i) s.w().u32(0);
    for (int i = 0; i < 3; ++i) s.w().u32(16);  // width, height, depth
    s.end();
    return s.bytes;
  };
  ASSERT_TRUE(replayer.replayFrame(1, copy(7, kRenderbuffer, 7, kTexture2D), &err)) << err;
  ASSERT_TRUE(replayer.replayFrame(2, copy(7, kTexture2D, 8, kTexture2D), &err)) << err;
  ASSERT_TRUE(replayer.replayFrame(3, copy(8, kTexture2D, 7, kRenderbuffer), &err)) << err;
  ASSERT_EQ(calls.log.size(), 3u);
  EXPECT_EQ(calls.log[0], "glCopyImageSubData 200 36161 100 3553");
  EXPECT_EQ(calls.log[1], "glCopyImageSubData 100 3553 101 3553");
  EXPECT_EQ(calls.log[2], "glCopyImageSubData 101 3553 200 36161");
}

// glGetQueryObject* into a query buffer: the query's id mapped, the offset passed on into
// this slave's bound GL_QUERY_BUFFER; refused where none is bound (GL would write to the
// offset as an address) or where bytes come instead of an offset.
TEST_F(ReplayerTest, QueryResultsGoIntoTheSlavesQueryBuffer) {
  constexpr uint32_t kQueryResult = 0x8866;
  replayer.names().set(NameKind::k_query, 3, 30);
  auto record = [](bool offset) {
    Stream s;
    s.begin(gl::k_glGetQueryObjectuiv);
    s.w().u32(3);
    s.w().u32(kQueryResult);
    if (offset) {
      s.w().u32(nd::kPtrOffset);
      s.w().u64(8);
    } else {
      s.w().u32(4);
      s.w().u32(0);
    }
    s.end();
    return s.bytes;
  };
  g_query_bound = 5;
  ASSERT_TRUE(replayer.replayFrame(1, record(true), &err)) << err;
  ASSERT_EQ(calls.log.size(), 1u);
  EXPECT_EQ(calls.log[0], "glGetQueryObjectuiv 30 34918 @8");
  EXPECT_FALSE(replayer.replayFrame(2, record(false), &err));
  EXPECT_NE(err.find("bytes where a query buffer offset belongs"), std::string::npos) << err;
  g_query_bound = 0;
  EXPECT_FALSE(replayer.replayFrame(3, record(true), &err));
  EXPECT_NE(err.find("params: offset 8 with no query buffer bound"), std::string::npos) << err;
  EXPECT_EQ(calls.log.size(), 1u) << "nothing called for the refused records";
}

}  // namespace
}  // namespace glcave::replay
