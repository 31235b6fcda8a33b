#include "protocol/fdp_receiver.h"

#include <algorithm>

namespace glcave::fdp {

Receiver::Receiver(ReceiverConfig config)
    : cfg_(std::move(config)), rng_(cfg_.seed), repair_timeout_(cfg_.nack_retry) {
  stats_.repair_timeout = repair_timeout_;
}

void Receiver::sampleRepair(Slot& s, Micros now) {
  if (!s.nacked || s.renacked) return;  // Karn: a repeated request gives no clean sample
  Micros rtt = now - s.nacked_at;
  if (srtt_ == 0) {
    srtt_ = rtt;
    rttvar_ = rtt / 2;
  } else {
    Micros err = rtt > srtt_ ? rtt - srtt_ : srtt_ - rtt;
    rttvar_ = (3 * rttvar_ + err) / 4;
    srtt_ = (7 * srtt_ + rtt) / 8;
  }
  repair_timeout_ = std::clamp(srtt_ + 4 * rttvar_, cfg_.nack_retry_min, cfg_.nack_retry_max);
  stats_.repair_timeout = repair_timeout_;
}

Header Receiver::header(Type t, uint32_t dest) {
  Header h;
  h.type = t;
  h.session = session_;
  h.source = cfg_.node_id;
  h.packet = ++packet_;
  h.dest = dest;
  return h;
}

void Receiver::event(Event::Kind k, std::string text) {
  events_.push_back(Event{k, cfg_.name, std::move(text), {}, 0});
}

namespace {
uint32_t le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}
}  // namespace

bool Receiver::isKnownDuplicate(std::span<const uint8_t> bytes) {
  // Without a key a DATA datagram of this session's sender whose seq is delivered or held
  // already is dropped before its CRC is checked (a multicast repair reaches every receiver,
  // most of which have the seq): it would be dropped whether or not it was intact, and it
  // changes no state. With a key every datagram is authenticated first (replays count).
  if (key() || state_ != State::kActive || ring_.empty() ||
      bytes.size() < kHeaderSize + kDataBodySize + kCrcSize ||
      bytes[5] != static_cast<uint8_t>(Type::kData) || le32(bytes.data() + 8) != session_ ||
      le32(bytes.data() + 12) != sender_id_)
    return false;
  uint32_t seq = le32(bytes.data() + kHeaderSize);
  return seqLess(seq, expected_) || (seqLess(seq, limit_) && at(seq).present);
}

