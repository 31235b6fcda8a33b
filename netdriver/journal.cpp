// The state journal (journal.h). Three parts:
//  1. a rule per GL command (built once from the generated model, kWire, and the names below),
//  2. the forward analysis of each record as it arrives: which resources it writes (fully or
//     in part) and reads, following the bindings the way GL does,
//  3. compaction: a backward liveness pass that keeps a record only when one of its writes is
//     live at that point.
#include "netdriver/journal.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "gl_model.h"
#include "netdriver/gl_sizes.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"

namespace glcave::journal {
namespace {

// ---------------------------------------------------------------- resources

// A piece of state. a = type << 56 | owner (a context id, an object identity or a
// push/pop snapshot id); b = what inside it (a sub-key, or group << 48 | key for state).
struct Res {
  uint64_t a = 0, b = 0;
  bool operator==(const Res& o) const { return a == o.a && b == o.b; }
};
struct ResHash {
  size_t operator()(const Res& r) const {
    uint64_t h = r.a * 0x9E3779B97F4A7C15ull ^ (r.b + 0x632BE59BD9B4E019ull + (r.a << 6));
    return static_cast<size_t>(h ^ (h >> 29));
  }
};
enum : uint64_t { kObj = 1, kState = 2, kCtx = 3, kSnap = 4 };

// An open-addressing map from Res (never {0, 0}: every resource has a type) to V, for the
// supersede path's lookups on every record: linear probing in a power-of-two table, erase by
// shifting the run back (no tombstones), so a lookup is a multiply and a few compares.
template <class V>
class ResMap {
 public:
  V* find(const Res& r) {
    if (size_ == 0) return nullptr;
    for (size_t i = slot(r);; i = (i + 1) & mask_) {
      if (keys_[i] == r) return &vals_[i];
      if (empty(i)) return nullptr;
    }
  }
  // The value of r, inserted as `v` when absent; *fresh says which.
  V& get(const Res& r, const V& v, bool* fresh) {
    if ((size_ + 1) * 4 > keys_.size() * 3) grow();
    size_t i = slot(r);
    for (; !empty(i); i = (i + 1) & mask_)
      if (keys_[i] == r) return *fresh = false, vals_[i];
    keys_[i] = r;
    vals_[i] = v;
    ++size_;
    return *fresh = true, vals_[i];
  }
  void erase(const Res& r) {
    if (size_ == 0) return;
    size_t i = slot(r);
    for (;; i = (i + 1) & mask_) {
      if (empty(i)) return;
      if (keys_[i] == r) break;
    }
    // Backward shift: move later members of the run into the hole when their home allows.
    for (size_t j = (i + 1) & mask_; !empty(j); j = (j + 1) & mask_) {
      const size_t home = slot(keys_[j]);
      if (((j - home) & mask_) >= ((j - i) & mask_)) {
        keys_[i] = keys_[j];
        vals_[i] = vals_[j];
        i = j;
      }
    }
    keys_[i] = Res{};
    --size_;
  }
  bool empty() const { return size_ == 0; }
  void clear() {
    std::fill(keys_.begin(), keys_.end(), Res{});
    size_ = 0;
  }
  // f(key, value&) -> false to erase the entry (rebuilds the table).
  template <class F>
  void filter(F&& f) {
    std::vector<Res> k;
    std::vector<V> v;
    k.swap(keys_);
    v.swap(vals_);
    keys_.assign(k.size(), Res{});
    vals_.resize(k.size());
    size_ = 0;
    for (size_t i = 0; i < k.size(); ++i) {
      if (k[i] == Res{} || !f(k[i], v[i])) continue;
      bool fresh;
      get(k[i], v[i], &fresh);
    }
  }

