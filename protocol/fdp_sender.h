// FDP sender: cuts messages into sequenced datagrams, sends them no faster than the slowest
// live receiver's credit window allows, repairs NACKed losses from a retransmit buffer,
// tracks membership. Socket-free and clock-free: feed it datagrams and the time, it emits
// datagrams and events. Spec: docs/protocol.md, "Sender".
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "protocol/fdp_types.h"
#include "protocol/wire.h"

namespace glcave::fdp {

struct SenderConfig {
  uint32_t session = 1;      // random per master run (the endpoint picks it)
  uint32_t node_id = 1;      // this sender's source id
  uint32_t initial_seq = 0;  // first sequence number (random in production; tests pick wraps)
  size_t datagram_size = kDefaultDatagramSize;
  size_t max_message = 64u << 20;
  std::optional<Key> key;           // set: every datagram carries a MAC, and only MAC'd ones count
  Micros heartbeat_idle = 100'000;  // heartbeat period when everything is acknowledged
  Micros heartbeat_busy = 5'000;    // ... when data is unacknowledged or the window is shut
  Micros tail_probe = 500;          // least time between a burst's tail heartbeats
  Micros dead_timeout = 2'000'000;  // a receiver silent this long is dead
  Micros stall_timeout = 10'000'000;  // a receiver making no progress this long is dead
  // NACKs for a seq repaired less than one round trip ago are ignored: they were sent before
  // the repair could have reached their receiver. The round trip is measured (a seq's
  // first transmission to the ACK that first covers it, Karn's rule; smoothed: srtt +
  // 2 rttvar) and kept within [repair_holdoff, repair_holdoff_max]; repair_holdoff alone
  // until the first sample. The
  // default max equals the min (a fixed 5 ms): letting the hold-off grow with the round trip
  // cut repeat repairs but lowered goodput at 5 % loss in the namespace benchmark (a repeat
  // request ignored waits for the receiver's next, backed-off retry; docs/performance.md).
  Micros repair_holdoff = 5'000;
  Micros repair_holdoff_max = 5'000;
  double rate_limit = 0;   // bytes per second, 0 = window-limited only
  size_t max_burst = 256;  // most new datagrams one poll() emits
  // A repair asked for by one receiver only goes to that receiver (Route::kMember), not to
  // the group: the other receivers, which have the seq, do not take (and drop) a copy each.
  // Asked for by two or more before it went out, or again by the one it went to: to the group.
  bool unicast_repairs = true;
  // Endpoint only (FdpSender): send runs of equal-size datagrams as UDP GSO messages where
  // the kernel supports it (falls back to one datagram per message when it refuses).
  bool gso = true;
};

struct SenderStats {
  uint64_t messages_queued = 0;
  uint64_t datagrams_sent = 0;  // first transmissions
  uint64_t bytes_sent = 0;      // payload bytes, first transmissions
  uint64_t retransmits = 0;
  uint64_t unicast_repairs = 0;  // of which sent to the one receiver that asked
  uint64_t repeat_repairs = 0;   // of which a seq already repaired before
  uint64_t nacks_received = 0;
  uint64_t nacked_seqs = 0;         // sequence numbers asked for
  uint64_t repairs_suppressed = 0;  // asked for again within the holdoff
  uint64_t window_stalls = 0;       // polls that had data but no credit
  uint64_t rejected = 0;            // datagrams that failed parse (CRC, MAC, malformed)
  uint64_t rejected_auth = 0;       // of which MAC failures or missing auth
  uint64_t replays = 0;             // authentic datagrams with a packet number seen before
  uint64_t foreign = 0;             // datagrams of another session
  uint64_t drops_spared = 0;        // dropMember calls refused: the member was still heard
  uint64_t readmitted = 0;          // dropped members back in the window (their ACKs resumed)
  uint64_t heartbeats = 0;
  uint64_t members_dead = 0;  // receivers declared dead (silent, stalled, dropped, replaced)
  // Smoothed round trip to the receivers (0 = no sample yet): a seq's first transmission to
  // the ACK that first covers it, so it includes the receivers' ACK delay (at most their
  // ack_interval, 2 ms, at a burst's tail; none while ACKs are due by count).
  Micros srtt = 0;
  Micros repair_holdoff = 0;  // current hold-off for repeated NACKs of a repaired seq
};

class Sender {
 public:
  explicit Sender(SenderConfig config);

  // Queues a message (cut into datagrams now, sent by poll()). False with *error if it is
  // larger than max_message.
  bool queue(std::span<const uint8_t> message, std::string* error = nullptr);

  // Handles one datagram received from the network (ACK, NACK, JOIN, LEAVE, OOB).
  void onDatagram(std::span<const uint8_t> bytes, Micros now);

  // Emits whatever is due at `now`: new data within the window, repairs, heartbeats,
  // welcomes; declares silent members dead. The DATA datagrams it emits (first sends and
  // repairs) lie in the retransmit buffer and stay valid and unchanged until the next poll()
  // or queue() call, so the endpoint sends them from there without a copy; every other
  // datagram's span is valid only during the emit call.
  void poll(Micros now, const Emit& emit);

