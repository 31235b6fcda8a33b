// The shim's recorder (recorder.h): real-function resolution, the recursion guard, the
// command encoder and frame cutting into NOGLP messages for a .glcs file or FDP.
#include "netdriver/recorder.h"

#include <arpa/inet.h>
#include <dlfcn.h>
#include <malloc.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "common/image_io.h"
#include "common/run_control.h"
#include "common/swap_priority.h"
#include "common/tracking.h"
#include "gl_model.h"
#include "netdriver/gl_sizes.h"
#include "netdriver/glcs_file.h"
#include "netdriver/journal.h"
#include "netdriver/journal_worker.h"
#include "protocol/barrier_wait.h"
#include "protocol/bytes.h"
#include "protocol/control_gate.h"
#include "protocol/fdp_endpoint.h"
#include "protocol/journal_channel.h"
#include "protocol/net_config.h"
#include "protocol/node_status.h"
#include "protocol/noglp.h"

namespace glcave::nd {
namespace {

// A wall the swap barrier gave up on leaves the stream only if its transport has also been
// silent this long: receivers acknowledge at least every 200 ms from their I/O thread, so a
// live but slow wall (its replay behind) stays, and a killed one (silent since it died, at
// least the 500 ms barrier timeout) goes.
constexpr int64_t kBarrierDropUnlessHeardUs = 400'000;

__attribute__((tls_model("initial-exec"))) thread_local int t_depth = 0;

std::atomic<void*> g_real[gl::kCommandCount + 1];
std::atomic<uint32_t> g_unsupported[gl::kCommandCount + 1];
std::atomic<bool> g_missing_logged[gl::kCommandCount + 1];
std::atomic<void*> g_real_ext[gl::kExtCount + 1];
std::atomic<bool> g_missing_ext_logged[gl::kExtCount + 1];

const char* envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

void* libGL() {
  static void* handle = [] {
    // The real libraries, opened privately so their symbols never shadow the shim's.
    void* h = dlopen("libGL.so.1", RTLD_LAZY | RTLD_LOCAL);
    if (!h) h = dlopen("libOpenGL.so.0", RTLD_LAZY | RTLD_LOCAL);
    return h;
  }();
  return handle;
}

using GetProc = void* (*)(const unsigned char*);
GetProc realGetProc() {
  static GetProc p = [] {
    void* h = libGL();
    void* f = h ? realDlsym(h, "glXGetProcAddressARB") : nullptr;
    if (!f) {
      void* x = dlopen("libGLX.so.0", RTLD_LAZY | RTLD_LOCAL);
      if (x) f = realDlsym(x, "glXGetProcAddressARB");
    }
    return reinterpret_cast<GetProc>(f);
  }();
  return p;
}

std::string programName() {
  char buf[64] = {0};
  if (std::FILE* f = std::fopen("/proc/self/comm", "r")) {
    if (!std::fgets(buf, sizeof buf, f)) buf[0] = 0;
    std::fclose(f);
  }
  std::string s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "master" : s;
}

noglp::HeadPose wirePose(const tracking::Pose& p) {
  noglp::HeadPose w;
  w.position = {float(p.position.x), float(p.position.y), float(p.position.z)};
  w.orientation = {float(p.orientation.x), float(p.orientation.y), float(p.orientation.z),
                   float(p.orientation.w)};
  return w;
}

int64_t nowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// ---------------------------------------------------------------- Recorder

namespace {
// The master's own GL integer (a query the program never sees).
int realGetInteger(uint32_t pname) {
  using GetI = void (*)(unsigned, int*);
  int v = 0;
  if (auto f = reinterpret_cast<GetI>(realProc(gl::k_glGetIntegerv))) f(pname, &v);
  return v;
}

// Appends one command record: u32 fields, then (with_data) a pointer field with `data`.
void appendRecord(std::vector<uint8_t>& out, uint16_t id, std::initializer_list<uint32_t> fields,
                  std::span<const uint8_t> data, bool with_data) {
  ByteWriter w(out);
  size_t start = out.size();
  w.u16(id);
  w.u16(0);
  w.u32(0);
  for (uint32_t f : fields) w.u32(f);
  if (with_data) {
    w.u32(static_cast<uint32_t>(data.size()));
    w.bytes(data);
  }
  w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
}
}  // namespace

// ---------------------------------------------------------------- The small-call path
//
// Every GL thread records into a buffer of its own (ThreadRec), with no lock and no atomic
// read-modify-write: a call's record is appended to the thread's buffer, as the frame's buffer
// got it under the recorder's mutex before. The thread hands its buffer over ("publishes":
// mu_ held, one copy into the frame's buffer buf_) when
//  - it passes kThreadBufferBytes (so a frame over the batch threshold is still sent
//    mid-frame, at most this much later), except between glBegin and glEnd,
//  - no frame is open (the first record after a swap opens the frame then, so FrameBegin's
//    time and head pose are the frame's start as before),
//  - the thread calls glFlush, glFinish, glFenceSync, glClientWaitSync or glWaitSync: the
//    points after which GL lets another context see this one's work, so whatever another
//    thread does next with it comes later in the stream too (glFinish and the sync calls
//    are not streamed: their generated wrappers call publishThreadRecords). A program
//    that shares objects between threads without one of these (GL leaves that undefined,
//    though drivers often show the objects at once) may see another thread's records
//    replayed before the ones they depend on,
//  - it takes the lock anyway: MakeCurrent (the records so far belong to the old context;
//    a context that moves to another thread was released here first, so its records are in
//    the stream before the new thread's), context create and destroy, a new drawable size,
//    its own frame end (glXSwapBuffers / eglSwapBuffers) and shutdown, a record with a bulk
//    field (Encoder::promote: the record is finished in buf_ under mu_, so bulk bytes are
//    copied once), and at the thread's exit (a pthread key's destructor).
// Each published run is preceded by a MakeCurrent of the thread's context when the stream's
// last MakeCurrent named another one (switchContext), so the slave replays every thread's
// records in that thread's context; with one GL thread the records are byte for byte what
// they were (its MakeCurrents are the program's own; a mid-frame batch can end up to 16 KiB
// later). The journal is fed from buf_ (flushPending),
// so it sees exactly the stream's order. A frame end on one thread does not take the other
// threads' unpublished records: they go into the next frame, which is what a program that
// does not synchronize its threads with GL can get anyway (a synchronized one publishes at the
// flush, finish or fence it synchronizes with). Other threads (the transport's, the journal
// worker, the journal server, the console's events) never touch a ThreadRec.
struct ThreadRec {
  std::vector<uint8_t> buf;
  uint32_t commands = 0;  // whole records in buf
  uint32_t ctx = 0;       // the stream id of the context current on this thread (0: none known)
  bool in_begin = false;  // between glBegin and glEnd: not published (mustPublish)
  Encoder enc{buf};
  ThreadRec() { buf.reserve(kThreadBufferBytes + 1024); }
  static constexpr size_t kThreadBufferBytes = 16 * 1024;
};
namespace {
// initial-exec: the shim is loaded at startup (LD_PRELOAD), so its thread-locals are in the
// static TLS block and read without a __tls_get_addr call.
__attribute__((tls_model("initial-exec"))) thread_local ThreadRec* t_rec = nullptr;
pthread_key_t g_rec_key;
constexpr size_t kThreadBufferBytes = ThreadRec::kThreadBufferBytes;
}  // namespace

class Recorder {
 public:
  static Recorder& get() {
    static Recorder* r = new Recorder();  // never destroyed: shutdown() runs at exit
    return *r;
  }

  bool recording() const { return recording_; }
  std::mutex& mutex() { return mu_; }
  // The fast path's look at whether a frame is open (another thread may close it meanwhile:
  // then the records are published into the next frame, which that publish opens).
  bool frameOpen() const { return frame_started_.load(std::memory_order_relaxed); }

  // The calling thread's buffer, made at its first record.
  ThreadRec& threadRec() {
    if (ThreadRec* t = t_rec) return *t;
    return makeThreadRec();
  }
  ThreadRec& makeThreadRec();
  // A pthread key's destructor at the thread's exit: its last records are published.
  void retireThreadRec(ThreadRec* t);

  // Moves the thread's buffered records into the frame (takes mu_).
  void publish(ThreadRec& t) {
    std::lock_guard<std::mutex> lock(mu_);
    publishLocked(t, t.buf.size());
  }
  // With mu_ held: the first `upto` bytes of t's buffer (whole records) go into the frame,
  // after a MakeCurrent of t's context when the stream's current context is another; the
  // rest moves to the buffer's front.
  void publishLocked(ThreadRec& t, size_t upto) {
    if (shut_) {  // after the last frame: nothing goes anywhere
      t.buf.erase(t.buf.begin(), t.buf.begin() + static_cast<long>(upto));
      t.commands = 0;
      return;
    }
    if (upto == 0) return;
    ensureFrameStarted();
    switchContext(t.ctx);
    buf_.insert(buf_.end(), t.buf.begin(), t.buf.begin() + static_cast<long>(upto));
    t.buf.erase(t.buf.begin(), t.buf.begin() + static_cast<long>(upto));
    frame_commands_ += t.commands;
    total_commands_ += t.commands;
    t.commands = 0;
    if (buf_.size() - headroom_ >= writer_->batchThreshold()) flushPending();
  }
  // With mu_ held, in a frame: the slave replays the next records in context `ctx`.
  void switchContext(uint32_t ctx) {
    if (ctx == 0 || ctx == stream_ctx_) return;
    specialLocked(kRecMakeCurrent, {ctx});
  }
  // Encoder::data with a bulk field: the record so far moves into the frame buffer, after
  // the thread's records before it, and the encoder goes on there under mu_ until end().
  void promote(Encoder& e) {
    ThreadRec& t = threadRec();
    mu_.lock();
    try {
      if (shut_) {  // nothing is recorded any more: drop what came before, stay local
        publishLocked(t, e.start_);
        e.start_ = 0;
        mu_.unlock();
        return;
      }
      ensureFrameStarted();
      switchContext(t.ctx);
      publishLocked(t, e.start_);  // (may flush the frame's buffer; buf_ is valid after)
      e.start_ = buf_.size();
      buf_.insert(buf_.end(), t.buf.begin(), t.buf.end());
      t.buf.clear();
      e.buf_ = &buf_;
      e.locked_ = true;
    } catch (...) {
      e.failed_ = true;
      mu_.unlock();
    }
  }
  // Finishes e's record: in the thread's buffer (published when it is full, when no frame
  // is open, or at a synchronization point), or in the frame's (promoted, mu_ held).
  void finishRecord(Encoder& e, bool ok, ThreadRec& t) {
    std::vector<uint8_t>& b = *e.buf_;
    size_t body = b.size() - e.start_ - 8;
    if (!ok || e.failed_ || body > 0xFFFFFFFFu) {
      b.resize(e.start_);
      return;
    }
    ByteWriter(b).patchU32(e.start_ + 4, static_cast<uint32_t>(body));
    if (e.locked_) {
      ++frame_commands_;
      ++total_commands_;
      if (buf_.size() - headroom_ >= writer_->batchThreshold()) flushPending();
      return;
    }
    ++t.commands;
    if (mustPublish(t, e.id_)) publish(t);
  }
  // Starts a record of command `id` in t's buffer.
  static Encoder& beginRecord(ThreadRec& t, uint16_t id) {
    Encoder& e = t.enc;
    e.buf_ = &t.buf;
    e.start_ = t.buf.size();
    e.id_ = id;
    e.failed_ = false;
    e.locked_ = false;
    ByteWriter w(t.buf);
    w.u16(id);
    w.u16(0);
    w.u32(0);
    return e;
  }
  // After a record went into t's buffer: whether to hand the buffer over now.
  // Never between glBegin and glEnd: the slave replays every context on one thread, and a
  // context switch there would cut a primitive (and GL calls the slave's display makes at a
  // switch are errors inside one).
  bool mustPublish(ThreadRec& t, uint16_t id) const {
    if (id == gl::k_glBegin) t.in_begin = true;
    if (t.in_begin) {
      if (id != gl::k_glEnd) return false;
      t.in_begin = false;
    }
    return t.buf.size() >= kThreadBufferBytes || !frameOpen() || syncPoint(id);
  }
  // Where another thread may go on from what this one did in GL (GL makes one context's
  // work visible to another only after a flush, finish or fence): the thread's records
  // before it are in the stream before whatever the program does next.
  // (glFlush is the streamed one; the others are master-only, see publishThreadRecords.)
  static bool syncPoint(uint16_t id) { return id == gl::k_glFlush; }

  void special(uint16_t id, std::initializer_list<uint32_t> fields, uint16_t flags = 0) {
    if (!recording_) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (ThreadRec* t = t_rec) publishLocked(*t, t->buf.size());
    specialLocked(id, fields, flags);
  }
  // MakeCurrent on this thread: its records so far belong to the context it had; from now on
  // to `ctx` (0: none).
  void makeCurrent(uint32_t ctx) {
    if (!recording_) return;
    ThreadRec& t = threadRec();
    std::lock_guard<std::mutex> lock(mu_);
    publishLocked(t, t.buf.size());
    t.ctx = ctx;
    specialLocked(kRecMakeCurrent, {ctx});
  }

  uint32_t contextId(const void* ctx, bool create) {
    std::lock_guard<std::mutex> lock(ctx_mu_);
    auto it = contexts_.find(ctx);
    if (it != contexts_.end()) return it->second;
    if (!create) return 0;
    uint32_t id = next_ctx_++;
    contexts_[ctx] = id;
    return id;
  }
  void forgetContext(const void* ctx) {
    std::lock_guard<std::mutex> lock(ctx_mu_);
    contexts_.erase(ctx);
  }

  // A new size inside a frame (the first MakeCurrent usually comes after ContextCreate has
  // started frame 1 with size 0x0) is recorded at once, so the slave resizes before drawing.
  void setDrawableSize(uint32_t w, uint32_t h) {
    uint32_t old_w = width_.exchange(w), old_h = height_.exchange(h);
    if (!recording_ || (old_w == w && old_h == h)) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (ThreadRec* t = t_rec) publishLocked(*t, t->buf.size());
    if (frame_started_) specialLocked(kRecDrawableSize, {w, h});
  }

  bool endFrame() {
    uint64_t done, frame = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++frames_;
      done = frames_;
      if (recording_) {
        if (ThreadRec* t = t_rec) publishLocked(*t, t->buf.size());  // this thread's records
        ensureFrameStarted();
        frame = frame_number_;
        flushPending();
        if (journal_) journal_->endFrame(frame);
        serveJournalRequest(frame);
        writer_->endFrame();
        frame_started_ = false;
      }
    }
    // Swap lock: the master swaps only when every wall has this frame ready (and the walls
    // wait for the master). Outside the lock: the program's other threads keep recording.
    // (Also once every wall was dropped: their Readys are how they come back.)
    swap_.frame = frame;
    swap_.entered = swap_.finished = fdp::monotonicMicros();
    swap_.trace = {};
    if (barrier_ && frame && (had_members_ || !sender_->members().empty())) {
      // The frame rendered before the Ready (GLCAVE_SWAP_FINISH=0: not), so that the swap
      // after the release only presents it (docs/performance.md "Swap barrier").
      auto finish = reinterpret_cast<void (*)()>(realProc(gl::k_glFinish));
      if (swap_finish_ && finish) {
        finish();
        swap_.finished = fdp::monotonicMicros();
      }
      if (swap_priority_) swap_priority_->raise();  // until the swap is issued, below
      noglp::waitAtBarrier(
          *barrier_, *sender_, [this](std::span<const uint8_t> m) { sender_->sendOob(m); }, frame,
          // Out of the stream too, unless its transport still answers (a slow wall catches
          // up and rejoins the barrier; a dead one stopped acknowledging).
          [this](const std::string& node) {
            sender_->dropMember(node, "swap barrier timeout", kBarrierDropUnlessHeardUs);
          },
          [](const std::string& line) { std::fprintf(stderr, "glcave: %s\n", line.c_str()); },
          [this](const noglp::Control& c, uint32_t source) { onNetControl(c, source); },
          &swap_.trace);
    } else if (sender_) {
      drainNetwork();
    }
    swap_.release = fdp::monotonicMicros();  // the swap log's line: swapReturned()
    reportStatus(done, frame, swap_.release);
    swap_.pending = true;
    // With the frame finished the real swap only presents: the priority is held through it
    // (swapReturned() lowers), as on the walls.
    if (swap_priority_ && !swap_finish_) swap_priority_->lower();
    if (control_) pollControl();
    if (swap_priority_ && paused()) swap_priority_->lower();  // not held through a pause
    holdWhilePaused(frame);
    return max_frames_ > 0 && done >= max_frames_;
  }

  // After the real swap: the swap log's line of the frame (docs/performance.md "Swap
  // barrier": frame, release, entered, finished, Ready sent, swap returned, the barrier's
  // trace), the same columns as glcave-slave's --swap-log.
  void swapReturned() {
    if (swap_priority_) swap_priority_->lower();
    if (!swap_log_ || !swap_.pending) return;
    swap_.pending = false;
    std::fprintf(swap_log_, "%llu %lld %lld %lld %lld %lld %s %llu %u %u\n",
                 (unsigned long long)swap_.frame, (long long)swap_.release,
                 (long long)swap_.entered, (long long)swap_.finished,
                 (long long)swap_.trace.ready_sent_us, (long long)fdp::monotonicMicros(),
                 swap_.trace.opened_by.c_str(), (unsigned long long)swap_.trace.opened_by_frame,
                 swap_.trace.readys_sent, swap_.trace.waits);
  }

  // The transport's events when no barrier wait reads them: the operator's Controls (a
  // cluster's console), Readys for the barrier, the rest logged.
  void drainNetwork() {
    for (auto& e : sender_->takeEvents()) {
      if (e.kind != fdp::Event::Kind::kOob) {
        std::fprintf(stderr, "glcave: %s\n", e.text.c_str());
        continue;
      }
      noglp::routeOob(
          e.payload, e.source, barrier_.get(),
          [this](const noglp::Control& c, uint32_t source) { onNetControl(c, source); },
          [](const std::string& line) { std::fprintf(stderr, "glcave: %s\n", line.c_str()); });
    }
  }

