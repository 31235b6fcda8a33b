// The state journal: the GL commands a slave needs to rebuild the master's state at a frame
// boundary, without replaying the whole run (late join, restarted slaves; docs/gl-stream.md
// "State journal").
//
// It takes the same command records the stream carries (docs/gl-stream.md), keeps those that
// change state (everything but draws, clears and other raster work), and works out for each
// which piece of state it writes and reads: an object's content (a texture level, a buffer's
// data, a program's uniform, a VAO's attribute), a binding slot, or a piece of context state
// (an enable, the blend function, a matrix). Compaction is a backward liveness pass over the
// kept records: a record survives when something it writes is still live at the end or is
// read by a later surviving record. So deleted objects, superseded uploads and overwritten
// state leave the journal, and its size is bounded by the live state, not the run's length.
// A snapshot is the surviving records in their original order (with the MakeCurrent records
// their contexts need): replayed into a fresh context they rebuild the state.
//
// So that the journal keeps up with a program setting state millions of times a second, the
// common records take shortcuts with the same outcome (docs/gl-stream.md "Fast paths"): fixed
// state is analysed by a table instead of the general rules, a record that overwrites what
// the previous one of its kind wrote makes that one dead on arrival (in place when it is the
// last record held), and bulk records live outside the small records' arena, by reference to
// the caller's batch with addBatch, so compaction never moves them.
//
// Pixels that draws rendered into textures and renderbuffers are not in the records: the
// journal lists those render targets (renderTargets) for whoever has the master's GL to read
// back. A call of display lists is analysed as if the records of the bodies it runs had been
// issued at the call (a call that pops a push made before it, or leaves one of its own open,
// is held in parts split at those scope ends). What it cannot rebuild is said in
// docs/gl-stream.md ("Not rebuilt"): some kinds of render targets, and query results.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace glcave::journal {

struct Stats {
  uint64_t frame = 0;          // the last frame ended (the snapshot's frame)
  size_t records = 0;          // records held now
  size_t bytes = 0;            // their bytes
  size_t unclassified = 0;     // records of commands the journal keeps without analysis
  size_t live_objects = 0;     // GL objects alive at the master
  size_t contexts = 0;         // contexts the journal tracks (a destroyed one is forgotten)
  uint64_t records_added = 0;  // state records seen since the start
  uint64_t bytes_added = 0;    //   and their bytes
  uint64_t compactions = 0;
  std::string unclassified_example;  // a command name of the unclassified ones, if any
};

class Journal {
 public:
  Journal();
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Records of the frame in progress, in stream order (a frame may come in several calls).
  // A malformed record (bad header, body shorter than its fields) ends the call: false, and
  // *error says what and where; the journal then keeps what came before it.
  bool add(std::span<const uint8_t> records, std::string* error = nullptr);
  // add, taking the batch's buffer instead of copying its bulk records (16 KiB and more) when
  // they make up at least half of it: `batch` then comes back empty, and the buffer comes back
  // through takeRecycled once no record held refers to it. Other records are copied.
  bool addBatch(std::vector<uint8_t>& batch, std::string* error = nullptr);
  // Buffers of addBatch the journal no longer needs (emptied, with their capacity).
  void takeRecycled(std::vector<std::vector<uint8_t>>& out);
  // Frame `frame` is complete. Compacts when the journal grew past twice its size after the
  // last compaction.
  void endFrame(uint64_t frame);
  // Drops every record that no longer matters.
  void compact();
  // Compacts and returns the records that rebuild the state at the end of the last frame.
  std::vector<uint8_t> snapshot();
  Stats stats() const;
  // Off: every record goes through the general analysis and stays until a compaction drops
  // it (no quick path, no supersede on arrival): the same snapshots, slower (for tests and
  // benchmarks).
  void setFastPaths(bool on);

