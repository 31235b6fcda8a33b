// Joining a session that is already running (docs/gl-stream.md "Late join"): the slave
// drops messages up to the first FrameBegin it hears, asks the master for its state journal
// over the journal channel (protocol/journal_channel.h) on a thread of its own, and keeps
// buffering the frames that arrive meanwhile. The journal is cut at the end of some frame K
// the master reached after that FrameBegin, so the buffered frames up to K are covered by it
// and are dropped; replay goes on with frame K + 1.
#pragma once

#include <cstdint>
#include <deque>
#include <future>
#include <string>
#include <vector>

#include "protocol/journal_channel.h"

namespace glcave::slave {

class LateJoin {
 public:
  struct Options {
    std::string host;  // the master's address
    uint16_t port = 0;
    uint32_t session = 0;
    std::vector<uint8_t> key;
    int timeout_ms = 15000;  // per attempt
    int attempts = 3;
  };
  explicit LateJoin(Options options) : opt_(std::move(options)) {}
  ~LateJoin();

  enum class Step {
    kWaiting,  // still dropping messages, or the journal has not come
    kReady,    // state() and takeFollowing() are ready
    kFailed    // every attempt failed: error(); takeFollowing() has what was buffered
  };
  // A message of the session, in order.
  void feed(std::vector<uint8_t>&& message);
  // Checks on the fetch (does not block).
  Step poll();
  const fdp::JournalReply& state() const { return reply_; }
  // The messages that follow the journal's frame (from the FrameBegin of the next frame).
  std::deque<std::vector<uint8_t>> takeFollowing();
  const std::string& error() const { return error_; }
  // The first frame heard (0: none yet), the attempts made.
  uint64_t firstFrame() const { return first_frame_; }
  int attempts() const { return tries_; }
  uint64_t droppedMessages() const { return dropped_; }

 private:
  void start();
  Options opt_;
  uint64_t first_frame_ = 0;
  std::deque<std::vector<uint8_t>> buffered_;
  std::future<bool> fetch_;
  fdp::JournalReply reply_;
  std::string fetch_error_, error_;
  int tries_ = 0;
  bool ready_ = false, failed_ = false;
  uint64_t dropped_ = 0;
};

// The message type byte and, for a FrameBegin or a SmallFrame, its frame number (noglp.h); 0
// when the bytes are not a NOGLP message.
uint8_t noglpType(const std::vector<uint8_t>& message);
uint64_t frameBeginNumber(const std::vector<uint8_t>& message);

}  // namespace glcave::slave
