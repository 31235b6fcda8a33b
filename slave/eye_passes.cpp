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
