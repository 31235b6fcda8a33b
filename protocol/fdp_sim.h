// A seeded simulated network for testing the FDP state machines exactly: loss, duplication,
// corruption, delay and reordering per delivery, simulated time, no sockets. Used by the
// unit tests and by the fuzz target of reassembly.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <queue>
#include <random>
#include <vector>

#include "protocol/fdp_receiver.h"
#include "protocol/fdp_sender.h"

namespace glcave::fdp {

struct LinkModel {
  double loss = 0;       // probability a delivery is dropped
  double duplicate = 0;  // probability a delivery arrives twice
  double corrupt = 0;    // probability one byte of a delivery is flipped
  Micros delay = 100;    // base one-way delay
  Micros jitter = 0;     // extra uniform delay in [0, jitter): reorders datagrams
  // Throughput model (0 = unlimited, the default): the sender's link carries its datagrams
  // one after another at sender_rate bytes per second, and each receiver handles what
  // reaches it one after another at receiver_rate, in arrival order, from a queue of at most
  // receiver_queue bytes (the socket buffer; beyond it datagrams are dropped and counted).
  // A receiver is told it has a backlog (Receiver::setBacklog) while 64 or more datagrams
  // wait in its queue, as the endpoint does when a receive batch comes back full.
  double sender_rate = 0;
  double receiver_rate = 0;
  size_t receiver_queue = 0;
  bool loss_to_sender = true;  // false: datagrams to the sender are never lost (nft on receivers)
};

// Deterministic message i of a test stream: sizes mixed from 0 bytes to `max_size`.
std::vector<uint8_t> testMessage(uint64_t seed, uint64_t i, size_t max_size);

class SimNet {
 public:
  SimNet(uint64_t seed, LinkModel link) : rng_(seed), link_(link) {}

  Sender& addSender(SenderConfig c);
  Receiver& addReceiver(ReceiverConfig c);
  // Receivers in the order added.
  std::vector<std::unique_ptr<Receiver>>& receivers() { return receivers_; }
  Sender& sender() { return *sender_; }

  // Injects raw bytes to every receiver (a forger on the group) or to the sender.
  void injectToReceivers(std::vector<uint8_t> bytes);
  void injectToSender(std::vector<uint8_t> bytes);
  // Every datagram the sender put on the wire so far (for replay attacks).
  const std::vector<std::vector<uint8_t>>& senderCapture() const { return capture_; }
  void setCapture(bool on) { capture_on_ = on; }

  // A receiver that is switched off neither gets nor sends anything (a crashed node).
  void setAlive(size_t receiver, bool alive) { alive_[receiver] = alive; }

  // Runs until `done()` is true or simulated time passes `until`. `step` runs after each
  // round of polling (the test's producer and consumers). Returns false on time-out.
  bool run(Micros until, const std::function<bool()>& done,
           const std::function<void(Micros)>& step);
  Micros now() const { return now_; }
  uint64_t delivered() const { return deliveries_; }
  // Datagrams dropped because a receiver's queue was full (receiver_queue).
  uint64_t queueDrops() const { return queue_drops_; }

 private:
  struct Pending {
    Micros at;
    uint64_t order;
    int dest;  // -1 = sender, else receiver index
    std::vector<uint8_t> bytes;
    bool operator>(const Pending& o) const { return at != o.at ? at > o.at : order > o.order; }
  };
  void send(int from, Route route, std::span<const uint8_t> bytes);
  void deliverTo(int dest, std::span<const uint8_t> bytes, bool faults, double depart);
  Emit emitFor(int from);

  std::mt19937_64 rng_;
  LinkModel link_;
  std::unique_ptr<Sender> sender_;
  std::vector<std::unique_ptr<Receiver>> receivers_;
  std::vector<bool> alive_;
  double tx_free_ = 0;              // when the sender's link is free (µs)
  std::vector<double> rx_free_;     // when each receiver is done with its queue (µs)
  std::vector<size_t> rx_waiting_;  // datagrams waiting for each receiver
  uint64_t queue_drops_ = 0;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> queue_;
  std::vector<std::vector<uint8_t>> capture_;
  bool capture_on_ = false;
  uint64_t order_ = 0;
  uint64_t deliveries_ = 0;
  Micros now_ = 0;
};

}  // namespace glcave::fdp
