#include "protocol/fdp_sender.h"

#include <algorithm>

namespace glcave::fdp {

Sender::Sender(SenderConfig config)
    : cfg_(std::move(config)),
      payload_size_(dataPayloadSize(cfg_.datagram_size, cfg_.key ? &*cfg_.key : nullptr)),
      base_seq_(cfg_.initial_seq),
      next_unsent_(cfg_.initial_seq),
      next_seq_(cfg_.initial_seq),
      holdoff_(cfg_.repair_holdoff) {
  stats_.repair_holdoff = holdoff_;
}

void Sender::sampleRoundTrip(Micros rtt) {
  if (rtt < 0) return;
  if (srtt_ == 0) {
    srtt_ = std::max<Micros>(rtt, 1);
    rttvar_ = rtt / 2;
  } else {
    Micros err = rtt > srtt_ ? rtt - srtt_ : srtt_ - rtt;
    rttvar_ = (3 * rttvar_ + err) / 4;
    srtt_ = std::max<Micros>((7 * srtt_ + rtt) / 8, 1);
  }
  holdoff_ = std::clamp(srtt_ + 2 * rttvar_, cfg_.repair_holdoff,
                        std::max(cfg_.repair_holdoff, cfg_.repair_holdoff_max));
  stats_.srtt = srtt_;
  stats_.repair_holdoff = holdoff_;
}

Header Sender::header(Type t, uint32_t dest) {
  Header h;
  h.type = t;
  h.session = cfg_.session;
  h.source = cfg_.node_id;
  h.packet = ++packet_;
  h.dest = dest;
  return h;
}

void Sender::event(Event::Kind k, std::string name, std::string text) {
  if (k == Event::Kind::kMemberDead) ++stats_.members_dead;
  events_.push_back(Event{k, std::move(name), std::move(text), {}, 0});
}

bool Sender::queue(std::span<const uint8_t> message, std::string* error) {
  if (message.size() > cfg_.max_message) {
    if (error)
      *error = "fdp: message of " + std::to_string(message.size()) + " bytes exceeds max_message " +
               std::to_string(cfg_.max_message);
    return false;
  }
  retired_.clear();
  size_t count = std::max<size_t>(1, (message.size() + payload_size_ - 1) / payload_size_);
  uint32_t id = msg_id_++;
  for (size_t i = 0; i < count; ++i) {
    size_t off = i * payload_size_;
    size_t len = std::min(payload_size_, message.size() - std::min(off, message.size()));
    DataBody b;
    b.seq = next_seq_++;
    b.msg_id = id;
    b.frag_index = static_cast<uint32_t>(i);
    b.frag_count = static_cast<uint32_t>(count);
    b.payload = message.subspan(std::min(off, message.size()), len);
    Slot s;
    if (!spare_.empty()) {  // a retired datagram's buffer: no allocation per datagram
      s.bytes = std::move(spare_.back());
      spare_.pop_back();
      s.bytes.clear();
    }
    s.bytes.reserve(kHeaderSize + kDataBodySize + len + trailerSize(key()));
    Header h = header(Type::kData);
    --packet_;  // the packet number is stamped, and the trailer computed, when it is sent
    encodeData(h, b, key(), s.bytes, /*compute_trailer=*/false);
    unsent_bytes_ += len;
    slots_.push_back(std::move(s));
  }
  ++stats_.messages_queued;
  return true;
}

Sender::Slot* Sender::slot(uint32_t seq) {
  int32_t i = seqDiff(seq, base_seq_);
  if (i < 0 || static_cast<size_t>(i) >= slots_.size()) return nullptr;
  return &slots_[static_cast<size_t>(i)];
}

size_t Sender::liveMembers() const {
  return static_cast<size_t>(
      std::count_if(members_.begin(), members_.end(), [](auto& m) { return m.second.alive; }));
}

size_t Sender::readyMembers() const {
  return static_cast<size_t>(std::count_if(members_.begin(), members_.end(), [](auto& m) {
    return m.second.alive && m.second.granted;
  }));
}

std::vector<std::string> Sender::liveMemberNames() const {
  std::vector<std::string> names;
  for (auto& [id, m] : members_)
    if (m.alive) names.push_back(m.name);
  return names;
}

bool Sender::haveMembers(const std::vector<std::string>& names) const {
  for (const auto& n : names) {
    bool found = std::any_of(members_.begin(), members_.end(), [&](auto& m) {
      return m.second.alive && m.second.granted && m.second.name == n;
    });
    if (!found) return false;
  }
  return true;
}

uint32_t Sender::windowLimit() const {
  bool any = false;
  uint32_t limit = 0;
  for (auto& [id, m] : members_) {
    if (!m.alive || !m.granted) continue;
    if (!any || seqLess(m.limit, limit)) limit = m.limit;
    any = true;
  }
  // With nobody listening the stream is not held back: a late joiner starts at the
  // sequence number current when it joins, so the sender never rewinds for it.
  return any ? limit : next_seq_;
}

void Sender::retire(Micros now) {
  uint32_t acked = next_unsent_;  // nothing unsent may be retired
  for (auto& [id, m] : members_) {
    // A member that has not granted credit yet keeps its data for repair only for a
    // grace period, so a receiver that never grants cannot grow the buffer forever.
    bool holds = m.granted || now - m.joined_at < cfg_.dead_timeout;
    if (m.alive && holds && seqLess(m.next_expected, acked)) acked = m.next_expected;
  }
  while (!slots_.empty() && seqLess(base_seq_, acked)) {
    // Keep full-size buffers for reuse (bounded: one credit window's worth is plenty).
    if (slots_.front().bytes.capacity() >= cfg_.datagram_size && spare_.size() < kMaxSpare)
      spare_.push_back(std::move(slots_.front().bytes));
    else  // freed at the next poll() or queue(): it may have been emitted in this poll()
      retired_.push_back(std::move(slots_.front().bytes));
    slots_.pop_front();
    repairs_.erase(base_seq_);
    ++base_seq_;
  }
}

void Sender::checkMembers(Micros now) {
  for (auto& [id, m] : members_) {
    if (!m.alive) continue;
    std::string why;
    // Behind: data sent that it has not acknowledged, or data waiting for its window.
    bool behind = seqLess(m.next_expected, next_unsent_) ||
                  (seqLess(next_unsent_, next_seq_) && !seqLess(next_unsent_, m.limit));
    if (!behind) m.last_progress = now;  // a stall is counted only while it holds us up
    if (now - m.last_heard > cfg_.dead_timeout) {
      why = "silent for " + std::to_string((now - m.last_heard) / 1000) + " ms";
    } else if (m.granted && behind && now - m.last_progress > cfg_.stall_timeout) {
      // It answers but neither takes the data sent nor opens its window for more.
      why = "no progress for " + std::to_string((now - m.last_progress) / 1000) +
            " ms (it acknowledges but does not consume)";
    }
    if (!why.empty()) {
      m.alive = false;
      event(Event::Kind::kMemberDead, m.name,
            "fdp: receiver '" + m.name + "' declared dead: " + why);
    }
  }
}

void Sender::onJoin(const Datagram& d, Micros now) {
  uint32_t id = d.header.source;
  auto it = members_.find(id);
  if (it == members_.end() || !it->second.alive) {
    // A new receiver, or a dead one back under the same id: it starts at the next
    // message boundary. A live member of the same name with another id is a restarted
    // process; the old entry is dead.
    for (auto& [oid, m] : members_) {
      if (oid != id && m.alive && m.name == d.join.name) {
        m.alive = false;
        event(Event::Kind::kMemberDead, m.name,
              "fdp: receiver '" + m.name + "' replaced by a new instance");
      }
    }
    Member m;
    m.name = d.join.name;
    m.start_seq = next_seq_;
    m.next_expected = next_seq_;
    // It holds back the stream only once an ACK grants credit. Until then data goes on
    // at the others' pace and is kept for repair (a receiver whose WELCOME was overtaken
    // by data NACKs it), and a receiver that rejoins with a full buffer cannot stall
    // everyone again.
    m.limit = next_seq_;
    m.last_heard = now;
    m.last_progress = now;
    m.joined_at = now;
    if (it != members_.end()) m.replay = it->second.replay;
    members_[id] = std::move(m);
    event(Event::Kind::kMemberJoined, d.join.name,
          "fdp: receiver '" + d.join.name + "' joined at seq " + std::to_string(next_seq_));
  }
  members_[id].last_heard = now;
  welcome_queue_.push_back(id);  // every JOIN is answered (the WELCOME may have been lost)
}

void Sender::sampleAck(uint32_t from, uint32_t to, Micros now) {
  // The newest seq this ACK covers, from its first transmission to now: there and back plus
  // the receiver's ACK delay. Karn's rule: not if that seq was ever repaired (which copy is
  // acknowledged?), and not if a seq the ACK covers was repaired after it went out, since
  // then the ACK's advance waited for that repair, not for the seq.
  Slot* s = slot(to - 1);
  if (!s || !s->sent || s->repaired) return;
  const Micros sent = s->sent_at;
  if (last_repair_at_ >= sent) {
    for (uint32_t seq = from; seq != to; ++seq) {
      const Slot* c = slot(seq);
      if (c && c->repaired && c->last_repair >= sent) return;
    }
  }
  sampleRoundTrip(now - sent);
}

void Sender::onNack(const Datagram& d, Micros now, bool member) {
  const uint32_t from = member ? d.header.source : 0;
  ++stats_.nacks_received;
  for (const auto& r : d.nack.ranges) {
    for (uint32_t k = 0; k < r.count; ++k) {
      uint32_t seq = r.first + k;
      Slot* s = slot(seq);
      if (!s || !s->sent) continue;  // already retired, or never sent (not a loss)
      ++stats_.nacked_seqs;
      // The hold-off covers a repair that went to the group or to this receiver; one sent to
      // another receiver only does not reach this one.
      if (now - s->last_repair < holdoff_ && (s->repaired_for == 0 || s->repaired_for == from)) {
        ++stats_.repairs_suppressed;
        continue;
      }
      // Asked for again by the receiver the last repair went to alone: this one goes to the
      // group (if that copy was lost on the way, or went astray, the group copy gets there).
      uint32_t to = s->repaired && s->repaired_for == from ? 0 : from;
      auto [it, fresh] = repairs_.try_emplace(seq, to);
      if (!fresh && it->second != to) it->second = 0;  // asked for by several: the group
    }
  }
}

void Sender::onDatagram(std::span<const uint8_t> bytes, Micros now) {
  // Our own multicast looped back to the group listener: skip it before the CRC/MAC.
  if (bytes.size() >= kHeaderSize && bytes[12] == static_cast<uint8_t>(cfg_.node_id) &&
      bytes[13] == static_cast<uint8_t>(cfg_.node_id >> 8) &&
      bytes[14] == static_cast<uint8_t>(cfg_.node_id >> 16) &&
      bytes[15] == static_cast<uint8_t>(cfg_.node_id >> 24))
    return;
  last_member_ = 0;
  ParseError err;
  if (!parseInto(bytes, key(), in_, &err)) {
    ++stats_.rejected;
    if (isAuthFailure(err)) ++stats_.rejected_auth;
    return;
  }
  const Datagram* d = &in_;  // valid until the next datagram
  const Header& h = d->header;
  if (h.source == cfg_.node_id) return;  // our own multicast looped back
  bool join = h.type == Type::kJoin;
  if (!join && h.session != cfg_.session) {
    ++stats_.foreign;
    return;
  }
  auto it = members_.find(h.source);
  if (key()) {
    // Anti-replay per source; a JOIN from an unknown source starts its window.
    if (it != members_.end() && !it->second.replay.accept(h.packet)) {
      ++stats_.replays;
      return;
    }
  }
  switch (h.type) {
    case Type::kJoin:
      onJoin(*d, now);
      if (key() && it == members_.end()) members_[h.source].replay.accept(h.packet);
      return;
    case Type::kAck: {
      if (it == members_.end() || h.dest != cfg_.node_id) return;
      Member& m = it->second;
      if (!m.alive) {
        // Dropped (silent, or given up on by the swap barrier) but talking again: back in
        // the window if everything from what it still expects is here to repair; otherwise
        // it sees in the heartbeats that data it missed is gone, and joins again.
        if (m.left || seqLess(d->ack.next_expected, base_seq_) ||
            seqLess(next_unsent_, d->ack.next_expected))
          return;
        m.alive = true;
        m.next_expected = d->ack.next_expected;
        m.limit = d->ack.limit;
        m.granted = true;
        m.last_progress = now;
        ++stats_.readmitted;
        event(Event::Kind::kMemberJoined, m.name,
              "fdp: receiver '" + m.name + "' is back at seq " + std::to_string(m.next_expected));
      }
      m.last_heard = now;
      last_member_ = h.source;
      if (seqLess(m.next_expected, d->ack.next_expected) &&
          seqLessEq(d->ack.next_expected, next_unsent_)) {
        sampleAck(m.next_expected, d->ack.next_expected, now);
        m.next_expected = d->ack.next_expected;
        m.last_progress = now;
      }
      if (seqLess(m.limit, d->ack.limit)) {
        m.limit = d->ack.limit;
        m.last_progress = now;
        m.granted = true;
      }
      return;
    }
    case Type::kNack: {
      bool member = it != members_.end() && it->second.alive;
      if (it != members_.end()) it->second.last_heard = now;
      if (member) last_member_ = h.source;
      onNack(*d, now, member);
      return;
    }
    case Type::kLeave:
      if (it != members_.end() && it->second.alive) {
        it->second.alive = false;
        it->second.left = true;
        event(Event::Kind::kMemberLeft, it->second.name,
              "fdp: receiver '" + it->second.name + "' left: " + d->leave.reason);
      }
      return;
    case Type::kOob: {
      if (it != members_.end()) it->second.last_heard = now;
      Event e{Event::Kind::kOob, it != members_.end() ? it->second.name : "", "",
              std::vector<uint8_t>(d->oob.payload.begin(), d->oob.payload.end()), h.source};
      events_.push_back(std::move(e));
      return;
    }
    default:
      return;  // DATA, HEARTBEAT, WELCOME come from senders: another master on the group
  }
}

bool Sender::dropMember(const std::string& name, const std::string& reason, Micros now,
                        Micros unless_heard_within) {
  bool found = false;
  for (auto& [id, m] : members_) {
    if (!m.alive || m.name != name) continue;
    if (unless_heard_within > 0 && now - m.last_heard < unless_heard_within) {
      ++stats_.drops_spared;
      continue;
    }
    m.alive = false;
    found = true;
    event(Event::Kind::kMemberDead, m.name, "fdp: receiver '" + m.name + "' dropped: " + reason);
  }
  return found;
}

void Sender::sendOob(std::span<const uint8_t> payload, const Emit& emit) {
  std::vector<uint8_t> out;
  encodeOob(header(Type::kOob), OobBody{payload}, key(), out);
  emit(Route::kGroup, out);
}

void Sender::poll(Micros now, const Emit& emit) {
  retired_.clear();
  checkMembers(now);
  retire(now);
  std::vector<uint8_t> buf;

  // Welcomes (JOIN answered; repeated for every JOIN until the member ACKs).
  for (uint32_t id : welcome_queue_) {
    auto it = members_.find(id);
    if (it == members_.end() || !it->second.alive) continue;
    buf.clear();
    WelcomeBody w{it->second.start_seq, static_cast<uint32_t>(cfg_.datagram_size),
                  static_cast<uint32_t>(cfg_.max_message), it->second.name};
    encodeWelcome(header(Type::kWelcome, id), w, key(), buf);
    emit(Route::kGroup, buf);
  }
  welcome_queue_.clear();

  // Repairs first: they unblock receivers that hold the window.
  for (auto [seq, who] : repairs_) {
    Slot* s = slot(seq);
    if (!s) continue;
    uint32_t to = cfg_.unicast_repairs ? who : 0;
    if (to) {
      auto m = members_.find(to);
      if (m == members_.end() || !m->second.alive) continue;  // nobody else asked for it
    }
    // The header's dest names the one receiver a repair is for (0: everyone); it is covered
    // by the CRC or MAC that restamp computes.
    for (size_t i = 0; i < 4; ++i)
      s->bytes[kHeaderDestOffset + i] = static_cast<uint8_t>(to >> (8 * i));
    restamp(s->bytes, ++packet_, kFlagRetransmit, key());
    s->last_repair = now;
    last_repair_at_ = now;
    s->repaired_for = to;
    ++stats_.retransmits;
    if (to) ++stats_.unicast_repairs;
    if (s->repaired) ++stats_.repeat_repairs;
    s->repaired = true;
    emit(to ? Route::kMember : Route::kGroup, s->bytes);
  }
  repairs_.clear();

  // New data, within the slowest live receiver's window and the rate limit.
  if (cfg_.rate_limit > 0) {
    rate_tokens_ =
        std::min<double>(rate_tokens_ + cfg_.rate_limit * double(now - rate_credit_time_) / 1e6,
                         double(cfg_.max_burst * cfg_.datagram_size));
    rate_credit_time_ = now;
  }
  uint32_t limit = windowLimit();
  size_t burst = 0;
  while (seqLess(next_unsent_, next_seq_) && burst < cfg_.max_burst) {
    if (!seqLess(next_unsent_, limit)) {
      ++stats_.window_stalls;
      break;
    }
    Slot* s = slot(next_unsent_);
    if (cfg_.rate_limit > 0) {
      if (rate_tokens_ < double(s->bytes.size())) break;
      rate_tokens_ -= double(s->bytes.size());
    }
    // The packet number was stamped when the message was cut; restamp so the numbers on
    // the wire stay increasing even when repairs were sent in between.
    restamp(s->bytes, ++packet_, 0, key());
    s->sent = true;
    s->sent_at = now;
    size_t payload = s->bytes.size() - kHeaderSize - kDataBodySize - trailerSize(key());
    unsent_bytes_ -= payload;
    stats_.bytes_sent += payload;
    ++stats_.datagrams_sent;
    emit(Route::kGroup, s->bytes);
    ++next_unsent_;
    ++burst;
  }
  if (liveMembers() == 0) retire(now);

  // Heartbeat: liveness, the tail position (so a receiver sees a lost last datagram),
  // and a request for ACKs while anything is outstanding.
  bool busy = !slots_.empty();
  Micros period = busy ? cfg_.heartbeat_busy : cfg_.heartbeat_idle;
  // A burst that emptied the queue is followed by a heartbeat at once: a receiver that
  // lost the burst's last datagram learns of it now, not a busy period later.
  bool tail = burst > 0 && next_unsent_ == next_seq_ && now - last_heartbeat_ >= cfg_.tail_probe;
  if (tail || now - last_heartbeat_ >= period) {
    buf.clear();
    Header h = header(Type::kHeartbeat);
    if (busy) h.flags |= kFlagAckRequest;
    encodeHeartbeat(h, HeartbeatBody{next_unsent_, base_seq_}, key(), buf);
    emit(Route::kGroup, buf);
    last_heartbeat_ = now;
    ++stats_.heartbeats;
  }
}

Micros Sender::nextDeadline(Micros now) const {
  Micros period = slots_.empty() ? cfg_.heartbeat_idle : cfg_.heartbeat_busy;
  Micros t = last_heartbeat_ + period;
  if (!welcome_queue_.empty() || !repairs_.empty()) t = now;
  if (seqLess(next_unsent_, next_seq_) && seqLess(next_unsent_, windowLimit())) {
    if (cfg_.rate_limit > 0)
      t = std::min(t, now + 1000);
    else
      t = now;
  }
  for (auto& [id, m] : members_)
    if (m.alive) t = std::min(t, m.last_heard + cfg_.dead_timeout + 1);
  return std::max(t, now);
}

}  // namespace glcave::fdp
