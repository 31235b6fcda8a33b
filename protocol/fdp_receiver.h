// FDP receiver: joins a session, buffers datagrams within the credit window it advertises,
// delivers messages in order exactly once, NACKs gaps with random back-off (and stays quiet
// when another receiver already asked), acknowledges with its remaining credit.
// Socket-free and clock-free. Spec: docs/protocol.md, "Receiver".
#pragma once

#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "protocol/fdp_types.h"
#include "protocol/wire.h"

namespace glcave::fdp {

struct ReceiverConfig {
  std::string name = "receiver";
  uint32_t node_id = 2;  // random per process (the endpoint picks it)
  // What the receiver buffers for out-of-order and undelivered data (its ring): the credit
  // window. A seq still missing (a repair on its way) holds the window's start, so under loss
  // this must cover the data sent during the slowest repair, not just one round trip.
  size_t window_bytes = 32u << 20;
  // Most bytes the sender may have sent beyond the highest seq received, 0 = no such cap.
  // Unlike the window it does not wait for repairs, so a hole does not shut the sender out
  // while later data keeps arriving; what it bounds is the data queued ahead of a repair in
  // the socket buffer (a repair waits behind it), and it must fit that buffer: the endpoint
  // cuts it to a third of the buffer the kernel granted.
  size_t in_flight_bytes = 1u << 20;
  // ... but never fewer datagrams than this (large datagrams: 1 MiB is 17 of 60 000 bytes,
  // and the sender would wait for an ACK every few datagrams), and never more than
  // socket_bytes (0 = unknown) holds: the endpoint sets that to a third of the buffer the
  // kernel granted (it charges a datagram about twice its payload; beyond the buffer
  // datagrams are lost before they are read).
  size_t in_flight_min_datagrams = 256;
  size_t socket_bytes = 0;
  std::optional<Key> key;
  Micros join_interval = 50'000;  // JOIN repeated until WELCOME
  Micros ack_interval = 2'000;    // ACK at most this long after new data
  Micros keepalive = 200'000;     // ACK at least this often (liveness)
  Micros nack_delay = 1'000;      // a gap younger than this may be mere reordering
  Micros nack_backoff = 2'000;    // first NACK at nack_delay + a random [0, this)
  // A NACK also asks for every missing seq that would be due within this long (first
  // requests only once missing for nack_delay): one datagram, and one wake-up of the sender,
  // for several gaps instead of one each. 0 = each seq exactly when due.
  Micros nack_coalesce = 2'000;
  // NACKs go to the sender only (false, the default) or to the group (true). To the group,
  // every other receiver wakes for each NACK (at 5 % loss on 4 receivers that was 3 NACKs
  // heard for every one sent, and the receivers' wake-ups quadrupled); in return a receiver
  // that hears another's NACK for a seq it misses postpones its own (NACK suppression, worth
  // it only when the receivers lose the same datagrams; the sender's repair hold-off already
  // answers several requests for one seq with one repair).
  bool nack_to_group = false;
  // NACK again for a still-missing seq after the repair timeout: srtt + 4 rttvar of the
  // measured NACK-to-repair time (RFC 6298 style, Karn's rule), kept within these bounds,
  // starting from nack_retry; doubled for each further request of the same seq (RFC 6298
  // 5.5 back-off: a repair late behind a queue is not asked for again and again), at most
  // nack_retry_max.
  Micros nack_retry = 15'000;
  Micros nack_retry_min = 10'000;
  Micros nack_retry_max = 500'000;
  Micros sender_timeout = 2'000'000;
  uint64_t seed = 1;  // back-off randomness
  // Endpoint only (FdpReceiver): take coalesced datagrams from the kernel (UDP_GRO).
  bool gro = true;
  // Endpoint only: UdpSocket::setReceiveCoalescing (wait once this long when fewer than
  // coalesce_min_buffers receive buffers are waiting). 0 = off, the default.
  Micros coalesce_wait = 0;
  size_t coalesce_min_buffers = 8;
  // Most buffers given back with recycle() that are kept for later messages. 4 let a mixed
  // stream (1 B to 4 MiB) allocate fresh buffers again and again: 30 page faults per MB at
  // each loopback receiver, 9 with 16 (docs/performance.md, "Loopback, issue 2 again").
  // Only callers of recycle() keep any (the benchmarks; not the slave).
  size_t spare_buffers = 16;
};

struct ReceiverStats {
  uint64_t datagrams = 0;   // accepted DATA datagrams (first copies)
  uint64_t duplicates = 0;  // DATA already held or delivered
  uint64_t overflow = 0;    // DATA beyond the advertised window (must stay 0)
  uint64_t messages = 0;    // messages delivered
  uint64_t bytes = 0;       // message bytes delivered
  uint64_t nacks_sent = 0;
  uint64_t nacked_seqs = 0;
  uint64_t renacked_seqs = 0;     // of which asked for again (the repair did not come in time)
  uint64_t renacked_early = 0;    // of those, asked again because later data came first
  Micros repair_timeout = 0;      // current NACK retry timeout (adaptive)
  uint64_t nacks_suppressed = 0;  // seqs not NACKed because another receiver did
  uint64_t acks_sent = 0;
  uint64_t rejected = 0;          // failed parse: bad magic/version/length/CRC/MAC/body
  uint64_t rejected_auth = 0;     // of which MAC failures or missing authentication
  uint64_t replays = 0;           // authentic but already-seen packet numbers
  uint64_t foreign = 0;           // other sessions' datagrams
  uint64_t lost_messages = 0;     // gaps the sender could no longer repair (must stay 0)
  size_t max_held = 0;            // most datagrams buffered at once
  size_t max_queued_bytes = 0;    // most bytes of delivered messages not yet taken at once
  size_t slot_buffers = 0;        // payload buffers allocated for held seqs (follows max_held)
  uint64_t sessions_changed = 0;  // a restarted master's new session joined
};

class Receiver {
 public:
  explicit Receiver(ReceiverConfig config);

