#include "protocol/journal_channel.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sodium.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "protocol/bytes.h"
#include "protocol/codec.h"
#include "protocol/wire.h"

namespace glcave::fdp {
namespace {

constexpr size_t kRequestSize = 32;
constexpr size_t kReplyHeader = 48;
constexpr size_t kTagSize = 32;
constexpr uint16_t kFlagTagged = 1;
constexpr size_t kMaxReason = 1024;

using Clock = std::chrono::steady_clock;

int64_t msLeft(Clock::time_point until) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
}

// Reads or writes exactly n bytes before `until`; false with *error on a timeout, a closed
// connection or a socket error.
bool ioAll(int fd, uint8_t* p, size_t n, bool write, Clock::time_point until, std::string* error) {
  while (n > 0) {
    int64_t left = msLeft(until);
    if (left <= 0) return *error = "timed out", false;
    pollfd pfd{fd, static_cast<short>(write ? POLLOUT : POLLIN), 0};
    int r = ::poll(&pfd, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return *error = r == 0 ? "timed out" : std::strerror(errno), false;
    ssize_t k = write ? ::send(fd, p, n, MSG_NOSIGNAL) : ::recv(fd, p, n, 0);
    if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (k < 0) return *error = std::strerror(errno), false;
    if (k == 0) return *error = "connection closed", false;
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

void tag(const std::vector<uint8_t>& key, std::span<const uint8_t> covered, const uint8_t nonce[16],
         uint8_t out[kTagSize]) {
  [[maybe_unused]] static const int ready = sodium_init();
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.data(), key.size(), kTagSize);
  crypto_generichash_update(&st, covered.data(), covered.size());
  crypto_generichash_update(&st, nonce, 16);
  crypto_generichash_final(&st, out, kTagSize);
}

}  // namespace

std::vector<uint8_t> buildJournalReply(uint32_t session, const uint8_t nonce[16],
                                       const std::vector<uint8_t>& key, bool ok,
                                       const JournalReply& reply, const std::string& reason) {
  std::vector<uint8_t> payload;
  noglp::Codec codec = noglp::Codec::kNone;
  uint64_t raw = 0;
  if (ok) {
    codec = noglp::Codec::kLz4;
    raw = reply.records.size();
    noglp::compress(noglp::CodecSpec{codec, 0}, reply.records, payload);
  } else {
    payload.assign(reason.begin(), reason.begin() + std::min(reason.size(), kMaxReason));
    raw = payload.size();
  }
  std::vector<uint8_t> out;
  out.reserve(kReplyHeader + payload.size() + kTagSize);
  ByteWriter w(out);
  w.u32(kJournalMagic);
  w.u16(kJournalVersion);
  w.u16(key.empty() ? 0 : kFlagTagged);
  w.u32(session);
  w.u32(ok ? 0 : 1);
  w.u64(ok ? reply.frame : 0);
  w.u64(raw);
  w.u8(static_cast<uint8_t>(codec));
  w.u8(0);
  w.u16(0);
  w.u64(payload.size());
  w.u32(crc32c(payload));
  w.bytes(payload);
  if (!key.empty()) {
    uint8_t t[kTagSize];
    tag(key, out, nonce, t);
    w.bytes(std::span<const uint8_t>(t, kTagSize));
  }
  return out;
}

bool parseJournalReply(const std::vector<uint8_t>& bytes, uint32_t session, const uint8_t nonce[16],
                       const std::vector<uint8_t>& key, JournalReply* reply, std::string* error) {
  auto bad = [&](const std::string& why) {
    if (error) *error = "journal reply: " + why;
    return false;
  };
  if (bytes.size() < kReplyHeader) return bad("only " + std::to_string(bytes.size()) + " bytes");
  ByteReader r(std::span<const uint8_t>(bytes.data(), kReplyHeader));
  uint32_t magic = r.u32();
  uint16_t version = r.u16(), flags = r.u16();
  uint32_t sess = r.u32(), status = r.u32();
  uint64_t frame = r.u64(), raw = r.u64();
  uint8_t codec = r.u8();
  r.u8();
  r.u16();
  uint64_t size = r.u64();
  uint32_t crc = r.u32();
  if (magic != kJournalMagic) return bad("not a journal reply (bad magic)");
  if (version != kJournalVersion)
    return bad("version " + std::to_string(version) + " (this build speaks " +
               std::to_string(kJournalVersion) + ")");
  bool tagged = flags & kFlagTagged;
  if (tagged != !key.empty())
    return bad(key.empty() ? "tagged, but this node has no key" : "not tagged, but a key is set");
  if (size > kMaxJournalBytes || raw > kMaxJournalBytes)
    return bad("size " + std::to_string(std::max(size, raw)) + " bytes is over the limit");
  size_t want = kReplyHeader + static_cast<size_t>(size) + (tagged ? kTagSize : 0);
  if (bytes.size() != want)
    return bad(std::to_string(bytes.size()) + " bytes, expected " + std::to_string(want));
  std::span<const uint8_t> payload(bytes.data() + kReplyHeader, static_cast<size_t>(size));
  if (tagged) {
    uint8_t t[kTagSize];
    tag(key, std::span<const uint8_t>(bytes.data(), kReplyHeader + payload.size()), nonce, t);
    if (sodium_memcmp(t, bytes.data() + kReplyHeader + payload.size(), kTagSize) != 0)
      return bad("authentication tag does not match (forged, replayed or another key)");
  }
  if (crc32c(payload) != crc) return bad("CRC-32C of the payload does not match");
  if (sess != session)
    return bad("for session " + std::to_string(sess) + ", asked for " + std::to_string(session));
  if (status != 0) {
    std::string why(payload.begin(), payload.end());
    for (char& c : why)
      if (c < 32 || c > 126) c = '?';
    return bad("refused by the master: " + why);
  }
  if (!noglp::isKnownCodec(codec)) return bad("unknown codec " + std::to_string(codec));
  reply->records.clear();
  std::string e;
  if (!noglp::decompress(static_cast<noglp::Codec>(codec), payload, static_cast<size_t>(raw),
                         reply->records, &e))
    return bad(e);
  reply->frame = frame;
  reply->wire_bytes = bytes.size();
  return true;
}

std::unique_ptr<JournalServer> JournalServer::open(const std::string& bind_addr, uint16_t port,
                                                   std::vector<uint8_t> key, Provider provider,
                                                   std::string* error) {
  std::unique_ptr<JournalServer> s(new JournalServer());
  s->key_ = std::move(key);
  s->provider_ = std::move(provider);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  if (::inet_pton(AF_INET, bind_addr.c_str(), &sa.sin_addr) != 1) {
    *error = "journal server: bad address " + bind_addr;
    return nullptr;
  }
  s->listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  int one = 1;
  ::setsockopt(s->listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (s->listen_fd_ < 0 ||
      ::bind(s->listen_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 ||
      ::listen(s->listen_fd_, 8) != 0) {
    *error = "journal server: cannot listen on " + bind_addr + ":" + std::to_string(port) + ": " +
             std::strerror(errno);
    return nullptr;
  }
  socklen_t len = sizeof sa;
  ::getsockname(s->listen_fd_, reinterpret_cast<sockaddr*>(&sa), &len);
  s->port_ = ntohs(sa.sin_port);
  if (::pipe2(s->wake_, O_CLOEXEC) != 0) {
    *error = std::string("journal server: pipe: ") + std::strerror(errno);
    return nullptr;
  }
  s->thread_ = std::thread([p = s.get()] { p->run(); });
  return s;
}

JournalServer::~JournalServer() {
  if (wake_[1] >= 0) {
    uint8_t b = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_[1], &b, 1);
  }
  if (thread_.joinable()) thread_.join();
  for (int fd : {listen_fd_, wake_[0], wake_[1]})
    if (fd >= 0) ::close(fd);
}

void JournalServer::run() {
  for (;;) {
    pollfd p[2] = {{listen_fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    int r = ::poll(p, 2, -1);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0 || (p[1].revents & POLLIN)) return;
    if (!(p[0].revents & POLLIN)) continue;
    int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    serve(fd);
    ::close(fd);
  }
}

void JournalServer::serve(int fd) {
  std::string err;
  uint8_t req[kRequestSize];
  if (!ioAll(fd, req, sizeof req, false, Clock::now() + std::chrono::seconds(5), &err)) {
    ++refused_;
    return;
  }
  ByteReader r(std::span<const uint8_t>(req, sizeof req));
  uint32_t magic = r.u32();
  uint16_t version = r.u16();
  r.u16();
  uint32_t session = r.u32();
  const uint8_t* nonce = req + 12;
  JournalReply reply;
  bool ok = false;
  std::string why;
  if (magic != kJournalMagic || version != kJournalVersion) {
    why = "not a journal request of version " + std::to_string(kJournalVersion);
  } else {
    ok = provider_(session, &reply, &why);
  }
  auto bytes = buildJournalReply(session, nonce, key_, ok, reply, why);
  // Counted before the reply goes out, so whoever reads the reply sees the count.
  ++(ok ? served_ : refused_);
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ioAll(fd, bytes.data(), bytes.size(), true, Clock::now() + std::chrono::seconds(60), &err);
}

bool fetchJournal(const std::string& host, uint16_t port, uint32_t session,
                  const std::vector<uint8_t>& key, int timeout_ms, JournalReply* reply,
                  std::string* error) {
  auto until = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string where = host + ":" + std::to_string(port);
  auto fail = [&](const std::string& why) {
    if (error) *error = "journal from " + where + ": " + why;
    return false;
  };
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &sa.sin_addr) != 1) return fail("bad address");
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return fail(std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 && errno != EINPROGRESS)
    return fail(std::strerror(errno));
  pollfd p{fd, POLLOUT, 0};
  if (::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, msLeft(until)))) <= 0)
    return fail("connect timed out");
  int so = 0;
  socklen_t len = sizeof so;
  ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so, &len);
  if (so != 0) return fail(std::strerror(so));
  uint8_t req[kRequestSize] = {};
  std::vector<uint8_t> head;
  ByteWriter w(head);
  w.u32(kJournalMagic);
  w.u16(kJournalVersion);
  w.u16(0);
  w.u32(session);
  std::memcpy(req, head.data(), head.size());
  [[maybe_unused]] static const int ready = sodium_init();
  randombytes_buf(req + 12, 16);
  std::string e;
  if (!ioAll(fd, req, sizeof req, true, until, &e)) return fail(e);
  std::vector<uint8_t> bytes(kReplyHeader);
  if (!ioAll(fd, bytes.data(), kReplyHeader, false, until, &e)) return fail(e);
  ByteReader r(std::span<const uint8_t>(bytes.data(), kReplyHeader));
  uint32_t magic = r.u32();
  r.u16();
  uint16_t flags = r.u16();
  r.u32();  // session
  r.u32();  // status
  r.u64();  // frame
  r.u64();  // raw bytes
  r.u32();  // codec and padding
  uint64_t size = r.u64();
  if (magic != kJournalMagic) return fail("not a journal reply (bad magic)");
  if (size > kMaxJournalBytes) return fail("size " + std::to_string(size) + " is over the limit");
  size_t rest = static_cast<size_t>(size) + ((flags & kFlagTagged) ? kTagSize : 0);
  bytes.resize(kReplyHeader + rest);
  if (!ioAll(fd, bytes.data() + kReplyHeader, rest, false, until, &e)) return fail(e);
  if (!parseJournalReply(bytes, session, req + 12, key, reply, &e)) return fail(e);
  return true;
}

}  // namespace glcave::fdp
