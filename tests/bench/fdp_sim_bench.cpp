// FDP goodput on the seeded simulated network (protocol/fdp_sim.h) with a throughput model:
// a sender link of --sender-rate bytes/s, receivers that each handle --receiver-rate bytes/s
// from a socket queue of --queue bytes, one-way --delay µs, --loss on every receiver's input
// (never on the way to the sender, as the namespace benchmark's nft rule). Deterministic and
// independent of the machine's load: the protocol's own dynamics (windows, NACK timing,
// repair latency) under loss, which the real-socket benchmarks on a shared 2-core machine
// measure only through heavy noise. Never a pass/fail test; prints one line per run.
//
//   fdp_sim_bench [--loss 0.05] [--receivers 4] [--bytes 32M] [--seeds 5]
//                 [--sender-rate 125000000] [--receiver-rate 100000000] [--queue 16M]
//                 [--delay 50] [--window BYTES] [--in-flight BYTES]
//                 [--unicast-repairs 1] [--nack-to-group 0] [--nack-coalesce 2000]
//                 [--datagram-size 1400] [--in-flight-min 256]
//
// Each seed runs the lossless and the lossy transfer of the same stream; printed: simulated
// seconds to "all acknowledged", goodput, the ratio, retransmissions and queue drops, and
// the median ratio over the seeds.
#include <algorithm>
#include <cstdio>

#include "protocol/fdp_sim.h"
#include "tests/bench/bench_common.h"

using namespace glcave;
using namespace glcave::fdp;

namespace {

struct Result {
  double seconds = 0;
  uint64_t retransmits = 0, queue_drops = 0, stalls = 0, dead = 0;
  bool ok = false;
};

Result runOnce(const bench::Flags& f, uint64_t seed, double loss) {
  LinkModel link;
  link.loss = loss;
  link.delay = static_cast<Micros>(f.size("delay", 50));
  link.sender_rate = f.real("sender-rate", 125e6);
  link.receiver_rate = f.real("receiver-rate", 100e6);
  link.receiver_queue = f.size("queue", 16u << 20);
  link.loss_to_sender = false;
  SimNet net(seed, link);
  SenderConfig sc;
  sc.session = 0x51b;
  sc.initial_seq = 0xFFFFF000u;
  sc.datagram_size = f.size("datagram-size", sc.datagram_size);
  sc.unicast_repairs = f.size("unicast-repairs", sc.unicast_repairs) != 0;
  net.addSender(sc);
  size_t receivers = f.size("receivers", 4);
  for (size_t r = 0; r < receivers; ++r) {
    ReceiverConfig rc;
    rc.name = "r" + std::to_string(r);
    rc.node_id = 10 + static_cast<uint32_t>(r);
    rc.seed = seed * 97 + r;
    rc.window_bytes = f.size("window", rc.window_bytes);
    rc.in_flight_min_datagrams = f.size("in-flight-min", rc.in_flight_min_datagrams);
    rc.nack_to_group = f.size("nack-to-group", rc.nack_to_group) != 0;
    rc.nack_coalesce = static_cast<Micros>(f.size("nack-coalesce", size_t(rc.nack_coalesce)));
    // The endpoint's default: a third of the socket buffer.
    // --in-flight 0: no cap at all (the old receiver); else the endpoint's socket limit too.
    rc.in_flight_bytes = f.size("in-flight", rc.in_flight_bytes);
    rc.socket_bytes = rc.in_flight_bytes ? link.receiver_queue / 3 : 0;
    net.addReceiver(rc);
  }
  uint64_t total = f.size("bytes", 32u << 20);
  uint64_t queued = 0, i = 0;
  std::vector<uint64_t> got(receivers, 0);
  Micros start = -1;
  bool done_sending = false;
  auto done = [&] {
    if (!done_sending || !net.sender().idle()) return false;
    for (auto g : got)
      if (g < queued) return false;
    return true;
  };
  Result res;
  auto events = [&] {
    for (auto& e : net.sender().takeEvents())
      if (e.kind == Event::Kind::kMemberDead) {
        if (res.dead++ == 0)
          std::fprintf(stderr, "seed %llu: %s\n", (unsigned long long)seed, e.text.c_str());
      }
  };
  auto step = [&](Micros now) {
    Sender& tx = net.sender();
    if (tx.readyMembers() == receivers) {
      if (start < 0) start = now;
      while (!done_sending && tx.unsentBytes() < (4u << 20)) {
        auto m = testMessage(seed, i++, 4u << 20);
        if (queued + m.size() > total) m.resize(total - queued);
        tx.queue(m);
        queued += m.size();
        done_sending = queued >= total;
      }
    }
    for (size_t r = 0; r < receivers; ++r) {
      Receiver& rx = *net.receivers()[r];
      while (auto m = rx.pop()) {
        got[r] += m->size();
        rx.recycle(std::move(*m));
      }
      rx.takeEvents();
    }
    events();
  };
  res.ok = net.run(600'000'000, done, step);
  res.seconds = double(net.now() - std::max<Micros>(start, 0)) / 1e6;
  res.retransmits = net.sender().stats().retransmits;
  res.stalls = net.sender().stats().window_stalls;
  res.queue_drops = net.queueDrops();
  for (auto& rx : net.receivers())
    if (rx->stats().overflow || rx->stats().lost_messages) res.ok = false;
  if (res.dead) res.ok = false;
  return res;
}

}  // namespace

int main(int argc, char** argv) {
  bench::Flags f(argc, argv, 1);
  double loss = f.real("loss", 0.05);
  uint64_t seeds = f.size("seeds", 5);
  uint64_t bytes = f.size("bytes", 32u << 20);
  std::vector<double> ratios;
  for (uint64_t seed = 1; seed <= seeds; ++seed) {
    Result a = runOnce(f, seed, 0), b = runOnce(f, seed, loss);
    double ga = double(bytes) / 1e6 / a.seconds, gb = double(bytes) / 1e6 / b.seconds;
    ratios.push_back(gb / ga);
    std::printf(
        "seed %llu lossless %.3f s %.1f MB/s | loss %.0f%% %.3f s %.1f MB/s rtx %llu "
        "queue_drops %llu window_stalls %llu dead %llu | ratio %.3f%s\n",
        (unsigned long long)seed, a.seconds, ga, loss * 100, b.seconds, gb,
        (unsigned long long)b.retransmits, (unsigned long long)b.queue_drops,
        (unsigned long long)b.stalls, (unsigned long long)(a.dead + b.dead), gb / ga,
        a.ok && b.ok ? "" : " FAILED");
  }
  std::sort(ratios.begin(), ratios.end());
  size_t n = ratios.size();
  double med = n % 2 ? ratios[n / 2] : (ratios[n / 2 - 1] + ratios[n / 2]) / 2;
  std::printf("median loss/lossless %.3f (min %.3f, max %.3f)\n", med, ratios.front(),
              ratios.back());
  return 0;
}
