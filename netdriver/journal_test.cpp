// The state journal on hand-built command streams: what survives compaction and what goes.
#include "netdriver/journal.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "gl_model.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"

using namespace glcave;

namespace {

// Builds records in the stream's format, checking each against its command's kWire layout.
class Stream {
 public:
  Stream& cmd(const char* name) {
    finish();
    id_ = gl::commandId(name);
    EXPECT_NE(id_, 0) << name;
    layout_ = id_ ? gl::kWire[id_].params : "";
    done_.clear();
    start_ = buf_.size();
    ByteWriter w(buf_);
    w.u16(id_);
    w.u16(0);
    w.u32(0);
    return *this;
  }
  Stream& special(uint16_t id, std::initializer_list<uint32_t> fields) {
    finish();
    ByteWriter w(buf_);
    w.u16(id);
    w.u16(0);
    w.u32(static_cast<uint32_t>(fields.size() * 4));
    for (uint32_t f : fields) w.u32(f);
    return *this;
  }
  Stream& b(uint8_t v) {
    return put('b', [&](ByteWriter& w) { w.u8(v); });
  }
  Stream& i(uint32_t v) {
    return put('i', [&](ByteWriter& w) { w.u32(v); });
  }
  Stream& r(uint32_t v) {
    return put('r', [&](ByteWriter& w) { w.u32(v); });
  }
  Stream& f(float v) {
    return put('f', [&](ByteWriter& w) { w.f32(v); });
  }
  Stream& q(uint64_t v) {
    return put('q', [&](ByteWriter& w) { w.u64(v); });
  }
  Stream& p(const std::vector<uint8_t>& bytes) {
    return put('p', [&](ByteWriter& w) {
      w.u32(static_cast<uint32_t>(bytes.size()));
      w.bytes(bytes);
    });
  }
  Stream& names(std::initializer_list<uint32_t> n) {
    std::vector<uint8_t> b;
    ByteWriter w(b);
    for (uint32_t x : n) w.u32(x);
    return p(b);
  }
  Stream& str(const std::string& s) {
    return put('s', [&](ByteWriter& w) {
      w.u32(static_cast<uint32_t>(s.size()));
      w.bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()));
    });
  }
  std::vector<uint8_t> take() {
    finish();
    return std::move(buf_);
  }

 private:
  template <class F>
  Stream& put(char kind, F&& write) {
    EXPECT_LT(done_.size(), layout_.size()) << gl::kCommands[id_].name << ": too many fields";
    if (done_.size() < layout_.size()) {
      EXPECT_EQ(layout_[done_.size()], kind)
          << gl::kCommands[id_].name << " field " << done_.size();
    }
    done_ += kind;
    ByteWriter w(buf_);
    write(w);
    return *this;
  }
  void finish() {
    if (id_) {
      EXPECT_EQ(done_, layout_) << gl::kCommands[id_].name;
      ByteWriter(buf_).patchU32(start_ + 4, static_cast<uint32_t>(buf_.size() - start_ - 8));
    }
    id_ = 0;
  }
  std::vector<uint8_t> buf_;
  uint16_t id_ = 0;
  std::string layout_, done_;
  size_t start_ = 0;
};

// The command names of a snapshot's records, with the first u32 field for GL commands.
std::vector<std::string> listing(const std::vector<uint8_t>& recs) {
  std::vector<std::string> out;
  size_t pos = 0;
  while (pos + 8 <= recs.size()) {
    ByteReader h(std::span<const uint8_t>(recs.data() + pos, 8));
    uint16_t id = h.u16();
    h.u16();
    uint32_t len = h.u32();
    std::string s;
    if (id == nd::kRecMakeCurrent)
      s = "MakeCurrent";
    else if (id == nd::kRecContextCreate)
      s = "ContextCreate";
    else if (id == nd::kRecDrawableSize)
      s = "DrawableSize";
    else if (id >= 1 && id <= gl::kCommandCount)
      s = gl::kCommands[id].name;
    else
      s = "?" + std::to_string(id);
    out.push_back(s);
    pos += 8 + len;
  }
  return out;
}
size_t count(const std::vector<std::string>& l, const std::string& name) {
  size_t n = 0;
  for (const auto& s : l) n += s == name;
  return n;
}

constexpr uint32_t kTex2D = 0x0DE1, kRGBA = 0x1908, kUByte = 0x1401, kMinFilter = 0x2801;

Stream& start(Stream& s) {
  return s.special(nd::kRecContextCreate, {1, 0}).special(nd::kRecMakeCurrent, {1});
}
Stream& texImage(Stream& s, uint32_t level, uint8_t fill) {
  return s.cmd("glTexImage2D")
      .i(kTex2D)
      .i(level)
      .i(kRGBA)
      .i(1)
      .i(1)
      .i(0)
      .i(kRGBA)
      .i(kUByte)
      .p({fill, fill, fill, fill});
}

// The render target of `target` named `name` among `targets`, or null.
const journal::Journal::RenderTarget* findTarget(
    const std::vector<journal::Journal::RenderTarget>& targets, uint32_t target, uint32_t name) {
  for (const auto& t : targets)
    if (t.target == target && t.name == name) return &t;
  return nullptr;
}

}  // namespace

TEST(Journal, KeepsOnlyTheLastUploadAndTheBindingsItNeeds) {
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(2).names({5, 6});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  texImage(s, 0, 2);  // supersedes the first upload of texture 5
  s.cmd("glTexParameteri").i(kTex2D).i(kMinFilter).i(0x2600);
  s.cmd("glBindTexture").i(kTex2D).i(6);
  texImage(s, 0, 3);
  s.cmd("glBindTexture").i(kTex2D).i(5);  // the final binding
  journal::Journal j;
  std::string err;
  ASSERT_TRUE(j.add(s.take(), &err)) << err;
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glTexImage2D"), 2u);   // one per texture
  EXPECT_EQ(count(l, "glBindTexture"), 3u);  // 5 for its upload, 6 for its upload, 5 at the end
  EXPECT_EQ(count(l, "glTexParameteri"), 1u);
  EXPECT_EQ(count(l, "glGenTextures"), 1u);
  EXPECT_EQ(l.back(), "glBindTexture");
}

TEST(Journal, DeletedObjectsLeaveNoTrace) {
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  s.cmd("glDeleteTextures").i(1).names({5});
  s.cmd("glGenBuffers").i(1).names({3});
  s.cmd("glBindBuffer").i(0x8892).i(3);
  s.cmd("glBufferData").i(0x8892).q(4).p({1, 2, 3, 4}).i(0x88E4);
  s.cmd("glDeleteBuffers").i(1).names({3});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glTexImage2D"), 0u);
  EXPECT_EQ(count(l, "glBindTexture"), 0u);
  EXPECT_EQ(count(l, "glGenTextures"), 0u);
  EXPECT_EQ(count(l, "glDeleteTextures"), 0u);
  EXPECT_EQ(count(l, "glBufferData"), 0u);
  EXPECT_EQ(count(l, "glBindBuffer"), 0u);
  EXPECT_EQ(j.stats().live_objects, 0u);
}

TEST(Journal, ContextStateKeepsTheLastValuePerKey) {
  Stream s;
  start(s);
  s.cmd("glEnable").i(0x0B71);   // depth test
  s.cmd("glDisable").i(0x0B71);  // the last word on depth test
  s.cmd("glEnable").i(0x0BE2);   // blend: another key
  s.cmd("glClearColor").f(1).f(0).f(0).f(1);
  s.cmd("glClearColor").f(0).f(1).f(0).f(1);
  s.cmd("glBlendFunc").i(1).i(0);
  s.cmd("glBlendFuncSeparate").i(0x0302).i(0x0303).i(1).i(0);  // same state as glBlendFunc
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glEnable"), 1u);
  EXPECT_EQ(count(l, "glDisable"), 1u);
  EXPECT_EQ(count(l, "glClearColor"), 1u);
  EXPECT_EQ(count(l, "glBlendFunc"), 0u);
  EXPECT_EQ(count(l, "glBlendFuncSeparate"), 1u);
}

// Viewport arrays (glViewportArrayv, glScissorArrayv, glDepthRangeArrayv) set the indices
// first .. first + count - 1: the last call of each range is kept, so a program setting them
// every frame leaves the journal as it was.
TEST(Journal, ViewportArraysKeepTheLastCallPerRangeOfIndices) {
  Stream s;
  start(s);
  const std::vector<uint8_t> four(4 * 4 * 4, 0), one(4 * 4, 0), depth(2 * 8, 0);
  for (int frame = 0; frame < 10; ++frame) {
    s.cmd("glViewportArrayv").i(0).i(4).p(four);
    s.cmd("glViewportArrayv").i(2).i(1).p(one);  // another range: kept beside it
    s.cmd("glScissorArrayv").i(0).i(4).p(four);
    s.cmd("glDepthRangeArrayv").i(1).i(1).p(depth);
  }
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glViewportArrayv"), 2u);
  EXPECT_EQ(count(l, "glScissorArrayv"), 1u);
  EXPECT_EQ(count(l, "glDepthRangeArrayv"), 1u);
}

TEST(Journal, AShaderDeletedWhileAttachedStaysWithItsProgram) {
  Stream s;
  start(s);
  s.cmd("glCreateShader").i(0x8B31).r(7);
  s.cmd("glShaderSource").i(7).i(1).str("void main(){}");
  s.cmd("glCompileShader").i(7);
  s.cmd("glCreateProgram").r(9);
  s.cmd("glAttachShader").i(9).i(7);
  s.cmd("glLinkProgram").i(9);
  s.cmd("glDetachShader").i(9).i(7);  // after the link: the program keeps working
  s.cmd("glDeleteShader").i(7);
  s.cmd("glUseProgram").i(9);
  s.cmd("glUniform1f").i(0).f(1);
  s.cmd("glUniform1f").i(0).f(2);  // supersedes the first
  // A second program made and thrown away.
  s.cmd("glCreateShader").i(0x8B30).r(8);
  s.cmd("glShaderSource").i(8).i(1).str("void main(){}");
  s.cmd("glCompileShader").i(8);
  s.cmd("glCreateProgram").r(10);
  s.cmd("glAttachShader").i(10).i(8);
  s.cmd("glLinkProgram").i(10);
  s.cmd("glDeleteProgram").i(10);
  s.cmd("glDeleteShader").i(8);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCreateShader"), 1u);
  EXPECT_EQ(count(l, "glShaderSource"), 1u);
  EXPECT_EQ(count(l, "glCompileShader"), 1u);
  EXPECT_EQ(count(l, "glCreateProgram"), 1u);
  EXPECT_EQ(count(l, "glAttachShader"), 1u);
  EXPECT_EQ(count(l, "glLinkProgram"), 1u);
  EXPECT_EQ(count(l, "glDetachShader"), 1u);
  EXPECT_EQ(count(l, "glDeleteShader"), 1u);  // shader 7's: its creation was kept
  EXPECT_EQ(count(l, "glDeleteProgram"), 0u);
  EXPECT_EQ(count(l, "glUniform1f"), 1u);
  EXPECT_EQ(count(l, "glUseProgram"), 1u);
}

TEST(Journal, MatrixPushPopPairsGoUnlessSomethingInsideIsKept) {
  Stream s;
  start(s);
  s.cmd("glMatrixMode").i(0x1700);
  s.cmd("glLoadIdentity");
  s.cmd("glTranslatef").f(0).f(0).f(-40);
  // A frame's drawing: push, move, (draw), pop.
  s.cmd("glPushMatrix");
  s.cmd("glRotatef").f(10).f(1).f(0).f(0);
  s.cmd("glPopMatrix");
  // Inside this pair a light position is set through the moved matrix: the pair stays.
  s.cmd("glPushMatrix");
  s.cmd("glTranslatef").f(1).f(2).f(3);
  s.cmd("glLightfv").i(0x4000).i(0x1203).p(std::vector<uint8_t>(16, 0));
  s.cmd("glPopMatrix");
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glRotatef"), 0u);
  EXPECT_EQ(count(l, "glPushMatrix"), 1u);
  EXPECT_EQ(count(l, "glPopMatrix"), 1u);
  EXPECT_EQ(count(l, "glTranslatef"), 2u);
  EXPECT_EQ(count(l, "glLightfv"), 1u);
  EXPECT_EQ(count(l, "glLoadIdentity"), 1u);
}

// glPopAttrib puts back only what its mask holds: an enable under GL_ENABLE_BIT, a light
// under GL_LIGHTING_BIT; a texture enable under a lighting-only mask, a matrix and a buffer
// binding last past the pop, so they are the state a late joiner needs.
TEST(Journal, PopAttribRestoresOnlyWhatItsMaskHolds) {
  Stream s;
  start(s);
  s.cmd("glMatrixMode").i(0x1700);
  s.cmd("glLoadIdentity");
  s.cmd("glPushAttrib").i(0x40);  // GL_LIGHTING_BIT
  s.cmd("glEnable").i(0x0DE1);    // GL_TEXTURE_2D: not a lighting state, it lasts
  s.cmd("glLightfv").i(0x4000).i(0x1201).p(std::vector<uint8_t>(16, 0));  // restored
  s.cmd("glTranslatef").f(0).f(0).f(-5);  // matrices are no attribute group: it lasts
  s.cmd("glPopAttrib");
  s.cmd("glPushAttrib").i(0x2000);  // GL_ENABLE_BIT
  s.cmd("glEnable").i(0x0B71);      // depth test: restored by the pop
  s.cmd("glPopAttrib");
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glEnable"), 1u) << "the texture enable lasts, the depth test does not";
  EXPECT_EQ(count(l, "glTranslatef"), 1u);
  EXPECT_EQ(count(l, "glLightfv"), 0u);
  EXPECT_EQ(count(l, "glPushAttrib"), 0u);
  EXPECT_EQ(count(l, "glPopAttrib"), 0u);
}

