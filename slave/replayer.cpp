#include "slave/replayer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "gl_model.h"
#include "netdriver/gl_sizes.h"
#include "netdriver/recorder_format.h"

namespace glcave::replay {

Replayer::Replayer(Resolver resolve, Hooks hooks)
    : resolve_(std::move(resolve)),
      hooks_(std::move(hooks)),
      procs_(gl::kCommandCount + 1, nullptr),
      resolved_(gl::kCommandCount + 1, 0) {}

std::string Replayer::where(size_t offset) const {
  std::string name = (id_ >= 1 && id_ <= gl::kCommandCount) ? gl::kCommands[id_].name
                     : id_ >= 0xFF00                        ? "special record"
                                                            : "unknown command";
  return "replay: frame " + std::to_string(frame_) + ", record " + std::to_string(record_) + " (" +
         name + ", id " + std::to_string(id_) + ") at offset " + std::to_string(offset);
}

bool Replayer::replayFrame(uint64_t frame, std::span<const uint8_t> commands, std::string* error) {
  frame_ = frame;
  record_ = 0;
  size_t pos = 0;
  bool ok = true;
  while (pos < commands.size()) {
    record_offset_ = pos;
    id_ = 0;
    if (commands.size() - pos < nd::kRecordHeaderSize) {
      error_ = where(pos) + ": truncated record header (" + std::to_string(commands.size() - pos) +
               " of 8 bytes)";
      ok = false;
      break;
    }
    ByteReader h(commands.subspan(pos, nd::kRecordHeaderSize));
    id_ = h.u16();
    h.u16();  // flags: none defined, ignored
    uint32_t len = h.u32();
    if (len > commands.size() - pos - nd::kRecordHeaderSize) {
      error_ = where(pos) + ": body length " + std::to_string(len) +
               " runs past the end of the frame (" +
               std::to_string(commands.size() - pos - nd::kRecordHeaderSize) + " bytes left)";
      ok = false;
      break;
    }
    ByteReader body(commands.subspan(pos + nd::kRecordHeaderSize, len));
    scratch_used_ = 0;
    bool good = id_ >= 0xFF00 ? special(id_, body) : decodeGl(id_, body);
    if (!good) {
      ok = false;
      break;
    }
    ++stats_.commands;
    ++record_;
    pos += nd::kRecordHeaderSize + len;
  }
  if (ok) {
    ++stats_.frames;
  } else {
    ++stats_.frames_failed;
    if (error) *error = error_;
  }
  return ok;
}

bool Replayer::special(uint16_t id, ByteReader& r) {
  switch (id) {
    case nd::kRecContextCreate: {
      uint32_t ctx = r.u32(), share = r.u32();
      if (!r.ok() || r.remaining()) return bad(r, "context create: body is not 8 bytes");
      if (hooks_.create_context && !hooks_.create_context(ctx, share))
        return bad(r,
                   "context create: the display could not create context " + std::to_string(ctx));
      names_.created(ctx, share);
      return true;
    }
    case nd::kRecMakeCurrent: {
      uint32_t ctx = r.u32();
      if (!r.ok() || r.remaining()) return bad(r, "make current: body is not 4 bytes");
      if (hooks_.make_current && !hooks_.make_current(ctx))
        return bad(r, "make current: context " + std::to_string(ctx) + " cannot be made current");
      if (ctx) {
        current_ctx_ = ctx;
        names_.current(ctx);
      }
      return true;
    }
    case nd::kRecContextDestroy: {
      uint32_t ctx = r.u32();
      if (!r.ok() || r.remaining()) return bad(r, "context destroy: body is not 4 bytes");
      if (hooks_.destroy_context) hooks_.destroy_context(ctx);
      for (auto it = array_buffers_.begin(); it != array_buffers_.end();)
        it = (it->first >> 32) == ctx ? array_buffers_.erase(it) : std::next(it);
      current_program_.erase(ctx);
      names_.destroyed(ctx);
      return true;
    }
    case nd::kRecDrawableSize: {
      uint32_t w = r.u32(), h = r.u32();
      if (!r.ok() || r.remaining()) return bad(r, "drawable size: body is not 8 bytes");
      if (w > 65536 || h > 65536)
        return bad(
            r, "drawable size " + std::to_string(w) + "x" + std::to_string(h) + " out of range");
      if (hooks_.drawable_size) hooks_.drawable_size(w, h);
      return true;
    }
    case nd::kRecClientArray:
      return clientArray(r);
    case nd::kRecBufferWrite:
      return bufferWrite(r);
    case nd::kRecUniformLocation:
      return uniformLocationRecord(r);
    case nd::kRecCamera: {
      float m[32];
      for (float& v : m) v = r.f32();
      if (!r.ok() || r.remaining()) return bad(r, "camera: body is not 128 bytes");
      for (float v : m)
        if (!std::isfinite(v)) return bad(r, "camera: a matrix element is not finite");
      if (hooks_.camera) hooks_.camera(m, m + 16);
      return true;
    }
    default:
      return unknown(id);
  }
}

namespace {
constexpr uint32_t kArrayBuffer = 0x8892, kStreamDraw = 0x88E0, kTexture0 = 0x84C0,
                   kClientActiveTexture = 0x84E1, kBufferImmutableStorage = 0x821F,
                   kBufferStorageFlags = 0x8220, kDynamicStorageBit = 0x0100, kMapWriteBit = 0x0002,
                   kMapInvalidateRangeBit = 0x0004;
using GetIv = void (*)(unsigned, int*);
using GenBuffers = void (*)(int, unsigned*);
using BindBuffer = void (*)(unsigned, unsigned);
using BufferData = void (*)(unsigned, long, const void*, unsigned);
using BufferSubData = void (*)(unsigned, long, long, const void*);
using GetBp = void (*)(unsigned, unsigned, int*);
using MapRange = void* (*)(unsigned, long, long, unsigned);
using Unmap = unsigned char (*)(unsigned);
using AttribPtr = void (*)(unsigned, int, unsigned, unsigned char, int, const void*);
using AttribIPtr = void (*)(unsigned, int, unsigned, int, const void*);
using SizedPtr = void (*)(int, unsigned, int, const void*);  // glVertexPointer, ...
using UnsizedPtr = void (*)(unsigned, int, const void*);     // glNormalPointer, glFogCoordPointer
using ActiveTex = void (*)(unsigned);
}  // namespace

uint32_t Replayer::arrayBuffer(uint32_t array) {
  uint64_t key = (uint64_t{current_ctx_} << 32) | array;
  auto it = array_buffers_.find(key);
  if (it != array_buffers_.end()) return it->second;
  auto gen = reinterpret_cast<GenBuffers>(proc(gl::k_glGenBuffers));
  unsigned b = 0;
  if (gen) gen(1, &b);
  if (b) array_buffers_[key] = b;
  return b;
}

// ClientArray (docs/gl-stream.md): the bytes go into a buffer of the replayer's own at the
// master's offset, and the array points there; GL_ARRAY_BUFFER is restored.
bool Replayer::clientArray(ByteReader& r) {
  uint32_t array = r.u32();
  int size = static_cast<int>(r.u32());
  uint32_t type = r.u32();
  uint8_t normalized = r.u8(), integer = r.u8();
  r.u16();
  int stride = static_cast<int>(r.u32());
  uint64_t offset = r.u64();
  Ptr data = readPtr(r, "data");
  if (!r.ok()) return bad(r, "client array: body");
  if (!data.bytes) return bad(r, "client array: no data bytes");
  if (r.remaining() != 0) return bad(r, "client array: bytes left over");
  if (offset > (uint64_t{1} << 32) || stride < 0 || size < 0)
    return bad(r, "client array: offset, stride or size out of range");
  bool fixed = array >= nd::kArrayFixed;
  uint32_t kind = fixed ? (array >> 8) & 0xFF : 0, unit = array & 0xFF;
  if (fixed ? (kind > nd::kFixedFogCoord || array >= (nd::kArrayFixed << 1)) : array >= 64)
    return bad(r, "client array: unknown array " + std::to_string(array));
  auto geti = reinterpret_cast<GetIv>(proc(gl::k_glGetIntegerv));
  auto bind = reinterpret_cast<BindBuffer>(proc(gl::k_glBindBuffer));
  auto bdata = reinterpret_cast<BufferData>(proc(gl::k_glBufferData));
  auto bsub = reinterpret_cast<BufferSubData>(proc(gl::k_glBufferSubData));
  if (!geti || !bind || !bdata || !bsub) return missing(gl::k_glBufferData);
  uint32_t buffer = arrayBuffer(array);
  int saved = 0;
  geti(gl::kArrayBufferBinding, &saved);
  bind(kArrayBuffer, buffer);
  bdata(kArrayBuffer, static_cast<long>(offset + data.size), nullptr, kStreamDraw);
  bsub(kArrayBuffer, static_cast<long>(offset), static_cast<long>(data.size), data.data);
  if (!fixed) {
    if (integer) {
      if (auto f = reinterpret_cast<AttribIPtr>(proc(gl::k_glVertexAttribIPointer)))
        f(array, size, type, stride, nullptr);
    } else if (auto f = reinterpret_cast<AttribPtr>(proc(gl::k_glVertexAttribPointer))) {
      f(array, size, type, normalized, stride, nullptr);
    }
  } else {
    switch (kind) {
      case nd::kFixedVertex:
        if (auto f = reinterpret_cast<SizedPtr>(proc(gl::k_glVertexPointer)))
          f(size, type, stride, nullptr);
        break;
      case nd::kFixedNormal:
        if (auto f = reinterpret_cast<UnsizedPtr>(proc(gl::k_glNormalPointer)))
          f(type, stride, nullptr);
        break;
      case nd::kFixedColor:
        if (auto f = reinterpret_cast<SizedPtr>(proc(gl::k_glColorPointer)))
          f(size, type, stride, nullptr);
        break;
      case nd::kFixedTexCoord: {
        auto active = reinterpret_cast<ActiveTex>(proc(gl::k_glClientActiveTexture));
        int was = static_cast<int>(kTexture0);
        geti(kClientActiveTexture, &was);
        if (active) active(kTexture0 + unit);
        if (auto f = reinterpret_cast<SizedPtr>(proc(gl::k_glTexCoordPointer)))
          f(size, type, stride, nullptr);
        if (active) active(static_cast<unsigned>(was));
        break;
      }
      case nd::kFixedSecondaryColor:
        if (auto f = reinterpret_cast<SizedPtr>(proc(gl::k_glSecondaryColorPointer)))
          f(size, type, stride, nullptr);
        break;
      case nd::kFixedFogCoord:
        if (auto f = reinterpret_cast<UnsizedPtr>(proc(gl::k_glFogCoordPointer)))
          f(type, stride, nullptr);
        break;
      default:
        break;
    }
  }
  bind(kArrayBuffer, static_cast<unsigned>(saved));
  return true;
}

// BufferWrite: bytes a program wrote into a mapping, written into the slave's buffer with
// glBufferSubData, or through a write mapping when its storage is immutable and not dynamic.
bool Replayer::bufferWrite(ByteReader& r) {
  uint32_t master = r.u32();
  uint64_t offset = r.u64();
  Ptr data = readPtr(r, "data");
  if (!r.ok()) return bad(r, "buffer write: body");
  if (!data.bytes) return bad(r, "buffer write: no data bytes");
  if (r.remaining() != 0) return bad(r, "buffer write: bytes left over");
  if (offset > (uint64_t{1} << 40)) return bad(r, "buffer write: offset out of range");
  auto geti = reinterpret_cast<GetIv>(proc(gl::k_glGetIntegerv));
  auto bind = reinterpret_cast<BindBuffer>(proc(gl::k_glBindBuffer));
  auto bsub = reinterpret_cast<BufferSubData>(proc(gl::k_glBufferSubData));
  if (!geti || !bind || !bsub) return missing(gl::k_glBufferSubData);
  uint32_t buffer = names_.map(NameKind::k_buffer, master);
  int saved = 0;
  geti(gl::kArrayBufferBinding, &saved);
  bind(kArrayBuffer, buffer);
  bool via_map = false;
  if (auto bp = reinterpret_cast<GetBp>(proc(gl::k_glGetBufferParameteriv))) {
    int immutable = 0, flags = 0;
    bp(kArrayBuffer, kBufferImmutableStorage, &immutable);
    if (immutable) bp(kArrayBuffer, kBufferStorageFlags, &flags);
    via_map = immutable && !(flags & kDynamicStorageBit);
  }
  auto map = reinterpret_cast<MapRange>(proc(gl::k_glMapBufferRange));
  auto unmap = reinterpret_cast<Unmap>(proc(gl::k_glUnmapBuffer));
  void* p = via_map && map && unmap
                ? map(kArrayBuffer, static_cast<long>(offset), static_cast<long>(data.size),
                      kMapWriteBit | kMapInvalidateRangeBit)
                : nullptr;
  if (p) {
    std::memcpy(p, data.data, data.size);
    unmap(kArrayBuffer);
  } else {
    bsub(kArrayBuffer, static_cast<long>(offset), static_cast<long>(data.size), data.data);
  }
  bind(kArrayBuffer, static_cast<unsigned>(saved));
  return true;
}

// UniformLocation: asks the slave's driver for the same uniform of the same program.
bool Replayer::uniformLocationRecord(ByteReader& r) {
  uint32_t master_program = r.u32();
  auto master_location = static_cast<int32_t>(r.u32());
  Ptr name = readPtr(r, "name");
  if (!r.ok()) return bad(r, "uniform location: body");
  if (!name.bytes || name.size == 0 || static_cast<const char*>(name.data)[name.size - 1] != 0)
    return bad(r, "uniform location: name is not a NUL-terminated string");
  if (r.remaining() != 0) return bad(r, "uniform location: bytes left over");
  if (master_location < 0) return bad(r, "uniform location: negative location");
  using GetLoc = int (*)(unsigned, const char*);
  auto get = reinterpret_cast<GetLoc>(proc(gl::k_glGetUniformLocation));
  if (!get) return missing(gl::k_glGetUniformLocation);
  uint32_t program = names_.map(NameKind::k_program, master_program);
  uniforms_[program][master_location] = get(program, static_cast<const char*>(name.data));
  return true;
}

int32_t Replayer::uniformLocation(uint32_t program, int32_t location) const {
  if (location < 0) return location;
  auto p = uniforms_.find(program);
  if (p == uniforms_.end()) return location;
  auto l = p->second.find(location);
  return l == p->second.end() ? location : l->second;
}

uint32_t Replayer::currentProgram() const {
  auto it = current_program_.find(current_ctx_);
  return it == current_program_.end() ? 0 : it->second;
}

void Replayer::setCurrentProgram(uint32_t program) {
  current_program_[current_ctx_] = program;
}

void Replayer::forgetUniforms(uint32_t program) {
  uniforms_.erase(program);
}

void* Replayer::proc(uint16_t id) {
  if (!resolved_[id]) {
    resolved_[id] = 1;
    procs_[id] = resolve_ ? resolve_(gl::kCommands[id].name) : nullptr;
  }
  return procs_[id];
}

void* Replayer::scratch(size_t bytes) {
  if (scratch_used_ == scratch_.size()) scratch_.emplace_back();
  auto& v = scratch_[scratch_used_++];
  v.resize((bytes + 7) / 8 + 1);
  return v.data();
}

Ptr Replayer::readPtr(ByteReader& r, const char* what) {
  (void)what;
  Ptr p;
  uint32_t tag = r.u32();
  if (!r.ok() || tag == nd::kPtrNull) return p;
  if (tag == nd::kPtrOffset) {
    uint64_t off = r.u64();
    p.data = reinterpret_cast<const void*>(static_cast<uintptr_t>(off));
    return p;
  }
  if (tag > nd::kPtrMaxBytes) {
    r.bytes(r.remaining() + 1);  // fails the reader at this offset
    return p;
  }
  auto b = r.bytes(tag);
  if (!r.ok()) return p;
  p.bytes = true;
  p.size = tag;
  p.data = b.data();
  if (reinterpret_cast<uintptr_t>(p.data) % 8 != 0 && tag > 0) {
    void* s = scratch(tag);  // GL may read the data as floats, ints or doubles
    std::memcpy(s, b.data(), tag);
    p.data = s;
  }
  if (tag == 0) p.data = scratch(0);  // a non-null pointer to zero bytes
  return p;
}

bool Replayer::readStrings(ByteReader& r, int count, std::vector<const char*>& ptrs,
                           std::vector<int>& lens) {
  if (count < 0 || static_cast<size_t>(count) > r.remaining() / 4) return false;
  ptrs.assign(static_cast<size_t>(count), nullptr);
  lens.assign(static_cast<size_t>(count), 0);
  for (int i = 0; i < count; ++i) {
    uint32_t n = r.u32();
    if (n == nd::kPtrNull) n = 0;
    auto b = r.bytes(n);
    if (!r.ok() || n > 0x7FFFFFFFu) return false;
    ptrs[static_cast<size_t>(i)] = n ? reinterpret_cast<const char*>(b.data()) : "";
    lens[static_cast<size_t>(i)] = static_cast<int>(n);
  }
  return r.ok();
}

const uint32_t* Replayer::u32Array(const Ptr& p, size_t n) {
  (void)n;
  return static_cast<const uint32_t*>(p.data);
}

uint32_t* Replayer::scratchU32(size_t n) {
  return static_cast<uint32_t*>(scratch(n * 4));
}

size_t Replayer::pixelBytes(uint32_t format, uint32_t type, int64_t w, int64_t h, int64_t d,
                            bool three_d) {
  gl::UnpackState s;
  using GetI = void (*)(unsigned, int*);
  if (auto f = reinterpret_cast<GetI>(proc(gl::k_glGetIntegerv))) {
    int v = 0;
    auto q = [&](uint32_t pname, int64_t& out) {
      v = static_cast<int>(out);
      f(pname, &v);
      out = v;
    };
    q(gl::kUnpackAlignment, s.alignment);
    q(gl::kUnpackRowLength, s.row_length);
    q(gl::kUnpackSkipPixels, s.skip_pixels);
    q(gl::kUnpackSkipRows, s.skip_rows);
    if (three_d) {
      q(gl::kUnpackImageHeight, s.image_height);
      q(gl::kUnpackSkipImages, s.skip_images);
    }
  }
  return gl::unpackedBytes(s, format, type, w, h, d, three_d);
}

bool Replayer::multiIndices(ByteReader& r, const Ptr& p, const int32_t* counts, uint32_t type,
                            int32_t drawcount, const void* const** out) {
  *out = nullptr;
  size_t n = gl::nonNegative(drawcount);
  if (!p.bytes) {
    if (p.data != nullptr || n > 0)
      return bad(
          r, "indices (null or an offset where GL reads " + std::to_string(n) + " index pointers)");
    return true;
  }
  const auto* b = static_cast<const uint8_t*>(p.data);
  uint32_t form = 0;
  if (p.size < 4) return bad(r, "indices: " + std::to_string(p.size) + " bytes, no form word");
  std::memcpy(&form, b, 4);
  auto* ptrs = static_cast<const void**>(scratch(n * sizeof(void*)));
  if (form == nd::kMultiIndicesOffsets) {
    if ((p.size - 4) % 8 != 0 || (p.size - 4) / 8 != n)
      return bad(r, "indices: " + std::to_string((p.size - 4) / 8) +
                        " element buffer offsets for drawcount " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      uint64_t off = 0;
      std::memcpy(&off, b + 4 + 8 * i, 8);
      ptrs[i] = reinterpret_cast<const void*>(static_cast<uintptr_t>(off));
    }
  } else if (form == nd::kMultiIndicesClient) {
    if (n > 0 && !counts) return bad(r, "indices: no counts");
    size_t ts = gl::typeBytes(type), at = 4;
    for (size_t i = 0; i < n; ++i) {
      size_t bytes = gl::nonNegative(counts[i]) * ts;
      if (bytes > p.size - at)
        return bad(r, "indices: " + std::to_string(p.size - 4) +
                          " bytes of client indices end in draw " + std::to_string(i) + " of " +
                          std::to_string(n));
      ptrs[i] = b + at;
      at += bytes;
    }
    if (at != p.size)
      return bad(r, "indices: " + std::to_string(p.size - at) +
                        " bytes of client indices past the last draw's");
  } else {
    return bad(r, "indices: unknown form " + std::to_string(form));
  }
  *out = ptrs;
  return true;
}

bool Replayer::indirectCommands(ByteReader& r, const Ptr& p, uint32_t cmd_bytes, int64_t drawcount,
                                int64_t stride, const void** out) {
  *out = p.data;
  int bound = 0;
  if (auto geti = reinterpret_cast<GetIv>(proc(gl::k_glGetIntegerv)))
    geti(gl::kDrawIndirectBufferBinding, &bound);
  if (!p.bytes) {
    // An offset into the bound indirect buffer (the master had one bound), or null with no
    // draws to make.
    if (bound == 0 && drawcount > 0)
      return bad(r,
                 "indirect: an offset or null with no GL_DRAW_INDIRECT_BUFFER bound, where GL "
                 "reads " +
                     std::to_string(drawcount) + " commands");
    return true;
  }
  // The commands from the master's client memory: what GL reads, padding included.
  if (bound != 0)
    return bad(r, "indirect: commands carried while a GL_DRAW_INDIRECT_BUFFER is bound");
  if (drawcount < 0 || stride < 0 || stride % 4 != 0)
    return bad(r, "indirect: commands carried for drawcount " + std::to_string(drawcount) +
                      ", stride " + std::to_string(stride));
  int64_t step = stride > 0 ? stride : cmd_bytes;
  uint64_t want = drawcount == 0 ? 0 : static_cast<uint64_t>((drawcount - 1) * step + cmd_bytes);
  if (p.size != want)
    return bad(r, "indirect: " + std::to_string(p.size) + " bytes of commands, expected " +
                      std::to_string(want) + " for drawcount " + std::to_string(drawcount) +
                      ", stride " + std::to_string(stride));
  return true;
}

bool Replayer::attribOffset(ByteReader& r, const Ptr& p, uint32_t binding, const char* what) {
  if (p.data == nullptr) return true;  // null: no array (GL reads nothing until one is set)
  int bound = 0;
  if (auto geti = reinterpret_cast<GetIv>(proc(gl::k_glGetIntegerv))) geti(binding, &bound);
  if (bound != 0) return true;
  return bad(r, std::string(what) + ": offset " +
                    std::to_string(reinterpret_cast<uintptr_t>(p.data)) +
                    " with no buffer bound (GL would read it as a client address)");
}

bool Replayer::queryBufferOffset(ByteReader& r, const Ptr& p, const char* what) {
  if (p.bytes) return bad(r, std::string(what) + ": bytes where a query buffer offset belongs");
  int bound = 0;
  if (auto geti = reinterpret_cast<GetIv>(proc(gl::k_glGetIntegerv)))
    geti(0x9193 /* QUERY_BUFFER_BINDING */, &bound);
  if (bound != 0) return true;
  return bad(r, std::string(what) + ": offset " +
                    std::to_string(reinterpret_cast<uintptr_t>(p.data)) +
                    " with no query buffer bound (GL would write the result to it as an address)");
}

bool Replayer::bad(ByteReader& r, const std::string& what) {
  size_t at = record_offset_ + nd::kRecordHeaderSize + (r.ok() ? r.pos() : r.failedAt());
  error_ = where(at) + ": " + what + (r.ok() ? "" : ": truncated");
  return false;
}

bool Replayer::badSize(ByteReader& r, const char* what, size_t got) {
  return bad(r,
             std::string(what) + ": " + std::to_string(got) + " bytes do not match the size rule");
}

bool Replayer::missing(uint16_t id) {
  ++stats_.missing_calls;
  std::string name = gl::kCommands[id].name;
  for (const auto& n : missing_names_)
    if (n == name) return true;
  missing_names_.push_back(name);
  std::fprintf(stderr, "replay: %s is not available on this display; its calls are skipped\n",
               name.c_str());
  return true;
}

bool Replayer::unknown(uint16_t id) {
  if (id >= 1 && id <= gl::kCommandCount) {
    error_ = where(record_offset_) + ": " + gl::kCommands[id].name + " is never streamed (" +
             (gl::kCommands[id].klass == gl::Class::kLocal ? "local" : "unsupported") + ")";
    return false;
  }
  error_ = where(record_offset_) + ": unknown command id " + std::to_string(id) +
           " (this build knows 1.." + std::to_string(gl::kCommandCount) +
           " and the special records 0xFF01..0xFF07)";
  return false;
}

}  // namespace glcave::replay