  // A Control datagram from an operator's console on the group (docs/console.md): the whole
  // run control, applied from the next frame, once (protocol/control_gate.h).
  void onNetControl(const noglp::Control& c, uint32_t source) {
    if (c.kind != noglp::Control::Kind::kState) return;  // a wall's restart: not ours
    std::string why;
    uint64_t frame;
    {
      std::lock_guard<std::mutex> lock(mu_);
      frame = frame_number_;
    }
    auto verdict = control_gate_.check(source, c, frame, &why);
    if (verdict == noglp::ControlGate::Verdict::kRefused)
      std::fprintf(stderr, "glcave: %s\n", why.c_str());
    if (verdict != noglp::ControlGate::Verdict::kApply) return;
    setControl(runctl::fromControlMessage(c),
               "control " + std::to_string(c.counter) + " from '" + c.from.substr(0, 64) + "'");
  }

  // The control in force changes (the file or a console): log what changed.
  void setControl(const runctl::RunControl& n, const std::string& by) {
    runctl::RunControl old;
    {
      std::lock_guard<std::mutex> lock(mu_);
      old = ctl_;
      ctl_ = n;
    }
    const auto& o = n.head;
    if (o.translation != old.head.translation || o.yaw_deg != old.head.yaw_deg)
      std::fprintf(stderr, "glcave: head offset %.3f %.3f %.3f m, yaw %.1f degrees (%s)\n",
                   o.translation.x, o.translation.y, o.translation.z, o.yaw_deg, by.c_str());
    if (n.stereo != old.stereo)
      std::fprintf(stderr, "glcave: stereo %s from the next frame (%s)\n",
                   n.stereo ? cave::stereoName(*n.stereo) : "as configured", by.c_str());
    if (n.paused != old.paused && !n.paused)
      std::fprintf(stderr, "glcave: resume asked (%s)\n", by.c_str());
  }

  // Reads GLCAVE_CONTROL again when it changed; a bad file keeps the control in force.
  void pollControl() {
    std::string err;
    bool changed = control_->poll(&err);
    if (!err.empty()) std::fprintf(stderr, "glcave: GLCAVE_CONTROL: %s (ignored)\n", err.c_str());
    if (changed) setControl(control_->control(), "GLCAVE_CONTROL");
  }

  bool paused() {
    std::lock_guard<std::mutex> lock(mu_);
    return ctl_.paused;
  }

  // The operator's pause: the program is held here, in its buffer swap after the frame was
  // sent and the swap barrier passed, until the control file or a console says to go on. The
  // stream stays alive meanwhile (the FDP thread keeps its heartbeats; a slave joining late is
  // served the journal at this frame), and the head's clock stops with the program.
  void holdWhilePaused(uint64_t frame) {
    if (!paused()) return;
    auto t0 = nowMicros();
    std::fprintf(stderr, "glcave: paused after frame %llu\n",
                 static_cast<unsigned long long>(frame));
    while (paused()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (shut_) return;
        if (recording_ && frame) serveJournalRequest(frame);
      }
      if (control_) pollControl();
      if (sender_) drainNetwork();
      reportStatus(frames(), frame, fdp::monotonicMicros());
    }
    int64_t held = nowMicros() - t0;
    if (head_t0_ != 0) head_t0_ += held;
    std::fprintf(stderr, "glcave: resumed after %.1f s\n", static_cast<double>(held) / 1e6);
  }

  uint64_t frames() {
    std::lock_guard<std::mutex> lock(mu_);
    return frames_;
  }
  const std::string& dumpDir() const { return dump_dir_; }

  void shutdown() {
    {
      std::lock_guard<std::mutex> jl(jmu_);
      journal_closing_ = true;
      jcv_.notify_all();
    }
    journal_server_.reset();  // (its thread may wait for a frame end: released above)
    std::lock_guard<std::mutex> lock(mu_);
    if (shut_) return;
    if (recording_)
      if (ThreadRec* t = t_rec) publishLocked(*t, t->buf.size());
    shut_ = true;
    if (recording_) {
      if (frame_started_ || buf_.size() > headroom_) {
        ensureFrameStarted();
        flushPending();
        writer_->endFrame();
        frame_started_ = false;
      }
      writer_->writeBye("end of program");
      std::string err;
      if (file_.isOpen() && !file_.close(&err)) std::fprintf(stderr, "glcave: %s\n", err.c_str());
      // The walls get the end of the stream before the program exits: a slow wall still
      // acknowledging is waited for; one silent for 2 s is left (it would be declared dead).
      if (sender_ && !sender_->flush(2000))
        std::fprintf(stderr,
                     "glcave: exiting with datagrams unacknowledged: a wall was silent for 2 s "
                     "and may miss the end of the stream\n");
    }
    summary();
    journal_.reset();  // its thread finishes what it was given, then ends
    if (swap_log_) std::fclose(swap_log_);
    swap_log_ = nullptr;
    barrier_.reset();
    if (sender_) sender_.reset();
  }

 private:
  Recorder() {
    pthread_key_create(
        &g_rec_key, [](void* t) { Recorder::get().retireThreadRec(static_cast<ThreadRec*>(t)); });
    max_frames_ = std::strtoull(envOr("GLCAVE_MAX_FRAMES", "0"), nullptr, 10);
    dump_dir_ = envOr("GLCAVE_DUMP_MASTER", "");
    std::string err;
    // GLCAVE_JOURNAL_LOG=FILE: the journal's size once a second (GLCAVE_JOURNAL_LOG_S), also
    // while only recording (for measurements).
    if (const char* log = std::getenv("GLCAVE_JOURNAL_LOG"); log && *log) {
      journal_log_ = std::fopen(log, "w");
      if (!journal_log_) std::fprintf(stderr, "glcave: GLCAVE_JOURNAL_LOG=%s: cannot write\n", log);
      journal_log_every_us_ =
          static_cast<int64_t>(std::atof(envOr("GLCAVE_JOURNAL_LOG_S", "1")) * 1e6);
      if (journal_log_)
        std::fprintf(journal_log_,
                     "# seconds frame records bytes live_objects records_seen bytes_seen "
                     "unclassified rss_kib\n");
    }
    auto codec = noglp::parseCodecSpec(envOr("GLCAVE_CODEC", "lz4"), &err);
    if (!codec) {
      std::fprintf(stderr, "glcave: GLCAVE_CODEC: %s; using lz4\n", err.c_str());
      codec = noglp::CodecSpec{noglp::Codec::kLz4, 0};
    }
    openHeadTracker();
    // GLCAVE_CONTROL=FILE: glcave run's pause, head offset and stereo (common/run_control.h).
    if (const char* ctl = std::getenv("GLCAVE_CONTROL"); ctl && *ctl) {
      control_ = std::make_unique<runctl::RunControlWatcher>(ctl);
      pollControl();
    }
    const char* record = std::getenv("GLCAVE_RECORD");
    const char* stream = std::getenv("GLCAVE_STREAM");
    noglp::FrameWriter::Sink sink;
    if (record && *record) {
      glcs::Header h;
      h.model_hash = gl::kModelHash;
      h.command_count = gl::kCommandCount;
      if (file_.open(record, h, &err)) {
        sink = [this](std::vector<uint8_t>&& m) {
          std::string e;
          if (!file_.write(m, &e) && !write_failed_) {
            write_failed_ = true;
            std::fprintf(stderr, "glcave: %s\n", e.c_str());
          }
        };
      } else {
        std::fprintf(stderr, "glcave: %s; not recording\n", err.c_str());
      }
    } else if (stream && std::strcmp(stream, "0") != 0) {
      openSender(sink);
    }
    recording_ = static_cast<bool>(sink);
    if (journal_log_ && recording_ && !journal_)
      journal_ = std::make_unique<JournalWorker>(journal_log_, journal_log_every_us_);
    writer_ = std::make_unique<noglp::FrameWriter>(
        *codec, sink ? sink : [](std::vector<uint8_t>&&) {}, writerOptions());
    if (recording_) writer_->writeHello(programName());
    // Without a journal to hand the records to, the batch header goes in front of them and a
    // bulk batch (codec none) is sent from buf_ itself (FrameWriter::appendReserved).
    if (!journal_) {
      headroom_ = noglp::FrameWriter::kReservedHeader;
      buf_.resize(headroom_);
    }
    std::atexit([] { Recorder::get().shutdown(); });
  }

  // GLCAVE_CHAIN_FRAMES=N: chained batches (docs/noglp.md "Chained batches") start a fresh
  // compression context at least every N frames (default 60, and at least once a second of
  // the master's clock); 0: every batch is compressed on its own, as before chaining.
  static noglp::FrameWriter::Options writerOptions() {
    noglp::FrameWriter::Options o;
    // GLCAVE_FILTERS=0: no pre-filter for image uploads; GLCAVE_SMALL_FRAMES=0: every frame as
    // FrameBegin, CmdBatch, FrameEnd (docs/noglp.md "Filtered batches", "SmallFrame").
    if (std::strcmp(envOr("GLCAVE_FILTERS", "1"), "0") != 0) {
      // One planner for the stream: it follows the unpack state (glPixelStore, per context)
      // and the records a batch cut, so padded rows, 3D and array images are filtered too.
      static constexpr noglp::ImageUploadIds ids{
          gl::k_glTexImage2D,  gl::k_glTexSubImage2D, gl::k_glTextureSubImage2D,
          gl::k_glTexImage3D,  gl::k_glTexSubImage3D, gl::k_glTextureSubImage3D,
          gl::k_glPixelStorei, gl::k_glPixelStoref,   kRecMakeCurrent};
      // check_gain: an image whose sample compresses worse filtered is left as it is.
      auto planner = std::make_shared<noglp::ImageFilterPlanner>(ids, true);
      o.plan_filters = [planner](std::span<const uint8_t> raw,
                                 std::vector<noglp::FilterRange>& out) { planner->plan(raw, out); };
    }
    if (std::strcmp(envOr("GLCAVE_SMALL_FRAMES", "1"), "0") == 0) o.small_frame_bytes = 0;
    const char* text = envOr("GLCAVE_CHAIN_FRAMES", "");
    if (!*text) return o;
    char* end = nullptr;
    errno = 0;
    const unsigned long n = std::strtoul(text, &end, 10);
    if (*end || errno || n > 1000000 || text[0] == '-' || text[0] == '+') {
      std::fprintf(stderr, "glcave: GLCAVE_CHAIN_FRAMES=%s: not a number 0..1000000; using %u\n",
                   text, o.chain_frames);
      return o;
    }
    o.chain_frames = static_cast<uint32_t>(n);
    return o;
  }

  // The head and hands sent in every FrameBegin, so all walls use the same poses per frame
  // (common/tracking.h sourcesFromEnvironment: GLCAVE_HEAD_LOG, GLCAVE_HEAD, GLCAVE_HEAD_PATH,
  // GLCAVE_HAND_LEFT, GLCAVE_HAND_RIGHT).
  void openHeadTracker() {
    auto env = tracking::sourcesFromEnvironment();
    for (const auto& e : env.errors) std::fprintf(stderr, "glcave: %s; not sent\n", e.c_str());
    head_ = std::move(env.head);
    if (env.left)
      hands_.push_back({static_cast<uint8_t>(noglp::Body::kLeftHand), std::move(env.left)});
    if (env.right)
      hands_.push_back({static_cast<uint8_t>(noglp::Body::kRightHand), std::move(env.right)});
  }

