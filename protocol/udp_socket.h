// The thin UDP socket layer (IPv4, Linux) under FDP: group receivers and senders built from
// a NetConfig, batch receive (recvmmsg, optionally UDP_GRO) and batch send (sendmmsg,
// optionally UDP_SEGMENT / GSO), poll-based waiting.
// Sockets are non-blocking; send errors are counted and retained, never thrown.
#pragma once

#include <functional>

#include <netinet/in.h>
#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/net_config.h"

namespace glcave {

// An IPv4 address and port.
struct Endpoint {
  uint32_t addr_be = 0;     // network byte order, as in sockaddr_in
  uint16_t port = 0;        // host byte order
  std::string str() const;  // "a.b.c.d:port"
  // Parses "a.b.c.d:port" (strict dotted quad, port 0..65535).
  static std::optional<Endpoint> parse(std::string_view text);
  static Endpoint fromHost(uint32_t addr_host, uint16_t port);
  sockaddr_in toSockaddr() const;
  static Endpoint fromSockaddr(const sockaddr_in& sa);
  friend bool operator==(const Endpoint&, const Endpoint&) = default;
};

// Preallocated buffers for UdpSocket::receiveBatch: `capacity` receive buffers of
// fdp::kMaxDatagramSize bytes each, with their source endpoints. On a socket with UDP_GRO
// one buffer may hold several coalesced datagrams (equal size, the last maybe shorter); the
// batch splits them again, so size() can exceed capacity() and data(i) is always one datagram.
class RecvBatch {
 public:
  explicit RecvBatch(size_t capacity = 64);
  RecvBatch(const RecvBatch&) = delete;  // the message headers point into the buffers
  RecvBatch& operator=(const RecvBatch&) = delete;
  RecvBatch(RecvBatch&&) = default;
  RecvBatch& operator=(RecvBatch&&) = default;
  size_t capacity() const { return capacity_; }
  size_t size() const { return segs_.size(); }  // datagrams filled by the last receiveBatch
  std::span<const uint8_t> data(size_t i) const {
    return {storage_.data() + segs_[i].offset, segs_[i].length};
  }
  const Endpoint& source(size_t i) const { return sources_[segs_[i].buffer]; }
  bool truncated(size_t i) const { return truncated_[segs_[i].buffer]; }  // larger than the buffer
  // Receive buffers (syscall messages) the last receiveBatch filled.
  size_t buffersFilled() const { return buffers_; }
  // Most bytes one receiveBatch asks the kernel for, roughly: after a call whose largest
  // buffer was L bytes (UDP_GRO hands over up to 64 KiB at a time), the next one fills at
  // most max(1, this / L) buffers, so what it copies is still in the cache when the state
  // machine checks and reassembles it (64 coalesced buffers are 4 MiB, more than L2).
  // Datagram-sized buffers still use the whole capacity. 0 = always the whole capacity.
  void setByteBudget(size_t bytes) { byte_budget_ = bytes; }
  size_t nextCallBuffers() const;

  // Splits `length` bytes received into buffer `buffer` as datagrams of `segment` bytes (the
  // UDP_GRO size; 0 = one datagram). Public for the socket layer and its tests.
  void addReceived(size_t buffer, size_t length, size_t segment);

