#include "protocol/node_status.h"

#include <algorithm>
#include <cmath>

#include "protocol/bytes.h"

namespace glcave::status {
namespace {

struct Bad {
  size_t at;
  std::string what;
};

bool printable(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

void writeOrigin(ByteWriter& w, Type type, const Origin& o, uint16_t flags = 0) {
  w.u32(kMagic);
  w.u8(kVersion);
  w.u8(static_cast<uint8_t>(type));
  w.u16(flags);
  w.str16(o.node.substr(0, kMaxName));
  w.str16(o.wall.substr(0, kMaxName));
  w.u32(o.boot);
  w.u32(o.seq);
}

std::string name(ByteReader& r, const char* what, bool may_be_empty) {
  size_t at = r.pos();
  uint16_t n = r.u16();
  if (!r.ok()) throw Bad{at, std::string("truncated before the ") + what + " name"};
  if (n > kMaxName)
    throw Bad{at, std::string(what) + " name of " + std::to_string(n) + " bytes (max " +
                      std::to_string(kMaxName) + ")"};
  if (n == 0 && !may_be_empty) throw Bad{at, std::string("empty ") + what + " name"};
  auto b = r.bytes(n);
  if (!r.ok()) throw Bad{at, std::string(what) + " name runs past the end"};
  std::string s(b.begin(), b.end());
  if (!printable(s)) throw Bad{at, std::string(what) + " name is not printable ASCII"};
  return s;
}

float finite(ByteReader& r, const char* what) {
  size_t at = r.pos();
  float f = r.f32();
  if (r.ok() && !std::isfinite(f)) throw Bad{at, std::string(what) + " is not a finite number"};
  return f;
}

SenderFigures readSender(ByteReader& r) {
  size_t at = r.pos();
  if (r.remaining() < kSenderBytes)
    throw Bad{at, "sender figures of " + std::to_string(r.remaining()) + " bytes (need " +
                      std::to_string(kSenderBytes) + ")"};
  SenderFigures f;
  f.retransmits = r.u64();
  f.unicast_repairs = r.u64();
  f.nacks_received = r.u64();
  f.nacked_seqs = r.u64();
  f.members_dead = r.u64();
  f.window_stalls = r.u64();
  f.bytes_sent = r.u64();
  f.datagrams_sent = r.u64();
  size_t rat = r.pos();
  f.receivers = r.u16();
  f.reserved = r.u16();
  f.srtt_us = r.u32();
  if (f.unicast_repairs > f.retransmits)
    throw Bad{at + 8, "sender figures: " + std::to_string(f.unicast_repairs) +
                          " unicast repairs of " + std::to_string(f.retransmits) + " retransmits"};
  if (f.reserved != 0) throw Bad{rat + 2, "sender figures: reserved field is not 0"};
  return f;
}

Status readStatus(ByteReader& r, Origin o, uint16_t flags) {
  Status s;
  s.origin = std::move(o);
  size_t at = r.pos();
  uint8_t state = r.u8();
  if (r.ok() && state > static_cast<uint8_t>(State::kFailed))
    throw Bad{at, "unknown state " + std::to_string(state)};
  s.state = static_cast<State>(state);
  at = r.pos();
  s.eye = r.u8();
  if (r.ok() && s.eye > 2) throw Bad{at, "unknown eye " + std::to_string(s.eye)};
  s.interval_ms = r.u16();
  s.pid = r.u32();
  s.frames = r.u64();
  s.last_frame = r.u64();
  s.last_swap_us = r.i64();
  s.frames_failed = r.u64();
  s.decode_errors = r.u64();
  s.fps = finite(r, "fps");
  s.bytes_per_s = finite(r, "bytes/s");
  s.codec_ratio = finite(r, "codec ratio");
  s.nacks_sent = r.u64();
  s.repairs = r.u64();
  s.lost = r.u64();
  s.barrier_wait_ms = finite(r, "barrier wait");
  s.barrier_max_ms = finite(r, "barrier max");
  for (auto& v : s.head_position) v = finite(r, "head position");
  for (auto& v : s.head_orientation) v = finite(r, "head orientation");
  if (!r.ok()) throw Bad{r.failedAt(), "truncated status body"};
  at = r.pos();
  uint8_t n = r.u8();
  if (!r.ok()) throw Bad{at, "truncated before the swap count"};
  if (n > kMaxSwaps)
    throw Bad{at, std::to_string(n) + " swaps (max " + std::to_string(kMaxSwaps) + ")"};
  if (r.remaining() < size_t{n} * 16) throw Bad{at, "swap list runs past the end"};
  for (uint8_t k = 0; k < n; ++k) s.swaps.push_back({r.u64(), r.i64()});
  at = r.pos();
  uint16_t len = r.u16();
  if (!r.ok()) throw Bad{at, "truncated before the error text"};
  if (len > kMaxError)
    throw Bad{at, "error text of " + std::to_string(len) + " bytes (max " +
                      std::to_string(kMaxError) + ")"};
  auto b = r.bytes(len);
  if (!r.ok()) throw Bad{at, "error text runs past the end"};
  s.last_error.assign(b.begin(), b.end());
  if (flags & kFlagSender) s.sender = readSender(r);
  if (r.remaining() == 0) return s;  // no tracked bodies
  at = r.pos();
  uint8_t t = r.u8();
  if (t == 0 || t > kMaxTracked)
    throw Bad{at, std::to_string(t) + " tracked bodies (1.." + std::to_string(kMaxTracked) + ")"};
  if (r.remaining() < size_t{t} * 29) throw Bad{at, "tracked bodies run past the end"};
  for (uint8_t k = 0; k < t; ++k) {
    TrackedBody tb;
    at = r.pos();
    tb.body = r.u8();
    if (tb.body == 0) throw Bad{at, "tracked body id 0"};
    for (auto& v : tb.position) v = finite(r, "tracked position");
    for (auto& v : tb.orientation) v = finite(r, "tracked orientation");
    s.tracked.push_back(tb);
  }
  return s;
}

ThumbPart readThumb(ByteReader& r, Origin o) {
  ThumbPart t;
  t.origin = std::move(o);
  t.image = r.u32();
  t.frame = r.u64();
  size_t at = r.pos();
  t.width = r.u16();
  t.height = r.u16();
  if (!r.ok()) throw Bad{r.failedAt(), "truncated thumbnail header"};
  if (t.width < 1 || t.width > kMaxThumbSide || t.height < 1 || t.height > kMaxThumbSide)
    throw Bad{at, "thumbnail " + std::to_string(t.width) + "x" + std::to_string(t.height) +
                      " (each side 1.." + std::to_string(kMaxThumbSide) + ")"};
  at = r.pos();
  t.index = r.u16();
  t.count = r.u16();
  if (!r.ok()) throw Bad{r.failedAt(), "truncated thumbnail header"};
  if (t.count < 1 || t.count > kMaxThumbParts || t.index >= t.count)
    throw Bad{at, "part " + std::to_string(t.index) + " of " + std::to_string(t.count) +
                      " (count 1.." + std::to_string(kMaxThumbParts) + ")"};
  at = r.pos();
  t.offset = r.u32();
  uint16_t len = r.u16();
  if (!r.ok()) throw Bad{r.failedAt(), "truncated thumbnail header"};
  uint64_t total = uint64_t{t.width} * t.height * 3;
  if (len < 1 || len > kMaxThumbPart)
    throw Bad{
        at, "part of " + std::to_string(len) + " bytes (1.." + std::to_string(kMaxThumbPart) + ")"};
  if (uint64_t{t.offset} + len > total)
    throw Bad{at, "part bytes " + std::to_string(t.offset) + "+" + std::to_string(len) +
                      " beyond the image's " + std::to_string(total)};
  auto b = r.bytes(len);
  if (!r.ok()) throw Bad{at, "part bytes run past the end"};
  t.bytes.assign(b.begin(), b.end());
  return t;
}

}  // namespace

const char* stateName(State s) {
  switch (s) {
    case State::kStarting:
      return "starting";
    case State::kWaiting:
      return "waiting";
    case State::kRunning:
      return "running";
    case State::kEnded:
      return "ended";
    case State::kFailed:
      return "failed";
  }
  return "?";
}

std::vector<uint8_t> encode(const Status& s) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  writeOrigin(w, Type::kStatus, s.origin, s.sender ? kFlagSender : 0);
  w.u8(static_cast<uint8_t>(s.state));
  w.u8(s.eye);
  w.u16(s.interval_ms);
  w.u32(s.pid);
  w.u64(s.frames);
  w.u64(s.last_frame);
  w.i64(s.last_swap_us);
  w.u64(s.frames_failed);
  w.u64(s.decode_errors);
  w.f32(s.fps);
  w.f32(s.bytes_per_s);
  w.f32(s.codec_ratio);
  w.u64(s.nacks_sent);
  w.u64(s.repairs);
  w.u64(s.lost);
  w.f32(s.barrier_wait_ms);
  w.f32(s.barrier_max_ms);
  for (float v : s.head_position) w.f32(v);
  for (float v : s.head_orientation) w.f32(v);
  size_t n = std::min(s.swaps.size(), kMaxSwaps);
  w.u8(static_cast<uint8_t>(n));
  for (size_t k = s.swaps.size() - n; k < s.swaps.size(); ++k) {  // the most recent
    w.u64(s.swaps[k].frame);
    w.i64(s.swaps[k].wall_clock_us);
  }
  w.str16(std::string_view(s.last_error).substr(0, kMaxError));
  if (s.sender) {
    const SenderFigures& f = *s.sender;
    w.u64(f.retransmits);
    w.u64(std::min(f.unicast_repairs, f.retransmits));
    w.u64(f.nacks_received);
    w.u64(f.nacked_seqs);
    w.u64(f.members_dead);
    w.u64(f.window_stalls);
    w.u64(f.bytes_sent);
    w.u64(f.datagrams_sent);
    w.u16(f.receivers);
    w.u16(0);
    w.u32(f.srtt_us);
  }
  if (!s.tracked.empty()) {
    size_t t = std::min(s.tracked.size(), kMaxTracked);
    w.u8(static_cast<uint8_t>(t));
    for (size_t k = 0; k < t; ++k) {
      w.u8(s.tracked[k].body);
      for (float v : s.tracked[k].position) w.f32(v);
      for (float v : s.tracked[k].orientation) w.f32(v);
    }
  }
  return out;
}

std::vector<uint8_t> encode(const ThumbPart& t) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  writeOrigin(w, Type::kThumbPart, t.origin);
  w.u32(t.image);
  w.u64(t.frame);
  w.u16(t.width);
  w.u16(t.height);
  w.u16(t.index);
  w.u16(t.count);
  w.u32(t.offset);
  w.u16(static_cast<uint16_t>(t.bytes.size()));
  w.bytes(t.bytes);
  return out;
}