  void openSender(noglp::FrameWriter::Sink& sink) {
    NetConfig net;
    net.group = envOr("GLCAVE_GROUP", net.group.c_str());
    net.port = static_cast<uint16_t>(std::strtoul(envOr("GLCAVE_PORT", "42999"), nullptr, 10));
    net.interface_addr = envOr("GLCAVE_INTERFACE", net.interface_addr.c_str());
    // GLCAVE_KEY: the config's net.key (64 hex characters): every datagram carries a keyed
    // MAC, and only datagrams with a good one are heard (docs/protocol.md).
    net.key_hex = envOr("GLCAVE_KEY", "");
    std::string err = validateNetConfig(net);
    if (!err.empty()) {
      std::fprintf(stderr, "glcave: %s; not streaming\n", err.c_str());
      return;
    }
    sender_ = fdp::FdpSender::open(net, fdp::SenderConfig{}, &err);
    if (!sender_) {
      std::fprintf(stderr, "glcave: %s; not streaming\n", err.c_str());
      return;
    }
    int wait_ms = std::atoi(envOr("GLCAVE_WAIT_MS", "5000"));
    std::string expect = envOr("GLCAVE_EXPECT", "");
    if (expect.empty()) expect = "0";
    bool numeric = expect.find_first_not_of("0123456789") == std::string::npos;
    std::vector<std::string> expected_names;
    if (numeric) {
      size_t want = std::strtoul(expect.c_str(), nullptr, 10);
      auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
      while (sender_->members().size() < want && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (sender_->members().size() < want)
        std::fprintf(stderr, "glcave: %zu of %zu slaves joined within %d ms; streaming anyway\n",
                     sender_->members().size(), want, wait_ms);
    } else {
      std::vector<std::string> names;
      size_t pos = 0;
      while (pos <= expect.size()) {
        size_t c = expect.find(',', pos);
        if (c == std::string::npos) c = expect.size();
        if (c > pos) names.push_back(expect.substr(pos, c - pos));
        pos = c + 1;
      }
      expected_names = names;
      if (!sender_->waitForMembers(names, wait_ms))
        std::fprintf(stderr, "glcave: not every slave of GLCAVE_EXPECT joined within %d ms\n",
                     wait_ms);
    }
    // GLCAVE_BARRIER=1: swap-locked with the walls named in GLCAVE_EXPECT (or those that
    // joined, for a count); GLCAVE_SWAP_LOG=FILE logs "frame microseconds" per swap.
    // A list of names is the set of walls: one that is not here yet (started late, or
    // restarting) is in the barrier all the same, dropped at its first-frame timeout and
    // back when it joins. A count: those that joined.
    if (std::strcmp(envOr("GLCAVE_BARRIER", "0"), "0") != 0) {
      std::vector<std::string> nodes = {"master"};
      for (const auto& n : numeric ? sender_->members() : expected_names) nodes.push_back(n);
      barrier_ = std::make_unique<noglp::SwapBarrier>("master", nodes);
      // GLCAVE_SWAP_PRIORITY=N (net.swap_priority): SCHED_FIFO from the barrier to the swap.
      const char* sp = envOr("GLCAVE_SWAP_PRIORITY", "0");
      char* end = nullptr;
      long v = std::strtol(sp, &end, 10);
      if (!*sp || *end || v < 0 || v > 99) {
        std::fprintf(stderr, "glcave: GLCAVE_SWAP_PRIORITY=%s: not 0..99 (0: off): off\n", sp);
        v = 0;
      }
      swap_priority_ = std::make_unique<SwapPriority>(
          static_cast<int>(v),
          [](const std::string& l) { std::fprintf(stderr, "glcave: %s\n", l.c_str()); });
      swap_priority_->addThread(sender_->ioThreadId());
    }
    swap_finish_ = std::strcmp(envOr("GLCAVE_SWAP_FINISH", "1"), "0") != 0;
    if (const char* log = std::getenv("GLCAVE_SWAP_LOG"); log && *log) {
      swap_log_ = std::fopen(log, "w");
      if (!swap_log_) std::fprintf(stderr, "glcave: GLCAVE_SWAP_LOG=%s: cannot write\n", log);
    }
    openJournal(net);
    openStatus(net);
    stream_start_us_ = nowMicros();
    sink = [this](std::vector<uint8_t>&& m) {
      // No slave has joined yet: the frame goes nowhere, at once, so the program runs as if
      // the shim were not there. Once slaves were there, the stream goes on even when every
      // one was dropped (stalled, cut off): a wall that comes back then sees the sequence
      // run past what the master still keeps, learns that it lost data for good, and joins
      // again through the state journal. Without the stream it would wait for ever.
      if (!had_members_) {
        if (sender_->members().empty()) {
          ++dropped_messages_;
          return;
        }
        had_members_ = true;
      }
      std::string e;
      if (!sender_->send(m, 10000, &e) && !write_failed_) {
        write_failed_ = true;
        std::fprintf(stderr, "glcave: %s\n", e.c_str());
      }
    };
  }

  // GLCAVE_STATUS_TO=A.B.C.D:PORT (glcave run: its console's status address): the master's
  // own figures, a node status report carrying the FDP sender's counters (node_status.h
  // SenderFigures), about once a second (docs/console.md "The master's row").
  void openStatus(const NetConfig& net) {
    const char* to = std::getenv("GLCAVE_STATUS_TO");
    if (!to || !*to) return;
    auto ep = Endpoint::parse(to);
    if (!ep || ep->port == 0) {
      std::fprintf(stderr, "glcave: GLCAVE_STATUS_TO=%s: not a.b.c.d:port; no status reports\n",
                   to);
      return;
    }
    uint32_t host = ntohl(ep->addr_be);
    std::string err;
    SocketBuffers small{size_t{64} << 10, size_t{256} << 10};
    if ((host >> 28) == 0xE) {  // a group: sent as the stream is (its interface, TTL)
      NetConfig n = net;
      n.group = formatIpv4(host);
      n.port = ep->port;
      n.recv_buffer = small.recv;
      n.send_buffer = small.send;
      status_sock_ = UdpSocket::openSender(n, &err);
    } else {
      auto iface = parseIpv4(net.interface_addr);
      if ((host >> 24) == 127) iface = 0x7F000001;  // a loopback console hears loopback only
      status_sock_ = UdpSocket::openBound(Endpoint::fromHost(iface.value_or(0), 0), &err, small);
    }
    if (!status_sock_) {
      std::fprintf(stderr, "glcave: GLCAVE_STATUS_TO=%s: %s; no status reports\n", to, err.c_str());
      return;
    }
    status_to_ = *ep;
  }
  // At a frame end after the barrier (or in the pause loop), at most once a second: one
  // datagram; the sender's counters are copied under its lock, nothing waits on the network.
  void reportStatus(uint64_t frames, uint64_t last_frame, int64_t now_us) {
    if (!status_sock_ || !sender_ || now_us < status_next_us_) return;
    constexpr int64_t kPeriodUs = 1'000'000;
    status_next_us_ = now_us + kPeriodUs;
    auto st = sender_->stats();
    status::Status s;
    s.origin = {"master", "", sender_->session(), ++status_seq_};
    s.state = status::State::kRunning;
    s.interval_ms = static_cast<uint16_t>(kPeriodUs / 1000);
    s.pid = static_cast<uint32_t>(getpid());
    s.frames = frames;
    s.last_frame = last_frame;
    s.last_swap_us = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    status::SenderFigures f;
    f.retransmits = st.sender.retransmits;
    f.unicast_repairs = std::min(st.sender.unicast_repairs, st.sender.retransmits);
    f.nacks_received = st.sender.nacks_received;
    f.nacked_seqs = st.sender.nacked_seqs;
    f.members_dead = st.sender.members_dead;
    f.window_stalls = st.sender.window_stalls;
    f.bytes_sent = st.socket.bytes_sent + st.control.bytes_sent;
    f.datagrams_sent = st.socket.datagrams_sent + st.control.datagrams_sent;
    f.receivers = static_cast<uint16_t>(std::min<size_t>(sender_->members().size(), 65535));
    f.srtt_us = static_cast<uint32_t>(std::clamp<int64_t>(st.sender.srtt, 0, UINT32_MAX));
    if (status_at_us_) {
      double secs = static_cast<double>(now_us - status_at_us_) / 1e6;
      if (secs > 0) {
        s.fps = static_cast<float>(static_cast<double>(frames - status_frames_at_) / secs);
        s.bytes_per_s =
            static_cast<float>(static_cast<double>(f.bytes_sent - status_bytes_at_) / secs);
      }
    }
    status_at_us_ = now_us;
    status_frames_at_ = frames;
    status_bytes_at_ = f.bytes_sent;
    s.sender = f;
    status_sock_->sendTo(status_to_, status::encode(s));
  }

  // The state journal and its server (GLCAVE_JOURNAL, default on while streaming): a slave
  // that joins late asks for a snapshot, which is cut at the next frame end (so it matches
  // the multicast frames that follow it exactly).
  void openJournal(const NetConfig& net) {
    if (std::strcmp(envOr("GLCAVE_JOURNAL", "1"), "0") == 0) return;
    journal_ = std::make_unique<JournalWorker>(journal_log_, journal_log_every_us_);
    unsigned long port = std::strtoul(
        envOr("GLCAVE_JOURNAL_PORT", std::to_string(net.port + 1u).c_str()), nullptr, 10);
    std::string err;
    std::string bind = net.interface_addr == "0.0.0.0" ? "0.0.0.0" : net.interface_addr;
    journal_server_ = fdp::JournalServer::open(
        bind, static_cast<uint16_t>(port), net.key,
        [this](uint32_t session, fdp::JournalReply* reply, std::string* why) {
          return provideJournal(session, reply, why);
        },
        &err);
    if (!journal_server_)
      std::fprintf(stderr, "glcave: %s; slaves cannot join late\n", err.c_str());
  }
  // On the journal server's thread: waits (10 s at most) for the next frame end to cut it.
  bool provideJournal(uint32_t session, fdp::JournalReply* reply, std::string* why) {
    if (!sender_ || session != sender_->session()) {
      *why = "this master streams session " + std::to_string(sender_ ? sender_->session() : 0);
      return false;
    }
    std::unique_lock<std::mutex> lock(jmu_);
    uint64_t ticket = ++journal_wanted_;
    if (!jcv_.wait_for(lock, std::chrono::seconds(10),
                       [&] { return journal_closing_ || journal_done_ >= ticket; })) {
      *why = "the program did not reach a frame end within 10 s";
      return false;
    }
    if (journal_closing_ && journal_done_ < ticket) return *why = "the program is ending", false;
    if (!journal_ready_) return *why = "the state journal is off: " + journal_off_, false;
    *reply = journal_reply_;
    return true;
  }
  // With mu_ held, at the end of frame `frame`: answers waiting journal requests.
  void serveJournalRequest(uint64_t frame) {
    std::lock_guard<std::mutex> jl(jmu_);
    if (journal_wanted_ == journal_done_) return;
    journal_ready_ = false;
    journal_off_ = "GLCAVE_JOURNAL=0";
    if (journal_) {
      auto t0 = nowMicros();
      // The worker first analyses everything up to this frame's end; then the snapshot is
      // the state after it, and the render targets are read back here, where GL is current.
      journal_ready_ = journal_->caughtUp([&](journal::Journal& j) {
        journal_reply_.frame = frame;
        journal_reply_.records = j.snapshot();
        const size_t before = journal_reply_.records.size();
        const auto t1 = nowMicros();
        size_t targets = appendRenderTargets(j, journal_reply_.records);
        appendTransformFeedbacks(j, journal_reply_.records);
        const auto t2 = nowMicros();
        auto st = j.stats();
        std::fprintf(stderr,
                     "glcave: journal at frame %llu for a joining slave: %zu records, %zu bytes "
                     "(+%zu render targets read back), %zu live objects, cut in %.1f ms "
                     "(read-back %.1f ms, %zu bytes)\n",
                     static_cast<unsigned long long>(frame), st.records, st.bytes, targets,
                     st.live_objects, static_cast<double>(t2 - t0) / 1000.0,
                     static_cast<double>(t2 - t1) / 1000.0, journal_reply_.records.size() - before);
      });
      if (!journal_ready_) journal_off_ = journal_->failure();
    }
    journal_done_ = journal_wanted_;
    jcv_.notify_all();
    // The joining slave replays the snapshot, then the stream from the next frame: that
    // frame must not need the compression context of the frames before it.
    writer_->restartChain();
  }
  // The bytes per vertex `program` writes into each transform feedback buffer index: GL 4.4's
  // GL_TRANSFORM_FEEDBACK_BUFFER resources (their binding and stride: explicit xfb layouts
  // too), else its varyings (journal::Journal::feedbackStrides). Empty when not known.
  static std::vector<uint32_t> feedbackStridesOf(unsigned program) {
    std::vector<uint32_t> s;
    auto isProgram = reinterpret_cast<unsigned char (*)(unsigned)>(realProc(gl::k_glIsProgram));
    auto progiv =
        reinterpret_cast<void (*)(unsigned, unsigned, int*)>(realProc(gl::k_glGetProgramiv));
    if (!program || !isProgram || !progiv || !isProgram(program)) return s;
    int linked = 0;
    progiv(program, 0x8B82 /* LINK_STATUS */, &linked);
    if (!linked) return s;
    auto ifaceiv = reinterpret_cast<void (*)(unsigned, unsigned, unsigned, int*)>(
        realProc(gl::k_glGetProgramInterfaceiv));
    auto resiv = reinterpret_cast<void (*)(unsigned, unsigned, unsigned, int, const unsigned*, int,
                                           int*, int*)>(realProc(gl::k_glGetProgramResourceiv));
    if (ifaceiv && resiv &&
        realGetInteger(0x821B /* MAJOR */) * 10 + realGetInteger(0x821C) >= 44) {
      int count = 0;
      ifaceiv(program, 0x8C8E /* TRANSFORM_FEEDBACK_BUFFER */, 0x92F5 /* ACTIVE_RESOURCES */,
              &count);
      for (int i = 0; i < count && i < 64; ++i) {
        const unsigned props[2] = {0x9302 /* BUFFER_BINDING */,
                                   0x934C /* TRANSFORM_FEEDBACK_BUFFER_STRIDE */};
        int vals[2] = {-1, 0};
        resiv(program, 0x8C8E, static_cast<unsigned>(i), 2, props, 2, nullptr, vals);
        if (vals[0] < 0 || vals[0] >= 64 || vals[1] < 0) return {};
        if (s.size() <= static_cast<size_t>(vals[0])) s.resize(static_cast<size_t>(vals[0]) + 1, 0);
        s[static_cast<size_t>(vals[0])] = static_cast<uint32_t>(vals[1]);
      }
      if (count > 0) return s;
    }
    auto varying =
        reinterpret_cast<void (*)(unsigned, unsigned, int, int*, int*, unsigned*, char*)>(
            realProc(gl::k_glGetTransformFeedbackVarying));
    if (!varying) return s;
    int mode = 0, count = 0;
    progiv(program, 0x8C7F /* TRANSFORM_FEEDBACK_BUFFER_MODE */, &mode);
    progiv(program, 0x8C83 /* TRANSFORM_FEEDBACK_VARYINGS */, &count);
    std::vector<journal::Journal::FeedbackVarying> vs;
    for (int i = 0; i < count && i < 256; ++i) {
      int len = 0, size = 0;
      unsigned type = 0;
      char name[256] = {};
      varying(program, static_cast<unsigned>(i), sizeof name, &len, &size, &type, name);
      vs.push_back({std::string(name, static_cast<size_t>(std::clamp(len, 0, 255))), type, size});
    }
    return journal::Journal::feedbackStrides(static_cast<uint32_t>(mode), vs);
  }

  // The master's count of the vertices glDrawTransformFeedback draws from each object an ended
  // capture left (not one active now), and the capturing program's bytes per vertex per
  // buffer (appendTransformFeedbacks). The master's capture must not be running.
  void countFeedbacks(const std::vector<journal::Journal::TransformFeedback>& tfs,
                      std::vector<uint32_t>& counts, std::vector<std::vector<uint32_t>>& strides) {
    auto fn = [](uint16_t id) { return realProc(id); };
    auto createShader = reinterpret_cast<unsigned (*)(unsigned)>(fn(gl::k_glCreateShader));
    auto shaderSource = reinterpret_cast<void (*)(unsigned, int, const char* const*, const int*)>(
        fn(gl::k_glShaderSource));
    auto compile = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glCompileShader));
    auto createProgram = reinterpret_cast<unsigned (*)()>(fn(gl::k_glCreateProgram));
    auto attach = reinterpret_cast<void (*)(unsigned, unsigned)>(fn(gl::k_glAttachShader));
    auto link = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glLinkProgram));
    auto use = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glUseProgram));
    auto genVao = reinterpret_cast<void (*)(int, unsigned*)>(fn(gl::k_glGenVertexArrays));
    auto bindVao = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glBindVertexArray));
    auto delVao = reinterpret_cast<void (*)(int, const unsigned*)>(fn(gl::k_glDeleteVertexArrays));
    auto delProgram = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glDeleteProgram));
    auto delShader = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glDeleteShader));
    auto enable = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glEnable));
    auto disable = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glDisable));
    auto isEnabled = reinterpret_cast<unsigned char (*)(unsigned)>(fn(gl::k_glIsEnabled));
    auto genQ = reinterpret_cast<void (*)(int, unsigned*)>(fn(gl::k_glGenQueries));
    auto delQ = reinterpret_cast<void (*)(int, const unsigned*)>(fn(gl::k_glDeleteQueries));
    auto beginQ = reinterpret_cast<void (*)(unsigned, unsigned)>(fn(gl::k_glBeginQuery));
    auto endQ = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glEndQuery));
    auto resultQ =
        reinterpret_cast<void (*)(unsigned, unsigned, unsigned*)>(fn(gl::k_glGetQueryObjectuiv));
    auto drawTf = reinterpret_cast<void (*)(unsigned, unsigned)>(fn(gl::k_glDrawTransformFeedback));
    if (!createShader || !shaderSource || !compile || !createProgram || !attach || !link || !use ||
        !genVao || !bindVao || !delVao || !delProgram || !delShader || !enable || !disable ||
        !isEnabled || !genQ || !delQ || !beginQ || !endQ || !resultQ || !drawTf)
      return;
    const char* vs =
        "#version 330\nlayout(location = 0) in float a;\nout float o;\n"
        "void main() { o = a; gl_Position = vec4(0.0); }\n";
    for (size_t i = 0; i < tfs.size(); ++i)
      if (tfs[i].captured && !tfs[i].active) strides[i] = feedbackStridesOf(tfs[i].program);
    const int prog_was = realGetInteger(0x8B8D);  // CURRENT_PROGRAM
    const int vao_was = realGetInteger(0x85B5);   // VERTEX_ARRAY_BINDING
    const bool discard_was = isEnabled(0x8C89) != 0;
    // The master's count: its own program and vertex array (a draw needs both in a core
    // profile), nothing rasterised.
    unsigned sh = createShader(0x8B31);
    shaderSource(sh, 1, &vs, nullptr);
    compile(sh);
    unsigned pg = createProgram();
    attach(pg, sh);
    link(pg);
    unsigned vao = 0, q = 0;
    genVao(1, &vao);
    genQ(1, &q);
    use(pg);
    bindVao(vao);
    enable(0x8C89);
    for (size_t i = 0; i < tfs.size(); ++i) {
      if (!tfs[i].captured || tfs[i].active) continue;
      beginQ(0x8C87 /* PRIMITIVES_GENERATED */, q);
      drawTf(0 /* POINTS */, tfs[i].name);
      endQ(0x8C87);
      unsigned n = 0;
      resultQ(q, 0x8866 /* QUERY_RESULT */, &n);
      counts[i] = n;
    }
    if (!discard_was) disable(0x8C89);
    bindVao(static_cast<unsigned>(vao_was));
    use(static_cast<unsigned>(prog_was));
    delQ(1, &q);
    delVao(1, &vao);
    delProgram(pg);
    delShader(sh);
  }

  // The joiner's captures (appendTransformFeedbacks): into each object with a count, as many
  // points by a program of its own writing strides[i][k] bytes per vertex into buffer index k
  // (arrays of vec4 and float, gl_NextBuffer between indices). An object whose program's
  // strides are unknown, or that lacks a buffer at an index its program writes, is left out
  // (with a line on stderr). Returns how many objects.
  size_t appendFeedbackCaptures(const std::vector<journal::Journal::TransformFeedback>& tfs,
                                const std::vector<uint32_t>& counts,
                                const std::vector<std::vector<uint32_t>>& strides,
                                std::vector<uint8_t>& out) {
    uint32_t most = 0;
    for (uint32_t c : counts) most = std::max(most, c);
    if (most == 0) return 0;
    auto isEnabled = reinterpret_cast<unsigned char (*)(unsigned)>(realProc(gl::k_glIsEnabled));
    const bool discard_was = isEnabled && isEnabled(0x8C89) != 0;
    const int prog_was = realGetInteger(0x8B8D);   // CURRENT_PROGRAM
    const int vao_was = realGetInteger(0x85B5);    // VERTEX_ARRAY_BINDING
    const int tf_was = realGetInteger(0x8E25);     // TRANSFORM_FEEDBACK_BINDING
    const int array_was = realGetInteger(0x8894);  // ARRAY_BUFFER_BINDING
    auto rec = [&out](uint16_t id, std::initializer_list<uint32_t> fields,
                      std::span<const uint8_t> data = {},
                      bool with_data = false) { appendRecord(out, id, fields, data, with_data); };
    constexpr uint32_t kSh = 0xFFFFFF01u, kPg = 0xFFFFFF02u, kVao = 0xFFFFFF03u;
    constexpr uint32_t kBuf = 0xFFFFFF04u;  // attribute 0's (a compatibility-profile
                                            // glDrawArrays without it draws nothing)
    auto u32 = [](uint32_t v) {
      std::vector<uint8_t> b(4);
      std::memcpy(b.data(), &v, 4);
      return b;
    };
    rec(gl::k_glGenVertexArrays, {1}, u32(kVao), true);
    rec(gl::k_glBindVertexArray, {kVao});
    rec(gl::k_glGenBuffers, {1}, u32(kBuf), true);
    rec(gl::k_glBindBuffer, {0x8892, kBuf});
    {  // glBufferData(ARRAY_BUFFER, 4 * most, null, STATIC_DRAW): fields i q p i
      ByteWriter w(out);
      const size_t start = out.size();
      w.u16(gl::k_glBufferData);
      w.u16(0);
      w.u32(0);
      w.u32(0x8892);
      w.u64(uint64_t{most} * 4);
      w.u32(nd::kPtrNull);
      w.u32(0x88E4);
      w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
    }
    {  // glVertexAttribPointer(0, 1, FLOAT, false, 0, offset 0): fields i i i b i p
      ByteWriter w(out);
      const size_t start = out.size();
      w.u16(gl::k_glVertexAttribPointer);
      w.u16(0);
      w.u32(0);
      w.u32(0);
      w.u32(1);
      w.u32(0x1406);
      w.u8(0);
      w.u32(0);
      w.u32(nd::kPtrOffset);
      w.u64(0);
      w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
    }
    rec(gl::k_glEnableVertexAttribArray, {0});
    rec(gl::k_glBindBuffer, {0x8892, static_cast<uint32_t>(array_was)});
    rec(gl::k_glEnable, {0x8C89});
    size_t n = 0;
    for (size_t i = 0; i < tfs.size(); ++i) {
      if (counts[i] == 0) continue;
      std::vector<uint32_t> s = strides[i];
      while (!s.empty() && s.back() == 0) s.pop_back();
      const char* why = s.empty() ? "its program's bytes per vertex are not known" : nullptr;
      uint32_t total = 0;
      for (size_t k = 0; k < s.size() && !why; ++k) {
        if (s[k] % 4) why = "a buffer's bytes per vertex are not whole floats";
        if (s[k] && (k >= tfs[i].buffers.size() || tfs[i].buffers[k] == 0))
          why = "it has no buffer at an index its program writes";
        total += s[k];
      }
      if (!why && total > 4 * 128) why = "its program writes more than 128 components";
      if (why) {
        std::fprintf(stderr,
                     "glcave: journal: transform feedback object %u is not rebuilt for the "
                     "joining wall: %s\n",
                     tfs[i].name, why);
        continue;
      }
      std::string decl, body;
      std::vector<std::string> varyings;
      for (size_t k = 0; k < s.size(); ++k) {
        if (k) varyings.push_back("gl_NextBuffer");
        const uint32_t comps = s[k] / 4, v4 = comps / 4, f1 = comps % 4;
        const std::string ks = std::to_string(k);
        if (v4) {
          decl += "out vec4 v" + ks + "[" + std::to_string(v4) + "];\n";
          body +=
              "  for (int i = 0; i < " + std::to_string(v4) + "; ++i) v" + ks + "[i] = vec4(a);\n";
          varyings.push_back("v" + ks);
        }
        if (f1) {
          decl += "out float f" + ks + "[" + std::to_string(f1) + "];\n";
          body += "  for (int i = 0; i < " + std::to_string(f1) + "; ++i) f" + ks + "[i] = a;\n";
          varyings.push_back("f" + ks);
        }
      }
      const std::string vsrc = "#version 330\nlayout(location = 0) in float a;\n" + decl +
                               "void main() {\n" + body + "  gl_Position = vec4(0.0);\n}\n";
      rec(gl::k_glCreateShader, {0x8B31, kSh});
      rec(gl::k_glShaderSource, {kSh, 1},
          std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(vsrc.data()), vsrc.size()),
          true);
      rec(gl::k_glCompileShader, {kSh});
      rec(gl::k_glCreateProgram, {kPg});
      rec(gl::k_glAttachShader, {kPg, kSh});
      {  // glTransformFeedbackVaryings(kPg, count, names, GL_INTERLEAVED_ATTRIBS): fields i i s i
        ByteWriter w(out);
        const size_t start = out.size();
        w.u16(gl::k_glTransformFeedbackVaryings);
        w.u16(0);
        w.u32(0);
        w.u32(kPg);
        w.u32(static_cast<uint32_t>(varyings.size()));
        for (const std::string& v : varyings) {
          w.u32(static_cast<uint32_t>(v.size()));
          w.bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(v.data()), v.size()));
        }
        w.u32(0x8C8C);
        w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
      }
      rec(gl::k_glLinkProgram, {kPg});
      rec(gl::k_glUseProgram, {kPg});
      rec(gl::k_glBindTransformFeedback, {0x8E22, tfs[i].name});
      rec(gl::k_glBeginTransformFeedback, {0 /* POINTS */});
      rec(gl::k_glDrawArrays, {0, 0, counts[i]});
      rec(gl::k_glEndTransformFeedback, {});
      rec(gl::k_glUseProgram, {static_cast<uint32_t>(prog_was)});
      rec(gl::k_glDeleteProgram, {kPg});
      rec(gl::k_glDeleteShader, {kSh});
      ++n;
    }
    rec(gl::k_glBindTransformFeedback, {0x8E22, static_cast<uint32_t>(tf_was)});
    rec(discard_was ? gl::k_glEnable : gl::k_glDisable, {0x8C89});
    rec(gl::k_glUseProgram, {static_cast<uint32_t>(prog_was)});
    rec(gl::k_glBindVertexArray, {static_cast<uint32_t>(vao_was)});
    rec(gl::k_glDeleteVertexArrays, {1}, u32(kVao), true);
    rec(gl::k_glDeleteBuffers, {1}, u32(kBuf), true);
    return n;
  }

  // Transform feedback objects a capture has ended or is active in (journal.h
  // transformFeedbacks; docs/gl-stream.md "Transform feedback"), desktop GL 4.0 and later and
  // GLES 3: the contents of their buffers are read back (glGetNamedBufferSubData; on GLES,
  // which has no glGetBufferSubData, glMapBufferRange through GL_COPY_READ_BUFFER) and
  // appended as uploads. On desktop GL 4.0 and later (glDrawTransformFeedback) the master also
  // counts the vertices glDrawTransformFeedback draws from each object an ended capture left
  // (a GL_PRIMITIVES_GENERATED query over glDrawTransformFeedback(GL_POINTS) with a program of
  // its own, rasterizer discard on), and the joiner first captures as many points into the
  // object by a program of its own writing as many bytes per vertex into each buffer index as
  // the program that captured did (names 0xFFFFFF01-04, deleted after). A capture active at the
  // cut is begun again on the joiner, with the program and primitive mode of its
  // glBeginTransformFeedback (and paused, if it is), after the uploads: GL cannot read or set
  // where an active capture writes, so the joiner's starts at its buffers' bound offsets,
  // which is exact when nothing was drawn into it before the cut (else a line on stderr says
  // so). The state either side changes is set back. Returns how many objects were rebuilt.
  size_t appendTransformFeedbacks(journal::Journal& journal, std::vector<uint8_t>& out) {
    auto tfs = journal.transformFeedbacks();
    if (tfs.empty()) return 0;
    using GetString = const char* (*)(unsigned);
    auto str = reinterpret_cast<GetString>(realProc(gl::k_glGetString));
    const char* version = str ? str(0x1F02) : nullptr;
    if (!version) return 0;
    const bool es = std::strncmp(version, "OpenGL ES ", 10) == 0;
    const double ver = es ? std::atof(version + 10) : std::atof(version);
    // Transform feedback objects and their bindings' queries: GLES 3.0, desktop GL 4.0 (which
    // also has glDrawTransformFeedback); before, asking for them would be the program's error.
    if (ver < (es ? 3.0 : 4.0)) return 0;
    const bool counts_needed = !es;
    auto fn = [](uint16_t id) { return realProc(id); };
    auto use = reinterpret_cast<void (*)(unsigned)>(fn(gl::k_glUseProgram));
    auto pauseTf = reinterpret_cast<void (*)()>(fn(gl::k_glPauseTransformFeedback));
    auto resumeTf = reinterpret_cast<void (*)()>(fn(gl::k_glResumeTransformFeedback));
    if (!use || !pauseTf || !resumeTf) return 0;
    const int prog_was = realGetInteger(0x8B8D);  // CURRENT_PROGRAM
    const int tf_was = realGetInteger(0x8E25);    // TRANSFORM_FEEDBACK_BINDING
    // The master's bound capture, if active and running, is paused while its buffers are read
    // and the other objects counted (a program change is refused while it runs), and resumed.
    const bool running =
        realGetInteger(0x8E24 /* ACTIVE */) && !realGetInteger(0x8E23 /* PAUSED */);
    if (running) pauseTf();
    std::vector<uint32_t> counts(tfs.size(), 0);
    std::vector<std::vector<uint32_t>> strides(tfs.size());
    const bool ended =
        std::any_of(tfs.begin(), tfs.end(), [](const auto& t) { return t.captured && !t.active; });
    if (counts_needed && ended) countFeedbacks(tfs, counts, strides);
    auto rec = [&out](uint16_t id, std::initializer_list<uint32_t> fields,
                      std::span<const uint8_t> data = {},
                      bool with_data = false) { appendRecord(out, id, fields, data, with_data); };
    size_t n = counts_needed ? appendFeedbackCaptures(tfs, counts, strides, out) : 0;
    // What the captures left in the buffers (each buffer once), over what the slave's
    // capture wrote: GL 4.5's named buffer calls, else through GL_COPY_READ_BUFFER and
    // GL_COPY_WRITE_BUFFER (glGetBufferSubData; on GLES, which lacks it, glMapBufferRange).
    std::vector<uint32_t> done;
    std::vector<uint8_t> px;
    const bool named = !es && ver >= 4.5;
    auto bufParam = reinterpret_cast<void (*)(unsigned, unsigned, int*)>(
        fn(named ? gl::k_glGetNamedBufferParameteriv : gl::k_glGetBufferParameteriv));
    auto bufData = reinterpret_cast<void (*)(unsigned, intptr_t, intptr_t, void*)>(
        fn(named ? gl::k_glGetNamedBufferSubData : gl::k_glGetBufferSubData));
    auto bindBuffer = reinterpret_cast<void (*)(unsigned, unsigned)>(fn(gl::k_glBindBuffer));
    auto mapRange = reinterpret_cast<void* (*)(unsigned, intptr_t, intptr_t, unsigned)>(
        fn(gl::k_glMapBufferRange));
    auto unmap = reinterpret_cast<unsigned char (*)(unsigned)>(fn(gl::k_glUnmapBuffer));
    const bool can_read =
        bufParam && (named || bindBuffer) && (es ? mapRange && unmap : bufData != nullptr);
    constexpr unsigned kCopyRead = 0x8F36, kCopyWrite = 0x8F37;
    const int copy_read_was = named ? 0 : realGetInteger(kCopyRead);    // its binding
    const int copy_write_was = named ? 0 : realGetInteger(kCopyWrite);  // its binding
    for (const auto& t : tfs) {
      for (uint32_t b : t.buffers) {
        if (!b || !can_read || std::find(done.begin(), done.end(), b) != done.end()) continue;
        done.push_back(b);
        int size = 0, mapped = 0;
        if (!named) bindBuffer(kCopyRead, b);
        const unsigned at = named ? b : kCopyRead;  // the buffer, or its target
        bufParam(at, 0x8764 /* BUFFER_SIZE */, &size);
        bufParam(at, 0x88BC /* BUFFER_MAPPED */, &mapped);
        if (size <= 0 || mapped) continue;  // (GL refuses to read a mapped buffer)
        px.resize(static_cast<size_t>(size));
        if (es) {
          void* p = mapRange(kCopyRead, 0, size, 0x0001 /* MAP_READ_BIT */);
          if (!p) continue;
          std::memcpy(px.data(), p, px.size());
          unmap(kCopyRead);
        } else {
          bufData(at, 0, size, px.data());
        }
        if (!named) rec(gl::k_glBindBuffer, {kCopyWrite, b});
        // glNamedBufferSubData(b, ...), else glBufferSubData(COPY_WRITE_BUFFER, ...): fields
        // i q q p.
        ByteWriter w(out);
        const size_t start = out.size();
        w.u16(named ? gl::k_glNamedBufferSubData : gl::k_glBufferSubData);
        w.u16(0);
        w.u32(0);
        w.u32(named ? b : kCopyWrite);
        w.u64(0);
        w.u64(static_cast<uint64_t>(size));
        w.u32(static_cast<uint32_t>(size));
        w.bytes(px);
        w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
      }
    }
    if (!named && !done.empty()) {
      bindBuffer(kCopyRead, static_cast<unsigned>(copy_read_was));
      rec(gl::k_glBindBuffer, {kCopyWrite, static_cast<uint32_t>(copy_write_was)});
    }
    // Active captures, begun again on the joiner: the paused ones first (a running one must
    // be the last, as no binding or program may change while it runs).
    size_t active = 0, written = 0;
    const journal::Journal::TransformFeedback* run = nullptr;
    for (const auto& t : tfs) {
      if (!t.active) continue;
      ++active;
      written += t.drawn;
      if (!t.paused) {
        run = &t;
        continue;
      }
      rec(gl::k_glBindTransformFeedback, {0x8E22, t.name});
      rec(gl::k_glUseProgram, {t.active_program});
      rec(gl::k_glBeginTransformFeedback, {t.primitive_mode});
      rec(gl::k_glPauseTransformFeedback, {});
    }
    rec(gl::k_glBindTransformFeedback, {0x8E22, static_cast<uint32_t>(tf_was)});
    rec(gl::k_glUseProgram, {static_cast<uint32_t>(prog_was)});
    if (run) rec(gl::k_glBeginTransformFeedback, {run->primitive_mode});
    if (running) {
      use(static_cast<unsigned>(prog_was));
      resumeTf();
    }
    if (written) {
      std::fprintf(stderr,
                   "glcave: journal: %zu transform feedback capture%s drawn into before the "
                   "cut and still active: the joining wall begins %s again at the buffers' "
                   "bound offsets (GL cannot set where an active capture writes), so what %s "
                   "captured before the cut is overwritten there and not counted by "
                   "glDrawTransformFeedback\n",
                   written, written == 1 ? " was" : "s were", written == 1 ? "it" : "them",
                   written == 1 ? "it" : "they");
    }
    return n + active;
  }

  // Render-target textures (journal.h) read back from the master's GL and appended as
  // uploads, with the unpack state they need set and restored around them: glGetTexImage on
  // desktop GL; on GLES (no glGetTexImage) RGBA8 textures through a framebuffer of the shim's
  // own and glReadPixels. Returns how many.
  size_t appendRenderTargets(journal::Journal& journal, std::vector<uint8_t>& out) {
    using GetString = const char* (*)(unsigned);
    auto str = reinterpret_cast<GetString>(realProc(gl::k_glGetString));
    const char* version = str ? str(0x1F02) : nullptr;
    if (version && std::strncmp(version, "OpenGL ES ", 10) == 0)
      return appendRenderTargetsGles(
          journal, out, std::atoi(version + 10),
          std::strchr(version + 10, '.') ? std::atoi(std::strchr(version + 10, '.') + 1) : 0);
    using GetTexImage = void (*)(unsigned, int, unsigned, unsigned, void*);
    using PixelStorei = void (*)(unsigned, int);
    using BindTexture = void (*)(unsigned, unsigned);
    auto get = reinterpret_cast<GetTexImage>(realProc(gl::k_glGetTexImage));
    auto store = reinterpret_cast<PixelStorei>(realProc(gl::k_glPixelStorei));
    auto bindTex = reinterpret_cast<BindTexture>(realProc(gl::k_glBindTexture));
    auto targets = journal.renderTargets();
    if (!get || !store || !bindTex || targets.empty()) return 0;
    auto geti = realGetInteger;
    if (geti(gl::kPixelUnpackBufferBinding) != 0 || geti(0x88ED /* PACK_BUFFER_BINDING */) != 0)
      return 0;
    auto rec = [&out](uint16_t id, std::initializer_list<uint32_t> fields,
                      std::span<const uint8_t> data = {},
                      bool with_data = false) { appendRecord(out, id, fields, data, with_data); };
    const uint32_t unpack[] = {gl::kUnpackAlignment,     gl::kUnpackRowLength,
                               gl::kUnpackSkipPixels,    gl::kUnpackSkipRows,
                               0x806D /* SKIP_IMAGES */, 0x806E /* IMAGE_HEIGHT */};
    const uint32_t pack[] = {0x0D05, 0x0D02, 0x0D04, 0x0D03,  // PACK_ALIGNMENT, ROW_LENGTH...
                             0x806B, 0x806C};                 // PACK_SKIP_IMAGES, IMAGE_HEIGHT
    constexpr int kStores = 6;
    int saved_pack[kStores], saved_unpack[kStores];
    for (int i = 0; i < kStores; ++i) {
      saved_pack[i] = geti(pack[i]);
      saved_unpack[i] = geti(unpack[i]);
      store(pack[i], i == 0 ? 1 : 0);
      rec(gl::k_glPixelStorei, {unpack[i], static_cast<uint32_t>(i == 0 ? 1 : 0)});
    }
    size_t n = 0;
    std::vector<uint8_t> px;
    RbScratch scratch;
    for (const auto& t : targets) {
      if (t.target == 0x8D41 /* RENDERBUFFER */ || t.target == 0x9100 /* 2D_MULTISAMPLE */)
        n += appendRenderbufferTarget(t, 0, scratch, rec, px);
      else if (t.target == 0x9102) {  // 2D_MULTISAMPLE_ARRAY: layer by layer
        size_t layers = 0;
        for (uint32_t l = 0; l < std::min(t.depth, 2048u); ++l)
          layers += appendRenderbufferTarget(t, static_cast<int>(l), scratch, rec, px);
        n += layers == t.depth ? 1 : 0;
      } else
        n += appendTextureTarget(t, rec, px);
    }
    finishRenderbufferTargets(scratch, rec);
    for (int i = 0; i < kStores; ++i) {
      store(pack[i], saved_pack[i]);
      rec(gl::k_glPixelStorei, {unpack[i], static_cast<uint32_t>(saved_unpack[i])});
    }
    return n;
  }

  // One render-target texture (desktop GL): every level that exists on the master (up to
  // t.levels), each cube face, each array layer or 3D slice, read with glGetTexImage (a
  // compressed one, format 0, with glGetCompressedTexImage and appended as
  // glCompressedTexSubImage2D/3D) and
  // appended as glTexSubImage1D (1D), glTexSubImage2D (2D, rectangle, cube faces, 1D array)
  // or glTexSubImage3D (2D array,
  // 3D, cube-map array: every layer of the level at once), bound and unbound around them.
  template <class Rec>
  size_t appendTextureTarget(const journal::Journal::RenderTarget& t, Rec& rec,
                             std::vector<uint8_t>& px) {
    using GetTexImage = void (*)(unsigned, int, unsigned, unsigned, void*);
    using BindTexture = void (*)(unsigned, unsigned);
    using LevelParam = void (*)(unsigned, int, unsigned, int*);
    auto getImage = reinterpret_cast<GetTexImage>(realProc(gl::k_glGetTexImage));
    auto bindTex = reinterpret_cast<BindTexture>(realProc(gl::k_glBindTexture));
    auto levelParam = reinterpret_cast<LevelParam>(realProc(gl::k_glGetTexLevelParameteriv));
    if (!getImage || !bindTex || !levelParam) return 0;
    uint32_t binding = 0;
    switch (t.target) {
      case 0x0DE1:
        binding = 0x8069;
        break;  // TEXTURE_2D
      case 0x84F5:
        binding = 0x84F6;
        break;  // RECTANGLE
      case 0x8513:
        binding = 0x8514;
        break;  // CUBE_MAP
      case 0x8C1A:
        binding = 0x8C1D;
        break;  // 2D_ARRAY
      case 0x806F:
        binding = 0x806A;
        break;  // 3D
      case 0x9009:
        binding = 0x900A;
        break;  // CUBE_MAP_ARRAY
      case 0x0DE0:
        binding = 0x8068;
        break;  // 1D
      case 0x8C18:
        binding = 0x8C1C;
        break;  // 1D_ARRAY (its layers are the rows of a 2D image)
      default:
        return 0;
    }
    const bool layered = t.target == 0x8C1A || t.target == 0x806F || t.target == 0x9009;
    const int images = t.target == 0x8513 ? 6 : 1;
    int was = realGetInteger(binding);
    bindTex(t.target, t.name);
    rec(gl::k_glBindTexture, {t.target, t.name});
    int base_ifmt = -1;
    size_t uploads = 0;
    for (uint32_t level = 0; level < std::min(t.levels, 16u); ++level) {
      for (int face = 0; face < images; ++face) {
        const uint32_t image = images == 6 ? 0x8515u + static_cast<uint32_t>(face) : t.target;
        int w = 0, h = 0, d = 1, ifmt = 0;
        const int l = static_cast<int>(level);
        levelParam(image, l, 0x1000 /* WIDTH */, &w);
        levelParam(image, l, 0x1001 /* HEIGHT */, &h);
        if (layered) levelParam(image, l, 0x8071 /* DEPTH */, &d);
        levelParam(image, l, 0x1003 /* INTERNAL_FORMAT */, &ifmt);
        if (level == 0 && face == 0) base_ifmt = ifmt;
        // A level that is not there, or one in another format than level 0 (t.format and
        // t.type are level 0's): not read back.
        if (w <= 0 || h <= 0 || d <= 0 || ifmt != base_ifmt) continue;
        const auto uw = static_cast<uint32_t>(w), uh = static_cast<uint32_t>(h),
                   ud = static_cast<uint32_t>(d);
        if (t.format == 0 && t.type == 0) {  // compressed: read and uploaded as it is stored
          using GetCompressed = void (*)(unsigned, int, void*);
          auto getCompressed =
              reinterpret_cast<GetCompressed>(realProc(gl::k_glGetCompressedTexImage));
          int size = 0;
          levelParam(image, l, 0x86A0 /* TEXTURE_COMPRESSED_IMAGE_SIZE */, &size);
          if (!getCompressed || size <= 0 || size > (256 << 20)) continue;
          px.assign(static_cast<size_t>(size), 0);
          getCompressed(image, l, px.data());
          const auto fmt = static_cast<uint32_t>(ifmt), bytes = static_cast<uint32_t>(size);
          if (layered)
            rec(gl::k_glCompressedTexSubImage3D, {image, level, 0, 0, 0, uw, uh, ud, fmt, bytes},
                px, true);
          else
            rec(gl::k_glCompressedTexSubImage2D, {image, level, 0, 0, uw, uh, fmt, bytes}, px,
                true);
          ++uploads;
          continue;
        }
        gl::UnpackState s;
        s.alignment = 1;
        size_t bytes = gl::unpackedBytes(s, t.format, t.type, w, h, d, layered);
        if (bytes == 0 || bytes > (size_t{256} << 20)) continue;
        px.assign(bytes, 0);
        getImage(image, l, t.format, t.type, px.data());
        if (layered)
          rec(gl::k_glTexSubImage3D, {image, level, 0, 0, 0, uw, uh, ud, t.format, t.type}, px,
              true);
        else if (t.target == 0x0DE0)  // 1D (height 1)
          rec(gl::k_glTexSubImage1D, {image, level, 0, uw, t.format, t.type}, px, true);
        else
          rec(gl::k_glTexSubImage2D, {image, level, 0, 0, uw, uh, t.format, t.type}, px, true);
        ++uploads;
      }
    }
    bindTex(t.target, static_cast<unsigned>(was));
    rec(gl::k_glBindTexture, {t.target, static_cast<uint32_t>(was)});
    return uploads ? 1 : 0;
  }

  // Names the renderbuffer read-back borrows, made on the master (so the slave's name map has
  // none of them in use) and deleted on both sides once every renderbuffer is done.
  struct RbScratch {
    unsigned fb[2] = {0, 0};  // read, draw
    unsigned tex = 0;         // the slave's upload texture
    unsigned rb = 0;          // the master's single-sample resolve target (multisampled ones)
    bool made = false, failed = false, announced = false;
  };
  // One renderbuffer, 2D multisample texture or layer `layer` of a 2D multisample array
  // (colour, depth, stencil or depth-stencil): on the master, attached to a framebuffer of
  // the shim's own (a multisampled one resolved first by glBlitFramebuffer into a
  // single-sample renderbuffer of its format) and read with glReadPixels; on the slave,
  // uploaded into a texture of that format and blitted into it through two framebuffers (a
  // multisampled one gets each pixel's resolved value in all its samples). Every binding
  // touched is put back on both sides, scissor test and sRGB writes (which a blit obeys) off
  // around the blits.
  template <class Rec>
  size_t appendRenderbufferTarget(const journal::Journal::RenderTarget& t, int layer, RbScratch& sc,
                                  Rec& rec, std::vector<uint8_t>& px) {
    using Gen = void (*)(int, unsigned*);
    using Bind = void (*)(unsigned, unsigned);
    using FbRb = void (*)(unsigned, unsigned, unsigned, unsigned);
    using FbTex = void (*)(unsigned, unsigned, unsigned, unsigned, int);
    using FbLayer = void (*)(unsigned, unsigned, unsigned, int, int);
    using RbStorage = void (*)(unsigned, unsigned, int, int);
    using Blit = void (*)(int, int, int, int, int, int, int, int, unsigned, unsigned);
    using Status = unsigned (*)(unsigned);
    using ReadPixels = void (*)(int, int, int, int, unsigned, unsigned, void*);
    using Cap = void (*)(unsigned);
    using Buf = void (*)(unsigned);
    auto genFb = reinterpret_cast<Gen>(realProc(gl::k_glGenFramebuffers));
    auto genTex = reinterpret_cast<Gen>(realProc(gl::k_glGenTextures));
    auto genRb = reinterpret_cast<Gen>(realProc(gl::k_glGenRenderbuffers));
    auto bindFb = reinterpret_cast<Bind>(realProc(gl::k_glBindFramebuffer));
    auto bindRb = reinterpret_cast<Bind>(realProc(gl::k_glBindRenderbuffer));
    auto fbRb = reinterpret_cast<FbRb>(realProc(gl::k_glFramebufferRenderbuffer));
    auto fbTex = reinterpret_cast<FbTex>(realProc(gl::k_glFramebufferTexture2D));
    auto fbLayer = reinterpret_cast<FbLayer>(realProc(gl::k_glFramebufferTextureLayer));
    auto storage = reinterpret_cast<RbStorage>(realProc(gl::k_glRenderbufferStorage));
    auto blit = reinterpret_cast<Blit>(realProc(gl::k_glBlitFramebuffer));
    auto status = reinterpret_cast<Status>(realProc(gl::k_glCheckFramebufferStatus));
    auto read = reinterpret_cast<ReadPixels>(realProc(gl::k_glReadPixels));
    auto enable = reinterpret_cast<Cap>(realProc(gl::k_glEnable));
    auto disable = reinterpret_cast<Cap>(realProc(gl::k_glDisable));
    auto readBuffer = reinterpret_cast<Buf>(realProc(gl::k_glReadBuffer));
    auto drawBuffer = reinterpret_cast<Buf>(realProc(gl::k_glDrawBuffer));
    if (!genFb || !genTex || !genRb || !bindFb || !bindRb || !fbRb || !fbTex || !storage || !blit ||
        !status || !read || !enable || !disable || !readBuffer || !drawBuffer || !fbLayer ||
        sc.failed)
      return 0;
    if (!sc.made) {
      genFb(2, sc.fb);
      genTex(1, &sc.tex);
      genRb(1, &sc.rb);
      sc.made = true;
      if (!sc.fb[0] || !sc.fb[1] || !sc.tex || !sc.rb) return sc.failed = true, 0;
    }
    constexpr uint32_t kRead = 0x8CA8, kDraw = 0x8CA9, kRenderbuffer = 0x8D41, kTex2D = 0x0DE1,
                       kScissor = 0x0C11, kSrgb = 0x8DB9, kNearest = 0x2600;
    const bool depth = t.format == 0x1902, depth_stencil = t.format == 0x84F9,
               stencil = t.format == 0x1901;
    const uint32_t attachment = depth           ? 0x8D00u
                                : depth_stencil ? 0x821Au
                                : stencil       ? 0x8D20u
                                                : 0x8CE0u;
    const uint32_t mask = depth ? 0x100u : depth_stencil ? 0x500u : stencil ? 0x400u : 0x4000u;
    const bool ms_texture = t.target == 0x9100, ms_array = t.target == 0x9102;
    // Attaches (name) or detaches (0) the target itself (its layer `layer`) at framebuffer
    // target `fb`.
    auto attachTarget = [&](uint32_t fb, uint32_t name) {
      if (ms_array)
        fbLayer(fb, attachment, name, 0, name ? layer : 0);
      else if (ms_texture)
        fbTex(fb, attachment, t.target, name, 0);
      else
        fbRb(fb, attachment, kRenderbuffer, name);
    };
    gl::UnpackState us;
    us.alignment = 1;
    const size_t bytes = gl::unpackedBytes(us, t.format, t.type, t.width, t.height, 1, false);
    if (bytes == 0 || bytes > (size_t{256} << 20)) return 0;
    const int w = static_cast<int>(t.width), h = static_cast<int>(t.height);
    const int was_read = realGetInteger(0x8CAA), was_draw = realGetInteger(0x8CA6),
              was_rb = realGetInteger(0x8CA7), was_tex = realGetInteger(0x8069);
    const bool scissor = realGetInteger(kScissor) != 0, srgb = realGetInteger(kSrgb) != 0;
    // The master: read it (through a resolve when multisampled).
    if (scissor) disable(kScissor);
    if (srgb) disable(kSrgb);
    // The scratch framebuffers serve colour and depth ones in turn: their read and draw
    // buffers are set each time (none for depth and stencil).
    const uint32_t buffer = depth || depth_stencil || stencil ? 0u : 0x8CE0u;
    bindFb(kRead, sc.fb[0]);
    attachTarget(kRead, t.name);
    readBuffer(buffer);
    bool ok = status(kRead) == 0x8CD5, resolved = false;
    if (ok && t.samples > 0) {
      bindRb(kRenderbuffer, sc.rb);
      storage(kRenderbuffer, t.internal_format, w, h);
      bindFb(kDraw, sc.fb[1]);
      fbRb(kDraw, attachment, kRenderbuffer, sc.rb);
      drawBuffer(buffer);
      ok = status(kDraw) == 0x8CD5;
      if (ok) blit(0, 0, w, h, 0, 0, w, h, mask, kNearest);
      fbRb(kDraw, attachment, kRenderbuffer, 0);
      attachTarget(kRead, 0);
      bindFb(kRead, sc.fb[1]);
      fbRb(kRead, attachment, kRenderbuffer, sc.rb);
      readBuffer(buffer);
      resolved = true;
    }
    if (ok) {
      px.assign(bytes, 0);
      read(0, 0, w, h, t.format, t.type, px.data());
    }
    if (resolved)
      fbRb(kRead, attachment, kRenderbuffer, 0);
    else
      attachTarget(kRead, 0);
    bindFb(kRead, static_cast<unsigned>(was_read));
    bindFb(kDraw, static_cast<unsigned>(was_draw));
    bindRb(kRenderbuffer, static_cast<unsigned>(was_rb));
    if (scissor) enable(kScissor);
    if (srgb) enable(kSrgb);
    if (!ok) return 0;
    // The slave: upload, blit, put back.
    const auto u = [](int x) { return static_cast<uint32_t>(x); };
    if (!sc.announced) {
      uint8_t fbs[8], tex[4];
      std::memcpy(fbs, sc.fb, 8);
      std::memcpy(tex, &sc.tex, 4);
      rec(gl::k_glGenFramebuffers, {2}, fbs, true);
      rec(gl::k_glGenTextures, {1}, tex, true);
      sc.announced = true;
    }
    rec(gl::k_glBindTexture, {kTex2D, sc.tex});
    // (Stencil ones of any size through a STENCIL_INDEX8 texture: the only stencil texture.)
    rec(gl::k_glTexImage2D,
        {kTex2D, 0, stencil ? 0x8D48u : t.internal_format, t.width, t.height, 0, t.format, t.type},
        px, true);
    rec(gl::k_glBindFramebuffer, {kRead, sc.fb[0]});
    rec(gl::k_glFramebufferTexture2D, {kRead, attachment, kTex2D, sc.tex, 0});
    rec(gl::k_glBindFramebuffer, {kDraw, sc.fb[1]});
    if (ms_array)
      rec(gl::k_glFramebufferTextureLayer, {kDraw, attachment, t.name, 0, u(layer)});
    else if (ms_texture)
      rec(gl::k_glFramebufferTexture2D, {kDraw, attachment, t.target, t.name, 0});
    else
      rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRenderbuffer, t.name});
    rec(gl::k_glReadBuffer, {buffer});
    rec(gl::k_glDrawBuffer, {buffer});
    if (scissor) rec(gl::k_glDisable, {kScissor});
    if (srgb) rec(gl::k_glDisable, {kSrgb});
    rec(gl::k_glBlitFramebuffer,
        {0, 0, t.width, t.height, 0, 0, t.width, t.height, mask, kNearest});
    if (scissor) rec(gl::k_glEnable, {kScissor});
    if (srgb) rec(gl::k_glEnable, {kSrgb});
    if (ms_array)
      rec(gl::k_glFramebufferTextureLayer, {kDraw, attachment, 0, 0, 0});
    else if (ms_texture)
      rec(gl::k_glFramebufferTexture2D, {kDraw, attachment, t.target, 0, 0});
    else
      rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRenderbuffer, 0});
    rec(gl::k_glFramebufferTexture2D, {kRead, attachment, kTex2D, 0, 0});
    rec(gl::k_glBindFramebuffer, {kRead, u(was_read)});
    rec(gl::k_glBindFramebuffer, {kDraw, u(was_draw)});
    rec(gl::k_glBindTexture, {kTex2D, u(was_tex)});
    return 1;
  }
  template <class Rec>
  void finishRenderbufferTargets(RbScratch& sc, Rec& rec) {
    if (!sc.made) return;
    using Del = void (*)(int, const unsigned*);
    auto delFb = reinterpret_cast<Del>(realProc(gl::k_glDeleteFramebuffers));
    auto delTex = reinterpret_cast<Del>(realProc(gl::k_glDeleteTextures));
    auto delRb = reinterpret_cast<Del>(realProc(gl::k_glDeleteRenderbuffers));
    if (sc.announced) {
      uint8_t fbs[8], tex[4];
      std::memcpy(fbs, sc.fb, 8);
      std::memcpy(tex, &sc.tex, 4);
      rec(gl::k_glDeleteFramebuffers, {2}, fbs, true);
      rec(gl::k_glDeleteTextures, {1}, tex, true);
    }
    if (delFb) delFb(2, sc.fb);
    if (delTex) delTex(1, &sc.tex);
    if (delRb) delRb(1, &sc.rb);
  }

  // The slave's side of a multisampled renderbuffer or 2D multisample texture on GLES, which
  // cannot blit into one (GLES 3.1 shaders): its resolved pixels, uploaded into the
  // read-back texture bound at the active unit, are drawn into it by a full-screen triangle
  // of texelFetch, which writes every sample of a pixel alike: colour through the fragment
  // output (float, int or uint), depth through gl_FragDepth, stencil one bit a pass (cleared,
  // then each pass setting bit b where the texel has it, its program discarding elsewhere).
  // Programs and a vertex array of its own (names the master's GL never gives: the slave
  // maps them), made once, deleted by finish; every piece of state the draws depend on is
  // set and put back to the master's value (blend and colour masks as a whole, not per draw
  // buffer).
  struct GlesMsFill {
    static constexpr uint32_t kVs = 0xFFFFFF20u, kFs = 0xFFFFFF21u, kProgram = 0xFFFFFF31u,
                              kVao = 0xFFFFFF2Fu;
    // kStencil + b (b < 8): discards where the texel's stencil bit b is clear; kStencil + 8
    // discards nothing.
    enum Kind { kFloat, kInt, kUInt, kDepth, kStencil, kKinds = kStencil + 9 };
    bool made[kKinds] = {};
    bool vs_made = false;
    // The master's stencil func, ref, value mask, fail, depth fail, pass and write mask, front
    // and back, taken by captureStencil while a framebuffer with 8 stencil bits is the draw
    // framebuffer (GL answers the reference clamped to the draw framebuffer's stencil bits).
    int sf[7] = {}, sb[7] = {};
    void captureStencil() {
      const uint32_t front[] = {0x0B92, 0x0B97, 0x0B93, 0x0B94, 0x0B95, 0x0B96, 0x0B98},
                     back[] = {0x8800, 0x8CA3, 0x8CA4, 0x8801, 0x8802, 0x8803, 0x8CA5};
      for (int i = 0; i < 7; ++i) sf[i] = realGetInteger(front[i]), sb[i] = realGetInteger(back[i]);
    }

    static void boolRecord(std::vector<uint8_t>& out, uint16_t id,
                           std::initializer_list<int> values) {
      ByteWriter w(out);
      const size_t start = out.size();
      w.u16(id);
      w.u16(0);
      w.u32(0);
      for (int v : values) w.u8(v ? 1 : 0);
      w.patchU32(start + 4, static_cast<uint32_t>(out.size() - start - 8));
    }
    static std::vector<uint8_t> word(uint32_t v) {
      std::vector<uint8_t> b(4);
      std::memcpy(b.data(), &v, 4);
      return b;
    }
    template <class Rec>
    void shader(Rec& rec, uint32_t name, uint32_t type, const std::string& src) {
      rec(gl::k_glCreateShader, {type, name});
      rec(gl::k_glShaderSource, {name, 1},
          std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(src.data()), src.size()), true);
      rec(gl::k_glCompileShader, {name});
    }
    template <class Rec>
    uint32_t program(Rec& rec, Kind kind, int unit) {
      const uint32_t pg = kProgram + kind;
      if (made[kind]) return pg;
      if (!vs_made) {
        shader(rec, kVs, 0x8B31,
               "#version 310 es\n"
               "void main() { int v = gl_VertexID % 3;\n"
               "  gl_Position = vec4(v == 1 ? 3.0 : -1.0, v == 2 ? 3.0 : -1.0, 0.0, 1.0); }\n");
        rec(gl::k_glGenVertexArrays, {1}, word(kVao), true);
        vs_made = true;
      }
      static const char* const sampler[kStencil + 1] = {"sampler2D", "isampler2D", "usampler2D",
                                                        "sampler2D", "usampler2D"};
      static const char* const body[kStencil] = {
          "layout(location = 0) out highp vec4 o;\nvoid main() { o = texelFetch(t, p(), 0); }\n",
          "layout(location = 0) out highp ivec4 o;\nvoid main() { o = texelFetch(t, p(), 0); }\n",
          "layout(location = 0) out highp uvec4 o;\nvoid main() { o = texelFetch(t, p(), 0); }\n",
          "void main() { gl_FragDepth = texelFetch(t, p(), 0).r; }\n"};
      const int bit = kind - kStencil;
      const std::string fs = std::string("#version 310 es\nprecision highp float;\n") +
                             "layout(binding = " + std::to_string(unit) + ") uniform highp " +
                             sampler[std::min<int>(kind, kStencil)] +
                             " t;\nivec2 p() { return ivec2(gl_FragCoord.xy); }\n" +
                             (kind < kStencil ? std::string(body[kind])
                              : bit < 8       ? "void main() { if (((texelFetch(t, p(), 0).r >> " +
                                              std::to_string(bit) + "u) & 1u) == 0u) discard; }\n"
                                        : std::string("void main() {}\n"));
      shader(rec, kFs + kind, 0x8B30, fs);
      rec(gl::k_glCreateProgram, {pg});
      rec(gl::k_glAttachShader, {pg, kVs});
      rec(gl::k_glAttachShader, {pg, kFs + kind});
      rec(gl::k_glLinkProgram, {pg});
      made[kind] = true;
      return pg;
    }
    // Draws target t's pixels, uploaded into the texture bound at the active unit's 2D
    // target, into t at `attachment` of the slave's framebuffer `fb` (bound as the draw
    // framebuffer; the caller puts the framebuffer and texture bindings back).
    template <class Rec>
    void draw(const journal::Journal::RenderTarget& t, uint32_t attachment, uint32_t fb, Rec& rec,
              std::vector<uint8_t>& out) {
      using IsEnabled = unsigned char (*)(unsigned);
      using GetIntegerv = void (*)(unsigned, int*);
      auto isEnabled = reinterpret_cast<IsEnabled>(realProc(gl::k_glIsEnabled));
      auto getv = reinterpret_cast<GetIntegerv>(realProc(gl::k_glGetIntegerv));
      if (!isEnabled || !getv) return;
      auto geti = realGetInteger;
      const auto u = [](int x) { return static_cast<uint32_t>(x); };
      constexpr uint32_t kTex2D = 0x0DE1, kDraw = 0x8CA9, kRb = 0x8D41, kDepthTest = 0x0B71,
                         kStencilTest = 0x0B90;
      const int unit = geti(0x84E0 /* ACTIVE_TEXTURE */) - 0x84C0;
      const bool depth = t.format == 0x1902, depth_stencil = t.format == 0x84F9,
                 stencil = t.format == 0x1901;
      const bool integer =
          t.format == 0x8D94 || t.format == 0x8228 || t.format == 0x8D98 || t.format == 0x8D99;
      const bool sint = t.type == 0x1400 || t.type == 0x1402 || t.type == 0x1404;
      // The master's state the draws change.
      const uint32_t caps[] = {0x0C11, 0x0BE2, 0x0B44, 0x0BD0,     0x809E,      0x80A0,
                               0x8E51, 0x8C89, 0x8037, kDepthTest, kStencilTest};
      bool on[std::size(caps)];
      for (size_t i = 0; i < std::size(caps); ++i) on[i] = isEnabled(caps[i]) != 0;
      int viewport[4] = {}, colour_mask[4] = {};
      getv(0x0BA2, viewport);
      getv(0x0C23, colour_mask);
      const int depth_mask = geti(0x0B72), depth_func = geti(0x0B74);
      const int sampler = geti(0x8919), prog = geti(0x8B8D), vao = geti(0x85B5);
      // The slave: texture, framebuffer, state.
      rec(gl::k_glTexParameteri, {kTex2D, 0x2801 /* MIN_FILTER */, 0x2600 /* NEAREST */});
      rec(gl::k_glTexParameteri, {kTex2D, 0x2800 /* MAG_FILTER */, 0x2600});
      if (sampler) rec(gl::k_glBindSampler, {u(unit), 0});
      rec(gl::k_glBindFramebuffer, {kDraw, fb});
      if (t.target == kRb)
        rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRb, t.name});
      else
        rec(gl::k_glFramebufferTexture2D, {kDraw, attachment, t.target, t.name, 0});
      for (size_t i = 0; i < std::size(caps); ++i)
        if (on[i]) rec(gl::k_glDisable, {caps[i]});
      // (The programs first: the first makes the vertex array too.)
      const Kind colour_kind = integer ? (sint ? kInt : kUInt) : kFloat;
      if (!depth && !depth_stencil && !stencil) program(rec, colour_kind, unit);
      if (depth || depth_stencil) program(rec, kDepth, unit);
      if (stencil || depth_stencil)
        for (int b = 0; b <= 8; ++b) program(rec, static_cast<Kind>(kStencil + b), unit);
      rec(gl::k_glViewport, {0, 0, t.width, t.height});
      rec(gl::k_glBindVertexArray, {kVao});
      if (!depth && !depth_stencil && !stencil) {
        const uint32_t pg = program(rec, colour_kind, unit);
        rec(gl::k_glUseProgram, {pg});
        boolRecord(out, gl::k_glColorMask, {1, 1, 1, 1});
        rec(gl::k_glDrawArrays, {0x0004 /* TRIANGLES */, 0, 3});
      } else {
        boolRecord(out, gl::k_glColorMask, {0, 0, 0, 0});
      }
      if (depth || depth_stencil) {
        rec(gl::k_glUseProgram, {program(rec, kDepth, unit)});
        rec(gl::k_glEnable, {kDepthTest});
        rec(gl::k_glDepthFunc, {0x0207 /* ALWAYS */});
        boolRecord(out, gl::k_glDepthMask, {1});
        rec(gl::k_glDrawArrays, {0x0004, 0, 3});
        rec(gl::k_glDisable, {kDepthTest});
      }
      if (stencil || depth_stencil) {
        // Cleared (nothing discarded, 0 written), then each bit set where the texel has it.
        constexpr uint32_t kMode = 0x90EA /* DEPTH_STENCIL_TEXTURE_MODE */, kBoth = 0x0408;
        if (depth_stencil) rec(gl::k_glTexParameteri, {kTex2D, kMode, 0x1901 /* STENCIL_INDEX */});
        rec(gl::k_glEnable, {kStencilTest});
        rec(gl::k_glStencilOpSeparate, {kBoth, 0x1E01, 0x1E01, 0x1E01});  // REPLACE
        rec(gl::k_glStencilFuncSeparate, {kBoth, 0x0207 /* ALWAYS */, 0, 0xFF});
        rec(gl::k_glStencilMaskSeparate, {kBoth, 0xFF});
        rec(gl::k_glUseProgram, {kProgram + kStencil + 8});
        rec(gl::k_glDrawArrays, {0x0004, 0, 3});
        rec(gl::k_glStencilFuncSeparate, {kBoth, 0x0207, 0xFF, 0xFF});
        for (uint32_t b = 0; b < 8; ++b) {
          rec(gl::k_glStencilMaskSeparate, {kBoth, 1u << b});
          rec(gl::k_glUseProgram, {kProgram + kStencil + b});
          rec(gl::k_glDrawArrays, {0x0004, 0, 3});
        }
        rec(gl::k_glDisable, {kStencilTest});
        if (depth_stencil)
          rec(gl::k_glTexParameteri, {kTex2D, kMode, 0x1902 /* DEPTH_COMPONENT */});
      }
      // Put back.
      if (t.target == kRb)
        rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRb, 0});
      else
        rec(gl::k_glFramebufferTexture2D, {kDraw, attachment, t.target, 0, 0});
      rec(gl::k_glViewport, {u(viewport[0]), u(viewport[1]), u(viewport[2]), u(viewport[3])});
      boolRecord(out, gl::k_glColorMask,
                 {colour_mask[0], colour_mask[1], colour_mask[2], colour_mask[3]});
      boolRecord(out, gl::k_glDepthMask, {depth_mask});
      rec(gl::k_glDepthFunc, {u(depth_func)});
      if (stencil || depth_stencil) {  // (the stencil state is touched by stencil ones only)
        rec(gl::k_glStencilFuncSeparate, {0x0404 /* FRONT */, u(sf[0]), u(sf[1]), u(sf[2])});
        rec(gl::k_glStencilOpSeparate, {0x0404, u(sf[3]), u(sf[4]), u(sf[5])});
        rec(gl::k_glStencilMaskSeparate, {0x0404, u(sf[6])});
        rec(gl::k_glStencilFuncSeparate, {0x0405 /* BACK */, u(sb[0]), u(sb[1]), u(sb[2])});
        rec(gl::k_glStencilOpSeparate, {0x0405, u(sb[3]), u(sb[4]), u(sb[5])});
        rec(gl::k_glStencilMaskSeparate, {0x0405, u(sb[6])});
      }
      for (size_t i = 0; i < std::size(caps); ++i)
        if (caps[i] == kDepthTest || caps[i] == kStencilTest || on[i])
          rec(on[i] ? gl::k_glEnable : gl::k_glDisable, {caps[i]});
      rec(gl::k_glUseProgram, {u(prog)});
      rec(gl::k_glBindVertexArray, {u(vao)});
      if (sampler) rec(gl::k_glBindSampler, {u(unit), u(sampler)});
    }
    template <class Rec>
    void finish(Rec& rec, std::vector<uint8_t>&) {
      for (int k = 0; k < kKinds; ++k) {
        if (!made[k]) continue;
        rec(gl::k_glDeleteProgram, {kProgram + static_cast<uint32_t>(k)});
        rec(gl::k_glDeleteShader, {kFs + static_cast<uint32_t>(k)});
      }
      if (vs_made) {
        rec(gl::k_glDeleteShader, {kVs});
        rec(gl::k_glDeleteVertexArrays, {1}, word(kVao), true);
      }
    }
  };

  // GLES (no glGetTexImage): 2D and cube-map textures, (GLES 3, or GLES 2 with
  // GL_OES_fbo_render_mipmap) every level of them and (GLES 3) 2D array, 3D and cube-map
  // array textures layer by layer, and (GLES 3) renderbuffers and 2D multisample textures
  // attached to a framebuffer of the shim's own and read with glReadPixels: colour ones in a
  // format GL reads, converted into their transfer format when it is not one
  // (Journal::glesReadFormat: RGB8 read as RGBA), depth, depth-stencil and stencil ones with
  // GL_NV_read_depth / _depth_stencil / _stencil. A texture is uploaded with
  // glTexSubImage2D; a single-sample renderbuffer through a texture of its format blitted
  // into it, as on desktop GL; a multisampled one (GLES 3.1, 3.2 for stencil ones) is
  // resolved into a renderbuffer of the master's own before the read, and drawn into on the
  // slave (GlesMsFill).
  size_t appendRenderTargetsGles(journal::Journal& journal, std::vector<uint8_t>& out, int major,
                                 int minor) {
    using PixelStorei = void (*)(unsigned, int);
    using BindTexture = void (*)(unsigned, unsigned);
    using GenFb = void (*)(int, unsigned*);
    using BindFb = void (*)(unsigned, unsigned);
    using FbTex = void (*)(unsigned, unsigned, unsigned, unsigned, int);
    using FbRb = void (*)(unsigned, unsigned, unsigned, unsigned);
    using FbStatus = unsigned (*)(unsigned);
    using ReadPixels = void (*)(int, int, int, int, unsigned, unsigned, void*);
    using GetStringi = const char* (*)(unsigned, unsigned);
    using GetString = const char* (*)(unsigned);
    auto store = reinterpret_cast<PixelStorei>(realProc(gl::k_glPixelStorei));
    auto bindTex = reinterpret_cast<BindTexture>(realProc(gl::k_glBindTexture));
    auto gen = reinterpret_cast<GenFb>(realProc(gl::k_glGenFramebuffers));
    auto del = reinterpret_cast<GenFb>(realProc(gl::k_glDeleteFramebuffers));
    auto bindFb = reinterpret_cast<BindFb>(realProc(gl::k_glBindFramebuffer));
    auto attach = reinterpret_cast<FbTex>(realProc(gl::k_glFramebufferTexture2D));
    auto attachRb = reinterpret_cast<FbRb>(realProc(gl::k_glFramebufferRenderbuffer));
    using FbLayer = void (*)(unsigned, unsigned, unsigned, int, int);
    auto fbLayer = reinterpret_cast<FbLayer>(realProc(gl::k_glFramebufferTextureLayer));
    auto status = reinterpret_cast<FbStatus>(realProc(gl::k_glCheckFramebufferStatus));
    auto read = reinterpret_cast<ReadPixels>(realProc(gl::k_glReadPixels));
    using GenRb = void (*)(int, unsigned*);
    using BindRb = void (*)(unsigned, unsigned);
    using RbStorage = void (*)(unsigned, unsigned, int, int);
    using Blit = void (*)(int, int, int, int, int, int, int, int, unsigned, unsigned);
    using Cap = void (*)(unsigned);
    auto genRb = reinterpret_cast<GenRb>(realProc(gl::k_glGenRenderbuffers));
    auto bindRb = reinterpret_cast<BindRb>(realProc(gl::k_glBindRenderbuffer));
    auto rbStorage = reinterpret_cast<RbStorage>(realProc(gl::k_glRenderbufferStorage));
    auto blit = reinterpret_cast<Blit>(realProc(gl::k_glBlitFramebuffer));
    auto enableCap = reinterpret_cast<Cap>(realProc(gl::k_glEnable));
    auto disableCap = reinterpret_cast<Cap>(realProc(gl::k_glDisable));
    auto targets = journal.renderTargets();
    if (!store || !bindTex || !gen || !del || !bindFb || !attach || !attachRb || !status || !read ||
        !enableCap || !disableCap || targets.empty())
      return 0;
    auto geti = realGetInteger;
    if (major >= 3 && (geti(gl::kPixelUnpackBufferBinding) != 0 || geti(0x88ED) != 0)) return 0;
    // Which of GL_NV_read_depth, _depth_stencil, _stencil the context has, and (GLES 2)
    // GL_OES_fbo_render_mipmap, which attaches levels past 0.
    bool read_depth = false, read_depth_stencil = false, read_stencil = false,
         render_mipmap = major >= 3;
    auto note = [&](const char* e) {
      if (!e) return;
      render_mipmap = render_mipmap || std::strcmp(e, "GL_OES_fbo_render_mipmap") == 0;
      read_depth = read_depth || std::strcmp(e, "GL_NV_read_depth") == 0;
      read_depth_stencil = read_depth_stencil || std::strcmp(e, "GL_NV_read_depth_stencil") == 0;
      read_stencil = read_stencil || std::strcmp(e, "GL_NV_read_stencil") == 0;
    };
    if (auto stri = reinterpret_cast<GetStringi>(realProc(gl::k_glGetStringi));
        stri && major >= 3) {
      const int n = geti(0x821D /* NUM_EXTENSIONS */);
      for (int i = 0; i < n && i < 4096; ++i) note(stri(0x1F03, static_cast<unsigned>(i)));
    } else if (auto str = reinterpret_cast<GetString>(realProc(gl::k_glGetString))) {
      const char* all = str(0x1F03);
      std::string list = all ? all : "";
      size_t pos = 0;
      while (pos < list.size()) {
        size_t e = list.find(' ', pos);
        if (e == std::string::npos) e = list.size();
        note(list.substr(pos, e - pos).c_str());
        pos = e + 1;
      }
    }
    auto rec = [&out](uint16_t id, std::initializer_list<uint32_t> fields,
                      std::span<const uint8_t> data = {},
                      bool with_data = false) { appendRecord(out, id, fields, data, with_data); };
    // GLES 2 has only the alignment of the pixel store state (and one framebuffer binding);
    // GLES 3 the row length and skips too.
    const uint32_t pack[] = {0x0D05, 0x0D02, 0x0D04, 0x0D03};  // PACK_ALIGNMENT, ROW_LENGTH...
    const uint32_t unpack[] = {gl::kUnpackAlignment, gl::kUnpackRowLength, gl::kUnpackSkipPixels,
                               gl::kUnpackSkipRows};
    const int stores = major >= 3 ? 4 : 1;
    int saved_pack[4], saved_unpack[4];
    for (int i = 0; i < stores; ++i) {
      saved_pack[i] = geti(pack[i]);
      saved_unpack[i] = geti(unpack[i]);
      store(pack[i], i == 0 ? 1 : 0);
      rec(gl::k_glPixelStorei, {unpack[i], static_cast<uint32_t>(i == 0 ? 1 : 0)});
    }
    int draw_fb = geti(0x8CA6), read_fb = major >= 3 ? geti(0x8CAA) : draw_fb;
    // (A capture active at the cut would take the draws of multisampled ones in.)
    const bool tf_active = major >= 3 && geti(0x8E24 /* TRANSFORM_FEEDBACK_ACTIVE */) != 0;
    unsigned fb = 0;
    gen(1, &fb);
    bindFb(0x8D40, fb);
    size_t n = 0;
    std::vector<uint8_t> px;
    // The slave's side of renderbuffers: names made on the master (so the slave's name map
    // has none of them in use), announced once, deleted on both sides at the end.
    unsigned rb_fbs[2] = {0, 0}, rb_tex = 0;
    bool rb_announced = false;
    constexpr uint32_t kFb = 0x8D40, kTex2D = 0x0DE1, kRb = 0x8D41, kRead = 0x8CA8, kDraw = 0x8CA9,
                       kScissor = 0x0C11;
    // Multisampled renderbuffers and 2D multisample textures (GLES 3.1, stencil ones 3.2:
    // the slave's side draws, GlesMsFill): resolved
    // into a renderbuffer of the master's own (ms_rb through ms_fb) and read from there.
    const bool ms_ok = major > 3 || (major == 3 && minor >= 1),
               ms_stencil_ok = major > 3 || (major == 3 && minor >= 2);
    unsigned ms_fb = 0, ms_rb = 0;
    GlesMsFill fill;
    bool warned_mips = false;
    for (const auto& t : targets) {
      const bool ms_tex = t.target == 0x9100, rb = t.target == kRb || ms_tex,
                 ms = rb && t.samples > 0, cube = t.target == 0x8513,
                 layered = t.target == 0x8C1A || t.target == 0x806F || t.target == 0x9009;
      if (!(t.target == kTex2D || cube || (major >= 3 && layered) ||
            (rb && major >= 3 && (!ms || (ms_ok && !tf_active)))))
        continue;
      if (layered && !fbLayer) continue;
      const bool depth = t.format == 0x1902, depth_stencil = t.format == 0x84F9,
                 stencil = t.format == 0x1901, colour = !depth && !depth_stencil && !stencil;
      if ((depth && !read_depth) || (depth_stencil && !read_depth_stencil) ||
          (stencil && !read_stencil) || t.format == 0)
        continue;
      if (ms && (stencil || depth_stencil) && !ms_stencil_ok) continue;
      if (ms && (!blit || !genRb || !bindRb || !rbStorage)) continue;
      const uint32_t mask = depth ? 0x100u : depth_stencil ? 0x500u : stencil ? 0x400u : 0x4000u;
      const uint32_t attachment = depth           ? 0x8D00u
                                  : depth_stencil ? 0x821Au
                                  : stencil       ? 0x8D20u
                                                  : 0x8CE0u;
      // Attaches (name) or detaches (0) image `image` (a cube face or the texture's target)
      // of level `level`, layer `layer` of an array or 3D texture.
      auto attachImage = [&](uint32_t name, uint32_t image, uint32_t level, uint32_t layer) {
        if (t.target == kRb)
          attachRb(kFb, attachment, kRb, name);
        else if (layered)
          fbLayer(kFb, attachment, name, static_cast<int>(level), static_cast<int>(layer));
        else
          attach(kFb, attachment, image, name, static_cast<int>(level));
      };
      const uint32_t first = cube ? 0x8515u : t.target;
      attachImage(t.name, first, 0, 0);
      bool ok = status(kFb) == 0x8CD5;
      if (ok && ms) {
        // Resolved into ms_rb (one sample of each pixel for depth and stencil, as GL
        // specifies), which then takes the target's place in the shim's framebuffer.
        if (!ms_fb) gen(1, &ms_fb);
        if (!ms_rb) genRb(1, &ms_rb);
        const int was_rb = geti(0x8CA7);
        const int w = static_cast<int>(t.width), h = static_cast<int>(t.height);
        bindRb(kRb, ms_rb);
        rbStorage(kRb, t.internal_format, w, h);
        bindRb(kRb, static_cast<unsigned>(was_rb));
        bindFb(kDraw, ms_fb);
        attachRb(kDraw, attachment, kRb, ms_rb);
        ok = ms_fb && ms_rb && status(kDraw) == 0x8CD5;
        const bool scissor = geti(kScissor) != 0;
        if (scissor) disableCap(kScissor);
        if (ok) blit(0, 0, w, h, 0, 0, w, h, mask, 0x2600 /* NEAREST */);
        if (scissor) enableCap(kScissor);
        attachRb(kDraw, attachment, kRb, 0);
        bindFb(kFb, fb);
        attachImage(0, first, 0, 0);
        attachRb(kFb, attachment, kRb, ms_rb);
        ok = ok && status(kFb) == 0x8CD5;
      }
      // The format and type uploaded in: the texture's own upload's, else its internal
      // format's transfer format, else (half floats) FLOAT; read in one GL reads
      // (Journal::glesReadFormat): the upload's own where it can, else one with more
      // channels, converted (RGB8 read as RGBA, the alpha dropped).
      uint32_t fmt = t.format, type = t.type, rfmt = fmt, rtype = type;
      if (ok && colour) {
        const auto rf = static_cast<uint32_t>(geti(0x8B9B)),  // IMPLEMENTATION_COLOR_READ_*
            rt = static_cast<uint32_t>(geti(0x8B9A));
        uint32_t cand[3][2] = {{t.format, t.type}, {0, 0}, {0, 0}};
        int cands = 1;
        if (journal::Journal::transferFormat(t.internal_format, &cand[1][0], &cand[1][1])) {
          cands = 2;
          if (cand[1][1] == 0x140B /* HALF_FLOAT */)
            cand[cands][0] = cand[1][0], cand[cands++][1] = 0x1406 /* FLOAT */;
        }
        ok = false;
        for (int pass = 0; pass < 2 && !ok; ++pass)  // without a conversion first
          for (int i = 0; i < cands && !ok; ++i) {
            uint32_t f = 0, ty = 0;
            if (!journal::Journal::glesReadFormat(cand[i][0], cand[i][1], rf, rt, &f, &ty) ||
                (pass == 0 && (f != cand[i][0] || ty != cand[i][1])))
              continue;
            ok = true;
            fmt = cand[i][0], type = cand[i][1], rfmt = f, rtype = ty;
          }
      }
      const bool convert = rfmt != fmt || rtype != type;
      gl::UnpackState us;
      us.alignment = 1;
      std::vector<uint8_t> raw;
      // Reads the attached image (w x h) into `px` at byte `at`, in (fmt, type).
      auto readImage = [&](uint32_t w, uint32_t h, size_t at) {
        if (!convert) {
          read(0, 0, static_cast<int>(w), static_cast<int>(h), fmt, type, px.data() + at);
          return true;
        }
        raw.assign(gl::unpackedBytes(us, rfmt, rtype, w, h, 1, false), 0);
        read(0, 0, static_cast<int>(w), static_cast<int>(h), rfmt, rtype, raw.data());
        return journal::Journal::convertRead(rfmt, rtype, fmt, type, size_t{w} * h, raw,
                                             std::span(px).subspan(at));
      };
      if (!rb) {
        // Every level that attaches (GLES 3, or GLES 2 with GL_OES_fbo_render_mipmap; else
        // level 0 only, with a warning when there are more), each face or layer:
        // glTexSubImage2D per image, one glTexSubImage3D per level of an array or 3D.
        uint32_t binding = t.target == kTex2D   ? 0x8069u
                           : cube               ? 0x8514u
                           : t.target == 0x8C1A ? 0x8C1Du
                           : t.target == 0x806F ? 0x806Au
                                                : 0x900Au;
        const int was = geti(binding);
        size_t uploads = 0;
        // (No more than the size has: GLES 2 refuses a level past log2 of the largest size.)
        uint32_t chain = 1;
        while ((std::max(t.width, t.height) >> chain) > 0) ++chain;
        const uint32_t levels = ok ? (render_mipmap ? std::min({t.levels, 16u, chain}) : 1u) : 0u;
        if (ok && !render_mipmap && t.levels > 1 && !warned_mips) {
          std::fprintf(stderr,
                       "glcave: GLES 2 without GL_OES_fbo_render_mipmap: render targets' mip "
                       "levels past 0 are not read back for late joiners (texture %u)\n",
                       t.name);
          warned_mips = true;
        }
        for (uint32_t level = 0; level < levels; ++level) {
          const uint32_t w = std::max(1u, t.width >> level), h = std::max(1u, t.height >> level);
          const uint32_t images = cube                 ? 6u
                                  : t.target == 0x806F ? std::max(1u, t.depth >> level)
                                  : layered            ? t.depth
                                                       : 1u;
          const size_t one = gl::unpackedBytes(us, fmt, type, w, h, 1, false);
          if (one == 0 || one * images > (size_t{256} << 20)) continue;
          px.assign(layered ? one * images : one, 0);
          bool all = true;
          for (uint32_t i = 0; i < images && all; ++i) {
            const uint32_t image = cube ? 0x8515u + i : t.target;
            attachImage(t.name, image, level, i);
            if (status(kFb) != 0x8CD5) {
              all = false;
              break;
            }
            if (!readImage(w, h, layered ? one * i : 0)) {
              all = false;
              break;
            }
            if (layered) continue;
            if (uploads == 0) rec(gl::k_glBindTexture, {t.target, t.name});
            rec(gl::k_glTexSubImage2D, {image, level, 0, 0, w, h, fmt, type}, px, true);
            ++uploads;
          }
          if (layered && all) {
            if (uploads == 0) rec(gl::k_glBindTexture, {t.target, t.name});
            rec(gl::k_glTexSubImage3D, {t.target, level, 0, 0, 0, w, h, images, fmt, type}, px,
                true);
            ++uploads;
          }
        }
        attachImage(0, first, 0, 0);
        if (uploads) {
          rec(gl::k_glBindTexture, {t.target, static_cast<uint32_t>(was)});
          ++n;
        }
        continue;
      }
      const size_t bytes = gl::unpackedBytes(us, fmt, type, t.width, t.height, 1, false);
      if (ok && bytes > 0 && bytes <= (size_t{256} << 20)) {
        px.assign(bytes, 0);
        ok = readImage(t.width, t.height, 0);
      } else {
        ok = false;
      }
      if (ok && ms && (stencil || depth_stencil)) fill.captureStencil();  // (8 stencil bits)
      if (ms)
        attachRb(kFb, attachment, kRb, 0);
      else
        attachImage(0, first, 0, 0);
      if (!ok) continue;
      if (!rb_announced) {
        gen(2, rb_fbs);
        using GenTex = void (*)(int, unsigned*);
        if (auto genTex = reinterpret_cast<GenTex>(realProc(gl::k_glGenTextures)))
          genTex(1, &rb_tex);
        if (!rb_fbs[0] || !rb_fbs[1] || !rb_tex) continue;
        uint8_t fbs[8], tex[4];
        std::memcpy(fbs, rb_fbs, 8);
        std::memcpy(tex, &rb_tex, 4);
        rec(gl::k_glGenFramebuffers, {2}, fbs, true);
        rec(gl::k_glGenTextures, {1}, tex, true);
        rb_announced = true;
      }
      const int was_tex = geti(0x8069);
      const bool scissor = geti(kScissor) != 0;
      rec(gl::k_glBindTexture, {kTex2D, rb_tex});
      rec(gl::k_glTexImage2D,
          {kTex2D, 0, stencil ? 0x8D48u : t.internal_format, t.width, t.height, 0, fmt, type}, px,
          true);
      if (ms) {
        // GLES cannot blit into a multisampled image: drawn into instead, every sample of
        // each pixel getting its resolved value.
        fill.draw(t, attachment, rb_fbs[1], rec, out);
        rec(gl::k_glBindFramebuffer, {kRead, static_cast<uint32_t>(read_fb)});
        rec(gl::k_glBindFramebuffer, {kDraw, static_cast<uint32_t>(draw_fb)});
        rec(gl::k_glBindTexture, {kTex2D, static_cast<uint32_t>(was_tex)});
        ++n;
        continue;
      }
      rec(gl::k_glBindFramebuffer, {kRead, rb_fbs[0]});
      rec(gl::k_glFramebufferTexture2D, {kRead, attachment, kTex2D, rb_tex, 0});
      rec(gl::k_glBindFramebuffer, {kDraw, rb_fbs[1]});
      rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRb, t.name});
      if (scissor) rec(gl::k_glDisable, {kScissor});
      rec(gl::k_glBlitFramebuffer,
          {0, 0, t.width, t.height, 0, 0, t.width, t.height, mask, 0x2600 /* NEAREST */});
      if (scissor) rec(gl::k_glEnable, {kScissor});
      rec(gl::k_glFramebufferRenderbuffer, {kDraw, attachment, kRb, 0});
      rec(gl::k_glFramebufferTexture2D, {kRead, attachment, kTex2D, 0, 0});
      rec(gl::k_glBindFramebuffer, {kRead, static_cast<uint32_t>(read_fb)});
      rec(gl::k_glBindFramebuffer, {kDraw, static_cast<uint32_t>(draw_fb)});
      rec(gl::k_glBindTexture, {kTex2D, static_cast<uint32_t>(was_tex)});
      ++n;
    }
    if (major >= 3) {
      bindFb(0x8CA9, static_cast<unsigned>(draw_fb));
      bindFb(0x8CA8, static_cast<unsigned>(read_fb));
    } else {
      bindFb(0x8D40, static_cast<unsigned>(draw_fb));
    }
    del(1, &fb);
    if (ms_fb) del(1, &ms_fb);
    using DelRb = void (*)(int, const unsigned*);
    if (auto delRb = reinterpret_cast<DelRb>(realProc(gl::k_glDeleteRenderbuffers)); delRb && ms_rb)
      delRb(1, &ms_rb);
    fill.finish(rec, out);
    if (rb_announced) {
      uint8_t fbs[8], tex[4];
      std::memcpy(fbs, rb_fbs, 8);
      std::memcpy(tex, &rb_tex, 4);
      rec(gl::k_glDeleteFramebuffers, {2}, fbs, true);
      rec(gl::k_glDeleteTextures, {1}, tex, true);
    }
    if (rb_fbs[0] || rb_fbs[1]) del(2, rb_fbs);
    using DelTex = void (*)(int, const unsigned*);
    if (auto delTex = reinterpret_cast<DelTex>(realProc(gl::k_glDeleteTextures)); delTex && rb_tex)
      delTex(1, &rb_tex);
    for (int i = 0; i < stores; ++i) {
      store(pack[i], saved_pack[i]);
      rec(gl::k_glPixelStorei, {unpack[i], static_cast<uint32_t>(saved_unpack[i])});
    }
    return n;
  }

  // With mu_ held: one record of u32 fields straight into the frame.
  void specialLocked(uint16_t id, std::initializer_list<uint32_t> fields, uint16_t flags = 0) {
    ensureFrameStarted();
    ByteWriter w(buf_);
    w.u16(id);
    w.u16(flags);
    w.u32(static_cast<uint32_t>(4 * fields.size()));
    for (uint32_t f : fields) w.u32(f);
    if (id == kRecMakeCurrent) stream_ctx_ = *fields.begin();
    ++frame_commands_;
    ++total_commands_;
    if (buf_.size() - headroom_ >= writer_->batchThreshold()) flushPending();
  }

  void ensureFrameStarted() {
    if (frame_started_) return;
    frame_started_ = true;
    noglp::FrameBegin b;
    b.frame = ++frame_number_;
    b.master_time_us = nowMicros();
    if ((head_ || !hands_.empty()) && head_t0_ == 0) head_t0_ = b.master_time_us;
    if (head_) {
      tracking::Pose p = head_->at(b.master_time_us - head_t0_);
      p = ctl_.head.apply(p);  // the operator's recentring
      b.head = wirePose(p);
    }
    for (auto& [body, src] : hands_) {
      tracking::Pose h = src->at(b.master_time_us - head_t0_);
      h = ctl_.head.apply(h);  // the whole body moves
      b.tracked.push_back({body, wirePose(h)});
    }
    b.stereo = runctl::stereoToWire(ctl_.stereo);  // every wall switches at this same frame
    writer_->beginFrame(b);
    frame_commands_ = 0;
    // Every frame starts with the drawable size, so each frame is self-contained.
    size_t start = buf_.size();
    ByteWriter w(buf_);
    w.u16(kRecDrawableSize);
    w.u16(0);
    w.u32(8);
    w.u32(width_.load());
    w.u32(height_.load());
    (void)start;
    ++frame_commands_;
  }

  void flushPending() {
    if (buf_.size() == headroom_) return;
    if (headroom_) {
      writer_->appendReserved(buf_, frame_commands_);  // buf_ comes back as the headroom
      frame_commands_ = 0;
      return;
    }
    writer_->append(buf_, frame_commands_);
    frame_commands_ = 0;
    if (journal_) journal_->add(buf_);  // hands the bytes over (buf_ comes back empty)
    buf_.clear();
  }

  void summary() {
    const auto& s = writer_->stats();
    if (recording_)
      std::fprintf(stderr,
                   "glcave: %llu frames, %llu commands, %llu raw bytes, %llu compressed bytes "
                   "(%.2fx)\n",
                   static_cast<unsigned long long>(s.frames),
                   static_cast<unsigned long long>(total_commands_),
                   static_cast<unsigned long long>(s.raw_bytes),
                   static_cast<unsigned long long>(s.payload_bytes),
                   s.payload_bytes
                       ? static_cast<double>(s.raw_bytes) / static_cast<double>(s.payload_bytes)
                       : 0.0);
    if (recording_ && (s.small_frames || s.filtered_batches))
      std::fprintf(stderr,
                   "glcave: %llu of %llu frames sent as one SmallFrame message, %llu filtered "
                   "batches (%llu raw bytes pre-filtered)\n",
                   static_cast<unsigned long long>(s.small_frames),
                   static_cast<unsigned long long>(s.frames),
                   static_cast<unsigned long long>(s.filtered_batches),
                   static_cast<unsigned long long>(s.filtered_bytes));
    if (sender_) {
      auto st = sender_->stats();
      double secs = static_cast<double>(nowMicros() - stream_start_us_) / 1e6;
      double frames = static_cast<double>(s.frames);
      std::fprintf(stderr,
                   "glcave: streamed %llu frames in %.2f s (%.1f fps): %llu bytes on the wire "
                   "(%.0f per frame), %llu datagrams, %llu retransmits, %llu messages dropped "
                   "with no slave, slaves at the end: %zu\n",
                   static_cast<unsigned long long>(s.frames), secs, secs > 0 ? frames / secs : 0.0,
                   static_cast<unsigned long long>(st.socket.bytes_sent),
                   frames > 0 ? static_cast<double>(st.socket.bytes_sent) / frames : 0.0,
                   static_cast<unsigned long long>(st.socket.datagrams_sent),
                   static_cast<unsigned long long>(st.sender.retransmits),
                   static_cast<unsigned long long>(dropped_messages_), sender_->members().size());
    }
    unsigned kinds = 0;
    uint64_t calls = 0;
    for (uint16_t i = 1; i <= gl::kCommandCount; ++i) {
      uint32_t n = g_unsupported[i].load();
      if (!n) continue;
      ++kinds;
      calls += n;
    }
    if (kinds) {
      std::fprintf(stderr, "glcave: %u commands were not streamed (%llu calls):", kinds,
                   static_cast<unsigned long long>(calls));
      for (uint16_t i = 1; i <= gl::kCommandCount; ++i)
        if (uint32_t n = g_unsupported[i].load())
          std::fprintf(stderr, " %s x%u", gl::kCommands[i].name, n);
      std::fprintf(stderr, "\n");
    }
  }

  // mu_: the frame (buf_, frame_started_ and the counters below), the writer and file or
  // sender, the journal worker pointer, the run control. Taken by a GL thread to publish its
  // records or at a frame end, MakeCurrent, context create/destroy, drawable resize; by the
  // transport's and console's events read at the swap (onNetControl) and the pause loop.
  std::mutex mu_;
  std::vector<uint8_t> buf_;
  size_t headroom_ = 0;  // bytes kept free at buf_'s front (no journal: appendReserved)
  bool recording_ = false;
  std::atomic<bool> frame_started_{false};  // written under mu_, read without it by frameOpen
  uint32_t stream_ctx_ = 0;                 // the context the stream's last MakeCurrent named
  bool shut_ = false;
  bool write_failed_ = false;
  uint64_t frame_number_ = 0;
  uint64_t frames_ = 0;
  uint64_t max_frames_ = 0;
  uint32_t frame_commands_ = 0;
  uint64_t total_commands_ = 0;
  std::string dump_dir_;
  std::unique_ptr<noglp::FrameWriter> writer_;
  std::unique_ptr<tracking::PoseSource> head_;  // where FrameBegin's head pose comes from
  std::vector<std::pair<uint8_t, std::unique_ptr<tracking::PoseSource>>> hands_;  // GLCAVE_HAND_*
  std::unique_ptr<runctl::RunControlWatcher> control_;  // GLCAVE_CONTROL, when set
  runctl::RunControl ctl_;           // in force (the file's or a console's, whichever is newer)
  noglp::ControlGate control_gate_;  // which console Controls to act on
  std::unique_ptr<noglp::SwapBarrier> barrier_;  // GLCAVE_BARRIER: swap-locked with the walls
  FILE* swap_log_ = nullptr;
  bool swap_finish_ = true;  // GLCAVE_SWAP_FINISH: glFinish before the barrier's Ready
  struct {
    uint64_t frame = 0;
    int64_t entered = 0, finished = 0, release = 0;
    noglp::BarrierTrace trace;
    bool pending = false;  // endFrame() ran, swapReturned() not yet
  } swap_;                 // the frame being swapped, for its swap log line
  std::unique_ptr<SwapPriority> swap_priority_;
  int64_t head_t0_ = 0;
  glcs::Writer file_;
  std::unique_ptr<fdp::FdpSender> sender_;
  // GLCAVE_STATUS_TO: the master's status reports (openStatus, reportStatus), swap thread only.
  std::optional<UdpSocket> status_sock_;
  Endpoint status_to_;
  int64_t status_next_us_ = 0, status_at_us_ = 0;
  uint32_t status_seq_ = 0;
  uint64_t status_frames_at_ = 0, status_bytes_at_ = 0;
  std::unique_ptr<JournalWorker> journal_;  // under mu_
  std::string journal_off_;                 // why no snapshot can be made
  std::unique_ptr<fdp::JournalServer> journal_server_;
  std::mutex jmu_;  // the journal requests (taken after mu_, never before it)
  std::condition_variable jcv_;
  uint64_t journal_wanted_ = 0, journal_done_ = 0;
  bool journal_ready_ = false, journal_closing_ = false;
  fdp::JournalReply journal_reply_;
  FILE* journal_log_ = nullptr;  // GLCAVE_JOURNAL_LOG
  int64_t journal_log_every_us_ = 1000000;
  int64_t stream_start_us_ = 0;
  uint64_t dropped_messages_ = 0;
  bool had_members_ = false;  // a slave was a member at some point
  std::atomic<uint32_t> width_{0}, height_{0};
  std::mutex ctx_mu_;
  std::map<const void*, uint32_t> contexts_;
  uint32_t next_ctx_ = 1;
};