// Calling a list sets the state its body sets: the last call stays in the journal when that
// state is its last word (a later explicit setting takes over); a list that changes matrices
// is not replayed by its call (documented).
TEST(Journal, ACalledListsStateIsRebuilt) {
  Stream s;
  start(s);
  s.cmd("glNewList").i(1).i(0x1300);  // GL_COMPILE
  s.cmd("glShadeModel").i(0x1D00);    // GL_FLAT
  s.cmd("glEnable").i(0x0B50);        // lighting
  s.cmd("glBegin").i(4);
  s.cmd("glNormal3f").f(0).f(0).f(1);
  s.cmd("glVertex3f").f(0).f(0).f(0);
  s.cmd("glEnd");
  s.cmd("glEndList");
  s.cmd("glShadeModel").i(0x1D01);  // GL_SMOOTH, before the call: the call's flat wins
  s.cmd("glCallList").i(1);
  {
    journal::Journal j;
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(1);
    auto l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glCallList"), 1u);
    EXPECT_EQ(count(l, "glNewList"), 1u);
  }
  Stream t;
  start(t);
  t.cmd("glNewList").i(1).i(0x1300);
  t.cmd("glShadeModel").i(0x1D00);
  t.cmd("glEndList");
  t.cmd("glCallList").i(1);
  t.cmd("glShadeModel").i(0x1D01);  // after the call: it has the last word
  journal::Journal j;
  ASSERT_TRUE(j.add(t.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCallList"), 0u);
  EXPECT_EQ(count(l, "glShadeModel"), 2u);  // the list's (compiled) and the last one
}

TEST(Journal, ACalledListsListsStateIsRebuiltToo) {
  // glCallLists(n, type, lists): each list is glListBase + an element of lists.
  auto lists = [](Stream& s) {
    for (uint32_t l : {10u, 11u, 12u}) {
      s.cmd("glNewList").i(l).i(0x1300);
      if (l == 11) s.cmd("glShadeModel").i(0x1D00);  // list 11 sets state
      if (l == 12) s.cmd("glEnable").i(0x0B50);      // list 12 too
      s.cmd("glBegin").i(4);
      s.cmd("glVertex3f").f(0).f(0).f(0);
      s.cmd("glEnd");
      s.cmd("glEndList");
    }
  };
  {
    Stream s;
    start(s);
    lists(s);
    s.cmd("glListBase").i(10);
    s.cmd("glShadeModel").i(0x1D01);                   // before the call: the call's flat wins
    s.cmd("glCallLists").i(3).i(0x1401).p({0, 1, 2});  // UNSIGNED_BYTE: lists 10, 11, 12
    s.cmd("glListBase").i(0);  // after it: the call still needs the base it ran with
    journal::Journal j;
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(1);
    auto l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glCallLists"), 1u);
    EXPECT_EQ(count(l, "glListBase"), 2u);
    EXPECT_EQ(count(l, "glNewList"), 3u);     // every live list keeps its body
    EXPECT_EQ(count(l, "glShadeModel"), 1u);  // the list's; the smooth one is overwritten
  }
  {
    // 2_BYTES from base 0 names list 11 (0x00, 0x0B); the shade model is set again after it.
    Stream s;
    start(s);
    lists(s);
    s.cmd("glCallLists").i(1).i(0x1407).p({0, 11});
    s.cmd("glShadeModel").i(0x1D01);
    journal::Journal j;
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(1);
    auto l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glCallLists"), 0u);
  }
  {
    // A list that changes a matrix: the call stays, its translation is the last word.
    Stream s;
    start(s);
    s.cmd("glNewList").i(20).i(0x1300);
    s.cmd("glShadeModel").i(0x1D00);
    s.cmd("glTranslatef").f(1).f(0).f(0);
    s.cmd("glEndList");
    s.cmd("glCallLists").i(1).i(0x1405).p({20, 0, 0, 0});  // UNSIGNED_INT
    journal::Journal j;
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(1);
    EXPECT_EQ(count(listing(j.snapshot()), "glCallLists"), 1u);
  }
}

TEST(Journal, ACalledListsLightPositionKeepsTheMatrixItWasCalledWith) {
  // glLightfv(GL_POSITION) in a list is transformed by the modelview matrix at the call.
  Stream s;
  start(s);
  s.cmd("glNewList").i(1).i(0x1300);
  s.cmd("glLightfv").i(0x4000).i(0x1203).p({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80, 0x3F, 0, 0, 0, 0});
  s.cmd("glEndList");
  s.cmd("glLoadIdentity");
  s.cmd("glTranslatef").f(1).f(0).f(0);
  s.cmd("glCallList").i(1);
  s.cmd("glLoadIdentity");  // the matrix changes after the call: the light stays where it was
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCallList"), 1u);
  EXPECT_EQ(count(l, "glTranslatef"), 1u);
  EXPECT_EQ(count(l, "glLoadIdentity"), 2u);
}

TEST(Journal, ACalledListsTextureUnitStateIsTheUnitActiveAtTheCall) {
  auto body = [](Stream& s) {
    s.cmd("glNewList").i(1).i(0x1300);
    s.cmd("glEnable").i(kTex2D);
    s.cmd("glTexEnvi").i(0x2300).i(0x2200).i(0x2100);  // TEXTURE_ENV_MODE MODULATE
    s.cmd("glEndList");
  };
  {
    Stream s;
    start(s);
    body(s);
    s.cmd("glActiveTexture").i(0x84C1);  // unit 1
    s.cmd("glCallList").i(1);
    s.cmd("glActiveTexture").i(0x84C0);
    s.cmd("glDisable").i(kTex2D);  // unit 0's: unit 1's enable is still the call's
    journal::Journal j;
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(1);
    auto l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glCallList"), 1u);
    EXPECT_EQ(count(l, "glActiveTexture"), 2u);  // unit 1 for the call, then the last one
  }
  Stream s;
  start(s);
  body(s);
  s.cmd("glActiveTexture").i(0x84C1);
  s.cmd("glCallList").i(1);
  s.cmd("glDisable").i(kTex2D);  // both of unit 1's states set again after the call
  s.cmd("glTexEnvi").i(0x2300).i(0x2200).i(0x1E01);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  EXPECT_EQ(count(listing(j.snapshot()), "glCallList"), 0u);
}

TEST(Journal, ListBaseKeepsOnlyItsLastValue) {
  Stream s;
  start(s);
  for (uint32_t b = 1; b <= 50; ++b) s.cmd("glListBase").i(b);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  EXPECT_EQ(count(listing(j.snapshot()), "glListBase"), 1u);
  EXPECT_EQ(j.stats().unclassified, 0u);
}

TEST(Journal, RenderTargetsListRenderbuffers3DArraysLevelsAndDsaStorage) {
  constexpr uint32_t kFb = 0x8D40, kRb = 0x8D41, kColor0 = 0x8CE0, kDepthAtt = 0x8D00;
  Stream s;
  start(s);
  s.cmd("glGenFramebuffers").i(1).names({1});
  s.cmd("glBindFramebuffer").i(kFb).i(1);
  // A colour renderbuffer (multisampled) and a depth one, attached.
  s.cmd("glGenRenderbuffers").i(2).names({1, 2});
  s.cmd("glBindRenderbuffer").i(kRb).i(1);
  s.cmd("glRenderbufferStorageMultisample").i(kRb).i(4).i(0x8058).i(32).i(16);
  s.cmd("glFramebufferRenderbuffer").i(kFb).i(kColor0).i(kRb).i(1);
  s.cmd("glNamedRenderbufferStorage").i(2).i(0x81A6).i(32).i(16);  // DEPTH_COMPONENT24
  s.cmd("glFramebufferRenderbuffer").i(kFb).i(kDepthAtt).i(kRb).i(2);
  // A renderbuffer never attached: not listed.
  s.cmd("glGenRenderbuffers").i(1).names({3});
  s.cmd("glBindRenderbuffer").i(kRb).i(3);
  s.cmd("glRenderbufferStorage").i(kRb).i(0x8058).i(8).i(8);
  // A 3D texture (glTexImage3D), a cube-map array (glTexStorage3D, 3 levels) and a DSA
  // 2D texture with 4 levels (glCreateTextures + glTextureStorage2D), each attached.
  s.cmd("glGenTextures").i(2).names({5, 6});
  s.cmd("glBindTexture").i(0x806F).i(5);
  s.cmd("glTexImage3D").i(0x806F).i(0).i(0x8058).i(8).i(8).i(4).i(0).i(kRGBA).i(kUByte).p({});
  s.cmd("glTexImage3D").i(0x806F).i(1).i(0x8058).i(4).i(4).i(2).i(0).i(kRGBA).i(kUByte).p({});
  s.cmd("glFramebufferTexture3D").i(kFb).i(kColor0).i(0x806F).i(5).i(0).i(2);
  s.cmd("glBindTexture").i(0x9009).i(6);
  s.cmd("glTexStorage3D").i(0x9009).i(3).i(0x881A).i(16).i(16).i(12);
  s.cmd("glFramebufferTextureLayer").i(kFb).i(kColor0).i(6).i(1).i(7);
  s.cmd("glCreateTextures").i(kTex2D).i(1).names({7});
  s.cmd("glTextureStorage2D").i(7).i(4).i(0x8058).i(16).i(16);
  s.cmd("glNamedFramebufferTexture").i(1).i(kColor0).i(7).i(2);
  // A multisample texture (glTexStorage2DMultisample: target, samples, ifmt, w, h, fixed).
  s.cmd("glBindTexture").i(0x9100).i(6 + 2);
  s.cmd("glTexStorage2DMultisample").i(0x9100).i(4).i(0x8058).i(16).i(8).b(1);
  s.cmd("glFramebufferTexture2D").i(kFb).i(kColor0).i(0x9100).i(8).i(0);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  auto find = [&](uint32_t target, uint32_t name) { return findTarget(targets, target, name); };
  ASSERT_EQ(targets.size(), 6u);
  const auto* mstex = find(0x9100, 8);
  ASSERT_TRUE(mstex);
  EXPECT_EQ(mstex->samples, 4u);
  EXPECT_EQ(mstex->height, 8u);
  const auto* ms = find(kRb, 1);
  ASSERT_TRUE(ms);
  EXPECT_EQ(ms->samples, 4u);
  EXPECT_EQ(ms->width, 32u);
  EXPECT_EQ(ms->format, kRGBA);
  const auto* depth = find(kRb, 2);
  ASSERT_TRUE(depth);
  EXPECT_EQ(depth->format, 0x1902u);  // DEPTH_COMPONENT, read as UNSIGNED_INT
  EXPECT_EQ(depth->type, 0x1405u);
  EXPECT_FALSE(find(kRb, 3));
  const auto* vol = find(0x806F, 5);
  ASSERT_TRUE(vol);
  EXPECT_EQ(vol->depth, 4u);
  EXPECT_EQ(vol->levels, 2u);
  const auto* cubes = find(0x9009, 6);
  ASSERT_TRUE(cubes);
  EXPECT_EQ(cubes->levels, 3u);
  EXPECT_EQ(cubes->depth, 12u);
  EXPECT_EQ(cubes->type, 0x140Bu);  // RGBA16F: half floats
  const auto* dsa = find(kTex2D, 7);
  ASSERT_TRUE(dsa);
  EXPECT_EQ(dsa->levels, 4u);
  EXPECT_EQ(dsa->internal_format, 0x8058u);
}

TEST(Journal, DisplayListsKeepTheirBodyUntilDeleted) {
  Stream s;
  start(s);
  s.cmd("glGenLists").i(2).r(1);
  s.cmd("glNewList").i(1).i(0x1300);
  s.cmd("glShadeModel").i(0x1D00);
  s.cmd("glBegin").i(4);
  s.cmd("glVertex3f").f(0).f(0).f(0);
  s.cmd("glEnd");
  s.cmd("glEndList");
  s.cmd("glNewList").i(2).i(0x1300);
  s.cmd("glShadeModel").i(0x1D01);
  s.cmd("glEndList");
  s.cmd("glDeleteLists").i(2).i(1);  // list 2 only
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glNewList"), 1u);
  EXPECT_EQ(count(l, "glEndList"), 1u);
  EXPECT_EQ(count(l, "glVertex3f"), 1u);  // inside list 1: part of its body
  EXPECT_EQ(count(l, "glShadeModel"), 1u);
  EXPECT_EQ(count(l, "glDeleteLists"), 0u);
}

TEST(Journal, VertexArrayStateFollowsTheVaoAndItsBuffers) {
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(2).names({1, 2});
  s.cmd("glGenVertexArrays").i(1).names({4});
  s.cmd("glBindVertexArray").i(4);
  s.cmd("glBindBuffer").i(0x8892).i(1);
  s.cmd("glBufferData").i(0x8892).q(4).p({1, 2, 3, 4}).i(0x88E4);
  s.cmd("glVertexAttribPointer").i(0).i(3).i(0x1406).b(0).i(12).p({});
  s.cmd("glEnableVertexAttribArray").i(0);
  s.cmd("glBindBuffer").i(0x8893).i(2);  // element buffer: VAO state
  s.cmd("glBufferData").i(0x8893).q(4).p({0, 1, 2, 0}).i(0x88E4);
  s.cmd("glBindVertexArray").i(0);
  s.cmd("glBindBuffer").i(0x8892).i(0);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glBufferData"), 2u);
  EXPECT_EQ(count(l, "glVertexAttribPointer"), 1u);
  EXPECT_EQ(count(l, "glEnableVertexAttribArray"), 1u);
  // array buffer 1 for its data and the pointer, element buffer 2, array buffer 0 at the end
  EXPECT_EQ(count(l, "glBindBuffer"), 3u);
  EXPECT_EQ(count(l, "glBindVertexArray"), 2u);
}

TEST(Journal, ABufferDeletedWhileAVaoPointsAtItKeepsItsContents) {
  // glDeleteBuffers drops the name, but a vertex array that is not bound keeps the storage
  // (GL detaches a deleted buffer only from the current context's bindings and the bound
  // vertex array): every write of it stays, its data written after the pointer included,
  // until the vertex array lets it go.
  constexpr uint32_t kArray = 0x8892, kElement = 0x8893;
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(3).names({1, 2, 3});
  s.cmd("glGenVertexArrays").i(1).names({4});
  s.cmd("glBindVertexArray").i(4);
  s.cmd("glBindBuffer").i(kArray).i(1);
  s.cmd("glVertexAttribPointer").i(0).i(3).i(0x1406).b(0).i(12).p({});
  s.cmd("glBufferData").i(kArray).q(4).p({1, 2, 3, 4}).i(0x88E4);  // after the pointer
  s.cmd("glBufferSubData").i(kArray).q(0).q(2).p({9, 9});
  s.cmd("glBindVertexBuffer").i(1).i(3).q(0).i(16);
  s.cmd("glBindBuffer").i(kArray).i(3);
  s.cmd("glBufferData").i(kArray).q(4).p({5, 6, 7, 8}).i(0x88E4);
  s.cmd("glBindBuffer").i(kElement).i(2);
  s.cmd("glBufferData").i(kElement).q(4).p({0, 1, 2, 0}).i(0x88E4);
  s.cmd("glBindVertexArray").i(0);
  s.cmd("glBindBuffer").i(kArray).i(0);
  s.cmd("glDeleteBuffers").i(3).names({1, 2, 3});
  const auto recs = s.take();
  for (bool fast : {true, false}) {
    journal::Journal j;
    j.setFastPaths(fast);
    ASSERT_TRUE(j.add(recs));
    j.endFrame(1);
    auto l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glBufferData"), 3u) << fast;
    EXPECT_EQ(count(l, "glBufferSubData"), 1u) << fast;
    EXPECT_EQ(count(l, "glDeleteBuffers"), 1u) << fast;
    EXPECT_EQ(count(l, "glBindVertexBuffer"), 1u) << fast;
    EXPECT_EQ(j.stats().live_objects, 4u) << fast;  // the VAO and the three buffers it holds
    // Re-pointing attribute 0 lets buffer 1 go; deleting the vertex array the others.
    Stream t;
    t.cmd("glGenBuffers").i(1).names({1});  // the name again: a new buffer
    t.cmd("glBindVertexArray").i(4);
    t.cmd("glBindBuffer").i(kArray).i(1);
    t.cmd("glBufferData").i(kArray).q(2).p({7, 7}).i(0x88E4);
    t.cmd("glVertexAttribPointer").i(0).i(3).i(0x1406).b(0).i(12).p({});
    ASSERT_TRUE(j.add(t.take()));
    j.endFrame(2);
    l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glBufferData"), 3u) << fast;  // buffers 2, 3 and the new 1
    EXPECT_EQ(count(l, "glBufferSubData"), 0u) << fast;
    // The deletion replays with the vertex array unbound (bound, it would let them go):
    // bind 4 for its set-up, 0 before the deletion, 4 at the end.
    EXPECT_EQ(count(l, "glBindVertexArray"), 3u) << fast;
    EXPECT_EQ(count(l, "glDeleteBuffers"), 1u) << fast;
    EXPECT_EQ(j.stats().live_objects, 4u) << fast;
    Stream u;
    u.cmd("glBindVertexArray").i(0);
    u.cmd("glDeleteVertexArrays").i(1).names({4});
    ASSERT_TRUE(j.add(u.take()));
    j.endFrame(3);
    l = listing(j.snapshot());
    EXPECT_EQ(count(l, "glBufferData"), 1u) << fast;  // the new buffer 1 only
    EXPECT_EQ(count(l, "glDeleteBuffers"), 0u) << fast;
    EXPECT_EQ(j.stats().live_objects, 1u) << fast;
  }
}

TEST(Journal, ABufferDeletedWhileItsVaoIsBoundIsDetachedAndGoes) {
  // Deleted while the vertex array pointing at it is the bound one: GL detaches it there, so
  // nothing holds it and its records go.
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(1).names({1});
  s.cmd("glGenVertexArrays").i(1).names({4});
  s.cmd("glBindVertexArray").i(4);
  s.cmd("glBindBuffer").i(0x8892).i(1);
  s.cmd("glBufferData").i(0x8892).q(4).p({1, 2, 3, 4}).i(0x88E4);
  s.cmd("glVertexAttribPointer").i(0).i(3).i(0x1406).b(0).i(12).p({});
  s.cmd("glDeleteBuffers").i(1).names({1});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  EXPECT_EQ(j.stats().live_objects, 1u);  // the VAO
}

TEST(Journal, SizeStaysBoundedWhileObjectsComeAndGo) {
  journal::Journal j;
  size_t after100 = 0;
  for (uint64_t frame = 1; frame <= 2000; ++frame) {
    Stream s;
    if (frame == 1) start(s);
    s.special(nd::kRecDrawableSize, {64, 64});
    // One texture and one buffer that live for the frame, one texture kept for 10 frames.
    uint32_t name = static_cast<uint32_t>(frame % 10) + 1;
    if (frame > 10) s.cmd("glDeleteTextures").i(1).names({name});
    s.cmd("glGenTextures").i(1).names({name});
    s.cmd("glBindTexture").i(kTex2D).i(name);
    texImage(s, 0, static_cast<uint8_t>(frame));
    s.cmd("glGenBuffers").i(1).names({100});
    s.cmd("glBindBuffer").i(0x8892).i(100);
    s.cmd("glBufferData").i(0x8892).q(4).p({1, 2, 3, 4}).i(0x88E4);
    s.cmd("glDeleteBuffers").i(1).names({100});
    s.cmd("glClearColor").f(0).f(0).f(static_cast<float>(frame)).f(1);
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(frame);
    if (frame == 100) {
      j.compact();
      after100 = j.stats().bytes;
    }
  }
  j.compact();
  auto st = j.stats();
  EXPECT_EQ(st.bytes, after100);  // the same live state: 10 textures, one clear colour
  EXPECT_EQ(st.live_objects, 10u);
  EXPECT_GT(st.bytes_added, 50 * st.bytes);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glTexImage2D"), 10u);
  EXPECT_EQ(count(l, "glBufferData"), 0u);
  EXPECT_EQ(count(l, "glClearColor"), 1u);
}

TEST(Journal, MalformedRecordsAreRefusedWithWhere) {
  journal::Journal j;
  std::string err;
  std::vector<uint8_t> cut = {1, 0, 0, 0, 200, 0, 0, 0, 1, 2};
  EXPECT_FALSE(j.add(cut, &err));
  EXPECT_NE(err.find("past the end"), std::string::npos) << err;
  Stream s;
  s.cmd("glEnable").i(0x0B71);
  auto ok = s.take();
  ok.resize(ok.size() - 2);  // the body shorter than its one field
  ByteWriter(ok).patchU32(4, 2);
  err.clear();
  EXPECT_FALSE(j.add(ok, &err));
  EXPECT_NE(err.find("glEnable"), std::string::npos) << err;
}

TEST(Journal, ProgramsRebuiltWhileInUseDoNotAccumulate) {
  journal::Journal j;
  uint32_t name = 1;
  for (int round = 0; round < 50; ++round) {
    Stream s;
    if (round == 0) start(s);
    uint32_t vs = name++, fs = name++, prog = name++;
    if (round > 0) s.cmd("glDeleteProgram").i(prog - 3);  // the current one: deleted when unused
    s.cmd("glCreateShader").i(0x8B31).r(vs);
    s.cmd("glShaderSource").i(vs).i(1).str("void main(){}");
    s.cmd("glCompileShader").i(vs);
    s.cmd("glCreateShader").i(0x8B30).r(fs);
    s.cmd("glShaderSource").i(fs).i(1).str("void main(){}");
    s.cmd("glCompileShader").i(fs);
    s.cmd("glCreateProgram").r(prog);
    s.cmd("glAttachShader").i(prog).i(vs);
    s.cmd("glAttachShader").i(prog).i(fs);
    s.cmd("glLinkProgram").i(prog);
    s.cmd("glDeleteShader").i(vs);
    s.cmd("glDeleteShader").i(fs);
    s.cmd("glUseProgram").i(prog);
    s.cmd("glUniform2f").i(0).f(1).f(2);
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(static_cast<uint64_t>(round + 1));
  }
  j.compact();
  // The last program (its shaders, flagged for deletion, live on inside it in GL).
  EXPECT_EQ(j.stats().live_objects, 1u);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glLinkProgram"), 1u);
  EXPECT_EQ(count(l, "glCreateShader"), 2u);
}

TEST(Journal, ADestroyedContextTakesItsObjectsAlong) {
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  s.cmd("glGenVertexArrays").i(1).names({2});
  s.cmd("glBindVertexArray").i(2);
  s.special(nd::kRecMakeCurrent, {0});
  s.special(nd::kRecContextDestroy, {1});
  // The next scene's context, whose names start again at 1.
  s.special(nd::kRecContextCreate, {2, 0}).special(nd::kRecMakeCurrent, {2});
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 2);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "ContextCreate"), 1u);  // context 1 and all of it are gone
  EXPECT_EQ(count(l, "glTexImage2D"), 1u);
  EXPECT_EQ(count(l, "glGenVertexArrays"), 0u);
  EXPECT_EQ(count(l, "<special 65283>"), 0u);
  EXPECT_EQ(j.stats().live_objects, 1u);
}