std::optional<Message> decode(std::span<const uint8_t> datagram, std::string* error) {
  ByteReader r(datagram);
  try {
    uint32_t magic = r.u32();
    if (!r.ok()) throw Bad{0, "datagram of " + std::to_string(datagram.size()) + " bytes"};
    if (magic != kMagic) throw Bad{0, "not a node status datagram (bad magic)"};
    uint8_t version = r.u8();
    if (!r.ok()) throw Bad{4, "truncated header"};
    if (version != kVersion)
      throw Bad{4, "version " + std::to_string(version) + " (this build reads " +
                       std::to_string(kVersion) + ")"};
    uint8_t type = r.u8();
    // Flags: bit 0 (kFlagSender) is the only one defined; the others are ignored, as version
    // 1 readers always did.
    uint16_t flags = r.u16();
    if (!r.ok()) throw Bad{5, "truncated header"};
    if ((flags & kFlagSender) && type != static_cast<uint8_t>(Type::kStatus))
      throw Bad{6, "sender figures flag on a message that is not a status"};
    Origin o;
    o.node = name(r, "node", false);
    o.wall = name(r, "wall", true);
    o.boot = r.u32();
    o.seq = r.u32();
    if (!r.ok()) throw Bad{r.failedAt(), "truncated header"};
    Message m;
    if (type == static_cast<uint8_t>(Type::kStatus))
      m.status = readStatus(r, std::move(o), flags);
    else if (type == static_cast<uint8_t>(Type::kThumbPart))
      m.thumb = readThumb(r, std::move(o));
    else
      throw Bad{5, "unknown message type " + std::to_string(type)};
    if (r.remaining())
      throw Bad{r.pos(), std::to_string(r.remaining()) + " bytes after the message"};
    return m;
  } catch (const Bad& b) {
    if (error) *error = "node status: byte " + std::to_string(b.at) + ": " + b.what;
    return std::nullopt;
  }
}