ThreadRec& Recorder::makeThreadRec() {
  auto* t = new ThreadRec();
  t_rec = t;
  pthread_setspecific(g_rec_key, t);
  return *t;
}

void Recorder::retireThreadRec(ThreadRec* t) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    publishLocked(*t, t->buf.size());
  }
  if (t_rec == t) t_rec = nullptr;
  delete t;
}

// ---------------------------------------------------------------- free functions

void* realProc(uint16_t id) {
  void* p = g_real[id].load(std::memory_order_acquire);
  if (p) return p;
  const char* name = gl::kCommands[id].name;
  void* h = libGL();
  if (h) p = realDlsym(h, name);
  if (!p) {
    if (GetProc gp = realGetProc()) p = gp(reinterpret_cast<const unsigned char*>(name));
  }
  if (p == wrapperFor(name)) p = nullptr;  // never call ourselves as the "real" function
  if (p) g_real[id].store(p, std::memory_order_release);
  return p;
}

void* realExtProc(uint16_t index) {
  void* p = g_real_ext[index].load(std::memory_order_acquire);
  if (p) return p;
  const char* name = gl::kExtCommands[index].name;
  void* h = libGL();
  if (h) p = realDlsym(h, name);
  if (!p) {
    if (GetProc gp = realGetProc()) p = gp(reinterpret_cast<const unsigned char*>(name));
  }
  if (p == wrapperFor(name)) p = nullptr;
  if (p) g_real_ext[index].store(p, std::memory_order_release);
  return p;
}

