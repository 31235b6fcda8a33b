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

namespace glcave::slave {

// Quad-buffer stereo in one slave (CAVE issue, "Stereo": GL_BACK_LEFT/RIGHT where the visual
// has them): the frame is replayed once per eye, and every buffer the program names on its
// window (framebuffer 0) goes to the current eye's. EyeBuffers sits between the wall view and
// the display: it wraps glDrawBuffer(s), glReadBuffer and their glNamedFramebuffer* forms,
// keeps what the program chose for framebuffer 0 (per context, from the state the frame
// began with in every pass) and sets the eye's buffers before each pass.
//
// Two targets, told apart by the display's defaultFramebuffer() at each call:
//   - a stereo window (framebuffer 0 is 0): GL_BACK/GL_BACK_LEFT -> GL_BACK_LEFT/RIGHT,
//     GL_FRONT/GL_FRONT_LEFT -> GL_FRONT_LEFT/RIGHT, GL_LEFT and GL_FRONT_AND_BACK ->
//     GL_LEFT/RIGHT;
//   - an FBO standing in for such a window (the window back end's --emulate-quad-buffer, for
//     tests without stereo hardware): the left eye's buffers are colour attachment 0, the
//     right eye's attachment 1 (the stand-in has no front buffers), and glBindFramebuffer(.., 0)
//     and the glNamedFramebuffer*/glBlitNamedFramebuffer/glClearNamedFramebuffer* calls
//     naming 0 are sent to the stand-in.
// The master's window is mono, so a program naming a right buffer (GL_BACK_RIGHT,
// GL_FRONT_RIGHT, GL_RIGHT) got GL_INVALID_OPERATION there and its draw buffer stayed as it
// was: such calls are dropped (counted). Buffers of framebuffer objects pass unchanged.
class EyeBuffers {
 public:
  using Resolver = std::function<void*(const char*)>;
  static constexpr uint32_t kDrop = 0xFFFFFFFFu;  // eyeBuffer(): the call is dropped
  // The buffer `buffer` (a glDrawBuffer/glReadBuffer name on framebuffer 0) becomes in eye
  // `eye` (0 left, 1 right) on a stereo window (fbo false) or on the stand-in FBO.
  static uint32_t eyeBuffer(uint32_t buffer, int eye, bool fbo);

  // `real` resolves the display's GL; `default_fb` is the display's framebuffer 0 of the
  // current context (Display::defaultFramebuffer).
  EyeBuffers(Resolver real, std::function<unsigned()> default_fb);
  ~EyeBuffers();
  EyeBuffers(const EyeBuffers&) = delete;
  EyeBuffers& operator=(const EyeBuffers&) = delete;

  // The wrapper of a command this class maps, or nullptr.
  void* resolve(const char* name);
  // The display made `context` current (its buffers are set for the current eye).
  void makeCurrent(int context);
  // Pass `index` of a frame begins, for eye `eye` (0 left, 1 right): pass 0 keeps what the
  // program chose for framebuffer 0, later passes start from it again; the current context's
  // framebuffer 0 then draws to and reads from the eye's buffers.
  void beginPass(int index, int eye);
  int eye() const { return eye_; }

  struct Stats {
    uint64_t mapped = 0;   // program calls on framebuffer 0 sent to the eye's buffer
    uint64_t dropped = 0;  // calls naming a right buffer (see above)
  };
  const Stats& stats() const { return stats_; }

  // ---- called by the wrappers (one instance is current per thread)
  struct Program {  // what the program chose for its framebuffer 0 (its own names)
    std::vector<uint32_t> draw{0x0405};  // GL_BACK: a double-buffered window
    uint32_t read = 0x0405;
  };
  // Whether the framebuffer bound at `binding` (GL_DRAW_ or GL_READ_FRAMEBUFFER_BINDING) is
  // framebuffer 0.
  bool isWindowBound(uint32_t binding);
  // framebuffer 0 (the program's name) as the display has it.
  unsigned window() const { return default_fb_ ? default_fb_() : 0u; }
  // The program set framebuffer 0's draw buffers (read buffer): maps them onto the eye's and
  // sets them through `set` (the real command, with the mapped names), or drops the call.
  void setDraw(const uint32_t* buffers, int n,
               const std::function<void(const uint32_t*, int)>& set);
  void setRead(uint32_t buffer, const std::function<void(uint32_t)>& set);
  void* real(int command) const { return real_[static_cast<size_t>(command)]; }

 private:
  // Sets the current context's framebuffer 0 draw and read buffers for the eye.
  void apply();
  // Program names -> eye names for glDrawBuffers; false when the call is dropped.
  bool mapDraw(const uint32_t* buffers, int n, std::vector<uint32_t>* out) const;

  std::vector<void*> real_;
  std::function<unsigned()> default_fb_;
  std::map<int, Program> program_, frame_start_;
  std::map<int, int> applied_;  // context -> the eye its GL state was set for
  int context_ = 0;
  int eye_ = 0;
  Stats stats_;
};

}  // namespace glcave::slave
