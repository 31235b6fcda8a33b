// The swap barrier: every node (the slaves and the master) swaps frame F only once every other
// live node has arrived at F. A socket-free, clock-free state machine (DESIGN principle 5):
// the caller passes the time in microseconds, sends what poll() returns (NOGLP Ready messages,
// unreliably: they may be lost, duplicated or reordered) and feeds what it hears to onReady().
// The rules in words: docs/noglp.md, "Swap barrier".
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/noglp.h"

namespace glcave::noglp {

class SwapBarrier {
 public:
  static constexpr int64_t kNever = std::numeric_limits<int64_t>::max();

  struct Options {
    int64_t repeat_interval_us = 5'000;  // resend this node's Ready while its barrier is closed
    // Drop a node that has not arrived at this node's frame, and has not been heard from,
    // for this long after this node arrived.
    int64_t timeout_us = 500'000;
    // The same for a node never heard from at all: its first frame may take much longer
    // (context creation, shader compiles, a loaded machine), so it gets longer.
    int64_t first_timeout_us = 5'000'000;
  };
  struct Stats {
    uint64_t readys_sent = 0;
    uint64_t readys_received = 0;  // from configured members (duplicates included)
    uint64_t unknown_readys = 0;   // from names not in the configured set (ignored)
    uint64_t bad_messages = 0;     // undecodable, or not a Ready
    uint64_t timeouts = 0;         // nodes dropped
    uint64_t rejoins = 0;
  };
  struct Event {
    enum class Kind { kDropped, kRejoined };
    Kind kind;
    std::string node;
    uint64_t frame;
    std::string text;  // one line, e.g. "node wall-2 dropped from the swap barrier at ..."
  };

  // `self` is this node's name; `members` the configured set of nodes (self may be listed;
  // duplicates are ignored).
  SwapBarrier(std::string self, const std::vector<std::string>& members)
      : SwapBarrier(std::move(self), members, Options{}) {}
  SwapBarrier(std::string self, const std::vector<std::string>& members, Options options);

  // This node is about to swap `frame`. False (ignored) unless frame is greater than the
  // frame it last arrived at.
  bool arrive(uint64_t frame, int64_t now);

  // Drops nodes whose time is up and appends the Ready messages to send now to `out`.
  void poll(int64_t now, std::vector<std::vector<uint8_t>>& out);

  // A Ready heard from the group (this node's own echo is ignored).
  void onReady(const Ready& ready, int64_t now);
  // The same from bytes; false with *error (if given) set when they are not a NOGLP Ready.
  bool onReady(std::span<const uint8_t> bytes, int64_t now, std::string* error);

  // May this node swap `frame`? True once every other live node has sent Ready for `frame`
  // or later (or was dropped); stays true for earlier frames.
  bool open(uint64_t frame) const { return opened_ && frame <= *opened_; }

  // When poll() next has work (absolute time, >= now), or kNever.
  int64_t nextDeadline(int64_t now) const;

  // Drop and rejoin events since the last call, oldest first.
  std::vector<Event> takeEvents();

  const Stats& stats() const { return stats_; }
  const std::string& self() const { return self_; }
  std::optional<uint64_t> arrived() const { return arrived_; }
  // Whether a configured node currently counts for the barrier (false for unknown names).
  bool isLive(std::string_view node) const;
  // The latest frame a node said it arrived at.
  std::optional<uint64_t> latestFrame(std::string_view node) const;

 private:
  struct Peer {
    std::optional<uint64_t> latest;
    bool live = true;
    int64_t grace_from = std::numeric_limits<int64_t>::min();  // rejoin time
    int64_t last_heard = std::numeric_limits<int64_t>::min();  // last Ready while live
  };
  void update(int64_t now);
  int64_t dropDeadline(const Peer& p) const;
  int64_t timeoutFor(const Peer& p) const;
  bool pending(const Peer& p) const { return p.live && (!p.latest || *p.latest < *arrived_); }
  bool isOpenNow() const { return arrived_ && opened_ == arrived_; }

  std::string self_;
  Options options_;
  std::map<std::string, Peer, std::less<>> peers_;
  std::optional<uint64_t> arrived_;
  int64_t arrived_at_ = 0;
  std::optional<uint64_t> opened_;
  std::optional<uint64_t> sent_for_;  // the last frame this node sent a Ready for
  int64_t next_send_ = 0;             // next repeat while the barrier is closed
  int64_t last_sent_ = std::numeric_limits<int64_t>::min() / 2;
  bool answer_pending_ = false;  // someone behind us needs our latest Ready
  std::vector<Event> events_;
  Stats stats_;
};

}  // namespace glcave::noglp