std::vector<ThumbPart> splitThumbnail(const Origin& origin, uint32_t image, uint64_t frame,
                                      int width, int height, std::span<const uint8_t> rgb) {
  std::vector<ThumbPart> parts;
  size_t total = static_cast<size_t>(width) * static_cast<size_t>(height) * 3;
  if (width < 1 || height < 1 || width > kMaxThumbSide || height > kMaxThumbSide ||
      rgb.size() != total)
    return parts;
  size_t count = (total + kMaxThumbPart - 1) / kMaxThumbPart;
  for (size_t k = 0; k < count; ++k) {
    ThumbPart t;
    t.origin = origin;
    t.image = image;
    t.frame = frame;
    t.width = static_cast<uint16_t>(width);
    t.height = static_cast<uint16_t>(height);
    t.index = static_cast<uint16_t>(k);
    t.count = static_cast<uint16_t>(count);
    t.offset = static_cast<uint32_t>(k * kMaxThumbPart);
    size_t n = std::min(kMaxThumbPart, total - k * kMaxThumbPart);
    t.bytes.assign(rgb.begin() + static_cast<ptrdiff_t>(t.offset),
                   rgb.begin() + static_cast<ptrdiff_t>(t.offset + n));
    parts.push_back(std::move(t));
  }
  return parts;
}

