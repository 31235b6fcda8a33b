#include "protocol/udp_socket.h"

#include <linux/filter.h>
#include <netinet/udp.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace glcave {

// ---- Endpoint ----------------------------------------------------------------------------

std::string Endpoint::str() const {
  return formatIpv4(ntohl(addr_be)) + ":" + std::to_string(port);
}

std::optional<Endpoint> Endpoint::parse(std::string_view text) {
  auto hp = parseHostPort(text);
  if (!hp) return std::nullopt;
  return fromHost(hp->addr_host, hp->port);
}

Endpoint Endpoint::fromHost(uint32_t addr_host, uint16_t p) {
  return Endpoint{htonl(addr_host), p};
}

sockaddr_in Endpoint::toSockaddr() const {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = addr_be;
  sa.sin_port = htons(port);
  return sa;
}

Endpoint Endpoint::fromSockaddr(const sockaddr_in& sa) {
  return Endpoint{sa.sin_addr.s_addr, ntohs(sa.sin_port)};
}

// ---- RecvBatch ---------------------------------------------------------------------------

namespace {
constexpr size_t kControlBytes = CMSG_SPACE(sizeof(int));
// Most datagrams in one GSO message (the kernel's UDP_MAX_SEGMENTS is 64 or more).
constexpr size_t kMaxGsoSegments = 64;
}  // namespace

RecvBatch::RecvBatch(size_t capacity)
    : capacity_(std::max<size_t>(capacity, 1)),
      storage_(capacity_ * fdp::kMaxDatagramSize),
      sources_(capacity_),
      truncated_(capacity_),
      msgs_(capacity_),
      iovs_(capacity_),
      addrs_(capacity_),
      control_(capacity_ * kControlBytes) {
  segs_.reserve(capacity_);
  for (size_t i = 0; i < capacity_; ++i) {
    iovs_[i].iov_base = storage_.data() + i * fdp::kMaxDatagramSize;
    iovs_[i].iov_len = fdp::kMaxDatagramSize;
    msgs_[i].msg_hdr.msg_iov = &iovs_[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
    msgs_[i].msg_hdr.msg_name = &addrs_[i];
  }
}

void RecvBatch::addReceived(size_t buffer, size_t length, size_t segment) {
  size_t base = buffer * fdp::kMaxDatagramSize;
  length = std::min(length, fdp::kMaxDatagramSize);
  if (segment == 0 || segment >= length) {
    segs_.push_back(Segment{base, length, buffer});
    return;
  }
  for (size_t off = 0; off < length; off += segment)
    segs_.push_back(Segment{base + off, std::min(segment, length - off), buffer});
}

// ---- SendBatch ---------------------------------------------------------------------------

SendBatch::SendBatch(size_t arena_bytes) : arena_(std::max(arena_bytes, fdp::kMaxDatagramSize)) {
  items_.reserve(1024);
}

bool SendBatch::add(const Endpoint& to, std::span<const uint8_t> datagram) {
  if (sent_ == items_.size()) clear();  // everything staged went out: start over
  if (arena_.size() - used_ < datagram.size()) return false;
  std::memcpy(arena_.data() + used_, datagram.data(), datagram.size());
  items_.push_back(Item{to, arena_.data() + used_, datagram.size()});
  used_ += datagram.size();
  return true;
}

void SendBatch::addRef(const Endpoint& to, std::span<const uint8_t> datagram) {
  if (sent_ == items_.size()) clear();
  items_.push_back(Item{to, datagram.data(), datagram.size()});
}

void SendBatch::clear() {
  items_.clear();
  used_ = 0;
  sent_ = 0;
}

// ---- UdpSocket ---------------------------------------------------------------------------

namespace {

std::string errnoText(int e) {
  return std::strerror(e);
}

bool fail(std::string* err, const std::string& what, int e) {
  if (err) *err = "udp: " + what + ": " + errnoText(e);
  return false;
}

template <typename T>
bool setOpt(int fd, int level, int name, const T& value) {
  return ::setsockopt(fd, level, name, &value, sizeof(value)) == 0;
}

int getIntOpt(int fd, int level, int name) {
  int v = 0;
  socklen_t len = sizeof(v);
  if (::getsockopt(fd, level, name, &v, &len) != 0) return -1;
  return v;
}

// SO_*BUFFORCE passes net.core.[rw]mem_max with CAP_NET_ADMIN; without it fall back to the
// capped SO_*BUF.
void setBuffer(int fd, int force_name, int name, size_t bytes) {
  int v = static_cast<int>(std::min(bytes, kMaxSocketBuffer));
  if (!setOpt(fd, SOL_SOCKET, force_name, v)) setOpt(fd, SOL_SOCKET, name, v);
}

int makeSocket(SocketBuffers buffers, std::string* err) {
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    fail(err, "socket", errno);
    return -1;
  }
  setBuffer(fd, SO_RCVBUFFORCE, SO_RCVBUF, buffers.recv);
  setBuffer(fd, SO_SNDBUFFORCE, SO_SNDBUF, buffers.send);
  return fd;
}

bool bindTo(int fd, const Endpoint& local, std::string* err) {
  sockaddr_in sa = local.toSockaddr();
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
    return fail(err, "bind " + local.str(), errno);
  }
  return true;
}