 private:
  bool empty(size_t i) const { return keys_[i].a == 0 && keys_[i].b == 0; }
  size_t slot(const Res& r) const {
    uint64_t h = (r.a * 0x9E3779B97F4A7C15ull) ^ (r.b * 0xC2B2AE3D27D4EB4Full);
    h ^= h >> 32;
    return static_cast<size_t>(h * 0x9E3779B97F4A7C15ull >> shift_) & mask_;
  }
  void grow() {
    std::vector<Res> k;
    std::vector<V> v;
    k.swap(keys_);
    v.swap(vals_);
    const size_t n = k.empty() ? 64 : k.size() * 2;
    keys_.assign(n, Res{});
    vals_.resize(n);
    mask_ = n - 1;
    shift_ = 64 - static_cast<unsigned>(__builtin_ctzll(n));
    size_ = 0;
    for (size_t i = 0; i < k.size(); ++i)
      if (!(k[i] == Res{})) {
        bool fresh;
        get(k[i], v[i], &fresh);
      }
  }
  std::vector<Res> keys_;
  std::vector<V> vals_;
  size_t size_ = 0, mask_ = 0;
  unsigned shift_ = 64;
};
uint64_t typeOf(const Res& r) {
  return r.a >> 56;
}
uint32_t ownerOf(const Res& r) {
  return static_cast<uint32_t>(r.a & 0xFFFFFFFFu);
}
Res obj(uint32_t id, uint64_t sub) {
  return {kObj << 56 | id, sub};
}
Res state(uint32_t ctx, uint32_t group, uint64_t key) {
  return {kState << 56 | ctx, uint64_t{group} << 48 | (key & 0xFFFFFFFFFFFFull)};
}
Res ctxRes(uint32_t ctx) {
  return {kCtx << 56 | ctx, 0};
}

// Object sub-keys: tag << 48 | value.
constexpr uint64_t sub(uint64_t tag, uint64_t v) {
  return tag << 48 | (v & 0xFFFFFFFFFFFFull);
}
enum : uint64_t {
  kSubExists = 1,
  kSubTexLevel,
  kSubTexParam,
  kSubTexStorage,
  kSubTexMips,
  kSubTexBuffer,
  kSubBufData,
  kSubUniform,
  kSubLocation,
  kSubBlockBinding,
  kSubAttached,
  kSubLink,
  kSubPreLink,
  kSubSource,
  kSubCompiled,
  kSubAttrPtr,
  kSubAttrEnable,
  kSubAttrDivisor,
  kSubFixedPtr,
  kSubClientState,
  kSubVertexBinding,
  kSubElementBuffer,
  kSubAttachment,
  kSubDrawBuffers,
  kSubReadBuffer,
  kSubFbParam,
  kSubRbStorage,
  kSubSamplerParam,
  kSubListBody,
  kSubTfBuffer,  // a transform feedback object's indexed buffer binding
  kSubNamed,
  kSubRegion,
  kSubHeldDelete  // the deletion of a buffer a vertex array holds (deleteIdentity)
};
// The region key of a write to `family` at the given coordinates (offset and size, or level
// and rectangle): equal only for the same region of the same part.
uint64_t regionKey(uint64_t family, std::initializer_list<uint64_t> coords) {
  uint64_t h = 1469598103934665603ull ^ family;
  for (uint64_t c : coords) h = (h ^ c) * 1099511628211ull;
  return sub(kSubRegion, h ^ (h >> 40));
}

// State groups (the high 16 bits of a state key). Below 0x1000: these; above, 0x1000 + a
// command id (state set by that command alone).
enum : uint32_t {
  gEnable = 1,
  gEnableI,
  gTexSlot,
  gBufSlot,
  gBufBase,
  gProgram,
  gVao,
  gDrawFb,
  gReadFb,
  gRbSlot,
  gSamplerSlot,
  gActiveUnit,
  gClientUnit,
  gMatrixMode,
  gMatrix,
  gPixelStore,
  gStencilFunc,
  gStencilOp,
  gStencilMask,
  gMaterial,
  gLight,
  gClipPlane,
  gTexEnv,
  gTexGen,
  gCurrent,
  gCurrentTex,
  gCurrentAttrib,
  gBlendFunc,
  gBlendEq,
  gDrawableSize,
  gCamera,
  gKeyed,
  gGenericSlot,
  gDepthRange,
  gClearDepth,
  gRasterPos
};
bool isSlot(const Res& r) {
  if (typeOf(r) != kState) return false;
  uint32_t g = static_cast<uint32_t>(r.b >> 48);
  return g == gTexSlot || g == gBufSlot || g == gBufBase || g == gProgram || g == gVao ||
         g == gDrawFb || g == gReadFb || g == gRbSlot || g == gSamplerSlot || g == gGenericSlot;
}
uint32_t cmdGroup(uint16_t id) {
  return 0x1000u + id;
}

// kPush / kPop: a glPushMatrix/glPushAttrib and its pop, paired by a snapshot resource;
// kScopeKey: state the pair protects (restored by the pop).
enum class Mode : uint8_t {
  kWriteFull,
  kWritePart,
  kRead,
  kReadSub,
  kKill,
  kDeleted,
  kPush,
  kPop,
  kScopeKey,
  // A full write of one region of a part (`family`): a sub-image, a buffer range. A later
  // write of the same region, or of the whole part, supersedes it.
  kWriteRegion
};
struct Access {
  Res res;
  Mode mode;
  uint64_t family = 0;  // kWriteRegion: the sub-key of the whole part
};

// ---------------------------------------------------------------- rules

enum class Op : uint8_t {
  kSkip,
  kUnclassified,
  kLife,
  kState,
  kStateKey1,
  kStateKey2,
  kEnable,
  kEnableI,
  kTexUnitKey,
  kStencil,
  kMaterial,
  kLight,
  kClipPlane,
  kTexGen,
  kCurrent,
  kCurrentTex,
  kCurrentAttrib,
  kRasterPos,
  kActiveTexture,
  kClientActiveTexture,
  kMatrixMode,
  kBindTexture,
  kBindBuffer,
  kBindBufferBase,
  kBindFramebuffer,
  kBindRenderbuffer,
  kBindVertexArray,
  kUseProgram,
  kBindSampler,
  kBindTextureUnit,
  kBindGeneric,
  kTexImage,
  kTexSubImage,
  kTexParam,
  kTexStorage,
  kGenMipmap,
  kTexBuffer,
  kBufData,
  kBufSub,
  kCopyBuf,
  kUniform,
  kProgramUniform,
  kAttach,
  kDetach,
  kLink,
  kProgramPre,
  kBlockBinding,
  kShaderSource,
  kCompile,
  kAttrPtr,
  kAttrEnable,
  kAttrDivisor,
  kFixedPtr,
  kClientState,
  kVertexBinding,
  kFbAttach,
  kDrawBuffers,
  kReadBuffer,
  kFbParam,
  kRbStorage,
  kSamplerParam,
  kNamedEdit,
  kNamedData,
  kNamedSub,
  kMatrixLoad,
  kMatrixMul,
  kPushMatrix,
  kPopMatrix,
  kPushAttrib,
  kPopAttrib,
  kNewList,
  kEndList,
  kBegin,
  kEnd,
  kCallList,
  kCallLists,
  kTextureStorage,
  kCopyImage
};
struct Rule {
  Op op = Op::kUnclassified;
  uint16_t group = 0;  // state group of kState (commands that set the same state share one)
  uint8_t arg = 0;     // op-specific: a stencil face field, a current-attribute kind
};

bool glob(const char* p, const char* s) {
  for (; *p; ++p, ++s) {
    if (*p == '*') {
      for (const char* t = s;; ++t) {
        if (glob(p + 1, t)) return true;
        if (!*t) return false;
      }
    }
    if (!*s) return false;
    if (*p == '[') {
      const char* e = std::strchr(p, ']');
      if (!e || !std::memchr(p + 1, *s, static_cast<size_t>(e - p - 1))) return false;
      p = e;
      continue;
    }
    if (*p != *s) return false;
  }
  return !*s;
}

struct Rules {
  Rule r[gl::kCommandCount + 1];
  Rules() {
    for (uint16_t i = 1; i <= gl::kCommandCount; ++i) {
      const gl::WireInfo& w = gl::kWire[i];
      if (gl::kCommands[i].klass != gl::Class::kStreamed || w.raster)
        r[i].op = Op::kSkip;
      else if (w.life)
        r[i].op = Op::kLife;
      else if (std::strpbrk(w.names, "abcdefghijkl"))
        r[i].op = Op::kNamedEdit;  // default for commands naming an object: edits the first
    }
    // Context state set by one command (or a family sharing a group).
    state(
        "glClearColor glViewport glScissor glCullFace glFrontFace glLineWidth glPointSize "
        "glPolygonOffset glShadeModel glBlendColor glSampleCoverage glLogicOp glAlphaFunc "
        "glPrimitiveRestartIndex glProvokingVertex glMinSampleShading glLineStipple "
        "glPolygonStipple glClearAccum glClearIndex glIndexMask glPixelZoom glColorMask "
        "glDepthMask glDepthFunc glClearStencil glColorMaterial glClipControl glSampleMaski "
        "glPolygonOffsetClamp glListBase");
    group("glDepthRange glDepthRangef", gDepthRange);
    group("glClearDepth glClearDepthf", gClearDepth);
    group("glBlendFunc glBlendFuncSeparate", gBlendFunc);
    group("glBlendEquation glBlendEquationSeparate", gBlendEq);
    set("glPixelStore[if] glHint glPolygonMode glLightModel[fi] glLightModel[fi]v glFog[fi] "
        "glFog[fi]v glPointParameter[fi] glPointParameter[fi]v glClampColor glPatchParameteri "
        "glPatchParameterfv glPixelTransfer[fi] glPixelMap*",
        Op::kStateKey1);
    set("glBlendFunci glBlendFuncSeparatei glBlendEquationi glBlendEquationSeparatei glColorMaski "
        "glViewportIndexedf* glScissorIndexed* glDepthRangeIndexed",
        Op::kStateKey1);
    // Viewport arrays set indices first .. first + count - 1: the last call per range.
    set("glViewportArrayv glScissorArrayv glDepthRangeArrayv", Op::kStateKey2);
    set("glEnable glDisable", Op::kEnable);
    set("glEnablei glDisablei", Op::kEnableI);
    set("glTexEnv[fi] glTexEnv[fi]v", Op::kTexUnitKey);
    set("glStencilFunc glStencilOp glStencilMask", Op::kStencil, 0);
    set("glStencilFuncSeparate glStencilOpSeparate glStencilMaskSeparate", Op::kStencil, 1);
    set("glMaterial[fi] glMaterial[fi]v", Op::kMaterial);
    set("glLight[fi] glLight[fi]v", Op::kLight);
    set("glClipPlane glClipPlanef", Op::kClipPlane);
    set("glTexGen[dfi] glTexGen[dfi]v", Op::kTexGen);
    set("glColor[34]* glSecondaryColor3* glNormal3* glFogCoord[fd]* glIndex[dfisu]* "
        "glIndex[dfisu]v "
        "glEdgeFlag glEdgeFlagv",
        Op::kCurrent);
    set("glTexCoord[1234]*", Op::kCurrentTex);
    set("glMultiTexCoord[1234]*", Op::kCurrentAttrib);
    set("glVertexAttrib[1234]* glVertexAttribI[1234]* glVertexAttribL[1234]* "
        "glVertexAttribP[1234]*",
        Op::kCurrentAttrib);
    set("glRasterPos* glWindowPos*", Op::kRasterPos);
    set("glVertex[234]* glArrayElement glEvalCoord* glEvalPoint* glFlush glCallList glCallLists",
        Op::kSkip);
    // Query brackets and conditional rendering leave no state a late joiner needs (a query's
    // result lives one frame; the program issues it again): never kept. A query's names are
    // (its glGen/glCreate/glDeleteQueries life records, kept like any object's).
    set("glBeginQuery glEndQuery glBeginQueryIndexed glEndQueryIndexed glQueryCounter "
        "glBeginConditionalRender glEndConditionalRender",
        Op::kSkip);
    // Transform feedback captures: what they leave (the captured vertices and their count)
    // comes from the draws inside them, which are not kept either; a bracket replayed
    // without its draws would capture nothing into the object (docs/gl-stream.md "Not
    // rebuilt"). Kept unanalysed, a program capturing every frame grew the journal by two
    // records a frame.
    set("glBeginTransformFeedback glEndTransformFeedback glPauseTransformFeedback "
        "glResumeTransformFeedback",
        Op::kSkip);
    set("glCallList", Op::kCallList);
    set("glCallLists", Op::kCallLists);
    set("glActiveTexture", Op::kActiveTexture);
    set("glClientActiveTexture", Op::kClientActiveTexture);
    set("glMatrixMode", Op::kMatrixMode);
    set("glLoadIdentity glLoadMatrix[fd] glLoadTransposeMatrix[fd]", Op::kMatrixLoad);
    set("glMultMatrix[fd] glMultTransposeMatrix[fd] glTranslate[fd] glRotate[fd] glScale[fd] "
        "glFrustum glOrtho",
        Op::kMatrixMul);
    set("glPushMatrix", Op::kPushMatrix);
    set("glPopMatrix", Op::kPopMatrix);
    set("glPushAttrib", Op::kPushAttrib);
    set("glPopAttrib", Op::kPopAttrib);
    set("glNewList", Op::kNewList);
    set("glEndList", Op::kEndList);
    set("glBegin", Op::kBegin);
    set("glEnd", Op::kEnd);
    set("glBindTexture", Op::kBindTexture);
    set("glBindBuffer", Op::kBindBuffer);
    set("glBindBufferBase glBindBufferRange", Op::kBindBufferBase);
    set("glBindFramebuffer", Op::kBindFramebuffer);
    set("glBindRenderbuffer", Op::kBindRenderbuffer);
    set("glBindVertexArray", Op::kBindVertexArray);
    set("glUseProgram", Op::kUseProgram);
    set("glBindSampler", Op::kBindSampler);
    set("glBindTextureUnit", Op::kBindTextureUnit);
    set("glBindTransformFeedback glBindProgramPipeline", Op::kBindGeneric);
    set("glTexImage[123]D glCompressedTexImage[123]D glCopyTexImage[12]D "
        "glTexImage[23]DMultisample",
        Op::kTexImage);
    set("glTexSubImage[123]D glCompressedTexSubImage[123]D glCopyTexSubImage[123]D",
        Op::kTexSubImage);
    set("glTexParameter*", Op::kTexParam);
    set("glTexStorage[123]D glTexStorage[23]DMultisample", Op::kTexStorage);
    set("glTextureStorage[123]D glTextureStorage[23]DMultisample", Op::kTextureStorage);
    set("glGenerateMipmap", Op::kGenMipmap);
    set("glTexBuffer glTexBufferRange", Op::kTexBuffer);
    set("glBufferData glBufferStorage", Op::kBufData);
    set("glBufferSubData glClearBufferData glClearBufferSubData", Op::kBufSub);
    set("glCopyBufferSubData", Op::kCopyBuf);
    set("glUniform[1234]* glUniformMatrix*", Op::kUniform);
    set("glProgramUniform*", Op::kProgramUniform);
    set("glAttachShader", Op::kAttach);
    set("glDetachShader", Op::kDetach);
    set("glLinkProgram", Op::kLink);
    set("glBindAttribLocation glBindFragDataLocation* glTransformFeedbackVaryings "
        "glProgramParameteri",
        Op::kProgramPre);
    set("glUniformBlockBinding glShaderStorageBlockBinding", Op::kBlockBinding);
    set("glShaderSource", Op::kShaderSource);
    set("glCompileShader", Op::kCompile);
    set("glVertexAttribPointer glVertexAttribIPointer glVertexAttribLPointer", Op::kAttrPtr);
    set("glEnableVertexAttribArray glDisableVertexAttribArray", Op::kAttrEnable);
    set("glVertexAttribDivisor", Op::kAttrDivisor);
    set("glVertexPointer glNormalPointer glColorPointer glTexCoordPointer glSecondaryColorPointer "
        "glFogCoordPointer glEdgeFlagPointer glIndexPointer",
        Op::kFixedPtr);
    set("glEnableClientState glDisableClientState", Op::kClientState);
    set("glVertexAttribBinding glVertexAttribFormat glVertexAttribIFormat glVertexAttribLFormat "
        "glBindVertexBuffer glVertexBindingDivisor",
        Op::kVertexBinding);
    set("glFramebufferTexture glFramebufferTexture[123]D glFramebufferTextureLayer "
        "glFramebufferRenderbuffer",
        Op::kFbAttach);
    set("glDrawBuffers glDrawBuffer", Op::kDrawBuffers);
    set("glReadBuffer", Op::kReadBuffer);
    set("glFramebufferParameteri", Op::kFbParam);
    set("glRenderbufferStorage glRenderbufferStorageMultisample glNamedRenderbufferStorage "
        "glNamedRenderbufferStorageMultisample",
        Op::kRbStorage);
    set("glSamplerParameter*", Op::kSamplerParam);
    set("glNamedBufferData glNamedBufferStorage", Op::kNamedData);
    set("glNamedBufferSubData", Op::kNamedSub);
    set("glCopyImageSubData", Op::kCopyImage);
    // Query results written into a buffer (glGetQueryObject* into a GL_QUERY_BUFFER,
    // glGetQueryBufferObject*): a late joiner has not run the query (its brackets are not
    // kept), so the program's next write is the first that means anything there.
    set("glGetQueryObject* glGetQueryBufferObject*", Op::kSkip);
  }
  void set(const char* patterns, Op op, uint8_t arg = 0) {
    std::string all(patterns);
    size_t pos = 0;
    while (pos < all.size()) {
      size_t e = all.find(' ', pos);
      if (e == std::string::npos) e = all.size();
      std::string pat = all.substr(pos, e - pos);
      pos = e + 1;
      if (pat.empty()) continue;
      for (uint16_t i = 1; i <= gl::kCommandCount; ++i) {
        if (gl::kCommands[i].klass != gl::Class::kStreamed) continue;
        if (!glob(pat.c_str(), gl::kCommands[i].name)) continue;
        // The pointer forms of the current-attribute families are not current attributes.
        if ((op == Op::kCurrent || op == Op::kCurrentAttrib || op == Op::kCurrentTex) &&
            (std::strstr(gl::kCommands[i].name, "Pointer") ||
             std::strstr(gl::kCommands[i].name, "Format") ||
             std::strstr(gl::kCommands[i].name, "Binding") ||
             std::strstr(gl::kCommands[i].name, "Divisor") ||
             std::strstr(gl::kCommands[i].name, "Mask")))
          continue;
        r[i].op = op;
        r[i].arg = arg;
      }
    }
  }
  void state(const char* names) {
    set(names, Op::kState);
    std::string all(names);
    size_t pos = 0;
    while (pos < all.size()) {
      size_t e = all.find(' ', pos);
      if (e == std::string::npos) e = all.size();
      uint16_t id = gl::commandId(all.substr(pos, e - pos).c_str());
      if (id) r[id].group = static_cast<uint16_t>(cmdGroup(id) & 0xFFFF);
      pos = e + 1;
    }
  }
  void group(const char* names, uint32_t g) {
    set(names, Op::kState);
    for (uint16_t i = 1; i <= gl::kCommandCount; ++i)
      if (r[i].op == Op::kState && r[i].group == 0) r[i].group = static_cast<uint16_t>(g);
  }
};
const Rules& rules() {
  static const Rules* r = new Rules();
  return *r;
}

// ---------------------------------------------------------------- record fields

struct Field {
  uint64_t v = 0;
  std::span<const uint8_t> bytes;  // pointer fields with bytes
  bool has_bytes = false;
};

// Parses the body of command `id` by its kWire layout. False on a short or malformed body.
bool parseFields(uint16_t id, std::span<const uint8_t> body, std::vector<Field>& out) {
  out.clear();
  const gl::WireInfo& w = gl::kWire[id];
  ByteReader rd(body);
  for (const char* c = w.params; *c; ++c) {
    Field f;
    switch (*c) {
      case 'b':
        f.v = rd.u8();
        break;
      case 'h':
        f.v = rd.u16();
        break;
      case 'i':
      case 'f':
      case 'r':
        f.v = rd.u32();
        break;
      case 'q':
      case 'd':
        f.v = rd.u64();
        break;
      case 'p': {
        uint32_t tag = rd.u32();
        if (tag == nd::kPtrOffset) {
          f.v = rd.u64();
        } else if (tag != nd::kPtrNull) {
          f.bytes = rd.bytes(tag);
          f.has_bytes = true;
        }
        break;
      }
      case 's': {
        int64_t n = w.strings_count >= 0 && static_cast<size_t>(w.strings_count) < out.size()
                        ? static_cast<int32_t>(out[static_cast<size_t>(w.strings_count)].v)
                        : 0;
        for (int64_t i = 0; i < n && rd.ok(); ++i) {
          uint32_t len = rd.u32();
          if (len != nd::kPtrNull && len != nd::kPtrOffset) rd.bytes(len);
        }
        break;
      }
      default:
        return false;
    }
    if (!rd.ok()) return false;
    out.push_back(f);
  }
  return true;
}

uint32_t u32At(std::span<const uint8_t> b, size_t i) {
  uint32_t v = 0;
  std::memcpy(&v, b.data() + 4 * i, 4);
  return v;
}

// GL enums the analysis looks at.
constexpr uint32_t kTexture1D = 0x0DE0, kTexture2D = 0x0DE1, kTexture3D = 0x806F, kCubeMap = 0x8513,
                   kCubeFirst = 0x8515, kCubeLast = 0x851A;
constexpr uint32_t kTexture1DArray = 0x8C18;
constexpr uint32_t kTexture0 = 0x84C0, kTexture2DArray = 0x8C1A, kCubeMapArray = 0x9009,
                   kRectangle = 0x84F5, kRenderbuffer = 0x8D41, kTexture2DMultisample = 0x9100;
constexpr uint32_t kTexture2DMultisampleArray = 0x9102;
// Targets whose level is one glTexImage3D / glTexSubImage3D of `depth` layers (or slices).
bool layered3D(uint32_t t) {
  return t == kTexture2DArray || t == kTexture3D || t == kCubeMapArray;
}
constexpr uint32_t kArrayBuffer = 0x8892, kElementArrayBuffer = 0x8893, kUnpackBuffer = 0x88EC;
constexpr uint32_t kTransformFeedbackBuffer = 0x8C8E;
constexpr uint32_t kFramebuffer = 0x8D40, kReadFramebuffer = 0x8CA8, kDrawFramebuffer = 0x8CA9;
constexpr uint32_t kModelview = 0x1700, kProjection = 0x1701, kTextureMode = 0x1702;
constexpr uint32_t kFront = 0x0404, kBack = 0x0405, kFrontAndBack = 0x0408;
constexpr uint32_t kPosition = 0x1203, kSpotDirection = 0x1204, kEyePlane = 0x2502;
constexpr uint32_t kTextureCoordArray = 0x8078;
constexpr uint32_t kTransformBit = 0x1000, kTextureBit = 0x40000, kEnableBit = 0x2000;
constexpr uint32_t kUnpackPnames[] = {0x0CF0, 0x0CF1, 0x0CF2, 0x0CF3,
                                      0x0CF4, 0x0CF5, 0x806D, 0x806E};

// glPushAttrib's groups (GL 4.6 compatibility profile, table 23.x "Attribute groups").
constexpr uint32_t kCurrentBit = 0x1, kPointBit = 0x2, kLineBit = 0x4, kPolygonBit = 0x8,
                   kStippleBit = 0x10, kPixelModeBit = 0x20, kLightingBit = 0x40, kFogBit = 0x80,
                   kDepthBit = 0x100, kAccumBit = 0x200, kStencilBit = 0x400, kViewportBit = 0x800,
                   kColorBit = 0x4000, kHintBit = 0x8000, kScissorBit = 0x80000, kListBit = 0x20000,
                   kMultisampleBit = 0x20000000;
constexpr uint32_t kNeverRestored = 0, kUnknownGroup = 0xFFFFFFFF;

// The attribute groups whose glPopAttrib puts `cap` back, besides GL_ENABLE_BIT (which holds
// every enable).
uint32_t enableGroup(uint32_t cap) {
  if (cap == 0x0B50 || cap == 0x0B57 || (cap >= 0x4000 && cap <= 0x4007)) return kLightingBit;
  if (cap == 0x0B60) return kFogBit;
  if (cap == 0x0B71) return kDepthBit;
  if (cap == 0x0B90) return kStencilBit;
  if (cap == 0x0C11) return kScissorBit;
  if (cap == 0x0BC0 || cap == 0x0BE2 || cap == 0x0BD0 || cap == 0x0BF1 || cap == 0x0BF2)
    return kColorBit;
  if (cap == 0x0B44 || cap == 0x0B41 || cap == 0x8037 || cap == 0x2A01 || cap == 0x2A02)
    return kPolygonBit;
  if (cap == 0x0B42) return kStippleBit;
  if (cap == 0x0B20 || cap == 0x0B24) return kLineBit;
  if (cap == 0x0B10) return kPointBit;
  if (cap == 0x0BA1 || cap == 0x803A || (cap >= 0x3000 && cap <= 0x3007)) return kTransformBit;
  if (cap == kTexture1D || cap == kTexture2D || cap == kTexture3D || cap == kCubeMap ||
      (cap >= 0x0C60 && cap <= 0x0C63))
    return kTextureBit;
  if (cap == 0x809D || cap == 0x809E || cap == 0x809F || cap == 0x80A0) return kMultisampleBit;
  return 0;
}

// The attribute groups a command's own state group belongs to (commands of Op::kState and
// Op::kStateKey1, whose group is cmdGroup(id)); kUnknownGroup for the others.
uint32_t commandGroupBits(uint32_t group) {
  static const std::unordered_map<uint32_t, uint32_t>* table = [] {
    auto* t = new std::unordered_map<uint32_t, uint32_t>;
    const std::pair<const char*, uint32_t> rows[] = {
        {"glClearColor", kColorBit},
        {"glBlendColor", kColorBit},
        {"glLogicOp", kColorBit},
        {"glAlphaFunc", kColorBit},
        {"glColorMask", kColorBit},
        {"glClearIndex", kColorBit},
        {"glIndexMask", kColorBit},
        {"glClampColor", kColorBit},
        {"glViewport", kViewportBit},
        {"glScissor", kScissorBit},
        {"glCullFace", kPolygonBit},
        {"glFrontFace", kPolygonBit},
        {"glPolygonOffset", kPolygonBit},
        {"glPolygonMode", kPolygonBit},
        {"glPolygonStipple", kStippleBit},
        {"glLineWidth", kLineBit},
        {"glLineStipple", kLineBit},
        {"glPointSize", kPointBit},
        {"glPointParameterf", kPointBit},
        {"glPointParameteri", kPointBit},
        {"glPointParameterfv", kPointBit},
        {"glPointParameteriv", kPointBit},
        {"glShadeModel", kLightingBit},
        {"glColorMaterial", kLightingBit},
        {"glLightModelf", kLightingBit},
        {"glLightModeli", kLightingBit},
        {"glLightModelfv", kLightingBit},
        {"glLightModeliv", kLightingBit},
        {"glFogf", kFogBit},
        {"glFogi", kFogBit},
        {"glFogfv", kFogBit},
        {"glFogiv", kFogBit},
        {"glDepthMask", kDepthBit},
        {"glDepthFunc", kDepthBit},
        {"glClearStencil", kStencilBit},
        {"glClearAccum", kAccumBit},
        {"glSampleCoverage", kMultisampleBit},
        {"glHint", kHintBit},
        {"glListBase", kListBit},
        {"glPixelZoom", kPixelModeBit},
        {"glPixelTransferf", kPixelModeBit},
        {"glPixelTransferi", kPixelModeBit},
        {"glPixelMapfv", kPixelModeBit},
        {"glPixelMapuiv", kPixelModeBit},
        {"glPixelMapusv", kPixelModeBit},
        {"glPixelStorei", kNeverRestored},  // client state (glPushClientAttrib)
    };
    for (const auto& [name, bits] : rows)
      if (uint16_t id = gl::commandId(name)) (*t)[cmdGroup(id) & 0xFFFF] = bits;
    return t;
  }();
  auto it = table->find(group & 0xFFFF);
  return it == table->end() ? kUnknownGroup : it->second;
}

// The groups of glPushAttrib that hold state resource `r`: kNeverRestored for what no
// glPopAttrib puts back (matrices, pixel store, buffer/program/vertex array/framebuffer
// bindings), kUnknownGroup where this table does not say (then any mask counts as holding it,
// as before the table existed).
uint32_t attribGroupsOf(const Res& r) {
  const uint32_t g = static_cast<uint32_t>(r.b >> 48);
  const uint64_t key = r.b & 0xFFFFFFFFFFFFull;
  switch (g) {
    case gEnable:
      return kEnableBit | enableGroup(static_cast<uint32_t>(key));
    case gEnableI:
      return kEnableBit | kColorBit;
    case gTexSlot:
    case gTexEnv:
    case gTexGen:
    case gActiveUnit:
      return kTextureBit;
    case gMatrixMode:
    case gClipPlane:
      return kTransformBit;
    case gMaterial:
    case gLight:
      return kLightingBit;
    case gCurrent:
    case gCurrentTex:
    case gCurrentAttrib:
    case gRasterPos:
      return kCurrentBit;
    case gStencilFunc:
    case gStencilOp:
    case gStencilMask:
      return kStencilBit;
    case gBlendFunc:
    case gBlendEq:
      return kColorBit;
    case gDepthRange:
      return kViewportBit;
    case gClearDepth:
      return kDepthBit;
    case gMatrix:
    case gPixelStore:
    case gClientUnit:
    case gBufSlot:
    case gBufBase:
    case gProgram:
    case gVao:
    case gDrawFb:
    case gReadFb:
    case gRbSlot:
    case gSamplerSlot:
    case gGenericSlot:
    case gDrawableSize:
    case gCamera:
      return kNeverRestored;
    default:
      return g >= 0x1000 ? commandGroupBits(g) : kUnknownGroup;
  }
}

bool restoredByPop(const Res& r, uint32_t mask) {
  const uint32_t groups = attribGroupsOf(r);
  return groups == kUnknownGroup || (groups & mask) != 0;
}

// The format and type glGetTexImage (glReadPixels for renderbuffers) reads an internal
// format's pixels in, for the formats render targets use; false for others (not read back).
bool transferFormatOf(uint32_t ifmt, uint32_t* format, uint32_t* type) {
  constexpr uint32_t kRgba = 0x1908, kRgb = 0x1907, kRed = 0x1903, kRg = 0x8227, kDepth = 0x1902,
                     kUByte = 0x1401, kHalf = 0x140B, kFloat = 0x1406, kUInt = 0x1405,
                     kUShort = 0x1403, kDepthStencil = 0x84F9;
  switch (ifmt) {
    case kRgba:   // unsized (renderbuffers): 8 bits a channel
    case 0x8058:  // RGBA8
    case 0x8C43:  // SRGB8_ALPHA8
      return *format = kRgba, *type = kUByte, true;
    case kRgb:
    case 0x8051:  // RGB8
      return *format = kRgb, *type = kUByte, true;
    case 0x8229:  // R8
      return *format = kRed, *type = kUByte, true;
    case 0x822B:  // RG8
      return *format = kRg, *type = kUByte, true;
    case 0x881A:  // RGBA16F
      return *format = kRgba, *type = kHalf, true;
    case 0x8814:  // RGBA32F
      return *format = kRgba, *type = kFloat, true;
    case 0x81A6:  // DEPTH_COMPONENT24
      return *format = kDepth, *type = kUInt, true;
    case 0x8CAC:  // DEPTH_COMPONENT32F
      return *format = kDepth, *type = kFloat, true;
    case 0x81A5:  // DEPTH_COMPONENT16
      return *format = kDepth, *type = kUShort, true;
    case 0x805B:  // RGBA16
      return *format = kRgba, *type = kUShort, true;
    case 0x8059:  // RGB10_A2
      return *format = kRgba, *type = 0x8368 /* UNSIGNED_INT_2_10_10_10_REV */, true;
    case 0x8C3A:  // R11F_G11F_B10F
      return *format = kRgb, *type = 0x8C3B /* UNSIGNED_INT_10F_11F_11F_REV */, true;
    case 0x822D:  // R16F
      return *format = kRed, *type = kHalf, true;
    case 0x822F:  // RG16F
      return *format = kRg, *type = kHalf, true;
    case 0x822E:  // R32F
      return *format = kRed, *type = kFloat, true;
    case 0x8230:  // RG32F
      return *format = kRg, *type = kFloat, true;
    case 0x88F0:  // DEPTH24_STENCIL8
      return *format = kDepthStencil, *type = 0x84FA /* UNSIGNED_INT_24_8 */, true;
    case 0x8CAD:  // DEPTH32F_STENCIL8
      return *format = kDepthStencil, *type = 0x8DAD /* FLOAT_32_UNSIGNED_INT_24_8_REV */, true;
    case 0x8D48:  // STENCIL_INDEX8
    case 0x8D46:  // STENCIL_INDEX1, STENCIL_INDEX4, STENCIL_INDEX16 (renderbuffers): their
    case 0x8D47:  //   values as bytes (8 bits of stencil on Mesa, which stores all four as S8;
    case 0x8D49:  //   uploaded through a STENCIL_INDEX8 texture)
      return *format = 0x1901 /* STENCIL_INDEX */, *type = kUByte, true;
    default:
      break;
  }
  // Integer formats: read and uploaded as integers (RED/RG/RGBA_INTEGER).
  constexpr uint32_t kByte = 0x1400, kShort = 0x1402, kInt = 0x1404, kRedI = 0x8D94, kRgI = 0x8228,
                     kRgbaI = 0x8D99;
  switch (ifmt) {
    case 0x8231:
      return *format = kRedI, *type = kByte, true;  // R8I
    case 0x8232:
      return *format = kRedI, *type = kUByte, true;  // R8UI
    case 0x8233:
      return *format = kRedI, *type = kShort, true;  // R16I
    case 0x8234:
      return *format = kRedI, *type = kUShort, true;  // R16UI
    case 0x8235:
      return *format = kRedI, *type = kInt, true;  // R32I
    case 0x8236:
      return *format = kRedI, *type = kUInt, true;  // R32UI
    case 0x8237:
      return *format = kRgI, *type = kByte, true;  // RG8I
    case 0x8238:
      return *format = kRgI, *type = kUByte, true;  // RG8UI
    case 0x8239:
      return *format = kRgI, *type = kShort, true;  // RG16I
    case 0x823A:
      return *format = kRgI, *type = kUShort, true;  // RG16UI
    case 0x823B:
      return *format = kRgI, *type = kInt, true;  // RG32I
    case 0x823C:
      return *format = kRgI, *type = kUInt, true;  // RG32UI
    case 0x8D8E:
      return *format = kRgbaI, *type = kByte, true;  // RGBA8I
    case 0x8D7C:
      return *format = kRgbaI, *type = kUByte, true;  // RGBA8UI
    case 0x8D88:
      return *format = kRgbaI, *type = kShort, true;  // RGBA16I
    case 0x8D76:
      return *format = kRgbaI, *type = kUShort, true;  // RGBA16UI
    case 0x8D82:
      return *format = kRgbaI, *type = kInt, true;  // RGBA32I
    case 0x8D70:
      return *format = kRgbaI, *type = kUInt, true;  // RGBA32UI
    default:
      return false;
  }
}

// Whether a renderbuffer or multisample texture in `format` can be read back the way the shim
// does it (through a colour, depth, stencil or depth-stencil attachment, a multisample one
// resolved by a blit, which for integer and stencil values takes one sample of each pixel):
// all the formats transferFormat knows.
bool blitResolvable(uint32_t, uint32_t) {
  return true;
}

// Block-compressed internal formats (S3TC and its sRGB forms, RGTC, BPTC, ETC2/EAC, ASTC):
// a render target in one (a glCopyImageSubData destination) is read back compressed
// (glGetCompressedTexImage; transfer format and type 0).
bool compressedFormat(uint32_t ifmt) {
  return (ifmt >= 0x83F0 && ifmt <= 0x83F3) || (ifmt >= 0x8C4C && ifmt <= 0x8C4F) ||
         (ifmt >= 0x8DBB && ifmt <= 0x8DBE) || (ifmt >= 0x8E8C && ifmt <= 0x8E8F) ||
         (ifmt >= 0x9270 && ifmt <= 0x9279) || (ifmt >= 0x93B0 && ifmt <= 0x93BD) ||
         (ifmt >= 0x93D0 && ifmt <= 0x93DD);
}

bool isProxy(uint32_t t) {
  switch (t) {
    case 0x8063:
    case 0x8064:
    case 0x8070:
    case 0x851B:
    case 0x84F7:
    case 0x8C19:
    case 0x8C1B:
    case 0x900B:
    case 0x9101:
    case 0x9103:
      return true;
    default:
      return false;
  }
}
bool unitCap(uint32_t cap) {  // enables that belong to the active texture unit
  return cap == kTexture1D || cap == kTexture2D || cap == kTexture3D || cap == kCubeMap ||
         (cap >= 0x0C60 && cap <= 0x0C63) || cap == 0x84F5 /* RECTANGLE */;
}

// The quick path: commands whose analysis, outside display lists and push scopes, is one full
// write of a piece of context state named by the command and at most its first field (and,
// for glUniform*, the current program), worked out here without the general analysis: the
// fixed-size scalar commands of Op::kState, kStateKey1, kEnable, kCurrent*, kUniform.
// Journal::Impl::quick gives the same accesses analyse would (journal_test checks both ways).
struct Quick {
  enum Kind : uint8_t { kNone, kFixed, kKeyed, kEnable, kCurrentAny, kCurrentKeyed, kUniform };
  Kind kind = kNone;
  uint32_t group = 0;
  uint64_t key = 0;
  uint32_t size = 0;  // the body's size
};
const Quick* quickTable() {
  static const Quick* table = [] {
    auto* t = new Quick[gl::kCommandCount + 1];
    const Rules& rs = rules();
    for (uint16_t id = 1; id <= gl::kCommandCount; ++id) {
      uint32_t size = 0;
      bool fixed = true;
      const char* p = gl::kWire[id].params;
      for (const char* c = p; *c; ++c) {
        switch (*c) {
          case 'b':
            size += 1;
            break;
          case 'h':
            size += 2;
            break;
          case 'i':
          case 'f':
          case 'r':
            size += 4;
            break;
          case 'q':
          case 'd':
            size += 8;
            break;
          default:
            fixed = false;
        }
      }
      const bool first4 = p[0] == 'i' || p[0] == 'f' || p[0] == 'r';
      if (!fixed) continue;
      Quick& q = t[id];
      q.size = size;
      const Rule& rule = rs.r[id];
      const char* n = gl::kCommands[id].name;
      switch (rule.op) {
        case Op::kState:
          if (id == gl::k_glListBase) break;  // (also sets the list base)
          q.kind = Quick::kFixed;
          q.group = rule.group ? rule.group : cmdGroup(id);
          break;
        case Op::kStateKey1:
          if (!first4) break;
          q.kind = Quick::kKeyed;
          q.group = cmdGroup(id == gl::k_glPixelStoref ? gl::k_glPixelStorei : id);
          break;
        case Op::kEnable:
          if (first4) q.kind = Quick::kEnable;
          break;
        case Op::kCurrent:
          q.kind = Quick::kCurrentAny;
          q.group = gCurrent;
          q.key = static_cast<uint32_t>(n[2]) << 16 | static_cast<uint32_t>(n[3]) << 8 |
                  static_cast<uint32_t>(n[4]);
          break;
        case Op::kCurrentTex:
          q.kind = Quick::kCurrentAny;
          q.group = gCurrentTex;
          q.key = kTexture0;
          break;
        case Op::kCurrentAttrib:
          if (!first4) break;
          q.kind = Quick::kCurrentKeyed;
          q.group = std::strncmp(n, "glMultiTexCoord", 15) == 0 ? gCurrentTex : gCurrentAttrib;
          break;
        case Op::kUniform:
          if (first4) q.kind = Quick::kUniform;
          break;
        default:
          break;
      }
    }
    return t;
  }();
  return table;
}

}  // namespace

// ---------------------------------------------------------------- the journal

struct Journal::Impl {
  struct Entry {
    uint64_t seq = 0;
    size_t off = 0, len = 0;  // in arena, or in blocks[block] when block > 0
    uint32_t ctx = 0;
    uint32_t block = 0;
    enum Kind : uint8_t { kNormal, kUnclassified, kDelete, kCtxDestroy, kPending } kind = kNormal;
    bool keep = false;
    bool dead = false;   // superseded on arrival (the supersede path below): dropped at compaction
    bool force = false;  // kept because another part of its record is (decide)
    // A call of lists that pops a push made before it or leaves one of its own open is held
    // as several entries (parts before, between and after those scope ends, the bytes on the
    // last one), `couple` naming the record: kept together or not at all.
    uint32_t couple = 0;
    std::vector<Access> acc;
  };
  // Bulk records (kBulkBytes and more) live outside the arena, so compaction never moves
  // them: in a block of their own (copied once, by add) or in the batch buffer addBatch was
  // handed (not copied at all). A block goes when no entry refers to it any more; a handed
  // batch's buffer then comes back through takeRecycled.
  static constexpr size_t kBulkBytes = 16384;
  struct Block {
    std::vector<uint8_t> data;
    uint32_t refs = 0;
    bool adopted = false;  // a batch handed to addBatch
  };
  std::vector<Block> blocks{Block{}};  // block 0: none (the arena)
  std::vector<uint32_t> free_blocks;
  size_t block_bytes = 0;  // bytes of the blocks in use
  std::vector<std::vector<uint8_t>> recycled;
  std::vector<std::vector<uint8_t>> spare;  // buffers of blocks gone, for copies
  void releaseBlock(Entry& e) {
    if (!e.block) return;
    dropRef(e.block);
    e.block = 0;
  }
  void dropRef(uint32_t index) {
    Block& b = blocks[index];
    if (b.refs == 0 || --b.refs == 0) {
      block_bytes -= b.data.size();
      if (b.adopted && recycled.size() < 8) {
        b.data.clear();
        recycled.push_back(std::move(b.data));
      } else if (!b.adopted && spare.size() < 8) {
        b.data.clear();
        spare.push_back(std::move(b.data));  // for the next copy (no new pages to fault in)
      }
      b.data = {};
      b.adopted = false;
      free_blocks.push_back(index);
    }
  }
  uint32_t newBlock() {
    uint32_t b;
    if (!free_blocks.empty()) {
      b = free_blocks.back();
      free_blocks.pop_back();
    } else {
      b = static_cast<uint32_t>(blocks.size());
      blocks.emplace_back();
    }
    return b;
  }
  std::span<const uint8_t> bytesOf(const Entry& e) const {
    const std::vector<uint8_t>& v = e.block ? blocks[e.block].data : arena;
    return std::span<const uint8_t>(v.data() + e.off, e.len);
  }
  // Places a record's bytes (`whole`, inside the batch being added; `batch`: its buffer when
  // handed over) for entry e; *batch_block: the block holding the batch once taken.
  void place(Entry& e, std::span<const uint8_t> whole, std::vector<uint8_t>* batch,
             uint32_t* batch_block) {
    e.len = whole.size();
    if (whole.size() < kBulkBytes) {
      e.block = 0;
      e.off = arena.size();
      arena.insert(arena.end(), whole.begin(), whole.end());
      return;
    }
    if (batch) {
      if (!*batch_block) {
        *batch_block = newBlock();
        Block& b = blocks[*batch_block];
        b.data = std::move(*batch);  // the same buffer: `whole` still points into it
        b.adopted = true;
        block_bytes += b.data.size();
      }
      Block& b = blocks[*batch_block];
      e.block = *batch_block;
      e.off = static_cast<size_t>(whole.data() - b.data.data());
      ++b.refs;
      return;
    }
    e.block = newBlock();
    Block& b = blocks[e.block];
    for (size_t i = 0; i < spare.size(); ++i)
      if (spare[i].capacity() >= whole.size()) {
        b.data = std::move(spare[i]);
        spare.erase(spare.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      }
    b.data.assign(whole.begin(), whole.end());
    b.refs = 1;
    block_bytes += b.data.size();
    e.off = 0;
  }

  // The supersede path. A record whose one effect is a full write of one resource (a piece
  // of context state, a uniform, a binding, a buffer range...) makes the previous record of
  // that kind dead when nothing accessed the resource in between: the backward pass would
  // drop it anyway, as the later write is the last word and nobody read the earlier one. The
  // earlier record is marked dead at once (its bulk bytes go back now) or, when it is the last
  // record held, overwritten in place, so a program setting the same state again and again
  // leaves the journal's size as it was. `supersede` maps a resource to the last record that
  // wrote it this way; any other access to the resource (a read, a scope, a write by a record
  // doing more) ends that record's candidacy, and for an object's parts any access to the
  // object other than a read of the whole object (a binding) does, through `touch`; a push
  // (glPushMatrix, glPushAttrib) ends them all.
  struct Candidate {
    size_t index;    // in entries
    uint32_t stamp;  // touch[object] when it was written (objects only)
  };
  ResMap<Candidate> supersede;
  std::vector<uint32_t> touch;  // per identity: bumped by accesses that end candidacies
  size_t dead_entries = 0;
  size_t compacted_entries = 0;
  uint32_t& touchOf(uint32_t id) {
    if (id >= touch.size()) touch.resize(std::max<size_t>(ids.size(), id + 1), 0);
    return touch[id];
  }
  // The index of a record's only write when the supersede path applies to it, else -1.
  static int soleWrite(const Entry& e) {
    if (e.kind != Entry::kNormal) return -1;
    int w = -1;
    for (size_t i = 0; i < e.acc.size(); ++i) {
      Mode m = e.acc[i].mode;
      if (m == Mode::kRead || m == Mode::kReadSub) continue;
      if ((m != Mode::kWriteFull && m != Mode::kWriteRegion) || w >= 0) return -1;
      w = static_cast<int>(i);
    }
    return w;
  }
  // Whether a record is ever kept: only through a write, a scope or its kind.
  static bool hasEffect(const Entry& e) {
    if (e.kind != Entry::kNormal) return true;
    for (const Access& a : e.acc)
      if (a.mode != Mode::kRead && a.mode != Mode::kReadSub) return true;
    return false;
  }
  // Ends the candidacy of what record e accesses (but its write `own`).
  void endCandidacies(const Entry& e, int own) {
    for (size_t i = 0; i < e.acc.size(); ++i) {
      if (static_cast<int>(i) == own) continue;
      const Access& a = e.acc[i];
      supersede.erase(a.res);
      if (typeOf(a.res) == kObj && (a.mode != Mode::kRead || a.res.b != 0))
        ++touchOf(ownerOf(a.res));
    }
  }
  void kill(Entry& e) {
    e.dead = true;
    releaseBlock(e);
    ++dead_entries;
  }
  // Takes in record e (analysed; `whole`: its bytes in the batch being added).
  void store(Entry& s, std::span<const uint8_t> whole, std::vector<uint8_t>* batch,
             uint32_t* batch_block) {
    ++st.records_added;
    st.bytes_added += whole.size();
    if (!hasEffect(s)) return;  // reads only: never kept, so not held either
    // A push: its pop will put back what was there before it, so what was written before
    // must not be superseded by what is written inside.
    if (s.kind == Entry::kPending) supersede.clear();
    const int w = use_fast ? soleWrite(s) : -1;
    endCandidacies(s, w);
    if (w >= 0) {
      const Res r = s.acc[static_cast<size_t>(w)].res;
      const uint32_t stamp = typeOf(r) == kObj ? touchOf(ownerOf(r)) : 0;
      bool fresh;
      Candidate& c = supersede.get(r, Candidate{entries.size(), stamp}, &fresh);
      if (!fresh) {
        Entry& old = entries[c.index];
        const bool valid = !old.dead && c.stamp == stamp;
        if (valid && c.index + 1 == entries.size()) {
          // The last record held: overwritten in place (nothing kept comes between).
          if (!old.block && old.len == whole.size() && whole.size() < kBulkBytes) {
            std::memcpy(arena.data() + old.off, whole.data(), whole.size());
          } else {
            if (old.block)
              releaseBlock(old);
            else if (old.off + old.len == arena.size())
              arena.resize(old.off);
            place(old, whole, batch, batch_block);
          }
          old.seq = s.seq;
          old.ctx = s.ctx;
          old.acc.assign(s.acc.begin(), s.acc.end());
          c.stamp = stamp;
          return;
        }
        std::vector<Access> reuse;
        if (valid) {
          kill(old);
          reuse = std::move(old.acc);  // (a dead record's accesses are not looked at)
        }
        c = Candidate{entries.size(), stamp};
        Entry& n = entries.emplace_back();
        n.seq = s.seq;
        n.ctx = s.ctx;
        n.kind = s.kind;
        n.acc = std::move(reuse);
        n.acc.assign(s.acc.begin(), s.acc.end());
        place(n, whole, batch, batch_block);
        return;
      }
    }
    Entry& n = entries.emplace_back();
    n.seq = s.seq;
    n.ctx = s.ctx;
    n.kind = s.kind;
    n.acc = s.acc;
    place(n, whole, batch, batch_block);
  }
  bool add(std::span<const uint8_t> records, std::vector<uint8_t>* batch, std::string* error);
  Entry incoming;  // the record being added (its accesses vector reused)
  // The last record held when it came by the quick path (and is its own kind's candidate):
  // the same command again with the same key field in the same context is the same write.
  struct Tail {
    bool valid = false;
    uint16_t id = 0;
    uint32_t len = 0, ctx = 0, v0 = 0;
  } tail;
  bool repeatsTail(std::span<const uint8_t> body) {
    const Quick& q = quickTable()[tail.id];
    if (q.kind == Quick::kKeyed || q.kind == Quick::kEnable || q.kind == Quick::kCurrentKeyed ||
        q.kind == Quick::kUniform)
      if (u32At(body, 0) != tail.v0) return false;
    if (q.kind == Quick::kCurrentAny || q.kind == Quick::kCurrentKeyed) return true;
    return !curCtx().in_begin;  // (inside glBegin/glEnd anything else is vertex data)
  }
  bool use_fast = true;
  size_t held() const { return arena.size() + block_bytes; }
  // What the capture brackets left in a transform feedback object (transformFeedbacks).
  struct TfCapture {
    bool captured = false;     // a capture into it has ended
    uint32_t program = 0;      //   the program's master name current at that glEnd
    bool active = false;       // glBeginTransformFeedback without its glEnd yet
    bool paused = false;       //   and paused
    uint32_t mode = 0;         //   its primitive mode
    uint32_t active_prog = 0;  //   the program's master name current at the glBegin
    bool drawn = false;        //   a draw ran while it was not paused (it may have written)
  };
  struct Identity {
    uint8_t kind = 0;
    bool alive = true;
    uint32_t target = 0;           // textures: the target of the first bind
    bool pending_delete = false;   // programs deleted while current
    uint32_t space = 0, name = 0;  // its name and where (share group or context)
    bool render_target = false;    // textures and renderbuffers attached to a framebuffer
    TfCapture tf{};                // transform feedback objects: their captures
    uint32_t w = 0, h = 0, ifmt = 0, fmt = 0, type = 0;  // level 0 (or the storage)
    uint32_t depth = 1;  // layers of a 2D array or cube-map array (layer-faces), a 3D's depth
    uint32_t def_target = 0;
    uint32_t levels = 1;     // levels that may hold pixels (storage levels, or the highest + 1)
    uint32_t samples = 0;    // renderbuffers and 2D multisample textures
    uint8_t cube_faces = 0;  // cube maps: the faces whose level 0 glTexImage2D defined
    // Level 0 defined on `tgt`, or on cube-map face `face` (1..6; 0: not a face). A cube map
    // keeps the faces already defined with the same size and format, so it is read back once
    // all six have one.
    void defineLevel0(uint32_t tgt, uint32_t face, uint32_t ifmt_, uint32_t w_, uint32_t h_,
                      uint32_t depth_, uint32_t fmt_, uint32_t type_) {
      const bool same = def_target == kCubeMap && w == w_ && h == h_ && ifmt == ifmt_ &&
                        fmt == fmt_ && type == type_;
      def_target = face ? kCubeMap : tgt;
      cube_faces = static_cast<uint8_t>(face ? ((same ? cube_faces : 0) | 1u << (face - 1)) : 0u);
      ifmt = ifmt_;
      w = w_;
      h = h_;
      depth = depth_;
      fmt = fmt_;
      type = type_;
    }
    // Buffers deleted while a vertex array that is not bound points at them: the name is
    // gone, the storage lives (alive) until no vertex array refers to it (releaseHeld).
    bool vao_held = false;
    // A context's default object (texture 0 of a target): `space` is the context.
    bool is_default = false;
  };
  struct Scope {  // an open glPushMatrix / glPushAttrib
    uint64_t seq;
    bool attrib;
    uint32_t mask = 0;
    Res matrix;
    std::unordered_set<Res, ResHash> written;          // attrib: state written since the push
    std::unordered_map<Res, uint32_t, ResHash> slots;  // attrib: slot values at the push
    uint32_t active_unit = 0, matrix_mode = 0;
    uint32_t list_base = 0;
    bool in_call = false;  // pushed by a called list (callList): acc_at, its first access
    size_t acc_at = 0;
    size_t cut = 0;  // in_call: its entry in call_cuts
  };
  struct Ctx {
    uint32_t share = 0;  // the context whose objects this one shares (itself: its own)
    bool alive = true;
    uint32_t active_unit = 0, client_unit = 0, matrix_mode = kModelview;
    std::vector<Scope> scopes;
    uint32_t list = 0;          // the display list being compiled (identity), 0: none
    bool list_execute = false;  // compiled with GL_COMPILE_AND_EXECUTE
    uint32_t list_base = 0;     // glListBase
    bool in_begin = false;
    std::unordered_map<uint32_t, uint32_t> defaults;  // default objects per kind/target
    TfCapture tf0;                 // the default transform feedback object's captures
    bool capture_running = false;  // the bound transform feedback object's capture runs
  };

  std::vector<uint8_t> arena;
  std::vector<Entry> entries;
  uint64_t next_seq = 1;
  std::vector<Identity> ids{Identity{0, false}};  // identity 0: none
  std::vector<uint32_t> free_ids;  // identities of deleted objects no record refers to
  // (share group or context, kind, name) -> identity
  std::unordered_map<Res, uint32_t, ResHash> names;
  std::unordered_map<Res, uint32_t, ResHash> slots;                     // binding slot -> identity
  std::unordered_map<uint32_t, std::unordered_set<uint32_t>> attached;  // program -> shaders
  // Display lists (identity): the records compiled into each body (command id, length,
  // body), analysed again at each call as if issued there (callList).
  std::unordered_map<uint32_t, std::vector<uint8_t>> list_bodies;
  // A call in progress (callList): its depth (GL's nesting limit is 64), its records analysed
  // so far (bounded: past it the call is not rebuilt), whether it cannot be rebuilt (a push
  // or pop without its partner inside it, a command without a rule), and what it has fully written
  // (a later read of that inside the call reads the call's own value, not an earlier record's).
  static constexpr int kMaxListNesting = 64;
  static constexpr size_t kMaxCallRecords = 1 << 16;
  int call_depth = 0;
  size_t call_records = 0;
  bool call_failed = false;
  std::unordered_set<Res, ResHash> call_written;
  // Where the call in progress crosses a scope's end: a pop of a push made before the call
  // (`push_seq`: the push's record, `restored`: what the pop puts back) or a push of its
  // own (left open when the call ends; `cancelled` when its pop comes in the call), at the
  // call's access `at`. The record is then stored as parts split there (storeSplit).
  struct CallCut {
    size_t at = 0;
    bool pop = false, cancelled = false;
    uint64_t push_seq = 0;
    std::vector<Res> restored;
  };
  std::vector<CallCut> call_cuts;
  uint32_t next_couple = 1;
  size_t coupled_entries = 0;
  void storeSplit(Entry& s, std::span<const uint8_t> whole, std::vector<uint8_t>* batch,
                  uint32_t* batch_block);
  void callList(uint32_t l, Entry& e);
  // Per entry: the entry a query generation must come before in the snapshot (SIZE_MAX:
  // where it is), for the query names display lists compiled before it (snapshot).
  std::vector<size_t> queryGensBeforeLists() const;
  void runLists(const std::vector<uint32_t>& lists, bool add_base, Entry& e);
  void callTop(const std::vector<uint32_t>& lists, bool add_base, Entry& e);
  // Live contexts. A destroyed one is erased (cur_ctx, which may point at it, is reset), so a
  // program that makes a context per scene does not grow the map.
  std::unordered_map<uint32_t, Ctx> ctxs;
  uint32_t cur = 0;
  Ctx* cur_ctx = nullptr;  // ctxs[cur_ctx_id]
  uint32_t cur_ctx_id = 0;
  Ctx& curCtx() {
    if (!cur_ctx || cur_ctx_id != cur) {
      cur_ctx = &ctxs[cur];
      cur_ctx_id = cur;
    }
    return *cur_ctx;
  }
  uint64_t next_snap = 1;
  size_t compacted_bytes = 0;
  Stats st;
  std::vector<Field> f;  // scratch

  // -------------------------------------------------------- naming

  static bool perContext(uint8_t kind) {
    const char* k = gl::kKindNames[kind];
    return !std::strcmp(k, "framebuffer") || !std::strcmp(k, "vertexarray") ||
           !std::strcmp(k, "transformfeedback") || !std::strcmp(k, "pipeline") ||
           !std::strcmp(k, "query");
  }
  uint32_t space(uint8_t kind) {
    if (perContext(kind)) return cur;
    auto it = ctxs.find(cur);
    return it == ctxs.end() ? cur : it->second.share;
  }
  Res nameKey(uint8_t kind, uint32_t name) { return {uint64_t{space(kind)} << 8 | kind, name}; }
  uint32_t newIdentity(uint8_t kind) {
    if (!free_ids.empty()) {
      uint32_t id = free_ids.back();
      free_ids.pop_back();
      ids[id] = Identity{kind, true};
      list_bodies.erase(id);
      return id;
    }
    ids.push_back(Identity{kind, true});
    return static_cast<uint32_t>(ids.size() - 1);
  }
  // The identity a name of `kind` stands for now; an unknown non-zero name is created
  // implicitly (binding an unused name creates the object in the compatibility profile).
  uint32_t lookup(uint8_t kind, uint32_t name) {
    if (name == 0) return 0;
    Res k = nameKey(kind, name);
    auto it = names.find(k);
    if (it != names.end()) return it->second;
    uint32_t id = newIdentity(kind);
    names[k] = id;
    ids[id].space = space(kind);
    ids[id].name = name;
    return id;
  }
  uint32_t defaultObject(uint8_t kind, uint32_t key) {
    Ctx& c = curCtx();
    uint32_t k = key * 16 + kind;
    auto it = c.defaults.find(k);
    if (it != c.defaults.end()) return it->second;
    uint32_t id = newIdentity(kind);
    c.defaults[k] = id;
    ids[id].is_default = true;
    ids[id].space = cur;
    return id;
  }
  static uint8_t kindIndex(const char* name) {
    for (uint8_t i = 0; i < sizeof(gl::kKindNames) / sizeof(gl::kKindNames[0]); ++i)
      if (!std::strcmp(gl::kKindNames[i], name)) return i;
    return 0;
  }
  const uint8_t kTex = kindIndex("texture"), kBuf = kindIndex("buffer"),
                kProg = kindIndex("program"), kShader = kindIndex("shader"),
                kList = kindIndex("list"), kFb = kindIndex("framebuffer"),
                kRb = kindIndex("renderbuffer"), kVaoKind = kindIndex("vertexarray");

  // -------------------------------------------------------- slots

  Res texSlot(uint32_t unit, uint32_t target) {
    return state(cur, gTexSlot, uint64_t{unit} << 32 | target);
  }
  Res bufSlot(uint32_t target) { return state(cur, gBufSlot, target); }
  uint32_t slotValue(const Res& r) {
    auto it = slots.find(r);
    return it == slots.end() ? 0 : it->second;
  }
  // glBegin/Pause/Resume/EndTransformFeedback on the bound transform feedback object (the
  // context's default one when none is bound): whether a capture is active or paused, its
  // primitive mode and program, and whether one has ended (transformFeedbacks).
  void captureBracket(uint16_t id, std::span<const uint8_t> body, Ctx& c) {
    const uint32_t tf = slotValue(state(cur, gGenericSlot, gl::k_glBindTransformFeedback));
    TfCapture* t = tf && tf < ids.size() ? &ids[tf].tf : tf ? nullptr : &c.tf0;
    if (!t) return;
    const uint32_t prog = slotValue(state(cur, gProgram, 0));
    const uint32_t prog_name = prog && prog < ids.size() ? ids[prog].name : 0;
    if (id == gl::k_glBeginTransformFeedback) {
      if (t->active) return;  // GL_INVALID_OPERATION: the capture goes on as it was
      uint32_t mode = 0;
      if (body.size() >= 4) std::memcpy(&mode, body.data(), 4);
      t->active = true;
      t->paused = t->drawn = false;
      t->mode = mode;
      t->active_prog = prog_name;
    } else if (id == gl::k_glPauseTransformFeedback) {
      if (t->active) t->paused = true;
    } else if (id == gl::k_glResumeTransformFeedback) {
      if (t->active) t->paused = false;
    } else if (t->active) {  // glEndTransformFeedback
      t->active = t->paused = false;
      t->captured = true;
      t->program = prog_name;
    }
    c.capture_running = t->active && !t->paused;
  }
  // A draw (or a call of lists, which may draw) while the bound object's capture runs.
  void drawWhileCapturing() {
    const uint32_t tf = slotValue(state(cur, gGenericSlot, gl::k_glBindTransformFeedback));
    TfCapture* t = tf && tf < ids.size() ? &ids[tf].tf : tf ? nullptr : &curCtx().tf0;
    if (t && t->active && !t->paused) t->drawn = true;
  }
  uint32_t currentVao() {
    uint32_t v = slotValue(state(cur, gVao, 0));
    return v ? v : defaultObject(kVaoKind, 0);
  }
  static uint32_t canonTarget(uint32_t t) {
    return t >= kCubeFirst && t <= kCubeLast ? kCubeMap : t;
  }
  // The texture bound to `target` on the active unit (the default texture when none).
  uint32_t boundTexture(uint32_t target, Entry& e) {
    uint32_t unit = curCtx().active_unit;
    Res slot = texSlot(unit, canonTarget(target));
    e.acc.push_back({slot, Mode::kRead});
    e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
    uint32_t t = slotValue(slot);
    return t ? t : defaultObject(kTex, canonTarget(target) * 64 + unit);
  }
  uint32_t boundBuffer(uint32_t target, Entry& e) {
    if (target == kElementArrayBuffer) {
      uint32_t vao = currentVao();
      e.acc.push_back({state(cur, gVao, 0), Mode::kRead});
      Res r = obj(vao, sub(kSubElementBuffer, 0));
      e.acc.push_back({r, Mode::kReadSub});
      return slotValue(r);
    }
    Res slot = bufSlot(target);
    e.acc.push_back({slot, Mode::kRead});
    return slotValue(slot);
  }
  uint32_t boundFb(uint32_t target, Entry& e) {
    Res slot = state(cur, target == kReadFramebuffer ? gReadFb : gDrawFb, 0);
    e.acc.push_back({slot, Mode::kRead});
    uint32_t f0 = slotValue(slot);
    return f0 ? f0 : defaultObject(kFb, target == kReadFramebuffer ? 1 : 0);
  }
  // A binding: the slot takes `id`; the record writes the slot and reads the object.
  void bind(Entry& e, const Res& slot, uint32_t id) {
    writeState(e, slot, Mode::kWriteFull);
    if (id) e.acc.push_back({obj(id, 0), Mode::kRead});
    slots[slot] = id;
  }
  // A vertex array's reference to a buffer (an attribute's pointer, a vertex buffer binding,
  // the element buffer): slot `r` of the vertex array's identity.
  void setObjSlot(const Res& r, uint32_t b) {
    uint32_t& v = slots[r];
    const uint32_t old = v;
    v = b;
    if (old && old != b) releaseHeld(old);
  }
  // A buffer held only by vertex arrays goes once none refers to it any more.
  void releaseHeld(uint32_t b) {
    if (!b || b >= ids.size() || !ids[b].vao_held) return;
    for (const auto& [slot, v] : slots)
      if (v == b && typeOf(slot) == kObj && ids[ownerOf(slot)].alive) return;
    ids[b].vao_held = false;
    ids[b].alive = false;
  }
  void releaseAllHeld() {
    for (uint32_t i = 1; i < ids.size(); ++i)
      if (ids[i].vao_held) releaseHeld(i);
  }
  void writeState(Entry& e, const Res& r, Mode m) {
    e.acc.push_back({r, m});
    Ctx& c = curCtx();
    for (Scope& s : c.scopes)
      if (s.attrib && s.written.insert(r).second && isSlot(r)) s.slots[r] = slotValue(r);
  }
  void writeRegion(Entry& e, uint32_t id, uint64_t family, std::initializer_list<uint64_t> coords) {
    if (!id) return;
    Access a{obj(id, regionKey(family, coords)), Mode::kWriteRegion};
    a.family = family;
    e.acc.push_back(a);
  }
  void writeObj(Entry& e, uint32_t id, uint64_t s, bool full) {
    if (!id) return;
    e.acc.push_back({obj(id, s), full ? Mode::kWriteFull : Mode::kWritePart});
  }
  Res matrixRes() {
    Ctx& c = curCtx();
    uint32_t unit = c.matrix_mode == kTextureMode ? c.active_unit : 0;
    return state(cur, gMatrix, uint64_t{unit} << 32 | c.matrix_mode);
  }
  void readMatrix(Entry& e, uint32_t mode) {
    e.acc.push_back({state(cur, gMatrix, mode), Mode::kRead});
  }

  // -------------------------------------------------------- forward analysis

  bool analyse(uint16_t id, std::span<const uint8_t> body, Entry& e, std::string* error);
  // (Fields stored one by one: a pushed temporary would be read back whole before its
  // stores retire, a stall on every record of the quick path.)
  static void put(Entry& e, const Res& r, Mode m) {
    Access& a = e.acc.emplace_back();
    a.res.a = r.a;
    a.res.b = r.b;
    a.mode = m;
  }
  // The quick path (Quick above): e's accesses without analyse, or false (analyse then).
  bool quick(uint16_t id, std::span<const uint8_t> body, Entry& e) {
    if (id == 0 || id > gl::kCommandCount) return false;
    const Quick& q = quickTable()[id];
    if (q.kind == Quick::kNone || body.size() != q.size) return false;
    Ctx& c = curCtx();
    if (c.list || !c.scopes.empty() ||
        (c.in_begin && q.kind != Quick::kCurrentAny && q.kind != Quick::kCurrentKeyed))
      return false;
    e.ctx = cur;
    const uint32_t v0 = q.size >= 4 ? u32At(body, 0) : 0;
    switch (q.kind) {
      case Quick::kFixed:
        put(e, state(cur, q.group, 0), Mode::kWriteFull);
        return true;
      case Quick::kKeyed:
        put(e, state(cur, q.group, v0), Mode::kWriteFull);
        return true;
      case Quick::kEnable:
        if (unitCap(v0)) return false;  // (the active unit's)
        put(e, state(cur, gEnable, v0), Mode::kWriteFull);
        return true;
      case Quick::kCurrentAny:
        put(e, state(cur, q.group, q.key), Mode::kWriteFull);
        return true;
      case Quick::kCurrentKeyed:
        put(e, state(cur, q.group, v0), Mode::kWriteFull);
        return true;
      case Quick::kUniform: {
        if (static_cast<int32_t>(v0) < 0) return true;  // GL ignores location -1: no effect
        const Res slot = state(cur, gProgram, 0);
        put(e, slot, Mode::kRead);
        if (uint32_t p = slotValue(slot)) put(e, obj(p, sub(kSubUniform, v0)), Mode::kWriteFull);
        return true;
      }
      default:
        return false;
    }
  }
  void lifeRecord(uint16_t id, Entry& e);
  uint64_t scalarHash(uint16_t id) const {
    uint64_t h = 1469598103934665603ull ^ id;
    const char* p = gl::kWire[id].params;
    for (size_t i = 0; i < f.size() && p[i]; ++i)
      if (p[i] != 'p' && p[i] != 's') h = (h ^ f[i].v) * 1099511628211ull;
    return h;
  }
  void deleteIdentity(uint32_t identity, Entry& e);
  // A 2D multisample (array) texture's storage or image: read back (resolved, layer by layer)
  // as renderbuffers are.
  void noteMultisample(uint32_t t, uint32_t target, uint32_t samples, uint32_t ifmt, uint32_t w,
                       uint32_t h, uint32_t layers = 1) {
    Identity& d = ids[t];
    uint32_t fmt = 0, type = 0;
    const bool ms = target == kTexture2DMultisample || target == kTexture2DMultisampleArray;
    d.def_target =
        ms && transferFormatOf(ifmt, &fmt, &type) && blitResolvable(fmt, samples) ? target : 0;
    d.samples = samples;
    d.levels = 1;
    d.ifmt = ifmt;
    d.w = w;
    d.h = h;
    d.depth = target == kTexture2DMultisampleArray ? layers : 1;
    d.fmt = fmt;
    d.type = type;
  }
  // Immutable storage (glTex(ture)Storage2D/3D: levels, ifmt, w, h[, d] from field `at`) of
  // texture `t` bound at `target`: read back as a render target when its target and format
  // allow.
  // `one`: glTex(ture)Storage1D (levels, ifmt, w: a 1D texture, height 1).
  void noteStorage(uint32_t t, uint32_t target, bool one, bool two, bool three, size_t at) {
    uint32_t fmt = 0, type = 0;
    Identity& d = ids[t];
    auto fld = [&](size_t i) { return i < f.size() ? static_cast<uint32_t>(f[i].v) : 0u; };
    if (((one && target == kTexture1D) ||
         (two && (target == kTexture2D || target == kCubeMap || target == kRectangle ||
                  target == kTexture1DArray)) ||
         (three && layered3D(target))) &&
        (transferFormatOf(fld(at + 1), &fmt, &type) ||
         (compressedFormat(fld(at + 1)) && target != kTexture1D && target != kTexture1DArray &&
          target != kRectangle && target != kTexture3D))) {
      d.def_target = target;
      d.cube_faces = target == kCubeMap ? 0x3F : 0;
      d.levels = std::clamp(fld(at), 1u, 16u);
      d.ifmt = fld(at + 1);
      d.w = fld(at + 2);
      d.h = one ? 1 : fld(at + 3);
      d.depth = three ? fld(at + 4) : 1;
      d.fmt = fmt;
      d.type = type;
    } else {
      d.def_target = 0;
    }
  }
  void special(uint16_t id, std::span<const uint8_t> body, Entry& e);

  // -------------------------------------------------------- compaction

  void decide(std::vector<uint8_t>* used_out);
  void decideOnce(std::vector<uint8_t>* used_out);
  void compactNow();
};

void Journal::Impl::deleteIdentity(uint32_t identity, Entry& e) {
  if (!identity || identity >= ids.size()) return;
  Identity& d = ids[identity];
  e.acc.push_back({obj(identity, 0), Mode::kDeleted});
  // GL unbinds a deleted object from the current context's slots.
  for (auto& [slot, v] : slots)
    if (v == identity && typeOf(slot) == kState && ownerOf(slot) == cur) {
      if (d.kind == kProg && slot.b == state(cur, gProgram, 0).b) {
        d.pending_delete = true;  // a current program lives until it is no longer current
        continue;
      }
      e.acc.push_back({slot, Mode::kKill});
      v = 0;
    }
  // A buffer: the bound vertex array lets it go (GL detaches it there); another vertex array
  // pointing at it keeps its storage, so it stays alive without its name.
  bool held = false;
  if (d.kind == kBuf) {
    const uint32_t bound_vao = slotValue(state(cur, gVao, 0));
    const auto def = curCtx().defaults.find(0 * 16 + kVaoKind);
    const uint32_t vao_now = bound_vao                        ? bound_vao
                             : def == curCtx().defaults.end() ? 0
                                                              : def->second;
    for (auto& [slot, v] : slots) {
      if (v != identity || typeOf(slot) != kObj) continue;
      if (ownerOf(slot) == vao_now) {
        if ((slot.b >> 48) == kSubElementBuffer) e.acc.push_back({slot, Mode::kKill});
        v = 0;
      } else {
        held = held || ids[ownerOf(slot)].alive;
      }
    }
  }
  if (!d.pending_delete) d.alive = held;
  d.vao_held = held;
  if (held) {
    // Kept while the buffer lives (needed at the end as long as it is alive), with the
    // vertex array binding of this moment: bound there, the vertex array would let it go.
    e.acc.push_back({obj(identity, sub(kSubHeldDelete, 0)), Mode::kWriteFull});
    e.acc.push_back({state(cur, gVao, 0), Mode::kRead});
  }
  attached.erase(identity);
  list_bodies.erase(identity);  // a call of its name now calls nothing
  // The object's own slots (a vertex array's element buffer, its attributes' buffers) go
  // with it, and buffers only it held.
  std::vector<uint32_t> let_go;
  for (auto it = slots.begin(); it != slots.end();) {
    if (typeOf(it->first) == kObj && ownerOf(it->first) == identity) {
      let_go.push_back(it->second);
      it = slots.erase(it);
    } else {
      ++it;
    }
  }
  for (uint32_t b : let_go) releaseHeld(b);
}

void Journal::Impl::lifeRecord(uint16_t id, Entry& e) {
  const gl::WireInfo& w = gl::kWire[id];
  uint8_t kind = static_cast<uint8_t>(w.life_kind);
  auto field = [&](int i) -> Field& { return f[static_cast<size_t>(i)]; };
  switch (w.life) {
    case 'g': {  // gen: count, array of the new names
      Field& arr = field(w.life_b);
      if (!arr.has_bytes) return;
      for (size_t i = 0; i < arr.bytes.size() / 4; ++i) {
        uint32_t name = u32At(arr.bytes, i);
        if (!name) continue;
        uint32_t ident = newIdentity(kind);
        names[nameKey(kind, name)] = ident;
        ids[ident].space = space(kind);
        ids[ident].name = name;
        if (id == gl::k_glCreateTextures) ids[ident].target = static_cast<uint32_t>(f[0].v);
        e.acc.push_back({obj(ident, sub(kSubExists, 0)), Mode::kWriteFull});
      }
      return;
    }
    case 'c':
    case 'n': {  // create / createrange: the result is the last field
      uint32_t first = static_cast<uint32_t>(f.back().v);
      int64_t n = w.life == 'n' ? static_cast<int32_t>(field(w.life_a).v) : 1;
      if (!first) return;
      for (int64_t i = 0; i < n && i < 4096; ++i) {
        uint32_t ident = newIdentity(kind);
        names[nameKey(kind, first + static_cast<uint32_t>(i))] = ident;
        ids[ident].space = space(kind);
        ids[ident].name = first + static_cast<uint32_t>(i);
        e.acc.push_back({obj(ident, sub(kSubExists, 0)), Mode::kWriteFull});
      }
      return;
    }
    case 'd':
    case 'o':
    case 'e': {
      e.kind = Entry::kDelete;
      std::vector<uint32_t> gone;
      if (w.life == 'd') {
        Field& arr = field(w.life_b);
        if (arr.has_bytes)
          for (size_t i = 0; i < arr.bytes.size() / 4; ++i) gone.push_back(u32At(arr.bytes, i));
      } else if (w.life == 'o') {
        gone.push_back(static_cast<uint32_t>(field(w.life_a).v));
      } else {
        uint32_t first = static_cast<uint32_t>(field(w.life_a).v);
        int64_t n = static_cast<int32_t>(field(w.life_b).v);
        for (int64_t i = 0; i < n && i < 4096; ++i)
          gone.push_back(first + static_cast<uint32_t>(i));
      }
      for (uint32_t name : gone) {
        if (!name) continue;
        auto it = names.find(nameKey(kind, name));
        if (it == names.end()) continue;
        uint32_t ident = it->second;
        names.erase(it);
        deleteIdentity(ident, e);
      }
      return;
    }
    default:
      return;
  }
}

void Journal::Impl::special(uint16_t id, std::span<const uint8_t> body, Entry& e) {
  ByteReader rd(body);
  switch (id) {
    case nd::kRecContextCreate: {
      uint32_t ctx = rd.u32(), share = rd.u32();
      Ctx& c = ctxs[ctx];
      c = Ctx{};
      auto s = ctxs.find(share);
      c.share = share && s != ctxs.end() ? s->second.share : ctx;
      e.acc.push_back({ctxRes(ctx), Mode::kWriteFull});
      e.ctx = 0;  // creating needs no current context
      return;
    }
    case nd::kRecMakeCurrent: {
      cur = rd.u32();
      e.kind = Entry::kNormal;
      e.acc.clear();  // not kept: the snapshot makes contexts current where records need it
      return;
    }
    case nd::kRecContextDestroy: {
      uint32_t ctx = rd.u32();
      e.kind = Entry::kCtxDestroy;
      e.acc.push_back({ctxRes(ctx), Mode::kDeleted});
      e.ctx = 0;
      auto it = ctxs.find(ctx);
      if (it == ctxs.end()) return;
      it->second.alive = false;
      // Its own objects (framebuffers, vertex arrays...) and its defaults die with it; the
      // shared ones when no context of its share group is left.
      uint32_t group = it->second.share;
      bool group_alive = false;
      for (const auto& [cid, c] : ctxs) group_alive = group_alive || (c.alive && c.share == group);
      for (auto n = names.begin(); n != names.end();) {
        uint32_t where = static_cast<uint32_t>(n->first.a >> 8);
        uint8_t kind = static_cast<uint8_t>(n->first.a & 0xFF);
        bool gone = perContext(kind) ? where == ctx : (where == group && !group_alive);
        if (gone) {
          ids[n->second].alive = false;
          attached.erase(n->second);
          n = names.erase(n);
        } else {
          ++n;
        }
      }
      for (const auto& [k, did] : it->second.defaults) ids[did].alive = false;
      it->second.defaults.clear();
      for (auto sl = slots.begin(); sl != slots.end();) {
        bool gone = (typeOf(sl->first) == kState && ownerOf(sl->first) == ctx) ||
                    (typeOf(sl->first) == kObj && !ids[ownerOf(sl->first)].alive);
        sl = gone ? slots.erase(sl) : ++sl;
      }
      if (!group_alive)  // programs deleted while current there: gone too
        for (auto& d : ids)
          if (d.pending_delete && d.space == group) d.alive = false;
      releaseAllHeld();  // buffers held by vertex arrays of this context
      if (cur == ctx) cur = 0;
      if (cur_ctx_id == ctx) cur_ctx = nullptr;
      ctxs.erase(it);  // (its share group lives on in the others' `share`)
      return;
    }
    case nd::kRecDrawableSize:
      e.acc.push_back({state(0, gDrawableSize, 0), Mode::kWriteFull});
      e.ctx = 0;
      return;
    case nd::kRecCamera:
      e.acc.push_back({state(0, gCamera, 0), Mode::kWriteFull});
      e.ctx = 0;
      return;
    case nd::kRecBufferWrite: {
      uint32_t name = rd.u32();
      uint64_t offset = rd.u64();
      uint32_t len = rd.u32();
      writeRegion(e, lookup(kBuf, name), sub(kSubBufData, 0), {offset, len});
      return;
    }
    case nd::kRecUniformLocation: {
      uint32_t prog = rd.u32(), loc = rd.u32();
      writeObj(e, lookup(kProg, prog), sub(kSubLocation, loc), true);
      return;
    }
    default:  // ClientArray: part of the draw that follows it
      return;
  }
}

// Runs list `l`'s body (a nested call): each record analysed as if issued now, its accesses
// added to the call's record e.
void Journal::Impl::callList(uint32_t l, Entry& e) {
  if (call_depth >= kMaxListNesting || call_failed) return;  // GL stops there
  auto it = l ? list_bodies.find(l) : list_bodies.end();
  if (it == list_bodies.end()) return;  // not a list (undefined, deleted): no effect
  // (A read of the body itself: a body compiled later under the same name does not make
  // this one go while the call is kept.)
  e.acc.push_back({obj(l, sub(kSubListBody, 0)), Mode::kReadSub});
  // (A copy: a nested glNewList cannot happen, but the map may rehash as lists are named.)
  const std::vector<uint8_t> body = it->second;
  ++call_depth;
  std::string ignored;
  for (size_t at = 0; at + 6 <= body.size() && !call_failed;) {
    uint16_t id;
    uint32_t len;
    std::memcpy(&id, body.data() + at, 2);
    std::memcpy(&len, body.data() + at + 2, 4);
    at += 6;
    if (++call_records > kMaxCallRecords) {
      call_failed = true;
      break;
    }
    const size_t from = e.acc.size();
    analyse(id, std::span<const uint8_t>(body.data() + at, len), e, &ignored);
    at += len;
    // Reads of what the call itself wrote in full before are of the call's own value.
    size_t w = from;
    for (size_t i = from; i < e.acc.size(); ++i) {
      const Access& a = e.acc[i];
      if (a.mode == Mode::kRead && typeOf(a.res) == kState && call_written.count(a.res)) continue;
      e.acc[w++] = a;
    }
    e.acc.resize(w);
    for (size_t i = from; i < e.acc.size(); ++i)
      if (e.acc[i].mode == Mode::kWriteFull && typeOf(e.acc[i].res) == kState)
        call_written.insert(e.acc[i].res);
  }
  --call_depth;
}

// Runs the lists named `lists` (glListBase added when `add_base`, one list at a time, as GL
// does: a list run before may change the base); names that are no list do nothing.
void Journal::Impl::runLists(const std::vector<uint32_t>& lists, bool add_base, Entry& e) {
  for (uint32_t n : lists) {
    if (call_failed) return;
    uint32_t name = n;
    if (add_base) {
      e.acc.push_back({state(cur, cmdGroup(gl::k_glListBase), 0), Mode::kRead});
      name += curCtx().list_base;
    }
    auto nm = names.find(nameKey(kList, name));
    if (nm != names.end()) callList(nm->second, e);
  }
}

// A glCallList or glCallLists at the top (not compiled into a list). When a push or pop in
// the lists it runs has no partner inside the call, a command in them has no rule, or it
// runs too many records, the call is not rebuilt: it keeps no accesses and the state is
// left as before it (docs/gl-stream.md "Not rebuilt").
void Journal::Impl::callTop(const std::vector<uint32_t>& lists, bool add_base, Entry& e) {
  Ctx& c = curCtx();
  const Ctx saved_ctx = c;
  const auto saved_slots = slots;
  const size_t acc_from = e.acc.size();
  call_records = 0;
  call_failed = false;
  call_written.clear();
  call_cuts.clear();
  runLists(lists, add_base, e);
  Ctx& c2 = curCtx();
  if (e.kind != Entry::kNormal) call_failed = true;
  if (call_failed) {
    c2 = saved_ctx;
    slots = saved_slots;
    e.acc.resize(acc_from);
    e.kind = Entry::kNormal;
    call_cuts.clear();
  } else {
    // Pushes of the call still open are the program's now (their parts: storeSplit).
    bool split = false;
    for (const CallCut& k : call_cuts) split = split || !k.cancelled;
    if (!split) call_cuts.clear();
  }
  call_written.clear();
  call_failed = false;
}

// Stores a call record that crosses scope ends (call_cuts) as parts: the accesses before
// the first cut, the cut (a pop paired with its push, or a push left open: pending until
// its pop), the accesses up to the next cut, ..., and the last part with the record's bytes.
// The parts are coupled: decide keeps all of them when it keeps one.
void Journal::Impl::storeSplit(Entry& s, std::span<const uint8_t> whole,
                               std::vector<uint8_t>* batch, uint32_t* batch_block) {
  ++st.records_added;
  st.bytes_added += whole.size();
  supersede.clear();  // scopes begin or end here: nothing earlier may be superseded across
  for (const Access& a : s.acc)
    if (typeOf(a.res) == kObj) ++touchOf(ownerOf(a.res));
  const uint32_t couple = next_couple++;
  Ctx& c = curCtx();
  auto part = [&](uint64_t seq) -> Entry& {
    Entry& n = entries.emplace_back();
    n.seq = seq;
    n.ctx = s.ctx;
    n.couple = couple;
    n.off = arena.size();
    ++coupled_entries;
    return n;
  };
  size_t from = 0;
  uint64_t seq = s.seq;
  for (size_t k = 0; k < call_cuts.size(); ++k) {
    CallCut& cut = call_cuts[k];
    if (cut.cancelled) continue;
    part(seq).acc.assign(s.acc.begin() + static_cast<std::ptrdiff_t>(from),
                         s.acc.begin() + static_cast<std::ptrdiff_t>(cut.at));
    from = cut.at;
    const uint64_t cut_seq = next_seq++;
    if (cut.pop) {
      auto pushed = std::lower_bound(entries.begin(), entries.end(), cut.push_seq,
                                     [](const Entry& x, uint64_t q) { return x.seq < q; });
      const bool found = pushed != entries.end() && pushed->seq == cut.push_seq;
      const size_t pi = static_cast<size_t>(pushed - entries.begin());  // (before part())
      Entry& p = part(cut_seq);
      if (!found) {
        p.kind = Entry::kUnclassified;  // its push is gone (cannot happen: pending is kept)
      } else {
        Res snap{kSnap << 56 | next_snap++, 0};
        entries[pi].kind = Entry::kNormal;
        entries[pi].acc.push_back({snap, Mode::kPush});
        p.acc.push_back({snap, Mode::kPop});
        for (const Res& r : cut.restored) {
          entries[pi].acc.push_back({r, Mode::kScopeKey});
          p.acc.push_back({r, Mode::kScopeKey});
        }
      }
    } else {
      part(cut_seq).kind = Entry::kPending;  // kept until its pop says what it protects
      for (Scope& o : c.scopes)
        if (o.in_call && o.cut == k) {
          o.in_call = false;
          o.seq = cut_seq;
        }
    }
    seq = next_seq++;
  }
  Entry& last = part(seq);
  last.acc.assign(s.acc.begin() + static_cast<std::ptrdiff_t>(from), s.acc.end());
  place(last, whole, batch, batch_block);
  call_cuts.clear();
}

bool Journal::Impl::analyse(uint16_t id, std::span<const uint8_t> body, Entry& e,
                            std::string* error) {
  e.ctx = cur;
  if (id >= nd::kRecContextCreate && id <= nd::kRecLast) {
    special(id, body, e);
    return true;
  }
  if (id == 0 || id > gl::kCommandCount) {
    if (error) *error = "unknown command id " + std::to_string(id);
    return false;
  }
  const Rule& rule = rules().r[id];
  if (rule.op == Op::kSkip) {
    Ctx& c0 = curCtx();
    if (!c0.list && (id == gl::k_glBeginTransformFeedback || id == gl::k_glEndTransformFeedback ||
                     id == gl::k_glPauseTransformFeedback || id == gl::k_glResumeTransformFeedback))
      captureBracket(id, body, c0);  // what the bound object captured: transformFeedbacks
    else if (c0.capture_running && !c0.list && gl::kWire[id].raster &&
             std::strncmp(gl::kCommands[id].name, "glClear", 7) != 0)
      drawWhileCapturing();
    if (c0.list) writeObj(e, c0.list, sub(kSubListBody, 0), false);  // compiled into the list
    return true;
  }
  if (!parseFields(id, body, f)) {
    if (error)
      *error = std::string(gl::kCommands[id].name) + ": record body does not match its fields";
    return false;
  }
  Ctx& c = curCtx();
  auto v = [&](size_t i) -> uint32_t { return i < f.size() ? static_cast<uint32_t>(f[i].v) : 0; };
  // Inside glBegin/glEnd everything is vertex data of the draw, but the current attributes
  // (colour, normal...) keep the last value given there.
  bool current =
      rule.op == Op::kCurrent || rule.op == Op::kCurrentTex || rule.op == Op::kCurrentAttrib;
  if (c.in_begin && !current) {
    if (rule.op == Op::kEnd) c.in_begin = false;
    if (c.list) writeObj(e, c.list, sub(kSubListBody, 0), false);
    return true;
  }
  // Inside glNewList/glEndList commands are compiled, not run (life commands run at once).
  if (c.list && rule.op != Op::kEndList && rule.op != Op::kLife) {
    // (glBegin..glEnd in a body: vertex data, no state; glNewList there: an error in GL.)
    if (rule.op != Op::kBegin && rule.op != Op::kNewList) {
      std::vector<uint8_t>& b = list_bodies[c.list];
      const uint32_t len = static_cast<uint32_t>(body.size());
      const size_t at = b.size();
      b.resize(at + 6 + body.size());
      std::memcpy(b.data() + at, &id, 2);
      std::memcpy(b.data() + at + 2, &len, 4);
      if (!body.empty()) std::memcpy(b.data() + at + 6, body.data(), body.size());
    }
    writeObj(e, c.list, sub(kSubListBody, 0), false);
    const char* nm = gl::kWire[id].names;
    for (size_t i = 0; nm[i]; ++i)
      if (nm[i] != '-') {
        uint32_t ident = lookup(static_cast<uint8_t>(nm[i] - 'a'), v(i));
        if (ident) e.acc.push_back({obj(ident, 0), Mode::kRead});
      }
    if (rule.op == Op::kBegin) c.in_begin = true;
    return true;
  }
  switch (rule.op) {
    case Op::kSkip:
    case Op::kEnd:
      return true;
    case Op::kBegin:
      c.in_begin = true;
      if (c.capture_running) drawWhileCapturing();
      return true;
    case Op::kUnclassified: {
      if (call_depth > 0) {  // in a called list: its effect is unknown
        call_failed = true;
        return true;
      }
      e.kind = Entry::kUnclassified;
      const char* nm = gl::kWire[id].names;
      for (size_t i = 0; nm[i]; ++i)
        if (nm[i] != '-') {
          uint32_t ident = lookup(static_cast<uint8_t>(nm[i] - 'a'), v(i));
          if (ident) e.acc.push_back({obj(ident, 0), Mode::kRead});
        }
      if (st.unclassified_example.empty()) st.unclassified_example = gl::kCommands[id].name;
      return true;
    }
    case Op::kLife:
      lifeRecord(id, e);
      return true;
    case Op::kState:
      writeState(e, state(cur, rule.group ? rule.group : cmdGroup(id), 0), Mode::kWriteFull);
      if (id == gl::k_glListBase) c.list_base = v(0);
      return true;
    case Op::kStateKey1: {
      // glPixelStoref and glPixelStorei set the same state.
      uint16_t g = id == gl::k_glPixelStoref ? gl::k_glPixelStorei : id;
      writeState(e, state(cur, cmdGroup(g), v(0)), Mode::kWriteFull);
      return true;
    }
    case Op::kStateKey2:
      writeState(e, state(cur, cmdGroup(id), uint64_t{v(0)} << 24 | v(1)), Mode::kWriteFull);
      return true;
    case Op::kEnable: {
      uint32_t cap = v(0);
      uint64_t key = unitCap(cap) ? uint64_t{c.active_unit} << 32 | cap : cap;
      if (unitCap(cap)) e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      writeState(e, state(cur, gEnable, key), Mode::kWriteFull);
      return true;
    }
    case Op::kEnableI:
      writeState(e, state(cur, gEnableI, uint64_t{v(1)} << 32 | v(0)), Mode::kWriteFull);
      return true;
    case Op::kTexUnitKey:
      e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      writeState(
          e,
          state(cur, gTexEnv, uint64_t{c.active_unit} << 40 | uint64_t{v(0) & 0xFFFF} << 24 | v(1)),
          Mode::kWriteFull);
      return true;
    case Op::kStencil: {
      uint32_t face = rule.arg ? v(0) : kFrontAndBack;
      uint32_t g = std::strstr(gl::kCommands[id].name, "Func") ? gStencilFunc
                   : std::strstr(gl::kCommands[id].name, "Op") ? gStencilOp
                                                               : gStencilMask;
      if (face == kFront || face == kFrontAndBack)
        writeState(e, state(cur, g, kFront), Mode::kWriteFull);
      if (face == kBack || face == kFrontAndBack)
        writeState(e, state(cur, g, kBack), Mode::kWriteFull);
      return true;
    }
    case Op::kMaterial: {
      uint32_t face = v(0), pname = v(1);
      if (face == kFront || face == kFrontAndBack)
        writeState(e, state(cur, gMaterial, uint64_t{kFront} << 32 | pname), Mode::kWriteFull);
      if (face == kBack || face == kFrontAndBack)
        writeState(e, state(cur, gMaterial, uint64_t{kBack} << 32 | pname), Mode::kWriteFull);
      return true;
    }
    case Op::kLight:
      writeState(e, state(cur, gLight, uint64_t{v(0)} << 32 | v(1)), Mode::kWriteFull);
      if (v(1) == kPosition || v(1) == kSpotDirection) readMatrix(e, kModelview);
      return true;
    case Op::kClipPlane:
      writeState(e, state(cur, gClipPlane, v(0)), Mode::kWriteFull);
      readMatrix(e, kModelview);
      return true;
    case Op::kTexGen:
      e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      writeState(
          e,
          state(cur, gTexGen, uint64_t{c.active_unit} << 40 | uint64_t{v(0) & 0xFFFF} << 24 | v(1)),
          Mode::kWriteFull);
      if (v(1) == kEyePlane) readMatrix(e, kModelview);
      return true;
    case Op::kCurrent: {
      // Current attributes by family: the command's name without its type suffix.
      const char* n = gl::kCommands[id].name;
      uint32_t fam = static_cast<uint32_t>(n[2]) << 16 | static_cast<uint32_t>(n[3]) << 8 | n[4];
      writeState(e, state(cur, gCurrent, fam), Mode::kWriteFull);
      return true;
    }
    case Op::kCurrentTex:
      writeState(e, state(cur, gCurrentTex, kTexture0), Mode::kWriteFull);
      return true;
    case Op::kCurrentAttrib: {
      bool multi = std::strncmp(gl::kCommands[id].name, "glMultiTexCoord", 15) == 0;
      writeState(e, state(cur, multi ? gCurrentTex : gCurrentAttrib, v(0)), Mode::kWriteFull);
      return true;
    }
    case Op::kRasterPos:
      writeState(e, state(cur, gRasterPos, 0), Mode::kWriteFull);
      readMatrix(e, kModelview);
      readMatrix(e, kProjection);
      return true;
    case Op::kActiveTexture:
      writeState(e, state(cur, gActiveUnit, 0), Mode::kWriteFull);
      c.active_unit = v(0) >= kTexture0 ? v(0) - kTexture0 : 0;
      return true;
    case Op::kClientActiveTexture:
      writeState(e, state(cur, gClientUnit, 0), Mode::kWriteFull);
      c.client_unit = v(0) >= kTexture0 ? v(0) - kTexture0 : 0;
      return true;
    case Op::kMatrixMode:
      writeState(e, state(cur, gMatrixMode, 0), Mode::kWriteFull);
      c.matrix_mode = v(0);
      return true;
    case Op::kMatrixLoad:
    case Op::kMatrixMul: {
      Res m = matrixRes();
      e.acc.push_back({state(cur, gMatrixMode, 0), Mode::kRead});
      if (c.matrix_mode == kTextureMode) e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      writeState(e, m, rule.op == Op::kMatrixLoad ? Mode::kWriteFull : Mode::kWritePart);
      if (rule.op == Op::kMatrixMul) e.acc.push_back({m, Mode::kRead});
      return true;
    }
    case Op::kPushMatrix:
    case Op::kPushAttrib: {
      Scope s;
      s.seq = e.seq;
      s.attrib = rule.op == Op::kPushAttrib;
      s.mask = s.attrib ? v(0) : 0;
      s.matrix = matrixRes();
      s.active_unit = c.active_unit;
      s.matrix_mode = c.matrix_mode;
      s.list_base = c.list_base;
      if (!s.attrib) {
        e.acc.push_back({state(cur, gMatrixMode, 0), Mode::kRead});
        if (c.matrix_mode == kTextureMode)
          e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      }
      if (call_depth > 0) {  // inside a called list: its pop may come in the same call
        s.in_call = true;
        s.acc_at = e.acc.size();
        s.cut = call_cuts.size();
        call_cuts.push_back({e.acc.size(), false, false, 0, {}});
      } else {
        e.kind = Entry::kPending;  // kept until its pop says what it protects
      }
      c.scopes.push_back(std::move(s));
      return true;
    }
    case Op::kPopMatrix:
    case Op::kPopAttrib: {
      bool attrib = rule.op == Op::kPopAttrib;
      if (!attrib) {  // which stack it pops: the matrix mode (and unit) of this moment
        e.acc.push_back({state(cur, gMatrixMode, 0), Mode::kRead});
        if (c.matrix_mode == kTextureMode)
          e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      }
      // The innermost open scope of this kind.
      int at = -1;
      for (int i = static_cast<int>(c.scopes.size()) - 1; i >= 0; --i)
        if (c.scopes[static_cast<size_t>(i)].attrib == attrib &&
            (attrib || c.scopes[static_cast<size_t>(i)].matrix == matrixRes())) {
          at = i;
          break;
        }
      if (at < 0) return true;  // a stack underflow on the master too: nothing to keep
      Scope s = std::move(c.scopes[static_cast<size_t>(at)]);
      c.scopes.erase(c.scopes.begin() + at);
      // What the pop restores. Only what the push's mask holds comes back: a texture binding
      // under GL_TEXTURE_BIT, never a buffer binding or a matrix; the rest written inside
      // stays.
      std::vector<Res> restored;
      if (attrib) {
        for (const Res& r : s.written)
          if (restoredByPop(r, s.mask)) restored.push_back(r);
        for (auto& [slot, val] : s.slots)
          if (restoredByPop(slot, s.mask)) slots[slot] = val;
        if (s.mask & kTransformBit) c.matrix_mode = s.matrix_mode;  // (GL_TRANSFORM_BIT only)
        if (s.mask & kTextureBit) c.active_unit = s.active_unit;
        if (s.mask & kListBit) c.list_base = s.list_base;
      } else {
        restored.push_back(s.matrix);
      }
      if (call_depth > 0 && !s.in_call) {
        // A called list pops a push made before the call: the call's record is split here
        // (storeSplit), this part pairing with the push as a top-level pop does.
        call_cuts.push_back({e.acc.size(), true, false, s.seq, restored});
        for (const Res& r : restored) {
          call_written.erase(r);  // read from now on: the value from before the push
          for (Scope& o : c.scopes)
            if (o.attrib && o.written.insert(r).second && isSlot(r)) o.slots[r] = slotValue(r);
        }
        return true;
      }
      if (s.in_call) {
        // Push and pop in one call: what the pop restores was not changed by the call, so
        // the writes of it since the push are not the call's effect.
        call_cuts[s.cut].cancelled = true;
        std::unordered_set<Res, ResHash> back(restored.begin(), restored.end());
        // Positions after the filter: where the accesses from s.acc_at on move to, for the
        // cuts and open scopes of the other kind inside the range (a glPushMatrix left open,
        // or a pop of an earlier push, between this glPushAttrib and its pop: the call is
        // still split there).
        std::vector<size_t> moved_to(e.acc.size() - s.acc_at + 1);
        size_t w = s.acc_at;
        for (size_t i = s.acc_at; i < e.acc.size(); ++i) {
          moved_to[i - s.acc_at] = w;
          const Access& a = e.acc[i];
          const bool write = a.mode == Mode::kWriteFull || a.mode == Mode::kWritePart;
          if (write && back.count(a.res)) continue;
          e.acc[w++] = a;
        }
        moved_to.back() = w;
        auto remap = [&](size_t& pos) {
          if (pos > s.acc_at && pos - s.acc_at < moved_to.size()) pos = moved_to[pos - s.acc_at];
        };
        for (CallCut& k : call_cuts) remap(k.at);
        for (Scope& o : c.scopes)
          if (o.in_call) remap(o.acc_at);
        e.acc.resize(w);
        for (const Res& r : restored) {
          call_written.erase(r);
          for (Scope& o : c.scopes)
            if (o.attrib && o.written.insert(r).second && isSlot(r)) o.slots[r] = slotValue(r);
        }
        return true;
      }
      auto pushed = std::lower_bound(entries.begin(), entries.end(), s.seq,
                                     [](const Entry& x, uint64_t q) { return x.seq < q; });
      if (pushed == entries.end() || pushed->seq != s.seq) {
        e.kind = Entry::kUnclassified;  // its push is gone (cannot happen: pending is kept)
        return true;
      }
      Res snap{kSnap << 56 | next_snap++, 0};
      pushed->kind = Entry::kNormal;
      pushed->acc.push_back({snap, Mode::kPush});
      e.acc.push_back({snap, Mode::kPop});
      for (const Res& r : restored) {
        pushed->acc.push_back({r, Mode::kScopeKey});
        e.acc.push_back({r, Mode::kScopeKey});
        // For the scopes around this one, the pop sets the state.
        for (Scope& o : c.scopes)
          if (o.attrib && o.written.insert(r).second && isSlot(r)) o.slots[r] = slotValue(r);
      }
      return true;
    }
    case Op::kNewList: {
      uint32_t l = lookup(kList, v(0));
      writeObj(e, l, sub(kSubListBody, 0), true);
      c.list = l;
      c.list_execute = v(1) == 0x1301;  // GL_COMPILE_AND_EXECUTE
      list_bodies[l].clear();           // a new body
      return true;
    }
    case Op::kEndList: {
      writeObj(e, c.list, sub(kSubListBody, 0), false);
      const uint32_t l = c.list;
      c.list = 0;
      // GL_COMPILE_AND_EXECUTE ran the body as it was compiled: its effect is a call's,
      // taken here (nothing else ran in between), with the body's records kept by it.
      if (l && c.list_execute) callTop({ids[l].name}, false, e);
      c.list_execute = false;
      return true;
    }
    case Op::kCallList: {
      // A call runs its list's body: analysed as if its records were issued here (the body
      // compiled last, the state of the moment), so the call is kept while it has the last
      // word on some state, with the body it runs and what that reads.
      const std::vector<uint32_t> one{v(0)};
      if (c.capture_running) drawWhileCapturing();
      if (call_depth > 0)
        runLists(one, false, e);
      else
        callTop(one, false, e);
      return true;
    }
    case Op::kCallLists: {
      // glCallLists(n, type, lists): list k is glListBase + lists[k], read as `type` says.
      if (c.capture_running) drawWhileCapturing();
      const int32_t n = static_cast<int32_t>(v(0));
      const uint32_t type = v(1);
      const size_t per = type >= 0x1400 && type <= 0x1409 ? gl::callListsBytes(1, type) : 0;
      if (n <= 0 || per == 0 || f.size() < 3 || !f[2].has_bytes ||
          f[2].bytes.size() < per * static_cast<size_t>(n))
        return true;
      const uint8_t* b = f[2].bytes.data();
      std::vector<uint32_t> lists;
      lists.reserve(static_cast<size_t>(n));
      for (int32_t k = 0; k < n; ++k, b += per) {
        int64_t x = 0;
        switch (type) {
          case 0x1400:  // BYTE
            x = static_cast<int8_t>(b[0]);
            break;
          case 0x1402: {  // SHORT
            int16_t h;
            std::memcpy(&h, b, 2);
            x = h;
            break;
          }
          case 0x1403: {  // UNSIGNED_SHORT
            uint16_t h;
            std::memcpy(&h, b, 2);
            x = h;
            break;
          }
          case 0x1404:    // INT
          case 0x1405: {  // UNSIGNED_INT
            uint32_t w;
            std::memcpy(&w, b, 4);
            x = type == 0x1404 ? int64_t{static_cast<int32_t>(w)} : int64_t{w};
            break;
          }
          case 0x1406: {  // FLOAT
            float fl;
            std::memcpy(&fl, b, 4);
            x = fl >= -2147483648.0f && fl < 4294967296.0f ? static_cast<int64_t>(fl) : 0;
            break;
          }
          default:  // UNSIGNED_BYTE and 2_BYTES, 3_BYTES, 4_BYTES: big-endian bytes
            for (size_t i = 0; i < per; ++i) x = x << 8 | b[i];
            break;
        }
        lists.push_back(static_cast<uint32_t>(x));
      }
      // (f is scratch: the lists' records are parsed into it as they run.)
      if (call_depth > 0)
        runLists(lists, true, e);
      else
        callTop(lists, true, e);
      return true;
    }
    case Op::kBindTexture: {
      uint32_t target = v(0), t = lookup(kTex, v(1));
      if (t && ids[t].target == 0) ids[t].target = target;
      e.acc.push_back({state(cur, gActiveUnit, 0), Mode::kRead});
      bind(e, texSlot(c.active_unit, target), t);
      return true;
    }
    case Op::kBindTextureUnit: {
      uint32_t t = lookup(kTex, v(1));
      bind(e, texSlot(v(0), t ? ids[t].target : kTexture2D), t);
      return true;
    }
    case Op::kBindBuffer: {
      uint32_t target = v(0), b = lookup(kBuf, v(1));
      if (target == kElementArrayBuffer) {  // part of the vertex array object
        uint32_t vao = currentVao();
        e.acc.push_back({state(cur, gVao, 0), Mode::kRead});
        Res r = obj(vao, sub(kSubElementBuffer, 0));
        e.acc.push_back({r, Mode::kWriteFull});
        if (b) e.acc.push_back({obj(b, 0), Mode::kRead});
        setObjSlot(r, b);
        return true;
      }
      bind(e, bufSlot(target), b);
      return true;
    }
    case Op::kBindBufferBase: {
      uint32_t target = v(0), b = lookup(kBuf, v(2));
      if (target == kTransformFeedbackBuffer) {
        // The indexed transform feedback bindings are the bound transform feedback object's
        // (GL 4.6 13.2.1): a part of that object while one is bound, so binding another
        // buffer there under another object (or the default one) does not supersede it.
        const Res tf_slot = state(cur, gGenericSlot, gl::k_glBindTransformFeedback);
        e.acc.push_back({tf_slot, Mode::kRead});
        if (uint32_t tf = slotValue(tf_slot)) {
          Res r = obj(tf, sub(kSubTfBuffer, v(1) & 0xFFFF));
          e.acc.push_back({r, Mode::kWriteFull});
          if (b) e.acc.push_back({obj(b, 0), Mode::kRead});
          setObjSlot(r, b);
          bind(e, bufSlot(target), b);  // the generic binding point is the context's
          return true;
        }
      }
      bind(e, state(cur, gBufBase, uint64_t{target} << 16 | (v(1) & 0xFFFF)), b);
      bind(e, bufSlot(target), b);  // also the generic binding point
      return true;
    }
    case Op::kBindFramebuffer: {
      uint32_t target = v(0), fb = lookup(kFb, v(1));
      if (target == kFramebuffer || target == kDrawFramebuffer) bind(e, state(cur, gDrawFb, 0), fb);
      if (target == kFramebuffer || target == kReadFramebuffer) bind(e, state(cur, gReadFb, 0), fb);
      return true;
    }
    case Op::kBindRenderbuffer:
      bind(e, state(cur, gRbSlot, 0), lookup(kRb, v(1)));
      return true;
    case Op::kBindVertexArray:
      bind(e, state(cur, gVao, 0), lookup(kVaoKind, v(0)));
      return true;
    case Op::kUseProgram: {
      Res slot = state(cur, gProgram, 0);
      uint32_t old = slotValue(slot);
      bind(e, slot, lookup(kProg, v(0)));
      if (old && old < ids.size() && ids[old].pending_delete && slotValue(slot) != old)
        ids[old].alive = false;
      return true;
    }
    case Op::kBindSampler:
      bind(e, state(cur, gSamplerSlot, v(0)), lookup(kindIndex("sampler"), v(1)));
      return true;
    case Op::kBindGeneric: {
      const char* nm = gl::kWire[id].names;
      size_t i = 0;
      while (nm[i] && nm[i] == '-') ++i;
      bind(e, state(cur, gGenericSlot, id),
           nm[i] ? lookup(static_cast<uint8_t>(nm[i] - 'a'), v(i)) : 0);
      return true;
    }
    case Op::kTexImage:
    case Op::kTexSubImage:
    case Op::kTexParam:
    case Op::kTexStorage:
    case Op::kGenMipmap:
    case Op::kTexBuffer: {
      uint32_t target = v(0);
      if (isProxy(target)) return true;  // proxies only answer queries
      uint32_t t = boundTexture(target, e);
      uint32_t face = target >= kCubeFirst && target <= kCubeLast ? target - kCubeFirst + 1 : 0;
      if (rule.op == Op::kTexImage || rule.op == Op::kTexSubImage) {
        uint64_t level = sub(kSubTexLevel, uint64_t{face} << 32 | v(1));
        if (rule.op == Op::kTexImage)
          writeObj(e, t, level, true);
        else  // the sub-image's rectangle (all its scalars: offsets, sizes, format, type)
          writeRegion(e, t, level, {id, scalarHash(id)});
        if (t && id == gl::k_glTexImage2D && v(1) == 0) {
          // A 2D texture's level 0, or one face of a cube map's (read back once all six
          // faces have one of the same size and format).
          ids[t].defineLevel0(target, face, v(2), v(3), v(4), 1, v(6), v(7));
        } else if (t && id == gl::k_glTexImage1D && v(1) == 0 && target == kTexture1D) {
          // (target, level, ifmt, w, border, format, type)
          Identity& d = ids[t];
          d.def_target = target;
          d.cube_faces = 0;
          d.ifmt = v(2);
          d.w = v(3);
          d.h = 1;
          d.depth = 1;
          d.fmt = v(5);
          d.type = v(6);
        } else if (t && id == gl::k_glTexImage3D && v(1) == 0 && layered3D(target)) {
          Identity& d = ids[t];
          d.def_target = target;
          d.ifmt = v(2);
          d.w = v(3);
          d.h = v(4);
          d.depth = v(5);
          d.fmt = v(7);
          d.type = v(8);
        } else if (t && id == gl::k_glTexImage2DMultisample) {
          // (target, samples, ifmt, w, h, fixed locations)
          noteMultisample(t, target, v(1), v(2), v(3), v(4));
        } else if (t && id == gl::k_glTexImage3DMultisample) {
          // (target, samples, ifmt, w, h, layers, fixed locations)
          noteMultisample(t, target, v(1), v(2), v(3), v(4), v(5));
        } else if (t && v(1) == 0 &&
                   (id == gl::k_glCopyTexImage2D || id == gl::k_glCopyTexImage1D)) {
          // Level 0 copied from the read framebuffer (target, level, ifmt, x, y, w[, h],
          // border): its pixels come from draws, so it is read back as a render target, in
          // the transfer format of its internal format.
          const bool one = id == gl::k_glCopyTexImage1D;
          Identity& d = ids[t];
          uint32_t fmt = 0, type = 0;
          const uint32_t w = v(5), h = one ? 1 : v(6);
          if (transferFormatOf(v(2), &fmt, &type) &&
              (one ? target == kTexture1D
                   : face || target == kTexture2D || target == kRectangle ||
                         target == kTexture1DArray)) {
            d.defineLevel0(target, face, v(2), w, h, 1, fmt, type);
          } else {
            d.def_target = 0;
          }
        } else if (t && v(1) == 0 && compressedFormat(v(2)) &&
                   ((id == gl::k_glCompressedTexImage2D && (face || target == kTexture2D)) ||
                    (id == gl::k_glCompressedTexImage3D &&
                     (target == kTexture2DArray || target == kCubeMapArray)))) {
          // A compressed level 0 (target, level, ifmt, w, h[, d], border, size, data): read
          // back compressed when it becomes a render target (a glCopyImageSubData
          // destination).
          const bool three = id == gl::k_glCompressedTexImage3D;
          ids[t].defineLevel0(target, face, v(2), v(3), v(4), three ? v(5) : 1, 0, 0);
        } else if (t && v(1) == 0 && rule.op == Op::kTexImage) {
          ids[t].def_target = 0;  // defined otherwise: not read back
        }
        if (t && rule.op == Op::kTexImage && v(1) > 0 && v(1) < 16 &&
            (id == gl::k_glTexImage1D || id == gl::k_glTexImage2D || id == gl::k_glTexImage3D ||
             id == gl::k_glCopyTexImage1D || id == gl::k_glCopyTexImage2D ||
             id == gl::k_glCompressedTexImage2D || id == gl::k_glCompressedTexImage3D))
          ids[t].levels = std::max(ids[t].levels, v(1) + 1);  // a mip level (read back too)
        for (uint32_t p : kUnpackPnames)
          e.acc.push_back({state(cur, cmdGroup(gl::k_glPixelStorei), p), Mode::kRead});
        e.acc.push_back({bufSlot(kUnpackBuffer), Mode::kRead});
        if (std::strstr(gl::kCommands[id].name, "Copy")) {
          e.acc.push_back({state(cur, gReadFb, 0), Mode::kRead});
          // What it copies was drawn: the texture is read back like a render target.
          if (t) ids[t].render_target = true;
        }
      } else if (rule.op == Op::kTexParam) {
        writeObj(e, t, sub(kSubTexParam, v(1)), true);
      } else if (rule.op == Op::kTexStorage) {
        writeObj(e, t, sub(kSubTexStorage, 0), true);
        if (t && id == gl::k_glTexStorage2DMultisample)
          noteMultisample(t, target, v(1), v(2), v(3), v(4));
        else if (t && id == gl::k_glTexStorage3DMultisample)
          noteMultisample(t, target, v(1), v(2), v(3), v(4), v(5));
        else if (t)
          noteStorage(t, target, id == gl::k_glTexStorage1D, id == gl::k_glTexStorage2D,
                      id == gl::k_glTexStorage3D, 1);
      } else if (rule.op == Op::kGenMipmap) {
        writeObj(e, t, sub(kSubTexMips, 0), true);
        if (t) ids[t].levels = 16;  // every level there may now hold pixels: all read back
        e.acc.push_back({obj(t, sub(kSubTexLevel, 0)), Mode::kReadSub});
        for (uint32_t fc = 1; fc <= 6 && target == kCubeMap; ++fc)
          e.acc.push_back({obj(t, sub(kSubTexLevel, uint64_t{fc} << 32)), Mode::kReadSub});
      } else {
        writeObj(e, t, sub(kSubTexBuffer, 0), true);
        if (uint32_t b = lookup(kBuf, v(2))) e.acc.push_back({obj(b, 0), Mode::kRead});
      }
      return true;
    }
    case Op::kBufData:
    case Op::kBufSub: {
      uint32_t b = boundBuffer(v(0), e);
      if (rule.op == Op::kBufData)
        writeObj(e, b, sub(kSubBufData, 0), true);
      else  // glBufferSubData (target, offset, size) or glClearBuffer(Sub)Data: the range
        writeRegion(e, b, sub(kSubBufData, 0), {id, scalarHash(id)});
      return true;
    }
    case Op::kCopyBuf: {
      uint32_t src = boundBuffer(v(0), e), dst = boundBuffer(v(1), e);
      if (src) e.acc.push_back({obj(src, sub(kSubBufData, 0)), Mode::kReadSub});
      writeObj(e, dst, sub(kSubBufData, 0), false);
      return true;
    }
    case Op::kNamedData:
      writeObj(e, lookup(kBuf, v(0)), sub(kSubBufData, 0), true);
      return true;
    case Op::kNamedSub:
      writeRegion(e, lookup(kBuf, v(0)), sub(kSubBufData, 0), {id, scalarHash(id)});
      return true;
    case Op::kUniform: {
      int32_t loc = static_cast<int32_t>(v(0));
      if (loc < 0) return true;  // GL ignores location -1
      Res slot = state(cur, gProgram, 0);
      e.acc.push_back({slot, Mode::kRead});
      writeObj(e, slotValue(slot), sub(kSubUniform, static_cast<uint32_t>(loc)), true);
      return true;
    }
    case Op::kProgramUniform: {
      int32_t loc = static_cast<int32_t>(v(1));
      if (loc >= 0)
        writeObj(e, lookup(kProg, v(0)), sub(kSubUniform, static_cast<uint32_t>(loc)), true);
      return true;
    }
    case Op::kAttach:
    case Op::kDetach: {
      uint32_t p = lookup(kProg, v(0)), s = lookup(kShader, v(1));
      if (!p || !s) return true;
      writeObj(e, p, sub(kSubAttached, s), true);
      e.acc.push_back({obj(s, 0), Mode::kRead});
      if (rule.op == Op::kAttach)
        attached[p].insert(s);
      else
        attached[p].erase(s);
      return true;
    }
    case Op::kLink: {
      uint32_t p = lookup(kProg, v(0));
      writeObj(e, p, sub(kSubLink, 0), true);
      for (uint32_t s : attached[p]) {
        e.acc.push_back({obj(p, sub(kSubAttached, s)), Mode::kReadSub});
        e.acc.push_back({obj(s, sub(kSubCompiled, 0)), Mode::kReadSub});
      }
      return true;
    }
    case Op::kProgramPre:
      writeObj(e, lookup(kProg, v(0)), sub(kSubPreLink, 0), false);
      return true;
    case Op::kBlockBinding:
      writeObj(e, lookup(kProg, v(0)), sub(kSubBlockBinding, v(1)), true);
      return true;
    case Op::kShaderSource:
      writeObj(e, lookup(kShader, v(0)), sub(kSubSource, 0), true);
      return true;
    case Op::kCompile: {
      uint32_t s = lookup(kShader, v(0));
      writeObj(e, s, sub(kSubCompiled, 0), true);
      if (s) e.acc.push_back({obj(s, sub(kSubSource, 0)), Mode::kReadSub});
      return true;
    }
    case Op::kAttrPtr:
    case Op::kFixedPtr: {
      uint32_t vao = currentVao();
      e.acc.push_back({state(cur, gVao, 0), Mode::kRead});
      Res slot = bufSlot(kArrayBuffer);
      e.acc.push_back({slot, Mode::kRead});
      uint64_t key = rule.op == Op::kAttrPtr ? sub(kSubAttrPtr, v(0))
                     : id == gl::k_glTexCoordPointer
                         ? sub(kSubFixedPtr, uint64_t{c.client_unit} << 16 | id)
                         : sub(kSubFixedPtr, id);
      if (id == gl::k_glTexCoordPointer) e.acc.push_back({state(cur, gClientUnit, 0), Mode::kRead});
      writeObj(e, vao, key, true);
      if (vao) setObjSlot(obj(vao, key), slotValue(slot));  // the buffer it now points into
      return true;
    }
    case Op::kAttrEnable:
    case Op::kAttrDivisor:
    case Op::kClientState:
    case Op::kVertexBinding: {
      uint32_t vao = currentVao();
      e.acc.push_back({state(cur, gVao, 0), Mode::kRead});
      uint64_t key;
      if (rule.op == Op::kAttrEnable) {
        key = sub(kSubAttrEnable, v(0));
      } else if (rule.op == Op::kAttrDivisor) {
        key = sub(kSubAttrDivisor, v(0));
      } else if (rule.op == Op::kClientState) {
        bool unit = v(0) == kTextureCoordArray;
        if (unit) e.acc.push_back({state(cur, gClientUnit, 0), Mode::kRead});
        key = sub(kSubClientState, (unit ? uint64_t{c.client_unit} << 32 : 0) | v(0));
      } else {
        key = sub(kSubVertexBinding, uint64_t{id} << 32 | v(0));
        if (id == gl::k_glBindVertexBuffer) {
          uint32_t b = lookup(kBuf, v(1));
          if (b) e.acc.push_back({obj(b, 0), Mode::kRead});
          if (vao) setObjSlot(obj(vao, key), b);
        }
      }
      writeObj(e, vao, key, true);
      return true;
    }
    case Op::kFbAttach: {
      uint32_t fb = boundFb(v(0), e);
      writeObj(e, fb, sub(kSubAttachment, v(1)), true);
      const char* nm = gl::kWire[id].names;
      for (size_t i = 0; nm[i]; ++i)
        if (nm[i] != '-')
          if (uint32_t ident = lookup(static_cast<uint8_t>(nm[i] - 'a'), v(i))) {
            e.acc.push_back({obj(ident, 0), Mode::kRead});
            if (ids[ident].kind == kTex || ids[ident].kind == kRb) ids[ident].render_target = true;
          }
      return true;
    }
    case Op::kDrawBuffers:
      writeObj(e, boundFb(kDrawFramebuffer, e), sub(kSubDrawBuffers, 0), true);
      return true;
    case Op::kReadBuffer:
      writeObj(e, boundFb(kReadFramebuffer, e), sub(kSubReadBuffer, 0), true);
      return true;
    case Op::kFbParam:
      writeObj(e, boundFb(v(0), e), sub(kSubFbParam, v(1)), true);
      return true;
    case Op::kTextureStorage: {  // glTextureStorage2D/3D(texture, levels, ifmt, w, h[, d]),
                                 // glTextureStorage2DMultisample(texture, samples, ifmt, w, h,
                                 // fixed)
      uint32_t t = lookup(kTex, v(0));
      writeObj(e, t, sub(kSubTexStorage, 0), true);
      if (t && id == gl::k_glTextureStorage2DMultisample)
        noteMultisample(t, ids[t].target, v(1), v(2), v(3), v(4));
      else if (t && id == gl::k_glTextureStorage3DMultisample)
        noteMultisample(t, ids[t].target, v(1), v(2), v(3), v(4), v(5));
      else if (t)
        noteStorage(t, ids[t].target, id == gl::k_glTextureStorage1D,
                    id == gl::k_glTextureStorage2D, id == gl::k_glTextureStorage3D, 1);
      return true;
    }
    case Op::kRbStorage: {
      // glRenderbufferStorage[Multisample](target, [samples,] ifmt, w, h), the Named forms
      // with the renderbuffer instead of the target.
      uint32_t rb = 0;
      if (std::strncmp(gl::kCommands[id].name, "glNamed", 7) == 0) {
        rb = lookup(kRb, v(0));
      } else {
        Res slot = state(cur, gRbSlot, 0);
        e.acc.push_back({slot, Mode::kRead});
        rb = slotValue(slot);
      }
      writeObj(e, rb, sub(kSubRbStorage, 0), true);
      if (rb) {
        const size_t at = std::strstr(gl::kCommands[id].name, "Multisample") ? 2 : 1;
        Identity& d = ids[rb];
        uint32_t fmt = 0, type = 0;
        d.samples = at == 2 ? v(1) : 0;
        d.def_target = transferFormatOf(v(at), &fmt, &type) && blitResolvable(fmt, d.samples)
                           ? kRenderbuffer
                           : 0;
        d.ifmt = v(at);
        d.w = v(at + 1);
        d.h = v(at + 2);
        d.depth = 1;
        d.fmt = fmt;
        d.type = type;
      }
      return true;
    }
    case Op::kSamplerParam:
      writeObj(e, lookup(kindIndex("sampler"), v(0)), sub(kSubSamplerParam, v(1)), true);
      return true;
    case Op::kCopyImage: {
      // glCopyImageSubData(src, srcTarget, srcLevel, x, y, z, dst, dstTarget, dstLevel, x, y,
      // z, w, h, d): a region of the destination's level written from the source's level
      // (read, with the uploads it holds at this point). Both names are textures, or
      // renderbuffers where their target is GL_RENDERBUFFER. The destination's pixels may
      // come from draws (a render-target source): it is read back like a render target.
      auto named = [&](uint32_t name, uint32_t target) {
        return lookup(target == kRenderbuffer ? kRb : kTex, name);
      };
      const uint32_t src = named(v(0), v(1)), dst = named(v(6), v(7));
      if (src) {
        e.acc.push_back({obj(src, 0), Mode::kRead});
        if (v(1) != kRenderbuffer && v(1) != kCubeMap)
          e.acc.push_back({obj(src, sub(kSubTexLevel, v(2))), Mode::kReadSub});
      }
      if (!dst) {
        e.kind = Entry::kUnclassified;  // names object 0 (an error in GL): kept as it is
        return true;
      }
      if (v(7) == kRenderbuffer)
        writeObj(e, dst, sub(kSubNamed, scalarHash(id)), true);
      else
        writeRegion(e, dst, sub(kSubTexLevel, v(8)), {id, scalarHash(id)});
      ids[dst].render_target = true;
      return true;
    }
    case Op::kNamedEdit: {
      // The first named object is edited (in part: the journal does not know which part);
      // the others are read.
      const char* nm = gl::kWire[id].names;
      bool first = true;
      for (size_t i = 0; nm[i]; ++i) {
        if (nm[i] == '-') continue;
        uint32_t ident = lookup(static_cast<uint8_t>(nm[i] - 'a'), v(i));
        if (!ident) continue;
        if (first) {  // the same command with the same scalars supersedes an earlier call
          writeObj(e, ident, sub(kSubNamed, scalarHash(id)), true);
        } else {
          e.acc.push_back({obj(ident, 0), Mode::kRead});
          // glNamedFramebufferTexture*/Renderbuffer: what it attaches may be drawn into.
          if ((ids[ident].kind == kTex || ids[ident].kind == kRb) &&
              std::strncmp(gl::kCommands[id].name, "glNamedFramebuffer", 18) == 0)
            ids[ident].render_target = true;
        }
        first = false;
      }
      if (first) e.kind = Entry::kUnclassified;  // names only object 0: keep it
      // DSA references of a vertex array to a buffer (for a buffer deleted while held).
      if (id == gl::k_glVertexArrayVertexBuffer || id == gl::k_glVertexArrayElementBuffer) {
        const bool elements = id == gl::k_glVertexArrayElementBuffer;
        if (uint32_t vao = lookup(kVaoKind, v(0)))
          setObjSlot(obj(vao, elements ? sub(kSubElementBuffer, 0)
                                       : sub(kSubVertexBinding,
                                             uint64_t{gl::k_glBindVertexBuffer} << 32 | v(1))),
                     lookup(kBuf, v(elements ? 1 : 2)));
      }
      return true;
    }
  }
  return true;
}

// -------------------------------------------------------- compaction

// The backward liveness pass, again while a record held in parts (a call of lists crossing
// scope ends) has some parts kept and others not: those are forced and the pass runs again
// (forcing only adds, so it ends).
void Journal::Impl::decide(std::vector<uint8_t>* used_out) {
  for (Entry& e : entries) e.force = false;
  for (;;) {
    decideOnce(used_out);
    std::unordered_set<uint32_t> kept;
    for (const Entry& e : entries)
      if (e.couple && e.keep && !e.dead) kept.insert(e.couple);
    bool more = false;
    for (Entry& e : entries) {
      if (e.dead || e.force) continue;
      if (e.couple && !e.keep && kept.count(e.couple)) more = e.force = true;
      // A kept pop that reads something (the matrix mode) is forced, so the next pass
      // keeps what it reads.
      if (e.keep && e.kind == Entry::kNormal) {
        bool pop = false, reads = false;
        for (const Access& a : e.acc) {
          pop = pop || a.mode == Mode::kPop;
          reads = reads || a.mode == Mode::kRead;
        }
        if (pop && reads) more = e.force = true;
      }
    }
    if (!more) return;
  }
}

// The backward liveness pass: sets Entry::keep.
void Journal::Impl::decideOnce(std::vector<uint8_t>* used_out) {
  std::vector<uint8_t> obj_needed(ids.size(), 0), used(ids.size(), 0);
  for (size_t i = 1; i < ids.size(); ++i) obj_needed[i] = ids[i].alive;
  std::unordered_set<Res, ResHash> killed;              // object subs overwritten later
  std::unordered_map<Res, bool, ResHash> state_needed;  // absent: its value at the end
  std::unordered_set<uint32_t> ctx_used;
  // pop snapshot -> (its entry, whether each protected key was needed after it)
  std::unordered_map<uint64_t, std::pair<size_t, std::vector<bool>>> pops;
  auto endValid = [&](const Res& r) {
    uint64_t t = typeOf(r);
    if (t == kSnap) return false;
    uint32_t ctx = ownerOf(r);
    if (ctx == 0) return true;
    auto it = ctxs.find(ctx);
    return it != ctxs.end() && it->second.alive;
  };
  auto needed = [&](const Res& r) -> bool {
    if (typeOf(r) == kObj) {
      uint32_t id = ownerOf(r);
      return id < obj_needed.size() && obj_needed[id] && !killed.count(r);
    }
    auto it = state_needed.find(r);
    return it != state_needed.end() ? it->second : endValid(r);
  };
  // Regions superseded later, per part: a read of the whole part needs them again.
  std::unordered_map<Res, std::vector<Res>, ResHash> region_kills;
  auto setNeeded = [&](const Res& r, bool yes) {
    if (typeOf(r) == kObj) {
      if (yes) {
        killed.erase(r);
        if (auto it = region_kills.find(r); it != region_kills.end()) {
          for (const Res& x : it->second) killed.erase(x);
          region_kills.erase(it);
        }
      } else {
        killed.insert(r);
      }
      return;
    }
    state_needed[r] = yes;
  };
  auto neededWrite = [&](const Access& a) {
    if (a.mode == Mode::kWriteRegion)
      return needed(a.res) && !killed.count(obj(ownerOf(a.res), a.family));
    return (a.mode == Mode::kWriteFull || a.mode == Mode::kWritePart) && needed(a.res);
  };
  for (size_t k = entries.size(); k-- > 0;) {
    Entry& e = entries[k];
    e.keep = false;
    if (e.dead) continue;
    if (e.kind == Entry::kDelete || e.kind == Entry::kCtxDestroy) {
      for (const Access& a : e.acc)
        if (a.mode == Mode::kKill) setNeeded(a.res, false);
      // The deletion of a buffer a vertex array still holds: kept now while the buffer
      // lives, and what it reads (the vertex array binding) is needed before it.
      bool held = false;
      for (const Access& a : e.acc)
        if (a.mode == Mode::kWriteFull && needed(a.res)) {
          held = true;
          used[ownerOf(a.res)] = 1;
        }
      if (held) {
        e.keep = true;
        for (const Access& a : e.acc)
          if (a.mode == Mode::kRead && typeOf(a.res) != kObj) setNeeded(a.res, true);
        if (e.ctx) {
          ctx_used.insert(e.ctx);
          setNeeded(ctxRes(e.ctx), true);
        }
      }
      continue;  // decided below, once the uses are known
    }
    // A push/pop pair leaves the state it protects as it was: going backwards, what is needed
    // after the pop is needed before the push; the pair (and what it restores) stays only
    // when something kept inside it depends on that state.
    const Access* scope = nullptr;
    for (const Access& a : e.acc)
      if (a.mode == Mode::kPush || a.mode == Mode::kPop) scope = &a;
    if (scope && scope->mode == Mode::kPop) {
      auto& saved = pops[scope->res.a];
      saved.first = k;
      for (const Access& a : e.acc)
        if (a.mode == Mode::kScopeKey) {
          saved.second.push_back(needed(a.res));
          setNeeded(a.res, false);
        }
      // What the pop reads (the matrix mode: which stack it pops) is needed once the pair is
      // known to be kept, i.e. from the pass after the one that kept it (decide).
      if (e.force)
        for (const Access& a : e.acc)
          if (a.mode == Mode::kRead && typeOf(a.res) != kObj) setNeeded(a.res, true);
      continue;  // kept with its push
    }
    if (e.kind == Entry::kPending) {
      // A push whose pop has not come: that pop will put back what the push protects, so
      // what was there before the push is needed whatever is written after it.
      auto c = ctxs.find(e.ctx);
      if (c != ctxs.end())
        for (const Scope& sc : c->second.scopes) {
          if (sc.seq != e.seq) continue;
          if (!sc.attrib) {
            setNeeded(sc.matrix, true);
          } else {
            for (auto& [r, yes] : state_needed)
              if (!yes && typeOf(r) == kState && ownerOf(r) == e.ctx && restoredByPop(r, sc.mask))
                yes = true;
          }
        }
    }
    bool keep = e.kind == Entry::kUnclassified || e.kind == Entry::kPending || e.force;
    if (scope) {  // a push whose pop came later
      auto it = pops.find(scope->res.a);
      std::vector<bool> after = it != pops.end() ? it->second.second : std::vector<bool>{};
      size_t i = 0;
      std::vector<std::pair<Res, bool>> before;
      for (const Access& a : e.acc)
        if (a.mode == Mode::kScopeKey) {
          bool inside = needed(a.res);
          keep = keep || inside;
          before.push_back({a.res, inside || (i < after.size() && after[i])});
          ++i;
        }
      if (it != pops.end()) {  // a pop that another part of its record keeps keeps the pair
        keep = keep || entries[it->second.first].force;
      }
      for (auto& [r, yes] : before) setNeeded(r, yes);
      if (it != pops.end()) entries[it->second.first].keep = keep;
    }
    std::vector<uint8_t> live;
    for (const Access& a : e.acc) {
      live.push_back(neededWrite(a));
      if (live.back()) keep = true;
    }
    if (!keep) continue;
    e.keep = true;
    for (size_t i = 0; i < e.acc.size(); ++i) {
      const Access& a = e.acc[i];
      if (live[i] && typeOf(a.res) == kObj) used[ownerOf(a.res)] = 1;
      if (a.mode == Mode::kWriteFull) setNeeded(a.res, false);
      if (a.mode == Mode::kWriteRegion && live[i]) {
        killed.insert(a.res);
        region_kills[obj(ownerOf(a.res), a.family)].push_back(a.res);
      }
    }
    for (const Access& a : e.acc) {
      bool reads = a.mode == Mode::kRead || a.mode == Mode::kReadSub;
      if (reads && typeOf(a.res) == kObj && ownerOf(a.res) < used.size()) used[ownerOf(a.res)] = 1;
      if (a.mode == Mode::kRead) {
        if (typeOf(a.res) == kObj)
          obj_needed[ownerOf(a.res)] = 1;
        else
          setNeeded(a.res, true);
      } else if (a.mode == Mode::kReadSub) {
        obj_needed[ownerOf(a.res)] = 1;  // (its other parts stay as they are)
        setNeeded(a.res, true);
      }
    }
    if (e.ctx) {
      ctx_used.insert(e.ctx);
      setNeeded(ctxRes(e.ctx), true);
    }
  }
  // A deletion stays when the object it deletes was kept (a shader deleted while attached
  // to a kept program); a context destruction when the context was.
  for (Entry& e : entries) {
    if (e.kind == Entry::kDelete) {
      for (const Access& a : e.acc)
        if (a.mode == Mode::kDeleted && used[ownerOf(a.res)]) e.keep = true;
    } else if (e.kind == Entry::kCtxDestroy) {
      for (const Access& a : e.acc)
        if (a.mode == Mode::kDeleted && ctx_used.count(ownerOf(a.res))) e.keep = true;
    }
    if (e.keep && e.ctx) ctx_used.insert(e.ctx);
  }
  // ContextCreate records of used contexts are kept by the reads above.
  if (used_out) *used_out = std::move(used);
}

void Journal::Impl::compactNow() {
  std::vector<uint8_t> used;
  decide(&used);
  // In place: kept records only move towards the front, and the arena keeps its capacity, so
  // a journal in its steady state allocates (and page-faults) nothing new.
  size_t w = 0, at = 0;
  st.unclassified = 0;
  // Bulk records stay where they are (their blocks); a dropped one gives its block back.
  std::vector<size_t> moved(entries.size(), SIZE_MAX);
  for (size_t k = 0; k < entries.size(); ++k) {
    Entry& e = entries[k];
    if (!e.keep) {
      releaseBlock(e);
      continue;
    }
    moved[k] = w;
    if (!e.block) {
      if (e.off != at) std::memmove(arena.data() + at, arena.data() + e.off, e.len);
      e.off = at;
      at += e.len;
    }
    if (e.kind == Entry::kUnclassified) ++st.unclassified;
    if (w != k) entries[w] = std::move(e);
    ++w;
  }
  entries.resize(w);
  arena.resize(at);
  coupled_entries = 0;
  for (const Entry& e : entries) coupled_entries += e.couple != 0;
  compacted_bytes = held();
  compacted_entries = entries.size();
  dead_entries = 0;
  tail.valid = false;
  // The candidates that stay follow their records (a candidate's record may only go dead by
  // its successor: were candidacies dropped here, an older write of a dead object could
  // outlive its successors, which the backward pass drops first).
  supersede.filter([&](const Res&, Candidate& c) {
    if (moved[c.index] == SIZE_MAX) return false;
    c.index = moved[c.index];
    return true;
  });
  ++st.compactions;
  // Deleted objects that no kept record refers to: their identities are reused, so a program
  // that keeps creating and deleting objects does not grow the tables.
  free_ids.clear();
  std::vector<uint8_t> referenced(ids.size(), 0);
  for (const Entry& e : entries)
    for (const Access& a : e.acc)
      if (typeOf(a.res) == kObj && ownerOf(a.res) < ids.size()) referenced[ownerOf(a.res)] = 1;
  for (const auto& [slot, v] : slots)
    if (v < ids.size()) referenced[v] = 1;
  for (const auto& [c, x] : ctxs)
    for (const auto& [k, v] : x.defaults) referenced[v] = 1;
  for (uint32_t i = 1; i < ids.size(); ++i)
    if (!ids[i].alive && !referenced[i]) free_ids.push_back(i);
}

Journal::Journal() : impl_(std::make_unique<Impl>()) {
  (void)rules();
}
Journal::~Journal() = default;

bool Journal::add(std::span<const uint8_t> records, std::string* error) {
  return impl_->add(records, nullptr, error);
}

bool Journal::addBatch(std::vector<uint8_t>& batch, std::string* error) {
  const std::span<const uint8_t> records(batch);
  return impl_->add(records, &batch, error);
}

void Journal::takeRecycled(std::vector<std::vector<uint8_t>>& out) {
  for (auto& v : impl_->recycled) out.push_back(std::move(v));
  impl_->recycled.clear();
}

bool Journal::Impl::add(std::span<const uint8_t> records, std::vector<uint8_t>* batch,
                        std::string* error) {
  size_t pos = 0;
  uint32_t batch_block = 0;
  bool ok = true;
  // Bulk records by reference only when they make up at least half the batch: a small upload
  // must not keep a big batch alive (the records' headers, walked once).
  if (batch) {
    size_t bulk = 0;
    for (size_t p = 0; records.size() - p >= nd::kRecordHeaderSize;) {
      const uint8_t* h = records.data() + p;
      const size_t n = nd::kRecordHeaderSize +
                       (static_cast<uint32_t>(h[4]) | static_cast<uint32_t>(h[5]) << 8 |
                        static_cast<uint32_t>(h[6]) << 16 | static_cast<uint32_t>(h[7]) << 24);
      if (n > records.size() - p) break;
      if (n >= kBulkBytes) bulk += n;
      p += n;
    }
    if (bulk * 2 < records.size()) batch = nullptr;
  }
  while (pos < records.size()) {
    if (records.size() - pos < nd::kRecordHeaderSize) {
      if (error) *error = "journal: record header cut short at byte " + std::to_string(pos);
      ok = false;
      break;
    }
    const uint8_t* h = records.data() + pos;
    const uint16_t id = static_cast<uint16_t>(h[0] | h[1] << 8);
    const uint32_t len = static_cast<uint32_t>(h[4]) | static_cast<uint32_t>(h[5]) << 8 |
                         static_cast<uint32_t>(h[6]) << 16 | static_cast<uint32_t>(h[7]) << 24;
    if (len > records.size() - pos - nd::kRecordHeaderSize) {
      if (error) *error = "journal: record body past the end at byte " + std::to_string(pos);
      ok = false;
      break;
    }
    auto body = records.subspan(pos + nd::kRecordHeaderSize, len);
    const size_t whole = nd::kRecordHeaderSize + len;
    if (tail.valid && id == tail.id && len == tail.len && cur == tail.ctx && repeatsTail(body)) {
      // The same state as the last record held, again: overwritten in place, no analysis.
      Entry& last = entries.back();
      std::memcpy(arena.data() + last.off, records.data() + pos, whole);
      last.seq = next_seq++;
      ++st.records_added;
      st.bytes_added += whole;
      pos += whole;
      continue;
    }
    Entry& e = incoming;
    e.acc.clear();
    e.kind = Entry::kNormal;
    e.seq = next_seq++;
    std::string err;
    const bool quick_one = use_fast && quick(id, body, e);
    if (!quick_one && !analyse(id, body, e, &err)) {
      if (error) *error = "journal: " + err + " (byte " + std::to_string(pos) + ")";
      ok = false;
      break;
    }
    tail.valid = false;
    if (call_cuts.empty())
      store(e, records.subspan(pos, whole), batch, &batch_block);
    else
      storeSplit(e, records.subspan(pos, whole), batch, &batch_block);
    // A quick record now the last one held, written in place or appended: the next record of
    // the same command (and key) may overwrite it directly.
    if (quick_one && !entries.empty() && !entries.back().block && !entries.back().dead &&
        entries.back().seq == e.seq && soleWrite(e) >= 0) {
      tail = {true, id, len, cur, len >= 4 ? u32At(body, 0) : 0};
    }
    pos += whole;
  }
  if (batch_block && blocks[batch_block].refs == 0)  // every bulk record of it superseded
    dropRef(batch_block);
  // A program that never ends a frame is compacted here, once the journal has doubled.
  if (held() > 2 * compacted_bytes + (size_t{64} << 20) ||
      entries.size() > 2 * compacted_entries + (size_t{1} << 20))
    compactNow();
  return ok;
}

void Journal::endFrame(uint64_t frame) {
  impl_->st.frame = frame;
  Impl& m = *impl_;
  if (m.held() > 2 * m.compacted_bytes + 65536 || m.entries.size() > 2 * m.compacted_entries + 4096)
    m.compactNow();
}

void Journal::setFastPaths(bool on) {
  impl_->use_fast = on;
}

void Journal::compact() {
  impl_->compactNow();
}

std::vector<uint8_t> Journal::snapshot() {
  Impl& m = *impl_;
  m.compactNow();
  std::vector<uint8_t> out;
  out.reserve(m.held() + 64);
  uint32_t current = 0;
  auto makeCurrent = [&](uint32_t ctx) {
    ByteWriter w(out);
    w.u16(nd::kRecMakeCurrent);
    w.u16(0);
    w.u32(4);
    w.u32(ctx);
    current = ctx;
  };
  // The drawable size first: a slave sizes its display before it makes any state.
  auto isSize = [&](const Impl::Entry& e) {
    auto b = m.bytesOf(e);
    return b.size() >= 2 && (b[0] | b[1] << 8) == nd::kRecDrawableSize;
  };
  for (const Impl::Entry& e : m.entries)
    if (isSize(e)) {
      auto b = m.bytesOf(e);
      out.insert(out.end(), b.begin(), b.end());
    }
  // A display list stores the query names its compiled brackets give (GL resolves them when
  // the list runs), but a slave maps a name when it compiles the list: a query deleted and
  // generated again under the same name after the list was compiled must be generated before
  // the list in the snapshot, or the joiner's list names no query of the program's
  // (queryGensBeforeLists).
  const std::vector<size_t> before = m.queryGensBeforeLists();
  std::vector<std::vector<size_t>> moved_to(m.entries.size());
  std::vector<bool> moved(m.entries.size(), false);
  for (size_t i = 0; i < before.size(); ++i)
    if (before[i] != SIZE_MAX) {
      moved_to[before[i]].push_back(i);
      moved[i] = true;
    }
  auto emit = [&](const Impl::Entry& e) {
    if (e.ctx && e.ctx != current) makeCurrent(e.ctx);
    auto b = m.bytesOf(e);
    out.insert(out.end(), b.begin(), b.end());
  };
  for (size_t i = 0; i < m.entries.size(); ++i) {
    const Impl::Entry& e = m.entries[i];
    for (size_t g : moved_to[i]) emit(m.entries[g]);
    if (isSize(e) || moved[i]) continue;
    emit(e);
  }
  if (m.cur != current) makeCurrent(m.cur);
  return out;
}

std::vector<size_t> Journal::Impl::queryGensBeforeLists() const {
  std::vector<size_t> to(entries.size(), SIZE_MAX);
  auto idOf = [&](std::span<const uint8_t> b) -> uint16_t {
    return b.size() >= nd::kRecordHeaderSize ? static_cast<uint16_t>(b[0] | b[1] << 8) : 0;
  };
  auto u32At = [](std::span<const uint8_t> b, size_t at) -> uint32_t {
    uint32_t v = 0;
    if (b.size() >= nd::kRecordHeaderSize + at + 4)
      std::memcpy(&v, b.data() + nd::kRecordHeaderSize + at, 4);
    return v;
  };
  // The names of a glGen/Create/DeleteQueries record (fields: i n, then the names as p).
  auto namesOf = [&](std::span<const uint8_t> b, std::vector<uint32_t>& out) {
    out.clear();
    const uint32_t n = u32At(b, 0), bytes = u32At(b, 4);
    if (gl::kWire[idOf(b)].params != std::string_view("ip") &&
        gl::kWire[idOf(b)].params != std::string_view("iip"))
      return;
    const size_t at = idOf(b) == gl::k_glCreateQueries ? 4 : 0;  // glCreateQueries(target, n, ids)
    const uint32_t n2 = at ? u32At(b, 4) : n, bytes2 = at ? u32At(b, 8) : bytes;
    if (bytes2 != 4ull * n2 || b.size() < nd::kRecordHeaderSize + at + 8 + bytes2) return;
    for (uint32_t k = 0; k < n2; ++k) out.push_back(u32At(b, at + 8 + 4 * k));
  };
  // (context, name) of the query names compiled into lists, with the first glNewList
  // position naming each; then a later generation of that name moves before it, unless the
  // name is deleted in between (that generation is another object's, and moving it would
  // give the deletion the new object).
  std::unordered_map<uint64_t, size_t> first_list;  // ctx << 32 | name -> glNewList entry
  std::unordered_map<uint32_t, size_t> open;        // ctx -> its glNewList entry
  std::vector<uint32_t> ns;
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    auto b = bytesOf(e);
    const uint16_t id = idOf(b);
    if (id == 0 || id > gl::kCommandCount) continue;
    const uint64_t ctx = uint64_t{e.ctx} << 32;
    if (id == gl::k_glNewList) {
      open[e.ctx] = i;
      continue;
    }
    if (id == gl::k_glEndList) {
      open.erase(e.ctx);
      continue;
    }
    auto o = open.find(e.ctx);
    if (o != open.end()) {
      uint32_t name = 0;
      if (id == gl::k_glBeginQuery)
        name = u32At(b, 4);
      else if (id == gl::k_glBeginQueryIndexed)
        name = u32At(b, 8);
      else if (id == gl::k_glQueryCounter || id == gl::k_glBeginConditionalRender)
        name = u32At(b, 0);
      if (name) first_list.emplace(ctx | name, o->second);
      continue;
    }
    if (id == gl::k_glDeleteQueries) {
      namesOf(b, ns);
      for (uint32_t n : ns) first_list.erase(ctx | n);
    } else if (id == gl::k_glGenQueries || id == gl::k_glCreateQueries) {
      namesOf(b, ns);
      size_t at = SIZE_MAX;
      for (uint32_t n : ns)
        if (auto l = first_list.find(ctx | n); l != first_list.end()) at = std::min(at, l->second);
      if (at != SIZE_MAX) to[i] = at;
    }
  }
  return to;
}

std::string summarize(std::span<const uint8_t> records) {
  std::unordered_map<uint16_t, size_t> n;
  size_t pos = 0;
  while (pos + nd::kRecordHeaderSize <= records.size()) {
    ByteReader h(records.subspan(pos, nd::kRecordHeaderSize));
    uint16_t id = h.u16();
    h.u16();
    uint32_t len = h.u32();
    ++n[id];
    pos += nd::kRecordHeaderSize + len;
  }
  std::vector<std::pair<uint16_t, size_t>> v(n.begin(), n.end());
  std::sort(v.begin(), v.end(), [](auto& a, auto& b) {
    return a.second > b.second || (a.second == b.second && a.first < b.first);
  });
  std::string out;
  for (auto& [id, c] : v) {
    if (!out.empty()) out += ", ";
    out += id >= 1 && id <= gl::kCommandCount ? gl::kCommands[id].name
           : id == nd::kRecMakeCurrent        ? "<MakeCurrent>"
           : id == nd::kRecContextCreate      ? "<ContextCreate>"
           : id == nd::kRecDrawableSize       ? "<DrawableSize>"
                                              : "<special " + std::to_string(id) + ">";
    out += " x" + std::to_string(c);
  }
  return out;
}

std::vector<uint32_t> Journal::feedbackStrides(uint32_t buffer_mode,
                                               std::span<const FeedbackVarying> varyings) {
  auto bytes = [](uint32_t type) -> uint32_t {
    switch (type) {
      case 0x1406:
      case 0x1404:
      case 0x1405:
        return 4;  // FLOAT, INT, UNSIGNED_INT
      case 0x8B50:
      case 0x8B53:
      case 0x8DC6:
        return 8;  // VEC2, IVEC2, UVEC2
      case 0x8B51:
      case 0x8B54:
      case 0x8DC7:
        return 12;  // VEC3
      case 0x8B52:
      case 0x8B55:
      case 0x8DC8:
        return 16;  // VEC4
      case 0x8B5A:
        return 16;  // MAT2
      case 0x8B65:
      case 0x8B67:
        return 24;  // MAT2x3, MAT3x2
      case 0x8B66:
      case 0x8B69:
        return 32;  // MAT2x4, MAT4x2
      case 0x8B5B:
        return 36;  // MAT3
      case 0x8B68:
      case 0x8B6A:
        return 48;  // MAT3x4, MAT4x3
      case 0x8B5C:
        return 64;  // MAT4
      case 0x140A:
        return 8;  // DOUBLE
      case 0x8FFC:
        return 16;  // DVEC2
      case 0x8FFD:
        return 24;  // DVEC3
      case 0x8FFE:
      case 0x8F46:
        return 32;  // DVEC4, DMAT2
      case 0x8F49:
      case 0x8F4B:
        return 48;  // DMAT2x3, DMAT3x2
      case 0x8F4A:
      case 0x8F4D:
        return 64;  // DMAT2x4, DMAT4x2
      case 0x8F47:
        return 72;  // DMAT3
      case 0x8F4C:
      case 0x8F4E:
        return 96;  // DMAT3x4, DMAT4x3
      case 0x8F48:
        return 128;  // DMAT4
      default:
        return 0;
    }
  };
  constexpr uint32_t kInterleaved = 0x8C8C, kSeparate = 0x8C8D;
  std::vector<uint32_t> out;
  if (buffer_mode != kInterleaved && buffer_mode != kSeparate) return out;
  size_t buffer = 0;
  for (const FeedbackVarying& v : varyings) {
    const std::string_view name = v.name;
    uint32_t b = 0;
    if (buffer_mode == kInterleaved && name == "gl_NextBuffer") {
      ++buffer;
      continue;
    }
    if (buffer_mode == kInterleaved && name.size() == 18 && name.starts_with("gl_SkipComponents") &&
        name[17] >= '1' && name[17] <= '4') {
      b = 4u * static_cast<uint32_t>(name[17] - '0');
    } else {
      const uint32_t each = bytes(v.type);
      if (each == 0 || v.size <= 0 || v.size > 1024) return {};
      b = each * static_cast<uint32_t>(v.size);
    }
    if (out.size() <= buffer) out.resize(buffer + 1, 0);
    out[buffer] += b;
    if (buffer_mode == kSeparate) ++buffer;
  }
  return out;
}

std::vector<Journal::TransformFeedback> Journal::transformFeedbacks() const {
  const Impl& m = *impl_;
  std::vector<TransformFeedback> out;
  auto fill = [&](const Impl::TfCapture& c, TransformFeedback& t) {
    t.program = c.program;
    t.captured = c.captured;
    t.active = c.active;
    t.paused = c.paused;
    t.primitive_mode = c.mode;
    t.active_program = c.active_prog;
    t.drawn = c.drawn;
  };
  auto setBuffer = [&](TransformFeedback& t, uint32_t index, uint32_t b) {
    if (index >= 64) return;
    if (t.buffers.size() <= index) t.buffers.resize(index + 1, 0);
    t.buffers[index] = b && b < m.ids.size() && m.ids[b].alive ? m.ids[b].name : 0;
  };
  // The default object (name 0): its bindings are the context's indexed ones.
  if (auto c = m.ctxs.find(m.cur);
      c != m.ctxs.end() && (c->second.tf0.captured || c->second.tf0.active)) {
    TransformFeedback t;
    fill(c->second.tf0, t);
    const Res base = state(m.cur, gBufBase, 0);
    for (const auto& [slot, b] : m.slots) {
      if (slot.a != base.a || (slot.b >> 48) != gBufBase ||
          ((slot.b >> 16) & 0xFFFFFFFFull) != kTransformFeedbackBuffer)
        continue;
      setBuffer(t, static_cast<uint32_t>(slot.b & 0xFFFF), b);
    }
    out.push_back(std::move(t));
  }
  const uint8_t kind = Impl::kindIndex("transformfeedback");
  for (size_t i = 1; i < m.ids.size(); ++i) {
    const Impl::Identity& d = m.ids[i];
    if (!d.alive || d.kind != kind || !(d.tf.captured || d.tf.active) || d.is_default || !d.name ||
        d.space != m.cur)
      continue;
    TransformFeedback t;
    t.name = d.name;
    fill(d.tf, t);
    for (const auto& [slot, b] : m.slots) {
      if (typeOf(slot) != kObj || ownerOf(slot) != i || (slot.b >> 48) != kSubTfBuffer) continue;
      setBuffer(t, static_cast<uint32_t>(slot.b & 0xFFFF), b);
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<Journal::RenderTarget> Journal::renderTargets() const {
  const Impl& m = *impl_;
  std::vector<RenderTarget> out;
  auto c = m.ctxs.find(m.cur);
  uint32_t space = c == m.ctxs.end() ? m.cur : c->second.share;
  for (size_t i = 1; i < m.ids.size(); ++i) {
    const Impl::Identity& d = m.ids[i];
    // (A default texture, name 0, only for its own context: glCopyTexImage2D with no texture
    // bound.)
    if (!d.alive || (d.kind != m.kTex && d.kind != m.kRb) || !d.render_target || !d.def_target ||
        (d.is_default ? d.space != m.cur : !d.name || d.space != space) || !d.w || !d.h || !d.depth)
      continue;
    if (d.def_target == kCubeMap && d.cube_faces != 0x3F) continue;  // not every face defined
    out.push_back(
        {d.name, d.def_target, d.w, d.h, d.ifmt, d.fmt, d.type, d.depth, d.levels, d.samples});
  }
  return out;
}

bool Journal::transferFormat(uint32_t ifmt, uint32_t* format, uint32_t* type) {
  return transferFormatOf(ifmt, format, type);
}

namespace {
// Channels of a pixel transfer format (colour ones that a GLES framebuffer can hold); 0 for
// others.
int readChannels(uint32_t format) {
  switch (format) {
    case 0x1903:  // RED
    case 0x8D94:  // RED_INTEGER
      return 1;
    case 0x8227:  // RG
    case 0x8228:  // RG_INTEGER
      return 2;
    case 0x1907:  // RGB
    case 0x8D98:  // RGB_INTEGER
      return 3;
    case 0x1908:  // RGBA
    case 0x8D99:  // RGBA_INTEGER
      return 4;
    default:
      return 0;
  }
}
bool integerFormat(uint32_t format) {
  return format == 0x8D94 || format == 0x8228 || format == 0x8D98 || format == 0x8D99;
}
// Bytes of one channel of a non-packed type; 0 for packed ones.
int channelBytes(uint32_t type) {
  switch (type) {
    case 0x1400:  // BYTE
    case 0x1401:  // UNSIGNED_BYTE
      return 1;
    case 0x1402:  // SHORT
    case 0x1403:  // UNSIGNED_SHORT
    case 0x140B:  // HALF_FLOAT
      return 2;
    case 0x1404:  // INT
    case 0x1405:  // UNSIGNED_INT
    case 0x1406:  // FLOAT
      return 4;
    default:
      return 0;
  }
}
bool signedType(uint32_t type) {
  return type == 0x1400 || type == 0x1402 || type == 0x1404;
}
// Whether pixels read in (rformat, rtype) become (format, type) by dropping channels (and
// narrowing integers).
bool convertible(uint32_t rformat, uint32_t rtype, uint32_t format, uint32_t type) {
  const int rc = readChannels(rformat), c = readChannels(format);
  const int rb = channelBytes(rtype), b = channelBytes(type);
  if (rc == 0 || c == 0 || rb == 0 || b == 0 || rc < c) return false;
  if (integerFormat(rformat) != integerFormat(format)) return false;
  if (!integerFormat(format)) return rtype == type;  // normalized or float: the same type
  return rb >= b && signedType(rtype) == signedType(type);
}
}  // namespace

bool Journal::glesReadFormat(uint32_t format, uint32_t type, uint32_t read_format,
                             uint32_t read_type, uint32_t* rformat, uint32_t* rtype) {
  constexpr uint32_t kRgba = 0x1908, kRgbaInt = 0x8D99, kUByte = 0x1401, kFloat = 0x1406,
                     kInt = 0x1404, kUInt = 0x1405;
  // Always read: RGBA/UNSIGNED_BYTE (normalized), RGBA/FLOAT (float), RGBA_INTEGER/INT and
  // UNSIGNED_INT (integer); and the implementation's read format and type.
  const auto readable = [&](uint32_t f, uint32_t t) {
    return (f == read_format && t == read_type) || (f == kRgba && (t == kUByte || t == kFloat)) ||
           (f == kRgbaInt && (t == kInt || t == kUInt));
  };
  if (readChannels(format) == 0 && !(format == read_format && type == read_type)) return false;
  if (readable(format, type)) return *rformat = format, *rtype = type, true;
  if (convertible(read_format, read_type, format, type))
    return *rformat = read_format, *rtype = read_type, true;
  const bool integer = integerFormat(format);
  const uint32_t f = integer ? kRgbaInt : kRgba;
  const uint32_t t = integer ? (signedType(type) ? kInt : kUInt) : type;
  if (readable(f, t) && convertible(f, t, format, type)) return *rformat = f, *rtype = t, true;
  return false;
}

bool Journal::convertRead(uint32_t rformat, uint32_t rtype, uint32_t format, uint32_t type,
                          size_t pixels, std::span<const uint8_t> in, std::span<uint8_t> out) {
  if (!convertible(rformat, rtype, format, type)) return false;
  const auto rc = static_cast<size_t>(readChannels(rformat)),
             c = static_cast<size_t>(readChannels(format));
  const auto rb = static_cast<size_t>(channelBytes(rtype)),
             b = static_cast<size_t>(channelBytes(type));
  if (in.size() < pixels * rc * rb || out.size() < pixels * c * b) return false;
  const bool sign = signedType(rtype);
  for (size_t p = 0; p < pixels; ++p) {
    for (size_t k = 0; k < c; ++k) {
      const uint8_t* from = in.data() + (p * rc + k) * rb;
      uint8_t* to = out.data() + (p * c + k) * b;
      if (rb == b) {
        std::memcpy(to, from, b);
        continue;
      }
      // A narrower integer: the value, which fits.
      int64_t v = 0;
      if (rb == 4) {
        uint32_t u = 0;
        std::memcpy(&u, from, 4);
        v = sign ? static_cast<int64_t>(static_cast<int32_t>(u)) : static_cast<int64_t>(u);
      } else {
        uint16_t u = 0;
        std::memcpy(&u, from, 2);
        v = sign ? static_cast<int64_t>(static_cast<int16_t>(u)) : static_cast<int64_t>(u);
      }
      if (b == 1) {
        const auto n = static_cast<uint8_t>(static_cast<uint64_t>(v) & 0xFF);
        std::memcpy(to, &n, 1);
      } else {
        const auto n = static_cast<uint16_t>(static_cast<uint64_t>(v) & 0xFFFF);
        std::memcpy(to, &n, 2);
      }
    }
  }
  return true;
}

Stats Journal::stats() const {
  Stats s = impl_->st;
  s.records = 0;
  s.bytes = 0;
  for (const auto& e : impl_->entries)  // (a record held in parts counts once)
    if (!e.dead && (!e.couple || e.len)) ++s.records, s.bytes += e.len;
  size_t live = 0;
  for (size_t i = 1; i < impl_->ids.size(); ++i) live += impl_->ids[i].alive;
  s.live_objects = live;
  s.contexts = impl_->ctxs.size();
  size_t unc = 0;
  for (const auto& e : impl_->entries) unc += !e.dead && e.kind == Impl::Entry::kUnclassified;
  s.unclassified = unc;
  return s;
}

}  // namespace glcave::journal
