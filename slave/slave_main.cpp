// glcave-slave: one replaying node. Receives the master's NOGLP stream over FDP (the shim
// under a GL program with GLCAVE_STREAM=1), replays every frame into a headless display and
// optionally dumps the frames as PNG, numbered as the master's GLCAVE_DUMP_MASTER dump.
//   glcave-slave --name NAME [net options] [--dump DIR] [--frames N] [--backend egl|osmesa|glfw]
//   [--fullscreen]
//                [--timeout-ms N] [--config CAVE.json --wall NAME [--eye left|right|centre]
//                [--stereo mono|side-by-side|top-bottom|anaglyph]]
// (--stereo replaces the wall's configured mode for this process; the console's stereo
// switch comes in the stream instead, FrameBegin's stereo override.)
// --pass-times times every eye pass to glFinish (a stall per pass, for measurements) and adds
// passes_timed, pass_ms_median and pass_ms_max to the summary line.
// With --barrier each frame is rendered to glFinish before its Ready (--no-swap-finish: not;
// docs/slave-display.md "Swap lock"); --swap-log FILE writes one line per swap.
// A quad-buffer wall (--eye centre) on --backend glfw asks for a stereo window and replays both
// eyes into GL_BACK_LEFT / GL_BACK_RIGHT, one swap for both; where the display has no stereo
// visual it says so in one line and draws mono (the centre eye), as the headless back ends do.
// --emulate-quad-buffer (tests): the window back end draws the eyes into the two colour
// attachments of an FBO of the window's size instead, dumped as DIR/left and DIR/right.
// --probe-stereo (glcave run --window): open the wall's window as above, print
// "probe-stereo granted" or "probe-stereo refused: WHY" and exit 0 or 3, before any network.
// --no-scale-offscreen (or GLCAVE_SCALE_OFFSCREEN=0) keeps screen-sized offscreen images at the
// master's size on a wall of another resolution (docs/cave-config.md "Offscreen passes").
// Ends on the master's Bye, after N frames, or when no data came for --timeout-ms (exit 1).
// A master that restarts (a new FDP session after the old one went silent) is followed: the
// slave drops the old session's GL state and replays the new one. With --persist (a CAVE
// node's service) it also outlives the master's Bye and --timeout-ms, waiting for the next.
// Prints one "slave key=value ..." summary line.
// A slave that starts while the master is running (or is restarted) joins late: it asks the
// master's journal server (--journal-port, default the stream's port + 1) for the state
// journal and replays from the frame after it (docs/gl-stream.md "Late join"); --no-late-join
// replays from the first frame heard instead.
// Status reports to the operator's console (docs/console.md), off by default:
//   --status-to A.B.C.D:PORT [--status-interval-ms N] [--thumbnail PX]
// or the CAVE config's console.status (with --config ... --wall).
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "common/cave_config.h"
#include "common/cli.h"
#include "common/swap_priority.h"
#include "protocol/barrier_wait.h"
#include "protocol/control_gate.h"
#include "protocol/fdp_endpoint.h"
#include "slave/display.h"
#include "slave/late_join.h"
#include "slave/replay_file.h"
#include "slave/status_reporter.h"

using namespace glcave;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: glcave-slave --name NAME [--group G --port P --interface IP | --config "
               "FILE ...] [--dump DIR] [--frames N] [--backend egl|osmesa|glfw] [--fullscreen] "
               "[--timeout-ms N] [--persist] [--journal-port P] [--no-late-join] [--dump-every N]\n"
               "                    [--pass-times] [--no-swap-finish] [--no-scale-offscreen] "
               "[--emulate-quad-buffer] [--probe-stereo]\n"
               "                    [--config CAVE.json --wall NAME [--eye left|right|centre] "
               "[--stereo mono|side-by-side|top-bottom|anaglyph]]\n"
               "  replays the GL stream of a program running under the glcave shim "
               "(GLCAVE_STREAM=1, GLCAVE_EXPECT=NAME)\n");
  return 2;
}

