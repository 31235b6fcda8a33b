// FDP on real UDP sockets: a background I/O thread drives the sender or receiver state
// machine with the monotonic clock, while the caller sends or receives whole messages.
// The state machines hold all protocol logic (fdp_sender.h, fdp_receiver.h); this file
// only moves bytes and time between them and the sockets.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "protocol/fdp_receiver.h"
#include "protocol/fdp_sender.h"
#include "protocol/net_config.h"
#include "protocol/udp_socket.h"

namespace glcave::fdp {

Micros monotonicMicros();
// A random non-zero 32-bit id (session ids, node ids), from libsodium's generator.
uint32_t randomId();
// The key of a validated NetConfig, if it has one.
std::optional<Key> keyOf(const NetConfig& net);

struct EndpointStats {
  SenderStats sender;
  ReceiverStats receiver;
  SocketStats socket;   // data socket
  SocketStats control;  // second socket of a sender (group listener), if any
};

// Runs `poll` of one state machine on an I/O thread (shared by both endpoints).
class EndpointBase {
 public:
  virtual ~EndpointBase();
  // Events reported since the last call (joins, deaths, losses, OOB payloads).
  std::vector<Event> takeEvents();
  // Waits until an event arrives or the timeout passes; returns what arrived.
  std::vector<Event> waitEvents(int timeout_ms);
  EndpointStats stats();
  // The I/O thread's kernel thread id (0 until it runs): whoever schedules the swap
  // (common/swap_priority.h) raises it with the thread that waits for its events.
  int ioThreadId() const { return io_tid_.load(); }

 protected:
  EndpointBase() = default;
  bool startIo(std::string* err);
  void stopIo();
  void wake();
  // Implemented by each endpoint, called with mu_ held.
  virtual void pollCore(Micros now) = 0;
  virtual Micros deadline(Micros now) = 0;
  virtual void onDatagram(std::span<const uint8_t> bytes, const Endpoint& from, Micros now) = 0;
  virtual std::vector<Event> coreEvents() = 0;
  virtual void fillStats(EndpointStats& s) = 0;
  // The data socket may hold more unread datagrams (the last batch was full), or not.
  virtual void setBacklog(bool) {}
  // Route::kMember: the address of the receiver a datagram's header names, or null (then it
  // goes to the group).
  virtual const Endpoint* memberAddress(std::span<const uint8_t>) const { return nullptr; }
  // Called with mu_ held after each round of the I/O loop: whether the callers waiting on cv_
  // may have something new to see (events always wake them).
  virtual bool progressed() { return true; }

  // Stages a datagram the state machine emitted; flushSends() sends what is staged in one
  // sendmmsg (GSO runs where the kernel allows). Both with mu_ held.
  void sendRoute(Route route, std::span<const uint8_t> bytes);
  void flushSends();

  std::mutex mu_;
  std::condition_variable cv_;
  UdpSocket data_;                       // sends to the group; receives unicast replies
  std::optional<UdpSocket> listen_;      // sender only: hears JOIN/NACK/OOB on the group
  std::optional<Endpoint> sender_addr_;  // receiver only: where kSender datagrams go
  std::deque<Event> events_;
  SendBatch pending_;
  // Sender only: stage DATA datagrams by reference (SendBatch::addRef), not by copy.
  bool stage_data_in_place_ = false;

 private:
  void ioLoop();
  std::thread io_;
  std::atomic<bool> stop_{false};
  std::atomic<int> io_tid_{0};
  int wake_fd_ = -1;
};

class FdpSender : public EndpointBase {
 public:
  // Opens the sockets and starts the I/O thread. `base` supplies the protocol settings;
  // session and node ids are drawn at random, datagram size, max message and key come
  // from `net`.
  static std::unique_ptr<FdpSender> open(const NetConfig& net, SenderConfig base, std::string* err);
  ~FdpSender() override;

  // Queues a message; blocks while more than `max_unsent` bytes wait to be sent (the
  // receivers' windows hold the sender back). False with *err on a time-out or a message
  // that is too large. timeout_ms < 0 waits forever.
  bool send(std::span<const uint8_t> message, int timeout_ms = -1, std::string* err = nullptr);
  // Waits until every queued message is acknowledged by every live member. It gives up
  // (false) only after `stall_ms` in which no datagram was acknowledged: a slow receiver
  // that is still catching up is waited for, a silent one is not.
  bool flush(int stall_ms);
  // Waits until each named receiver has joined and granted credit.
  bool waitForMembers(const std::vector<std::string>& names, int timeout_ms);
  void sendOob(std::span<const uint8_t> payload);
  // As Sender::dropMember; `unless_heard_within_us` > 0 spares a member heard that recently.
  bool dropMember(const std::string& name, const std::string& reason,
                  Micros unless_heard_within_us = 0);
  std::vector<std::string> members();
  uint32_t session() const { return session_; }
  void setMaxUnsent(size_t bytes) { max_unsent_ = bytes; }

 private:
  FdpSender() = default;
  void pollCore(Micros now) override;
  Micros deadline(Micros now) override;
  void onDatagram(std::span<const uint8_t> bytes, const Endpoint& from, Micros now) override;
  std::vector<Event> coreEvents() override { return core_->takeEvents(); }
  void fillStats(EndpointStats& s) override;
  const Endpoint* memberAddress(std::span<const uint8_t> bytes) const override;

  std::unique_ptr<Sender> core_;
  std::map<uint32_t, Endpoint> member_addr_;  // where each member's ACKs and NACKs come from
  uint32_t own_addr_be_ = 0;                  // net.interface_addr
  uint32_t session_ = 0;
  size_t max_unsent_ = 4u << 20;
};

class FdpReceiver : public EndpointBase {
 public:
  static std::unique_ptr<FdpReceiver> open(const NetConfig& net, ReceiverConfig base,
                                           std::string* err);
  ~FdpReceiver() override;

  // The next message in order; nullopt after timeout_ms (< 0: forever). With `session`, also
  // the session the message belongs to (it changes when a restarted master took over).
  std::optional<std::vector<uint8_t>> receive(int timeout_ms, uint32_t* session = nullptr);
  // Optional: gives a received message's buffer back for a later message (Receiver::recycle):
  // no allocation and no page faults per message for a caller that does.
  void recycle(std::vector<uint8_t>&& buffer);
  void sendOob(std::span<const uint8_t> payload);
  // Says goodbye to the sender (it stops waiting for this receiver at once).
  void leave(std::string_view reason);
  bool welcomed();
  // The unicast address ("a.b.c.d") the sender's datagrams come from, once one came: where
  // its journal server listens (protocol/journal_channel.h).
  std::optional<std::string> senderHost();

 private:
  FdpReceiver() = default;
  void pollCore(Micros now) override;
  Micros deadline(Micros now) override;
  void onDatagram(std::span<const uint8_t> bytes, const Endpoint& from, Micros now) override;
  std::vector<Event> coreEvents() override { return core_->takeEvents(); }
  void fillStats(EndpointStats& s) override;
  void setBacklog(bool backlog) override { core_->setBacklog(backlog); }
  // receive() waits for a complete message, and onDatagram wakes it when one is: a wake-up
  // per I/O round woke it in vain for every NACK timer and every datagram batch.
  bool progressed() override { return false; }

  std::unique_ptr<Receiver> core_;
};

}  // namespace glcave::fdp
