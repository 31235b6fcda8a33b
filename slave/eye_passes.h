// One frame replayed once per eye inside one slave (CAVE issue, "Stereo": "commands that
// create or delete objects run only in the first eye's pass").
//
// The replayer is not told about passes. Instead, EyePassNames sits in its resolver and wraps
// every GL call that creates or deletes object names:
//   - in the first pass, creations run and their results are logged in order; deletions are
//     held back until the frame's last pass is over (the second eye still draws with them);
//   - in later passes, creations do not run: each returns the names the same call returned
//     in the first pass, so the replayer's name maps end up exactly as after the first pass
//     (even when the master reused a deleted name within the frame); deletions are skipped.
// With one pass per frame (mono, or one eye per slave) every call goes straight through.
//
// Uploads (glTexImage*, glBufferData, ...) run in every pass: they leave the same contents,
// Uploads (glTexImage*, glBufferData, ...) run in every pass: they leave the same contents,
// and a program that re-uploads one buffer between draws within a frame needs them to.
//
// Queries are per eye: occlusion depends on the eye, and a program that renders on the
// previous frame's query results (glBeginConditionalRender on the query it ended a frame
// before) must read its own eye's. So glBeginQuery, glBeginQueryIndexed, glQueryCounter and
// glBeginConditionalRender run on the program's query in the first pass and, in a later
// pass P, on a query of P's own made for it (glGenQueries) the first time; deleting the
// program's query deletes those too. (glEndQuery names no query: it ends the pass's own.)
// Inside glNewList .. glEndList the program's query is used in every pass, as the list keeps
// the name for every later call.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <utility>
#include <vector>

namespace glcave::slave {

class EyePassNames {
 public:
  using Resolver = std::function<void*(const char*)>;
  // `real` resolves the GL the wrappers forward to (the display's or the wall view's).
  explicit EyePassNames(Resolver real);
  ~EyePassNames();
  EyePassNames(const EyePassNames&) = delete;
  EyePassNames& operator=(const EyePassNames&) = delete;

  // The wrapper for a name-creating or name-deleting command, or nullptr for any other.
  void* resolve(const char* name);

  // A frame of `passes` passes begins (1: no interception).
  void beginFrame(int passes);
  // Pass `index` (0-based) of the current frame begins.
  void beginPass(int index);
  // The frame's passes are over: runs the held-back deletions in their original order.
  void endFrame();

  struct Stats {
    uint64_t creations_replayed = 0;  // later-pass creations answered from the first pass's log
    uint64_t deletions_deferred = 0;  // deletions run after the last pass
    uint64_t log_misses = 0;          // later-pass creations with no logged answer (ran for real)
    uint64_t eye_queries = 0;         // queries made for a later pass (one per pass and query)
  };
  const Stats& stats() const { return stats_; }

  // ---- called by the wrappers (one instance is current per thread)
  struct Creation {
    int command;                  // index into the wrapped-command table
    std::vector<uint32_t> names;  // what the call produced, in order
  };
  struct Deletion {
    int command;
    std::vector<uint32_t> args;  // the names, or {list, range} for glDeleteLists
  };
  bool intercepting() const { return passes_ > 1; }
  bool firstPass() const { return pass_ == 0; }
  void logCreation(int command, std::vector<uint32_t> names);
  // The names logged for `command`'s next creation; false when the log has none.
  bool replayCreation(int command, std::vector<uint32_t>* names);
  void deferDeletion(int command, std::vector<uint32_t> args);
  // The query the current pass runs for the program's query `id` (see above).
  uint32_t eyeQuery(uint32_t id);
  // The program's queries `ids` are deleted: their later passes' queries go too.
  void dropEyeQueries(const std::vector<uint32_t>& ids);
  void setCompiling(bool on) { compiling_ = on; }
  void* real(int command) const { return real_[command]; }

 private:
  std::vector<void*> real_;  // per wrapped command
  int passes_ = 1;
  int pass_ = 0;
  std::vector<Creation> log_;
  size_t log_pos_ = 0;
  std::vector<Deletion> deferred_;
  std::map<std::pair<int, uint32_t>, uint32_t> eye_queries_;  // (pass, program's) -> own
  bool compiling_ = false;                                    // inside glNewList
  Stats stats_;
};

}  // namespace glcave::slave
