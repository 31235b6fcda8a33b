// Which operator Control messages (noglp.h) a node acts on. They come as FDP out-of-band
// datagrams, which a key authenticates but does not protect from being sent again by whoever
// recorded them, and which the console sends three times (datagrams get lost). The gate
// lets each act once and refuses the stale:
//   - a message must say which frame its sender had last heard of: not 0, not far ahead of
//     this node's frame, not more than `window` frames behind it;
//   - nor behind the frame of a message already applied (an old view replayed after a newer);
//   - from one sender, each counter once and in increasing order (copies are duplicates).
// Pure logic: the caller gives the frame; tests drive it exactly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "protocol/noglp.h"

namespace glcave::noglp {

class ControlGate {
 public:
  enum class Verdict { kApply, kDuplicate, kRefused };
  static constexpr uint64_t kDefaultWindow = 600;  // frames: 10 s at 60 Hz
  static constexpr uint64_t kAhead = 8;            // a console may have heard a few frames more
  static constexpr size_t kMaxSenders = 16;

  explicit ControlGate(uint64_t window = kDefaultWindow) : window_(window) {}

  // `source` is the FDP node id the datagram came from; `frame` this node's newest frame.
  // kRefused sets *why to one line.
  Verdict check(uint32_t source, const Control& c, uint64_t frame, std::string* why);

 private:
  struct Sender {
    uint32_t source = 0;
    uint32_t counter = 0;
  };
  uint64_t window_;
  uint64_t applied_frame_ = 0;   // the newest seen_frame applied
  std::vector<Sender> senders_;  // most recently applied last
};

}  // namespace glcave::noglp