  // Stops waiting for the named receiver (e.g. the swap barrier gave up on it): it is
  // declared dead with `reason`. False if no live member has that name, or when
  // `unless_heard_within` > 0 and the member was heard from less than that before `now`: a
  // receiver whose transport still acknowledges is alive, merely slow, and keeps getting the
  // stream (its application catches up; the FDP dead and stall timeouts still apply).
  bool dropMember(const std::string& name, const std::string& reason, Micros now = 0,
                  Micros unless_heard_within = 0);

  // Emits an out-of-band datagram to the group (e.g. a swap barrier Ready).
  void sendOob(std::span<const uint8_t> payload, const Emit& emit);

  // The latest time at which poll() must be called again (if nothing arrives before).
  Micros nextDeadline(Micros now) const;

  std::vector<Event> takeEvents() { return std::exchange(events_, {}); }

  // Bytes queued but not yet sent (the endpoint blocks its caller above a limit).
  size_t unsentBytes() const { return unsent_bytes_; }
  // True when every queued datagram was sent and acknowledged by every live member.
  bool idle() const { return slots_.empty(); }
  // Seq of the oldest datagram not yet acknowledged by every live member (it moves on as
  // acknowledgements come in; the endpoint's flush waits while it does).
  uint32_t oldestUnacked() const { return base_seq_; }
  size_t liveMembers() const;
  // Live members that have granted credit (they hold the window).
  size_t readyMembers() const;
  std::vector<std::string> liveMemberNames() const;
  // True once each name in `names` is a ready member.
  bool haveMembers(const std::vector<std::string>& names) const;
  const SenderStats& stats() const { return stats_; }
  // Node id of the member the datagram just handled came from (an ACK or NACK accepted from a
  // live member), else 0: the endpoint learns from it where a kMember repair goes.
  uint32_t lastMember() const { return last_member_; }
  const SenderConfig& config() const { return cfg_; }
  size_t payloadSize() const { return payload_size_; }

 private:
  struct Slot {
    std::vector<uint8_t> bytes;          // the sealed datagram
    Micros last_repair = INT64_MIN / 2;  // when it was last retransmitted
    Micros sent_at = 0;                  // first transmission (round-trip samples)
    uint32_t repaired_for = 0;           // the member the last repair went to, 0 = the group
    bool sent = false;
    bool repaired = false;
  };
  struct Member {
    std::string name;
    uint32_t start_seq = 0;
    uint32_t next_expected = 0;
    uint32_t limit = 0;
    Micros last_heard = 0;
    Micros last_progress = 0;
    Micros joined_at = 0;
    bool alive = true;
    bool granted = false;  // has granted credit: it now holds the window
    bool left = false;     // said goodbye (a dropped member may come back, one that left not)
    ReplayWindow replay;
  };

  const Key* key() const { return cfg_.key ? &*cfg_.key : nullptr; }
  Header header(Type t, uint32_t dest = 0);
  uint32_t windowLimit() const;  // first seq no live member has room for
  void retire(Micros now);       // drops slots every live member has acknowledged
  void checkMembers(Micros now);
  void onJoin(const Datagram& d, Micros now);
  void onNack(const Datagram& d, Micros now, bool member);
  Slot* slot(uint32_t seq);
  void sampleRoundTrip(Micros rtt);
  void sampleAck(uint32_t from, uint32_t to, Micros now);  // an ACK moved a member from..to
  void event(Event::Kind k, std::string name, std::string text);

  SenderConfig cfg_;
  size_t payload_size_;
  uint64_t packet_ = 0;
  uint32_t msg_id_ = 0;
  uint32_t base_seq_;     // seq of slots_.front()
  uint32_t next_unsent_;  // first seq not sent yet
  uint32_t next_seq_;     // next seq to assign
  std::deque<Slot> slots_;
  static constexpr size_t kMaxSpare = 4096;
  std::vector<std::vector<uint8_t>> spare_;    // buffers of retired slots, reused by queue()
  std::vector<std::vector<uint8_t>> retired_;  // retired, not kept: freed by the next poll/queue
  size_t unsent_bytes_ = 0;
  std::map<uint32_t, Member> members_;  // by node id
  // Seqs NACKed and not yet resent, each with the one member that asked for it (0: several).
  std::map<uint32_t, uint32_t> repairs_;
  uint32_t last_member_ = 0;
  std::vector<uint32_t> welcome_queue_;
  Micros last_heartbeat_ = -1'000'000'000;
  Micros srtt_ = 0, rttvar_ = 0;           // first transmission to first ACK (Karn's rule)
  Micros last_repair_at_ = INT64_MIN / 2;  // the latest repair of any seq
  Micros holdoff_;
  Micros rate_credit_time_ = 0;
  double rate_tokens_ = 0;
  Datagram in_;  // the datagram being handled (parsed in place: no allocation per datagram)
  std::vector<Event> events_;
  SenderStats stats_;
};

}  // namespace glcave::fdp