// A program that makes a context per scene (glmark2) must not grow the journal's
// bookkeeping: each destroyed context is forgotten, and a context sharing with one destroyed
// before it still shares that group's objects.
TEST(Journal, DestroyedContextsAreForgotten) {
  Stream s;
  start(s);                                  // context 1, current
  s.special(nd::kRecContextCreate, {2, 1});  // shares context 1's objects
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  s.special(nd::kRecMakeCurrent, {0});
  s.special(nd::kRecContextDestroy, {1});
  for (uint32_t c = 10; c < 1010; ++c) {  // a thousand scenes of their own
    s.special(nd::kRecContextCreate, {c, 0}).special(nd::kRecMakeCurrent, {c});
    s.cmd("glGenVertexArrays").i(1).names({1});
    s.cmd("glBindVertexArray").i(1);
    s.special(nd::kRecMakeCurrent, {0});
    s.special(nd::kRecContextDestroy, {c});
  }
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  EXPECT_EQ(j.stats().contexts, 1u);      // context 2
  EXPECT_EQ(j.stats().live_objects, 1u);  // the texture, kept by context 2
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glTexImage2D"), 1u);
  EXPECT_EQ(count(l, "glGenVertexArrays"), 0u);
  // Context 2 gone too: the group's last context, so the texture goes with it.
  Stream t;
  t.special(nd::kRecContextDestroy, {2});
  ASSERT_TRUE(j.add(t.take()));
  j.endFrame(2);
  EXPECT_EQ(j.stats().contexts, 0u);
  EXPECT_EQ(j.stats().live_objects, 0u);
}

TEST(Journal, ARegionWrittenAgainSupersedesTheOldWriteOfIt) {
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(1).names({3});
  s.cmd("glBindBuffer").i(0x8892).i(3);
  s.cmd("glBufferData").i(0x8892).q(8).p(std::vector<uint8_t>(8, 0)).i(0x88E8);
  for (int f = 0; f < 100; ++f) {  // the same two ranges rewritten every frame
    s.cmd("glBufferSubData").i(0x8892).q(0).q(4).p({1, 2, 3, static_cast<uint8_t>(f)});
    s.cmd("glBufferSubData").i(0x8892).q(4).q(4).p({5, 6, 7, static_cast<uint8_t>(f)});
  }
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  for (int f = 0; f < 50; ++f)
    s.cmd("glTexSubImage2D").i(kTex2D).i(0).i(0).i(0).i(1).i(1).i(kRGBA).i(kUByte).p({9, 9, 9, 9});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glBufferSubData"), 2u);  // the last write of each range
  EXPECT_EQ(count(l, "glTexSubImage2D"), 1u);
  EXPECT_EQ(count(l, "glBufferData"), 1u);
  // A full upload after them supersedes every range.
  Stream t;
  t.cmd("glBufferData").i(0x8892).q(8).p(std::vector<uint8_t>(8, 1)).i(0x88E8);
  ASSERT_TRUE(j.add(t.take()));
  j.endFrame(2);
  l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glBufferSubData"), 0u);
  EXPECT_EQ(count(l, "glBufferData"), 1u);
}

// ---------------------------------------------------------------- the fast paths

namespace {
// Feeds frames to a journal with its fast paths (quick analysis, supersede on arrival) and to
// one without, checking after every frame that both would give a joining slave the same
// records.
class BothWays {
 public:
  BothWays() { slow_.setFastPaths(false); }
  void frame(std::vector<uint8_t> recs) {
    std::string e1, e2;
    ASSERT_TRUE(fast_.add(recs, &e1)) << e1;
    ASSERT_TRUE(slow_.add(recs, &e2)) << e2;
    ++n_;
    fast_.endFrame(n_);
    slow_.endFrame(n_);
    ASSERT_EQ(fast_.snapshot(), slow_.snapshot()) << "frame " << n_;
  }
  journal::Journal& fast() { return fast_; }

 private:
  journal::Journal fast_, slow_;
  uint64_t n_ = 0;
};

Stream& program(Stream& s, uint32_t prog) {
  s.cmd("glCreateShader").i(0x8B31).r(prog + 100);
  s.cmd("glShaderSource").i(prog + 100).i(1).str("void main(){}");
  s.cmd("glCompileShader").i(prog + 100);
  s.cmd("glCreateProgram").r(prog);
  s.cmd("glAttachShader").i(prog).i(prog + 100);
  s.cmd("glLinkProgram").i(prog);
  return s;
}
}  // namespace

TEST(JournalFastPaths, RepeatedStateLeavesOneRecordAndTheSizeAsItWas) {
  journal::Journal j;
  Stream s;
  start(s);
  ASSERT_TRUE(j.add(s.take()));
  size_t bytes = 0;
  for (int f = 0; f < 200; ++f) {
    Stream t;
    for (int i = 0; i < 100; ++i) t.cmd("glColor4f").f(static_cast<float>(i)).f(0).f(0).f(1);
    t.cmd("glEnable").i(0x0B71);
    t.cmd("glClearColor").f(static_cast<float>(f)).f(0).f(0).f(1);
    ASSERT_TRUE(j.add(t.take()));
    if (f == 0) bytes = j.stats().bytes;
    EXPECT_EQ(j.stats().bytes, bytes) << "frame " << f;  // without any compaction
  }
  EXPECT_EQ(j.stats().compactions, 0u);
  auto snap = j.snapshot();
  auto l = listing(snap);
  EXPECT_EQ(count(l, "glColor4f"), 1u);
  EXPECT_EQ(count(l, "glClearColor"), 1u);
  // The last values are the ones kept.
  Stream want;
  want.cmd("glClearColor").f(199).f(0).f(0).f(1);
  auto w = want.take();
  EXPECT_NE(std::search(snap.begin(), snap.end(), w.begin(), w.end()), snap.end());
}

TEST(JournalFastPaths, AUniformOverwrittenThenItsProgramDeletedLeavesNothing) {
  BothWays b;
  Stream s;
  start(s);
  program(s, 1);
  s.cmd("glUseProgram").i(1);
  b.frame(s.take());
  for (int f = 0; f < 20; ++f) {
    Stream t;
    for (int i = 0; i < 10; ++i) {
      t.cmd("glUniform1f").i(0).f(static_cast<float>(f * 10 + i));
      t.cmd("glUniform4f").i(1).f(1).f(2).f(3).f(static_cast<float>(i));
    }
    b.frame(t.take());
  }
  auto l = listing(b.fast().snapshot());
  EXPECT_EQ(count(l, "glUniform1f"), 1u);
  EXPECT_EQ(count(l, "glUniform4f"), 1u);
  Stream d;
  d.cmd("glUniform1f").i(0).f(7);
  d.cmd("glUseProgram").i(0);
  d.cmd("glDeleteProgram").i(1);
  d.cmd("glDeleteShader").i(101);
  b.frame(d.take());
  l = listing(b.fast().snapshot());
  EXPECT_EQ(count(l, "glUniform1f"), 0u);
  EXPECT_EQ(count(l, "glUniform4f"), 0u);
  EXPECT_EQ(count(l, "glLinkProgram"), 0u);
  EXPECT_EQ(b.fast().stats().live_objects, 0u);
  // A context state slot overwritten, then its context destroyed: gone with it.
  Stream c;
  for (int i = 0; i < 5; ++i) c.cmd("glClearColor").f(static_cast<float>(i)).f(0).f(0).f(1);
  c.special(nd::kRecMakeCurrent, {0});
  c.special(nd::kRecContextDestroy, {1});
  b.frame(c.take());
  l = listing(b.fast().snapshot());
  EXPECT_EQ(count(l, "glClearColor"), 0u);
  EXPECT_EQ(count(l, "ContextCreate"), 0u);
}

TEST(JournalFastPaths, AReadInBetweenKeepsTheEarlierWrite) {
  BothWays b;
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  s.cmd("glPixelStorei").i(0x0CF5).i(1);  // unpack alignment 1: read by the upload
  texImage(s, 0, 1);
  s.cmd("glPixelStorei").i(0x0CF5).i(4);
  // A matrix loaded, a light placed with it, the matrix loaded again.
  s.cmd("glMatrixMode").i(0x1700);
  s.cmd("glLoadIdentity");
  s.cmd("glLightfv").i(0x4000).i(0x1203).p(std::vector<uint8_t>(16, 0));
  s.cmd("glLoadIdentity");
  // Overlapping state of another key in between: the order stays.
  s.cmd("glColorMask").b(1).b(1).b(1).b(1);
  s.cmd("glColorMaski").i(1).b(0).b(0).b(0).b(0);
  s.cmd("glColorMask").b(1).b(0).b(1).b(1);
  b.frame(s.take());
  auto l = listing(b.fast().snapshot());
  EXPECT_EQ(count(l, "glPixelStorei"), 2u);
  EXPECT_EQ(count(l, "glLoadIdentity"), 2u);
  EXPECT_EQ(count(l, "glColorMask"), 1u);
  auto mi = std::find(l.begin(), l.end(), "glColorMaski");
  auto m = std::find(l.begin(), l.end(), "glColorMask");
  ASSERT_NE(mi, l.end());
  EXPECT_LT(mi - l.begin(), m - l.begin());  // glColorMask after glColorMaski, as it came
}

TEST(JournalFastPaths, PushScopesListsAndBeginEndGiveTheSameSnapshots) {
  BothWays b;
  Stream s;
  start(s);
  b.frame(s.take());
  for (int f = 0; f < 30; ++f) {
    Stream t;
    t.cmd("glColor3f").f(1).f(0).f(0);
    t.cmd("glPushAttrib").i(0x1 | 0x2000);  // CURRENT_BIT | ENABLE_BIT
    t.cmd("glColor4f").f(0).f(1).f(0).f(1);
    t.cmd("glEnable").i(0x0B50);
    t.cmd("glPushMatrix");
    t.cmd("glLoadIdentity");
    t.cmd("glPopMatrix");
    t.cmd("glPopAttrib");
    t.cmd("glColor4f").f(0).f(0).f(static_cast<float>(f)).f(1);
    if (f % 5 == 0) {
      t.cmd("glNewList").i(7).i(0x1300);
      t.cmd("glColor4f").f(9).f(9).f(9).f(1);
      t.cmd("glEnable").i(0x0B71);
      t.cmd("glEndList");
    }
    t.cmd("glBegin").i(4);
    t.cmd("glColor4f").f(static_cast<float>(f)).f(1).f(1).f(1);
    t.cmd("glVertex3f").f(0).f(0).f(0);
    t.cmd("glEnd");
    if (f % 7 == 0) t.cmd("glCallList").i(7);
    t.cmd("glEnable").i(0x0B71);
    t.cmd("glDisable").i(0x0B71);
    b.frame(t.take());
  }
  // What a pop restores: the value from before the push, though written again inside.
  Stream t;
  t.cmd("glColor4f").f(0.5f).f(0.5f).f(0.5f).f(1);
  t.cmd("glMatrixMode").i(0x1700);
  t.cmd("glLoadIdentity");
  t.cmd("glPushAttrib").i(0x1);  // CURRENT_BIT
  t.cmd("glPushMatrix");
  t.cmd("glColor4f").f(1).f(1).f(1).f(1);
  t.cmd("glLoadIdentity");
  t.cmd("glPopMatrix");
  t.cmd("glPopAttrib");
  b.frame(t.take());
  auto snap = b.fast().snapshot();
  Stream want;
  want.cmd("glColor4f").f(0.5f).f(0.5f).f(0.5f).f(1);
  auto w = want.take();
  EXPECT_NE(std::search(snap.begin(), snap.end(), w.begin(), w.end()), snap.end());
  EXPECT_EQ(count(listing(snap), "glColor4f"), 2u);  // and list 7's
  EXPECT_EQ(count(listing(snap), "glLoadIdentity"), 1u);
}

TEST(JournalFastPaths, BulkDataSurvivesItsSourceBufferBeingReused) {
  constexpr size_t kBig = 64 * 1024;
  auto sub = [&](uint8_t fill) {
    Stream t;
    t.cmd("glBufferSubData").i(0x8892).q(0).q(kBig).p(std::vector<uint8_t>(kBig, fill));
    return t.take();
  };
  journal::Journal j;
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(1).names({3});
  s.cmd("glBindBuffer").i(0x8892).i(3);
  s.cmd("glBufferData").i(0x8892).q(kBig).p(std::vector<uint8_t>(kBig, 0)).i(0x88E8);
  auto setup = s.take();
  ASSERT_TRUE(j.addBatch(setup));
  EXPECT_TRUE(setup.empty());  // its bulk record is held by reference: the buffer was taken
  // Copied in (add): the caller's bytes may change at once.
  auto one = sub(1);
  ASSERT_TRUE(j.add(one));
  std::fill(one.begin(), one.end(), 0xEE);
  j.endFrame(1);
  auto snap = j.snapshot();
  auto want = sub(1);
  EXPECT_NE(std::search(snap.begin(), snap.end(), want.begin(), want.end()), snap.end());
  // Handed over (addBatch): each supersedes the last, whose buffer comes back for reuse.
  std::vector<std::vector<uint8_t>> back;
  for (uint8_t f = 2; f < 10; ++f) {
    auto b = sub(f);
    ASSERT_TRUE(j.addBatch(b));
    EXPECT_TRUE(b.empty());
    j.takeRecycled(back);
    for (auto& v : back) v.assign(kBig + 64, 0xEE);  // the program's next batches in them
    j.endFrame(f);
  }
  EXPECT_GE(back.size(), 7u);  // every superseded batch but the first (copied by add)
  // A bulk record that is a small part of its batch is copied: the batch is not held.
  Stream many;
  for (int i = 0; i < 20000; ++i) many.cmd("glClearColor").f(static_cast<float>(i)).f(0).f(0).f(1);
  auto mixed = many.take();
  auto big = sub(10);
  mixed.insert(mixed.end(), big.begin(), big.end());
  ASSERT_TRUE(j.addBatch(mixed));
  EXPECT_FALSE(mixed.empty());
  std::fill(mixed.begin(), mixed.end(), 0xEE);
  snap = j.snapshot();
  auto l = listing(snap);
  EXPECT_EQ(count(l, "glBufferSubData"), 1u);
  EXPECT_EQ(count(l, "glBufferData"), 1u);
  want = sub(10);
  EXPECT_NE(std::search(snap.begin(), snap.end(), want.begin(), want.end()), snap.end());
  EXPECT_EQ(std::search(snap.begin(), snap.end(), back[0].begin(), back[0].begin() + 64),
            snap.end());
}

TEST(JournalFastPaths, WritesOfADeletedBufferDoNotDependOnWhenCompactionsCame) {
  // A buffer the bound vertex array points at when deleted, written every frame: its region
  // writes, superseded one by one, leave none behind, whether the journal compacted every
  // frame (a snapshot each) or every fifth (a superseded write must not outlive its
  // successors across a compaction). (The vertex array here is the bound one, the default:
  // GL lets the buffer go there, so nothing of it lasts past its deletion.)
  journal::Journal eager, lazy;
  auto feed = [&](std::vector<uint8_t> recs, uint64_t frame) {
    ASSERT_TRUE(eager.add(recs));
    ASSERT_TRUE(lazy.add(recs));
    eager.endFrame(frame);
    lazy.endFrame(frame);
    eager.snapshot();
    if (frame % 5 == 0) lazy.compact();
  };
  Stream s;
  start(s);
  s.cmd("glGenBuffers").i(1).names({3});
  s.cmd("glBindBuffer").i(0x8892).i(3);
  s.cmd("glBufferData").i(0x8892).q(1 << 17).p(std::vector<uint8_t>(1 << 17, 0)).i(0x88E8);
  feed(s.take(), 1);
  for (uint64_t f = 2; f < 42; ++f) {
    Stream t;
    t.cmd("glBindBuffer").i(0x8892).i(3);
    t.cmd("glVertexAttribPointer").i(0).i(4).i(0x1406).b(0).i(0).p(std::vector<uint8_t>{});
    t.special(nd::kRecBufferWrite, {3, 0, 0, 1 << 17});
    std::vector<uint8_t> recs = t.take();
    recs.resize(recs.size() + (1 << 17), static_cast<uint8_t>(f));
    ByteWriter(recs).patchU32(recs.size() - (1 << 17) - 16 - 4, 16 + (1 << 17));
    feed(std::move(recs), f);
  }
  Stream d;
  d.cmd("glBindBuffer").i(0x8892).i(0);
  d.cmd("glDeleteBuffers").i(1).names({3});
  feed(d.take(), 42);
  auto snap = lazy.snapshot();
  EXPECT_EQ(snap, eager.snapshot());
  EXPECT_EQ(count(listing(snap), "?65286"), 0u);
  EXPECT_EQ(count(listing(snap), "glBufferData"), 1u);
}