  // Textures and renderbuffers of the current context's share group that a framebuffer has
  // had attached, or that glCopyTex(Sub)Image or glCopyImageSubData wrote into (so draws may
  // have rendered their pixels; the current context's default texture, name 0, too): their
  // pixels come from draws, which the journal does not keep, so whoever has the master's GL
  // can read them back and append them to a snapshot (the shim does, docs/gl-stream.md
  // "Render targets").
  //  - textures defined by glTexImage1D (1D: height 1), glTexImage2D (2D, rectangle, 1D
  //    array: height = layers, all six faces of a cube map), glTexImage3D (2D array, 3D,
  //    cube-map array: `depth` layers or layer-faces) or glTex(ture)Storage1D/2D/3D (the
  //    same targets; common sized formats, integer and
  //    STENCIL_INDEX8 ones included, read in the matching format and type); glCopyTexImage1D/2D
  //    (the same targets but arrays), and compressed 2D, cube-map and array ones
  //    (glCompressedTexImage2D/3D, glTex(ture)Storage: S3TC, RGTC, BPTC, ETC2/EAC, ASTC;
  //    format and type 0: read with glGetCompressedTexImage); `levels`: the
  //    levels that may hold pixels (the storage's levels, or
  //    one past the highest level glTexImage defined), the reader asks GL which exist;
  //  - renderbuffers (target GL_RENDERBUFFER) with storage from glRenderbufferStorage* or
  //    glNamedRenderbufferStorage*, and 2D multisample (array) textures (glTex(ture)Storage
  //    2D/3DMultisample, glTexImage2D/3DMultisample; an array's layers in `depth`), in a
  //    format transferFormat knows; `samples` as given.
  struct RenderTarget {
    uint32_t name = 0;  // the master's texture or renderbuffer name (0: the default texture)
    uint32_t target = 0, width = 0, height = 0, internal_format = 0, format = 0, type = 0;
    uint32_t depth = 1;
    uint32_t levels = 1;
    uint32_t samples = 0;  // renderbuffers and 2D multisample textures (target 0x9100)
  };
  std::vector<RenderTarget> renderTargets() const;
  // Transform feedback objects of the current context that a capture has ended in
  // (glEndTransformFeedback while bound) or that a capture is active in (glBegin without its
  // glEnd yet, paused or not), the default object (name 0) included: what they captured, and
  // how many vertices glDrawTransformFeedback draws from them, come from draws, so whoever
  // has the master's GL can count the vertices and read the buffers back (the shim does:
  // docs/gl-stream.md "Transform feedback"). `buffers[i]`: the master's buffer bound at index
  // i (0: none); `program`: the master's program current at the last glEndTransformFeedback;
  // an active capture's primitive mode and program (current at its glBegin), and whether a
  // draw (glDraw*, glBegin, a call of lists) ran while it was not paused: else it has
  // written nothing yet.
  struct TransformFeedback {
    uint32_t name = 0, program = 0;
    std::vector<uint32_t> buffers;
    bool captured = false;  // a capture has ended in it
    bool active = false, paused = false;
    uint32_t primitive_mode = 0, active_program = 0;
    bool drawn = false;
  };
  std::vector<TransformFeedback> transformFeedbacks() const;
  // A varying a program captures (glGetTransformFeedbackVarying): its name, type and size.
  struct FeedbackVarying {
    std::string name;
    uint32_t type = 0;
    int size = 0;
  };
  // The bytes per vertex a program writes into each transform feedback buffer index, from
  // its buffer mode (GL_INTERLEAVED_ATTRIBS or GL_SEPARATE_ATTRIBS) and varyings, in order:
  // interleaved ones into buffer 0 until a gl_NextBuffer moves on to the next,
  // gl_SkipComponents1-4 leaving 4-16 bytes, separate ones one buffer each; doubles 8 bytes a
  // component. Empty for a type it does not know or a mode that is neither.
  static std::vector<uint32_t> feedbackStrides(uint32_t buffer_mode,
                                               std::span<const FeedbackVarying> varyings);
  // The format and type pixels of internal format `ifmt` are read back and uploaded in
  // (RGBA8, SRGB8_ALPHA8, RGB8, R8, RG8, RGBA16, RGB10_A2, R11F_G11F_B10F, R16F, RG16F,
  // RGBA16F, R32F, RG32F, RGBA32F, DEPTH_COMPONENT16/24/32F, DEPTH24_STENCIL8,
  // DEPTH32F_STENCIL8, STENCIL_INDEX1/4/8/16 (bytes of STENCIL_INDEX), R/RG/RGBA 8/16/32 I and
  // UI (as RED/RG/RGBA_INTEGER),
  // unsized RGBA and RGB); false for others.
  static bool transferFormat(uint32_t ifmt, uint32_t* format, uint32_t* type);
  // GLES has no glGetTexImage: colour render targets are read with glReadPixels, which takes
  // RGBA/UNSIGNED_BYTE (normalized), RGBA/FLOAT (float), RGBA_INTEGER/INT or UNSIGNED_INT
  // (integer) and the implementation's read format and type (`read_format`, `read_type`:
  // GL_IMPLEMENTATION_COLOR_READ_FORMAT/TYPE of the framebuffer) only. The format and type to
  // read pixels of transfer format (format, type) in: (format, type) itself when GL reads it,
  // else one of those with at least its channels, of the same kind (normalized, float or
  // integer; integer ones as wide or wider), which convertRead turns into (format, type): RGB8's
  // RGB/UNSIGNED_BYTE is read as RGBA/UNSIGNED_BYTE (Mesa's read format for it). False when
  // none (packed types, HALF_FLOAT but in the read format itself).
  static bool glesReadFormat(uint32_t format, uint32_t type, uint32_t read_format,
                             uint32_t read_type, uint32_t* rformat, uint32_t* rtype);
  // Converts `pixels` tightly packed pixels read in (rformat, rtype) into (format, type), as
  // glesReadFormat picks them: each pixel's first channels kept, the others dropped, integer
  // values narrowed to `type` (they fit: the surface holds no wider ones). `in` must hold the
  // pixels, `out` their bytes in (format, type); false (nothing written) otherwise, or when
  // it is not such a conversion.
  static bool convertRead(uint32_t rformat, uint32_t rtype, uint32_t format, uint32_t type,
                          size_t pixels, std::span<const uint8_t> in, std::span<uint8_t> out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "glBindTexture x3, glTexImage2D x2, ..." for records, most frequent first (diagnostics).
std::string summarize(std::span<const uint8_t> records);

}  // namespace glcave::journal