void Receiver::onDatagram(std::span<const uint8_t> bytes, Micros now) {
  last_from_sender_ = false;
  if (isKnownDuplicate(bytes)) {
    ++stats_.duplicates;
    return;
  }
  ParseError err;
  if (!parseInto(bytes, key(), in_, &err)) {
    ++stats_.rejected;
    if (isAuthFailure(err)) ++stats_.rejected_auth;
    return;
  }
  const Datagram* d = &in_;  // valid until the next datagram
  const Header& h = d->header;
  if (h.source == cfg_.node_id) return;  // our own datagram looped back

  if (state_ == State::kJoining) {
    if (h.type == Type::kWelcome && h.dest == cfg_.node_id) {
      onWelcome(*d, now);
      last_from_sender_ = true;
    }
    return;  // nothing else counts before we belong to a session
  }
  if (h.type == Type::kJoin) return;  // another receiver joining (it has no session yet)
  if (h.session != session_) {
    ++stats_.foreign;
    // A master restarted: its old session went silent and a new one is on the group. Start
    // over in the new one (what the old one still had undelivered is dropped: it is over).
    bool from_a_sender =
        h.type == Type::kHeartbeat || h.type == Type::kData || h.type == Type::kWelcome;
    if (sender_lost_ && from_a_sender) startOver(h.session, now);
    return;
  }
  if (h.source == sender_id_) {
    if (key() && !sender_replay_.accept(h.packet)) {
      ++stats_.replays;
      return;
    }
    last_heard_ = now;
    last_from_sender_ = true;
    if (sender_lost_) {
      sender_lost_ = false;
      event(Event::Kind::kSenderBack, "fdp: sender heard again");
    }
  }
  switch (h.type) {
    case Type::kData:
      if (h.source == sender_id_) onData(*d, now);
      return;
    case Type::kHeartbeat: {
      if (h.source != sender_id_) return;
      const auto& hb = d->heartbeat;
      if (seqLess(expected_, hb.oldest)) {
        // The sender retired data we never got: it gave up on us. Report, and join
        // again (from a fresh message boundary).
        ++stats_.lost_messages;
        event(Event::Kind::kDataLost, "fdp: seqs " + std::to_string(expected_) + ".." +
                                          std::to_string(hb.oldest - 1) +
                                          " can no longer be repaired; rejoining");
        state_ = State::kJoining;
        last_join_ = INT64_MIN / 2;
        return;
      }
      uint32_t end = seqLess(limit_, hb.next_seq) ? limit_ : hb.next_seq;
      if (seqLess(highest_, end)) markMissingUpTo(end, now);
      if (h.flags & kFlagAckRequest) ack_due_ = true;
      return;
    }
    case Type::kNack:
      // Another receiver asked for these: the repair is multicast, so wait for it
      // rather than asking again.
      for (const auto& r : d->nack.ranges) {
        for (uint32_t k = 0; k < r.count; ++k) {
          uint32_t seq = r.first + k;
          if (!seqLess(seq, expected_) && seqLess(seq, highest_)) {
            Slot& s = at(seq);
            if (!s.present && s.nack_due < now + repair_timeout_) {
              s.nack_due = now + repair_timeout_;
              ++stats_.nacks_suppressed;
            }
            if (!s.present) setMark(s);
          }
        }
      }
      return;
    case Type::kOob:
      events_.push_back(Event{Event::Kind::kOob, "", "",
                              std::vector<uint8_t>(d->oob.payload.begin(), d->oob.payload.end()),
                              h.source});
      return;
    default:
      return;
  }
}

void Receiver::startOver(uint32_t new_session, Micros now) {
  event(Event::Kind::kNewSession, "fdp: session " + std::to_string(session_) +
                                      " is over (no sender for " +
                                      std::to_string((now - last_heard_) / 1000) +
                                      " ms); joining session " + std::to_string(new_session));
  ++stats_.sessions_changed;
  session_ = 0;  // none until the new sender welcomes us
  state_ = State::kJoining;
  last_join_ = INT64_MIN / 2;
  sender_lost_ = false;
  delivered_.clear();
  delivered_bytes_ = 0;
  ring_.clear();
  missing_.clear();
  held_ = 0;
  assembling_ = false;
  asm_buf_.clear();
}

void Receiver::onWelcome(const Datagram& d, Micros now) {
  const auto& w = d.welcome;
  session_ = d.header.session;
  sender_id_ = d.header.source;
  sender_replay_ = ReplayWindow();
  if (key()) sender_replay_.startAt(d.header.packet);
  datagram_size_ = w.datagram_size;
  payload_size_ = dataPayloadSize(datagram_size_, key());
  max_message_ = w.max_message;
  window_ = std::max<size_t>(4, cfg_.window_bytes / datagram_size_);
  in_flight_ = 0;
  if (cfg_.in_flight_bytes)
    in_flight_ = std::max(cfg_.in_flight_bytes / datagram_size_, cfg_.in_flight_min_datagrams);
  if (cfg_.socket_bytes) {
    size_t fits = cfg_.socket_bytes / datagram_size_;
    in_flight_ = in_flight_ ? std::min(in_flight_, fits) : fits;
  }
  if (cfg_.in_flight_bytes || cfg_.socket_bytes) in_flight_ = std::max<size_t>(in_flight_, 4);
  ack_span_ = in_flight_ ? std::min(window_, in_flight_) : window_;
  // A power-of-two ring keeps consecutive sequence numbers in consecutive slots across
  // the 2^32 wrap.
  size_t ring = 4;
  while (ring < window_) ring *= 2;
  ring_.assign(ring, Slot{});
  missing_.clear();
  held_ = 0;
  expected_ = highest_ = received_end_ = w.start_seq;
  limit_ = expected_;
  computeLimit();  // messages still waiting to be popped (after a rejoin) use credit
  acked_limit_ = 0;
  assembling_ = false;
  next_nack_ = INT64_MAX;
  marks_ = false;
  last_heard_ = now;
  state_ = State::kActive;
  ack_now_ = true;
  event(Event::Kind::kWelcomed, "fdp: '" + cfg_.name + "' welcomed into session " +
                                    std::to_string(session_) + " at seq " +
                                    std::to_string(expected_));
}