TEST(JournalFastPaths, TheSameCommandAgainAcrossContextsProgramsAndBeginEnd) {
  // The last record held overwritten directly by the same command: not across a context
  // switch, a program switch, another key or glBegin (where only current attributes count).
  BothWays b;
  Stream s;
  start(s);
  s.special(nd::kRecContextCreate, {2, 1});
  program(s, 1);
  program(s, 2);
  b.frame(s.take());
  for (int f = 0; f < 10; ++f) {
    Stream t;
    t.special(nd::kRecMakeCurrent, {1});
    t.cmd("glColor4f").f(1).f(0).f(0).f(1);
    t.cmd("glColor4f").f(0).f(1).f(0).f(1);
    t.special(nd::kRecMakeCurrent, {2});
    t.cmd("glColor4f").f(0).f(0).f(static_cast<float>(f)).f(1);  // context 2's own
    t.cmd("glEnable").i(0x0B71);
    t.cmd("glEnable").i(0x0B71);
    t.cmd("glEnable").i(0x0BE2);  // another key: both stay
    t.cmd("glBegin").i(4);
    t.cmd("glEnable").i(0x0B44);  // vertex data inside glBegin: no state
    t.cmd("glColor4f").f(1).f(1).f(1).f(1);
    t.cmd("glVertex3f").f(0).f(0).f(0);
    t.cmd("glColor4f").f(1).f(1).f(0).f(1);
    t.cmd("glVertex3f").f(0).f(0).f(0);
    t.cmd("glEnd");
    t.cmd("glEnable").i(0x0B44);  // now it is
    t.cmd("glUseProgram").i(1);
    t.cmd("glUniform1f").i(0).f(1);
    t.cmd("glUniform1f").i(0).f(2);
    t.cmd("glUseProgram").i(2);
    t.cmd("glUniform1f").i(0).f(static_cast<float>(f));  // program 2's
    t.cmd("glUniform1f").i(1).f(3);
    b.frame(t.take());
  }
  auto l = listing(b.fast().snapshot());
  EXPECT_EQ(count(l, "glColor4f"), 2u);  // one per context
  EXPECT_EQ(count(l, "glUniform1f"), 3u);
  EXPECT_EQ(count(l, "glEnable"), 3u);
}

// ---------------------------------------------------------------- calling lists

namespace {

// A small model of the GL state calling lists touches (matrices and their stacks, the
// matrix mode, the active unit and texture bindings, enables under glPushAttrib
// (GL_ENABLE_BIT, GL_TEXTURE_BIT), the shade model, glListBase, the lists' bodies and
// texture levels' contents), run over records: the state a late joiner gets from a snapshot
// must be the state the whole stream gives. It is written from GL's rules, apart from the
// journal, so it checks the journal's analysis rather than repeats it.
struct Model {
  using Mat = std::array<float, 16>;
  static Mat identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }
  std::map<uint64_t, std::vector<Mat>> stacks;  // (unit << 32 | mode) -> stack, top last
  uint32_t mode = 0x1700, unit = 0, shade = 0x1D01, base = 0;
  std::map<uint64_t, uint32_t> bound;                // unit << 32 | target -> texture
  std::map<uint32_t, bool> enabled;                  // cap (texture caps of unit 0 only)
  std::map<std::pair<uint32_t, uint32_t>, int> tex;  // (texture, level) -> fill byte
  std::map<uint32_t, std::vector<std::vector<uint8_t>>> lists;
  struct Attrib {
    uint32_t mask, unit;
    std::map<uint32_t, bool> enabled;
    std::map<uint64_t, uint32_t> bound;
  };
  std::vector<Attrib> attribs;
  uint32_t compiling = 0;
  bool execute = false;  // GL_COMPILE_AND_EXECUTE

  std::vector<Mat>& stack() {
    auto& s = stacks[(mode == 0x1702 ? uint64_t{unit} << 32 : 0) | mode];
    if (s.empty()) s.push_back(identity());
    return s;
  }
  void mul(const Mat& m) {
    Mat& t = stack().back();
    Mat r{};
    for (int c = 0; c < 4; ++c)
      for (int rr = 0; rr < 4; ++rr)
        for (int k = 0; k < 4; ++k) r[c * 4 + rr] += t[k * 4 + rr] * m[c * 4 + k];
    t = r;
  }
  Mat top(uint32_t m, uint32_t u = 0) {
    auto it = stacks.find((m == 0x1702 ? uint64_t{u} << 32 : 0) | m);
    return it == stacks.end() || it->second.empty() ? identity() : it->second.back();
  }

  // The fields of a record by its wire layout: 32-bit ones as numbers, arrays as bytes.
  static bool fields(uint16_t id, std::span<const uint8_t> b, std::vector<uint32_t>* n,
                     std::vector<std::vector<uint8_t>>* arr) {
    size_t at = 0;
    for (const char* p = gl::kWire[id].params; *p; ++p) {
      size_t w = *p == 'b' ? 1 : (*p == 'q' || *p == 'd') ? 8 : 4;
      if (at + w > b.size()) return false;
      uint32_t v = 0;
      std::memcpy(&v, b.data() + at, std::min<size_t>(w, 4));
      at += w;
      if (*p == 'p' || *p == 's') {
        if (at + v > b.size()) return false;
        arr->emplace_back(b.begin() + static_cast<std::ptrdiff_t>(at),
                          b.begin() + static_cast<std::ptrdiff_t>(at + v));
        at += v;
      }
      n->push_back(v);
    }
    return true;
  }
  static float fl(uint32_t v) {
    float x;
    std::memcpy(&x, &v, 4);
    return x;
  }
  void runAll(const std::vector<uint8_t>& recs) {
    for (size_t pos = 0; pos + 8 <= recs.size();) {
      ByteReader h(std::span<const uint8_t>(recs.data() + pos, 8));
      uint16_t id = h.u16();
      h.u16();
      uint32_t len = h.u32();
      std::vector<uint8_t> rec(recs.begin() + static_cast<std::ptrdiff_t>(pos),
                               recs.begin() + static_cast<std::ptrdiff_t>(pos + 8 + len));
      pos += 8 + len;
      if (id >= 1 && id <= gl::kCommandCount) run(rec, 0);
    }
  }
  void call(uint32_t name, int depth) {
    if (depth >= 64) return;  // GL's nesting limit
    auto it = lists.find(name);
    if (it == lists.end()) return;
    const auto body = it->second;
    for (const auto& r : body) run(r, depth + 1);
  }
  void run(const std::vector<uint8_t>& rec, int depth) {
    ByteReader h(std::span<const uint8_t>(rec.data(), 8));
    uint16_t id = h.u16();
    h.u16();
    const std::string name = gl::kCommands[id].name;
    std::vector<uint32_t> v;
    std::vector<std::vector<uint8_t>> arr;
    ASSERT_TRUE(fields(id, std::span<const uint8_t>(rec).subspan(8), &v, &arr)) << name;
    if (compiling) {
      if (name == "glEndList") {
        compiling = 0;
      } else if (name == "glBegin" || name == "glEnd" || name.rfind("glVertex", 0) == 0) {
      } else if (name.rfind("glGen", 0) && name.rfind("glDelete", 0)) {
        lists[compiling].push_back(rec);
        if (!execute) return;
        const uint32_t l = compiling;
        compiling = 0;
        run(rec, depth + 1);
        compiling = l;
        return;
      }
    }
    if (name == "glNewList") {
      compiling = v[0];
      execute = v[1] == 0x1301;
      lists[v[0]].clear();
    } else if (name == "glDeleteLists") {
      for (uint32_t k = 0; k < v[1]; ++k) lists.erase(v[0] + k);
    } else if (name == "glCallList") {
      call(v[0], depth);
    } else if (name == "glCallLists") {
      const uint32_t type = v[1];
      const size_t per = type == 0x1404 ? 4 : 1;  // INT or UNSIGNED_BYTE here
      for (uint32_t k = 0; k < v[0]; ++k) {
        int32_t x = 0;
        if (per == 4)
          std::memcpy(&x, arr[0].data() + k * 4, 4);
        else
          x = arr[0][k];
        call(base + static_cast<uint32_t>(x), depth);
      }
    } else if (name == "glListBase") {
      base = v[0];
    } else if (name == "glMatrixMode") {
      mode = v[0];
    } else if (name == "glLoadIdentity") {
      stack().back() = identity();
    } else if (name == "glTranslatef") {
      Mat m = identity();
      m[12] = fl(v[0]), m[13] = fl(v[1]), m[14] = fl(v[2]);
      mul(m);
    } else if (name == "glScalef") {
      Mat m = identity();
      m[0] = fl(v[0]), m[5] = fl(v[1]), m[10] = fl(v[2]);
      mul(m);
    } else if (name == "glPushMatrix") {
      stack().push_back(stack().back());
    } else if (name == "glPopMatrix") {
      if (stack().size() > 1) stack().pop_back();
    } else if (name == "glPushAttrib") {
      attribs.push_back({v[0], unit, enabled, bound});
    } else if (name == "glPopAttrib") {
      if (attribs.empty()) return;
      Attrib a = attribs.back();
      attribs.pop_back();
      if (a.mask & 0x2000) enabled = a.enabled;              // GL_ENABLE_BIT
      if (a.mask & 0x40000) bound = a.bound, unit = a.unit;  // GL_TEXTURE_BIT
    } else if (name == "glActiveTexture") {
      unit = v[0] - 0x84C0;
    } else if (name == "glBindTexture") {
      bound[uint64_t{unit} << 32 | v[0]] = v[1];
    } else if (name == "glTexImage2D") {
      tex[{bound[uint64_t{unit} << 32 | v[0]], v[1]}] = arr[0].empty() ? -1 : arr[0][0];
    } else if (name == "glEnable" || name == "glDisable") {
      enabled[v[0]] = name == "glEnable";
    } else if (name == "glShadeModel") {
      shade = v[0];
    }
  }
  bool operator==(const Model& o) const {
    auto norm = [](const Model& m) {
      std::map<uint64_t, Mat> tops;
      for (const auto& [k, s] : m.stacks)
        if (!s.empty() && s.back() != identity()) tops[k] = s.back();
      std::map<uint64_t, uint32_t> b;
      for (const auto& [k, t] : m.bound)
        if (t) b[k] = t;
      std::map<uint32_t, bool> en;
      for (const auto& [k, on] : m.enabled)
        if (on) en[k] = true;
      return std::make_tuple(tops, m.mode, m.unit, m.shade, m.base, b, en);
    };
    return norm(*this) == norm(o);
  }
};

// Runs `recs` through the model and through a journal (fast paths on and off, compacted
// after each frame: `frames` splits recs), and checks the snapshot's state is the stream's.
Model checkLists(const std::vector<std::vector<uint8_t>>& frames) {
  Model want;
  for (const auto& r : frames) want.runAll(r);
  for (bool fast : {true, false}) {
    journal::Journal j;
    j.setFastPaths(fast);
    uint64_t n = 0;
    for (const auto& r : frames) {
      std::string err;
      EXPECT_TRUE(j.add(r, &err)) << err;
      j.endFrame(++n);
      j.compact();
    }
    Model got;
    got.runAll(j.snapshot());
    EXPECT_TRUE(got == want) << (fast ? "fast paths" : "no fast paths") << "\n"
                             << journal::summarize(j.snapshot());
    EXPECT_EQ(got.tex, want.tex);
  }
  return want;
}
std::vector<uint8_t> translateList(uint32_t list, float x) {
  Stream s;
  s.cmd("glNewList").i(list).i(0x1300);
  s.cmd("glTranslatef").f(x).f(0).f(0);
  s.cmd("glEndList");
  return s.take();
}
std::vector<uint8_t> started() {
  Stream s;
  start(s);
  return s.take();
}

}  // namespace

TEST(JournalCalls, AListTranslatingCalledTwiceTranslatesTwice) {
  Stream s;
  s.cmd("glLoadIdentity");
  s.cmd("glCallList").i(1);
  s.cmd("glDrawArrays").i(4).i(0).i(3);
  s.cmd("glCallList").i(1);
  Model m = checkLists({started(), translateList(1, 1.5f), s.take()});
  EXPECT_EQ(m.top(0x1700)[12], 3.0f);
}

