// Client-memory vertex arrays, captured at draw time (recorder.h prepareDraw). A program that
// points a vertex array at its own memory (glVertexAttribPointer, glVertexPointer, ... with
// no GL_ARRAY_BUFFER bound) hands GL only an address; what GL reads is decided by each draw.
// So glVertexAttribPointer with client memory is not recorded, and before each draw the shim
// asks the real GL which enabled arrays have no buffer, works out the vertex range the draw
// reads (arrays: first .. first + count - 1; elements: the smallest and largest index, scanned
// from client memory or the bound element buffer, restart indices skipped, plus the base
// vertex; multi draws: the union over their draws; indirect draws: the same over their
// commands, read back from the indirect buffer or read from client memory; instanced arrays:
// the instances over the divisor) and sends a ClientArray record per array: its format and the
// bytes of that range. The slave puts them in a buffer of its own and points the array there
// (docs/gl-stream.md). Also here: the encoding of an indirect draw's commands
// (Encoder::indirectCommands), which travel as bytes when they are in client memory.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "gl_model.h"
#include "netdriver/gl_sizes.h"
#include "netdriver/recorder.h"

namespace glcave::nd {
namespace {

std::atomic<bool> g_client_arrays{false};

// GL enums (no GL header here, as everywhere in the shim).
constexpr uint32_t kMaxVertexAttribs = 0x8869;
constexpr uint32_t kAttribEnabled = 0x8622, kAttribSize = 0x8623, kAttribStride = 0x8624,
                   kAttribType = 0x8625, kAttribNormalized = 0x886A, kAttribBufferBinding = 0x889F,
                   kAttribInteger = 0x88FD, kAttribDivisor = 0x88FE, kAttribPointer = 0x8645;
constexpr uint32_t kPrimitiveRestart = 0x8F9D, kPrimitiveRestartIndex = 0x8F9E,
                   kPrimitiveRestartFixedIndex = 0x8D69;
constexpr uint32_t kElementArrayBuffer = 0x8893, kMapReadBit = 0x0001;
constexpr uint32_t kDrawIndirectBuffer = 0x8F3F, kParameterBuffer = 0x80EE,
                   kParameterBufferBinding = 0x80EF;
constexpr uint32_t kBufferSize = 0x8764, kBufferMapped = 0x88BC, kBufferAccessFlags = 0x911F,
                   kMapPersistentBit = 0x0040;
constexpr uint32_t kBgra = 0x80E1;
constexpr uint32_t kClientActiveTexture = 0x84E1, kTexture0 = 0x84C0, kMaxTextureCoords = 0x8871;

using GetIv = void (*)(unsigned, int*);
using IsEnabled = unsigned char (*)(unsigned);
using GetVaIv = void (*)(unsigned, unsigned, int*);
using GetVaPv = void (*)(unsigned, unsigned, void**);
using GetPv = void (*)(unsigned, void**);
using GetBufSub = void (*)(unsigned, long, long, void*);
using MapRange = void* (*)(unsigned, long, long, unsigned);
using Unmap = unsigned char (*)(unsigned);

int geti(uint32_t pname) {
  int v = 0;
  if (auto f = reinterpret_cast<GetIv>(realProc(gl::k_glGetIntegerv))) f(pname, &v);
  return v;
}
bool enabled(uint32_t cap) {
  auto f = reinterpret_cast<IsEnabled>(realProc(gl::k_glIsEnabled));
  return f && f(cap);
}

// Bytes of one element of `size` components of `type` (packed types are one 4-byte element).
size_t elementBytes(int size, uint32_t type) {
  switch (type) {
    case 0x8D9F:  // INT_2_10_10_10_REV
    case 0x8368:  // UNSIGNED_INT_2_10_10_10_REV
    case 0x8C3B:  // UNSIGNED_INT_10F_11F_11F_REV
      return 4;
    default:
      break;
  }
  int comps = size == static_cast<int>(kBgra) ? 4 : size;
  return comps > 0 ? static_cast<size_t>(comps) * gl::typeBytes(type) : 0;
}

// What the current context accepts, so the shim's own queries never raise a GL error the
// program could see: GLES or desktop, its version, core or compatibility profile.
struct ContextKind {
  bool es = false, core = false;
  int major = 1, minor = 0;
  bool atLeast(int ma, int mi) const { return major > ma || (major == ma && minor >= mi); }
  bool restart() const { return !es && atLeast(3, 1); }  // GL_PRIMITIVE_RESTART(_INDEX)
  bool fixedRestart() const { return es ? atLeast(3, 0) : atLeast(4, 3); }
  bool integerAttribs() const { return atLeast(3, 0); }
  bool divisors() const { return es ? atLeast(3, 0) : atLeast(3, 3); }
  bool fixedArrays() const { return !es && !core; }
};

ContextKind contextKind() {
  ContextKind k;
  using GetString = const unsigned char* (*)(unsigned);
  auto gs = reinterpret_cast<GetString>(realProc(gl::k_glGetString));
  const char* v = gs ? reinterpret_cast<const char*>(gs(0x1F02)) : nullptr;  // GL_VERSION
  if (!v) return k;
  if (std::strncmp(v, "OpenGL ES", 9) == 0) {
    k.es = true;
    v += 9;
    while (*v && (*v < '0' || *v > '9')) ++v;
  }
  int ma = 0, mi = 0;
  if (std::sscanf(v, "%d.%d", &ma, &mi) == 2) {
    k.major = ma;
    k.minor = mi;
  }
  if (!k.es && k.atLeast(3, 2)) k.core = (geti(0x9126) & 0x1) != 0;  // CONTEXT_PROFILE_MASK
  return k;
}

// A buffer's bytes [off, off + n) at `target`, when they exist: false (and nothing asked of
// GL that could raise an error the program sees) when no buffer is bound or the range is
// outside it. Desktop GL reads them with glGetBufferSubData (refused while the buffer is
// mapped, unless persistently); GLES has no glGetBufferSubData, so GLES 3.0 and later map the
// range for reading through the same target (the binding stays as it is) and unmap it, only
// when the buffer is not mapped already (GLES refuses a second mapping).
bool readBuffer(const ContextKind& kind, uint32_t target, uint32_t binding, int64_t off, int64_t n,
                std::vector<uint8_t>& out) {
  using GetBufIv = void (*)(unsigned, unsigned, int*);
  auto g = kind.es ? nullptr : reinterpret_cast<GetBufSub>(realProc(gl::k_glGetBufferSubData));
  auto m = kind.es && kind.atLeast(3, 0)
               ? reinterpret_cast<MapRange>(realProc(gl::k_glMapBufferRange))
               : nullptr;
  auto u = m ? reinterpret_cast<Unmap>(realProc(gl::k_glUnmapBuffer)) : nullptr;
  auto size_of = reinterpret_cast<GetBufIv>(realProc(gl::k_glGetBufferParameteriv));
  if ((!g && !(m && u)) || !size_of || geti(binding) == 0 || off < 0 || n < 0) return false;
  int size = 0, mapped = 0, access = 0;
  size_of(target, kBufferSize, &size);
  size_of(target, kBufferMapped, &mapped);
  if (mapped && m) return false;  // GLES: a mapped buffer cannot be mapped again
  if (mapped) size_of(target, kBufferAccessFlags, &access);
  if (mapped && !(access & kMapPersistentBit)) return false;  // GL refuses the read
  if (off + n > size) return false;
  out.resize(static_cast<size_t>(n));
  if (n == 0) return true;
  if (g) {
    g(target, static_cast<long>(off), static_cast<long>(n), out.data());
    return true;
  }
  void* p = m(target, static_cast<long>(off), static_cast<long>(n), kMapReadBit);
  if (!p) return false;
  std::memcpy(out.data(), p, static_cast<size_t>(n));
  u(target);
  return true;
}

struct Range {
  bool any = false;
  int64_t lo = 0, hi = 0;  // inclusive vertex indices
};

template <class T>
void scan(const T* idx, int64_t count, bool restart, uint32_t restart_index, Range& r) {
  for (int64_t i = 0; i < count; ++i) {
    uint32_t v = idx[i];
    if (restart && v == restart_index) continue;
    if (!r.any) {
      r.any = true;
      r.lo = r.hi = v;
    } else {
      if (v < r.lo) r.lo = v;
      if (v > r.hi) r.hi = v;
    }
  }
}

// The vertex range of an indexed draw: scanned from the indices (client memory or the bound
// element buffer), else the draw's own start..end.
Range indexRange(const DrawCall& d, const ContextKind& kind) {
  Range r;
  size_t ts = gl::typeBytes(static_cast<uint32_t>(d.type));
  if (d.count <= 0 || (ts != 1 && ts != 2 && ts != 4)) return r;
  size_t bytes = static_cast<size_t>(d.count) * ts;
  std::vector<uint8_t> tmp;
  const void* src = d.indices;
  if (geti(gl::kElementArrayBufferBinding) != 0) {
    auto off = static_cast<int64_t>(reinterpret_cast<uintptr_t>(d.indices));
    if (!readBuffer(kind, kElementArrayBuffer, gl::kElementArrayBufferBinding, off,
                    static_cast<int64_t>(bytes), tmp))
      tmp.clear();
    src = tmp.empty() ? nullptr : tmp.data();
  }
  if (src) {
    bool fixed = kind.fixedRestart() && enabled(kPrimitiveRestartFixedIndex);
    bool restart = fixed || (kind.restart() && enabled(kPrimitiveRestart));
    uint32_t ri = 0;
    if (fixed)
      ri = static_cast<uint32_t>((uint64_t{1} << (8 * ts)) - 1);
    else if (restart)
      ri = static_cast<uint32_t>(geti(kPrimitiveRestartIndex));
    if (ts == 1) scan(static_cast<const uint8_t*>(src), d.count, restart, ri, r);
    if (ts == 2) scan(static_cast<const uint16_t*>(src), d.count, restart, ri, r);
    if (ts == 4) scan(static_cast<const uint32_t*>(src), d.count, restart, ri, r);
  } else if (d.end >= d.start) {
    r.any = true;
    r.lo = d.start;
    r.hi = d.end;
  }
  if (r.any) {
    r.lo += d.basevertex;
    r.hi += d.basevertex;
    if (r.lo < 0) r.lo = 0;
    if (r.hi < r.lo) r.any = false;
  }
  return r;
}

// Commands in client memory: only the compatibility profile reads them (no indirect buffer
// bound); GLES and the core profile refuse the draw.
bool clientCommands(const ContextKind& kind) {
  return kind.fixedArrays() && geti(gl::kDrawIndirectBufferBinding) == 0;
}

// The vertex range and instance count of an indirect draw, from its commands in the bound
// GL_DRAW_INDIRECT_BUFFER or in client memory (and its draw count in the GL_PARAMETER_BUFFER):
// arrays commands {count, instances, first, base instance}, elements commands {count,
// instances, first index, base vertex, base instance}, each elements command's indices
// scanned as glDrawElements'. False when the commands cannot be read (no buffer bound outside
// the compatibility profile; out of range; a mapped buffer).
bool indirectRange(const DrawCall& d, const ContextKind& kind, Range& verts, int64_t& instances) {
  bool elements = d.type != 0;
  const int64_t cmd_bytes = elements ? 20 : 16;
  int64_t n = d.multi ? d.drawcount : 1;
  std::vector<uint8_t> b;
  if (d.count_offset >= 0) {  // *IndirectCount: min(the parameter buffer's count, maxdrawcount)
    if (!readBuffer(kind, kParameterBuffer, kParameterBufferBinding, d.count_offset, 4, b))
      return false;
    uint32_t c = 0;
    std::memcpy(&c, b.data(), 4);
    n = std::min<int64_t>(c, d.maxdrawcount);
  }
  if (n <= 0) return true;  // nothing drawn
  int64_t stride = d.stride > 0 ? d.stride : cmd_bytes;
  const int64_t span = (n - 1) * stride + cmd_bytes;
  if (d.count_offset < 0 && clientCommands(kind)) {
    if (!d.indirect_ptr || d.stride < 0 || d.stride % 4 != 0) return false;
    const auto* p = static_cast<const uint8_t*>(d.indirect_ptr);
    b.assign(p, p + span);
  } else {
    auto off = static_cast<int64_t>(reinterpret_cast<uintptr_t>(d.indirect_ptr));
    if (!readBuffer(kind, kDrawIndirectBuffer, gl::kDrawIndirectBufferBinding, off, span, b))
      return false;
  }
  if (elements && geti(gl::kElementArrayBufferBinding) == 0) return false;
  size_t ts = gl::typeBytes(static_cast<uint32_t>(d.type));
  instances = 0;
  for (int64_t i = 0; i < n; ++i) {
    uint32_t c[5] = {};
    std::memcpy(c, b.data() + i * stride, static_cast<size_t>(cmd_bytes));
    if (c[0] == 0 || c[1] == 0) continue;
    Range r;
    if (elements) {
      DrawCall one;
      one.indexed = true;
      one.type = d.type;
      one.count = c[0];
      one.indices = reinterpret_cast<const void*>(uintptr_t{c[2]} * ts);
      one.basevertex = static_cast<int32_t>(c[3]);
      r = indexRange(one, kind);
      instances = std::max<int64_t>(instances, int64_t{c[4]} + c[1]);
    } else {
      r.any = true;
      r.lo = c[2];
      r.hi = int64_t{c[2]} + c[0] - 1;
      instances = std::max<int64_t>(instances, int64_t{c[3]} + c[1]);
    }
    if (!r.any) continue;
    verts.lo = verts.any ? std::min(verts.lo, r.lo) : r.lo;
    verts.hi = verts.any ? std::max(verts.hi, r.hi) : r.hi;
    verts.any = true;
  }
  return true;
}

void sendArray(uint32_t array, int size, uint32_t type, bool normalized, bool integer, int stride,
               const void* pointer, int64_t lo, int64_t hi) {
  size_t elem = elementBytes(size, type);
  if (!pointer || elem == 0 || hi < lo) return;
  size_t step = stride > 0 ? static_cast<size_t>(stride) : elem;
  uint64_t offset = static_cast<uint64_t>(lo) * step;
  size_t n = static_cast<size_t>(hi - lo) * step + elem;
  if (Encoder* e = beginCommand(kRecClientArray)) {
    e->u32(array);
    e->u32(static_cast<uint32_t>(size));
    e->u32(type);
    e->u8(normalized ? 1 : 0);
    e->u8(integer ? 1 : 0);
    e->u16(0);
    e->u32(static_cast<uint32_t>(stride));
    e->u64(offset);
    e->data(static_cast<const uint8_t*>(pointer) + offset, n);
    e->end(true);
  }
}

// The fixed-function arrays (compatibility profile): cap, buffer binding, size (0: 3 for
// normals, 1 for fog), type, stride and pointer queries.
struct Fixed {
  uint32_t kind, cap, binding, size, type, stride, pointer;
  int fixed_size;
};
constexpr Fixed kFixed[] = {
    {kFixedVertex, 0x8074, 0x8896, 0x807A, 0x807B, 0x807C, 0x808E, 0},
    {kFixedNormal, 0x8075, 0x8897, 0, 0x807E, 0x807F, 0x808F, 3},
    {kFixedColor, 0x8076, 0x8898, 0x8081, 0x8082, 0x8083, 0x8090, 0},
    {kFixedTexCoord, 0x8078, 0x889A, 0x8088, 0x8089, 0x808A, 0x8092, 0},
    {kFixedSecondaryColor, 0x845E, 0x889C, 0x845A, 0x845B, 0x845C, 0x845D, 0},
    {kFixedFogCoord, 0x8457, 0x889D, 0, 0x8454, 0x8455, 0x8456, 1},
};

}  // namespace

void noteClientArrays() {
  g_client_arrays.store(true, std::memory_order_relaxed);
}

bool prepareDraw(const DrawCall& d) {
  if (!recordingActive()) return true;
  syncPersistentMaps();
  if (d.indirect && d.count_offset >= 0 && d.indirect_ptr &&
      geti(gl::kDrawIndirectBufferBinding) == 0) {
    // An *IndirectCount draw with its commands in client memory: its record (an attrib rule)
    // carries only an offset, so it is not streamed (Mesa refuses the draw itself:
    // GL_INVALID_OPERATION). Nothing to capture for it.
    static std::atomic<bool> said{false};
    if (!said.exchange(true))
      std::fprintf(stderr,
                   "glcave: an *IndirectCount draw with its commands in client memory (no "
                   "GL_DRAW_INDIRECT_BUFFER bound) is not streamed; the master still runs it\n");
    return false;
  }
  if (!g_client_arrays.load(std::memory_order_relaxed)) return true;
  ContextKind kind = contextKind();
  Range verts;
  bool warn_indirect = false;
  int64_t instances = d.instances > 0 ? d.instances : 1;
  if (d.indirect) {
    // The commands are read back only when some array is in client memory (below).
    warn_indirect = true;
  } else if (d.firsts && d.counts) {
    for (int64_t i = 0; i < d.drawcount; ++i) {
      if (d.counts[i] <= 0) continue;
      int64_t lo = d.firsts[i] < 0 ? 0 : d.firsts[i], hi = int64_t{d.firsts[i]} + d.counts[i] - 1;
      verts.lo = verts.any ? std::min(verts.lo, lo) : lo;
      verts.hi = verts.any ? std::max(verts.hi, hi) : hi;
      verts.any = true;
    }
  } else if (d.multi_indices && d.counts) {
    // glMultiDrawElements(BaseVertex): each draw's indices scanned as one glDrawElements'.
    for (int64_t i = 0; i < d.drawcount; ++i) {
      DrawCall one = d;
      one.count = d.counts[i];
      one.indices = d.multi_indices[i];
      one.basevertex = d.basevertices ? d.basevertices[i] : 0;
      Range r = indexRange(one, kind);
      if (!r.any) continue;
      verts.lo = verts.any ? std::min(verts.lo, r.lo) : r.lo;
      verts.hi = verts.any ? std::max(verts.hi, r.hi) : r.hi;
      verts.any = true;
    }
  } else if (d.indexed) {
    verts = indexRange(d, kind);
  } else if (d.count > 0) {
    verts.any = true;
    verts.lo = d.first < 0 ? 0 : d.first;
    verts.hi = d.first + d.count - 1;
  }
  bool indirect_read = false;
  auto warnIndirect = [](const char* what) {
    static std::atomic<bool> said{false};
    if (!said.exchange(true))
      std::fprintf(stderr,
                   "glcave: an indirect draw with a client-memory vertex array (%s) whose "
                   "commands cannot be read back: its vertices are not captured, the slaves "
                   "draw what they have\n",
                   what);
  };
  // An indirect draw over a client array: its range comes from the commands (read once).
  auto needRange = [&]() {
    if (!d.indirect || indirect_read) return;
    indirect_read = true;
    warn_indirect = !indirectRange(d, kind, verts, instances);
  };
  auto getva = reinterpret_cast<GetVaIv>(realProc(gl::k_glGetVertexAttribiv));
  auto getvp = reinterpret_cast<GetVaPv>(realProc(gl::k_glGetVertexAttribPointerv));
  if (getva && getvp) {
    static int max_attribs = [] {
      int n = geti(kMaxVertexAttribs);
      return n < 1 ? 16 : (n > 64 ? 64 : n);
    }();
    for (int i = 0; i < max_attribs; ++i) {
      auto q = [&](uint32_t pname) {
        int v = 0;
        getva(static_cast<unsigned>(i), pname, &v);
        return v;
      };
      if (!q(kAttribEnabled) || q(kAttribBufferBinding) != 0) continue;
      // GLES 3.1 refuses an indirect draw over a client-memory array (GL_INVALID_OPERATION):
      // the master draws nothing, so nothing is captured or streamed (the slave's arrays are
      // in buffers and its GL would draw it).
      if (d.indirect && kind.es) return false;
      needRange();
      if (warn_indirect) {
        warnIndirect("a generic attribute");
        continue;
      }
      void* ptr = nullptr;
      getvp(static_cast<unsigned>(i), kAttribPointer, &ptr);
      int divisor = kind.divisors() ? q(kAttribDivisor) : 0;
      int64_t lo = verts.lo, hi = verts.hi;
      if (divisor > 0) {
        lo = 0;
        hi = (instances - 1) / divisor;
      } else if (!verts.any) {
        continue;
      }
      sendArray(static_cast<uint32_t>(i), q(kAttribSize), static_cast<uint32_t>(q(kAttribType)),
                q(kAttribNormalized) != 0, kind.integerAttribs() && q(kAttribInteger) != 0,
                q(kAttribStride), ptr, lo, hi);
    }
  }
  // Fixed-function arrays exist only in desktop compatibility contexts.
  auto getp = reinterpret_cast<GetPv>(realProc(gl::k_glGetPointerv));
  if (!getp || !kind.fixedArrays()) return true;
  auto fixedArray = [&](const Fixed& f, uint32_t unit) {
    if (!enabled(f.cap) || geti(f.binding) != 0) return;
    needRange();
    if (warn_indirect) {
      warnIndirect("a fixed-function array");
      return;
    }
    if (!verts.any) return;
    void* ptr = nullptr;
    getp(f.pointer, &ptr);
    int size = f.fixed_size ? f.fixed_size : geti(f.size);
    sendArray(kArrayFixed | (f.kind << 8) | unit, size, static_cast<uint32_t>(geti(f.type)),
              f.kind == kFixedNormal || f.kind == kFixedColor || f.kind == kFixedSecondaryColor,
              false, geti(f.stride), ptr, verts.lo, verts.hi);
  };
  for (const Fixed& f : kFixed) {
    if (f.kind != kFixedTexCoord) {
      fixedArray(f, 0);
      continue;
    }
    // Texture coordinates are per client active texture unit: look at every unit, then put
    // the program's unit back.
    using ActiveTex = void (*)(unsigned);
    auto active = reinterpret_cast<ActiveTex>(realProc(gl::k_glClientActiveTexture));
    int units = geti(kMaxTextureCoords);
    if (!active || units <= 1) {
      fixedArray(f, 0);
      continue;
    }
    int was = geti(kClientActiveTexture);
    for (int u = 0; u < units && u < 32; ++u) {
      active(kTexture0 + static_cast<uint32_t>(u));
      fixedArray(f, static_cast<uint32_t>(u));
    }
    active(static_cast<uint32_t>(was));
  }
  return true;
}

bool Encoder::indirectCommands(const void* p, uint32_t cmd_bytes, int64_t drawcount,
                               int64_t stride) {
  if (geti(gl::kDrawIndirectBufferBinding) != 0) {
    u32(kPtrOffset);  // an offset into the bound indirect buffer, which the stream carries
    u64(reinterpret_cast<uintptr_t>(p));
    return true;
  }
  // No indirect buffer: GLES and the core profile refuse the draw (GL_INVALID_OPERATION, and
  // `p` may be an offset the shim must not read); so does GL for a negative drawcount or a
  // stride that is not a multiple of 4. Nothing is drawn, nothing streamed.
  if (drawcount < 0 || stride < 0 || stride % 4 != 0 || !contextKind().fixedArrays()) return false;
  if (drawcount == 0) {
    data(p, 0);  // draws nothing (null travels as null)
    return true;
  }
  if (!p) return false;  // GL would read through a null pointer
  int64_t step = stride > 0 ? stride : cmd_bytes;
  int64_t span = (drawcount - 1) * step + cmd_bytes;
  if (span > static_cast<int64_t>(kPtrMaxBytes)) return false;
  data(p, static_cast<size_t>(span));  // the commands as GL reads them, padding included
  return true;
}

}  // namespace glcave::nd
