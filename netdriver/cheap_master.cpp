// The cheap master (GLCAVE_CHEAP=1, docs/gl-stream.md): the generated wrappers of the
// commands marked `raster` in gen/semantics.txt (draws, clears, blits, display list calls)
// record and stream the call but skip the real one, as XVR sets the master's output to the
// minimum. Only while recording: with nothing recorded the program draws as usual.
//
// Its query results therefore count no draw. A program that reads an occlusion query's
// result into its memory (glGetQueryObject*, GL_QUERY_RESULT or GL_QUERY_RESULT_NO_WAIT) is
// told "visible" instead of the master's 0: GL_ANY_SAMPLES_PASSED(_CONSERVATIVE) 1 and
// GL_SAMPLES_PASSED the current viewport's width x height (as if the query's draws covered it
// once, at least 1), so an occlusion-culling program keeps drawing (and streaming) what the
// walls may see; the walls run the queries themselves. Other queries (primitives, timers)
// keep the master's own answers. The first result read warns once.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <unordered_map>

#include "gl_model.h"
#include "netdriver/recorder.h"

namespace glcave::nd {

bool cheapMaster() {
  static const bool on = [] {
    const char* v = std::getenv("GLCAVE_CHEAP");
    if (!v || !*v || std::strcmp(v, "0") == 0) return false;
    if (!recordingActive()) {
      std::fprintf(stderr, "glcave: GLCAVE_CHEAP ignored: nothing is recorded or streamed\n");
      return false;
    }
    std::fprintf(stderr,
                 "glcave: cheap master: draws, clears and blits are streamed but not run here\n");
    return true;
  }();
  return on;
}

namespace {

constexpr uint32_t kSamplesPassed = 0x8914, kAnySamplesPassed = 0x8C2F,
                   kAnySamplesPassedConservative = 0x8D6A;
constexpr uint32_t kQueryResult = 0x8866, kQueryResultNoWait = 0x9194, kViewport = 0x0BA2;

std::mutex mu;
std::unordered_map<uint64_t, uint32_t> targets;  // (context << 32 | query) -> target

uint64_t key(uint32_t id) {
  return uint64_t{currentStreamContext()} << 32 | id;
}

// The value a cheap master answers for query `id`'s result, or false to keep the driver's.
bool visibleAnswer(uint32_t id, uint64_t* value) {
  static std::once_flag warned;
  std::call_once(warned, [] {
    std::fprintf(stderr,
                 "glcave: cheap master: the program reads query results, which count no draw "
                 "here; occlusion queries answer 'visible' (docs/gl-stream.md)\n");
  });
  uint32_t target = 0;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = targets.find(key(id));
    if (it == targets.end()) return false;
    target = it->second;
  }
  if (target == kAnySamplesPassed || target == kAnySamplesPassedConservative) {
    *value = 1;
    return true;
  }
  if (target != kSamplesPassed) return false;
  int vp[4] = {0, 0, 1, 1};
  using GetIv = void (*)(uint32_t, int*);
  if (auto f = reinterpret_cast<GetIv>(realProc(gl::k_glGetIntegerv))) f(kViewport, vp);
  const uint64_t w = vp[2] > 0 ? uint64_t(vp[2]) : 1, h = vp[3] > 0 ? uint64_t(vp[3]) : 1;
  *value = w * h;
  return true;
}

template <typename T>
void answer(uint32_t id, uint32_t pname, T* params) {
  if (!params || (pname != kQueryResult && pname != kQueryResultNoWait)) return;
  if (queryBufferBound()) return;  // an offset into the program's query buffer: GPU-side
  uint64_t v = 0;
  if (visibleAnswer(id, &v)) *params = static_cast<T>(v);
}

}  // namespace

void cheapQueryTarget(uint32_t target, uint32_t id) {
  std::lock_guard<std::mutex> lock(mu);
  targets[key(id)] = target;
}

void cheapQueryResult(uint32_t id, uint32_t pname, int32_t* params) {
  answer(id, pname, params);
}
void cheapQueryResult(uint32_t id, uint32_t pname, uint32_t* params) {
  answer(id, pname, params);
}
void cheapQueryResult(uint32_t id, uint32_t pname, int64_t* params) {
  answer(id, pname, params);
}
void cheapQueryResult(uint32_t id, uint32_t pname, uint64_t* params) {
  answer(id, pname, params);
}

}  // namespace glcave::nd
