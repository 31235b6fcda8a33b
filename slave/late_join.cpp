#include "slave/late_join.h"

#include <chrono>
#include <variant>

#include "protocol/noglp.h"

namespace glcave::slave {

uint8_t noglpType(const std::vector<uint8_t>& m) {
  if (m.size() < noglp::kHeaderSize) return 0;
  uint32_t magic = static_cast<uint32_t>(m[0]) | static_cast<uint32_t>(m[1]) << 8 |
                   static_cast<uint32_t>(m[2]) << 16 | static_cast<uint32_t>(m[3]) << 24;
  return magic == noglp::kMagic ? m[5] : 0;
}

uint64_t frameBeginNumber(const std::vector<uint8_t>& m) {
  const uint8_t type = noglpType(m);
  if (type != static_cast<uint8_t>(noglp::MessageType::kFrameBegin) &&
      type != static_cast<uint8_t>(noglp::MessageType::kSmallFrame))
    return 0;
  auto d = noglp::decode(m, nullptr);
  if (!d) return 0;
  if (auto* b = std::get_if<noglp::FrameBegin>(&*d)) return b->frame;
  if (auto* s = std::get_if<noglp::SmallFrame>(&*d)) return s->begin.frame;  // a whole frame
  return 0;
}

LateJoin::~LateJoin() {
  if (fetch_.valid()) fetch_.wait();
}

void LateJoin::start() {
  ++tries_;
  fetch_ = std::async(std::launch::async, [this] {
    return fdp::fetchJournal(opt_.host, opt_.port, opt_.session, opt_.key, opt_.timeout_ms, &reply_,
                             &fetch_error_);
  });
}

void LateJoin::feed(std::vector<uint8_t>&& message) {
  if (first_frame_ == 0) {
    uint64_t f = frameBeginNumber(message);
    if (f == 0) {  // the middle of a frame that began before this node joined
      ++dropped_;
      return;
    }
    first_frame_ = f;
    start();
  }
  buffered_.push_back(std::move(message));
}

LateJoin::Step LateJoin::poll() {
  if (ready_) return Step::kReady;
  if (failed_) return Step::kFailed;
  if (!fetch_.valid() || fetch_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return Step::kWaiting;
  if (!fetch_.get()) {
    if (tries_ < opt_.attempts) {
      start();
      return Step::kWaiting;
    }
    error_ = fetch_error_ + " (after " + std::to_string(tries_) + " attempts)";
    failed_ = true;
    return Step::kFailed;
  }
  if (reply_.frame + 1 < first_frame_) {
    // Cannot happen with a master that cuts at the next frame end; ask again rather than
    // replay a gap.
    fetch_error_ = "journal of frame " + std::to_string(reply_.frame) +
                   " is older than the first frame heard, " + std::to_string(first_frame_);
    if (tries_ < opt_.attempts) {
      start();
      return Step::kWaiting;
    }
    error_ = fetch_error_;
    failed_ = true;
    return Step::kFailed;
  }
  ready_ = true;
  return Step::kReady;
}

std::deque<std::vector<uint8_t>> LateJoin::takeFollowing() {
  if (ready_) {
    // Drop what the journal covers: everything before the FrameBegin of frame K + 1.
    while (!buffered_.empty()) {
      uint64_t f = frameBeginNumber(buffered_.front());
      if (f > reply_.frame) break;
      buffered_.pop_front();
      ++dropped_;
    }
  }
  return std::move(buffered_);
}

}  // namespace glcave::slave
