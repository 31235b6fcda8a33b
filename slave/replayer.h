// The slave's GL replayer: decodes the command records of one frame (docs/gl-stream.md),
// checks every length and count against the record, maps object names from the master's to
// its own, and calls GL through function pointers from a resolver (Display::getProcAddress
// in the slave; fakes in the unit tests, which need no GL). The decoder of GL commands is
// generated (replay_decode.cpp from netdriver/gen/glgen.py).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "protocol/bytes.h"

namespace glcave::replay {

using glcave::ByteReader;

// Object types with their own name space (semantics.txt KIND).
enum class NameKind : uint8_t {
  k_texture,
  k_buffer,
  k_program,
  k_shader,
  k_list,
  k_framebuffer,
  k_renderbuffer,
  k_sampler,
  k_vertexarray,
  k_transformfeedback,
  k_pipeline,
  k_query,
  kCount
};

// Master name -> slave name, per kind. A name without an entry maps to itself (GL lets
// programs pick names without glGen*).
// Most names one glGenLists-style call may create on the slave.
inline constexpr int64_t kMaxNameRange = 1 << 20;

class NameMaps {
 public:
  uint32_t map(NameKind k, uint32_t master) const {
    const auto& m = maps_[static_cast<size_t>(k)];
    auto it = m.find(master);
    return it == m.end() ? master : it->second;
  }
  void set(NameKind k, uint32_t master, uint32_t slave) {
    if (master != 0) maps_[static_cast<size_t>(k)][master] = slave;
  }
  void erase(NameKind k, uint32_t master) { maps_[static_cast<size_t>(k)].erase(master); }
  // Erases masters first .. first + count - 1, in time bounded by the map's size (a program
  // may delete a huge range it never created).
  void eraseRange(NameKind k, uint32_t first, int64_t count) {
    auto& m = maps_[static_cast<size_t>(k)];
    if (count <= 0) return;
    if (static_cast<uint64_t>(count) <= m.size()) {
      for (int64_t i = 0; i < count; ++i) m.erase(first + static_cast<uint32_t>(i));
      return;
    }
    for (auto it = m.begin(); it != m.end();) {
      uint64_t off = static_cast<uint64_t>(it->first) - first;
      it = (it->first >= first && off < static_cast<uint64_t>(count)) ? m.erase(it) : std::next(it);
    }
  }
  size_t size(NameKind k) const { return maps_[static_cast<size_t>(k)].size(); }

 private:
  std::array<std::unordered_map<uint32_t, uint32_t>, static_cast<size_t>(NameKind::kCount)> maps_;
};

// The name maps that apply in the current context: objects GL shares between contexts
// (textures, buffers, programs, shaders, display lists, renderbuffers, samplers) map per share
// group (a context created sharing another joins that one's group), container objects that GL
// never shares (vertex arrays, framebuffers, transform feedbacks, program pipelines, queries)
// per context, so two unshared master contexts that both call their VAO 1 stay apart.
class ContextNames {
 public:
  static bool perContext(NameKind k) {
    return k == NameKind::k_vertexarray || k == NameKind::k_framebuffer ||
           k == NameKind::k_transformfeedback || k == NameKind::k_pipeline ||
           k == NameKind::k_query;
  }
  uint32_t map(NameKind k, uint32_t master) const { return of(k).map(k, master); }
  void set(NameKind k, uint32_t master, uint32_t slave) { of(k).set(k, master, slave); }
  void erase(NameKind k, uint32_t master) { of(k).erase(k, master); }
  void eraseRange(NameKind k, uint32_t first, int64_t count) { of(k).eraseRange(k, first, count); }
  size_t size(NameKind k) const { return of(k).size(k); }

  // Context records (ids as in docs/gl-stream.md; context 1 exists before any record).
  void created(uint32_t ctx, uint32_t share) { group_[ctx] = share ? groupOf(share) : ctx; }
  void current(uint32_t ctx) { ctx_ = ctx; }
  void destroyed(uint32_t ctx) {
    uint32_t g = groupOf(ctx);
    per_ctx_.erase(ctx);
    group_.erase(ctx);
    bool used = false;
    for (const auto& [c, cg] : group_) used = used || cg == g;
    if (!used && g != groupOf(ctx_)) per_group_.erase(g);
  }

 private:
  uint32_t groupOf(uint32_t ctx) const {
    auto it = group_.find(ctx);
    return it == group_.end() ? ctx : it->second;
  }
  // Looked up per call (no cached pointers, so a copied Replayer stays right).
  NameMaps& of(NameKind k) const {
    return perContext(k) ? per_ctx_[ctx_] : per_group_[groupOf(ctx_)];
  }

  uint32_t ctx_ = 1;
  std::unordered_map<uint32_t, uint32_t> group_;  // context -> share group (its first context)
  mutable std::unordered_map<uint32_t, NameMaps> per_ctx_;
  mutable std::unordered_map<uint32_t, NameMaps> per_group_;
};

// A decoded pointer parameter: bytes carried in the record, a buffer offset, or null.
struct Ptr {
  const void* data = nullptr;
  size_t size = 0;
  bool bytes = false;  // data points at `size` carried bytes (else: null or an offset)
};

class Replayer {
 public:
  using Resolver = std::function<void*(const char*)>;
  // Context and drawable records; unset hooks ignore the record.
  struct Hooks {
    std::function<bool(uint32_t ctx, uint32_t share)> create_context;
    std::function<bool(uint32_t ctx)> make_current;  // ctx 0: none
    std::function<void(uint32_t ctx)> destroy_context;
    std::function<void(uint32_t width, uint32_t height)> drawable_size;
    // glcaveCameraMatrices: the program's view and projection, column-major.
    std::function<void(const float* view, const float* projection)> camera;
  };
  struct Stats {
    uint64_t frames = 0;
    uint64_t frames_failed = 0;
    uint64_t commands = 0;
    uint64_t missing_calls = 0;  // commands the local GL does not have (skipped)
  };