 private:
  friend class UdpSocket;
  struct Segment {
    size_t offset;
    size_t length;
    size_t buffer;
  };
  size_t capacity_;
  size_t buffers_ = 0;
  size_t byte_budget_ = size_t{512} << 10;
  size_t largest_ = 0;  // largest buffer the last receiveBatch filled
  std::vector<uint8_t> storage_;
  std::vector<Segment> segs_;
  std::vector<Endpoint> sources_;
  std::vector<bool> truncated_;
  std::vector<mmsghdr> msgs_;
  std::vector<iovec> iovs_;
  std::vector<sockaddr_in> addrs_;
  std::vector<uint8_t> control_;  // one cmsg buffer per message (UDP_GRO segment size)
};

// Datagrams staged for UdpSocket::sendQueued, each with its destination, sent later in one
// sendmmsg: copied into a preallocated arena (add: the caller's buffer may be reused at
// once) or referred to in place (addRef: no copy). Consecutive datagrams to one destination
// of one size (the last of a run may be shorter) go out as one UDP GSO message where the
// socket allows it, wherever in memory they lie (one iovec per datagram, adjacent ones
// merged).
class SendBatch {
 public:
  explicit SendBatch(size_t arena_bytes = size_t{4} << 20);
  // False (nothing staged) when the arena has no room left: send what is queued first.
  bool add(const Endpoint& to, std::span<const uint8_t> datagram);
  // Stages `datagram` without copying it: its bytes must stay valid and unchanged until the
  // batch is sent or cleared (the FDP sender's retransmit buffer: no copy per datagram).
  void addRef(const Endpoint& to, std::span<const uint8_t> datagram);
  size_t size() const { return items_.size(); }             // staged datagrams
  size_t pending() const { return items_.size() - sent_; }  // not yet sent
  bool empty() const { return pending() == 0; }
  void clear();     // drops everything staged (sent or not)
  void skipOne() {  // gives up on the next unsent datagram (an error that waiting won't cure)
    if (sent_ < items_.size()) ++sent_;
  }

 private:
  friend class UdpSocket;
  struct Item {
    Endpoint to;
    const uint8_t* data;  // into arena_ (add) or the caller's buffer (addRef)
    size_t length;
  };
  std::vector<uint8_t> arena_;
  size_t used_ = 0;
  std::vector<Item> items_;
  size_t sent_ = 0;  // items_[0, sent_) went out (or were given up)
};

// The send system call, replaceable in tests to make the kernel's answers (partial sends,
// EAGAIN, a refused GSO option) deterministic.
using SendmmsgFunction = std::function<int(int fd, mmsghdr* msgs, unsigned count, int flags)>;

// Counters kept by a socket. Send errors of kinds the sender should ride out (a full socket
// buffer, a full device queue, a firewall drop) have their own counters.
struct SocketStats {
  uint64_t datagrams_sent = 0;
  uint64_t bytes_sent = 0;
  uint64_t datagrams_received = 0;
  uint64_t bytes_received = 0;
  uint64_t send_errors = 0;   // every failed send, including the three below
  uint64_t send_eagain = 0;   // EAGAIN/EWOULDBLOCK: send buffer full
  uint64_t send_enobufs = 0;  // ENOBUFS: device queue full
  uint64_t send_eperm = 0;    // EPERM: dropped by a firewall rule
  uint64_t recv_errors = 0;
  uint64_t recv_truncated = 0;
  uint64_t send_calls = 0;           // sendto/sendmmsg system calls
  uint64_t gso_messages = 0;         // GSO messages sent (each carried several datagrams)
  uint64_t gso_refused = 0;          // the kernel refused a GSO send: GSO turned off, resent plain
  uint64_t recv_calls = 0;           // recvmmsg calls that returned data
  uint64_t gro_coalesced = 0;        // receive buffers that held more than one datagram
  uint64_t recv_coalesce_waits = 0;  // receiveBatch waited for more (setReceiveCoalescing)
  int last_send_errno = 0;
  int last_recv_errno = 0;
};

// Requested kernel socket buffer sizes (the kernel reports twice the request).
struct SocketBuffers {
  size_t recv = size_t{8} << 20;
  size_t send = size_t{4} << 20;
};

// Move-only owner of one IPv4 UDP socket.
class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Receives what the group carries. Multicast: binds 0.0.0.0:port with SO_REUSEADDR +
  // SO_REUSEPORT (several receivers on one host share the group), joins the group on the
  // interface (IP_ADD_MEMBERSHIP), takes only joined groups (IP_MULTICAST_ALL off) and can
  // send to the group itself (IP_MULTICAST_IF/TTL/LOOP). Broadcast: binds 0.0.0.0:port with
  // the same sharing options and SO_BROADCAST. Unicast: binds interface:port, unshared.
  // The config is validated first; on failure returns nullopt and sets *err to one line.
  static std::optional<UdpSocket> openGroupReceiver(const NetConfig& config, std::string* err);
  // Sends to the group: bound to interface:0 (ephemeral), IP_MULTICAST_IF, IP_MULTICAST_TTL,
  // IP_MULTICAST_LOOP for multicast, SO_BROADCAST for broadcast.
  static std::optional<UdpSocket> openSender(const NetConfig& config, std::string* err);
  // A plain socket bound to `local` (port 0: ephemeral).
  static std::optional<UdpSocket> openBound(const Endpoint& local, std::string* err,
                                            SocketBuffers buffers = {});