std::optional<ThumbAssembler::Picture> ThumbAssembler::add(const ThumbPart& p) {
  bool same = active_ && p.image == cur_.image && p.count == count_ && p.width == cur_.width &&
              p.height == cur_.height;
  if (!same) {
    // A part of an image older than the one in progress, or already shown, is late.
    if (active_ && static_cast<int32_t>(p.image - cur_.image) < 0) return std::nullopt;
    if (any_done_ && static_cast<int32_t>(p.image - last_done_) <= 0) return std::nullopt;
    cur_ = Picture{p.image, p.frame, p.width, p.height, {}};
    cur_.rgb.assign(static_cast<size_t>(p.width) * p.height * 3, 0);
    count_ = p.count;
    got_.assign(p.count, false);
    have_ = 0;
    active_ = true;
  }
  if (got_[p.index]) return std::nullopt;
  if (p.offset + p.bytes.size() > cur_.rgb.size()) return std::nullopt;  // decode() checked
  std::copy(p.bytes.begin(), p.bytes.end(), cur_.rgb.begin() + p.offset);
  got_[p.index] = true;
  if (++have_ < count_) return std::nullopt;
  active_ = false;
  any_done_ = true;
  last_done_ = cur_.image;
  return std::move(cur_);
}

}  // namespace glcave::status