void missingExtProc(uint16_t index) {
  if (!g_missing_ext_logged[index].exchange(true))
    std::fprintf(stderr, "glcave: %s: the real GL has no such function; call ignored\n",
                 gl::kExtCommands[index].name);
}

bool recordingActive() {
  return Recorder::get().recording();
}

void* realGlxProc(const char* name) {
  void* p = nullptr;
  if (void* h = libGL()) p = realDlsym(h, name);
  if (!p) {
    if (GetProc gp = realGetProc()) p = gp(reinterpret_cast<const unsigned char*>(name));
  }
  if (p && p == wrapperFor(name)) p = nullptr;
  return p;
}

void missingProc(uint16_t id) {
  if (!g_missing_logged[id].exchange(true))
    std::fprintf(stderr, "glcave: %s: the real GL has no such function; call ignored\n",
                 gl::kCommands[id].name);
}

void unsupportedCall(uint16_t id) {
  if (g_unsupported[id].fetch_add(1) == 0)
    std::fprintf(stderr, "glcave: %s is not streamed (%s); the master still runs it\n",
                 gl::kCommands[id].name, gl::kCommands[id].reason);
}

Guard::Guard() : outer_(t_depth == 0) {
  ++t_depth;
}
Guard::~Guard() {
  --t_depth;
}

