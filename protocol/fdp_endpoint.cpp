#include "protocol/fdp_endpoint.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sodium.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

namespace glcave::fdp {

Micros monotonicMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

uint32_t randomId() {
  [[maybe_unused]] static const int ready = sodium_init();
  uint32_t id = 0;
  while (id == 0) id = randombytes_random();
  return id;
}

std::optional<Key> keyOf(const NetConfig& net) {
  if (net.key.size() != kKeySize) return std::nullopt;
  Key k;
  std::copy(net.key.begin(), net.key.end(), k.begin());
  return k;
}

// ---- EndpointBase ---------------------------------------------------------------------

EndpointBase::~EndpointBase() {
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

bool EndpointBase::startIo(std::string* err) {
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) {
    if (err) *err = std::string("fdp: eventfd: ") + std::strerror(errno);
    return false;
  }
  io_ = std::thread([this] {
    io_tid_ = static_cast<int>(gettid());
    ioLoop();
  });
  // Known before the first caller can ask (the thread sets it first thing).
  while (io_tid_ == 0) std::this_thread::yield();
  return true;
}

void EndpointBase::stopIo() {
  if (!io_.joinable()) return;
  stop_ = true;
  wake();
  io_.join();
}

void EndpointBase::wake() {
  uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void EndpointBase::sendRoute(Route route, std::span<const uint8_t> bytes) {
  // The sender's DATA (first sends and repairs) points into its retransmit buffer, unchanged
  // until its next poll() or queue(), and flushSends() runs before either: staged in place.
  const bool in_place = stage_data_in_place_ && bytes.size() > kHeaderTypeOffset &&
                        bytes[kHeaderTypeOffset] == static_cast<uint8_t>(Type::kData);
  auto stage = [&](const Endpoint& to) {
    if (in_place) {
      pending_.addRef(to, bytes);
      return;
    }
    if (pending_.add(to, bytes)) return;
    flushSends();  // the arena is full: send what it holds, then stage
    if (!pending_.add(to, bytes)) data_.sendTo(to, bytes);  // larger than the arena
  };
  if (route == Route::kSender) {
    if (sender_addr_) stage(*sender_addr_);
    return;
  }
  if (route == Route::kMember) {
    if (const Endpoint* to = memberAddress(bytes)) {
      stage(*to);
      return;
    }
  }
  for (const Endpoint& to : data_.destinations()) stage(to);
}

void EndpointBase::flushSends() {
  // A full send buffer is back-pressure, not loss: wait for room (briefly) and go on where
  // the kernel stopped; after 50 waits without progress the rest is dropped (counted; FDP
  // repairs it).
  int stuck = 0;
  while (!pending_.empty() && stuck < 50) {
    size_t before = pending_.pending();
    data_.sendQueued(pending_);
    if (pending_.empty()) break;
    int e = data_.stats().last_send_errno;
    if (pending_.pending() == before) {
      if (e != EAGAIN && e != EWOULDBLOCK && e != ENOBUFS) {
        // Not a matter of room (e.g. EPERM from a firewall): skip that datagram.
        pending_.skipOne();
        continue;
      }
      ++stuck;
    } else {
      stuck = 0;
    }
    data_.waitWritable(2);
  }
  pending_.clear();
}

std::vector<Event> EndpointBase::takeEvents() {
  std::lock_guard lock(mu_);
  std::vector<Event> out(std::make_move_iterator(events_.begin()),
                         std::make_move_iterator(events_.end()));
  events_.clear();
  return out;
}

std::vector<Event> EndpointBase::waitEvents(int timeout_ms) {
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return !events_.empty(); });
  std::vector<Event> out(std::make_move_iterator(events_.begin()),
                         std::make_move_iterator(events_.end()));
  events_.clear();
  return out;
}

EndpointStats EndpointBase::stats() {
  std::lock_guard lock(mu_);
  EndpointStats s;
  fillStats(s);
  s.socket = data_.stats();
  if (listen_) s.control = listen_->stats();
  return s;
}

