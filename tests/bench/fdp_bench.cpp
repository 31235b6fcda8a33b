// FDP message latency for the transport benchmark (goodput comes from glcave-fdp itself):
// the sender offers fixed-size messages at a fixed rate, each stamped with the steady clock
// (CLOCK_MONOTONIC, shared by every network namespace of the host); each receiver measures
// send-to-delivery time and prints percentiles.
//   fdp_bench send --expect a,b --group G --port P --interface ADDR [--datagram-size 1400]
//                  [--msg-size 64K] [--msg-rate 200] [--duration 4]
//   fdp_bench recv --name a --group G --port P --interface ADDR [--datagram-size 1400]
#include <sstream>

#include "protocol/fdp_endpoint.h"
#include "tests/bench/bench_common.h"

using namespace glcave;

namespace {

NetConfig netFrom(const bench::Flags& f) {
  NetConfig net;
  net.group = f.str("group", "239.255.77.30");
  net.port = static_cast<uint16_t>(f.size("port", 44930));
  net.interface_addr = f.str("interface", "127.0.0.1");
  net.datagram_size = f.size("datagram-size", 1400);
  std::string err = validateNetConfig(net);
  if (!err.empty()) bench::Flags::bad(err);
  return net;
}

int runSend(const bench::Flags& f) {
  NetConfig net = netFrom(f);
  std::vector<std::string> expect;
  std::stringstream names(f.str("expect", "a"));
  for (std::string s; std::getline(names, s, ',');) expect.push_back(s);
  size_t size = f.size("msg-size", 64 << 10);
  double rate = f.real("msg-rate", 200);
  double duration = f.real("duration", 4);
  std::string err;
  auto tx = fdp::FdpSender::open(net, fdp::SenderConfig{}, &err);
  if (!tx) return std::fprintf(stderr, "fdp_bench send: %s\n", err.c_str()), 1;
  if (!tx->waitForMembers(expect, 10000))
    return std::fprintf(stderr, "fdp_bench send: receivers did not join\n"), 1;
  auto count = static_cast<uint64_t>(rate * duration);
  int64_t t0 = bench::nowMicros();
  double cpu0 = bench::cpuSeconds();
  std::vector<uint8_t> m;
  for (uint64_t k = 0; k < count; ++k) {
    bench::sleepUntil(t0 + static_cast<int64_t>(double(k) * 1e6 / rate));
    bench::latencyMessage(m, size, k);
    if (!tx->send(m, 30000, &err))
      return std::fprintf(stderr, "fdp_bench send: %s\n", err.c_str()), 1;
  }
  m.assign(16, 0);
  bench::putU64(m.data(), bench::kEndIndex);
  bench::putU64(m.data() + 8, count);
  tx->send(m, 30000, &err);
  bool flushed = tx->flush(30000);
  double secs = double(bench::nowMicros() - t0) / 1e6;
  auto st = tx->stats();
  std::printf(
      "fdp_lat_send messages=%llu seconds=%.3f cpu_s=%.3f retransmits=%llu nacks=%llu "
      "flushed=%d\n",
      (unsigned long long)count, secs, bench::cpuSeconds() - cpu0,
      (unsigned long long)st.sender.retransmits, (unsigned long long)st.sender.nacks_received,
      flushed ? 1 : 0);
  return flushed ? 0 : 1;
}

int runRecv(const bench::Flags& f) {
  NetConfig net = netFrom(f);
  fdp::ReceiverConfig rc;
  rc.name = f.str("name", "a");
  std::string err;
  auto rx = fdp::FdpReceiver::open(net, rc, &err);
  if (!rx) return std::fprintf(stderr, "fdp_bench recv: %s\n", err.c_str()), 1;
  bench::LatencySink sink;
  while (true) {
    auto m = rx->receive(20000);
    if (!m) return std::fprintf(stderr, "fdp_bench recv %s: timed out\n", rc.name.c_str()), 1;
    bool last = sink.add(*m);
    rx->recycle(std::move(*m));
    if (last) break;
  }
  sink.print("fdp_lat_recv", rc.name);
  rx->leave("end of stream");
  return sink.complete() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: fdp_bench send|recv [--flag value]...\n"), 2;
  bench::Flags f(argc, argv, 2);
  std::string cmd = argv[1];
  if (cmd == "send") return runSend(f);
  if (cmd == "recv") return runRecv(f);
  bench::Flags::bad("unknown command " + cmd);
}
