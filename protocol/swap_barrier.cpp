#include "protocol/swap_barrier.h"

#include <algorithm>

namespace glcave::noglp {
namespace {

std::string durationText(int64_t us) {
  if (us >= 1'000'000 && us % 1'000'000 == 0) return std::to_string(us / 1'000'000) + " s";
  if (us % 1000 == 0) return std::to_string(us / 1000) + " ms";
  return std::to_string(us) + " us";
}

}  // namespace

SwapBarrier::SwapBarrier(std::string self, const std::vector<std::string>& members, Options options)
    : self_(std::move(self)), options_(options) {
  options_.repeat_interval_us = std::max<int64_t>(options_.repeat_interval_us, 1);
  options_.timeout_us = std::max<int64_t>(options_.timeout_us, 1);
  for (const std::string& m : members) {
    if (m != self_) peers_.try_emplace(m);
  }
}

bool SwapBarrier::arrive(uint64_t frame, int64_t now) {
  if (arrived_ && frame <= *arrived_) return false;
  arrived_ = frame;
  arrived_at_ = now;
  next_send_ = now;
  answer_pending_ = false;  // the first Ready for this frame answers everyone
  update(now);
  return true;
}

int64_t SwapBarrier::dropDeadline(const Peer& p) const {
  // A node still sending Readys (for an older frame: it is waiting on someone else's
  // barrier) is alive; it is dropped only after it has been silent for the timeout too.
  return std::max({arrived_at_, p.grace_from, p.last_heard}) + timeoutFor(p);
}

int64_t SwapBarrier::timeoutFor(const Peer& p) const {
  bool never_heard = !p.latest && p.last_heard == std::numeric_limits<int64_t>::min();
  return never_heard ? std::max(options_.first_timeout_us, options_.timeout_us)
                     : options_.timeout_us;
}

void SwapBarrier::update(int64_t now) {
  if (!arrived_ || isOpenNow()) return;
  bool all_here = true;
  for (auto& [name, p] : peers_) {
    if (!pending(p)) continue;
    if (now >= dropDeadline(p)) {
      p.live = false;
      ++stats_.timeouts;
      events_.push_back({Event::Kind::kDropped, name, *arrived_,
                         "node " + name + " dropped from the swap barrier at frame " +
                             std::to_string(*arrived_) + " (no Ready within " +
                             durationText(timeoutFor(p)) + ")"});
    } else {
      all_here = false;
    }
  }
  if (all_here) opened_ = arrived_;
}

void SwapBarrier::poll(int64_t now, std::vector<std::vector<uint8_t>>& out) {
  update(now);
  if (!arrived_) return;
  const bool first = sent_for_ != arrived_;
  const bool repeat = !isOpenNow() && now >= next_send_;
  const bool answer = answer_pending_ && now >= last_sent_ + options_.repeat_interval_us / 4;
  if (!(first || repeat || answer)) return;
  out.push_back(encode(Ready{self_, *arrived_}));
  ++stats_.readys_sent;
  sent_for_ = arrived_;
  last_sent_ = now;
  answer_pending_ = false;
  if (first || repeat) next_send_ = now + options_.repeat_interval_us;
}

void SwapBarrier::onReady(const Ready& ready, int64_t now) {
  if (ready.node == self_) return;  // our own datagram looped back
  const auto it = peers_.find(ready.node);
  if (it == peers_.end()) {
    ++stats_.unknown_readys;
    return;
  }
  ++stats_.readys_received;
  Peer& p = it->second;
  const bool newer = !p.latest || ready.frame > *p.latest;
  if (!p.live) {
    // Only progress brings a node back: late duplicates of its old Readys do not.
    if (!newer) return;
    p.live = true;
    p.grace_from = now;
    ++stats_.rejoins;
    events_.push_back({Event::Kind::kRejoined, ready.node, ready.frame,
                       "node " + ready.node + " rejoined the swap barrier at frame " +
                           std::to_string(ready.frame)});
  }
  if (newer) p.latest = ready.frame;
  p.last_heard = std::max(p.last_heard, now);
  // A node still waiting on a frame we have passed (or on the frame our barrier already
  // opened for) may have missed our Ready: answer with our latest one.
  if (arrived_ && ready.frame <= *arrived_ && (ready.frame < *arrived_ || isOpenNow())) {
    answer_pending_ = true;
  }
  update(now);
}

bool SwapBarrier::onReady(std::span<const uint8_t> bytes, int64_t now, std::string* error) {
  std::string why;
  auto m = decode(bytes, &why);
  if (!m || !std::holds_alternative<Ready>(*m)) {
    ++stats_.bad_messages;
    if (error) {
      *error =
          m ? "swap barrier: expected a Ready message, got " + std::string(typeName(typeOf(*m)))
            : "swap barrier: " + why;
    }
    return false;
  }
  onReady(std::get<Ready>(*m), now);
  return true;
}

int64_t SwapBarrier::nextDeadline(int64_t now) const {
  if (!arrived_) return kNever;
  int64_t d = kNever;
  if (sent_for_ != arrived_) return now;
  if (!isOpenNow()) {
    d = std::min(d, next_send_);
    for (const auto& [name, p] : peers_) {
      if (pending(p)) d = std::min(d, dropDeadline(p));
    }
  }
  if (answer_pending_) d = std::min(d, last_sent_ + options_.repeat_interval_us / 4);
  return d == kNever ? d : std::max(d, now);
}

std::vector<SwapBarrier::Event> SwapBarrier::takeEvents() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

bool SwapBarrier::isLive(std::string_view node) const {
  if (node == self_) return true;
  const auto it = peers_.find(node);
  return it != peers_.end() && it->second.live;
}

std::optional<uint64_t> SwapBarrier::latestFrame(std::string_view node) const {
  const auto it = peers_.find(node);
  if (it == peers_.end()) return std::nullopt;
  return it->second.latest;
}

}  // namespace glcave::noglp