TEST(JournalCalls, ACallAfterLoadIdentityInItsListNeedsNoEarlierMatrix) {
  // The list loads the identity first: matrices set before the call are overwritten by it.
  Stream d;
  d.cmd("glNewList").i(2).i(0x1300);
  d.cmd("glLoadIdentity");
  d.cmd("glTranslatef").f(0).f(2).f(0);
  d.cmd("glEndList");
  Stream s;
  for (int k = 0; k < 5; ++k) s.cmd("glTranslatef").f(1).f(0).f(0);
  s.cmd("glCallList").i(2);
  checkLists({started(), d.take(), s.take()});
  journal::Journal j;
  Stream all;
  start(all);
  all.cmd("glNewList").i(2).i(0x1300);
  all.cmd("glLoadIdentity");
  all.cmd("glTranslatef").f(0).f(2).f(0);
  all.cmd("glEndList");
  for (int k = 0; k < 5; ++k) all.cmd("glTranslatef").f(1).f(0).f(0);
  all.cmd("glCallList").i(2);
  ASSERT_TRUE(j.add(all.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCallList"), 1u);
  EXPECT_EQ(count(l, "glTranslatef"), 1u);  // the list's own
}

TEST(JournalCalls, NestedCallsMatrixModeAndScale) {
  Stream d;
  d.cmd("glNewList").i(2).i(0x1300);
  d.cmd("glCallList").i(1);
  d.cmd("glScalef").f(2).f(2).f(2);
  d.cmd("glEndList");
  d.cmd("glNewList").i(3).i(0x1300);
  d.cmd("glCallList").i(2);
  d.cmd("glMatrixMode").i(0x1701);  // projection
  d.cmd("glTranslatef").f(0).f(4).f(0);
  d.cmd("glEndList");
  Stream s;
  s.cmd("glCallList").i(3);
  s.cmd("glCallList").i(99);  // no such list: nothing
  Model m = checkLists({started(), translateList(1, 1), d.take(), s.take()});
  EXPECT_EQ(m.mode, 0x1701u);
  EXPECT_EQ(m.top(0x1700)[0], 2.0f);
  EXPECT_EQ(m.top(0x1700)[12], 1.0f);
  EXPECT_EQ(m.top(0x1701)[13], 4.0f);
}

TEST(JournalCalls, CallListsWithABaseAndByteAndIntArrays) {
  Stream d;
  d.cmd("glNewList").i(12).i(0x1300);
  d.cmd("glListBase").i(20);  // the lists after it in the same glCallLists: from 20
  d.cmd("glEndList");
  Stream s;
  s.cmd("glListBase").i(10);
  s.cmd("glCallLists").i(3).i(0x1401).p({0, 1, 2});  // UNSIGNED_BYTE: 10, 11, 12
  s.cmd("glCallLists").i(2).i(0x1404).p({1, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF});  // INT: 21, 19
  Model m = checkLists({started(), translateList(10, 1), translateList(11, 2), translateList(21, 4),
                        translateList(19, 8), d.take(), s.take()});
  EXPECT_EQ(m.top(0x1700)[12], 15.0f);
  EXPECT_EQ(m.base, 20u);
}

TEST(JournalCalls, AListBindingATextureThenTheProgramUploadsAndDrawsWithIt) {
  Stream d;
  d.cmd("glGenTextures").i(2).names({5, 6});
  d.cmd("glNewList").i(1).i(0x1300);
  d.cmd("glActiveTexture").i(0x84C1);
  d.cmd("glBindTexture").i(kTex2D).i(5);
  d.cmd("glEnable").i(kTex2D);
  d.cmd("glEndList");
  Stream s;
  s.cmd("glBindTexture").i(kTex2D).i(6);  // unit 0
  s.cmd("glCallList").i(1);
  texImage(s, 0, 7);  // into texture 5, on unit 1 (the list's)
  s.cmd("glDrawArrays").i(4).i(0).i(3);
  Model m = checkLists({started(), d.take(), s.take()});
  EXPECT_EQ(m.unit, 1u);
  EXPECT_EQ((m.tex[{5, 0}]), 7);
}

TEST(JournalCalls, AListRedefinedAfterItsCallKeepsWhatTheCallDid) {
  auto callOne = [] {
    Stream s;
    s.cmd("glCallList").i(1);
    return s.take();
  };
  // Called translating by 1, then redefined to translate by 5 (and called again).
  Model m = checkLists({started(), translateList(1, 1), callOne(), translateList(1, 5)});
  EXPECT_EQ(m.top(0x1700)[12], 1.0f);
  m = checkLists({started(), translateList(1, 1), callOne(), translateList(1, 5), callOne()});
  EXPECT_EQ(m.top(0x1700)[12], 6.0f);
}

TEST(JournalCalls, SelfCallsStopAtTheNestingLimitAndDeletedListsDoNothing) {
  Stream d;
  d.cmd("glNewList").i(7).i(0x1300);
  d.cmd("glTranslatef").f(1).f(0).f(0);
  d.cmd("glCallList").i(7);
  d.cmd("glEndList");
  Stream s;
  s.cmd("glCallList").i(7);
  s.cmd("glDeleteLists").i(1).i(1);
  s.cmd("glCallList").i(1);  // deleted: nothing
  Model m = checkLists({started(), translateList(1, 100), d.take(), s.take()});
  EXPECT_EQ(m.top(0x1700)[12], 64.0f);
}

TEST(JournalCalls, PushAndPopInsideAListRestoreWhatTheyProtect) {
  Stream d;
  d.cmd("glNewList").i(1).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(9).f(0).f(0);
  d.cmd("glPopMatrix");
  d.cmd("glPushAttrib").i(0x2000);  // GL_ENABLE_BIT
  d.cmd("glDisable").i(0x0B50);     // lighting: restored by the pop
  d.cmd("glEnable").i(0x0B71);      // depth test: restored too
  d.cmd("glPopAttrib");
  d.cmd("glShadeModel").i(0x1D00);  // lasts
  d.cmd("glTranslatef").f(1).f(0).f(0);
  d.cmd("glEndList");
  Stream s;
  s.cmd("glEnable").i(0x0B50);  // before the call: must stay
  s.cmd("glTranslatef").f(2).f(0).f(0);
  s.cmd("glCallList").i(1);
  s.cmd("glCallList").i(1);
  Model m = checkLists({started(), d.take(), s.take()});
  EXPECT_EQ(m.top(0x1700)[12], 4.0f);
  EXPECT_TRUE(m.enabled[0x0B50]);
  EXPECT_FALSE(m.enabled[0x0B71]);
  EXPECT_EQ(m.shade, 0x1D00u);
}

TEST(JournalCalls, ACallBindingInsideAPushAttribOfTheProgram) {
  // Calls superseding earlier ones, and a call inside the program's own push scope.
  auto defs = [] {
    Stream d;
    d.cmd("glNewList").i(1).i(0x1300);
    d.cmd("glBindTexture").i(kTex2D).i(3);
    d.cmd("glEndList");
    d.cmd("glNewList").i(2).i(0x1300);
    d.cmd("glBindTexture").i(kTex2D).i(4);
    d.cmd("glEndList");
    return d.take();
  };
  auto calls = [] {
    Stream s;
    for (int k = 0; k < 4; ++k) s.cmd("glCallList").i(1 + (k & 1));
    s.cmd("glPushAttrib").i(0x40000);  // GL_TEXTURE_BIT
    s.cmd("glCallList").i(1);
    s.cmd("glPopAttrib");  // back to 4
    return s.take();
  };
  Model m = checkLists({started(), defs(), calls()});
  EXPECT_EQ((m.bound[kTex2D]), 4u);
  Stream t;
  t.cmd("glCallList").i(1);
  m = checkLists({started(), defs(), calls(), t.take()});
  EXPECT_EQ((m.bound[kTex2D]), 3u);
}

TEST(JournalCalls, CompileAndExecuteRunsTheBodyAsItIsCompiled) {
  auto define = [] {
    Stream d;
    d.cmd("glNewList").i(1).i(0x1301);  // GL_COMPILE_AND_EXECUTE
    d.cmd("glTranslatef").f(3).f(0).f(0);
    d.cmd("glBindTexture").i(kTex2D).i(2);
    d.cmd("glEndList");
    return d.take();
  };
  Model m = checkLists({started(), define()});
  EXPECT_EQ(m.top(0x1700)[12], 3.0f);
  EXPECT_EQ((m.bound[kTex2D]), 2u);
  Stream s;
  s.cmd("glCallList").i(1);
  m = checkLists({started(), define(), s.take()});
  EXPECT_EQ(m.top(0x1700)[12], 6.0f);
}

TEST(JournalCalls, CallsEveryFrameLeaveTheJournalBounded) {
  // Each frame: a call inside the program's push/pop, a call binding a texture, and one
  // loading the projection: the journal after 200 frames is the journal after 10.
  auto define = [](Stream& d) {
    start(d);
    d.cmd("glNewList").i(1).i(0x1300);
    d.cmd("glTranslatef").f(1).f(0).f(0);
    d.cmd("glBindTexture").i(kTex2D).i(3);
    d.cmd("glEndList");
    d.cmd("glNewList").i(2).i(0x1300);
    d.cmd("glMatrixMode").i(0x1701);
    d.cmd("glLoadIdentity");
    d.cmd("glScalef").f(2).f(2).f(2);
    d.cmd("glMatrixMode").i(0x1700);
    d.cmd("glEndList");
  };
  for (bool fast : {true, false}) {
    Stream d;
    define(d);
    journal::Journal j;
    j.setFastPaths(fast);
    ASSERT_TRUE(j.add(d.take()));
    size_t at10 = 0;
    for (uint64_t f = 1; f <= 200; ++f) {
      Stream s;
      s.cmd("glPushMatrix");
      s.cmd("glCallList").i(1);
      s.cmd("glDrawArrays").i(4).i(0).i(3);
      s.cmd("glPopMatrix");
      s.cmd("glCallList").i(2);
      ASSERT_TRUE(j.add(s.take()));
      j.endFrame(f);
      if (f == 10) at10 = j.snapshot().size();
    }
    auto snap = j.snapshot();
    EXPECT_EQ(snap.size(), at10);
    auto l = listing(snap);
    // The last of each (1's binding outlives the pop), and the call of 2 before the last
    // push: the matrix mode it left is what that push and the translation inside read.
    EXPECT_EQ(count(l, "glCallList"), 3u);
    EXPECT_EQ(count(l, "glPushMatrix"), 1u);
  }
}

namespace {

// A late joiner's view: the snapshot after `frames`, then `rest`, must give the state the
// whole stream gives (matrix stacks below their tops included: `rest` pops them), fast paths
// on and off, compacted after every frame or only when the journal has grown. Returns the
// last snapshot's listing.
std::vector<std::string> checkJoin(const std::vector<std::vector<uint8_t>>& frames,
                                   const std::vector<uint8_t>& rest) {
  Model want;
  for (const auto& r : frames) want.runAll(r);
  want.runAll(rest);
  std::vector<std::string> out;
  for (int variant = 0; variant < 4; ++variant) {
    const bool fast = variant & 1, eager = variant & 2;  // eager: compacted after each frame
    journal::Journal j;
    j.setFastPaths(fast);
    uint64_t n = 0;
    for (const auto& r : frames) {
      std::string err;
      EXPECT_TRUE(j.add(r, &err)) << err;
      j.endFrame(++n);
      if (eager) j.compact();
    }
    const auto snap = j.snapshot();
    Model got;
    got.runAll(snap);
    got.runAll(rest);
    EXPECT_TRUE(got == want) << (fast ? "fast paths" : "no fast paths") << "\n"
                             << journal::summarize(snap);
    auto deep = [](const Model& m) {  // the stacks that hold more than the identity
      std::map<uint64_t, std::vector<Model::Mat>> d;
      for (const auto& [k, st] : m.stacks)
        if (st.size() > 1 || (st.size() == 1 && st[0] != Model::identity())) d[k] = st;
      return d;
    };
    EXPECT_EQ(deep(got), deep(want)) << journal::summarize(snap);
    EXPECT_EQ(got.attribs.size(), want.attribs.size());
    out = listing(snap);
  }
  return out;
}
// Lists 1: glPushMatrix + translate (leaves its push open), 2: glPopMatrix, 3: pop, push and
// translate again (a "next object" list), 4: translate + glPopAttrib (pops the program's push).
std::vector<uint8_t> crossingLists() {
  Stream d;
  d.cmd("glNewList").i(1).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(5).f(0).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(2).i(0x1300);
  d.cmd("glPopMatrix");
  d.cmd("glEndList");
  d.cmd("glNewList").i(3).i(0x1300);
  d.cmd("glPopMatrix");
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(0).f(7).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(4).i(0x1300);
  d.cmd("glTranslatef").f(0).f(0).f(1);
  d.cmd("glDisable").i(0x0B71);  // depth test: restored by the pop below
  d.cmd("glPopAttrib");
  d.cmd("glShadeModel").i(0x1D00);  // after the pop: lasts
  d.cmd("glEndList");
  return d.take();
}

}  // namespace

TEST(JournalCalls, ACallLeavingAPushOpenIsRebuiltWithItsPush) {
  // Joined between a list that pushes (and translates) and the list that pops: the joiner
  // must have the push, so the later pop gives back the matrix from before it.
  Stream s;
  s.cmd("glTranslatef").f(1).f(0).f(0);
  s.cmd("glCallList").i(1);
  Stream rest;
  rest.cmd("glTranslatef").f(2).f(0).f(0);
  rest.cmd("glCallList").i(2);
  auto l = checkJoin({started(), crossingLists(), s.take()}, rest.take());
  EXPECT_EQ(count(l, "glCallList"), 1u);
  Stream t;
  t.cmd("glCallList").i(1);
  t.cmd("glTranslatef").f(3).f(0).f(0);
  Stream pop;
  pop.cmd("glCallList").i(2);
  pop.cmd("glCallList").i(2);
  checkJoin({started(), crossingLists(), t.take(), Stream().cmd("glCallList").i(3).take()},
            pop.take());
}

TEST(JournalCalls, ACallPoppingTheProgramsPushRestoresWhatItProtects) {
  Stream s;
  s.cmd("glEnable").i(0x0B71);
  s.cmd("glPushAttrib").i(0x2000);  // GL_ENABLE_BIT
  s.cmd("glTranslatef").f(1).f(0).f(0);
  s.cmd("glEnable").i(0x0B50);  // lighting inside the push: restored (off) by the pop
  s.cmd("glCallList").i(4);     // translates, disables depth, pops, sets the shade model
  s.cmd("glPushMatrix");
  s.cmd("glTranslatef").f(4).f(0).f(0);
  s.cmd("glCallList").i(2);  // pops the program's glPushMatrix
  Model m;
  auto defs = crossingLists();
  m.runAll(started());
  m.runAll(defs);
  auto calls = s.take();
  m.runAll(calls);
  EXPECT_TRUE(m.enabled[0x0B71]);
  EXPECT_FALSE(m.enabled[0x0B50]);
  EXPECT_EQ(m.shade, 0x1D00u);
  EXPECT_EQ(m.top(0x1700)[12], 1.0f);
  EXPECT_EQ(m.top(0x1700)[14], 1.0f);
  checkJoin({started(), defs, calls}, {});
}

TEST(JournalCalls, PushAndPopByCallsEveryFrameLeaveTheJournalBounded) {
  // A list pushing and one popping around each frame's drawing: balanced over the frame, so
  // the pair goes again and the journal does not grow with the frames.
  journal::Journal j;
  ASSERT_TRUE(j.add(started()));
  ASSERT_TRUE(j.add(crossingLists()));
  size_t after_10 = 0;
  for (uint64_t f = 1; f <= 200; ++f) {
    Stream s;
    s.cmd("glLoadIdentity");
    s.cmd("glCallList").i(1);
    s.cmd("glDrawArrays").i(4).i(0).i(3);
    s.cmd("glCallList").i(3);
    s.cmd("glDrawArrays").i(4).i(0).i(3);
    s.cmd("glCallList").i(2);
    ASSERT_TRUE(j.add(s.take()));
    j.endFrame(f);
    if (f == 10) after_10 = j.snapshot().size();
  }
  const auto snap = j.snapshot();
  EXPECT_EQ(snap.size(), after_10);
  EXPECT_EQ(count(listing(snap), "glCallList"), 0u);  // nothing of them lasts
}

TEST(JournalCalls, APushByOneCallPoppedByAnotherInEachFrame) {
  // As tests/e2e/journal_gaps.cpp list-scopes draws: the program's own push and pop, then a
  // list pushing and translating, more transforms, and a list popping.
  Stream d;
  d.cmd("glNewList").i(1).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(0.3f).f(0.2f).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(2).i(0x1300);
  d.cmd("glPopMatrix");
  d.cmd("glEndList");
  d.cmd("glNewList").i(3).i(0x1300);
  d.cmd("glBegin").i(7);
  d.cmd("glNormal3f").f(0).f(0).f(1);
  d.cmd("glVertex2f").f(0).f(0);
  d.cmd("glEnd");
  d.cmd("glEndList");
  std::vector<std::vector<uint8_t>> frames{started(), d.take()};
  d.cmd("glNewList").i(4).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glScalef").f(0.5f).f(0.5f).f(1);
  d.cmd("glEndList");
  frames.push_back(d.take());
  for (int f = 0; f < 40; ++f) {
    Stream s;
    if (f == 1) s.cmd("glCallList").i(4);  // left open
    if (f == 2) {
      s.cmd("glPushAttrib").i(0x2000);  // left open
      s.cmd("glEnable").i(0x0B50);
    }
    s.cmd("glPushMatrix");
    s.cmd("glRotatef").f(static_cast<float>(f)).f(0).f(0).f(1);
    s.cmd("glCallList").i(3);
    s.cmd("glPopMatrix");
    s.cmd("glCallList").i(1);
    s.cmd("glRotatef").f(static_cast<float>(-f)).f(0).f(0).f(1);
    s.cmd("glScalef").f(0.3f).f(0.3f).f(1);
    s.cmd("glCallList").i(3);
    s.cmd("glCallList").i(2);
    frames.push_back(s.take());
  }
  Stream rest;
  rest.cmd("glCallList").i(2);
  rest.cmd("glPopAttrib");
  auto l = checkJoin(frames, rest.take());
  EXPECT_EQ(count(l, "glCallList"), 2u);  // the open push, the current normal
}

TEST(Journal, ShareGroupsRebuildSharedObjectsOnceAndEachContextsOwnState) {
  // Contexts 1 and 2 share objects, 3 does not (its texture 5 is another object). Context 1,
  // which made the shared texture and buffer, is destroyed; 2 keeps using them.
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 1);
  s.cmd("glGenBuffers").i(1).names({7});
  s.cmd("glBindBuffer").i(0x8892).i(7);
  s.cmd("glBufferData").i(0x8892).q(4).p({1, 2, 3, 4}).i(0x88E4);
  s.special(nd::kRecContextCreate, {2, 1}).special(nd::kRecMakeCurrent, {2});
  s.cmd("glBindTexture").i(kTex2D).i(5);  // the shared one: no upload of its own
  s.cmd("glEnable").i(0x0B71);            // context 2's own state
  s.special(nd::kRecContextCreate, {3, 0}).special(nd::kRecMakeCurrent, {3});
  s.cmd("glGenTextures").i(1).names({5});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  texImage(s, 0, 9);
  s.special(nd::kRecMakeCurrent, {0});
  s.special(nd::kRecContextDestroy, {1});
  s.special(nd::kRecMakeCurrent, {2});
  s.cmd("glBindBuffer").i(0x8892).i(7);  // still there for context 2
  s.cmd("glBufferSubData").i(0x8892).q(0).q(2).p({5, 5});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "ContextCreate"), 3u);
  EXPECT_EQ(count(l, "glTexImage2D"), 2u);  // the shared texture once, context 3's own
  EXPECT_EQ(count(l, "glBufferData"), 1u);
  EXPECT_EQ(count(l, "glBufferSubData"), 1u);
  EXPECT_EQ(count(l, "glEnable"), 1u);
  EXPECT_EQ(count(l, "glBindTexture"), 3u);  // 1's for its upload, 2's, 3's
  EXPECT_EQ(j.stats().live_objects, 3u);
  // Context 2 goes too: the group's objects with it; context 3's texture stays.
  Stream t;
  t.special(nd::kRecMakeCurrent, {0});
  t.special(nd::kRecContextDestroy, {2});
  t.special(nd::kRecMakeCurrent, {3});
  ASSERT_TRUE(j.add(t.take()));
  j.endFrame(2);
  l = listing(j.snapshot());
  EXPECT_EQ(count(l, "ContextCreate"), 1u);
  EXPECT_EQ(count(l, "glTexImage2D"), 1u);
  EXPECT_EQ(count(l, "glBufferData"), 0u);
  EXPECT_EQ(j.stats().live_objects, 1u);
}

TEST(Journal, RenderTargetsInIntegerAndStencilFormats) {
  // Integer textures and renderbuffers are read back as integers, stencil-only textures and
  // renderbuffers as stencil indices; a multisampled integer renderbuffer is listed too (the
  // shim resolves it with a blit, which takes one sample per pixel).
  constexpr uint32_t kFb = 0x8D40, kRb = 0x8D41, kColor0 = 0x8CE0, kStencilAtt = 0x8D20;
  Stream s;
  start(s);
  s.cmd("glGenFramebuffers").i(1).names({1});
  s.cmd("glBindFramebuffer").i(kFb).i(1);
  s.cmd("glGenTextures").i(2).names({5, 6});
  s.cmd("glBindTexture").i(kTex2D).i(5);
  s.cmd("glTexStorage2D").i(kTex2D).i(1).i(0x8D7C).i(8).i(8);  // RGBA8UI
  s.cmd("glFramebufferTexture2D").i(kFb).i(kColor0).i(kTex2D).i(5).i(0);
  s.cmd("glBindTexture").i(kTex2D).i(6);
  s.cmd("glTexStorage2D").i(kTex2D).i(1).i(0x8D48).i(8).i(8);  // STENCIL_INDEX8
  s.cmd("glFramebufferTexture2D").i(kFb).i(kStencilAtt).i(kTex2D).i(6).i(0);
  s.cmd("glGenRenderbuffers").i(3).names({1, 2, 3});
  s.cmd("glBindRenderbuffer").i(kRb).i(1);
  s.cmd("glRenderbufferStorage").i(kRb).i(0x8235).i(8).i(8);  // R32I
  s.cmd("glFramebufferRenderbuffer").i(kFb).i(kColor0 + 1).i(kRb).i(1);
  s.cmd("glBindRenderbuffer").i(kRb).i(2);
  s.cmd("glRenderbufferStorage").i(kRb).i(0x8D48).i(8).i(8);  // STENCIL_INDEX8
  s.cmd("glFramebufferRenderbuffer").i(kFb).i(kStencilAtt).i(kRb).i(2);
  s.cmd("glBindRenderbuffer").i(kRb).i(3);
  s.cmd("glRenderbufferStorageMultisample").i(kRb).i(4).i(0x8D7C).i(8).i(8);
  s.cmd("glFramebufferRenderbuffer").i(kFb).i(kColor0 + 2).i(kRb).i(3);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  auto find = [&](uint32_t target, uint32_t name) { return findTarget(targets, target, name); };
  EXPECT_EQ(targets.size(), 5u);
  const auto* ui = find(kTex2D, 5);
  ASSERT_TRUE(ui);
  EXPECT_EQ(ui->format, 0x8D99u);  // RGBA_INTEGER
  EXPECT_EQ(ui->type, kUByte);
  const auto* st = find(kTex2D, 6);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->format, 0x1901u);  // STENCIL_INDEX
  const auto* ri = find(kRb, 1);
  ASSERT_TRUE(ri);
  EXPECT_EQ(ri->format, 0x8D94u);  // RED_INTEGER
  EXPECT_EQ(ri->type, 0x1404u);    // INT
  const auto* srb = find(kRb, 2);
  ASSERT_TRUE(srb);
  EXPECT_EQ(srb->format, 0x1901u);  // STENCIL_INDEX
  EXPECT_EQ(srb->type, kUByte);
  const auto* msi = find(kRb, 3);
  ASSERT_TRUE(msi);
  EXPECT_EQ(msi->format, 0x8D99u);  // RGBA_INTEGER
  EXPECT_EQ(msi->samples, 4u);
  uint32_t fmt = 0, type = 0;
  EXPECT_TRUE(journal::Journal::transferFormat(0x823C, &fmt, &type));  // RG32UI
  EXPECT_EQ(fmt, 0x8228u);
  EXPECT_EQ(type, 0x1405u);
  EXPECT_FALSE(journal::Journal::transferFormat(0x8040, &fmt, &type));  // LUMINANCE8
}

