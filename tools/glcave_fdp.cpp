// glcave-fdp: FDP on real sockets from the command line.
//   glcave-fdp send [net options] --expect a,b,c [--bytes 1G] [--max-size 16M] [--seed N]
//                   [--verify blake2b|crc32c|none]
//   glcave-fdp recv [net options] --name NAME [--timeout-ms N] [--verify blake2b|crc32c|none]
// The sender streams deterministic messages of mixed sizes, each prefixed with its index,
// then an end message carrying the count, the bytes and a check of the whole stream
// (common/bulk_stream.h: BLAKE2b by default, or CRC32C, or none); each receiver computes the
// same check over what it got and compares. Both print one "key=value" summary line.
#include <sodium.h>

#include <unistd.h>
#include <cstdio>

#include <cstring>
#include <random>

#include "common/bulk_stream.h"
#include "common/cli.h"
#include "protocol/bytes.h"
#include "protocol/fdp_endpoint.h"

using namespace glcave;

namespace {

int usage() {
  std::fprintf(
      stderr,
      "usage: glcave-fdp send [net options] --expect NAME,... [--bytes N] [--max-size N]"
      " [--seed N] [--join-timeout-ms N] [--gso 0|1] [--verify blake2b|crc32c|none]\n"
      "       glcave-fdp recv [net options] --name NAME [--timeout-ms N] [--gro 0|1]"
      " [--verify blake2b|crc32c|none] [--coalesce-us N] [--coalesce-min N]"
      " [--window BYTES] [--in-flight BYTES] [--spares N]\n"
      "       glcave-fdp forge [net options] [--count N] [--delay-ms N]  (attacker "
      "without the key)\n"
      "       glcave-fdp replay [net options] [--count N]  (re-sends captured datagrams)\n"
      "net options: --config FILE | --mode M --group G --port P --interface ADDR --ttl N"
      " --peers H:P,... --datagram-size N --max-message N --key HEX64 --send-buffer BYTES\n");
  return 2;
}

// --verify: blake2b (default), crc32c or none.
bool verifyFromArgs(Args& args, const char* who, bulk::Verify* v) {
  std::string s = args.str("verify", "blake2b");
  if (bulk::parseVerify(s, v)) return true;
  std::fprintf(stderr, "glcave-fdp %s: --verify '%s': expected blake2b, crc32c or none\n", who,
               s.c_str());
  return false;
}

void printEvents(fdp::EndpointBase& ep) {
  for (auto& e : ep.takeEvents())
    if (e.kind != fdp::Event::Kind::kOob) std::fprintf(stderr, "%s\n", e.text.c_str());
}

int runSend(Args& args, const NetConfig& net) {
  auto expect = args.list("expect");
  uint64_t total = args.size("bytes", 64ull << 20);
  size_t max_size = args.size("max-size", 1 << 20);
  uint64_t seed = args.size("seed", 1);
  int join_ms = static_cast<int>(args.size("join-timeout-ms", 10000));
  fdp::SenderConfig sc;
  sc.gso = args.size("gso", 1) != 0;
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp send: %s\n", args.error().c_str()), 2;
  bulk::Verify verify;
  if (!verifyFromArgs(args, "send", &verify)) return 2;
  if (max_size + 8 > net.max_message)
    return std::fprintf(stderr, "glcave-fdp send: --max-size %zu above net.max_message %zu\n",
                        max_size, net.max_message),
           2;
  std::string err;
  auto tx = fdp::FdpSender::open(net, sc, &err);
  if (!tx) return std::fprintf(stderr, "glcave-fdp send: %s\n", err.c_str()), 1;
  if (!tx->waitForMembers(expect, join_ms)) {
    printEvents(*tx);
    std::string have;
    for (auto& m : tx->members()) have += (have.empty() ? "" : ",") + m;
    std::fprintf(stderr,
                 "glcave-fdp send: not every expected receiver joined within %d ms (have: %s)\n",
                 join_ms, have.empty() ? "none" : have.c_str());
    return 1;
  }
  printEvents(*tx);
  bulk::Source source(total, max_size, seed, verify);
  fdp::Micros t0 = fdp::monotonicMicros();
  std::vector<uint8_t> m;
  while (source.next(m)) {
    if (!tx->send(m, 30000, &err))
      return std::fprintf(stderr, "glcave-fdp send: %s\n", err.c_str()), 1;
    printEvents(*tx);
  }
  uint64_t sent = source.payloadBytes(), count = source.messages();
  std::string digest = source.digest();
  bool flushed = tx->flush(30000);
  double secs = double(fdp::monotonicMicros() - t0) / 1e6;
  printEvents(*tx);
  auto st = tx->stats();
  std::printf(
      "send messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f datagrams=%llu "
      "retransmits=%llu repeat_repairs=%llu nacks=%llu window_stalls=%llu members=%zu flushed=%d "
      "send_calls=%llu gso_messages=%llu gso_refused=%llu unicast_repairs=%llu nacked_seqs=%llu "
      "srtt_us=%lld hash=%s\n",
      (unsigned long long)count, (unsigned long long)sent, secs, double(sent) / 1e6 / secs,
      (unsigned long long)st.sender.datagrams_sent, (unsigned long long)st.sender.retransmits,
      (unsigned long long)st.sender.repeat_repairs, (unsigned long long)st.sender.nacks_received,
      (unsigned long long)st.sender.window_stalls, tx->members().size(), flushed ? 1 : 0,
      (unsigned long long)st.socket.send_calls, (unsigned long long)st.socket.gso_messages,
      (unsigned long long)st.socket.gso_refused, (unsigned long long)st.sender.unicast_repairs,
      (unsigned long long)st.sender.nacked_seqs, (long long)st.sender.srtt, digest.c_str());
  return flushed ? 0 : 1;
}

int runRecv(Args& args, const NetConfig& net) {
  std::string name = args.str("name", "receiver");
  int timeout_ms = static_cast<int>(args.size("timeout-ms", 20000));
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp recv: %s\n", args.error().c_str()), 2;
  fdp::ReceiverConfig rc;
  rc.name = name;
  rc.gro = args.size("gro", 1) != 0;
  rc.coalesce_wait = static_cast<fdp::Micros>(args.size("coalesce-us", 0));
  rc.coalesce_min_buffers = args.size("coalesce-min", 8);
  rc.window_bytes = args.size("window", rc.window_bytes);
  rc.in_flight_bytes = args.size("in-flight", rc.in_flight_bytes);
  rc.spare_buffers = args.size("spares", rc.spare_buffers);
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp recv: %s\n", args.error().c_str()), 2;
  bulk::Verify verify;
  if (!verifyFromArgs(args, "recv", &verify)) return 2;
  std::string err;
  auto rx = fdp::FdpReceiver::open(net, rc, &err);
  if (!rx) return std::fprintf(stderr, "glcave-fdp recv: %s\n", err.c_str()), 1;
  bulk::Sink sink(verify);
  fdp::Micros t0 = 0;
  while (true) {
    auto m = rx->receive(timeout_ms);
    printEvents(*rx);
    if (!m) {
      std::fprintf(stderr, "glcave-fdp recv %s: nothing for %d ms after %llu messages\n",
                   name.c_str(), timeout_ms, (unsigned long long)sink.messages());
      return 1;
    }
    if (t0 == 0) t0 = fdp::monotonicMicros();
    bool last = sink.add(*m);
    rx->recycle(std::move(*m));  // the next message is assembled in it: no page faults
    if (!last) continue;
    double secs = double(fdp::monotonicMicros() - t0) / 1e6;
    auto st = rx->stats();
    bool ok = sink.match();
    std::printf(
        "recv name=%s messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f "
        "duplicates=%llu nacks=%llu nacked_seqs=%llu renacked_seqs=%llu renacked_early=%llu "
        "repair_timeout_ms=%.1f "
        "overflow=%llu rejected=%llu rejected_auth=%llu replays=%llu foreign=%llu lost=%llu "
        "recv_calls=%llu gro_coalesced=%llu coalesce_waits=%llu match=%d hash=%s\n",
        name.c_str(), (unsigned long long)sink.messages(), (unsigned long long)sink.bytes(), secs,
        double(sink.bytes()) / 1e6 / std::max(secs, 1e-9),
        (unsigned long long)st.receiver.duplicates, (unsigned long long)st.receiver.nacks_sent,
        (unsigned long long)st.receiver.nacked_seqs, (unsigned long long)st.receiver.renacked_seqs,
        (unsigned long long)st.receiver.renacked_early, double(st.receiver.repair_timeout) / 1000,
        (unsigned long long)st.receiver.overflow, (unsigned long long)st.receiver.rejected,
        (unsigned long long)st.receiver.rejected_auth, (unsigned long long)st.receiver.replays,
        (unsigned long long)st.receiver.foreign, (unsigned long long)st.receiver.lost_messages,
        (unsigned long long)st.socket.recv_calls, (unsigned long long)st.socket.gro_coalesced,
        (unsigned long long)st.socket.recv_coalesce_waits, ok ? 1 : 0, sink.hash().c_str());
    rx->leave("end of stream");
    return ok ? 0 : 1;
  }
}

// Waits for the first DATA datagram of a session on the group and returns its header (the
// session and sender ids are on the wire in the clear; only the MAC is secret).
std::optional<fdp::Header> sniffSession(UdpSocket& sock, int timeout_ms) {
  RecvBatch batch(16);
  fdp::Micros until = fdp::monotonicMicros() + fdp::Micros(timeout_ms) * 1000;
  while (fdp::monotonicMicros() < until) {
    if (!sock.waitReadable(50)) continue;
    size_t n = sock.receiveBatch(batch);
    for (size_t i = 0; i < n; ++i) {
      ByteReader r(batch.data(i));
      if (r.u32() != fdp::kMagic || r.u8() != fdp::kVersion) continue;
      if (static_cast<fdp::Type>(r.u8()) != fdp::Type::kData) continue;
      fdp::Header h;
      h.flags = r.u16();
      h.session = r.u32();
      h.source = r.u32();
      h.packet = r.u64();
      if (r.ok()) return h;
    }
  }
  return std::nullopt;
}

// A forger without the key: injects DATA datagrams for the live session, half with a MAC
// under a wrong key, half without authentication.
int runForge(Args& args, const NetConfig& net) {
  uint64_t count = args.size("count", 1000);
  uint64_t delay_ms = args.size("delay-ms", 0);
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp forge: %s\n", args.error().c_str()), 2;
  std::string err;
  auto sock = UdpSocket::openGroupReceiver(net, &err);
  if (!sock) return std::fprintf(stderr, "glcave-fdp forge: %s\n", err.c_str()), 1;
  auto h = sniffSession(*sock, 20000);
  if (!h) return std::fprintf(stderr, "glcave-fdp forge: no session seen on the group\n"), 1;
  usleep(static_cast<useconds_t>(delay_ms * 1000));
  fdp::Key wrong{};
  randombytes_buf(wrong.data(), wrong.size());
  std::vector<uint8_t> payload(1000, 0x5A);
  uint64_t sent = 0;
  for (uint64_t i = 0; i < count; ++i) {
    fdp::Header f = *h;
    f.packet = h->packet + 1000 + i;  // plausible, fresh packet numbers
    fdp::DataBody b{static_cast<uint32_t>(i), 0x7fff0000u + static_cast<uint32_t>(i), 0, 1,
                    payload};
    std::vector<uint8_t> dg;
    fdp::encodeData(f, b, (i % 2) ? &wrong : nullptr, dg);
    if (sock->sendTo(sock->groupEndpoint(), dg)) ++sent;
    if (i % 64 == 63) usleep(1000);  // do not overflow the receivers' socket buffers
  }
  std::printf("forge session=%u sent=%llu\n", h->session, (unsigned long long)sent);
  return 0;
}

// A replayer: captures authentic datagrams of the live session and sends them again.
int runReplay(Args& args, const NetConfig& net) {
  uint64_t capture = args.size("count", 500);
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp replay: %s\n", args.error().c_str()), 2;
  std::string err;
  auto sock = UdpSocket::openGroupReceiver(net, &err);
  if (!sock) return std::fprintf(stderr, "glcave-fdp replay: %s\n", err.c_str()), 1;
  auto h = sniffSession(*sock, 20000);
  if (!h) return std::fprintf(stderr, "glcave-fdp replay: no session seen on the group\n"), 1;
  std::vector<std::vector<uint8_t>> got;
  RecvBatch batch(64);
  while (got.size() < capture) {
    if (!sock->waitReadable(2000)) break;
    size_t n = sock->receiveBatch(batch);
    for (size_t i = 0; i < n && got.size() < capture; ++i) {
      auto d = batch.data(i);
      // Only the sender's datagrams (DATA, HEARTBEAT): every receiver has each of those.
      if (d.size() < fdp::kHeaderSize || (d[5] != 1 && d[5] != 4)) continue;
      if (std::memcmp(d.data() + 12, &h->source, 4) != 0) continue;
      got.emplace_back(d.begin(), d.end());
    }
  }
  uint64_t sent = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    if (sock->sendTo(sock->groupEndpoint(), got[i])) ++sent;
    if (i % 4 == 3) usleep(1000);  // paced: the replay must not itself overflow the receivers
  }
  std::printf("replay captured=%zu sent=%llu\n", got.size(), (unsigned long long)sent);
  return got.size() == capture ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h") return usage(), 0;
  std::set<std::string> valued = kNetOptions;
  for (const char* o : {"expect", "bytes", "max-size", "seed", "join-timeout-ms", "name",
                        "timeout-ms", "count", "delay-ms", "gso", "gro", "verify", "coalesce-us",
                        "coalesce-min", "send-buffer", "window", "in-flight", "spares"})
    valued.insert(o);
  Args args(argc, argv, 2, valued, {});
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp: %s\n", args.error().c_str()), 2;
  std::string err;
  auto net = netConfigFromArgs(args, &err);
  if (!net) return std::fprintf(stderr, "glcave-fdp: %s\n", err.c_str()), 2;
  // The socket send buffer (SO_SNDBUF request), over net.send_buffer: what it holds queues
  // in front of every repair (an experiment's knob, docs/performance.md).
  net->send_buffer = args.size("send-buffer", net->send_buffer);
  if (!args.ok()) return std::fprintf(stderr, "glcave-fdp: %s\n", args.error().c_str()), 2;
  if (net->send_buffer < kMinSocketBuffer || net->send_buffer > kMaxSocketBuffer)
    return std::fprintf(stderr, "glcave-fdp: --send-buffer %zu outside %zu..%zu\n",
                        net->send_buffer, kMinSocketBuffer, kMaxSocketBuffer),
           2;
  if (cmd == "send") return runSend(args, *net);
  if (cmd == "recv") return runRecv(args, *net);
  if (cmd == "forge") return runForge(args, *net);
  if (cmd == "replay") return runReplay(args, *net);
  std::fprintf(stderr, "glcave-fdp: unknown command '%s'\n", cmd.c_str());
  return usage();
}
