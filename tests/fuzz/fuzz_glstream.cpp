// libFuzzer target: the slave's GL command stream decoder (slave/replayer.h, the generated
// decoder of docs/gl-stream.md) on the raw command bytes of one frame, without a GL context.
// As in slave/replayer_test.cpp, GL is a resolver of fakes: a handful of commands get
// stand-ins that read exactly the memory the real GL would read from their pointers (so
// AddressSanitizer sees a decoder that hands GL fewer bytes than GL reads, or a pointer that
// is not memory), and every other command gets a no-op (glstream_noop.c). Checked: no crash,
// no sanitizer report, a failed frame says why in one "replay: frame N, record M" line, and
// decoding is deterministic (a second replayer fed the same bytes agrees).
// GLCAVE_FUZZ_VERBOSE=1 prints each input's outcome (to look at what the seeds reach).
// Seeds (tests/fuzz/corpus/glstream): frames recorded from glxgears plus hand-made records.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>

#include "gl_model.h"
#include "slave/replayer.h"

extern "C" uintptr_t glcave_fuzz_noop(void);

namespace {

using glcave::replay::Replayer;

// Sum of the bytes GL would read, kept so the reads are not optimised away.
volatile uint8_t g_sink;

void touch(const void* p, size_t n) {
  const auto* b = static_cast<const uint8_t*>(p);
  uint8_t acc = 0;
  for (size_t i = 0; i < n; ++i) acc = static_cast<uint8_t>(acc + b[i]);
  g_sink = acc;
}

// GL enums the stand-ins need (from the GL 1.x and 2.x specifications).
constexpr unsigned kAmbient = 0x1200, kDiffuse = 0x1201, kSpecular = 0x1202, kPosition = 0x1203,
                   kSpotDirection = 0x1204, kSpotExponent = 0x1205, kSpotCutoff = 0x1206,
                   kConstantAttenuation = 0x1207, kLinearAttenuation = 0x1208,
                   kQuadraticAttenuation = 0x1209;
constexpr unsigned kEmission = 0x1600, kShininess = 0x1601, kAmbientAndDiffuse = 0x1602,
                   kColorIndexes = 0x1603;

// What Mesa's glLightfv reads for pname (0: an invalid enum, nothing is read).
size_t lightReads(unsigned pname) {
  switch (pname) {
    case kAmbient:
    case kDiffuse:
    case kSpecular:
    case kPosition:
      return 4;
    case kSpotDirection:
      return 3;
    case kSpotExponent:
    case kSpotCutoff:
    case kConstantAttenuation:
    case kLinearAttenuation:
    case kQuadraticAttenuation:
      return 1;
    default:
      return 0;
  }
}

size_t materialReads(unsigned pname) {
  switch (pname) {
    case kAmbient:
    case kDiffuse:
    case kSpecular:
    case kEmission:
    case kAmbientAndDiffuse:
      return 4;
    case kColorIndexes:
      return 3;
    case kShininess:
      return 1;
    default:
      return 0;
  }
}

size_t listTypeBytes(unsigned type) {
  switch (type) {
    case 0x1400:  // GL_BYTE
    case 0x1401:  // GL_UNSIGNED_BYTE
      return 1;
    case 0x1402:  // GL_SHORT
    case 0x1403:  // GL_UNSIGNED_SHORT
    case 0x1407:  // GL_2_BYTES
      return 2;
    case 0x1408:  // GL_3_BYTES
      return 3;
    case 0x1404:  // GL_INT
    case 0x1405:  // GL_UNSIGNED_INT
    case 0x1406:  // GL_FLOAT
    case 0x1409:  // GL_4_BYTES
      return 4;
    default:
      return 0;
  }
}

// The stand-ins. Signatures are the GL prototypes (GLenum = unsigned, GLsizei = int, ...).
void fakeLightfv(unsigned, unsigned pname, const float* v) {
  touch(v, lightReads(pname) * sizeof(float));
}
void fakeLightiv(unsigned, unsigned pname, const int* v) {
  touch(v, lightReads(pname) * sizeof(int));
}
void fakeMaterialfv(unsigned, unsigned pname, const float* v) {
  touch(v, materialReads(pname) * sizeof(float));
}
void fakeMaterialiv(unsigned, unsigned pname, const int* v) {
  touch(v, materialReads(pname) * sizeof(int));
}
void fakeMatrixf(const float* m) {
  touch(m, 16 * sizeof(float));
}
void fakeMatrixd(const double* m) {
  touch(m, 16 * sizeof(double));
}
void fakeVec3f(const float* v) {
  touch(v, 3 * sizeof(float));
}
void fakeVec4f(const float* v) {
  touch(v, 4 * sizeof(float));
}
void fakeCallLists(int n, unsigned type, const void* lists) {
  if (n > 0) touch(lists, static_cast<size_t>(n) * listTypeBytes(type));
}
void fakeNames(int n, const unsigned* names) {  // glDeleteTextures, glDeleteBuffers, ...
  if (n > 0) touch(names, static_cast<size_t>(n) * sizeof(unsigned));
}
void fakeGenNames(int n, unsigned* names) {  // the driver writes n names
  for (int i = 0; i < n; ++i) names[i] = 1000u + static_cast<unsigned>(i);
}
void fakeShaderSource(unsigned, int count, const char* const* s, const int* len) {
  for (int i = 0; i < count; ++i) {
    if (len && len[i] >= 0)
      touch(s[i], static_cast<size_t>(len[i]));
    else
      touch(s[i], std::strlen(s[i]) + 1);
  }
}
void fakeBindAttribLocation(unsigned, unsigned, const char* name) {
  touch(name, std::strlen(name) + 1);
}
void fakeBufferData(unsigned, ptrdiff_t size, const void* data, unsigned) {
  if (data && size > 0) touch(data, static_cast<size_t>(size));  // null: allocate only
}
void fakeBufferSubData(unsigned, ptrdiff_t, ptrdiff_t size, const void* data) {
  if (size > 0) touch(data, static_cast<size_t>(size));
}
void fakeUniform4fv(int, int count, const float* v) {
  if (count > 0) touch(v, static_cast<size_t>(count) * 4 * sizeof(float));
}
void fakeUniformMatrix4fv(int, int count, unsigned char, const float* v) {
  if (count > 0) touch(v, static_cast<size_t>(count) * 16 * sizeof(float));
}

struct Fake {
  const char* name;
  void* fn;
};
template <class F>
void* fp(F f) {
  return reinterpret_cast<void*>(f);
}
const Fake kFakes[] = {
    {"glLightfv", fp(&fakeLightfv)},
    {"glLightiv", fp(&fakeLightiv)},
    {"glMaterialfv", fp(&fakeMaterialfv)},
    {"glMaterialiv", fp(&fakeMaterialiv)},
    {"glLoadMatrixf", fp(&fakeMatrixf)},
    {"glMultMatrixf", fp(&fakeMatrixf)},
    {"glLoadMatrixd", fp(&fakeMatrixd)},
    {"glMultMatrixd", fp(&fakeMatrixd)},
    {"glVertex3fv", fp(&fakeVec3f)},
    {"glNormal3fv", fp(&fakeVec3f)},
    {"glColor3fv", fp(&fakeVec3f)},
    {"glColor4fv", fp(&fakeVec4f)},
    {"glCallLists", fp(&fakeCallLists)},
    {"glDeleteTextures", fp(&fakeNames)},
    {"glDeleteBuffers", fp(&fakeNames)},
    {"glGenTextures", fp(&fakeGenNames)},
    {"glGenBuffers", fp(&fakeGenNames)},
    {"glShaderSource", fp(&fakeShaderSource)},
    {"glBindAttribLocation", fp(&fakeBindAttribLocation)},
    {"glBufferData", fp(&fakeBufferData)},
    {"glBufferSubData", fp(&fakeBufferSubData)},
    {"glUniform4fv", fp(&fakeUniform4fv)},
    {"glUniformMatrix4fv", fp(&fakeUniformMatrix4fv)},
};

void* resolve(const char* name) {
  for (const Fake& f : kFakes)
    if (std::strcmp(f.name, name) == 0) return f.fn;
  return reinterpret_cast<void*>(&glcave_fuzz_noop);
}

struct Outcome {
  bool ok;
  std::string error;
  uint64_t commands;
};

Outcome replayOnce(std::span<const uint8_t> in) {
  Replayer::Hooks hooks;
  hooks.create_context = [](uint32_t, uint32_t) { return true; };
  hooks.make_current = [](uint32_t) { return true; };
  hooks.destroy_context = [](uint32_t) {};
  hooks.drawable_size = [](uint32_t w, uint32_t h) {
    if (w > 65536 || h > 65536) __builtin_trap();  // the decoder promises this range
  };
  Replayer r(resolve, hooks);
  Outcome o;
  o.ok = r.replayFrame(7, in, &o.error);
  o.commands = r.stats().commands;
  if (r.stats().frames + r.stats().frames_failed != 1) __builtin_trap();
  if (o.ok != (r.stats().frames == 1)) __builtin_trap();
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::span<const uint8_t> in(data, size);
  Outcome a = replayOnce(in);
  static const bool verbose = std::getenv("GLCAVE_FUZZ_VERBOSE") != nullptr;
  if (verbose)
    std::fprintf(stderr, "fuzz_glstream: %zu bytes, %llu commands: %s\n", size,
                 static_cast<unsigned long long>(a.commands), a.ok ? "ok" : a.error.c_str());
  if (!a.ok) {
    // One line naming the frame and the record, as docs/gl-stream.md says.
    if (a.error.rfind("replay: frame 7, record ", 0) != 0) __builtin_trap();
    if (a.error.find('\n') != std::string::npos) __builtin_trap();
  } else if (!a.error.empty()) {
    __builtin_trap();
  }
  Outcome b = replayOnce(in);
  if (a.ok != b.ok || a.error != b.error || a.commands != b.commands) __builtin_trap();
  return 0;
}