// GLES reads colour render targets with glReadPixels in the few formats it takes: one whose
// transfer format is not among them is read in one with more channels of its kind and
// converted (issue 9: RGB8, whose read format is RGBA, was left out).
TEST(Journal, GlesReadFormatsAndTheirConversions) {
  using J = journal::Journal;
  constexpr uint32_t kRgba = 0x1908, kRgb = 0x1907, kRg = 0x8227, kRedI = 0x8D94, kRgbaI = 0x8D99,
                     kUByte = 0x1401, kShort = 0x1402, kHalf = 0x140B, kInt = 0x1404,
                     kUInt = 0x1405, kFloat = 0x1406;
  const auto in = [](const auto& a) {
    return std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(a), sizeof a);
  };
  const auto out = [](auto& a) {
    return std::span<uint8_t>(reinterpret_cast<uint8_t*>(a), sizeof a);
  };
  uint32_t rf = 0, rt = 0;
  // RGB8: Mesa's read format is RGBA/UNSIGNED_BYTE; the alpha is dropped.
  ASSERT_TRUE(J::glesReadFormat(kRgb, kUByte, kRgba, kUByte, &rf, &rt));
  EXPECT_EQ(rf, kRgba);
  EXPECT_EQ(rt, kUByte);
  const uint8_t rgba[] = {1, 2, 3, 4, 5, 6, 7, 8};
  uint8_t rgb[6] = {};
  ASSERT_TRUE(J::convertRead(rf, rt, kRgb, kUByte, 2, rgba, rgb));
  const uint8_t want_rgb[] = {1, 2, 3, 5, 6, 7};
  EXPECT_TRUE(std::equal(rgb, rgb + 6, want_rgb));
  // ... and so when the implementation reads something else: RGBA/UNSIGNED_BYTE always works.
  ASSERT_TRUE(J::glesReadFormat(kRgb, kUByte, kRg, kUByte, &rf, &rt));
  EXPECT_EQ(rf, kRgba);
  // A format GL reads is read as it is.
  ASSERT_TRUE(J::glesReadFormat(kRg, kUByte, kRg, kUByte, &rf, &rt));
  EXPECT_EQ(rf, kRg);
  ASSERT_TRUE(J::glesReadFormat(kRgba, kFloat, kRgba, kHalf, &rf, &rt));
  EXPECT_EQ(rt, kFloat);
  // Half floats only through the implementation's own format, dropping channels.
  ASSERT_TRUE(J::glesReadFormat(kRg, kHalf, kRgba, kHalf, &rf, &rt));
  EXPECT_EQ(rf, kRgba);
  const uint16_t halves[] = {0x3C00, 0x4000, 0x4200, 0x4400};
  uint16_t rg_halves[2] = {};
  ASSERT_TRUE(J::convertRead(kRgba, kHalf, kRg, kHalf, 1, in(halves), out(rg_halves)));
  EXPECT_EQ(rg_halves[0], 0x3C00);
  EXPECT_EQ(rg_halves[1], 0x4000);
  EXPECT_FALSE(J::glesReadFormat(kRg, kHalf, kRgba, kFloat, &rf, &rt));
  // Integers: the read format if wide enough, else RGBA_INTEGER/INT or UNSIGNED_INT, narrowed.
  ASSERT_TRUE(J::glesReadFormat(kRedI, kShort, kRgba, kUByte, &rf, &rt));
  EXPECT_EQ(rf, kRgbaI);
  EXPECT_EQ(rt, kInt);
  const int32_t ints[] = {-5, 9, 9, 9, 32767, 0, 0, 1};
  int16_t reds[2] = {};
  ASSERT_TRUE(J::convertRead(rf, rt, kRedI, kShort, 2, in(ints), out(reds)));
  EXPECT_EQ(reds[0], -5);
  EXPECT_EQ(reds[1], 32767);
  ASSERT_TRUE(J::glesReadFormat(kRedI, kUByte, kRgbaI, kUInt, &rf, &rt));
  EXPECT_EQ(rt, kUInt);
  // Nothing to read them in: packed types, other kinds, too few channels; a short buffer.
  EXPECT_FALSE(J::glesReadFormat(kRgb, 0x8363 /* 5_6_5 */, kRgba, kUByte, &rf, &rt));
  EXPECT_FALSE(J::convertRead(kRgbaI, kUInt, kRgb, kUByte, 1, rgba, rgb));
  EXPECT_FALSE(J::convertRead(kRg, kUByte, kRgb, kUByte, 1, rgba, rgb));
  EXPECT_FALSE(J::convertRead(kRgba, kUByte, kRgb, kUByte, 3, rgba, rgb));
}

TEST(Journal, RenderTargetsIn1D1DArrayAndMultisampleArrayTextures) {
  // 1D textures (glTexImage1D with a mip level, glTexStorage1D, DSA glTextureStorage1D) and
  // 1D arrays (glTexImage2D, glTexStorage2D at GL_TEXTURE_1D_ARRAY: height is the layer
  // count) are listed, with height 1 for the 1D ones; 2D multisample arrays
  // (glTexStorage3DMultisample) with their layer count as depth and their samples.
  constexpr uint32_t kFb = 0x8D40, kColor0 = 0x8CE0, k1D = 0x0DE0, k1DArray = 0x8C18;
  Stream s;
  start(s);
  s.cmd("glGenFramebuffers").i(1).names({1});
  s.cmd("glBindFramebuffer").i(kFb).i(1);
  s.cmd("glGenTextures").i(4).names({5, 6, 7, 8});
  s.cmd("glBindTexture").i(k1D).i(5);
  s.cmd("glTexImage1D").i(k1D).i(0).i(0x8058).i(16).i(0).i(kRGBA).i(kUByte).p({});
  s.cmd("glTexImage1D").i(k1D).i(1).i(0x8058).i(8).i(0).i(kRGBA).i(kUByte).p({});
  s.cmd("glFramebufferTexture1D").i(kFb).i(kColor0).i(k1D).i(5).i(0);
  s.cmd("glBindTexture").i(k1D).i(6);
  s.cmd("glTexStorage1D").i(k1D).i(3).i(0x8814).i(32);  // RGBA32F
  s.cmd("glFramebufferTexture1D").i(kFb).i(kColor0).i(k1D).i(6).i(0);
  s.cmd("glBindTexture").i(k1DArray).i(7);
  s.cmd("glTexStorage2D").i(k1DArray).i(1).i(0x8058).i(32).i(4);
  s.cmd("glFramebufferTextureLayer").i(kFb).i(kColor0).i(7).i(0).i(2);
  s.cmd("glBindTexture").i(k1DArray).i(8);
  s.cmd("glTexImage2D").i(k1DArray).i(0).i(0x8058).i(8).i(3).i(0).i(kRGBA).i(kUByte).p({});
  s.cmd("glFramebufferTextureLayer").i(kFb).i(kColor0).i(8).i(0).i(1);
  s.cmd("glCreateTextures").i(k1D).i(1).names({9});
  s.cmd("glTextureStorage1D").i(9).i(2).i(0x8058).i(64);
  s.cmd("glNamedFramebufferTexture").i(1).i(kColor0).i(9).i(0);
  s.cmd("glGenTextures").i(1).names({10});
  s.cmd("glBindTexture").i(0x9102).i(10);
  s.cmd("glTexStorage3DMultisample").i(0x9102).i(4).i(0x8058).i(16).i(8).i(3).b(1);
  s.cmd("glFramebufferTextureLayer").i(kFb).i(kColor0).i(10).i(0).i(1);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  auto find = [&](uint32_t target, uint32_t name) { return findTarget(targets, target, name); };
  EXPECT_EQ(targets.size(), 6u);
  const auto* img = find(k1D, 5);
  ASSERT_TRUE(img);
  EXPECT_EQ(img->width, 16u);
  EXPECT_EQ(img->height, 1u);
  EXPECT_EQ(img->levels, 2u);
  EXPECT_EQ(img->format, kRGBA);
  const auto* st = find(k1D, 6);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->height, 1u);
  EXPECT_EQ(st->levels, 3u);
  EXPECT_EQ(st->type, 0x1406u);  // FLOAT
  const auto* arr = find(k1DArray, 7);
  ASSERT_TRUE(arr);
  EXPECT_EQ(arr->width, 32u);
  EXPECT_EQ(arr->height, 4u);
  EXPECT_EQ(arr->depth, 1u);
  const auto* arr2 = find(k1DArray, 8);
  ASSERT_TRUE(arr2);
  EXPECT_EQ(arr2->height, 3u);
  const auto* dsa = find(k1D, 9);
  ASSERT_TRUE(dsa);
  EXPECT_EQ(dsa->width, 64u);
  EXPECT_EQ(dsa->height, 1u);
  EXPECT_EQ(dsa->levels, 2u);
  const auto* msa = find(0x9102, 10);
  ASSERT_TRUE(msa);
  EXPECT_EQ(msa->samples, 4u);
  EXPECT_EQ(msa->width, 16u);
  EXPECT_EQ(msa->height, 8u);
  EXPECT_EQ(msa->depth, 3u);
  EXPECT_EQ(msa->format, kRGBA);
}

TEST(JournalCalls, RandomPushesPopsAndCallsAcrossJoinPoints) {
  // Seeded random programs of matrix and attribute pushes and pops, at the top and in lists
  // (balanced in a list, left open, popping what came before, nested), with translations,
  // enables and matrix-mode switches in between: joined at several frames, the snapshot and
  // the rest of the stream must give the whole stream's state, stacks included.
  Stream d;
  auto list = [&](uint32_t n, auto&& body) {
    d.cmd("glNewList").i(n).i(0x1300);
    body();
    d.cmd("glEndList");
  };
  list(1, [&] {
    d.cmd("glPushMatrix");
    d.cmd("glTranslatef").f(1).f(0).f(0);
  });
  list(2, [&] { d.cmd("glPopMatrix"); });
  list(3, [&] {
    d.cmd("glPopMatrix");
    d.cmd("glPushMatrix");
    d.cmd("glScalef").f(0.5f).f(2).f(1);
  });
  list(4, [&] {
    d.cmd("glPushAttrib").i(0x2000);
    d.cmd("glEnable").i(0x0B50);
  });
  list(5, [&] {
    d.cmd("glDisable").i(0x0B71);
    d.cmd("glPopAttrib");
  });
  list(6, [&] { d.cmd("glTranslatef").f(0).f(1).f(0); });
  list(7, [&] {
    d.cmd("glCallList").i(1);
    d.cmd("glCallList").i(6);
  });
  list(8, [&] {
    d.cmd("glPushMatrix");
    d.cmd("glTranslatef").f(0).f(0).f(3);
    d.cmd("glPopMatrix");
    d.cmd("glShadeModel").i(0x1D00);
  });
  const auto defs = d.take();
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    uint32_t x = seed * 2654435761u;
    auto rnd = [&](uint32_t n) {
      x = x * 1664525u + 1013904223u;
      return (x >> 16) % n;
    };
    std::vector<std::vector<uint8_t>> frames{started(), defs};
    for (int f = 0; f < 30; ++f) {
      Stream s;
      for (int k = 0; k < 8; ++k) {
        switch (rnd(9)) {
          case 0:
            s.cmd("glPushMatrix");
            break;
          case 1:
            s.cmd("glPopMatrix");
            break;
          case 2:
            s.cmd("glTranslatef").f(static_cast<float>(rnd(5))).f(0).f(1);
            break;
          case 3:
            s.cmd("glPushAttrib").i(0x2000);
            break;
          case 4:
            s.cmd("glPopAttrib");
            break;
          case 5:
            s.cmd(rnd(2) ? "glEnable" : "glDisable").i(rnd(2) ? 0x0B71 : 0x0BE2);
            break;
          case 6:
            s.cmd("glMatrixMode").i(rnd(4) ? 0x1700 : 0x1701);
            break;
          default:
            s.cmd("glCallList").i(1 + rnd(8));
        }
      }
      frames.push_back(s.take());
    }
    for (size_t join : {4u, 11u, 19u, 31u}) {
      std::vector<std::vector<uint8_t>> head(frames.begin(),
                                             frames.begin() + static_cast<std::ptrdiff_t>(join));
      std::vector<uint8_t> rest;
      for (size_t k = join; k < frames.size(); ++k)
        rest.insert(rest.end(), frames[k].begin(), frames[k].end());
      SCOPED_TRACE("seed " + std::to_string(seed) + ", joined after " + std::to_string(join));
      checkJoin(head, rest);
    }
  }
}

// Cases the random programs above found (the journal before them got each wrong).
TEST(JournalCalls, APendingPushKeepsWhatItsPopWillRestoreAcrossCompactions) {
  // Compacted while the glPushAttrib is open: the enable before it must stay, the pop
  // that comes later puts it back over the one inside.
  Stream a, b, c;
  a.cmd("glEnable").i(0x0BE2);
  b.cmd("glPushAttrib").i(0x2000);
  b.cmd("glEnable").i(0x0BE2);
  c.cmd("glPopAttrib");
  checkJoin({started(), a.take(), b.take(), c.take()}, {});
  Stream d;
  d.cmd("glPushMatrix");  // the same for a matrix: the translation before the push
  checkJoin({started(), Stream().cmd("glTranslatef").f(1).f(0).f(0).take(), d.take(),
             Stream().cmd("glLoadIdentity").take()},
            Stream().cmd("glPopMatrix").take());
}

TEST(JournalCalls, PopAttribOfTheEnableBitLeavesTheMatrixMode) {
  // GL_ENABLE_BIT holds no matrix mode (GL_TRANSFORM_BIT does): after the pop the mode is
  // still the projection, so the list's glPopMatrix pops that (empty) stack, and the
  // modelview push stays open.
  Stream d;
  d.cmd("glNewList").i(1).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(1).f(0).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(2).i(0x1300);
  d.cmd("glPopMatrix");
  d.cmd("glEndList");
  Stream a, b, c;
  a.cmd("glPushAttrib").i(0x2000);
  b.cmd("glCallList").i(1);
  b.cmd("glMatrixMode").i(0x1701);
  b.cmd("glPopAttrib");
  c.cmd("glCallList").i(2);
  checkJoin({started(), d.take(), a.take(), b.take(), c.take()}, {});
}

TEST(JournalCalls, APopPopsTheStackOfTheMatrixModeAtThePop) {
  // The modelview push of frame 1 is popped in frame 4 after a projection push; the mode
  // set to modelview before that pop must stay even though a later glMatrixMode sets the
  // same (the pair is kept for the list's glShadeModel inside it).
  Stream d;
  d.cmd("glNewList").i(8).i(0x1300);
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(0).f(0).f(3);
  d.cmd("glPopMatrix");
  d.cmd("glShadeModel").i(0x1D00);
  d.cmd("glEndList");
  Stream a, b, c, e;
  a.cmd("glPushMatrix");
  b.cmd("glCallList").i(8);
  c.cmd("glMatrixMode").i(0x1701);
  c.cmd("glPushMatrix");
  c.cmd("glMatrixMode").i(0x1700);
  e.cmd("glPopMatrix");
  e.cmd("glMatrixMode").i(0x1700);
  checkJoin({started(), d.take(), a.take(), b.take(), c.take(), e.take()}, {});
}

TEST(Journal, StencilIndex1_4_16RenderbuffersAreRenderTargets) {
  // Mesa stores STENCIL_INDEX1/4/16 renderbuffers as 8-bit stencil: read back as bytes of
  // STENCIL_INDEX, like STENCIL_INDEX8 (the shim uploads them through a STENCIL_INDEX8
  // texture and blits them in).
  constexpr uint32_t kFb = 0x8D40, kRb = 0x8D41, kStencilAtt = 0x8D20;
  Stream s;
  start(s);
  s.cmd("glGenFramebuffers").i(1).names({1});
  s.cmd("glBindFramebuffer").i(kFb).i(1);
  s.cmd("glGenRenderbuffers").i(3).names({1, 2, 3});
  const uint32_t formats[] = {0x8D46, 0x8D47, 0x8D49};  // STENCIL_INDEX1, 4, 16
  for (uint32_t i = 0; i < 3; ++i) {
    s.cmd("glBindRenderbuffer").i(kRb).i(i + 1);
    if (i == 2)
      s.cmd("glRenderbufferStorageMultisample").i(kRb).i(4).i(formats[i]).i(8).i(4);
    else
      s.cmd("glRenderbufferStorage").i(kRb).i(formats[i]).i(8).i(4);
    s.cmd("glFramebufferRenderbuffer").i(kFb).i(kStencilAtt).i(kRb).i(i + 1);
  }
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  ASSERT_EQ(targets.size(), 3u);
  for (const auto& t : targets) {
    ASSERT_GE(t.name, 1u);
    ASSERT_LE(t.name, 3u);
    EXPECT_EQ(t.target, kRb);
    EXPECT_EQ(t.internal_format, formats[t.name - 1]);
    EXPECT_EQ(t.format, 0x1901u);  // STENCIL_INDEX
    EXPECT_EQ(t.type, kUByte);
    EXPECT_EQ(t.width, 8u);
    EXPECT_EQ(t.height, 4u);
    EXPECT_EQ(t.samples, t.name == 3 ? 4u : 0u);
  }
  uint32_t fmt = 0, type = 0;
  for (uint32_t f : formats) EXPECT_TRUE(journal::Journal::transferFormat(f, &fmt, &type)) << f;
}