  void onDatagram(std::span<const uint8_t> bytes, Micros now);
  // Emits JOINs, ACKs and NACKs that are due.
  void poll(Micros now, const Emit& emit);
  Micros nextDeadline(Micros now) const;

  // The next complete message in order, if any. Popping frees credit. The vector is the
  // caller's: nothing in the receiver refers to it any more.
  std::optional<std::vector<uint8_t>> pop();
  // Optional: gives a popped message's buffer back once the caller is done with it. A later
  // message is assembled in it instead of a fresh allocation, whose pages the kernel would
  // fault in again for every message. Its contents are discarded; at most
  // config().spare_buffers are kept (the smallest go). Once anything was given back, new
  // buffers are allocated with a power-of-two capacity, so that later messages fit them.
  void recycle(std::vector<uint8_t>&& buffer);
  size_t spareBuffers() const { return spare_.size(); }
  size_t pendingMessages() const { return delivered_.size(); }

  // The endpoint says whether more datagrams may wait unread in the socket (its last batch
  // was full). While they may, a seq already NACKed is not asked for again: its repair may be
  // among them, and the time it waited there is not the sender's delay.
  void setBacklog(bool backlog) { backlog_ = backlog; }

  // Sends an out-of-band datagram (swap barrier Ready) to the group.
  void sendOob(std::span<const uint8_t> payload, const Emit& emit);
  // Says goodbye to the sender.
  void leave(std::string_view reason, const Emit& emit);

  std::vector<Event> takeEvents() { return std::exchange(events_, {}); }
  bool welcomed() const { return state_ != State::kJoining; }
  // True if the datagram just handled came from this session's sender (the endpoint
  // learns the sender's address from it).
  bool lastFromSender() const { return last_from_sender_; }
  uint32_t session() const { return session_; }
  const ReceiverStats& stats() const { return stats_; }
  const ReceiverConfig& config() const { return cfg_; }
  // The window in datagrams, once welcomed.
  size_t windowDatagrams() const { return window_; }
  // The in-flight cap in datagrams (0 = none), once welcomed.
  size_t inFlightDatagrams() const { return in_flight_; }
  // The limit advertised in the last ACK (the sender may send every seq before it).
  uint32_t advertisedLimit() const { return acked_limit_; }
  uint32_t nextExpected() const { return expected_; }

 private:
  enum class State { kJoining, kActive };
  struct Slot {
    bool present = false;
    bool in_message = false;  // present, and its payload already written into asm_buf_
    uint32_t msg_id = 0, frag_index = 0, frag_count = 0;
    Micros nack_due = 0;    // when missing: next time to NACK it
    bool nacked = false;    // asked for at least once
    bool renacked = false;  // asked for more than once (no RTT sample then)
    uint8_t nacks = 0;      // requests so far: the retry interval doubles with each
    bool marked = false;    // a NACK for it is out (ours or another receiver's) ...
    uint32_t mark = 0;      // ... sent when this was our advertised limit
    Micros nacked_at = 0;
    Micros missing_at = 0;  // when it was found missing
    std::vector<uint8_t> payload;
  };