void Receiver::markMissingUpTo(uint32_t end, Micros now) {
  std::uniform_int_distribution<Micros> backoff(
      cfg_.nack_delay, cfg_.nack_delay + std::max<Micros>(0, cfg_.nack_backoff - 1));
  for (uint32_t s = highest_; seqLess(s, end); ++s) {
    Slot& slot = at(s);
    if (!slot.present) {
      slot.nack_due = now + backoff(rng_);
      slot.missing_at = now;
      next_nack_ = std::min(next_nack_, slot.nack_due);
      missing_.push_back(s);
    }
  }
  highest_ = end;
}

void Receiver::setMark(Slot& s) {
  // Our latest ACK went out before this NACK (poll sends ACKs first), so the sender may have
  // sent every seq below its limit before the NACK reached it, but a seq at or beyond it only
  // after a later ACK: after the NACK, and after the repair (repairs go before new data).
  s.marked = true;
  s.mark = acked_limit_;
  if (!marks_ || seqLess(s.mark, mark_min_)) mark_min_ = s.mark;
  marks_ = true;
}

void Receiver::onData(const Datagram& d, Micros now) {
  const DataBody& b = d.data;
  if (seqLess(b.seq, expected_)) {
    ++stats_.duplicates;
    return;
  }
  if (!seqLess(b.seq, limit_)) {
    ++stats_.overflow;  // the sender broke our window: must never happen
    return;
  }
  if (b.payload.size() > payload_size_ ||
      (b.frag_index + 1 < b.frag_count && b.payload.size() != payload_size_)) {
    event(Event::Kind::kProtocolError, "fdp: DATA seq " + std::to_string(b.seq) +
                                           " has a payload of " + std::to_string(b.payload.size()) +
                                           " bytes");
    return;
  }
  Slot& s = at(b.seq);
  if (s.present) {
    ++stats_.duplicates;
    return;
  }
  ++stats_.datagrams;
  ++unacked_;
  sampleRepair(s, now);
  if (!seqLess(b.seq, highest_)) {
    markMissingUpTo(b.seq, now);  // the gap before it, if any
    highest_ = b.seq + 1;
  }
  if (!seqLess(b.seq, received_end_)) {
    received_end_ = b.seq + 1;
    // Data sent after a NACK reached the sender came before the repair it asked for: that
    // repair was lost (or never sent). Ask again now, not a repair timeout later.
    if (marks_ && seqLess(mark_min_, received_end_)) next_nack_ = std::min(next_nack_, now);
  }
  if (b.seq == expected_) {
    // The common case: in order. Consume straight from the datagram.
    consume(b.msg_id, b.frag_index, b.frag_count, b.payload);
    s.nack_due = 0;
    s.nacked = s.renacked = s.marked = false;
    s.nacks = 0;
    ++expected_;
    deliverInOrder();
    return;
  }
  s.present = true;
  s.msg_id = b.msg_id;
  s.frag_index = b.frag_index;
  s.frag_count = b.frag_count;
  ++held_;
  stats_.max_held = std::max(stats_.max_held, held_);
  if (writeAhead(b)) {
    s.in_message = true;
    return;
  }
  if (!slot_spare_.empty()) {
    s.payload = std::move(slot_spare_.back());
    slot_spare_.pop_back();
  } else {
    ++stats_.slot_buffers;
  }
  s.payload.assign(b.payload.begin(), b.payload.end());
}

