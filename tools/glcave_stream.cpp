// glcave-stream: NOGLP frames over FDP with the swap barrier, between a master and walls.
// Until the netdriver records real GL programs, the master sends synthetic GL command
// frames (common/synthetic_gl.h); the walls decode them and swap together.
//   glcave-stream master [net options] --walls front,left,... [--frames N] [--codec lz4]
//                        [--calls N] [--fps F] [--swap-log FILE] [--barrier-timeout-ms N]
//   glcave-stream wall [net options] --name NAME --nodes master,front,... [--swap-log FILE]
//                      [--render-us N] [--die-after FRAME]
//   glcave-stream spread LOG...   (per-frame spread of swap times across nodes)
// Every node prints one "key=value" summary line at the end.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "common/cli.h"
#include "common/swap_priority.h"
#include "common/swap_spread.h"
#include "common/synthetic_gl.h"
#include "common/tracking.h"
#include "protocol/barrier_wait.h"
#include "protocol/fdp_endpoint.h"
#include "protocol/noglp.h"
#include "protocol/swap_barrier.h"

using namespace glcave;
using fdp::Micros;
using fdp::monotonicMicros;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: glcave-stream master [net options] --walls NAME,... [--frames N] "
               "[--codec C] [--calls N] [--fps F] [--swap-log FILE] [--barrier-timeout-ms N]\n"
               "                            [--head-log POSES.csv|.jsonl]\n"
               "       glcave-stream wall [net options] --name NAME --nodes NAME,... "
               "[--swap-log FILE] [--render-us N] [--die-after FRAME]\n"
               "       glcave-stream spread LOG...\n");
  return 2;
}

// Per-frame swap times of one node, written as "frame microseconds" lines.
class SwapLog {
 public:
  explicit SwapLog(const std::string& path) {
    if (!path.empty()) out_.open(path);
  }
  // "frame microseconds x y z qx qy qz qw": when it swapped, and the head pose it used.
  void add(uint64_t frame, Micros t, const noglp::HeadPose& h) {
    if (!out_) return;
    out_ << frame << ' ' << t;
    for (float v : h.position) out_ << ' ' << v;
    for (float v : h.orientation) out_ << ' ' << v;
    out_ << '\n';
  }

 private:
  std::ofstream out_;
};