TEST(Journal, TexturesCopiedFromTheFramebufferAreReadBack) {
  // glCopyTexImage1D/2D (2D, a cube map's six faces, a mip level) define a texture with
  // pixels that were drawn; glCopyTexSubImage2D writes drawn pixels into one glTexImage2D
  // defined: all are listed as render targets (read back), with the transfer format of their
  // internal format. A copy in a format the read-back does not know (LUMINANCE8) is not.
  constexpr uint32_t kCube = 0x8513, k1D = 0x0DE0;
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(5).names({1, 2, 3, 4, 5});
  s.cmd("glBindTexture").i(kTex2D).i(1);
  s.cmd("glCopyTexImage2D").i(kTex2D).i(0).i(0x8058).i(0).i(0).i(16).i(8).i(0);
  s.cmd("glCopyTexImage2D").i(kTex2D).i(1).i(0x8058).i(0).i(0).i(8).i(4).i(0);
  s.cmd("glBindTexture").i(kCube).i(2);
  for (uint32_t face = 0; face < 6; ++face)
    s.cmd("glCopyTexImage2D").i(0x8515 + face).i(0).i(kRGBA).i(0).i(0).i(8).i(8).i(0);
  s.cmd("glBindTexture").i(kTex2D).i(3);
  texImage(s, 0, 7);
  s.cmd("glCopyTexSubImage2D").i(kTex2D).i(0).i(0).i(0).i(0).i(0).i(1).i(1);
  s.cmd("glBindTexture").i(k1D).i(4);
  s.cmd("glCopyTexImage1D").i(k1D).i(0).i(0x8C3A).i(0).i(0).i(32).i(0);  // R11F_G11F_B10F
  s.cmd("glBindTexture").i(kTex2D).i(5);
  s.cmd("glCopyTexImage2D").i(kTex2D).i(0).i(0x8040).i(0).i(0).i(4).i(4).i(0);  // LUMINANCE8
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  auto find = [&](uint32_t name) -> const journal::Journal::RenderTarget* {
    for (const auto& t : targets)
      if (t.name == name) return &t;
    return nullptr;
  };
  EXPECT_EQ(targets.size(), 4u);
  const auto* two = find(1);
  ASSERT_TRUE(two);
  EXPECT_EQ(two->target, kTex2D);
  EXPECT_EQ(two->width, 16u);
  EXPECT_EQ(two->height, 8u);
  EXPECT_EQ(two->levels, 2u);
  EXPECT_EQ(two->format, kRGBA);
  EXPECT_EQ(two->type, kUByte);
  const auto* cube = find(2);
  ASSERT_TRUE(cube);
  EXPECT_EQ(cube->target, kCube);
  EXPECT_EQ(cube->width, 8u);
  const auto* sub = find(3);
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->target, kTex2D);
  EXPECT_EQ(sub->width, 1u);
  const auto* one = find(4);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->target, k1D);
  EXPECT_EQ(one->height, 1u);
  EXPECT_EQ(one->type, 0x8C3Bu);  // UNSIGNED_INT_10F_11F_11F_REV
  EXPECT_FALSE(find(5));
}

TEST(Journal, CopyImageSubDataWritesItsDestinationFromTheSourceAsItWas) {
  // glCopyImageSubData writes a region of the destination from the source as it is at the
  // copy: the source's upload before it stays even though a later upload replaces it, the
  // same copy made again supersedes the first (bounded), the destination is read back as a
  // render target, and a destination deleted takes its copies along.
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(2).names({1, 2});
  s.cmd("glBindTexture").i(kTex2D).i(2);
  texImage(s, 0, 9);  // the destination: 1x1 RGBA8
  s.cmd("glBindTexture").i(kTex2D).i(1);
  texImage(s, 0, 1);  // the source as the copy sees it
  auto copy = [](Stream& st) {
    st.cmd("glCopyImageSubData")
        .i(1)
        .i(kTex2D)
        .i(0)
        .i(0)
        .i(0)
        .i(0)
        .i(2)
        .i(kTex2D)
        .i(0)
        .i(0)
        .i(0)
        .i(0)
        .i(1)
        .i(1)
        .i(1);
  };
  copy(s);
  copy(s);
  texImage(s, 0, 2);  // the source replaced after the copies
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glTexImage2D"), 3u);  // the destination's, and both of the source's
  EXPECT_EQ(count(l, "glCopyImageSubData"), 1u);
  EXPECT_EQ(j.stats().unclassified, 0u);
  auto targets = j.renderTargets();
  ASSERT_EQ(targets.size(), 1u);
  EXPECT_EQ(targets[0].name, 2u);
  // Many frames of the same copy: one record.
  for (uint64_t f = 2; f < 50; ++f) {
    Stream more;
    copy(more);
    ASSERT_TRUE(j.add(more.take()));
    j.endFrame(f);
  }
  l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCopyImageSubData"), 1u);
  Stream del;
  del.cmd("glDeleteTextures").i(1).names({2});
  ASSERT_TRUE(j.add(del.take()));
  j.endFrame(50);
  l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glCopyImageSubData"), 0u);
  EXPECT_TRUE(j.renderTargets().empty());
}

TEST(Journal, CompressedTexturesWrittenByCopiesAreReadBackCompressed) {
  // A DXT1 texture (glCompressedTexImage2D, with a mip level) and an RGTC2 2D array
  // (glTexStorage3D) that glCopyImageSubData writes blocks into from an RG32UI texture are
  // read back compressed (format and type 0); a compressed texture only uploaded is not (its
  // uploads are in the journal).
  constexpr uint32_t kArray = 0x8C1A, kDxt1 = 0x83F0, kRgtc2 = 0x8DBD;
  Stream s;
  start(s);
  s.cmd("glGenTextures").i(4).names({1, 2, 3, 4});
  s.cmd("glBindTexture").i(kTex2D).i(1);
  s.cmd("glTexStorage2D").i(kTex2D).i(1).i(0x823C).i(2).i(2);  // RG32UI: one block a texel
  s.cmd("glBindTexture").i(kTex2D).i(2);
  s.cmd("glCompressedTexImage2D")
      .i(kTex2D)
      .i(0)
      .i(kDxt1)
      .i(8)
      .i(8)
      .i(0)
      .i(32)
      .p(std::vector<uint8_t>(32, 7));
  s.cmd("glCompressedTexImage2D")
      .i(kTex2D)
      .i(1)
      .i(kDxt1)
      .i(4)
      .i(4)
      .i(0)
      .i(8)
      .p(std::vector<uint8_t>(8, 7));
  s.cmd("glBindTexture").i(kArray).i(3);
  s.cmd("glTexStorage3D").i(kArray).i(1).i(kRgtc2).i(8).i(8).i(2);
  s.cmd("glBindTexture").i(kTex2D).i(4);
  s.cmd("glCompressedTexImage2D")
      .i(kTex2D)
      .i(0)
      .i(kDxt1)
      .i(4)
      .i(4)
      .i(0)
      .i(8)
      .p(std::vector<uint8_t>(8, 3));
  s.cmd("glCopyImageSubData")
      .i(1)
      .i(kTex2D)
      .i(0)
      .i(0)
      .i(0)
      .i(0)
      .i(2)
      .i(kTex2D)
      .i(0)
      .i(0)
      .i(0)
      .i(0)
      .i(2)
      .i(2)
      .i(1);
  s.cmd("glCopyImageSubData")
      .i(1)
      .i(kTex2D)
      .i(0)
      .i(0)
      .i(0)
      .i(0)
      .i(3)
      .i(kArray)
      .i(0)
      .i(0)
      .i(0)
      .i(1)
      .i(2)
      .i(2)
      .i(1);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  ASSERT_EQ(targets.size(), 2u);
  for (const auto& t : targets) {
    EXPECT_EQ(t.format, 0u) << t.name;
    EXPECT_EQ(t.type, 0u) << t.name;
    EXPECT_EQ(t.width, 8u);
    if (t.name == 2) {
      EXPECT_EQ(t.target, kTex2D);
      EXPECT_EQ(t.internal_format, kDxt1);
      EXPECT_EQ(t.levels, 2u);
    } else {
      EXPECT_EQ(t.name, 3u);
      EXPECT_EQ(t.target, kArray);
      EXPECT_EQ(t.internal_format, kRgtc2);
      EXPECT_EQ(t.depth, 2u);
    }
  }
}

TEST(JournalCalls, ACallWhosePushesOfBothKindsCrossIsRebuilt) {
  // One glCallLists whose lists push an attribute scope and then a matrix, and pop the
  // attribute scope while the matrix push is still open (popped after the join); and one
  // that pops a matrix pushed before the call while its own attribute push is open.
  Stream d;
  d.cmd("glNewList").i(10).i(0x1300);
  d.cmd("glPushAttrib").i(0x2000);  // GL_ENABLE_BIT
  d.cmd("glEnable").i(0x0B50);      // lighting: restored (off) by the pop
  d.cmd("glPushMatrix");
  d.cmd("glTranslatef").f(5).f(0).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(11).i(0x1300);
  d.cmd("glPopAttrib");
  d.cmd("glShadeModel").i(0x1D00);  // after the pop: lasts
  d.cmd("glTranslatef").f(0).f(2).f(0);
  d.cmd("glEndList");
  d.cmd("glNewList").i(12).i(0x1300);
  d.cmd("glPushAttrib").i(0x2000);
  d.cmd("glEnable").i(0x0B71);  // depth test: restored (off)
  d.cmd("glTranslatef").f(0).f(0).f(3);
  d.cmd("glPopMatrix");  // the program's push, made before the call
  d.cmd("glScalef").f(2).f(2).f(2);
  d.cmd("glPopAttrib");
  d.cmd("glEndList");
  const auto defs = d.take();
  Stream s;
  s.cmd("glTranslatef").f(1).f(0).f(0);
  s.cmd("glCallLists").i(2).i(0x1401).p({10, 11});
  Stream rest;
  rest.cmd("glTranslatef").f(0).f(4).f(0);
  rest.cmd("glPopMatrix");  // the push list 10 left open
  auto calls = s.take();
  Model m;
  m.runAll(started());
  m.runAll(defs);
  m.runAll(calls);
  EXPECT_FALSE(m.enabled[0x0B50]);
  EXPECT_EQ(m.shade, 0x1D00u);
  auto l = checkJoin({started(), defs, calls}, rest.take());
  EXPECT_EQ(count(l, "glCallLists"), 1u);
  Stream t;
  t.cmd("glTranslatef").f(1).f(0).f(0);
  t.cmd("glPushMatrix");
  t.cmd("glTranslatef").f(7).f(0).f(0);
  t.cmd("glCallLists").i(1).i(0x1401).p({12});
  Stream after;
  after.cmd("glTranslatef").f(0).f(1).f(0);
  auto l2 = checkJoin({started(), defs, t.take()}, after.take());
  EXPECT_EQ(count(l2, "glCallLists"), 1u);
}

TEST(Journal, ADefaultTextureCopiedIntoIsReadBackInItsOwnContext) {
  // glCopyTexImage2D with no texture bound defines the context's default 2D texture (name
  // 0): listed as a render target while that context is current, not for another context.
  Stream s;
  start(s);
  s.cmd("glCopyTexImage2D").i(kTex2D).i(0).i(kRGBA).i(0).i(0).i(16).i(16).i(0);
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto targets = j.renderTargets();
  ASSERT_EQ(targets.size(), 1u);
  EXPECT_EQ(targets[0].name, 0u);
  EXPECT_EQ(targets[0].target, kTex2D);
  EXPECT_EQ(targets[0].width, 16u);
  Stream other;
  other.special(nd::kRecContextCreate, {2, 0}).special(nd::kRecMakeCurrent, {2});
  ASSERT_TRUE(j.add(other.take()));
  j.endFrame(2);
  EXPECT_TRUE(j.renderTargets().empty());
}

// Query objects are streamed (docs/gl-stream.md "Queries"): a late joiner gets the names the
// program made (so its glBeginQuery / glBeginConditionalRender find them), not the queries
// and conditional renders of past frames, which leave no state behind.
TEST(Journal, QueryNamesAreKeptAndQueryBracketsAreNot) {
  constexpr uint32_t kSamplesPassed = 0x8914, kQueryWait = 0x8E13, kTimestamp = 0x8E28;
  Stream s;
  start(s);
  s.cmd("glGenQueries").i(3).names({1, 2, 3});
  s.cmd("glCreateQueries").i(kTimestamp).i(1).names({4});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  for (uint32_t frame = 2; frame < 200; ++frame) {
    Stream f;
    f.cmd("glBeginQuery").i(kSamplesPassed).i(1);
    f.cmd("glEndQuery").i(kSamplesPassed);
    f.cmd("glBeginQueryIndexed").i(kSamplesPassed).i(0).i(2);
    f.cmd("glEndQueryIndexed").i(kSamplesPassed).i(0);
    f.cmd("glQueryCounter").i(4).i(kTimestamp);
    f.cmd("glBeginConditionalRender").i(1).i(kQueryWait);
    f.cmd("glEndConditionalRender");
    if (frame == 100) f.cmd("glDeleteQueries").i(1).names({3});
    std::string err;
    ASSERT_TRUE(j.add(f.take(), &err)) << err;
    j.endFrame(frame);
  }
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glGenQueries"), 1u);     // names 1, 2 (3 is gone, its record stays)
  EXPECT_EQ(count(l, "glCreateQueries"), 1u);  // name 4
  EXPECT_EQ(count(l, "glDeleteQueries"), 0u);
  for (const char* gone : {"glBeginQuery", "glEndQuery", "glBeginQueryIndexed", "glEndQueryIndexed",
                           "glQueryCounter", "glBeginConditionalRender", "glEndConditionalRender"})
    EXPECT_EQ(count(l, gone), 0u) << gone;
  EXPECT_EQ(j.stats().unclassified, 0u);
  EXPECT_EQ(j.stats().live_objects, 3u);  // queries 1, 2 and 4
}

// Queries are per-context objects (GL never shares them): two contexts of one share group
// that both call their query 1 keep two objects, and deleting one keeps the other.
TEST(Journal, QueriesArePerContext) {
  Stream s;
  start(s);
  s.cmd("glGenQueries").i(1).names({1});
  s.special(nd::kRecContextCreate, {2, 1}).special(nd::kRecMakeCurrent, {2});
  s.cmd("glGenQueries").i(1).names({1});
  s.cmd("glDeleteQueries").i(1).names({1});
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glGenQueries"), 1u);  // context 1's
  EXPECT_EQ(j.stats().live_objects, 1u);
  Stream t;
  t.special(nd::kRecMakeCurrent, {1});
  t.cmd("glDeleteQueries").i(1).names({1});  // context 1's own query 1
  ASSERT_TRUE(j.add(t.take()));
  j.endFrame(2);
  EXPECT_EQ(count(listing(j.snapshot()), "glGenQueries"), 0u);
  EXPECT_EQ(j.stats().live_objects, 0u);
}

// Query brackets and conditional renders compiled into a display list (glBeginQuery,
// glEndQuery, glBeginConditionalRender, glEndConditionalRender are compiled, as Mesa's
// dlist.c and the compatibility profile's list of commands not compiled say; glGenQueries
// inside glNewList runs at once) are part of the list's body: kept with it, while the same
// commands outside any list are not.
TEST(Journal, QueriesCompiledIntoAListStayInItsBody) {
  constexpr uint32_t kSamplesPassed = 0x8914, kQueryWait = 0x8E13;
  Stream s;
  start(s);
  s.cmd("glGenLists").i(1).r(1);
  s.cmd("glNewList").i(1).i(0x1300);  // GL_COMPILE
  s.cmd("glGenQueries").i(1).names({7});
  s.cmd("glBeginQuery").i(kSamplesPassed).i(7);
  s.cmd("glBegin").i(7);
  s.cmd("glVertex3f").f(0).f(0).f(0);
  s.cmd("glEnd");
  s.cmd("glEndQuery").i(kSamplesPassed);
  s.cmd("glBeginConditionalRender").i(7).i(kQueryWait);
  s.cmd("glEndConditionalRender");
  s.cmd("glEndList");
  journal::Journal j;
  ASSERT_TRUE(j.add(s.take()));
  j.endFrame(1);
  for (uint32_t frame = 2; frame < 50; ++frame) {
    Stream f;
    f.cmd("glCallList").i(1);
    f.cmd("glBeginQuery").i(kSamplesPassed).i(7);
    f.cmd("glEndQuery").i(kSamplesPassed);
    f.cmd("glBeginConditionalRender").i(7).i(kQueryWait);
    f.cmd("glEndConditionalRender");
    std::string err;
    ASSERT_TRUE(j.add(f.take(), &err)) << err;
    j.endFrame(frame);
  }
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glGenQueries"), 1u);
  EXPECT_EQ(count(l, "glNewList"), 1u);
  EXPECT_EQ(count(l, "glEndList"), 1u);
  for (const char* once : {"glBeginQuery", "glEndQuery", "glBeginConditionalRender",
                           "glEndConditionalRender", "glBegin", "glVertex3f", "glEnd"})
    EXPECT_EQ(count(l, once), 1u) << once;  // the list's
  EXPECT_EQ(count(l, "glCallList"), 0u);    // a call of queries and a draw sets no state
  EXPECT_EQ(j.stats().unclassified, 0u);
  EXPECT_EQ(j.stats().live_objects, 2u);  // the list and the query
}