bool Receiver::writeAhead(const DataBody& b) {
  // Only a later fragment of the message being assembled whose seq matches its index (so it
  // lands exactly where in-order delivery would have put it); anything else is held as is.
  if (!assembling_ || b.msg_id != asm_id_ || b.frag_count != asm_count_ ||
      b.frag_index <= asm_next_ || b.frag_index >= asm_count_ ||
      b.frag_index - asm_next_ != static_cast<uint32_t>(seqDiff(b.seq, expected_)))
    return false;
  size_t at = static_cast<size_t>(b.frag_index) * payload_size_;
  if (asm_buf_.size() < at + b.payload.size()) asm_buf_.resize(at + b.payload.size());
  std::copy(b.payload.begin(), b.payload.end(), asm_buf_.begin() + static_cast<ptrdiff_t>(at));
  return true;
}

void Receiver::deliverInOrder() {
  while (true) {
    Slot& s = at(expected_);
    if (!s.present) break;
    if (s.in_message) {
      // Written into asm_buf_ on arrival. The message it was written into is still the one
      // assembled (a fragment in between of another message would have broken it off).
      if (assembling_ && s.msg_id == asm_id_ && s.frag_index == asm_next_) {
        finishFragment();
      } else {
        event(Event::Kind::kProtocolError, "fdp: fragment " + std::to_string(s.frag_index) +
                                               " of message " + std::to_string(s.msg_id) +
                                               " out of place");
        assembling_ = false;
      }
      s.in_message = false;
    } else {
      consume(s.msg_id, s.frag_index, s.frag_count, s.payload);
      slot_spare_.push_back(std::move(s.payload));
      s.payload = {};
    }
    s.present = false;
    s.nacked = s.renacked = s.marked = false;
    s.nacks = 0;
    s.nack_due = 0;
    --held_;
    ++expected_;
  }
}

void Receiver::consume(uint32_t msg_id, uint32_t index, uint32_t count,
                       std::span<const uint8_t> payload) {
  if (assembling_ && (msg_id != asm_id_ || index != asm_next_ || count != asm_count_)) {
    event(Event::Kind::kProtocolError, "fdp: message " + std::to_string(asm_id_) +
                                           " broken off at fragment " + std::to_string(asm_next_) +
                                           " of " + std::to_string(asm_count_));
    assembling_ = false;
  }
  if (!assembling_) {
    if (index != 0) {
      event(Event::Kind::kProtocolError, "fdp: fragment " + std::to_string(index) + " of message " +
                                             std::to_string(msg_id) + " without its start");
      return;
    }
    if (static_cast<uint64_t>(count - 1) * payload_size_ >= max_message_ + (count == 1)) {
      event(Event::Kind::kProtocolError, "fdp: message " + std::to_string(msg_id) + " of " +
                                             std::to_string(count) +
                                             " fragments exceeds max_message");
      return;
    }
    assembling_ = true;
    asm_id_ = msg_id;
    asm_next_ = 0;
    asm_count_ = count;
    startBuffer(static_cast<size_t>(count) * payload_size_);
  }
  size_t at = static_cast<size_t>(asm_next_) * payload_size_;
  if (asm_buf_.size() > at) {
    // Later fragments were written ahead: this one goes into its place before them (it is
    // full-size: only the last fragment may be shorter, and it comes after this one).
    if (payload.size() != payload_size_ || asm_buf_.size() < at + payload.size()) {
      event(Event::Kind::kProtocolError, "fdp: fragment " + std::to_string(index) + " of message " +
                                             std::to_string(msg_id) + " does not fit");
      assembling_ = false;
      return;
    }
    std::copy(payload.begin(), payload.end(), asm_buf_.begin() + static_cast<ptrdiff_t>(at));
  } else {
    asm_buf_.insert(asm_buf_.end(), payload.begin(), payload.end());
  }
  finishFragment();
}

void Receiver::finishFragment() {
  if (++asm_next_ == asm_count_) {
    assembling_ = false;
    delivered_bytes_ += asm_buf_.size();
    stats_.max_queued_bytes = std::max(stats_.max_queued_bytes, delivered_bytes_);
    ++stats_.messages;
    stats_.bytes += asm_buf_.size();
    delivered_.push_back(std::move(asm_buf_));
    asm_buf_ = {};
  }
}