bool setShared(int fd, std::string* err) {
  int one = 1;
  if (!setOpt(fd, SOL_SOCKET, SO_REUSEADDR, one)) return fail(err, "SO_REUSEADDR", errno);
  if (!setOpt(fd, SOL_SOCKET, SO_REUSEPORT, one)) return fail(err, "SO_REUSEPORT", errno);
  return true;
}

// Multicast sending options: outgoing interface, hop limit, local loopback.
bool setMulticastSend(int fd, const NetConfig& c, uint32_t ifa_be, std::string* err) {
  in_addr ifa{};
  ifa.s_addr = ifa_be;
  if (!setOpt(fd, IPPROTO_IP, IP_MULTICAST_IF, ifa)) {
    return fail(err, "IP_MULTICAST_IF " + c.interface_addr, errno);
  }
  int ttl = c.ttl;
  if (!setOpt(fd, IPPROTO_IP, IP_MULTICAST_TTL, ttl)) return fail(err, "IP_MULTICAST_TTL", errno);
  int loop = c.loopback ? 1 : 0;
  if (!setOpt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, loop)) {
    return fail(err, "IP_MULTICAST_LOOP", errno);
  }
  return true;
}

std::vector<Endpoint> destinationsOf(const NetConfig& c) {
  std::vector<Endpoint> out;
  if (c.mode == NetConfig::Mode::kUnicast) {
    for (const auto& p : c.unicast_peers) out.push_back(*Endpoint::parse(p));
  } else {
    out.push_back(Endpoint::fromHost(*parseIpv4(c.group), c.port));
  }
  return out;
}

bool validated(const NetConfig& in, NetConfig& out, std::string* err) {
  out = in;
  std::string e = validateNetConfig(out);
  if (!e.empty()) {
    if (err) *err = e;
    return false;
  }
  return true;
}

bool pollFor(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  for (;;) {
    int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    return r > 0 && (p.revents & events) != 0;
  }
}

}  // namespace

UdpSocket::~UdpSocket() {
  close();
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(other.fd_),
      gso_(other.gso_),
      destinations_(std::move(other.destinations_)),
      stats_(other.stats_),
      sendmmsg_(std::move(other.sendmmsg_)) {
  other.fd_ = -1;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    other.fd_ = -1;
    gso_ = other.gso_;
    destinations_ = std::move(other.destinations_);
    stats_ = other.stats_;
    sendmmsg_ = std::move(other.sendmmsg_);
  }
  return *this;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::optional<UdpSocket> UdpSocket::openBound(const Endpoint& local, std::string* err,
                                              SocketBuffers buffers) {
  int fd = makeSocket(buffers, err);
  if (fd < 0) return std::nullopt;
  UdpSocket s(fd);
  if (!bindTo(fd, local, err)) return std::nullopt;
  return s;
}

std::optional<UdpSocket> UdpSocket::openGroupReceiver(const NetConfig& config, std::string* err) {
  NetConfig c;
  if (!validated(config, c, err)) return std::nullopt;
  int fd = makeSocket({c.recv_buffer, c.send_buffer}, err);
  if (fd < 0) return std::nullopt;
  UdpSocket s(fd);
  s.destinations_ = destinationsOf(c);
  uint32_t ifa_be = htonl(*parseIpv4(c.interface_addr));
  switch (c.mode) {
    case NetConfig::Mode::kMulticast: {
      if (!setShared(fd, err)) return std::nullopt;
      if (!bindTo(fd, Endpoint::fromHost(INADDR_ANY, c.port), err)) return std::nullopt;
      int zero = 0;
      // Without this Linux hands the socket every group any socket of the host joined.
      setOpt(fd, IPPROTO_IP, IP_MULTICAST_ALL, zero);
      ip_mreq mreq{};
      mreq.imr_multiaddr.s_addr = s.destinations_[0].addr_be;
      mreq.imr_interface.s_addr = ifa_be;
      if (!setOpt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, mreq)) {
        fail(err, "join " + c.group + " on " + c.interface_addr, errno);
        return std::nullopt;
      }
      if (!setMulticastSend(fd, c, ifa_be, err)) return std::nullopt;
      break;
    }
    case NetConfig::Mode::kBroadcast: {
      if (!setShared(fd, err)) return std::nullopt;
      int one = 1;
      if (!setOpt(fd, SOL_SOCKET, SO_BROADCAST, one)) {
        fail(err, "SO_BROADCAST", errno);
        return std::nullopt;
      }
      if (!bindTo(fd, Endpoint::fromHost(INADDR_ANY, c.port), err)) return std::nullopt;
      break;
    }
    case NetConfig::Mode::kUnicast:
      if (!bindTo(fd, Endpoint{ifa_be, c.port}, err)) return std::nullopt;
      break;
  }
  return s;
}