  explicit Replayer(Resolver resolve) : Replayer(std::move(resolve), Hooks{}) {}
  Replayer(Resolver resolve, Hooks hooks);

  // Replays the records of one frame. On a malformed record stops, returns false and sets
  // *error to one line naming the frame, the record number, the command and the offset,
  // e.g. "replay: frame 7, record 12 (glLightfv) at offset 344: params: 8 bytes, expected 16".
  bool replayFrame(uint64_t frame, std::span<const uint8_t> commands, std::string* error);

  ContextNames& names() { return names_; }
  const Stats& stats() const { return stats_; }
  // Commands skipped because the local GL lacks them, by name (logged once each).
  const std::vector<std::string>& missingNames() const { return missing_names_; }

  // ---- used by the generated decoder
  bool decodeGl(uint16_t id, ByteReader& r);
  void* proc(uint16_t id);
  Ptr readPtr(ByteReader& r, const char* what);
  bool readStrings(ByteReader& r, int count, std::vector<const char*>& ptrs,
                   std::vector<int>& lens);
  const uint32_t* u32Array(const Ptr& p, size_t n);
  uint32_t* scratchU32(size_t n);
  size_t pixelBytes(uint32_t format, uint32_t type, int64_t w, int64_t h, int64_t d, bool three_d);
  // glMultiDrawElements' index pointers (docs/gl-stream.md): *out gets drawcount pointers,
  // offsets into the element buffer or into the carried indices (counts: drawcount checked
  // already). False, with bad()'s error, when the bytes do not hold what the counts say.
  bool multiIndices(ByteReader& r, const Ptr& p, const int32_t* counts, uint32_t type,
                    int32_t drawcount, const void* const** out);
  // An indirect draw's commands (docs/gl-stream.md): *out gets the offset into the bound
  // GL_DRAW_INDIRECT_BUFFER, or a pointer to the carried commands (`cmd_bytes` each, drawcount
  // of them `stride` apart). False, with bad()'s error, when the bytes do not hold what
  // drawcount and stride say, or the form does not fit the indirect buffer binding.
  bool indirectCommands(ByteReader& r, const Ptr& p, uint32_t cmd_bytes, int64_t drawcount,
                        int64_t stride, const void** out);
  // A pointer of the `attrib` rule (glVertexAttribPointer and the like) that travels as an
  // offset: GL takes it as one only while a buffer is bound at `binding` (a GL_*_BINDING);
  // with none it would be a client address, and an offset from the stream must never be
  // dereferenced. False, with bad()'s error, for a non-null offset and no buffer bound.
  bool attribOffset(ByteReader& r, const Ptr& p, uint32_t binding, const char* what);
  // glGetQueryObject*'s params (semantics.txt rule querybuffer): an offset into this slave's
  // bound GL_QUERY_BUFFER. False, with bad()'s error, for carried bytes or with no query
  // buffer bound here (GL would write the result to the offset as an address).
  bool queryBufferOffset(ByteReader& r, const Ptr& p, const char* what);
  bool bad(ByteReader& r, const std::string& what);
  bool badSize(ByteReader& r, const char* what, size_t got);
  bool missing(uint16_t id);
  bool unknown(uint16_t id);
  // Uniform locations (UniformLocation records): the slave's location of the master's
  // `location` in slave program `program` (itself when never reported; -1 stays -1).
  int32_t uniformLocation(uint32_t program, int32_t location) const;
  uint32_t currentProgram() const;
  void setCurrentProgram(uint32_t program);  // after glUseProgram, per context
  void forgetUniforms(uint32_t program);     // after glLinkProgram / glDeleteProgram

 private:
  bool special(uint16_t id, ByteReader& r);
  bool clientArray(ByteReader& r);
  bool bufferWrite(ByteReader& r);
  bool uniformLocationRecord(ByteReader& r);
  // The replayer's own buffer holding client array `array` of the current context.
  uint32_t arrayBuffer(uint32_t array);
  void* scratch(size_t bytes);
  std::string where(size_t offset) const;

  Resolver resolve_;
  Hooks hooks_;
  ContextNames names_;
  std::vector<void*> procs_;
  std::vector<uint8_t> resolved_;
  std::vector<std::vector<uint64_t>> scratch_;
  size_t scratch_used_ = 0;
  Stats stats_;
  std::vector<std::string> missing_names_;
  // Where the record being decoded is.
  uint64_t frame_ = 0;
  uint64_t record_ = 0;
  uint16_t id_ = 0;
  size_t record_offset_ = 0;  // of the record header in the frame
  std::string error_;
  uint32_t current_ctx_ = 1;  // the master's context id (MakeCurrent), 1 before any
  std::unordered_map<uint64_t, uint32_t> array_buffers_;    // (ctx << 32 | array) -> buffer
  std::unordered_map<uint32_t, uint32_t> current_program_;  // ctx -> slave program
  // slave program -> (master location -> slave location)
  std::unordered_map<uint32_t, std::unordered_map<int32_t, int32_t>> uniforms_;
};

}  // namespace glcave::replay