// Waits at the swap barrier for `frame` (protocol/barrier_wait.h), logging to stderr, with
// the thread at `priority` (net.swap_priority) from here until the caller's lower() once it
// swaps.
template <class Endpoint, class Drop>
Micros barrierWait(noglp::SwapBarrier& barrier, Endpoint& ep, uint64_t frame, Drop drop,
                   SwapPriority& priority) {
  priority.raise();
  return noglp::waitAtBarrier(
      barrier, ep, [&](std::span<const uint8_t> m) { ep.sendOob(m); }, frame,
      [&](const std::string& node) { drop(node); },
      [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
}

std::vector<std::string> withMaster(std::vector<std::string> walls) {
  walls.insert(walls.begin(), "master");
  return walls;
}

int runMaster(Args& args, const NetConfig& net) {
  auto walls = args.list("walls");
  uint64_t frames = args.size("frames", 300);
  int calls = static_cast<int>(args.size("calls", 4000));
  double fps = args.number("fps", 0);
  int64_t barrier_timeout = static_cast<int64_t>(args.size("barrier-timeout-ms", 500)) * 1000;
  std::string codec_text = args.str("codec", "lz4");
  std::string head_log = args.str("head-log");
  if (!args.ok())
    return std::fprintf(stderr, "glcave-stream master: %s\n", args.error().c_str()), 2;
  if (walls.empty()) return std::fprintf(stderr, "glcave-stream master: --walls is required\n"), 2;
  std::string err;
  auto codec = noglp::parseCodecSpec(codec_text, &err);
  if (!codec) return std::fprintf(stderr, "glcave-stream master: --codec: %s\n", err.c_str()), 2;

  auto tx = fdp::FdpSender::open(net, fdp::SenderConfig{}, &err);
  if (!tx) return std::fprintf(stderr, "glcave-stream master: %s\n", err.c_str()), 1;
  if (!tx->waitForMembers(walls, 15000)) {
    std::fprintf(stderr, "glcave-stream master: not every wall joined within 15 s\n");
    return 1;
  }
  for (auto& e : tx->takeEvents()) std::fprintf(stderr, "%s\n", e.text.c_str());

  noglp::FrameWriter writer(*codec, [&](std::vector<uint8_t>&& m) {
    if (!tx->send(m, 10000, &err)) std::fprintf(stderr, "glcave-stream master: %s\n", err.c_str());
  });
  writer.writeHello("master");
  noglp::SwapBarrier barrier("master", withMaster(walls),
                             noglp::SwapBarrier::Options{5'000, barrier_timeout});
  SwapLog log(args.str("swap-log"));
  SwapPriority priority(net.swap_priority, [](const std::string& line) {
    std::fprintf(stderr, "glcave-stream master: %s\n", line.c_str());
  });
  priority.addThread(tx->ioThreadId());
  auto drop = [&](const std::string& node) {
    tx->dropMember(node, "swap barrier timeout", 400'000);  // as the shim: spare a live one
  };
  // The head: a recorded log replayed at its own timing, or a walk around the CAVE centre.
  std::unique_ptr<tracking::PoseSource> head;
  if (!head_log.empty()) {
    auto poses = tracking::loadPoseLog(head_log, tracking::QuatOrder::kXyzw, &err);
    if (!poses) return std::fprintf(stderr, "glcave-stream master: %s\n", err.c_str()), 2;
    head = tracking::logSource(std::move(*poses), false);
  } else {
    head = tracking::circlePath({0, 1.7, 0}, 0.4, 8.0);
  }

  Micros t0 = monotonicMicros();
  uint64_t commands = 0;
  std::vector<double> waits;
  for (uint64_t f = 1; f <= frames; ++f) {
    noglp::FrameBegin begin;
    begin.frame = f;
    begin.master_time_us = monotonicMicros() - t0;
    tracking::Pose pose = head->at(begin.master_time_us);
    begin.head.position = {float(pose.position.x), float(pose.position.y), float(pose.position.z)};
    begin.head.orientation = {float(pose.orientation.x), float(pose.orientation.y),
                              float(pose.orientation.z), float(pose.orientation.w)};
    writer.beginFrame(begin);
    uint32_t n = 0;
    auto bytes = synthetic::syntheticFrame(f, calls, &n);
    writer.append(bytes, n);
    writer.endFrame();
    commands += n;
    waits.push_back(double(barrierWait(barrier, *tx, f, drop, priority)) / 1000);
    log.add(f, monotonicMicros(), begin.head);
    priority.lower();
    if (fps > 0) {
      Micros due = t0 + static_cast<Micros>(double(f) * 1e6 / fps);
      Micros now = monotonicMicros();
      if (due > now) std::this_thread::sleep_for(std::chrono::microseconds(due - now));
    }
  }
  size_t walls_live = tx->members().size();
  writer.writeBye("end of stream");
  tx->flush(10000);
  double secs = double(monotonicMicros() - t0) / 1e6;
  auto st = tx->stats();
  const auto& ws = writer.stats();
  std::sort(waits.begin(), waits.end());
  std::printf(
      "master frames=%llu seconds=%.2f fps=%.1f commands=%llu raw_MB=%.1f compressed_MB=%.1f "
      "ratio=%.2f codec=%s wire_MB=%.1f wire_MBps=%.1f retransmits=%llu barrier_wait_ms_p50=%.2f "
      "barrier_wait_ms_p99=%.2f barrier_timeouts=%llu walls_live=%zu swap_priority=%d\n",
      (unsigned long long)frames, secs, double(frames) / secs, (unsigned long long)commands,
      double(ws.raw_bytes) / 1e6, double(ws.payload_bytes) / 1e6,
      double(ws.raw_bytes) / double(std::max<uint64_t>(1, ws.payload_bytes)),
      noglp::codecName(*codec).c_str(), double(st.socket.bytes_sent) / 1e6,
      double(st.socket.bytes_sent) / 1e6 / secs, (unsigned long long)st.sender.retransmits,
      waits[waits.size() / 2], waits[waits.size() * 99 / 100],
      (unsigned long long)barrier.stats().timeouts, walls_live,
      priority.timesRaised() ? priority.priority() : 0);
  return 0;
}

int runWall(Args& args, const NetConfig& net) {
  std::string name = args.str("name");
  auto nodes = args.list("nodes");
  Micros render_us = static_cast<Micros>(args.size("render-us", 0));
  uint64_t die_after = args.size("die-after", 0);
  int64_t barrier_timeout = static_cast<int64_t>(args.size("barrier-timeout-ms", 500)) * 1000;
  if (!args.ok()) return std::fprintf(stderr, "glcave-stream wall: %s\n", args.error().c_str()), 2;
  if (name.empty() || nodes.empty())
    return std::fprintf(stderr, "glcave-stream wall: --name and --nodes are required\n"), 2;
  fdp::ReceiverConfig rc;
  rc.name = name;
  std::string err;
  auto rx = fdp::FdpReceiver::open(net, rc, &err);
  if (!rx) return std::fprintf(stderr, "glcave-stream wall %s: %s\n", name.c_str(), err.c_str()), 1;
  noglp::SwapBarrier barrier(name, nodes, noglp::SwapBarrier::Options{5'000, barrier_timeout});
  SwapLog log(args.str("swap-log"));
  SwapPriority priority(net.swap_priority, [&](const std::string& line) {
    std::fprintf(stderr, "glcave-stream wall %s: %s\n", name.c_str(), line.c_str());
  });
  priority.addThread(rx->ioThreadId());

  uint64_t frames = 0, bytes = 0, commands = 0, errors = 0;
  bool bye = false;
  std::vector<noglp::FrameReader::Frame> ready;
  noglp::FrameReader reader([&](noglp::FrameReader::Frame&& f) { ready.push_back(std::move(f)); });
  reader.onBye([&](const noglp::Bye&) { bye = true; });
  Micros t0 = 0;
  while (!bye) {
    auto m = rx->receive(5000);
    if (!m) {
      std::fprintf(stderr, "glcave-stream wall %s: no data for 5 s after %llu frames\n",
                   name.c_str(), (unsigned long long)frames);
      return 1;
    }
    if (t0 == 0) t0 = monotonicMicros();
    bytes += m->size();
    if (!reader.feed(*m, &err)) {
      ++errors;
      std::fprintf(stderr, "glcave-stream wall %s: %s\n", name.c_str(), err.c_str());
    }
    for (auto& f : ready) {
      commands += f.command_count;
      if (render_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(render_us));
      barrierWait(
          barrier, *rx, f.begin.frame, [](const std::string&) {}, priority);
      log.add(f.begin.frame, monotonicMicros(), f.begin.head);
      priority.lower();
      ++frames;
      if (die_after && frames == die_after) raise(SIGKILL);  // a wall node crashing
    }
    ready.clear();
  }
  double secs = double(monotonicMicros() - t0) / 1e6;
  auto st = rx->stats();
  std::printf(
      "wall name=%s frames=%llu seconds=%.2f fps=%.1f commands=%llu MB=%.1f MBps=%.1f "
      "decode_errors=%llu repairs_asked=%llu barrier_timeouts=%llu lost=%llu swap_priority=%d\n",
      name.c_str(), (unsigned long long)frames, secs, double(frames) / secs,
      (unsigned long long)commands, double(bytes) / 1e6, double(bytes) / 1e6 / secs,
      (unsigned long long)errors, (unsigned long long)st.receiver.nacked_seqs,
      (unsigned long long)barrier.stats().timeouts, (unsigned long long)st.receiver.lost_messages,
      priority.timesRaised() ? priority.priority() : 0);
  rx->leave("end of stream");
  return errors == 0 ? 0 : 1;
}

// Reads swap logs of several nodes; for every frame all of them logged, the spread is
// max - min of their swap times. Prints median, p99 and max, and the frames compared.
int runSpread(int argc, char** argv) {
  std::string err;
  auto s = swapSpread(std::vector<std::string>(argv + 2, argv + argc), &err);
  if (!s) return std::fprintf(stderr, "glcave-stream spread: %s\n", err.c_str()), 1;
  std::printf("spread frames=%zu nodes=%zu median_ms=%.3f p99_ms=%.3f max_ms=%.3f\n", s->frames,
              s->nodes, s->median_ms, s->p99_ms, s->max_ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h") return usage(), 0;
  if (cmd == "spread") return runSpread(argc, argv);
  std::set<std::string> valued = kNetOptions;
  for (const char* o : {"walls", "frames", "calls", "fps", "codec", "swap-log", "head-log",
                        "barrier-timeout-ms", "name", "nodes", "render-us", "die-after"})
    valued.insert(o);
  Args args(argc, argv, 2, valued, {});
  if (!args.ok()) return std::fprintf(stderr, "glcave-stream: %s\n", args.error().c_str()), 2;
  std::string err;
  auto net = netConfigFromArgs(args, &err);
  if (!net) return std::fprintf(stderr, "glcave-stream: %s\n", err.c_str()), 2;
  if (cmd == "master") return runMaster(args, *net);
  if (cmd == "wall") return runWall(args, *net);
  std::fprintf(stderr, "glcave-stream: unknown command '%s'\n", cmd.c_str());
  return usage();
}