void recordScalars(uint16_t id, uint8_t* record, uint32_t n) noexcept {
  Recorder& r = Recorder::get();
  if (!r.recording()) return;
  try {
    ThreadRec& t = r.threadRec();
    putLe(record, id);
    putLe(record + 2, uint16_t{0});
    putLe(record + 4, n);
    t.buf.insert(t.buf.end(), record, record + 8 + n);  // (no zero-fill first, one copy)
    ++t.commands;
    if (r.mustPublish(t, id)) r.publish(t);
  } catch (...) {
  }
}

void publishThreadRecords() noexcept {
  Recorder& r = Recorder::get();
  if (!r.recording()) return;
  ThreadRec* t = t_rec;
  if (!t || t->buf.empty() || t->in_begin) return;
  try {
    r.publish(*t);
  } catch (...) {
  }
}

Encoder* beginCommand(uint16_t id) {
  Recorder& r = Recorder::get();
  if (!r.recording()) return nullptr;
  try {
    return &r.beginRecord(r.threadRec(), id);
  } catch (...) {
    return nullptr;
  }
}

void Encoder::u8(uint8_t v) {
  ByteWriter(*buf_).u8(v);
}
void Encoder::u16(uint16_t v) {
  ByteWriter(*buf_).u16(v);
}
void Encoder::u32(uint32_t v) {
  ByteWriter(*buf_).u32(v);
}
void Encoder::u64(uint64_t v) {
  ByteWriter(*buf_).u64(v);
}
void Encoder::f32(float v) {
  ByteWriter(*buf_).f32(v);
}
void Encoder::f64(double v) {
  ByteWriter(*buf_).f64(v);
}