int fail(const std::string& name, const std::string& message, int code) {
  std::fprintf(stderr, "glcave-slave%s%s: %s\n", name.empty() ? "" : " ", name.c_str(),
               message.c_str());
  return code;
}

}  // namespace

// The operator's Restart on a cluster: say goodbye (the master drops this wall from its
// barrier at once), then run this program again with the same arguments; the new process
// (a new boot id) joins the running session late through the journal.
void restartSelf(const std::string& name, fdp::FdpReceiver& rx, char** argv) {
  rx.leave("restarted by the operator");
  std::fprintf(stderr, "glcave-slave %s: starting again\n", name.c_str());
  std::fflush(stderr);
  std::fflush(stdout);
  execv("/proc/self/exe", argv);
  std::fprintf(stderr, "glcave-slave %s: cannot start again (%s): going on\n", name.c_str(),
               std::strerror(errno));
}

int main(int argc, char** argv) {
  const fdp::Micros process_start = fdp::monotonicMicros();
  // Messages are assembled on the FDP thread and freed on this one: with glibc's default of
  // an arena per thread the freed space scatters and the RSS creeps up over long runs. Two
  // arenas, and the free memory handed back every 10 s (GLCAVE_MALLOC_TRIM=0: neither).
  const bool trim = std::getenv("GLCAVE_MALLOC_TRIM") == nullptr ||
                    std::string(std::getenv("GLCAVE_MALLOC_TRIM")) != "0";
  if (trim) mallopt(M_ARENA_MAX, 2);
  fdp::Micros next_trim = process_start + 10'000'000;
  fdp::Micros first_swap = 0;  // when this node swapped its first frame
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    usage();
    return 0;
  }
  std::set<std::string> valued = kNetOptions;
  for (const char* o :
       {"name", "dump", "frames", "backend", "timeout-ms", "wall", "eye", "barrier", "swap-log",
        "stereo", "status-to", "status-interval-ms", "thumbnail", "journal-port", "dump-every"})
    valued.insert(o);
  Args args(argc, argv, 1, valued,
            {"fullscreen", "persist", "no-late-join", "pass-times", "no-swap-finish",
             "no-scale-offscreen", "emulate-quad-buffer", "probe-stereo"});
  if (!args.ok()) return fail("", args.error(), 2), usage();
  std::string name = args.str("name");
  replay::FileReplayOptions opt;
  opt.dump_dir = args.str("dump");
  opt.max_frames = args.size("frames", 0);
  opt.dump_every = args.size("dump-every", 1);
  opt.pass_times = args.has("pass-times");
  int timeout_ms = static_cast<int>(args.size("timeout-ms", 0));
  slave::DisplayConfig dc;
  dc.backend = args.str("backend", "egl");
  dc.fullscreen = args.has("fullscreen");
  dc.title = "glcave " + name;
  if (!args.ok()) return fail(name, args.error(), 2);
  if (name.empty())
    return fail(name, "--name is required (the master's GLCAVE_EXPECT names it)", 2);
  const bool emulate_quad = args.has("emulate-quad-buffer");
  if (emulate_quad && dc.backend != "glfw")
    return fail(name, "--emulate-quad-buffer needs --backend glfw (the window back end)", 2);
  std::string err;
  auto net = netConfigFromArgs(args, &err);
  if (!net) return fail(name, err, 2);
  if (emulate_quad && !args.has("wall"))
    return fail(name, "--emulate-quad-buffer needs a quad-buffer wall (--config ... --wall)", 2);
  bool quad_wall = false;  // a quad-buffer wall drawn by this one process
  slave::StatusReporterConfig sc;
  sc.node = name;
  sc.to = args.str("status-to");
  sc.interface_addr = net->interface_addr;
  sc.ttl = net->ttl;
  // A CAVE wall: --config is then the CAVE file (its "net" section gave the network above).
  if (args.has("wall")) {
    if (!args.has("config")) return fail(name, "--wall needs --config CAVE.json", 2);
    auto cave = cave::loadCaveConfig(args.str("config"), &err);
    if (!cave) return fail(name, err, 2);
    auto view = slave::wallViewFromConfig(*cave, args.str("wall"), args.str("eye", "centre"), &err);
    if (!view) return fail(name, err, 2);
    slave::WallViewConfig& wv = *view;
    if (args.has("stereo")) {
      auto mode = cave::parseStereo(args.str("stereo"));
      if (!mode || *mode == cave::Stereo::kSeparate || *mode == cave::Stereo::kQuadBuffer)
        return fail(name,
                    "--stereo " + args.str("stereo") +
                        ": expected mono, side-by-side, top-bottom or anaglyph (the modes one "
                        "slave draws; separate and quad-buffer take a slave per eye)",
                    2);
      if (wv.eye != cave::Eye::kCentre)
        return fail(name, "--stereo with --eye " + args.str("eye") + ": one eye is drawn mono", 2);
      wv.wall.stereo = *mode;
    }
    if (args.has("no-scale-offscreen")) wv.scale_offscreen = false;
    const cave::Wall* w = &wv.wall;
    quad_wall = w->stereo == cave::Stereo::kQuadBuffer && wv.eye == cave::Eye::kCentre;
    if (quad_wall && dc.backend != "glfw")
      std::fprintf(stderr,
                   "glcave-slave %s: wall %s is quad-buffer, but the %s back end has no stereo "
                   "buffers: drawn mono (run a slave per eye with --eye left|right)\n",
                   name.c_str(), w->name.c_str(), dc.backend.c_str());
    if (emulate_quad && !quad_wall)
      return fail(
          name,
          "--emulate-quad-buffer: wall " + w->name +
              (wv.eye == cave::Eye::kCentre ? " is not quad-buffer" : " is drawn for one eye"),
          2);
    // A window asks for left and right buffers (or emulates them: --emulate-quad-buffer).
    dc.stereo = quad_wall && dc.backend == "glfw";
    dc.emulate_quad_buffer = emulate_quad;
    sc.wall = w->name;
    sc.eye = static_cast<uint8_t>(wv.eye == cave::Eye::kLeft    ? 1
                                  : wv.eye == cave::Eye::kRight ? 2
                                                                : 0);
    if (sc.to.empty()) sc.to = cave->console.status;
    sc.interval_ms = cave->console.interval_ms;
    sc.thumbnail = cave->console.thumbnail;
    opt.wall = wv;
    dc.width = w->width;
    dc.height = w->height;
  }

  sc.interval_ms = static_cast<int>(args.size("status-interval-ms", sc.interval_ms));
  sc.thumbnail = static_cast<int>(args.size("thumbnail", sc.thumbnail));
  if (!args.ok()) return fail(name, args.error(), 2);
  if (sc.interval_ms < 50 || sc.interval_ms > 5000)
    return fail(name, "--status-interval-ms " + std::to_string(sc.interval_ms) + ": need 50..5000",
                2);
  if (sc.thumbnail != 0 && (sc.thumbnail < 16 || sc.thumbnail > status::kMaxThumbSide))
    return fail(name, "--thumbnail " + std::to_string(sc.thumbnail) + ": need 0 or 16..128", 2);
  std::unique_ptr<slave::StatusReporter> reporter;
  if (!sc.to.empty()) {
    reporter = slave::StatusReporter::open(sc, &err);
    if (!reporter) return fail(name, "--status-to: " + err, 2);
  }

  auto display = slave::Display::create(dc, &err);
  if (!display) return fail(name, err, 1);
  if (dc.stereo && display->quadBuffer())
    std::fprintf(
        stderr, "glcave-slave %s: wall %s: quad-buffer stereo, both eyes in one %s\n", name.c_str(),
        opt.wall->wall.name.c_str(),
        dc.emulate_quad_buffer
            ? "emulated window (an FBO's colour attachments 0 and 1, --emulate-quad-buffer)"
            : "stereo window (GL_BACK_LEFT, GL_BACK_RIGHT)");
  else if (dc.stereo)
    std::fprintf(stderr,
                 "glcave-slave %s: wall %s is quad-buffer, but this display has no stereo visual "
                 "(%s): drawn mono (run a slave per eye with --eye left|right)\n",
                 name.c_str(), opt.wall->wall.name.c_str(), display->stereoRefused().c_str());
  if (args.has("probe-stereo")) {  // glcave run --window: one stereo slave or one per eye
    const bool granted = dc.stereo && display->quadBuffer();
    std::printf("probe-stereo %s\n",
                granted ? "granted"
                : dc.stereo
                    ? ("refused: " + display->stereoRefused()).c_str()
                    : "refused: not a quad-buffer wall drawn for both eyes on --backend glfw");
    return granted ? 0 : 3;
  }
  fdp::ReceiverConfig rc;
  rc.name = name;
  auto rx = fdp::FdpReceiver::open(*net, rc, &err);
  if (!rx) return fail(name, err, 1);
  std::fprintf(
      stderr, "glcave-slave %s: listening on %s:%u (%s backend%s)\n", name.c_str(),
      net->group.c_str(), net->port, display->name(),
      opt.wall ? (", wall " + opt.wall->wall.name + " " + cave::stereoName(opt.wall->wall.stereo))
                     .c_str()
               : "");

  // Swap lock (--barrier master,front,...): swap only when every node has the frame.
  std::unique_ptr<noglp::SwapBarrier> barrier;
  std::vector<std::string> barrier_nodes;
  FILE* swap_log = nullptr;
  if (args.has("barrier")) {
    barrier_nodes = args.list("barrier");
    if (std::find(barrier_nodes.begin(), barrier_nodes.end(), name) == barrier_nodes.end())
      barrier_nodes.push_back(name);
    barrier = std::make_unique<noglp::SwapBarrier>(name, barrier_nodes);
  }
  const std::string base_dump = opt.dump_dir;
  if (args.has("swap-log")) {
    swap_log = std::fopen(args.str("swap-log").c_str(), "w");
    if (!swap_log) return fail(name, "--swap-log " + args.str("swap-log") + ": cannot write", 2);
  }
  // A cluster console's Restart (docs/console.md): a Control naming this node and this
  // process's boot id; acted on once (protocol/control_gate.h), between frames.
  uint64_t last_frame = 0;
  bool restart_asked = false;
  noglp::ControlGate control_gate;
  noglp::ControlSink on_control = [&](const noglp::Control& c, uint32_t source) {
    if (c.kind != noglp::Control::Kind::kRestart || c.node != name) return;
    if (!reporter || c.boot != reporter->boot()) {
      std::fprintf(stderr,
                   "glcave-slave %s: a restart for boot %08x, this process is %08x: ignored\n",
                   name.c_str(), c.boot, reporter ? reporter->boot() : 0u);
      return;
    }
    std::string why;
    auto v = control_gate.check(source, c, last_frame, &why);
    if (v == noglp::ControlGate::Verdict::kRefused)
      std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), why.c_str());
    if (v != noglp::ControlGate::Verdict::kApply) return;
    std::fprintf(stderr, "glcave-slave %s: restart asked by '%s' (control %u)\n", name.c_str(),
                 c.from.substr(0, 64).c_str(), c.counter);
    restart_asked = true;
  };
  // net.swap_priority: SCHED_FIFO from the barrier to the swap (common/swap_priority.h).
  SwapPriority swap_priority(net->swap_priority, [&](const std::string& line) {
    std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), line.c_str());
  });
  swap_priority.addThread(rx->ioThreadId());
  // The frame is rendered to the end (glFinish) before this node says Ready, so the swap
  // after the release only presents it: without that llvmpipe (and a GPU) renders the frame
  // during or after the swap call, each node as late as its own load makes it, and the
  // frames appear that far apart however close the releases are. --no-swap-finish: not.
  // With the finish the swap call is short, so the swap priority is held until it returns.
  const bool swap_finish = !args.has("no-swap-finish");
  void (*gl_finish)() = nullptr;
  const slave::Display* finish_of = nullptr;  // the display gl_finish was looked up on
  // The swap log's line of a frame (docs/performance.md "Swap barrier"), written once the
  // swap has returned: frame, release, replayed, finished, Ready sent, swap returned (each
  // monotonic microseconds), whose Ready opened the barrier, for which frame, the Readys sent
  // and the sleeps of the wait.
  noglp::BarrierTrace trace;
  fdp::Micros replayed_at = 0, finished_at = 0, swap_at = 0;
  opt.before_swap = [&](uint64_t frame) {
    replayed_at = finished_at = fdp::monotonicMicros();
    if (barrier && swap_finish) {
      if (finish_of != display.get()) {
        gl_finish = reinterpret_cast<void (*)()>(display->getProcAddress("glFinish"));
        finish_of = display.get();
      }
      if (gl_finish) gl_finish();
      finished_at = fdp::monotonicMicros();
    }
    if (!first_swap) first_swap = finished_at;
    trace = {};
    if (barrier) swap_priority.raise();
    if (barrier)
      noglp::waitAtBarrier(
          *barrier, *rx, [&](std::span<const uint8_t> m) { rx->sendOob(m); }, frame,
          [](const std::string&) {},
          [&](const std::string& line) {
            std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), line.c_str());
          },
          on_control, &trace);
    last_frame = frame;
    swap_at = fdp::monotonicMicros();
    // The swap is issued now; it (unless it only presents) and the next frame run as usual.
    if (!swap_finish) swap_priority.lower();
    if (reporter) reporter->onSwap(frame, swap_at - finished_at);
  };
  opt.after_swap = [&](uint64_t frame) {
    swap_priority.lower();
    if (!swap_log) return;
    std::fprintf(swap_log, "%llu %lld %lld %lld %lld %lld %s %llu %u %u\n",
                 static_cast<unsigned long long>(frame), static_cast<long long>(swap_at),
                 static_cast<long long>(replayed_at), static_cast<long long>(finished_at),
                 static_cast<long long>(trace.ready_sent_us),
                 static_cast<long long>(fdp::monotonicMicros()), trace.opened_by.c_str(),
                 static_cast<unsigned long long>(trace.opened_by_frame), trace.readys_sent,
                 trace.waits);
  };
  if (reporter)
    opt.after_frame = [&](const noglp::FrameBegin& b, const std::function<Image()>& read) {
      reporter->setHead(b.head.position, b.head.orientation);
      std::vector<status::TrackedBody> tracked;
      for (const auto& t : b.tracked)
        tracked.push_back({t.body, t.pose.position, t.pose.orientation});
      reporter->setTracked(std::move(tracked));
      fdp::Micros now = fdp::monotonicMicros();
      if (reporter->thumbnailDue(now)) reporter->sendThumbnail(now, b.frame, read());
    };
  auto replay_ptr = std::make_unique<replay::StreamReplay>(*display, opt);
  uint64_t messages = 0, bytes = 0, errors = 0;
  uint32_t session = 0;  // the master session being replayed (0: none yet)
  int sessions = 0;
  const bool persist = args.has("persist");
  const bool late_join = !args.has("no-late-join");
  const uint16_t journal_port =
      static_cast<uint16_t>(args.size("journal-port", static_cast<size_t>(net->port) + 1));
  std::unique_ptr<slave::LateJoin> join;  // a late join in progress
  bool fresh_session = true;              // no message of this session replayed yet
  uint64_t skip_until = 0;                // after a join: frames the journal covered
  fdp::Micros join_started = 0;
  std::string join_line;  // the summary's late-join figures
  int rejoins = 0;        // starts over after messages were lost for good
  fdp::Micros t0 = 0;
  int code = 0;
  std::string last_error;
  auto report = [&](status::State state, bool force) {
    if (!reporter || (!force && !reporter->due(fdp::monotonicMicros()))) return;
    auto r = replay_ptr->report();
    auto st = rx->stats();
    slave::StatusCounters c;
    c.frames = r.frames;
    c.frames_failed = r.frames_failed;
    c.decode_errors = errors;
    c.raw_bytes = r.raw_bytes;
    c.message_bytes = bytes;
    c.datagram_bytes = st.socket.bytes_received;
    c.nacks_sent = st.receiver.nacks_sent;
    c.repairs = st.receiver.nacked_seqs;
    c.lost = st.receiver.lost_messages;
    reporter->tick(fdp::monotonicMicros(), state, c,
                   last_error.empty() ? r.first_error : last_error, force);
  };
  // The next message; with a reporter, waits in steps of its interval so reports go on
  // while no data comes (the same overall --timeout-ms).
  uint32_t msg_session = 0;
  bool sender_lost = false;  // the transport said the master went silent (no heartbeats)
  bool said_quiet = false;   // logged that the master is alive but sends no frames
  auto next = [&]() -> std::optional<std::vector<uint8_t>> {
    if (!reporter) return rx->receive(timeout_ms > 0 ? timeout_ms : -1, &msg_session);
    fdp::Micros start = fdp::monotonicMicros();
    for (;;) {
      int wait = reporter->intervalMs();
      if (timeout_ms > 0) {
        int64_t left = timeout_ms - (fdp::monotonicMicros() - start) / 1000;
        if (left <= 0) return std::nullopt;
        wait = static_cast<int>(std::min<int64_t>(wait, left));
      }
      auto m = rx->receive(wait, &msg_session);
      report(
          m ? status::State::kRunning : (t0 ? status::State::kWaiting : status::State::kStarting),
          false);
      if (m) return m;
    }
  };
  report(status::State::kStarting, true);
  // A new master session (the master restarted, or with --persist the next program after a
  // Bye): everything of the old one goes (its GL objects with the display, the barrier's
  // frame numbers), and dumps of session k > 1 go to DIR/session-k.
  // rejoin: the same session again (after messages were lost for good): dumps stay where
  // they were, numbered by the master's frames.
  auto startOver = [&](uint32_t new_session, bool rejoin = false) {
    sender_lost = false;
    if (!rejoin) {
      ++sessions;
      std::fprintf(stderr, "glcave-slave %s: master session %u%s: starting over\n", name.c_str(),
                   new_session, session ? (" replaces " + std::to_string(session)).c_str() : "");
    }
    replay_ptr.reset();
    display.reset();
    display = slave::Display::create(dc, &err);
    if (!display) return false;
    if (!base_dump.empty() && !rejoin)
      opt.dump_dir = base_dump + "/session-" + std::to_string(sessions);
    if (barrier) barrier = std::make_unique<noglp::SwapBarrier>(name, barrier_nodes);
    replay_ptr = std::make_unique<replay::StreamReplay>(*display, opt);
    join.reset();
    fresh_session = true;
    skip_until = 0;
    return true;
  };
  auto feedReplay = [&](std::vector<uint8_t>& msg) {
    if (skip_until) {  // the journal covered this frame: wait for the next FrameBegin
      if (slave::frameBeginNumber(msg) <= skip_until) return;
      skip_until = 0;
    }
    ++messages;
    bytes += msg.size();
    if (!replay_ptr->feed(msg, &err)) {
      ++errors;
      last_error = err;
      std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), err.c_str());
    }
  };
  // A late join: once the journal came, its state is replayed and the frames after it follow.
  auto finishJoin = [&](slave::LateJoin::Step step) {
    auto following = join->takeFollowing();
    double ms = static_cast<double>(fdp::monotonicMicros() - join_started) / 1000.0;
    if (step == slave::LateJoin::Step::kReady) {
      const auto& st = join->state();
      if (!replay_ptr->applyState(st.records, st.frame, &err, /*read_back=*/true)) {
        ++errors;
        last_error = err;
        std::fprintf(stderr, "glcave-slave %s: journal: %s\n", name.c_str(), err.c_str());
      }
      skip_until = st.frame;
      char line[256];
      std::snprintf(line, sizeof line,
                    " joined_at_frame=%llu first_frame_heard=%llu journal_bytes=%zu "
                    "journal_wire_bytes=%llu join_ms=%.0f",
                    static_cast<unsigned long long>(st.frame + 1),
                    static_cast<unsigned long long>(join->firstFrame()), st.records.size(),
                    static_cast<unsigned long long>(st.wire_bytes), ms);
      join_line = line;
      std::fprintf(stderr,
                   "glcave-slave %s: joined the running session at frame %llu: journal of "
                   "%zu bytes (%llu on the wire) in %.0f ms\n",
                   name.c_str(), static_cast<unsigned long long>(st.frame + 1), st.records.size(),
                   static_cast<unsigned long long>(st.wire_bytes), ms);
    } else {
      std::fprintf(stderr,
                   "glcave-slave %s: no state journal (%s): replaying from frame %llu without "
                   "the objects made before it\n",
                   name.c_str(), join->error().c_str(),
                   static_cast<unsigned long long>(join->firstFrame()));
      last_error = "late join without the journal: " + join->error();
    }
    join.reset();
    for (auto& msg : following) feedReplay(msg);
  };
  for (;;) {
    if (replay_ptr->done()) {
      if (!persist || !replay_ptr->byeSeen()) break;
      // --persist: the program ended; wait for the next one.
      if (!startOver(0)) return fail(name, err, 1);
      session = 0;
      t0 = 0;
    }
    if (join) {  // joining late: poll the journal fetch while the stream goes on
      auto step = join->poll();
      if (step != slave::LateJoin::Step::kWaiting) {
        finishJoin(step);
        continue;
      }
      uint32_t s = 0;
      auto jm = rx->receive(20, &s);
      for (auto& e : rx->takeEvents())
        if (e.kind != fdp::Event::Kind::kOob)
          std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), e.text.c_str());
        else
          noglp::routeOob(e.payload, e.source, nullptr, on_control, [](const std::string&) {});
      if (jm && s == session) join->feed(std::move(*jm));
      if (jm && s != session) {  // another master took over meanwhile
        if (!startOver(s)) return fail(name, err, 1);
        session = s;
      }
      continue;
    }
    if (trim && fdp::monotonicMicros() >= next_trim) {
      malloc_trim(0);
      next_trim = fdp::monotonicMicros() + 10'000'000;
    }
    // Before the first message the master may not have started yet: wait as long as asked.
    auto m = next();
    if (m) said_quiet = false;
    // The transport's events: logged; Readys heard while replaying go to the barrier.
    bool data_lost = false;
    for (auto& e : rx->takeEvents()) {
      if (e.kind == fdp::Event::Kind::kDataLost) data_lost = true;
      if (e.kind == fdp::Event::Kind::kSenderLost) sender_lost = true;
      if (e.kind == fdp::Event::Kind::kSenderBack) sender_lost = false;
      if (e.kind != fdp::Event::Kind::kOob) {
        std::fprintf(stderr, "glcave-slave %s: %s\n", name.c_str(), e.text.c_str());
      } else {
        noglp::routeOob(e.payload, e.source, barrier.get(), on_control, [](const std::string&) {});
      }
    }
    if (restart_asked) {
      restart_asked = false;
      restartSelf(name, *rx, argv);
    }
    if (!m) {
      if (persist) continue;  // a CAVE node waits for its master as long as it takes
      // A master that sends no frames but whose heartbeats still come is alive (paused by
      // the operator, or a program waiting for input): keep waiting for it.
      if (!sender_lost && rx->welcomed()) {
        if (!said_quiet)
          std::fprintf(stderr,
                       "glcave-slave %s: no frame for %d ms, but the master is alive "
                       "(paused?): waiting\n",
                       name.c_str(), timeout_ms);
        said_quiet = true;
        continue;
      }
      auto r = replay_ptr->report();
      fail(name,
           "no data for " + std::to_string(timeout_ms) + " ms after " + std::to_string(r.frames) +
               " frames",
           1);
      code = 1;
      last_error = "no data for " + std::to_string(timeout_ms) + " ms";
      break;
    }
    if (data_lost && session != 0 && msg_session == session) {
      // Cut off for longer than the master keeps data (a partition, a long stall): the GL
      // state is broken from here. Start over in the same session and join it late again.
      ++rejoins;
      std::fprintf(stderr,
                   "glcave-slave %s: messages lost for good: rebuilding the state from the "
                   "master's journal\n",
                   name.c_str());
      if (!startOver(session, true)) return fail(name, err, 1);
    }
    if (session == 0) {
      session = msg_session;
      if (sessions == 0) sessions = 1;
    } else if (msg_session != session) {
      if (!startOver(msg_session)) return fail(name, err, 1);
      session = msg_session;
    }
    if (t0 == 0) t0 = fdp::monotonicMicros();
    if (fresh_session) {
      fresh_session = false;
      // The session began before this node heard it: join late, with the journal.
      bool from_start = slave::noglpType(*m) == static_cast<uint8_t>(noglp::MessageType::kHello) ||
                        slave::frameBeginNumber(*m) == 1;
      auto host = rx->senderHost();
      if (!from_start && late_join && host) {
        slave::LateJoin::Options jo;
        jo.host = *host;
        jo.port = journal_port;
        jo.session = session;
        jo.key = net->key;
        join = std::make_unique<slave::LateJoin>(jo);
        join_started = fdp::monotonicMicros();
        std::fprintf(stderr,
                     "glcave-slave %s: the session is running already: asking %s:%u for its "
                     "state journal\n",
                     name.c_str(), host->c_str(), journal_port);
        join->feed(std::move(*m));
        continue;
      }
    }
    feedReplay(*m);
  }
  {
    auto r = replay_ptr->report();
    report(code || r.frames_failed || errors ? status::State::kFailed : status::State::kEnded,
           true);
  }
  double secs = t0 ? static_cast<double>(fdp::monotonicMicros() - t0) / 1e6 : 0;
  rx->leave(replay_ptr->byeSeen() ? "end of stream" : "frame limit reached");
  auto r = replay_ptr->report();
  auto st = rx->stats();
  double frames = static_cast<double>(r.frames);
  std::string pass_line;  // --pass-times: each eye pass to glFinish
  if (!r.pass_ms.empty()) {
    auto [median, most] = replay::medianAndMax(r.pass_ms);
    char b[128];
    std::snprintf(b, sizeof b, " passes_timed=%zu pass_ms_median=%.2f pass_ms_max=%.2f",
                  r.pass_ms.size(), median, most);
    pass_line = b;
  }
  std::printf(
      "slave name=%s frames=%llu failed=%llu commands=%llu seconds=%.2f fps=%.1f messages=%llu "
      "message_bytes=%llu bytes_per_frame=%.0f raw_bytes_per_frame=%.0f datagram_bytes=%llu "
      "repairs_asked=%llu held_max=%zu queued_max_bytes=%zu decode_errors=%llu frames_hidden=%llu "
      "bye=%d "
      "first_frame_ms=%.0f rejoins=%d offscreen_scaled=%llu offscreen_restored=%llu "
      "eye_passes=%llu quad_buffer=%d eye_buffers_mapped=%llu eye_buffers_dropped=%llu%s%s\n",
      name.c_str(), static_cast<unsigned long long>(r.frames),
      static_cast<unsigned long long>(r.frames_failed), static_cast<unsigned long long>(r.commands),
      secs, secs > 0 ? frames / secs : 0.0, static_cast<unsigned long long>(messages),
      static_cast<unsigned long long>(bytes),
      frames > 0 ? static_cast<double>(bytes) / frames : 0.0,
      frames > 0 ? static_cast<double>(r.raw_bytes) / frames : 0.0,
      static_cast<unsigned long long>(st.socket.bytes_received),
      static_cast<unsigned long long>(st.receiver.nacked_seqs), st.receiver.max_held,
      st.receiver.max_queued_bytes, static_cast<unsigned long long>(errors),
      static_cast<unsigned long long>(r.frames_hidden), replay_ptr->byeSeen() ? 1 : 0,
      first_swap ? static_cast<double>(first_swap - process_start) / 1000.0 : -1.0, rejoins,
      static_cast<unsigned long long>(r.offscreen_scaled),
      static_cast<unsigned long long>(r.offscreen_restored),
      static_cast<unsigned long long>(r.eye_passes), r.quad_buffer ? 1 : 0,
      static_cast<unsigned long long>(r.eye_buffers_mapped),
      static_cast<unsigned long long>(r.eye_buffers_dropped), join_line.c_str(), pass_line.c_str());
  if (swap_log) std::fclose(swap_log);
  if (code) return code;
  return r.frames_failed || errors ? 1 : 0;
}