void Receiver::startBuffer(size_t need) {
  asm_buf_.clear();
  if (asm_buf_.capacity() >= need) return;
  // The smallest spare that holds the message, if one does.
  size_t best = spare_.size();
  for (size_t i = 0; i < spare_.size(); ++i)
    if (spare_[i].capacity() >= need &&
        (best == spare_.size() || spare_[i].capacity() < spare_[best].capacity()))
      best = i;
  if (best < spare_.size()) {
    asm_buf_ = std::move(spare_[best]);
    if (best + 1 != spare_.size()) spare_[best] = std::move(spare_.back());
    spare_.pop_back();
    asm_buf_.clear();
    return;
  }
  size_t cap = need;
  if (recycling_) {
    cap = 4096;
    while (cap < need) cap *= 2;
  }
  asm_buf_ = {};
  asm_buf_.reserve(cap);
}

void Receiver::recycle(std::vector<uint8_t>&& buffer) {
  recycling_ = true;
  if (buffer.capacity() == 0) return;
  std::vector<uint8_t> b = std::move(buffer);
  buffer = {};
  b.clear();
  spare_.push_back(std::move(b));
  if (spare_.size() > cfg_.spare_buffers) {
    auto smallest =
        std::min_element(spare_.begin(), spare_.end(),
                         [](const auto& x, const auto& y) { return x.capacity() < y.capacity(); });
    if (smallest + 1 != spare_.end()) *smallest = std::move(spare_.back());
    spare_.pop_back();
  }
}

std::optional<std::vector<uint8_t>> Receiver::pop() {
  if (delivered_.empty()) return std::nullopt;
  std::vector<uint8_t> m = std::move(delivered_.front());
  delivered_.pop_front();
  delivered_bytes_ -= m.size();
  return m;
}

uint32_t Receiver::computeLimit() {
  // The window is the ring's span less what popped-late messages occupy; the advertised
  // limit never moves back (the sender may already be using it). With an in-flight cap the
  // limit is also at most that far beyond the highest seq received: what was sent and not
  // yet read must fit the socket buffer, however far back a missing seq holds the window.
  size_t pending = (delivered_bytes_ + payload_size_ - 1) / payload_size_;
  size_t credit = window_ > pending ? window_ - pending : 0;
  uint32_t want = expected_ + static_cast<uint32_t>(credit);
  if (in_flight_) {
    uint32_t cap = received_end_ + static_cast<uint32_t>(in_flight_);
    if (seqLess(cap, want)) want = cap;
  }
  if (seqLess(limit_, want)) limit_ = want;
  return limit_;
}

void Receiver::sendAck(Micros now, const Emit& emit) {
  std::vector<uint8_t> buf;
  encodeAck(header(Type::kAck, sender_id_), AckBody{expected_, limit_}, key(), buf);
  emit(Route::kSender, buf);
  ++stats_.acks_sent;
  last_ack_ = now;
  unacked_ = 0;
  ack_due_ = ack_now_ = false;
  acked_limit_ = limit_;
}

