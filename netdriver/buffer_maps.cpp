// Buffer mappings (semantics.txt "hook"): glMapBuffer*, glUnmapBuffer*, glFlushMapped*.
// The map calls are not streamed (the slave never maps for the program); what the program
// writes through a write mapping is sent as BufferWrite records (docs/gl-stream.md):
//   - at unmap: the whole mapped range, unless the map was GL_MAP_FLUSH_EXPLICIT_BIT;
//   - at glFlushMappedBufferRange: the flushed range;
//   - persistent mappings (GL_MAP_PERSISTENT_BIT, coherent or not): at every draw and swap
//     (syncPersistentMaps), the bytes that differ from a shadow copy of what was sent last,
//     the whole range the first time.
// Mappings are keyed by the master's buffer name (the stream maps names, not targets).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include "gl_model.h"
#include "netdriver/recorder.h"
#include "shim_hooks.h"

namespace glcave::nd {
namespace {

constexpr uint32_t kMapWriteBit = 0x0002, kMapFlushExplicitBit = 0x0010, kMapPersistentBit = 0x0040;
constexpr uint32_t kReadOnly = 0x88B8, kWriteOnly = 0x88B9, kReadWrite = 0x88BA;
constexpr uint32_t kBufferSize = 0x8764;

struct Mapping {
  uint8_t* ptr = nullptr;
  int64_t offset = 0, length = 0;
  uint32_t access = 0;          // GL_MAP_* bits (glMapBuffer's enum translated)
  std::vector<uint8_t> shadow;  // persistent: what the slave has
  bool shadow_valid = false;
};

std::mutex g_mu;
std::map<uint32_t, Mapping> g_maps;
std::atomic<int> g_persistent{0};

// The binding query of a buffer target (GL_ARRAY_BUFFER -> GL_ARRAY_BUFFER_BINDING, ...).
uint32_t bindingOf(uint32_t target) {
  switch (target) {
    case 0x8892:
      return 0x8894;  // ARRAY_BUFFER
    case 0x8893:
      return 0x8895;  // ELEMENT_ARRAY_BUFFER
    case 0x88EB:
      return 0x88ED;  // PIXEL_PACK_BUFFER
    case 0x88EC:
      return 0x88EF;  // PIXEL_UNPACK_BUFFER
    case 0x8A11:
      return 0x8A28;  // UNIFORM_BUFFER
    case 0x8C2A:
      return 0x8C2A;  // TEXTURE_BUFFER (its binding query has the same value)
    case 0x8C8E:
      return 0x8C8F;  // TRANSFORM_FEEDBACK_BUFFER
    case 0x8F36:
      return 0x8F36;  // COPY_READ_BUFFER
    case 0x8F37:
      return 0x8F37;  // COPY_WRITE_BUFFER
    case 0x8F3F:
      return 0x8F43;  // DRAW_INDIRECT_BUFFER
    case 0x90D2:
      return 0x90D3;  // SHADER_STORAGE_BUFFER
    case 0x90EE:
      return 0x90EF;  // DISPATCH_INDIRECT_BUFFER
    case 0x92C0:
      return 0x92C1;  // ATOMIC_COUNTER_BUFFER
    case 0x9192:
      return 0x9193;  // QUERY_BUFFER
    default:
      return 0;
  }
}

uint32_t boundBuffer(uint32_t target) {
  uint32_t b = bindingOf(target);
  if (!b) return 0;
  using GetIv = void (*)(unsigned, int*);
  int v = 0;
  if (auto f = reinterpret_cast<GetIv>(realProc(gl::k_glGetIntegerv))) f(b, &v);
  return static_cast<uint32_t>(v);
}

int64_t bufferSize(uint32_t target, uint32_t name, bool named) {
  using GetBp = void (*)(unsigned, unsigned, int*);
  int v = 0;
  auto f = reinterpret_cast<GetBp>(
      realProc(named ? gl::k_glGetNamedBufferParameteriv : gl::k_glGetBufferParameteriv));
  if (f) f(named ? name : target, kBufferSize, &v);
  return v;
}

uint32_t accessBits(uint32_t access_enum) {
  switch (access_enum) {
    case kWriteOnly:
    case kReadWrite:
      return kMapWriteBit;
    case kReadOnly:
    default:
      return 0;
  }
}

void sendWrite(uint32_t name, int64_t offset, const uint8_t* p, size_t n) {
  if (n == 0 || !p) return;
  if (Encoder* e = beginCommand(kRecBufferWrite)) {
    e->u32(name);
    e->u64(static_cast<uint64_t>(offset));
    e->data(p, n);
    e->end(true);
  }
}

// Sends the bytes of a persistent mapping that differ from its shadow, in runs (blocks of
// 64 bytes; runs closer than 256 bytes are merged), and updates the shadow.
void syncOne(uint32_t name, Mapping& m) {
  size_t len = static_cast<size_t>(m.length);
  if (!m.shadow_valid) {
    m.shadow.assign(m.ptr, m.ptr + len);
    m.shadow_valid = true;
    sendWrite(name, m.offset, m.ptr, len);
    return;
  }
  constexpr size_t kBlock = 64, kGap = 256;
  size_t run_start = 0, run_end = 0;
  bool in_run = false;
  for (size_t at = 0; at < len; at += kBlock) {
    size_t n = std::min(kBlock, len - at);
    if (std::memcmp(m.ptr + at, m.shadow.data() + at, n) == 0) continue;
    if (in_run && at - run_end <= kGap) {
      run_end = at + n;
      continue;
    }
    if (in_run)
      sendWrite(name, m.offset + static_cast<int64_t>(run_start), m.ptr + run_start,
                run_end - run_start);
    in_run = true;
    run_start = at;
    run_end = at + n;
  }
  if (in_run)
    sendWrite(name, m.offset + static_cast<int64_t>(run_start), m.ptr + run_start,
              run_end - run_start);
  std::memcpy(m.shadow.data(), m.ptr, len);
}

void* mapped(uint32_t name, void* p, int64_t offset, int64_t length, uint32_t access) {
  if (!p || !recordingActive() || name == 0 || length <= 0 || !(access & kMapWriteBit)) return p;
  std::lock_guard<std::mutex> lock(g_mu);
  Mapping& m = g_maps[name];
  if (m.access & kMapPersistentBit) g_persistent.fetch_sub(1);
  m = Mapping{};
  m.ptr = static_cast<uint8_t*>(p);
  m.offset = offset;
  m.length = length;
  m.access = access;
  if (access & kMapPersistentBit) g_persistent.fetch_add(1);
  return p;
}

// Before the real unmap: sends what the mapping still owes and forgets it.
void unmapping(uint32_t name) {
  if (name == 0) return;
  std::lock_guard<std::mutex> lock(g_mu);
  auto it = g_maps.find(name);
  if (it == g_maps.end()) return;
  Mapping& m = it->second;
  if (m.access & kMapPersistentBit) {
    syncOne(name, m);
    g_persistent.fetch_sub(1);
  } else if (!(m.access & kMapFlushExplicitBit)) {
    sendWrite(name, m.offset, m.ptr, static_cast<size_t>(m.length));
  }
  g_maps.erase(it);
}

void flushed(uint32_t name, int64_t offset, int64_t length) {
  if (name == 0 || length <= 0) return;
  std::lock_guard<std::mutex> lock(g_mu);
  auto it = g_maps.find(name);
  if (it == g_maps.end()) return;
  Mapping& m = it->second;
  if (offset < 0 || offset > m.length || length > m.length - offset) return;  // a GL error
  if (m.access & kMapPersistentBit) {
    syncOne(name, m);
    return;
  }
  sendWrite(name, m.offset + offset, m.ptr + offset, static_cast<size_t>(length));
}

}  // namespace

void syncPersistentMaps() {
  if (g_persistent.load(std::memory_order_relaxed) <= 0) return;
  std::lock_guard<std::mutex> lock(g_mu);
  for (auto& [name, m] : g_maps)
    if (m.access & kMapPersistentBit) syncOne(name, m);
}

void* hook_glMapBuffer(PFN_glMapBuffer real, GLenum target, GLenum access) {
  void* p = real(target, access);
  if (!p || !recordingActive()) return p;
  uint32_t name = boundBuffer(target);
  return mapped(name, p, 0, bufferSize(target, name, false), accessBits(access));
}

void* hook_glMapBufferRange(PFN_glMapBufferRange real, GLenum target, GLintptr offset,
                            GLsizeiptr length, GLbitfield access) {
  void* p = real(target, offset, length, access);
  return mapped(boundBuffer(target), p, offset, length, access);
}

void* hook_glMapNamedBuffer(PFN_glMapNamedBuffer real, GLuint buffer, GLenum access) {
  void* p = real(buffer, access);
  if (!p || !recordingActive()) return p;
  return mapped(buffer, p, 0, bufferSize(0, buffer, true), accessBits(access));
}

void* hook_glMapNamedBufferRange(PFN_glMapNamedBufferRange real, GLuint buffer, GLintptr offset,
                                 GLsizeiptr length, GLbitfield access) {
  void* p = real(buffer, offset, length, access);
  return mapped(buffer, p, offset, length, access);
}

GLboolean hook_glUnmapBuffer(PFN_glUnmapBuffer real, GLenum target) {
  if (recordingActive()) unmapping(boundBuffer(target));
  return real(target);
}

GLboolean hook_glUnmapNamedBuffer(PFN_glUnmapNamedBuffer real, GLuint buffer) {
  if (recordingActive()) unmapping(buffer);
  return real(buffer);
}

void hook_glFlushMappedBufferRange(PFN_glFlushMappedBufferRange real, GLenum target,
                                   GLintptr offset, GLsizeiptr length) {
  if (recordingActive()) flushed(boundBuffer(target), offset, length);
  real(target, offset, length);
}

void hook_glFlushMappedNamedBufferRange(PFN_glFlushMappedNamedBufferRange real, GLuint buffer,
                                        GLintptr offset, GLsizeiptr length) {
  if (recordingActive()) flushed(buffer, offset, length);
  real(buffer, offset, length);
}

}  // namespace glcave::nd