void EndpointBase::ioLoop() {
  RecvBatch batch(64);
  RecvBatch listen_batch(64);
  while (!stop_) {
    Micros wait_us;
    bool notify;
    {
      std::lock_guard lock(mu_);
      Micros now = monotonicMicros();
      pollCore(now);
      flushSends();
      notify = progressed();
      for (auto& e : coreEvents()) {
        events_.push_back(std::move(e));
        notify = true;
      }
      wait_us = deadline(now) - now;
    }
    if (notify) cv_.notify_all();

    pollfd fds[3];
    int n = 0;
    fds[n++] = {data_.fd(), POLLIN, 0};
    fds[n++] = {wake_fd_, POLLIN, 0};
    if (listen_) fds[n++] = {listen_->fd(), POLLIN, 0};
    timespec ts{static_cast<time_t>(wait_us / 1'000'000),
                static_cast<long>((wait_us % 1'000'000) * 1000)};
    if (wait_us > 0 && ppoll(fds, static_cast<nfds_t>(n), &ts, nullptr) <= 0) continue;
    if (fds[1].revents & POLLIN) {
      uint64_t v;
      [[maybe_unused]] ssize_t r = ::read(wake_fd_, &v, sizeof v);
    }
    // Drain the sockets, a batch of each at a time, handing datagrams to the state machine.
    // The listener's batch (NACKs, JOINs) is read after the data socket's (ACKs) and handled
    // with it, before the core is polled: a receiver sends its NACK before its next ACK, and
    // the NACK reached this host first, so its repair goes out before the data that ACK lets
    // through (the receiver takes data beyond it as proof that the repair was lost).
    for (int rounds = 0; rounds < 64; ++rounds) {
      size_t asked = batch.nextCallBuffers();
      size_t got = data_.receiveBatch(batch);
      size_t got_listen = listen_ ? listen_->receiveBatch(listen_batch) : 0;
      if (got == 0 && got_listen == 0) break;
      std::lock_guard lock(mu_);
      Micros now = monotonicMicros();
      for (size_t k = 0; k < got_listen; ++k)
        if (!listen_batch.truncated(k))
          onDatagram(listen_batch.data(k), listen_batch.source(k), now);
      for (size_t k = 0; k < got; ++k)
        if (!batch.truncated(k)) onDatagram(batch.data(k), batch.source(k), now);
      setBacklog(got > 0 && batch.buffersFilled() >= asked);
      pollCore(now);  // ACKs and repairs go out while the batch is fresh
      flushSends();
    }
    {
      std::lock_guard lock(mu_);
      setBacklog(false);
    }
  }
}

// ---- FdpSender ------------------------------------------------------------------------

std::unique_ptr<FdpSender> FdpSender::open(const NetConfig& net_in, SenderConfig base,
                                           std::string* err) {
  NetConfig net = net_in;
  if (std::string e = validateNetConfig(net); !e.empty()) {
    if (err) *err = e;
    return nullptr;
  }
  std::unique_ptr<FdpSender> s(new FdpSender());
  auto tx = UdpSocket::openSender(net, err);
  if (!tx) return nullptr;
  s->data_ = std::move(*tx);
  if (net.mode == NetConfig::Mode::kUnicast) {
    auto ip = parseIpv4(net.interface_addr);
    auto rx = UdpSocket::openBound(Endpoint::fromHost(ip ? *ip : 0, net.port), err,
                                   SocketBuffers{net.recv_buffer, net.send_buffer});
    if (!rx) return nullptr;
    s->listen_ = std::move(*rx);
  } else {
    auto rx = UdpSocket::openGroupReceiver(net, err);
    if (!rx) return nullptr;
    // The group listener hears JOIN, NACK and OOB; its own DATA looped back to it would
    // cost a copy per byte sent, so the kernel drops DATA before it is queued.
    std::string ferr;
    if (!rx->dropDatagramsWithByte(5, static_cast<uint8_t>(Type::kData), &ferr))
      std::fprintf(stderr, "fdp: %s (own DATA will be read back and skipped)\n", ferr.c_str());
    s->listen_ = std::move(*rx);
  }
  if (base.gso) s->data_.enableGso();
  s->stage_data_in_place_ = true;
  // The group listener takes coalesced datagrams whole: our own looped-back GSO DATA is then
  // dropped by the filter once per message instead of being split first.
  if (base.gso) s->listen_->enableGro();
  base.session = randomId();
  base.node_id = randomId();
  base.initial_seq = randomId();
  base.datagram_size = net.datagram_size;
  base.max_message = net.max_message;
  base.key = keyOf(net);
  s->session_ = base.session;
  if (auto ip = parseIpv4(net.interface_addr)) s->own_addr_be_ = htonl(*ip);
  s->core_ = std::make_unique<Sender>(base);
  if (!s->startIo(err)) return nullptr;
  return s;
}

