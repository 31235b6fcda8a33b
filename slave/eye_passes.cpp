#include "slave/eye_passes.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <string_view>
#include <utility>

namespace glcave::slave {
namespace {

using GLenum = unsigned int;
using GLsizei = int;
using GLuint = unsigned int;

thread_local EyePassNames* g_names = nullptr;

// How a wrapped command creates or deletes names.
enum class Shape {
  kGen,          // void (GLsizei n, GLuint *names)              glGenTextures, glCreateBuffers
  kGenTarget,    // void (GLenum, GLsizei n, GLuint *names)      glCreateTextures, glCreateQueries
  kNew,          // GLuint (void)                                glCreateProgram
  kNewEnum,      // GLuint (GLenum)                              glCreateShader
  kNewProgramv,  // GLuint (GLenum, GLsizei, const GLchar *const*) glCreateShaderProgramv
  kGenLists,     // GLuint (GLsizei range)                       glGenLists
  kDelete,       // void (GLsizei n, const GLuint *names)        glDeleteTextures
  kDeleteOne,    // void (GLuint)                                glDeleteShader, glDeleteProgram
  kDeleteLists,  // void (GLuint list, GLsizei range)            glDeleteLists
  // Queries, per eye: later passes run them on queries of their own (see the header).
  kQueryTargetId,       // void (GLenum, GLuint id)                   glBeginQuery
  kQueryTargetIndexId,  // void (GLenum, GLuint index, GLuint id)     glBeginQueryIndexed
  kQueryIdTarget,       // void (GLuint id, GLenum)                   glQueryCounter
  kQueryIdMode,         // void (GLuint id, GLenum mode)              glBeginConditionalRender
  kNewList,             // void (GLuint list, GLenum mode)            glNewList (tracked only)
  kEndList,             // void (void)                                glEndList (tracked only)
};

struct Command {
  const char* name;
  Shape shape;
};

// Every GL command that creates or deletes names the replayer maps (semantics.txt KIND), and
// the commands that name a query to run (per eye) or compile a display list.
constexpr Command kCommands[] = {
    {"glGenTextures", Shape::kGen},
    {"glGenBuffers", Shape::kGen},
    {"glGenBuffersARB", Shape::kGen},
    {"glGenFramebuffers", Shape::kGen},
    {"glGenFramebuffersEXT", Shape::kGen},
    {"glGenRenderbuffers", Shape::kGen},
    {"glGenRenderbuffersEXT", Shape::kGen},
    {"glGenVertexArrays", Shape::kGen},
    {"glGenVertexArraysOES", Shape::kGen},
    {"glGenSamplers", Shape::kGen},
    {"glGenQueries", Shape::kGen},
    {"glGenQueriesARB", Shape::kGen},
    {"glGenTransformFeedbacks", Shape::kGen},
    {"glGenProgramPipelines", Shape::kGen},
    {"glCreateBuffers", Shape::kGen},
    {"glCreateFramebuffers", Shape::kGen},
    {"glCreateRenderbuffers", Shape::kGen},
    {"glCreateVertexArrays", Shape::kGen},
    {"glCreateSamplers", Shape::kGen},
    {"glCreateTransformFeedbacks", Shape::kGen},
    {"glCreateProgramPipelines", Shape::kGen},
    {"glCreateTextures", Shape::kGenTarget},
    {"glCreateQueries", Shape::kGenTarget},
    {"glCreateProgram", Shape::kNew},
    {"glCreateShader", Shape::kNewEnum},
    {"glCreateShaderProgramv", Shape::kNewProgramv},
    {"glGenLists", Shape::kGenLists},
    {"glDeleteTextures", Shape::kDelete},
    {"glDeleteBuffers", Shape::kDelete},
    {"glDeleteBuffersARB", Shape::kDelete},
    {"glDeleteFramebuffers", Shape::kDelete},
    {"glDeleteFramebuffersEXT", Shape::kDelete},
    {"glDeleteRenderbuffers", Shape::kDelete},
    {"glDeleteRenderbuffersEXT", Shape::kDelete},
    {"glDeleteVertexArrays", Shape::kDelete},
    {"glDeleteVertexArraysOES", Shape::kDelete},
    {"glDeleteSamplers", Shape::kDelete},
    {"glDeleteQueries", Shape::kDelete},
    {"glDeleteQueriesARB", Shape::kDelete},
    {"glDeleteTransformFeedbacks", Shape::kDelete},
    {"glDeleteProgramPipelines", Shape::kDelete},
    {"glDeleteShader", Shape::kDeleteOne},
    {"glDeleteProgram", Shape::kDeleteOne},
    {"glDeleteLists", Shape::kDeleteLists},
    {"glBeginQuery", Shape::kQueryTargetId},
    {"glBeginQueryIndexed", Shape::kQueryTargetIndexId},
    {"glQueryCounter", Shape::kQueryIdTarget},
    {"glBeginConditionalRender", Shape::kQueryIdMode},
    {"glNewList", Shape::kNewList},
    {"glEndList", Shape::kEndList},
};
constexpr int kCount = static_cast<int>(std::size(kCommands));

template <class F>
F realOf(int i) {
  return reinterpret_cast<F>(g_names->real(i));
}

constexpr int indexOf(const char* name) {
  for (int i = 0; i < kCount; ++i)
    if (std::string_view(kCommands[i].name) == name) return i;
  return -1;
}
constexpr int kGenQueries = indexOf("glGenQueries"), kDeleteQueries = indexOf("glDeleteQueries");

// ---- creations: run and log in the first pass, answered from the log in later ones
// The array creations share this: `call` runs the real command (false: it is absent).
template <class Call>
void genNames(int i, GLsizei n, GLuint* out, Call&& call) {
  if (!g_names->intercepting() || n <= 0 || !out) {
    call();
    return;
  }
  std::vector<uint32_t> names;
  if (!g_names->firstPass() && g_names->replayCreation(i, &names) &&
      names.size() == static_cast<size_t>(n)) {
    std::memcpy(out, names.data(), sizeof(GLuint) * names.size());
    return;
  }
  if (call() && g_names->firstPass()) g_names->logCreation(i, std::vector<uint32_t>(out, out + n));
}

template <int I>
void wrapGen(GLsizei n, GLuint* out) {
  auto fn = realOf<void (*)(GLsizei, GLuint*)>(I);
  genNames(I, n, out, [&] { return fn ? (fn(n, out), true) : false; });
}

template <int I>
void wrapGenTarget(GLenum target, GLsizei n, GLuint* out) {
  auto fn = realOf<void (*)(GLenum, GLsizei, GLuint*)>(I);
  genNames(I, n, out, [&] { return fn ? (fn(target, n, out), true) : false; });
}

// The single-name creations share this: `call` runs the real command.
template <class Call>
GLuint newName(int i, Call&& call) {
  if (!g_names->intercepting()) return call();
  std::vector<uint32_t> names;
  if (!g_names->firstPass() && g_names->replayCreation(i, &names) && names.size() == 1)
    return names[0];
  GLuint r = call();
  if (g_names->firstPass()) g_names->logCreation(i, {r});
  return r;
}

template <int I>
GLuint wrapNew() {
  auto fn = realOf<GLuint (*)()>(I);
  return newName(I, [&] { return fn ? fn() : 0u; });
}
template <int I>
GLuint wrapNewEnum(GLenum type) {
  auto fn = realOf<GLuint (*)(GLenum)>(I);
  return newName(I, [&] { return fn ? fn(type) : 0u; });
}
template <int I>
GLuint wrapNewProgramv(GLenum type, GLsizei count, const char* const* strings) {
  auto fn = realOf<GLuint (*)(GLenum, GLsizei, const char* const*)>(I);
  return newName(I, [&] { return fn ? fn(type, count, strings) : 0u; });
}
template <int I>
GLuint wrapGenLists(GLsizei range) {
  auto fn = realOf<GLuint (*)(GLsizei)>(I);
  return newName(I, [&] { return fn ? fn(range) : 0u; });
}

// ---- deletions: held back in the first pass, skipped in later ones
template <int I>
void wrapDelete(GLsizei n, const GLuint* names) {
  if (!g_names->intercepting() || n <= 0 || !names) {
    if (auto fn = realOf<void (*)(GLsizei, const GLuint*)>(I)) fn(n, names);
    return;
  }
  if (g_names->firstPass()) g_names->deferDeletion(I, std::vector<uint32_t>(names, names + n));
}
template <>
void wrapDelete<kDeleteQueries>(GLsizei n, const GLuint* names) {
  if (!g_names->intercepting() || n <= 0 || !names) {
    if (auto fn = realOf<void (*)(GLsizei, const GLuint*)>(kDeleteQueries)) fn(n, names);
    if (n > 0 && names) g_names->dropEyeQueries(std::vector<uint32_t>(names, names + n));
    return;
  }
  if (g_names->firstPass())
    g_names->deferDeletion(kDeleteQueries, std::vector<uint32_t>(names, names + n));
}

// ---- queries: the first pass runs the program's, a later pass its own (eyeQuery)
template <int I>
void wrapQueryTargetId(GLenum target, GLuint id) {
  if (auto fn = realOf<void (*)(GLenum, GLuint)>(I)) fn(target, g_names->eyeQuery(id));
}
template <int I>
void wrapQueryTargetIndexId(GLenum target, GLuint index, GLuint id) {
  if (auto fn = realOf<void (*)(GLenum, GLuint, GLuint)>(I))
    fn(target, index, g_names->eyeQuery(id));
}
template <int I>
void wrapQueryIdEnum(GLuint id, GLenum e) {
  if (auto fn = realOf<void (*)(GLuint, GLenum)>(I)) fn(g_names->eyeQuery(id), e);
}
template <int I>
void wrapNewList(GLuint list, GLenum mode) {
  g_names->setCompiling(true);
  if (auto fn = realOf<void (*)(GLuint, GLenum)>(I)) fn(list, mode);
}
template <int I>
void wrapEndList() {
  g_names->setCompiling(false);
  if (auto fn = realOf<void (*)()>(I)) fn();
}
template <int I>
void wrapDeleteOne(GLuint name) {
  if (!g_names->intercepting()) {
    if (auto fn = realOf<void (*)(GLuint)>(I)) fn(name);
    return;
  }
  if (g_names->firstPass()) g_names->deferDeletion(I, {name});
}
template <int I>
void wrapDeleteLists(GLuint list, GLsizei range) {
  if (!g_names->intercepting()) {
    if (auto fn = realOf<void (*)(GLuint, GLsizei)>(I)) fn(list, range);
    return;
  }
  if (g_names->firstPass()) g_names->deferDeletion(I, {list, static_cast<uint32_t>(range)});
}

template <int I>
void* wrapperOf() {
  switch (kCommands[I].shape) {
    case Shape::kGen:
      return reinterpret_cast<void*>(&wrapGen<I>);
    case Shape::kGenTarget:
      return reinterpret_cast<void*>(&wrapGenTarget<I>);
    case Shape::kNew:
      return reinterpret_cast<void*>(&wrapNew<I>);
    case Shape::kNewEnum:
      return reinterpret_cast<void*>(&wrapNewEnum<I>);
    case Shape::kNewProgramv:
      return reinterpret_cast<void*>(&wrapNewProgramv<I>);
    case Shape::kGenLists:
      return reinterpret_cast<void*>(&wrapGenLists<I>);
    case Shape::kDelete:
      return reinterpret_cast<void*>(&wrapDelete<I>);
    case Shape::kDeleteOne:
      return reinterpret_cast<void*>(&wrapDeleteOne<I>);
    case Shape::kDeleteLists:
      return reinterpret_cast<void*>(&wrapDeleteLists<I>);
    case Shape::kQueryTargetId:
      return reinterpret_cast<void*>(&wrapQueryTargetId<I>);
    case Shape::kQueryTargetIndexId:
      return reinterpret_cast<void*>(&wrapQueryTargetIndexId<I>);
    case Shape::kQueryIdTarget:
    case Shape::kQueryIdMode:
      return reinterpret_cast<void*>(&wrapQueryIdEnum<I>);
    case Shape::kNewList:
      return reinterpret_cast<void*>(&wrapNewList<I>);
    case Shape::kEndList:
      return reinterpret_cast<void*>(&wrapEndList<I>);
  }
  return nullptr;
}

template <size_t... I>
std::array<void*, kCount> makeWrappers(std::index_sequence<I...>) {
  return {wrapperOf<static_cast<int>(I)>()...};
}
const std::array<void*, kCount> kWrappers = makeWrappers(std::make_index_sequence<kCount>{});

// Runs one held-back deletion for real.
void runDeletion(const EyePassNames::Deletion& d, void* fn) {
  if (!fn) return;
  switch (kCommands[d.command].shape) {
    case Shape::kDelete:
      reinterpret_cast<void (*)(GLsizei, const GLuint*)>(fn)(static_cast<GLsizei>(d.args.size()),
                                                             d.args.data());
      break;
    case Shape::kDeleteOne:
      reinterpret_cast<void (*)(GLuint)>(fn)(d.args[0]);
      break;
    case Shape::kDeleteLists:
      reinterpret_cast<void (*)(GLuint, GLsizei)>(fn)(d.args[0], static_cast<GLsizei>(d.args[1]));
      break;
    default:
      break;
  }
}

}  // namespace

EyePassNames::EyePassNames(Resolver real) : real_(kCount, nullptr) {
  for (int i = 0; i < kCount; ++i) real_[i] = real ? real(kCommands[i].name) : nullptr;
  g_names = this;
}

EyePassNames::~EyePassNames() {
  if (g_names == this) g_names = nullptr;
}

void* EyePassNames::resolve(const char* name) {
  for (int i = 0; i < kCount; ++i)
    if (std::strcmp(kCommands[i].name, name) == 0) return real_[i] ? kWrappers[i] : nullptr;
  return nullptr;
}

void EyePassNames::beginFrame(int passes) {
  g_names = this;
  passes_ = passes < 1 ? 1 : passes;
  pass_ = 0;
  log_.clear();
  log_pos_ = 0;
  deferred_.clear();
}

void EyePassNames::beginPass(int index) {
  pass_ = index;
  log_pos_ = 0;
}

void EyePassNames::endFrame() {
  // Run the deletions with interception off, in the order the program made them.
  std::vector<Deletion> todo;
  todo.swap(deferred_);
  for (const auto& d : todo) {
    runDeletion(d, real_[d.command]);
    if (d.command == kDeleteQueries) dropEyeQueries(d.args);
  }
  passes_ = 1;
  pass_ = 0;
  log_.clear();
  log_pos_ = 0;
}

void EyePassNames::logCreation(int command, std::vector<uint32_t> names) {
  log_.push_back({command, std::move(names)});
}

bool EyePassNames::replayCreation(int command, std::vector<uint32_t>* names) {
  if (log_pos_ < log_.size() && log_[log_pos_].command == command) {
    *names = log_[log_pos_++].names;
    ++stats_.creations_replayed;
    return true;
  }
  ++stats_.log_misses;
  return false;
}

uint32_t EyePassNames::eyeQuery(uint32_t id) {
  if (!intercepting() || firstPass() || compiling_ || id == 0) return id;
  uint32_t& own = eye_queries_[{pass_, id}];
  if (own == 0) {
    auto gen = reinterpret_cast<void (*)(GLsizei, GLuint*)>(real_[kGenQueries]);
    if (!gen) return id;
    gen(1, &own);
    ++stats_.eye_queries;
  }
  return own;
}

void EyePassNames::dropEyeQueries(const std::vector<uint32_t>& ids) {
  auto del = reinterpret_cast<void (*)(GLsizei, const GLuint*)>(real_[kDeleteQueries]);
  for (auto it = eye_queries_.begin(); it != eye_queries_.end();) {
    if (std::find(ids.begin(), ids.end(), it->first.second) == ids.end()) {
      ++it;
      continue;
    }
    if (del) del(1, &it->second);
    it = eye_queries_.erase(it);
  }
}

void EyePassNames::deferDeletion(int command, std::vector<uint32_t> args) {
  deferred_.push_back({command, std::move(args)});
  ++stats_.deletions_deferred;
}

}  // namespace glcave::slave