void Encoder::data(const void* p, size_t n) {
  if (!p) return ByteWriter(*buf_).u32(kPtrNull);
  if (n > kPtrMaxBytes) {
    failed_ = true;
    return;
  }
  if (n >= kBulkRecordBytes && !locked_) Recorder::get().promote(*this);
  if (failed_) return;
  ByteWriter w(*buf_);
  w.u32(static_cast<uint32_t>(n));
  w.bytes(std::span<const uint8_t>(static_cast<const uint8_t*>(p), n));
}

namespace {
void offset(std::vector<uint8_t>& buf, const void* p) {
  ByteWriter w(buf);
  w.u32(kPtrOffset);
  w.u64(reinterpret_cast<uintptr_t>(p));
}
}  // namespace

void Encoder::unpack(const void* p, size_t n) {
  if (realGetInteger(gl::kPixelUnpackBufferBinding) != 0) return offset(*buf_, p);
  data(p, n);
}

void Encoder::pixels(const void* p, uint32_t format, uint32_t type, int64_t w, int64_t h, int64_t d,
                     bool three_d) {
  if (realGetInteger(gl::kPixelUnpackBufferBinding) != 0) return offset(*buf_, p);
  if (!p) return data(nullptr, 0);
  gl::UnpackState s;
  s.alignment = realGetInteger(gl::kUnpackAlignment);
  s.row_length = realGetInteger(gl::kUnpackRowLength);
  s.skip_pixels = realGetInteger(gl::kUnpackSkipPixels);
  s.skip_rows = realGetInteger(gl::kUnpackSkipRows);
  if (three_d) {
    s.image_height = realGetInteger(gl::kUnpackImageHeight);
    s.skip_images = realGetInteger(gl::kUnpackSkipImages);
  }
  data(p, gl::unpackedBytes(s, format, type, w, h, d, three_d));
}

