// NORM (RFC 5740, Debian libnorm) for the transport benchmark: one NORM stream carries the
// same length-prefixed messages the other benches send, to multicast receivers.
//   norm_bench send --receivers N --group G --port P --interface IFNAME [--segment 1352]
//                   [--rate-mbps 0 (= NORM congestion control)] [--bytes 64M --max-size 4M]
//                   [--verify blake2b|crc32c|none (the same on send and recv)]
//                   [--latency 1 --msg-size 64K --msg-rate 200 --duration 4]
//   norm_bench recv --node-id K (2..N+1) --group G --port P --interface IFNAME [--latency 1]
// The sender lists receivers 2..N+1 as acking nodes and ends with a watermark: its time
// stops when every receiver has acknowledged the whole stream (as glcave-fdp's flush).
// Receivers must be running before the sender starts.
#include <normApi.h>
#include <poll.h>
#include <unistd.h>

#include "tests/bench/bench_common.h"

namespace {

struct Common {
  NormInstanceHandle instance = NORM_INSTANCE_INVALID;
  NormSessionHandle session = NORM_SESSION_INVALID;
};

Common openSession(const bench::Flags& f, NormNodeId node) {
  Common c;
  c.instance = NormCreateInstance();
  if (c.instance == NORM_INSTANCE_INVALID) bench::Flags::bad("NormCreateInstance failed");
  std::string group = f.str("group", "239.255.77.40");
  auto port = static_cast<UINT16>(f.size("port", 44940));
  c.session = NormCreateSession(c.instance, group.c_str(), port, node);
  if (c.session == NORM_SESSION_INVALID) bench::Flags::bad("NormCreateSession failed");
  NormSetRxPortReuse(c.session, true);
  std::string ifname = f.str("interface", "lo");
  if (!NormSetMulticastInterface(c.session, ifname.c_str()))
    bench::Flags::bad("NormSetMulticastInterface " + ifname + " failed");
  NormSetTTL(c.session, 1);
  NormSetMulticastLoopback(c.session, true);
  // Small, known group on one LAN: start from a 1 ms round-trip estimate instead of 0.5 s and
  // no NACK back-off beyond what the group size needs (NORM's guidance for small groups).
  NormSetGrttEstimate(c.session, 0.001);
  NormSetBackoffFactor(c.session, f.real("backoff", 0.0));
  NormSetGroupSize(c.session, static_cast<unsigned>(f.size("receivers", 4)));
  return c;
}

// Waits up to timeout_ms for the next NORM event.
bool nextEvent(NormInstanceHandle inst, NormEvent& ev, int timeout_ms) {
  if (NormGetNextEvent(inst, &ev, false)) return true;
  pollfd p{NormGetDescriptor(inst), POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return false;
  return NormGetNextEvent(inst, &ev, false);
}

int runSend(const bench::Flags& f) {
  size_t n = f.size("receivers", 1);
  Common c = openSession(f, 1);
  auto segment = static_cast<UINT16>(f.size("segment", 1352));
  double rate_mbps = f.real("rate-mbps", 0);
  if (rate_mbps > 0) {
    NormSetTxRate(c.session, rate_mbps * 1e6);
  } else {
    NormSetCongestionControl(c.session, true);
    NormSetTxRateBounds(c.session, 1e6, 20e9);
  }
  NormSetTxSocketBuffer(c.session, 4u << 20);
  for (size_t k = 0; k < n; ++k) NormAddAckingNode(c.session, static_cast<NormNodeId>(2 + k));
  // 64 data + 16 parity segments per FEC block: repairs are parity, so one repair datagram
  // fixes different losses at different receivers.
  if (!NormStartSender(c.session, NormGetRandomSessionId(), 32u << 20, segment, 64, 16))
    bench::Flags::bad("NormStartSender failed");
  NormObjectHandle stream = NormStreamOpen(c.session, 16u << 20);
  if (stream == NORM_OBJECT_INVALID) bench::Flags::bad("NormStreamOpen failed");

  auto write = [&](const uint8_t* p, size_t len) {
    while (len > 0) {
      unsigned k = NormStreamWrite(stream, reinterpret_cast<const char*>(p),
                                   static_cast<unsigned>(std::min<size_t>(len, 1u << 20)));
      p += k;
      len -= k;
      if (len == 0) break;
      NormEvent ev;
      while (nextEvent(c.instance, ev, 30000))
        if (ev.type == NORM_TX_QUEUE_VACANCY || ev.type == NORM_TX_QUEUE_EMPTY) break;
    }
  };
  auto frame = [&](const std::vector<uint8_t>& m) {
    uint8_t len[8];
    bench::putU64(len, m.size());
    write(len, 8);
    write(m.data(), m.size());
  };

  bool latency = f.size("latency", 0) != 0;
  double cpu0 = bench::cpuSeconds();
  int64_t t0 = bench::nowMicros();
  uint64_t bytes = 0, messages = 0;
  std::string digest;
  std::vector<uint8_t> m;
  if (latency) {
    size_t size = f.size("msg-size", 64 << 10);
    double rate = f.real("msg-rate", 200);
    auto count = static_cast<uint64_t>(rate * f.real("duration", 4));
    for (uint64_t k = 0; k < count; ++k) {
      bench::sleepUntil(t0 + static_cast<int64_t>(double(k) * 1e6 / rate));
      bench::latencyMessage(m, size, k);
      frame(m);
      NormStreamFlush(stream, true, NORM_FLUSH_PASSIVE);  // send the partial last segment now
    }
    m.assign(16, 0);
    bench::putU64(m.data(), bench::kEndIndex);
    bench::putU64(m.data() + 8, count);
    frame(m);
    messages = count;
  } else {
    bench::Source src(f.size("bytes", 64ull << 20), f.size("max-size", 4 << 20), f.size("seed", 1),
                      f.verify());
    while (src.next(m)) frame(m);
    bytes = src.payloadBytes();
    messages = src.messages();
    digest = src.digest();
  }
  NormStreamFlush(stream, true, NORM_FLUSH_ACTIVE);
  NormSetWatermark(c.session, stream, true);
  bool acked = false;
  NormEvent ev;
  while (nextEvent(c.instance, ev, 30000)) {
    if (ev.type == NORM_TX_WATERMARK_COMPLETED) {
      acked = NormGetAckingStatus(c.session) == NORM_ACK_SUCCESS;
      break;
    }
  }
  double secs = double(bench::nowMicros() - t0) / 1e6;
  double cpu = bench::cpuSeconds() - cpu0;
  double mb = double(bytes) / 1e6;
  std::printf(
      "norm_send receivers=%zu messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f "
      "cpu_s=%.3f acked=%d rate_mbps=%.0f hash=%s\n",
      n, (unsigned long long)messages, (unsigned long long)bytes, secs, mb / secs, cpu,
      acked ? 1 : 0, NormGetTxRate(c.session) / 1e6, digest.empty() ? "-" : digest.c_str());
  NormStreamClose(stream);
  NormStopSender(c.session);
  NormDestroySession(c.session);
  NormDestroyInstance(c.instance);
  return acked ? 0 : 1;
}

int runRecv(const bench::Flags& f) {
  auto node = static_cast<NormNodeId>(f.size("node-id", 2));
  std::string name = "n" + std::to_string(node);
  Common c = openSession(f, node);
  NormSetDefaultSyncPolicy(c.session, NORM_SYNC_STREAM);
  NormSetRxSocketBuffer(c.session, 8u << 20);
  if (!NormStartReceiver(c.session, 32u << 20)) bench::Flags::bad("NormStartReceiver failed");
  bool latency = f.size("latency", 0) != 0;
  bench::Sink bulk(f.verify());
  bench::LatencySink lat;
  std::vector<uint8_t> buf;  // unparsed stream bytes
  size_t at = 0;
  uint64_t breaks = 0;
  int64_t t0 = 0;
  bool end = false;
  std::vector<char> chunk(1 << 20);
  NormEvent ev;
  while (!end && nextEvent(c.instance, ev, 20000)) {
    if (ev.type != NORM_RX_OBJECT_UPDATED || NormObjectGetType(ev.object) != NORM_OBJECT_STREAM)
      continue;
    while (!end) {
      unsigned len = static_cast<unsigned>(chunk.size());
      if (!NormStreamRead(ev.object, chunk.data(), &len)) {
        ++breaks;  // data the sender could no longer repair: the stream broke
        NormStreamSeekMsgStart(ev.object);
        continue;
      }
      if (len == 0) break;
      if (t0 == 0) t0 = bench::nowMicros();
      buf.insert(buf.end(), chunk.data(), chunk.data() + len);
      while (!end && buf.size() - at >= 8) {
        uint64_t size = bench::getU64(buf.data() + at);
        if (buf.size() - at - 8 < size) break;
        std::span<const uint8_t> msg(buf.data() + at + 8, size);
        end = latency ? lat.add(msg) : bulk.add(msg);
        at += 8 + size;
      }
      if (at > (8u << 20)) buf.erase(buf.begin(), buf.begin() + static_cast<ptrdiff_t>(at)), at = 0;
    }
  }
  double secs = double(bench::nowMicros() - t0) / 1e6;
  bool ok;
  if (latency) {
    lat.print("norm_lat_recv", name);
    ok = end && lat.complete() && breaks == 0;
  } else {
    ok = end && bulk.match() && breaks == 0;
    std::printf(
        "norm_recv name=%s messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f "
        "breaks=%llu match=%d hash=%s\n",
        name.c_str(), (unsigned long long)bulk.messages(), (unsigned long long)bulk.bytes(), secs,
        double(bulk.bytes()) / 1e6 / secs, (unsigned long long)breaks, ok ? 1 : 0,
        bulk.hash().c_str());
  }
  std::fflush(stdout);
  // Stay a moment so the sender's watermark request gets this node's ACK.
  int64_t until = bench::nowMicros() + 1'500'000;
  while (bench::nowMicros() < until) nextEvent(c.instance, ev, 100);
  NormStopReceiver(c.session);
  NormDestroySession(c.session);
  NormDestroyInstance(c.instance);
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: norm_bench send|recv [--flag value]...\n"), 2;
  if (sodium_init() < 0) return 1;
  bench::Flags f(argc, argv, 2);
  std::string cmd = argv[1];
  if (cmd == "send") return runSend(f);
  if (cmd == "recv") return runRecv(f);
  bench::Flags::bad("unknown command " + cmd);
}