// The indexed GL_TRANSFORM_FEEDBACK_BUFFER bindings are the bound transform feedback
// object's: binding another buffer at the same index under the default object afterwards
// does not replace them; the capture brackets (glBegin/Pause/Resume/EndTransformFeedback)
// are not kept (their results come from draws, which are not kept either).
TEST(Journal, TransformFeedbackBufferBindingsAreTheObjects) {
  constexpr uint32_t kTf = 0x8E22, kTfBuffer = 0x8C8E, kTriangles = 4;
  Stream s;
  start(s);
  for (uint32_t n = 1; n <= 3; ++n) s.cmd("glGenTransformFeedbacks").i(1).names({n});
  s.cmd("glDeleteTransformFeedbacks").i(2).names({1, 2});
  s.cmd("glGenBuffers").i(2).names({5, 6});
  s.cmd("glBindTransformFeedback").i(kTf).i(3);
  s.cmd("glBindBufferBase").i(kTfBuffer).i(0).i(5);  // object 3's index 0
  s.cmd("glBindTransformFeedback").i(kTf).i(0);
  s.cmd("glBindBufferBase").i(kTfBuffer).i(0).i(6);  // the default object's index 0
  journal::Journal j;
  std::string err;
  ASSERT_TRUE(j.add(s.take(), &err)) << err;
  j.endFrame(1);
  for (uint32_t frame = 2; frame < 50; ++frame) {
    Stream f;
    f.cmd("glBindTransformFeedback").i(kTf).i(3);
    f.cmd("glBeginTransformFeedback").i(kTriangles);
    f.cmd("glPauseTransformFeedback");
    f.cmd("glResumeTransformFeedback");
    f.cmd("glEndTransformFeedback");
    f.cmd("glBindTransformFeedback").i(kTf).i(0);
    ASSERT_TRUE(j.add(f.take(), &err)) << err;
    j.endFrame(frame);
  }
  auto l = listing(j.snapshot());
  EXPECT_EQ(count(l, "glGenTransformFeedbacks"), 1u);  // object 3's (1 and 2 are gone)
  EXPECT_EQ(count(l, "glDeleteTransformFeedbacks"), 0u);
  EXPECT_EQ(count(l, "glBindBufferBase"), 2u);  // object 3's and the default object's
  // 3 for its binding, 0 for the default object's, and the last one (0).
  EXPECT_EQ(count(l, "glBindTransformFeedback"), 3u);
  for (const char* gone : {"glBeginTransformFeedback", "glPauseTransformFeedback",
                           "glResumeTransformFeedback", "glEndTransformFeedback"})
    EXPECT_EQ(count(l, gone), 0u) << gone;
  EXPECT_EQ(j.stats().unclassified, 0u);
  EXPECT_EQ(j.stats().live_objects, 3u);  // object 3, buffers 5 and 6
  // Object 3 has ended captures (with no program current): listed for the shim to rebuild,
  // with its buffer at index 0; the default object is not.
  auto tfs = j.transformFeedbacks();
  ASSERT_EQ(tfs.size(), 1u);
  EXPECT_EQ(tfs[0].name, 3u);
  EXPECT_EQ(tfs[0].program, 0u);
  EXPECT_EQ(tfs[0].buffers, (std::vector<uint32_t>{5}));
  Stream d;
  d.cmd("glDeleteTransformFeedbacks").i(1).names({3});
  ASSERT_TRUE(j.add(d.take(), &err)) << err;
  EXPECT_TRUE(j.transformFeedbacks().empty());
}

// The capture brackets leave in each object (the default one, name 0, included) whether a
// capture has ended in it, with which program, and whether one is active or paused now,
// with its primitive mode and program: what the shim needs to rebuild it for a late joiner.
TEST(Journal, TransformFeedbackCapturesActiveOrPausedAtTheCut) {
  constexpr uint32_t kTf = 0x8E22, kTfBuffer = 0x8C8E, kPoints = 0, kLines = 1, kTriangles = 4;
  Stream s;
  start(s);
  s.cmd("glGenTransformFeedbacks").i(1).names({3});
  s.cmd("glGenBuffers").i(3).names({5, 6, 7});
  s.cmd("glCreateProgram").r(9);
  s.cmd("glCreateProgram").r(10);
  s.cmd("glBindTransformFeedback").i(kTf).i(3);
  s.cmd("glBindBufferBase").i(kTfBuffer).i(0).i(5);
  s.cmd("glBindBufferBase").i(kTfBuffer).i(1).i(6);  // a separate-attributes capture's second
  s.cmd("glUseProgram").i(9);
  s.cmd("glBeginTransformFeedback").i(kTriangles);
  s.cmd("glEndTransformFeedback");
  s.cmd("glBindTransformFeedback").i(kTf).i(0);
  s.cmd("glBindBufferBase").i(kTfBuffer).i(2).i(7);  // the default object's index 2
  journal::Journal j;
  std::string err;
  ASSERT_TRUE(j.add(s.take(), &err)) << err;
  j.endFrame(1);
  auto tfs = j.transformFeedbacks();
  ASSERT_EQ(tfs.size(), 1u);  // nothing captured into the default object yet
  EXPECT_EQ(tfs[0].name, 3u);
  EXPECT_TRUE(tfs[0].captured);
  EXPECT_FALSE(tfs[0].active);
  EXPECT_EQ(tfs[0].program, 9u);
  EXPECT_EQ(tfs[0].buffers, (std::vector<uint32_t>{5, 6}));
  // Object 3 begun again with program 10 and paused (a second glBegin while active is GL's
  // error and changes nothing); the default object's capture runs at the cut.
  Stream f;
  f.cmd("glBindTransformFeedback").i(kTf).i(3);
  f.cmd("glUseProgram").i(10);
  f.cmd("glBeginTransformFeedback").i(kPoints);
  f.cmd("glBeginTransformFeedback").i(kLines);
  f.cmd("glDrawArrays").i(kPoints).i(0).i(3);  // captured into object 3
  f.cmd("glPauseTransformFeedback");
  f.cmd("glBindTransformFeedback").i(kTf).i(0);
  f.cmd("glBeginTransformFeedback").i(kLines);
  f.cmd("glClear").i(0x4000);  // not a draw: the default object's capture wrote nothing
  ASSERT_TRUE(j.add(f.take(), &err)) << err;
  j.endFrame(2);
  tfs = j.transformFeedbacks();
  ASSERT_EQ(tfs.size(), 2u);
  EXPECT_EQ(tfs[0].name, 0u);  // the default object first
  EXPECT_FALSE(tfs[0].captured);
  EXPECT_TRUE(tfs[0].active);
  EXPECT_FALSE(tfs[0].paused);
  EXPECT_EQ(tfs[0].primitive_mode, kLines);
  EXPECT_EQ(tfs[0].active_program, 10u);
  EXPECT_EQ(tfs[0].buffers, (std::vector<uint32_t>{0, 0, 7}));
  EXPECT_FALSE(tfs[0].drawn);
  EXPECT_EQ(tfs[1].name, 3u);
  EXPECT_TRUE(tfs[1].drawn);
  EXPECT_TRUE(tfs[1].captured);
  EXPECT_EQ(tfs[1].program, 9u);  // the last ended capture's
  EXPECT_TRUE(tfs[1].active);
  EXPECT_TRUE(tfs[1].paused);
  EXPECT_EQ(tfs[1].primitive_mode, kPoints);
  EXPECT_EQ(tfs[1].active_program, 10u);
  // The brackets are still not kept in the snapshot (the shim appends what they leave).
  auto l = listing(j.snapshot());
  for (const char* gone : {"glBeginTransformFeedback", "glPauseTransformFeedback",
                           "glResumeTransformFeedback", "glEndTransformFeedback"})
    EXPECT_EQ(count(l, gone), 0u) << gone;
  // A draw while object 3 is paused and the default object's capture runs: the default
  // object's; a draw under no running capture: none.
  Stream d;
  d.cmd("glBegin").i(kPoints);
  d.cmd("glEnd");
  ASSERT_TRUE(j.add(d.take(), &err)) << err;
  tfs = j.transformFeedbacks();
  EXPECT_TRUE(tfs[0].drawn);
  EXPECT_TRUE(tfs[1].drawn);
  // Ended: the default object's with program 10; object 3 resumed and ended, then begun
  // again with program 9 and ended.
  Stream e;
  e.cmd("glEndTransformFeedback");
  e.cmd("glBindTransformFeedback").i(kTf).i(3);
  e.cmd("glResumeTransformFeedback");
  e.cmd("glEndTransformFeedback");
  e.cmd("glEndTransformFeedback");  // not active: GL's error, changes nothing
  e.cmd("glUseProgram").i(9);
  e.cmd("glBeginTransformFeedback").i(kTriangles);  // object 3 again: nothing drawn yet
  e.cmd("glPauseTransformFeedback");
  e.cmd("glDrawArrays").i(kPoints).i(0).i(3);  // while paused: not captured
  e.cmd("glResumeTransformFeedback");
  ASSERT_TRUE(j.add(e.take(), &err)) << err;
  tfs = j.transformFeedbacks();
  ASSERT_EQ(tfs.size(), 2u);
  EXPECT_TRUE(tfs[1].active);
  EXPECT_FALSE(tfs[1].drawn);
  EXPECT_EQ(tfs[1].active_program, 9u);
  Stream e2;
  e2.cmd("glEndTransformFeedback");
  e2.cmd("glUseProgram").i(10);
  ASSERT_TRUE(j.add(e2.take(), &err)) << err;
  tfs = j.transformFeedbacks();
  ASSERT_EQ(tfs.size(), 2u);
  for (const auto& t : tfs) {
    EXPECT_TRUE(t.captured) << t.name;
    EXPECT_FALSE(t.active) << t.name;
    EXPECT_FALSE(t.paused) << t.name;
    EXPECT_EQ(t.program, t.name == 0 ? 10u : 9u) << t.name;  // current at each glEnd
  }
}

// The bytes per vertex a program's capture writes into each buffer index, from its
// varyings: interleaved, separate, gl_SkipComponents1-4, gl_NextBuffer, doubles, matrices.
TEST(Journal, FeedbackStridesOfSeparateSkippedNextBufferAndDoubleVaryings) {
  using V = journal::Journal::FeedbackVarying;
  constexpr uint32_t kInterleaved = 0x8C8C, kSeparate = 0x8C8D, kNone = 0;
  constexpr uint32_t kFloat = 0x1406, kVec3 = 0x8B51, kVec4 = 0x8B52, kIvec2 = 0x8B53;
  constexpr uint32_t kDouble = 0x140A, kDvec2 = 0x8FFC, kDvec3 = 0x8FFD, kDmat4 = 0x8F48;
  constexpr uint32_t kMat3x4 = 0x8B68;
  auto strides = [](uint32_t mode, std::vector<V> v) {
    return journal::Journal::feedbackStrides(mode, v);
  };
  using S = std::vector<uint32_t>;
  EXPECT_EQ(strides(kInterleaved, {{"pos", kVec4, 1}, {"col", kVec4, 1}}), (S{32}));
  EXPECT_EQ(strides(kSeparate, {{"pos", kVec4, 1}, {"n", kVec3, 1}, {"w", kFloat, 3}}),
            (S{16, 12, 12}));
  EXPECT_EQ(strides(kInterleaved, {{"pos", kVec4, 1},
                                   {"gl_SkipComponents2", kNone, 2},
                                   {"gl_NextBuffer", kNone, 0},
                                   {"dc", kDvec2, 1},
                                   {"gl_SkipComponents1", kNone, 1},
                                   {"gl_SkipComponents3", kNone, 3},
                                   {"gl_NextBuffer", kNone, 0},
                                   {"gl_NextBuffer", kNone, 0},
                                   {"id", kIvec2, 1}}),
            (S{24, 32, 0, 8}));
  EXPECT_EQ(strides(kInterleaved, {{"gl_NextBuffer", kNone, 0}, {"p", kVec4, 1}}), (S{0, 16}));
  EXPECT_EQ(strides(kInterleaved, {{"gl_SkipComponents4", kNone, 4}}), (S{16}));
  EXPECT_EQ(strides(kSeparate, {{"d", kDouble, 3}, {"m", kDmat4, 1}, {"v", kDvec3, 2}}),
            (S{24, 128, 48}));
  EXPECT_EQ(strides(kInterleaved, {{"m", kMat3x4, 1}, {"d", kDouble, 1}}), (S{56}));
  // Not known: a type, a skip past 4, special names in separate mode, another mode.
  EXPECT_TRUE(strides(kInterleaved, {{"pos", kVec4, 1}, {"b", 0x8B56 /* BOOL */, 1}}).empty());
  EXPECT_TRUE(strides(kInterleaved, {{"gl_SkipComponents5", kNone, 5}}).empty());
  EXPECT_TRUE(strides(kSeparate, {{"p", kVec4, 1}, {"gl_SkipComponents1", kNone, 1}}).empty());
  EXPECT_TRUE(strides(kSeparate, {{"p", kVec4, 1}, {"gl_NextBuffer", kNone, 0}}).empty());
  EXPECT_TRUE(strides(0x1234, {{"p", kVec4, 1}}).empty());
  EXPECT_TRUE(strides(kInterleaved, {{"p", kVec4, 0}}).empty());
  EXPECT_TRUE(strides(kInterleaved, {}).empty());
}

// A display list keeps the query names its brackets give, and GL resolves them when the list
// runs; a slave maps them when it compiles the list. A query deleted after the list was
// compiled and generated again under the same name must be generated before the list in the
// snapshot, or the joiner's list runs a query that is none of the program's. Checked with a
// model of a joining slave: names mapped at each glGen (a lowest-free allocator, as Mesa's),
// list bodies mapped when compiled.
TEST(Journal, AQueryNameReusedAfterAListNamedItIsGeneratedBeforeTheList) {
  constexpr uint32_t kSamples = 0x8914, kWait = 0x8E13, kCompile = 0x1300;
  auto gen = [](Stream& s, uint32_t n) { s.cmd("glGenQueries").i(1).names({n}); };
  auto del = [](Stream& s, uint32_t n) { s.cmd("glDeleteQueries").i(1).names({n}); };
  Stream s;
  start(s);
  for (uint32_t n = 1; n <= 4; ++n) gen(s, n);
  del(s, 1);
  del(s, 2);
  s.cmd("glGenQueries").i(3).names({5, 6, 9});  // 6 named by the list, never deleted
  s.cmd("glNewList").i(7).i(kCompile);
  s.cmd("glBeginQuery").i(kSamples).i(3);
  s.cmd("glEndQuery").i(kSamples);
  s.cmd("glBeginQueryIndexed").i(kSamples).i(0).i(6);
  s.cmd("glEndQueryIndexed").i(kSamples).i(0);
  s.cmd("glBeginConditionalRender").i(4).i(kWait);
  s.cmd("glEndConditionalRender");
  s.cmd("glEndList");
  journal::Journal j;
  std::string err;
  ASSERT_TRUE(j.add(s.take(), &err)) << err;
  j.endFrame(1);
  // Frame 2: 3 and 4 deleted, the program generates 1..4 again (its GL reuses the lowest
  // free names) and deletes 1 and 2: 3 and 4 are new queries, which the list now names.
  Stream f;
  del(f, 3);
  del(f, 4);
  for (uint32_t n = 1; n <= 4; ++n) gen(f, n);
  del(f, 1);
  del(f, 2);
  ASSERT_TRUE(j.add(f.take(), &err)) << err;
  j.endFrame(2);
  for (bool compacted : {false, true}) {
    if (compacted) j.compact();
    const std::vector<uint8_t> snap = j.snapshot();
    // The joining slave: its GL hands out the lowest free name.
    std::map<uint32_t, uint32_t> map;  // master -> slave
    std::vector<bool> used(16, false);
    std::vector<uint32_t> compiled;  // the slave names the list's brackets name
    bool in_list = false;
    size_t pos = 0;
    while (pos + 8 <= snap.size()) {
      ByteReader h(std::span<const uint8_t>(snap.data() + pos, 8));
      const uint16_t id = h.u16();
      h.u16();
      const uint32_t len = h.u32();
      ByteReader b(std::span<const uint8_t>(snap.data() + pos + 8, len));
      pos += 8 + len;
      if (id == 0 || id > gl::kCommandCount) continue;
      const std::string name = gl::kCommands[id].name;
      auto mapped = [&](uint32_t m) { return map.count(m) ? map[m] : m; };
      if (name == "glGenQueries" || name == "glDeleteQueries") {
        const uint32_t n = b.u32();
        b.u32();
        for (uint32_t k = 0; k < n; ++k) {
          const uint32_t m = b.u32();
          if (name == "glGenQueries") {
            uint32_t v = 1;
            while (used[v]) ++v;
            used[v] = true;
            map[m] = v;
          } else if (map.count(m)) {
            used[map[m]] = false;
            map.erase(m);
          }
        }
      } else if (name == "glNewList") {
        in_list = true;
      } else if (name == "glEndList") {
        in_list = false;
      } else if (in_list && name == "glBeginQuery") {
        b.u32();
        compiled.push_back(mapped(b.u32()));
      } else if (in_list && name == "glBeginQueryIndexed") {
        b.u32();
        b.u32();
        compiled.push_back(mapped(b.u32()));
      } else if (in_list && name == "glBeginConditionalRender") {
        compiled.push_back(mapped(b.u32()));
      }
    }
    ASSERT_EQ(compiled.size(), 3u) << compacted;
    ASSERT_TRUE(map.count(3) && map.count(4) && map.count(6)) << compacted;
    EXPECT_EQ(compiled[0], map[3]) << compacted;  // the program's query 3 now
    EXPECT_EQ(compiled[1], map[6]) << compacted;
    EXPECT_EQ(compiled[2], map[4]) << compacted;
    EXPECT_EQ(map.size(), 5u) << compacted;  // 3, 4, 5, 6 and 9
    auto l = listing(snap);
    EXPECT_EQ(count(l, "glGenQueries"), 3u) << compacted;  // 5, 6 and 9's, the new 3's and 4's
    EXPECT_EQ(count(l, "glDeleteQueries"), 0u) << compacted;
  }
}