  bool valid() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  Endpoint localEndpoint() const;
  // Where datagrams for everyone go: the group (multicast, broadcast) or the first peer.
  Endpoint groupEndpoint() const { return destinations_.empty() ? Endpoint{} : destinations_[0]; }
  // Every destination: {group} in multicast/broadcast mode, the peers in unicast mode.
  const std::vector<Endpoint>& destinations() const { return destinations_; }

  // One datagram; false on error (counted in stats(), errno in last_send_errno).
  bool sendTo(const Endpoint& to, std::span<const uint8_t> datagram);
  // Several datagrams to one destination with sendmmsg; returns how many went out (stops
  // at the first error, which is counted).
  size_t sendBatch(const Endpoint& to, std::span<const std::span<const uint8_t>> datagrams);
  // Sends what `batch` has not sent yet, in as few sendmmsg calls as it takes, and returns
  // how many datagrams went out. Stops at the first error (counted; EAGAIN/ENOBUFS: wait for
  // room and call again, the batch remembers where it stopped). With GSO on, runs of
  // datagrams to one destination of one size go out as one message with UDP_SEGMENT; if the
  // kernel refuses that (EINVAL, EIO, ENOPROTOOPT), GSO is turned off for this socket and
  // the same datagrams are sent one by one.
  size_t sendQueued(SendBatch& batch);
  // Asks for UDP GSO on sends (UDP_SEGMENT). False, and nothing changes, if the kernel does
  // not know the option.
  bool enableGso();
  bool gsoEnabled() const { return gso_; }
  // Asks the kernel to hand over coalesced datagrams (UDP_GRO); receiveBatch splits them.
  // False if the kernel does not know the option (datagrams then arrive one by one).
  bool enableGro();
  // When a receiveBatch finds fewer than `min_buffers` receive buffers waiting, it sleeps
  // `wait_us` once and takes what arrived meanwhile into the same batch: fewer wake-ups and
  // calls per datagram when datagrams trickle in, at up to wait_us of added latency. 0 = off.
  void setReceiveCoalescing(int64_t wait_us, size_t min_buffers) {
    coalesce_us_ = wait_us;
    coalesce_min_ = min_buffers;
  }
  // Replaces the send system call (tests only; nullptr restores sendmmsg).
  void setSendFunctionForTest(SendmmsgFunction f) { sendmmsg_ = std::move(f); }
  // Non-blocking: fills `batch` with up to its capacity of waiting receive buffers; returns
  // how many datagrams they held (0 when none are waiting or on error, which is counted).
  size_t receiveBatch(RecvBatch& batch);
  // poll(2) for input / output room; false on timeout or error. timeout_ms < 0 waits forever.
  // Attaches a kernel socket filter that drops every datagram whose UDP payload byte at
  // `offset` equals `value`, before it is queued to this socket (e.g. a sender's group
  // listener dropping its own looped-back DATA). False with *err if the kernel refuses.
  bool dropDatagramsWithByte(uint32_t offset, uint8_t value, std::string* err);
  bool waitReadable(int timeout_ms) const;
  bool waitWritable(int timeout_ms) const;

  // Actual kernel buffer sizes (getsockopt after the request; Linux doubles the request).
  size_t recvBufferBytes() const;
  size_t sendBufferBytes() const;
  const SocketStats& stats() const { return stats_; }

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  void close();
  void countSendError(int e);

  int callSendmmsg(mmsghdr* msgs, unsigned count);

  int fd_ = -1;
  bool gso_ = false;
  int64_t coalesce_us_ = 0;
  size_t coalesce_min_ = 0;
  std::vector<Endpoint> destinations_;
  SocketStats stats_;
  SendmmsgFunction sendmmsg_;
};

}  // namespace glcave
