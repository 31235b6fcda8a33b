// Writes fuzz_glstream's seed corpus (tests/fuzz/corpus/glstream): the raw command bytes of
// recorded frames, and hand-made records that reach each decoder path.
//   glstream_seeds frames FILE.glcs OUT_DIR [N]   the first N (default 3) frames of a recording,
//                                                 named STEM_frameK after the file
//   glstream_seeds edges OUT_DIR                  the hand-made cases
// Record a file with: Xvfb :N & DISPLAY=:N build/tools/glcave record -o g.glcs --frames 5 --
// glxgears
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gl_model.h"
#include "netdriver/glcs_file.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"
#include "protocol/noglp.h"

namespace {

using namespace glcave;

bool writeFile(const std::string& path, const std::vector<uint8_t>& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  bool ok = std::fwrite(b.data(), 1, b.size(), f) == b.size();
  return std::fclose(f) == 0 && ok;
}

int frames(const char* file, const std::string& out, unsigned want) {
  // Seeds are named after the recording: glxgears.glcs gives glxgears_frame0, ...
  std::string stem = file;
  if (auto slash = stem.rfind('/'); slash != std::string::npos) stem = stem.substr(slash + 1);
  if (auto dot = stem.rfind('.'); dot != std::string::npos) stem.resize(dot);
  if (stem.size() > 100) stem.resize(100);
  glcs::Reader reader;
  std::string err;
  if (!reader.open(file, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  unsigned n = 0;
  bool ok = true;
  noglp::FrameReader fr([&](noglp::FrameReader::Frame&& f) {
    if (n >= want) return;
    char name[160];
    std::snprintf(name, sizeof name, "/%s_frame%u", stem.c_str(), n++);
    ok = writeFile(out + name, f.commands) && ok;
    std::printf("%s: %zu bytes, %u commands\n", name + 1, f.commands.size(), f.command_count);
  });
  std::vector<uint8_t> msg;
  while (n < want) {
    auto r = reader.next(msg, &err);
    if (r == glcs::Reader::Result::kEnd) break;
    if (r == glcs::Reader::Result::kError || !fr.feed(msg, &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
  }
  return ok ? 0 : 1;
}

// Records built the way the shim's encoder builds them (docs/gl-stream.md).
struct Stream {
  std::vector<uint8_t> bytes;
  size_t start = 0;
  Stream& begin(const char* gl_name) { return beginId(gl::commandId(gl_name)); }
  Stream& beginId(uint16_t id) {
    if (id == 0) {
      std::fprintf(stderr, "glstream_seeds: no such command in the model\n");
      std::exit(1);
    }
    start = bytes.size();
    w().u16(id);
    w().u16(0);
    w().u32(0);
    return *this;
  }
  Stream& end() {
    w().patchU32(start + 4, static_cast<uint32_t>(bytes.size() - start - nd::kRecordHeaderSize));
    return *this;
  }
  Stream& u32(uint32_t v) {
    w().u32(v);
    return *this;
  }
  Stream& f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    return u32(u);
  }
  Stream& ptr(const void* p, uint32_t n) {
    w().u32(n);
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
    return *this;
  }
  Stream& offset(uint64_t off) {
    w().u32(nd::kPtrOffset);
    w().u64(off);
    return *this;
  }
  Stream& null() { return u32(nd::kPtrNull); }
  // One string of glShaderSource: u32 n, then n bytes (no NUL).
  Stream& text(const char* t) {
    auto n = static_cast<uint32_t>(std::strlen(t));
    w().u32(n);
    bytes.insert(bytes.end(), t, t + n);
    return *this;
  }
  Stream& size(uint32_t w_, uint32_t h) {
    beginId(nd::kRecDrawableSize);
    return u32(w_).u32(h).end();
  }
  ByteWriter w() { return ByteWriter(bytes); }
};

int edges(const std::string& out) {
  const float light[4] = {1, 2, 3, 1};
  const uint8_t rgba[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 9, 9, 9, 9};
  const uint32_t two[2] = {7, 8};
  const uint8_t lists[3] = {1, 2, 3};
  struct Case {
    const char* name;
    Stream s;
  };
  std::vector<Case> cases;
  auto add = [&](const char* name) -> Stream& { return cases.emplace_back(Case{name, {}}).s; };

  add("empty");
  add("clear")
      .size(300, 300)
      .begin("glClearColor")
      .f32(0)
      .f32(0)
      .f32(0)
      .f32(1)
      .end()
      .begin("glClear")
      .u32(0x4100)
      .end();
  add("contexts")
      .beginId(nd::kRecContextCreate)
      .u32(1)
      .u32(0)
      .end()
      .beginId(nd::kRecContextCreate)
      .u32(2)
      .u32(1)
      .end()
      .beginId(nd::kRecMakeCurrent)
      .u32(2)
      .end()
      .beginId(nd::kRecMakeCurrent)
      .u32(0)
      .end()
      .beginId(nd::kRecContextDestroy)
      .u32(2)
      .end();
  add("special_short").beginId(nd::kRecMakeCurrent).end();
  add("drawable_huge").size(70000, 1);
  Stream& hdr = add("header_truncated");
  hdr.size(1, 1);
  hdr.bytes.insert(hdr.bytes.end(), {1, 0, 0});
  Stream& past = add("length_past_end");
  past.begin("glClear").u32(0x4000).end();
  past.w().patchU32(4, 64);
  add("unknown_id").beginId(0xFFFF).u32(1).end();
  add("id_past_model").beginId(static_cast<uint16_t>(gl::kCommandCount + 1)).end();
  add("local_command").begin("glGetError").end();
  add("lightfv").begin("glLightfv").u32(0x4000).u32(0x1203).ptr(light, 16).end();
  add("lightfv_short").begin("glLightfv").u32(0x4000).u32(0x1203).ptr(light, 8).end();
  add("lightfv_left_over").begin("glLightfv").u32(0x4000).u32(0x1205).ptr(light, 4).u32(0).end();
  add("textures")
      .begin("glGenTextures")
      .u32(2)
      .ptr(two, 8)
      .end()
      .begin("glBindTexture")
      .u32(0x0DE1)
      .u32(8)
      .end()
      .begin("glTexImage2D")
      .u32(0x0DE1)
      .u32(0)
      .u32(0x1908)
      .u32(2)
      .u32(2)
      .u32(0)
      .u32(0x1908)
      .u32(0x1401)
      .ptr(rgba, 16)
      .end()
      .begin("glTexImage2D")
      .u32(0x0DE1)
      .u32(0)
      .u32(0x1908)
      .u32(2)
      .u32(2)
      .u32(0)
      .u32(0x1908)
      .u32(0x1401)
      .offset(64)
      .end()
      .begin("glDeleteTextures")
      .u32(2)
      .ptr(two, 8)
      .end();
  add("teximage_short")
      .begin("glTexImage2D")
      .u32(0x0DE1)
      .u32(0)
      .u32(0x1908)
      .u32(4)
      .u32(4)
      .u32(0)
      .u32(0x1908)
      .u32(0x1401)
      .ptr(rgba, 16)
      .end();
  add("call_lists").begin("glCallLists").u32(3).u32(0x1401).ptr(lists, 3).end();
  add("shader")
      .begin("glCreateShader")
      .u32(0x8B31)
      .u32(5)
      .end()
      .begin("glShaderSource")
      .u32(5)
      .u32(2)
      .text("void ")
      .text("main(){}")
      .end();
  add("attrib_location").begin("glBindAttribLocation").u32(5).u32(0).ptr("pos", 4).end();
  add("attrib_location_no_nul").begin("glBindAttribLocation").u32(5).u32(0).ptr("pos", 3).end();
  add("buffer_data")
      .begin("glGenBuffers")
      .u32(1)
      .ptr(two, 4)
      .end()
      .begin("glBindBuffer")
      .u32(0x8892)
      .u32(7)
      .end()
      .begin("glBufferData")
      .u32(0x8892)
      .u32(16)
      .u32(0)
      .ptr(rgba, 16)
      .u32(0x88E4)
      .end()
      .begin("glBufferData")
      .u32(0x8892)
      .u32(16)
      .u32(0)
      .null()
      .u32(0x88E4)
      .end();
  add("draw_elements_offset").begin("glDrawElements").u32(4).u32(3).u32(0x1403).offset(0).end();
  add("gen_negative").begin("glGenTextures").u32(0xFFFFFFFF).ptr(two, 0).end();
  // ClientArray: attribute 1, 4 x GL_UNSIGNED_BYTE normalized, stride 4, from vertex 2.
  add("client_array")
      .beginId(nd::kRecClientArray)
      .u32(1)
      .u32(4)
      .u32(0x1401)
      .u32(1)
      .u32(4)
      .u32(8)
      .u32(0)
      .ptr(rgba, 16)
      .end();
  add("client_array_texcoord_unit1")
      .beginId(nd::kRecClientArray)
      .u32(nd::kArrayFixed | nd::kFixedTexCoord << 8 | 1)
      .u32(2)
      .u32(0x1406)
      .u32(0)
      .u32(0)
      .u32(0)
      .u32(0)
      .ptr(light, 16)
      .end();
  add("client_array_offset_tag")
      .beginId(nd::kRecClientArray)
      .u32(0)
      .u32(2)
      .u32(0x1406)
      .u32(0)
      .u32(0)
      .u32(0)
      .u32(0)
      .offset(64)
      .end();
  add("client_array_short").beginId(nd::kRecClientArray).u32(0).u32(2).end();
  // Indirect draws with their commands in the record (client memory on the master): two
  // packed arrays commands, the same with one command's bytes missing, and an offset where no
  // indirect buffer is bound.
  const uint32_t cmds[8] = {3, 1, 0, 0, 3, 2, 1, 0};
  add("indirect_client_commands")
      .begin("glMultiDrawArraysIndirect")
      .u32(4)
      .ptr(cmds, 32)
      .u32(2)
      .u32(0)
      .end();
  add("indirect_commands_short")
      .begin("glMultiDrawArraysIndirect")
      .u32(4)
      .ptr(cmds, 16)
      .u32(2)
      .u32(0)
      .end();
  add("indirect_offset_unbound").begin("glDrawArraysIndirect").u32(4).offset(16).end();
  add("buffer_write").beginId(nd::kRecBufferWrite).u32(7).u32(16).u32(0).ptr(rgba, 16).end();
  add("buffer_write_left_over")
      .beginId(nd::kRecBufferWrite)
      .u32(7)
      .u32(0)
      .u32(0)
      .ptr(rgba, 4)
      .u32(1)
      .end();

  for (auto& c : cases)
    if (!writeFile(out + "/" + c.name, c.s.bytes)) {
      std::fprintf(stderr, "glstream_seeds: cannot write %s/%s\n", out.c_str(), c.name);
      return 1;
    }
  std::printf("%zu hand-made cases in %s\n", cases.size(), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "frames") == 0)
    return frames(argv[2], argv[3], argc > 4 ? static_cast<unsigned>(std::atoi(argv[4])) : 3);
  if (argc == 3 && std::strcmp(argv[1], "edges") == 0) return edges(argv[2]);
  std::fprintf(
      stderr,
      "usage: glstream_seeds frames FILE.glcs OUT_DIR [N] | glstream_seeds edges OUT_DIR\n");
  return 2;
}