FdpSender::~FdpSender() {
  stopIo();
}

void FdpSender::pollCore(Micros now) {
  core_->poll(now, [this](Route r, std::span<const uint8_t> b) { sendRoute(r, b); });
}

Micros FdpSender::deadline(Micros now) {
  return core_->nextDeadline(now);
}

void FdpSender::onDatagram(std::span<const uint8_t> bytes, const Endpoint& from, Micros now) {
  core_->onDatagram(bytes, now);
  if (uint32_t id = core_->lastMember()) member_addr_[id] = from;
}

const Endpoint* FdpSender::memberAddress(std::span<const uint8_t> bytes) const {
  if (bytes.size() < kHeaderDestOffset + 4) return nullptr;
  uint32_t dest = 0;
  for (size_t i = 0; i < 4; ++i)
    dest |= static_cast<uint32_t>(bytes[kHeaderDestOffset + i]) << (8 * i);
  auto it = member_addr_.find(dest);
  if (it == member_addr_.end()) return nullptr;
  // A receiver on this host may share its port with our group listener, which would get the
  // datagram instead (and drop it: it drops DATA).
  if ((ntohl(it->second.addr_be) >> 24) == 127 || it->second.addr_be == own_addr_be_)
    return nullptr;
  // Receivers sharing an address (several on one host and port): a unicast datagram would
  // reach only one of them, maybe not this one.
  for (const auto& [id, addr] : member_addr_)
    if (id != dest && addr == it->second) return nullptr;
  return &it->second;
}

void FdpSender::fillStats(EndpointStats& s) {
  s.sender = core_->stats();
}

bool FdpSender::send(std::span<const uint8_t> message, int timeout_ms, std::string* err) {
  std::unique_lock lock(mu_);
  auto room = [&] { return core_->unsentBytes() <= max_unsent_; };
  if (timeout_ms < 0) {
    cv_.wait(lock, room);
  } else if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), room)) {
    if (err)
      *err = "fdp: send timed out after " + std::to_string(timeout_ms) +
             " ms: the receivers' windows stayed shut";
    return false;
  }
  if (!core_->queue(message, err)) return false;
  lock.unlock();
  wake();
  return true;
}

bool FdpSender::flush(int stall_ms) {
  std::unique_lock lock(mu_);
  while (!core_->idle()) {
    const uint32_t oldest = core_->oldestUnacked();
    if (!cv_.wait_for(lock, std::chrono::milliseconds(stall_ms),
                      [&] { return core_->idle() || core_->oldestUnacked() != oldest; }))
      return false;
  }
  return true;
}

bool FdpSender::waitForMembers(const std::vector<std::string>& names, int timeout_ms) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                      [&] { return core_->haveMembers(names); });
}

void FdpSender::sendOob(std::span<const uint8_t> payload) {
  std::lock_guard lock(mu_);
  core_->sendOob(payload, [this](Route r, std::span<const uint8_t> b) { sendRoute(r, b); });
  flushSends();
}

bool FdpSender::dropMember(const std::string& name, const std::string& reason,
                           Micros unless_heard_within_us) {
  bool dropped;
  {
    std::lock_guard lock(mu_);
    dropped = core_->dropMember(name, reason, monotonicMicros(), unless_heard_within_us);
  }
  wake();  // the window may have opened
  return dropped;
}

std::vector<std::string> FdpSender::members() {
  std::lock_guard lock(mu_);
  return core_->liveMemberNames();
}

// ---- FdpReceiver ----------------------------------------------------------------------