  const Key* key() const { return cfg_.key ? &*cfg_.key : nullptr; }
  Header header(Type t, uint32_t dest = 0);
  Slot& at(uint32_t seq) { return ring_[seq & (ring_.size() - 1)]; }
  bool isKnownDuplicate(std::span<const uint8_t> bytes);
  void onWelcome(const Datagram& d, Micros now);
  void startOver(uint32_t new_session, Micros now);
  void onData(const Datagram& d, Micros now);
  void markMissingUpTo(uint32_t end, Micros now);
  void setMark(Slot& s);                   // a NACK for this seq is out now
  void sampleRepair(Slot& s, Micros now);  // a NACKed seq arrived: update the timeout
  void deliverInOrder();
  void startBuffer(size_t need);  // asm_buf_ empty with room for `need` bytes
  void consume(uint32_t msg_id, uint32_t index, uint32_t count, std::span<const uint8_t> payload);
  // A fragment of the message being assembled that arrived ahead of a missing one: written
  // into its place in asm_buf_ at once (no copy held in the ring, none again on delivery).
  bool writeAhead(const DataBody& b);
  void finishFragment();  // asm_next_ moves on; the message is delivered when complete
  uint32_t computeLimit();
  void sendAck(Micros now, const Emit& emit);
  void sendNacks(Micros now, const Emit& emit);
  void event(Event::Kind k, std::string text);

  ReceiverConfig cfg_;
  State state_ = State::kJoining;
  std::mt19937_64 rng_;
  uint64_t packet_ = 0;
  uint32_t session_ = 0;
  uint32_t sender_id_ = 0;
  ReplayWindow sender_replay_;
  size_t datagram_size_ = 0;
  size_t payload_size_ = 0;
  size_t max_message_ = 0;

  uint32_t expected_ = 0;          // next seq to deliver
  uint32_t highest_ = 0;           // one past the highest seq known to exist
  uint32_t limit_ = 0;             // advertised: seqs before this are accepted
  size_t window_ = 0;              // credit window in datagrams
  size_t in_flight_ = 0;           // in-flight cap in datagrams (0 = none)
  size_t ack_span_ = 0;            // min(window, in-flight cap): paces the ACKs
  uint32_t received_end_ = 0;      // one past the highest seq received
  std::vector<Slot> ring_;         // power of two >= window_
  size_t held_ = 0;                // present slots in the ring
  std::vector<uint32_t> missing_;  // seqs marked missing, in seq order (some may have arrived)
  // Payload buffers of ring slots handed back once their seq was delivered: a held seq takes
  // one, so memory follows the most seqs held at once, not every slot of the (large) ring.
  std::vector<std::vector<uint8_t>> slot_spare_;
  Micros next_nack_ = INT64_MAX;
  // The least `mark` of the missing seqs a NACK is out for (valid while marks_): once DATA
  // at or beyond it arrives, a repair sent for that NACK would have come before it.
  bool marks_ = false;
  uint32_t mark_min_ = 0;
  bool backlog_ = false;
  Micros srtt_ = 0, rttvar_ = 0;  // NACK-to-repair time estimate (0 = no sample yet)
  Micros repair_timeout_ = 0;

  // Message being assembled, and complete messages not yet popped.
  bool assembling_ = false;
  uint32_t asm_id_ = 0, asm_next_ = 0, asm_count_ = 0;
  std::vector<uint8_t> asm_buf_;
  std::deque<std::vector<uint8_t>> delivered_;
  std::vector<std::vector<uint8_t>> spare_;  // given back by recycle()
  bool recycling_ = false;                   // recycle() was called at least once
  size_t delivered_bytes_ = 0;

  Micros last_join_ = INT64_MIN / 2;
  Micros last_ack_ = INT64_MIN / 2;
  Micros last_heard_ = 0;
  bool ack_due_ = false;
  bool ack_now_ = false;
  uint32_t unacked_ = 0;  // datagrams since the last ACK
  uint32_t acked_limit_ = 0;
  bool sender_lost_ = false;
  bool last_from_sender_ = false;
  Datagram in_;  // the datagram being handled (parsed in place: no allocation per datagram)
  std::vector<Event> events_;
  ReceiverStats stats_;
};

}  // namespace glcave::fdp