void Encoder::string(const char* s) {
  if (!s) return data(nullptr, 0);
  data(s, std::strlen(s) + 1);
}

void Encoder::strings(int count, const char* const* s, const int* lengths) {
  for (int i = 0; i < count; ++i) {
    const char* str = s ? s[i] : nullptr;
    if (!str) {
      ByteWriter(*buf_).u32(0);  // (data() below may move the record: no writer kept)
      continue;
    }
    size_t n = (lengths && lengths[i] >= 0) ? static_cast<size_t>(lengths[i]) : std::strlen(str);
    data(str, n);
  }
}

bool Encoder::attrib(const void* p, uint32_t binding) {
  if (realGetInteger(binding) == 0 && p != nullptr) {
    // Client memory: nothing to send now; each draw sends what it reads (prepareDraw).
    noteClientArrays();
    return false;
  }
  offset(*buf_, p);
  return true;
}

namespace {
// Whether the current context has query buffers (GL 4.4, ARB_query_buffer_object): only
// there may GL_QUERY_BUFFER_BINDING be asked without a GL error the program would see.
// Cached per thread for the context it last asked in.
bool queryBuffersSupported(uint32_t ctx) {
  thread_local uint32_t known_ctx = 0;
  thread_local bool known = false;
  if (ctx != 0 && ctx == known_ctx) return known;
  using GetS = const unsigned char* (*)(unsigned);
  using GetSi = const unsigned char* (*)(unsigned, unsigned);
  auto str = reinterpret_cast<GetS>(realProc(gl::k_glGetString));
  const char* v = str ? reinterpret_cast<const char*>(str(0x1F02 /* VERSION */)) : nullptr;
  bool has = false;
  if (v && std::strncmp(v, "OpenGL ES", 9) != 0) {
    int major = 0, minor = 0;
    if (std::sscanf(v, "%d.%d", &major, &minor) == 2) {
      has = major > 4 || (major == 4 && minor >= 4);
      auto stri = reinterpret_cast<GetSi>(realProc(gl::k_glGetStringi));
      if (!has && major >= 3 && stri) {
        const int n = realGetInteger(0x821D /* NUM_EXTENSIONS */);
        for (int i = 0; i < n && !has; ++i) {
          auto e = reinterpret_cast<const char*>(
              stri(0x1F03 /* EXTENSIONS */, static_cast<unsigned>(i)));
          has = e && std::strcmp(e, "GL_ARB_query_buffer_object") == 0;
        }
      }
    }
  }
  known_ctx = ctx;
  known = has;
  return has;
}
}  // namespace

uint32_t currentStreamContext() {
  return Recorder::get().threadRec().ctx;
}

bool queryBufferBound() {
  return queryBuffersSupported(Recorder::get().threadRec().ctx) &&
         realGetInteger(0x9193 /* QUERY_BUFFER_BINDING */) != 0;
}

bool Encoder::queryBuffer(const void* p) {
  if (!queryBufferBound()) return false;  // the program's memory: the master's driver wrote it
  offset(*buf_, p);
  return true;
}

void Encoder::indices(const void* p, int count, uint32_t type) {
  if (realGetInteger(gl::kElementArrayBufferBinding) != 0) return offset(*buf_, p);
  data(p, gl::nonNegative(count) * gl::typeBytes(type));
}

bool Encoder::multiIndices(const void* const* p, const int* counts, uint32_t type, int drawcount) {
  size_t n = gl::nonNegative(drawcount);
  if (n == 0) {
    data(nullptr, 0);
    return true;
  }
  if (!p || !counts) return false;  // GL reads through a null pointer
  ByteWriter w(*buf_);
  if (realGetInteger(gl::kElementArrayBufferBinding) != 0) {
    w.u32(static_cast<uint32_t>(4 + 8 * n));
    w.u32(kMultiIndicesOffsets);
    for (size_t i = 0; i < n; ++i) w.u64(reinterpret_cast<uintptr_t>(p[i]));
    return true;
  }
  size_t ts = gl::typeBytes(type), total = 4;
  for (size_t i = 0; i < n; ++i) {
    size_t bytes = gl::nonNegative(counts[i]) * ts;
    if (bytes > 0 && !p[i]) return false;
    total += bytes;
    if (total > kPtrMaxBytes) return false;
  }
  w.u32(static_cast<uint32_t>(total));
  w.u32(kMultiIndicesClient);
  for (size_t i = 0; i < n; ++i)
    if (size_t bytes = gl::nonNegative(counts[i]) * ts)
      w.bytes(std::span<const uint8_t>(static_cast<const uint8_t*>(p[i]), bytes));
  return true;
}

void Encoder::end(bool ok) {
  Recorder& r = Recorder::get();
  try {
    r.finishRecord(*this, ok, r.threadRec());
  } catch (...) {
  }
  if (locked_) {
    locked_ = false;
    r.mutex().unlock();
  }
}

uint32_t recordContextCreate(const void* context, const void* share, uint16_t flags) {
  Recorder& r = Recorder::get();
  uint32_t id = r.contextId(context, true);
  uint32_t share_id = share ? r.contextId(share, false) : 0;
  r.special(kRecContextCreate, {id, share_id}, flags);
  return id;
}

void recordMakeCurrent(const void* context) {
  Recorder& r = Recorder::get();
  r.makeCurrent(context ? r.contextId(context, true) : 0);
}

void recordContextDestroy(const void* context) {
  Recorder& r = Recorder::get();
  uint32_t id = r.contextId(context, false);
  if (id) r.special(kRecContextDestroy, {id});
  r.forgetContext(context);
}

void contextDestroyed() {
  // Why (docs/reliability.md "A context made and destroyed"): the live heap stays flat, but
  // glibc raises its mmap and trim thresholds each time a large block made by mmap is freed
  // (the journal's and the stream's buffers of texture and mesh uploads), so later blocks of
  // those sizes come from the arenas and the freed space stays resident. A context's end
  // (glmark2: every scene) is where a program lets a lot go at once; a trim there costs
  // about 0.6 ms (median, 1.6 ms at most in glmark2's scenes).
  static const bool trim = std::strcmp(envOr("GLCAVE_MALLOC_TRIM", "1"), "0") != 0;
  if (trim && Recorder::get().recording()) malloc_trim(0);
}

void noteDrawableSize(uint32_t width, uint32_t height) {
  Recorder::get().setDrawableSize(width, height);
}
void swapReturned() {
  Recorder::get().swapReturned();
}
bool endFrame() {
  if (Recorder::get().recording()) syncPersistentMaps();
  return Recorder::get().endFrame();
}
bool dumpMasterFrame(uint64_t frame) {
  static const uint64_t every = [] {
    uint64_t n = std::strtoull(envOr("GLCAVE_DUMP_EVERY", "1"), nullptr, 10);
    return n ? n : 1;
  }();
  return !dumpMasterDir().empty() && frame % every == 0;
}

const std::string& dumpMasterDir() {
  return Recorder::get().dumpDir();
}
uint64_t framesDone() {
  return Recorder::get().frames();
}
void shutdown() {
  Recorder::get().shutdown();
}

void writeMasterFrame(uint64_t frame, unsigned w, unsigned h, const std::vector<uint8_t>& px) {
  Image image;
  image.width = static_cast<int>(w);
  image.height = static_cast<int>(h);
  image.rgba.resize(px.size());
  const size_t row = size_t{w} * 4;
  for (unsigned y = 0; y < h; ++y)  // GL rows are bottom-up
    std::memcpy(image.rgba.data() + size_t{y} * row, px.data() + size_t{h - 1 - y} * row, row);
  char name[48];
  std::snprintf(name, sizeof name, "/frame_%06llu.png", static_cast<unsigned long long>(frame));
  std::string err;
  if (!writePng(dumpMasterDir() + name, image, &err)) {
    static std::atomic<bool> logged{false};
    if (!logged.exchange(true)) std::fprintf(stderr, "glcave: %s\n", err.c_str());
  }
}

}  // namespace glcave::nd