std::optional<UdpSocket> UdpSocket::openSender(const NetConfig& config, std::string* err) {
  NetConfig c;
  if (!validated(config, c, err)) return std::nullopt;
  int fd = makeSocket({c.recv_buffer, c.send_buffer}, err);
  if (fd < 0) return std::nullopt;
  UdpSocket s(fd);
  s.destinations_ = destinationsOf(c);
  uint32_t ifa_be = htonl(*parseIpv4(c.interface_addr));
  if (c.mode == NetConfig::Mode::kMulticast && !setMulticastSend(fd, c, ifa_be, err)) {
    return std::nullopt;
  }
  if (c.mode == NetConfig::Mode::kBroadcast) {
    int one = 1;
    if (!setOpt(fd, SOL_SOCKET, SO_BROADCAST, one)) {
      fail(err, "SO_BROADCAST", errno);
      return std::nullopt;
    }
  }
  if (!bindTo(fd, Endpoint{ifa_be, 0}, err)) return std::nullopt;
  return s;
}

Endpoint UdpSocket::localEndpoint() const {
  sockaddr_in sa{};
  socklen_t len = sizeof(sa);
  if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return {};
  return Endpoint::fromSockaddr(sa);
}

void UdpSocket::countSendError(int e) {
  ++stats_.send_errors;
  stats_.last_send_errno = e;
  if (e == EAGAIN || e == EWOULDBLOCK) ++stats_.send_eagain;
  if (e == ENOBUFS) ++stats_.send_enobufs;
  if (e == EPERM) ++stats_.send_eperm;
}

bool UdpSocket::sendTo(const Endpoint& to, std::span<const uint8_t> datagram) {
  sockaddr_in sa = to.toSockaddr();
  for (;;) {
    ++stats_.send_calls;
    ssize_t r = ::sendto(fd_, datagram.data(), datagram.size(), MSG_NOSIGNAL,
                         reinterpret_cast<const sockaddr*>(&sa), sizeof(sa));
    if (r >= 0) {
      ++stats_.datagrams_sent;
      stats_.bytes_sent += static_cast<uint64_t>(r);
      return true;
    }
    if (errno == EINTR) continue;
    countSendError(errno);
    return false;
  }
}

