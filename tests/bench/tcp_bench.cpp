// TCP fan-out baseline for the transport benchmark: one sender writes the same bulk stream
// (bench_common.h, the payload glcave-fdp sends) to N TCP connections; receivers read,
// count and check it, and answer one byte (1 = check matched) when the stream ends.
//   tcp_bench send --port P --receivers N [--bytes 64M] [--max-size 4M] [--seed 1]
//                  [--verify blake2b|crc32c|none]
//   tcp_bench recv --port P --name NAME [--host 127.0.0.1] [--verify blake2b|crc32c|none]
// Both print one key=value line; the sender's includes its CPU time (getrusage).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "tests/bench/bench_common.h"

namespace {

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "tcp_bench: %s: %s\n", what, std::strerror(errno));
  std::exit(1);
}

void writeAll(int fd, const uint8_t* p, size_t n) {
  while (n > 0) {
    ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) die("write");
    p += k;
    n -= static_cast<size_t>(k);
  }
}

bool readAll(int fd, uint8_t* p, size_t n) {
  while (n > 0) {
    ssize_t k = ::read(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

sockaddr_in address(const std::string& host, uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) bench::Flags::bad("bad host " + host);
  return a;
}

void setBuffers(int fd) {
  int one = 1, buf = 4 << 20;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
}

int runSend(const bench::Flags& f) {
  auto port = static_cast<uint16_t>(f.size("port", 44900));
  size_t n = f.size("receivers", 1);
  bench::Verify verify = f.verify();
  int ls = ::socket(AF_INET, SOCK_STREAM, 0);
  int one = 1;
  setsockopt(ls, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a = address(f.str("host", "127.0.0.1"), port);
  if (::bind(ls, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) die("bind");
  if (::listen(ls, 64) != 0) die("listen");
  std::vector<int> conns;
  while (conns.size() < n) {
    pollfd p{ls, POLLIN, 0};
    if (::poll(&p, 1, 20000) <= 0) {
      std::fprintf(stderr, "tcp_bench send: only %zu of %zu receivers connected\n", conns.size(),
                   n);
      return 1;
    }
    int c = ::accept(ls, nullptr, nullptr);
    if (c < 0) die("accept");
    setBuffers(c);
    conns.push_back(c);
  }
  bench::Source src(f.size("bytes", 64ull << 20), f.size("max-size", 4 << 20), f.size("seed", 1),
                    verify);
  double cpu0 = bench::cpuSeconds();
  int64_t t0 = bench::nowMicros();
  std::vector<uint8_t> m;
  uint8_t len[8];
  while (src.next(m)) {
    bench::putU64(len, m.size());
    for (int c : conns) {
      writeAll(c, len, 8);
      writeAll(c, m.data(), m.size());
    }
  }
  int ok = 1;
  for (int c : conns) {
    ::shutdown(c, SHUT_WR);
    uint8_t verdict = 0;
    if (!readAll(c, &verdict, 1) || verdict != 1) ok = 0;
    ::close(c);
  }
  double secs = double(bench::nowMicros() - t0) / 1e6;
  double cpu = bench::cpuSeconds() - cpu0;
  double mb = double(src.payloadBytes()) / 1e6;
  std::printf(
      "tcp_send receivers=%zu messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f "
      "cpu_s=%.3f cpu_ms_per_MB=%.3f match=%d hash=%s\n",
      n, (unsigned long long)src.messages(), (unsigned long long)src.payloadBytes(), secs,
      mb / secs, cpu, cpu * 1e3 / mb, ok, src.digest().c_str());
  return ok ? 0 : 1;
}

int runRecv(const bench::Flags& f) {
  auto port = static_cast<uint16_t>(f.size("port", 44900));
  std::string name = f.str("name", "r");
  bench::Sink sink(f.verify());
  sockaddr_in a = address(f.str("host", "127.0.0.1"), port);
  int fd = -1;
  for (int tries = 0; tries < 400; ++tries) {  // the sender may not listen yet
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    setBuffers(fd);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) break;
    ::close(fd);
    fd = -1;
    usleep(25000);
  }
  if (fd < 0) die("connect");
  std::vector<uint8_t> m;
  uint8_t len[8];
  int64_t t0 = 0;
  bool end = false;
  while (!end && readAll(fd, len, 8)) {
    if (t0 == 0) t0 = bench::nowMicros();
    uint64_t size = bench::getU64(len);
    if (size > (1ull << 30)) break;
    m.resize(size);
    if (!readAll(fd, m.data(), size)) break;
    end = sink.add(m);
  }
  double secs = double(bench::nowMicros() - t0) / 1e6;
  uint8_t verdict = end && sink.match() ? 1 : 0;
  writeAll(fd, &verdict, 1);
  ::close(fd);
  std::printf(
      "tcp_recv name=%s messages=%llu bytes=%llu seconds=%.3f goodput_MBps=%.1f match=%d "
      "hash=%s\n",
      name.c_str(), (unsigned long long)sink.messages(), (unsigned long long)sink.bytes(), secs,
      double(sink.bytes()) / 1e6 / secs, verdict, sink.hash().c_str());
  return verdict ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: tcp_bench send|recv [--flag value]...\n");
    return 2;
  }
  if (sodium_init() < 0) return 1;
  bench::Flags f(argc, argv, 2);
  std::string cmd = argv[1];
  if (cmd == "send") return runSend(f);
  if (cmd == "recv") return runRecv(f);
  bench::Flags::bad("unknown command " + cmd);
}
