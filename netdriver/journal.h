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
// What it cannot rebuild is said in docs/gl-stream.md: pixels that draws rendered into
// textures (the next frames render them again in most programs), commands run inside a
// glCallList (their effects on context state), and query results.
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
  // Frame `frame` is complete. Compacts when the journal grew past twice its size after the
  // last compaction.
  void endFrame(uint64_t frame);
  // Drops every record that no longer matters.
  void compact();
  // Compacts and returns the records that rebuild the state at the end of the last frame.
  std::vector<uint8_t> snapshot();
  Stats stats() const;

  // Textures of the current context's share group that a framebuffer has rendered into
  // (attached at some point) and whose level 0 was defined by glTexImage2D: their pixels
  // come from draws, which the journal does not keep, so whoever has the master's GL can
  // read them back and append them to a snapshot (the shim does).
  // A texture a framebuffer had attached, defined by glTexImage2D (2D, rectangle, all six
  // faces of a cube map) or glTexImage3D (a 2D array of `depth` layers) at level 0.
  struct RenderTarget {
    uint32_t name = 0;  // the master's texture name
    uint32_t target = 0, width = 0, height = 0, internal_format = 0, format = 0, type = 0;
    uint32_t depth = 1;
  };
  std::vector<RenderTarget> renderTargets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "glBindTexture x3, glTexImage2D x2, ..." for records, most frequent first (diagnostics).
std::string summarize(std::span<const uint8_t> records);

}  // namespace glcave::journal
