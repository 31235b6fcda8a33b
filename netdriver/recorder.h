// The shim's recorder: the runtime that the generated GL wrappers (shim_wrappers.cpp) call.
// It resolves the real GL functions, keeps the thread-local recursion guard, encodes each
// streamed call into the current frame (record format: docs/gl-stream.md), and cuts frames
// at SwapBuffers into NOGLP messages for a .glcs file or the FDP sender. Nothing here throws
// into the application.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "netdriver/recorder_format.h"

namespace glcave::nd {

// The real function of GL command `id` (libGL.so.1, then its glXGetProcAddressARB), cached.
void* realProc(uint16_t id);
// A real function that does not exist: logged once; the wrapper returns without calling.
void missingProc(uint16_t id);
// A call the shim cannot stream: logged once by name, counted for the summary.
void unsupportedCall(uint16_t id);
// The real function of extension command `index` (gl::kExtCommands), cached.
void* realExtProc(uint16_t index);
void missingExtProc(uint16_t index);
// The real dlsym (never the shim's own).
void* realDlsym(void* handle, const char* name);
// The shim's wrapper of GL/GLX command `name`, or nullptr.
void* wrapperFor(const char* name);
// glcaveCameraMatrices (camera.cpp): records the program's view and projection (column-major).
void cameraMatrices(const float* view, const float* projection);
// The hand-written GLX wrapper of `name` (glx_shim.cpp), or nullptr.
void* glxWrapperFor(const char* name);
// A real GLX/GL function by name from the real libraries (not the shim), or nullptr.
void* realGlxProc(const char* name);
// The hand-written EGL wrapper of `name` (egl_shim.cpp), or nullptr.
void* eglWrapperFor(const char* name);

// Thread-local recursion guard: only the outermost GL call of a thread is recorded, so GL
// calls made inside the real library or by the shim itself are not.
class Guard {
 public:
  Guard();
  ~Guard();
  Guard(const Guard&) = delete;
  Guard& operator=(const Guard&) = delete;
  bool outer() const { return outer_; }

 private:
  bool outer_;
};

struct ThreadRec;

// Encodes one command record. Obtained from beginCommand and finished with end(). The record
// goes into the calling thread's own buffer (no lock: recorder.cpp, "The small-call path"); a
// pointer field of kBulkRecordBytes or more moves the record into the shared frame buffer
// first (taking the recorder's lock until end()), so bulk bytes are copied once.
class Encoder {
 public:
  void u8(uint8_t v);
  void u16(uint16_t v);
  void u32(uint32_t v);
  void u64(uint64_t v);
  void f32(float v);
  void f64(double v);
  // n bytes at p (null p: the null tag).
  void data(const void* p, size_t n);
  // n bytes at p, or p as an offset when a pixel-unpack buffer is bound.
  void unpack(const void* p, size_t n);
  // A pixel rectangle under the current unpack state (queried from the real GL), or an
  // offset when a pixel-unpack buffer is bound.
  void pixels(const void* p, uint32_t format, uint32_t type, int64_t w, int64_t h, int64_t d,
              bool three_d);
  void string(const char* s);
  void strings(int count, const char* const* s, const int* lengths);
  // A vertex attribute pointer: an offset when a buffer is bound at `binding`; false (the
  // call is not streamed) for client memory, which the draws capture (prepareDraw).
  bool attrib(const void* p, uint32_t binding);
  // Element indices: an offset into the bound element buffer, else count * type bytes.
  void indices(const void* p, int count, uint32_t type);
  // glMultiDrawElements' drawcount index pointers: their offsets into the bound element
  // buffer, else the counts[i] indices each points to (docs/gl-stream.md); false (the call
  // is not streamed) when GL would read through a null pointer.
  bool multiIndices(const void* const* p, const int* counts, uint32_t type, int drawcount);
  // An indirect draw's commands (client_arrays.cpp): an offset into the bound
  // GL_DRAW_INDIRECT_BUFFER, else (compatibility profile, commands in client memory) the
  // bytes of `drawcount` commands of `cmd_bytes` each, `stride` apart (0: packed); false (the
  // call is not streamed) where GL reads nothing or reads through a null pointer.
  bool indirectCommands(const void* p, uint32_t cmd_bytes, int64_t drawcount, int64_t stride);
  // glGetQueryObject*'s params (semantics.txt rule querybuffer): an offset when a
  // GL_QUERY_BUFFER is bound; false (the call stays master-only) for the program's memory.
  bool queryBuffer(const void* p);
  // Finishes the record; ok == false drops it.
  void end(bool ok);

  // A pointer field this large goes straight into the shared frame buffer (one copy).
  static constexpr size_t kBulkRecordBytes = 4096;

 private:
  friend class Recorder;
  friend struct ThreadRec;
  explicit Encoder(std::vector<uint8_t>& buf) : buf_(&buf) {}
  std::vector<uint8_t>* buf_;  // the thread's buffer, or the frame's once promoted
  size_t start_ = 0;
  uint16_t id_ = 0;
  bool failed_ = false;
  bool locked_ = false;  // promoted: holds the recorder's lock until end()
};

// The encoder for GL command `id`, or nullptr when nothing is recorded.
Encoder* beginCommand(uint16_t id);
// One record of a command whose parameters are all scalars: `record` is 8 bytes for the
// record header (filled in here) followed by the n-byte body, laid out by the generated
// wrapper with putLe (what the Encoder's field calls would write), appended in one copy.
// Nothing happens when nothing is recorded.
void recordScalars(uint16_t id, uint8_t* record, uint32_t n) noexcept;
// The calling thread's buffered records go into the frame now (the wrappers of glFinish and
// the sync-object calls, which are not streamed: recorder.cpp, "The small-call path").
void publishThreadRecords() noexcept;
// Little-endian stores for those bodies (one plain store on a little-endian machine).
template <class T>
inline void putLe(uint8_t* p, T v) {
  static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &v, sizeof(T));
  } else {
    using U = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<sizeof(T) == 2, uint16_t,
                           std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U u;
    std::memcpy(&u, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<uint8_t>(u >> (8 * i));
  }
}