// ---- EyeBuffers: quad-buffer stereo's buffer names
namespace glcave::slave {
namespace {

using GLint = int;

constexpr uint32_t kFrontLeft = 0x0400, kFrontRight = 0x0401, kBackLeft = 0x0402,
                   kBackRight = 0x0403, kFront = 0x0404, kBack = 0x0405, kLeft = 0x0406,
                   kRight = 0x0407, kFrontAndBack = 0x0408, kColor0 = 0x8CE0;
constexpr uint32_t kDrawBinding = 0x8CA6, kReadBinding = 0x8CAA, kReadFb = 0x8CA8, kDrawFb = 0x8CA9,
                   kFramebufferTarget = 0x8D40;

thread_local EyeBuffers* g_buffers = nullptr;

enum BufferCommand {
  bDrawBuffer,
  bDrawBuffers,
  bDrawBuffersARB,
  bReadBuffer,
  bNamedDrawBuffer,
  bNamedDrawBuffers,
  bNamedReadBuffer,
  bBindFramebuffer,
  bBindFramebufferEXT,
  bBlitNamed,
  bClearNamediv,
  bClearNameduiv,
  bClearNamedfv,
  bClearNamedfi,
  bCheckNamed,
  bGetIntegerv,
  bCount
};
constexpr const char* kBufferNames[bCount] = {
    "glDrawBuffer",
    "glDrawBuffers",
    "glDrawBuffersARB",
    "glReadBuffer",
    "glNamedFramebufferDrawBuffer",
    "glNamedFramebufferDrawBuffers",
    "glNamedFramebufferReadBuffer",
    "glBindFramebuffer",
    "glBindFramebufferEXT",
    "glBlitNamedFramebuffer",
    "glClearNamedFramebufferiv",
    "glClearNamedFramebufferuiv",
    "glClearNamedFramebufferfv",
    "glClearNamedFramebufferfi",
    "glCheckNamedFramebufferStatus",
    "glGetIntegerv",
};

template <class F>
F bufReal(int i) {
  return reinterpret_cast<F>(g_buffers->real(i));
}

// framebuffer 0 of the program as the display has it (the stand-in FBO, or 0).
GLuint fb0(GLuint fb) {
  return fb == 0 ? g_buffers->window() : fb;
}

void bDrawBufferW(GLenum buf) {
  auto fn = bufReal<void (*)(GLenum)>(bDrawBuffer);
  if (!fn) return;
  if (!g_buffers->isWindowBound(kDrawBinding)) return fn(buf);
  g_buffers->setDraw(&buf, 1, [&](const uint32_t* b, int) { fn(b[0]); });
}
template <int I>
void bDrawBuffersW(GLsizei n, const GLenum* bufs) {
  auto fn = bufReal<void (*)(GLsizei, const GLenum*)>(I);
  if (!fn) return;
  if (n <= 0 || !bufs || !g_buffers->isWindowBound(kDrawBinding)) return fn(n, bufs);
  g_buffers->setDraw(bufs, n, [&](const uint32_t* b, int m) { fn(m, b); });
}
void bReadBufferW(GLenum buf) {
  auto fn = bufReal<void (*)(GLenum)>(bReadBuffer);
  if (!fn) return;
  if (!g_buffers->isWindowBound(kReadBinding)) return fn(buf);
  g_buffers->setRead(buf, [&](uint32_t b) { fn(b); });
}
void bNamedDrawBufferW(GLuint fb, GLenum buf) {
  auto fn = bufReal<void (*)(GLuint, GLenum)>(bNamedDrawBuffer);
  if (!fn) return;
  if (fb != 0) return fn(fb, buf);
  g_buffers->setDraw(&buf, 1, [&](const uint32_t* b, int) { fn(g_buffers->window(), b[0]); });
}
void bNamedDrawBuffersW(GLuint fb, GLsizei n, const GLenum* bufs) {
  auto fn = bufReal<void (*)(GLuint, GLsizei, const GLenum*)>(bNamedDrawBuffers);
  if (!fn) return;
  if (fb != 0 || n <= 0 || !bufs) return fn(fb0(fb), n, bufs);
  g_buffers->setDraw(bufs, n, [&](const uint32_t* b, int m) { fn(g_buffers->window(), m, b); });
}
void bNamedReadBufferW(GLuint fb, GLenum buf) {
  auto fn = bufReal<void (*)(GLuint, GLenum)>(bNamedReadBuffer);
  if (!fn) return;
  if (fb != 0) return fn(fb, buf);
  g_buffers->setRead(buf, [&](uint32_t b) { fn(g_buffers->window(), b); });
}
template <int I>
void bBindFramebufferW(GLenum target, GLuint fb) {
  if (auto fn = bufReal<void (*)(GLenum, GLuint)>(I)) fn(target, fb0(fb));
}
void bBlitNamedW(GLuint read, GLuint draw, GLint sx0, GLint sy0, GLint sx1, GLint sy1, GLint dx0,
                 GLint dy0, GLint dx1, GLint dy1, unsigned mask, GLenum filter) {
  if (auto fn = bufReal<void (*)(GLuint, GLuint, GLint, GLint, GLint, GLint, GLint, GLint, GLint,
                                 GLint, unsigned, GLenum)>(bBlitNamed))
    fn(fb0(read), fb0(draw), sx0, sy0, sx1, sy1, dx0, dy0, dx1, dy1, mask, filter);
}
template <int I, class T>
void bClearNamedW(GLuint fb, GLenum buffer, GLint drawbuffer, const T* value) {
  if (auto fn = bufReal<void (*)(GLuint, GLenum, GLint, const T*)>(I))
    fn(fb0(fb), buffer, drawbuffer, value);
}
void bClearNamedfiW(GLuint fb, GLenum buffer, GLint drawbuffer, float depth, GLint stencil) {
  if (auto fn = bufReal<void (*)(GLuint, GLenum, GLint, float, GLint)>(bClearNamedfi))
    fn(fb0(fb), buffer, drawbuffer, depth, stencil);
}
GLenum bCheckNamedW(GLuint fb, GLenum target) {
  auto fn = bufReal<GLenum (*)(GLuint, GLenum)>(bCheckNamed);
  return fn ? fn(fb0(fb), target) : 0u;
}

void* bufferWrapper(int i) {
  switch (i) {
    case bDrawBuffer:
      return reinterpret_cast<void*>(&bDrawBufferW);
    case bDrawBuffers:
      return reinterpret_cast<void*>(&bDrawBuffersW<bDrawBuffers>);
    case bDrawBuffersARB:
      return reinterpret_cast<void*>(&bDrawBuffersW<bDrawBuffersARB>);
    case bReadBuffer:
      return reinterpret_cast<void*>(&bReadBufferW);
    case bNamedDrawBuffer:
      return reinterpret_cast<void*>(&bNamedDrawBufferW);
    case bNamedDrawBuffers:
      return reinterpret_cast<void*>(&bNamedDrawBuffersW);
    case bNamedReadBuffer:
      return reinterpret_cast<void*>(&bNamedReadBufferW);
    case bBindFramebuffer:
      return reinterpret_cast<void*>(&bBindFramebufferW<bBindFramebuffer>);
    case bBindFramebufferEXT:
      return reinterpret_cast<void*>(&bBindFramebufferW<bBindFramebufferEXT>);
    case bBlitNamed:
      return reinterpret_cast<void*>(&bBlitNamedW);
    case bClearNamediv:
      return reinterpret_cast<void*>(&bClearNamedW<bClearNamediv, GLint>);
    case bClearNameduiv:
      return reinterpret_cast<void*>(&bClearNamedW<bClearNameduiv, GLuint>);
    case bClearNamedfv:
      return reinterpret_cast<void*>(&bClearNamedW<bClearNamedfv, float>);
    case bClearNamedfi:
      return reinterpret_cast<void*>(&bClearNamedfiW);
    case bCheckNamed:
      return reinterpret_cast<void*>(&bCheckNamedW);
    default:
      return nullptr;  // glGetIntegerv: used, not wrapped
  }
}

}  // namespace

uint32_t EyeBuffers::eyeBuffer(uint32_t buffer, int eye, bool fbo) {
  const bool right = eye == 1;
  switch (buffer) {
    case kFrontRight:
    case kBackRight:
    case kRight:
      return kDrop;  // no such buffer on the master's mono window
    case kBack:
    case kBackLeft:
      return fbo ? kColor0 + (right ? 1u : 0u) : (right ? kBackRight : kBackLeft);
    case kFront:
    case kFrontLeft:
      return fbo ? kColor0 + (right ? 1u : 0u) : (right ? kFrontRight : kFrontLeft);
    case kLeft:
    case kFrontAndBack:
      return fbo ? kColor0 + (right ? 1u : 0u) : (right ? kRight : kLeft);
    default:
      return buffer;  // GL_NONE, GL_AUXi: the same in both eyes
  }
}

EyeBuffers::EyeBuffers(Resolver real, std::function<unsigned()> default_fb)
    : real_(bCount, nullptr), default_fb_(std::move(default_fb)) {
  for (int i = 0; i < bCount; ++i)
    real_[static_cast<size_t>(i)] = real ? real(kBufferNames[i]) : nullptr;
  g_buffers = this;
}

EyeBuffers::~EyeBuffers() {
  if (g_buffers == this) g_buffers = nullptr;
}

void* EyeBuffers::resolve(const char* name) {
  for (int i = 0; i < bCount; ++i)
    if (std::strcmp(kBufferNames[i], name) == 0)
      return real_[static_cast<size_t>(i)] ? bufferWrapper(i) : nullptr;
  return nullptr;
}

bool EyeBuffers::isWindowBound(uint32_t binding) {
  auto get = reinterpret_cast<void (*)(GLenum, GLint*)>(real_[bGetIntegerv]);
  if (!get) return true;
  GLint fb = 0;
  get(binding, &fb);
  return static_cast<unsigned>(fb) == window();
}

bool EyeBuffers::mapDraw(const uint32_t* buffers, int n, std::vector<uint32_t>* out) const {
  const bool fbo = window() != 0;
  out->clear();
  for (int i = 0; i < n; ++i) {
    uint32_t b = eyeBuffer(buffers[i], eye_, fbo);
    if (b == kDrop) return false;
    // Two of the program's buffers may become one attachment (GL_FRONT_LEFT and
    // GL_BACK_LEFT on the stand-in): GL refuses a buffer named twice.
    if (b != 0 && std::find(out->begin(), out->end(), b) != out->end()) b = 0;
    out->push_back(b);
  }
  return true;
}

void EyeBuffers::setDraw(const uint32_t* buffers, int n,
                         const std::function<void(const uint32_t*, int)>& set) {
  std::vector<uint32_t> mapped;
  if (!mapDraw(buffers, n, &mapped)) {
    ++stats_.dropped;
    return;
  }
  program_[context_].draw.assign(buffers, buffers + n);
  ++stats_.mapped;
  set(mapped.data(), n);
}

void EyeBuffers::setRead(uint32_t buffer, const std::function<void(uint32_t)>& set) {
  uint32_t b = eyeBuffer(buffer, eye_, window() != 0);
  if (b == kDrop) {
    ++stats_.dropped;
    return;
  }
  program_[context_].read = buffer;
  ++stats_.mapped;
  set(b);
}

void EyeBuffers::makeCurrent(int context) {
  g_buffers = this;
  context_ = context;
  auto it = applied_.find(context);
  if (it == applied_.end() || it->second != eye_) apply();
}

void EyeBuffers::beginPass(int index, int eye) {
  g_buffers = this;
  if (index == 0)
    frame_start_ = program_;
  else
    program_ = frame_start_;  // the eye starts from what the frame began with
  eye_ = eye == 1 ? 1 : 0;
  applied_.clear();  // every context's buffers are set anew when it is next made current
  apply();
}

void EyeBuffers::apply() {
  const Program& p = program_[context_];
  std::vector<uint32_t> draw;
  if (!mapDraw(p.draw.data(), static_cast<int>(p.draw.size()), &draw)) return;
  const uint32_t read = eyeBuffer(p.read, eye_, window() != 0);
  auto get = reinterpret_cast<void (*)(GLenum, GLint*)>(real_[bGetIntegerv]);
  auto bind = reinterpret_cast<void (*)(GLenum, GLuint)>(real_[bBindFramebuffer]);
  auto draw_buffer = reinterpret_cast<void (*)(GLenum)>(real_[bDrawBuffer]);
  auto draw_buffers = reinterpret_cast<void (*)(GLsizei, const GLenum*)>(real_[bDrawBuffers]);
  auto read_buffer = reinterpret_cast<void (*)(GLenum)>(real_[bReadBuffer]);
  // Framebuffer 0's buffers are its own state: bind it for the change, then put back what
  // the program has bound.
  GLint was_draw = 0, was_read = 0;
  const bool rebind = get && bind;
  if (rebind) {
    get(kDrawBinding, &was_draw);
    get(kReadBinding, &was_read);
    bind(kFramebufferTarget, window());
  }
  if (draw.size() == 1 && draw_buffer)
    draw_buffer(draw[0]);
  else if (draw_buffers)
    draw_buffers(static_cast<GLsizei>(draw.size()), draw.data());
  if (read != kDrop && read_buffer) read_buffer(read);
  if (rebind) {
    bind(kDrawFb, static_cast<GLuint>(was_draw));
    bind(kReadFb, static_cast<GLuint>(was_read));
  }
  applied_[context_] = eye_;
}

}  // namespace glcave::slave