size_t UdpSocket::sendBatch(const Endpoint& to,
                            std::span<const std::span<const uint8_t>> datagrams) {
  constexpr size_t kChunk = 64;
  sockaddr_in sa = to.toSockaddr();
  mmsghdr msgs[kChunk];
  iovec iovs[kChunk];
  size_t done = 0;
  while (done < datagrams.size()) {
    size_t n = std::min(kChunk, datagrams.size() - done);
    for (size_t i = 0; i < n; ++i) {
      auto d = datagrams[done + i];
      iovs[i].iov_base = const_cast<uint8_t*>(d.data());
      iovs[i].iov_len = d.size();
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_name = &sa;
      msgs[i].msg_hdr.msg_namelen = sizeof(sa);
      msgs[i].msg_hdr.msg_iov = &iovs[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    int r = callSendmmsg(msgs, static_cast<unsigned>(n));
    if (r < 0) {
      if (errno == EINTR) continue;
      countSendError(errno);
      break;
    }
    for (int i = 0; i < r; ++i) stats_.bytes_sent += msgs[i].msg_len;
    stats_.datagrams_sent += static_cast<uint64_t>(r);
    done += static_cast<size_t>(r);
  }
  return done;
}

int UdpSocket::callSendmmsg(mmsghdr* msgs, unsigned count) {
  ++stats_.send_calls;
  if (sendmmsg_) return sendmmsg_(fd_, msgs, count, MSG_NOSIGNAL);
  return ::sendmmsg(fd_, msgs, count, MSG_NOSIGNAL);
}

bool UdpSocket::enableGso() {
  // UDP_SEGMENT 0 on the socket: known option, no default segmentation (each GSO message
  // carries its own size in a control message).
  int zero = 0;
  gso_ = setOpt(fd_, SOL_UDP, UDP_SEGMENT, zero);
  return gso_;
}

bool UdpSocket::enableGro() {
  int one = 1;
  return setOpt(fd_, SOL_UDP, UDP_GRO, one);
}

size_t UdpSocket::sendQueued(SendBatch& b) {
  constexpr size_t kChunk = 64;
  mmsghdr msgs[kChunk];
  // A GSO message's datagrams may lie anywhere (addRef): one iovec each, adjacent ones merged.
  thread_local std::vector<iovec> iovs(kChunk * kMaxGsoSegments);
  sockaddr_in addrs[kChunk];
  alignas(cmsghdr) uint8_t control[kChunk][CMSG_SPACE(sizeof(uint16_t))];
  size_t items[kChunk];  // datagrams carried by each message
  size_t done = 0;
  while (b.sent_ < b.items_.size()) {
    // Build up to kChunk messages from the unsent datagrams.
    size_t n = 0, i = b.sent_, v = 0;
    while (n < kChunk && i < b.items_.size()) {
      const SendBatch::Item& first = b.items_[i];
      iovec* iov = &iovs[v];
      size_t niov = 1;
      iov[0].iov_base = const_cast<uint8_t*>(first.data);
      iov[0].iov_len = first.length;
      size_t run = 1, total = first.length;
      if (gso_) {
        // Same destination, same size; the last may be shorter.
        while (i + run < b.items_.size() && run < kMaxGsoSegments) {
          const SendBatch::Item& next = b.items_[i + run];
          if (!(next.to == first.to) || next.length > first.length ||
              total + next.length > fdp::kMaxDatagramSize)
            break;
          iovec& last = iov[niov - 1];
          if (static_cast<const uint8_t*>(last.iov_base) + last.iov_len == next.data) {
            last.iov_len += next.length;
          } else {
            iov[niov].iov_base = const_cast<uint8_t*>(next.data);
            iov[niov].iov_len = next.length;
            ++niov;
          }
          total += next.length;
          ++run;
          if (next.length < first.length) break;
        }
      }
      v += niov;
      addrs[n] = first.to.toSockaddr();
      msgs[n] = mmsghdr{};
      msgs[n].msg_hdr.msg_name = &addrs[n];
      msgs[n].msg_hdr.msg_namelen = sizeof(sockaddr_in);
      msgs[n].msg_hdr.msg_iov = iov;
      msgs[n].msg_hdr.msg_iovlen = niov;
      if (run > 1) {
        msgs[n].msg_hdr.msg_control = control[n];
        msgs[n].msg_hdr.msg_controllen = sizeof control[n];
        cmsghdr* cm = CMSG_FIRSTHDR(&msgs[n].msg_hdr);
        cm->cmsg_level = SOL_UDP;
        cm->cmsg_type = UDP_SEGMENT;
        cm->cmsg_len = CMSG_LEN(sizeof(uint16_t));
        uint16_t seg = static_cast<uint16_t>(first.length);
        std::memcpy(CMSG_DATA(cm), &seg, sizeof seg);
      }
      items[n] = run;
      i += run;
      ++n;
    }
    int r = callSendmmsg(msgs, static_cast<unsigned>(n));
    if (r == 0) break;  // nothing taken and no error: try again later
    if (r < 0) {
      int e = errno;
      if (e == EINTR) continue;
      if (items[0] > 1 && (e == EINVAL || e == EIO || e == ENOPROTOOPT || e == EOPNOTSUPP)) {
        // The kernel (or the route's device) refuses GSO: send these datagrams one by one.
        gso_ = false;
        ++stats_.gso_refused;
        stats_.last_send_errno = e;
        continue;
      }
      countSendError(e);
      break;
    }
    for (int k = 0; k < r; ++k) {
      stats_.bytes_sent += msgs[k].msg_len;
      stats_.datagrams_sent += items[k];
      if (items[k] > 1) ++stats_.gso_messages;
      b.sent_ += items[k];
      done += items[k];
    }
    // A partial send (r < n) goes round again: the next call sends the rest or says why not.
  }
  return done;
}

size_t RecvBatch::nextCallBuffers() const {
  if (byte_budget_ == 0 || largest_ == 0) return capacity_;
  return std::clamp<size_t>(byte_budget_ / largest_, 1, capacity_);
}

size_t UdpSocket::receiveBatch(RecvBatch& b) {
  const size_t vlen = b.nextCallBuffers();
  b.segs_.clear();
  b.buffers_ = 0;
  for (size_t i = 0; i < b.capacity_; ++i) {
    b.msgs_[i].msg_hdr.msg_namelen = sizeof(sockaddr_in);
    b.msgs_[i].msg_hdr.msg_flags = 0;
    b.msgs_[i].msg_hdr.msg_control = b.control_.data() + i * kControlBytes;
    b.msgs_[i].msg_hdr.msg_controllen = kControlBytes;
    b.msgs_[i].msg_len = 0;
  }
  int r;
  do {
    r = ::recvmmsg(fd_, b.msgs_.data(), static_cast<unsigned>(vlen), MSG_DONTWAIT, nullptr);
  } while (r < 0 && errno == EINTR);
  if (r < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      ++stats_.recv_errors;
      stats_.last_recv_errno = errno;
    }
    return 0;
  }
  if (coalesce_us_ > 0 && static_cast<size_t>(r) < std::min(coalesce_min_, vlen)) {
    ++stats_.recv_coalesce_waits;
    timespec ts{static_cast<time_t>(coalesce_us_ / 1'000'000),
                static_cast<long>(coalesce_us_ % 1'000'000) * 1000};
    nanosleep(&ts, nullptr);
    int more;
    do {
      more = ::recvmmsg(fd_, b.msgs_.data() + r, static_cast<unsigned>(vlen - size_t(r)),
                        MSG_DONTWAIT, nullptr);
    } while (more < 0 && errno == EINTR);
    if (more > 0) r += more;
  }
  b.buffers_ = static_cast<size_t>(r);
  b.largest_ = 0;
  ++stats_.recv_calls;
  for (size_t i = 0; i < b.buffers_; ++i) {
    msghdr& h = b.msgs_[i].msg_hdr;
    size_t len = std::min<size_t>(b.msgs_[i].msg_len, fdp::kMaxDatagramSize);
    b.largest_ = std::max(b.largest_, len);
    b.truncated_[i] = (h.msg_flags & MSG_TRUNC) != 0;
    b.sources_[i] = Endpoint::fromSockaddr(b.addrs_[i]);
    if (b.truncated_[i]) ++stats_.recv_truncated;
    stats_.bytes_received += len;
    size_t segment = 0;
    if (!(h.msg_flags & MSG_CTRUNC)) {
      for (cmsghdr* cm = CMSG_FIRSTHDR(&h); cm; cm = CMSG_NXTHDR(&h, cm)) {
        if (cm->cmsg_level == SOL_UDP && cm->cmsg_type == UDP_GRO &&
            cm->cmsg_len >= CMSG_LEN(sizeof(int))) {
          int v;
          std::memcpy(&v, CMSG_DATA(cm), sizeof v);
          if (v > 0) segment = static_cast<size_t>(v);
        }
      }
    }
    size_t before = b.segs_.size();
    b.addReceived(i, len, segment);
    if (b.segs_.size() - before > 1) ++stats_.gro_coalesced;
  }
  stats_.datagrams_received += b.segs_.size();
  return b.segs_.size();
}

bool UdpSocket::waitReadable(int timeout_ms) const {
  return pollFor(fd_, POLLIN, timeout_ms);
}
bool UdpSocket::waitWritable(int timeout_ms) const {
  return pollFor(fd_, POLLOUT, timeout_ms);
}

size_t UdpSocket::recvBufferBytes() const {
  int v = getIntOpt(fd_, SOL_SOCKET, SO_RCVBUF);
  return v < 0 ? 0 : static_cast<size_t>(v);
}

size_t UdpSocket::sendBufferBytes() const {
  int v = getIntOpt(fd_, SOL_SOCKET, SO_SNDBUF);
  return v < 0 ? 0 : static_cast<size_t>(v);
}

bool UdpSocket::dropDatagramsWithByte(uint32_t offset, uint8_t value, std::string* err) {
  // Classic BPF on a UDP socket sees the packet from the UDP header on: 8 bytes, then payload.
  sock_filter code[] = {
      BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 8 + offset),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, value, 0, 1), BPF_STMT(BPF_RET | BPF_K, 0),  // drop
      BPF_STMT(BPF_RET | BPF_K, 0xFFFFFFFFu),  // keep the whole datagram
  };
  sock_fprog prog{static_cast<unsigned short>(sizeof code / sizeof code[0]), code};
  if (setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) != 0) {
    if (err) *err = std::string("udp: SO_ATTACH_FILTER: ") + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace glcave