// True when calls are being recorded (GLCAVE_RECORD or GLCAVE_STREAM).
bool recordingActive();
// GLCAVE_CHEAP=1 while recording: the wrappers of `raster` commands skip the real call
// (cheap_master.cpp).
bool cheapMaster();
// A cheap master's query results (cheap_master.cpp, docs/gl-stream.md "Cheap master"): the
// generated wrappers note each query's target and, after the real glGetQueryObject* into
// the program's memory, let the result be replaced (occlusion queries: "visible"; the first
// read of any result warns once). A read into a bound GL_QUERY_BUFFER is left alone.
void cheapQueryTarget(uint32_t target, uint32_t id);
void cheapQueryResult(uint32_t id, uint32_t pname, int32_t* params);
void cheapQueryResult(uint32_t id, uint32_t pname, uint32_t* params);
void cheapQueryResult(uint32_t id, uint32_t pname, int64_t* params);
void cheapQueryResult(uint32_t id, uint32_t pname, uint64_t* params);
// The stream id of the context current on this thread (0: none known).
uint32_t currentStreamContext();
// Whether a GL_QUERY_BUFFER is bound in the current context (which then has query buffers).
bool queryBufferBound();

// A draw call's parameters, for what the draw reads outside GL's own objects
// (client_arrays.cpp). `indexed`: a glDrawElements* (indices, type, count), else arrays
// (first, count). end < start: no range was given.
struct DrawCall {
  int64_t mode = 0, first = 0, count = 0, type = 0, instances = 1, basevertex = 0, start = 0,
          end = -1;
  const void* indices = nullptr;
  bool indexed = false;
  // glMultiDrawArrays: drawcount (first, count) pairs from client memory.
  // glMultiDrawElements(BaseVertex): drawcount (counts[i], multi_indices[i], basevertices[i]).
  const int32_t* firsts = nullptr;
  const int32_t* counts = nullptr;
  int64_t drawcount = 0;
  const void* const* multi_indices = nullptr;
  const int32_t* basevertices = nullptr;
  // Indirect draws: the vertex range is in the commands, read back from the indirect buffer
  // (or from client memory when none is bound) only when a vertex array is in client memory.
  // indirect_ptr: the `indirect` argument (an offset, or the commands' address).
  bool indirect = false;
  const void* indirect_ptr = nullptr;
  // Multi indirect draws: drawcount commands `stride` bytes apart (0: packed); *IndirectCount:
  // the count is a u32 at count_offset in the GL_PARAMETER_BUFFER, at most maxdrawcount.
  bool multi = false;
  int64_t stride = 0, count_offset = -1, maxdrawcount = 0;
};
// Called by every generated draw wrapper before the draw is recorded: syncs persistent buffer
// mappings and records the client-memory vertex arrays the draw reads (ClientArray records).
// False when GL refuses the draw for what it found (a GLES indirect draw over a client-memory
// array, an *IndirectCount draw with client-memory commands): the draw is not recorded.
bool prepareDraw(const DrawCall& d);
// A vertex array pointer into client memory was set: draws from now on look for client arrays.
void noteClientArrays();
// buffer_maps.cpp: records what changed in persistent write mappings since the last look.
void syncPersistentMaps();

// GLX/EGL side (glx_shim.cpp, egl_shim.cpp): context lifecycle and frame ends. `flags` go
// into the ContextCreate record's header (kCtxFlag*: desktop GL or GLES and its version).
uint32_t recordContextCreate(const void* context, const void* share, uint16_t flags = 0);
void recordMakeCurrent(const void* context);
void recordContextDestroy(const void* context);
// After the real glXDestroyContext / eglDestroyContext returned: while recording, hands the
// heap's free pages back to the system (malloc_trim; GLCAVE_MALLOC_TRIM=0: not), so that the
// master's RSS does not creep up with every context a program makes and destroys (see
// docs/reliability.md, "A context made and destroyed").
void contextDestroyed();
void noteDrawableSize(uint32_t width, uint32_t height);
// Closes the current frame (before the real swap). Returns true when GLCAVE_MAX_FRAMES is
// reached and the program should end.
bool endFrame();
// After the real swap returned: writes the frame's GLCAVE_SWAP_LOG line.
void swapReturned();
// Where master frames go (GLCAVE_DUMP_MASTER), empty when not dumping.
const std::string& dumpMasterDir();
// Whether frame `frame` is dumped: a dump directory is set and frame is a multiple of
// GLCAVE_DUMP_EVERY (default 1: every frame; long runs dump every Nth).
bool dumpMasterFrame(uint64_t frame);
// Writes the master's frame (GL's bottom-up RGBA rows, w x h) as dumpMasterDir()/frame_N.png;
// a failure is reported once.
void writeMasterFrame(uint64_t frame, unsigned w, unsigned h, const std::vector<uint8_t>& px);
uint64_t framesDone();
// Flushes and closes the output, prints the summary (idempotent; also run at exit).
void shutdown();

}  // namespace glcave::nd