std::unique_ptr<FdpReceiver> FdpReceiver::open(const NetConfig& net_in, ReceiverConfig base,
                                               std::string* err) {
  NetConfig net = net_in;
  if (std::string e = validateNetConfig(net); !e.empty()) {
    if (err) *err = e;
    return nullptr;
  }
  std::unique_ptr<FdpReceiver> r(new FdpReceiver());
  auto sock = UdpSocket::openGroupReceiver(net, err);
  if (!sock) return nullptr;
  r->data_ = std::move(*sock);
  if (base.gro) r->data_.enableGro();
  r->data_.setReceiveCoalescing(base.coalesce_wait, base.coalesce_min_buffers);
  // What the sender has beyond the highest seq received must fit the kernel's socket
  // buffer, or datagrams are dropped before they are read. The kernel charges each datagram
  // its buffer's true size (about twice the payload for small datagrams), so at most a third
  // of the buffer is granted. The credit window (the receiver's ring) may be larger: a
  // missing seq holds its start while later data, read in time, fills it.
  size_t fits = r->data_.recvBufferBytes() / 3;
  if (fits < (1u << 20) && base.in_flight_bytes > fits)
    std::fprintf(stderr,
                 "fdp: receive buffer is only %zu bytes: in-flight data cut to %zu bytes "
                 "(raise net.core.rmem_max or run with CAP_NET_ADMIN for speed)\n",
                 r->data_.recvBufferBytes(), fits);
  base.socket_bytes = fits;
  base.node_id = randomId();
  base.seed = randomId();
  base.key = keyOf(net);
  r->core_ = std::make_unique<Receiver>(base);
  if (!r->startIo(err)) return nullptr;
  return r;
}

FdpReceiver::~FdpReceiver() {
  stopIo();
}

void FdpReceiver::pollCore(Micros now) {
  core_->poll(now, [this](Route r, std::span<const uint8_t> b) { sendRoute(r, b); });
}

Micros FdpReceiver::deadline(Micros now) {
  return core_->nextDeadline(now);
}

void FdpReceiver::onDatagram(std::span<const uint8_t> bytes, const Endpoint& from, Micros now) {
  size_t before = core_->pendingMessages();
  core_->onDatagram(bytes, now);
  if (core_->lastFromSender()) sender_addr_ = from;
  // Wake receive() only when a message was completed: waking it for every datagram while
  // messages wait cost a futex call per datagram (receive() wakes on its own predicate).
  if (core_->pendingMessages() > before) cv_.notify_all();
}

void FdpReceiver::fillStats(EndpointStats& s) {
  s.receiver = core_->stats();
}

std::optional<std::vector<uint8_t>> FdpReceiver::receive(int timeout_ms, uint32_t* session) {
  std::unique_lock lock(mu_);
  auto ready = [&] { return core_->pendingMessages() > 0; };
  if (timeout_ms < 0)
    cv_.wait(lock, ready);
  else if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), ready))
    return std::nullopt;
  auto m = core_->pop();
  if (session) *session = core_->session();
  lock.unlock();
  wake();  // credit may have reopened: let the I/O thread ACK it
  return m;
}

void FdpReceiver::recycle(std::vector<uint8_t>&& buffer) {
  std::lock_guard lock(mu_);
  core_->recycle(std::move(buffer));
}

void FdpReceiver::sendOob(std::span<const uint8_t> payload) {
  std::lock_guard lock(mu_);
  core_->sendOob(payload, [this](Route r, std::span<const uint8_t> b) { sendRoute(r, b); });
  flushSends();
}

void FdpReceiver::leave(std::string_view reason) {
  std::lock_guard lock(mu_);
  core_->leave(reason, [this](Route r, std::span<const uint8_t> b) { sendRoute(r, b); });
  flushSends();
}

bool FdpReceiver::welcomed() {
  std::lock_guard lock(mu_);
  return core_->welcomed();
}

std::optional<std::string> FdpReceiver::senderHost() {
  std::lock_guard lock(mu_);
  if (!sender_addr_) return std::nullopt;
  std::string s = sender_addr_->str();
  return s.substr(0, s.rfind(':'));
}

}  // namespace glcave::fdp