void Receiver::sendNacks(Micros now, const Emit& emit) {
  next_nack_ = INT64_MAX;
  NackBody nack;
  std::vector<uint8_t> buf;
  auto flush = [&] {
    if (nack.ranges.empty()) return;
    buf.clear();
    encodeNack(header(Type::kNack), nack, key(), buf);
    emit(cfg_.nack_to_group ? Route::kGroup : Route::kSender, buf);
    ++stats_.nacks_sent;
    nack.ranges.clear();
  };
  // Only the seqs marked missing are visited (not the whole window): they are kept in seq
  // order, and those that arrived or were delivered since are dropped here.
  size_t keep = 0;
  bool marks = false;
  uint32_t mark_min = 0;
  auto keepMark = [&](const Slot& slot) {
    if (!slot.marked) return;
    if (!marks || seqLess(slot.mark, mark_min)) mark_min = slot.mark;
    marks = true;
  };
  for (size_t i = 0; i < missing_.size(); ++i) {
    uint32_t s = missing_[i];
    if (seqLess(s, expected_) || !seqLess(s, highest_)) continue;
    Slot& slot = at(s);
    if (slot.present) continue;
    missing_[keep++] = s;
    // Later data came before the repair asked for (by us or another receiver): it was lost.
    bool overtaken = slot.marked && seqLess(slot.mark, received_end_);
    // Due, or due soon (coalesced into this NACK) and old enough not to be reordering.
    bool due = slot.nack_due <= now || (slot.nack_due <= now + cfg_.nack_coalesce &&
                                        (slot.nacked || now - slot.missing_at >= cfg_.nack_delay));
    if (!due && !overtaken) {
      next_nack_ = std::min(next_nack_, slot.nack_due);
      keepMark(slot);
      continue;
    }
    if (backlog_ && slot.nacked && !overtaken) {
      next_nack_ = std::min(next_nack_, slot.nack_due);  // due: asked again once drained
      keepMark(slot);
      continue;
    }
    if (overtaken && slot.nacked) ++stats_.renacked_early;
    Micros retry = repair_timeout_ << std::min<int>(slot.nacks, 5);
    slot.nack_due = now + std::min(retry, std::max(repair_timeout_, cfg_.nack_retry_max));
    if (slot.nacks < UINT8_MAX) ++slot.nacks;
    next_nack_ = std::min(next_nack_, slot.nack_due);
    ++stats_.nacked_seqs;
    if (slot.nacked) {
      ++stats_.renacked_seqs;
      slot.renacked = true;
    }
    slot.nacked = true;
    slot.nacked_at = now;
    setMark(slot);
    keepMark(slot);
    if (!nack.ranges.empty()) {
      SeqRange& last = nack.ranges.back();
      if (last.first + last.count == s && last.count < UINT16_MAX) {
        ++last.count;
        continue;
      }
    }
    if (nack.ranges.size() == kMaxNackRanges) flush();
    nack.ranges.push_back(SeqRange{s, 1});
  }
  missing_.resize(keep);
  flush();
  marks_ = marks;
  mark_min_ = mark_min;
}

void Receiver::poll(Micros now, const Emit& emit) {
  if (state_ == State::kJoining) {
    if (now - last_join_ >= cfg_.join_interval) {
      std::vector<uint8_t> buf;
      encodeJoin(header(Type::kJoin), JoinBody{static_cast<uint32_t>(cfg_.window_bytes), cfg_.name},
                 key(), buf);
      emit(Route::kGroup, buf);
      last_join_ = now;
    }
    return;
  }
  if (!sender_lost_ && now - last_heard_ > cfg_.sender_timeout) {
    sender_lost_ = true;
    event(Event::Kind::kSenderLost, "fdp: nothing heard from the sender for " +
                                        std::to_string((now - last_heard_) / 1000) + " ms");
  }
  computeLimit();
  uint32_t window = static_cast<uint32_t>(ack_span_);
  bool ack = ack_now_ || unacked_ >= std::max<uint32_t>(1, window / 8) ||
             seqDiff(limit_, acked_limit_) >= static_cast<int32_t>(window / 4) ||
             now - last_ack_ >= cfg_.keepalive ||
             ((unacked_ > 0 || ack_due_) && now - last_ack_ >= cfg_.ack_interval);
  if (ack) sendAck(now, emit);
  if (now >= next_nack_) sendNacks(now, emit);
}

Micros Receiver::nextDeadline(Micros now) const {
  if (state_ == State::kJoining) return std::max(now, last_join_ + cfg_.join_interval);
  Micros t = std::min(last_ack_ + cfg_.keepalive, next_nack_);
  if (unacked_ > 0 || ack_due_) t = std::min(t, last_ack_ + cfg_.ack_interval);
  if (ack_now_) t = now;
  if (!sender_lost_) t = std::min(t, last_heard_ + cfg_.sender_timeout + 1);
  return std::max(t, now);
}

void Receiver::sendOob(std::span<const uint8_t> payload, const Emit& emit) {
  std::vector<uint8_t> buf;
  encodeOob(header(Type::kOob), OobBody{payload}, key(), buf);
  emit(Route::kGroup, buf);
}

void Receiver::leave(std::string_view reason, const Emit& emit) {
  if (state_ != State::kActive) return;
  std::vector<uint8_t> buf;
  encodeLeave(header(Type::kLeave, sender_id_), LeaveBody{std::string(reason)}, key(), buf);
  emit(Route::kSender, buf);
}

}  // namespace glcave::fdp
