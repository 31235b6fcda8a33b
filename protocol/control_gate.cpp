#include "protocol/control_gate.h"

#include <algorithm>

namespace glcave::noglp {

ControlGate::Verdict ControlGate::check(uint32_t source, const Control& c, uint64_t frame,
                                        std::string* why) {
  auto it = std::find_if(senders_.begin(), senders_.end(),
                         [&](const Sender& s) { return s.source == source; });
  if (it != senders_.end() && c.counter <= it->counter) return Verdict::kDuplicate;
  auto refuse = [&](std::string line) {
    *why = "control " + std::to_string(c.counter) + " from '" + c.from.substr(0, 64) +
           "' refused: " + line;
    return Verdict::kRefused;
  };
  if (c.seen_frame == 0) return refuse("its sender has heard no frame of this session");
  if (c.seen_frame > frame + kAhead)
    return refuse("it was sent at frame " + std::to_string(c.seen_frame) + ", ahead of frame " +
                  std::to_string(frame) + " (another session's?)");
  if (c.seen_frame + window_ < frame)
    return refuse("it was sent at frame " + std::to_string(c.seen_frame) + ", more than " +
                  std::to_string(window_) + " frames ago (replayed?)");
  if (c.seen_frame < applied_frame_)
    return refuse("it was sent at frame " + std::to_string(c.seen_frame) +
                  ", before a control already applied (frame " + std::to_string(applied_frame_) +
                  ")");
  applied_frame_ = c.seen_frame;
  if (it != senders_.end()) senders_.erase(it);
  if (senders_.size() >= kMaxSenders) senders_.erase(senders_.begin());
  senders_.push_back({source, c.counter});
  return Verdict::kApply;
}

}  // namespace glcave::noglp
