#include "protocol/noglp.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "protocol/bytes.h"

namespace glcave::noglp {
namespace {

void setError(std::string* error, std::string text) {
  if (error) *error = std::move(text);
}

std::string_view clipString(const std::string& s) {
  return std::string_view(s).substr(0, kMaxStringBytes);
}

// ---- encoding ----

void writeHeader(ByteWriter& w, MessageType type) {
  w.u32(kMagic);
  w.u8(kVersion);
  w.u8(static_cast<uint8_t>(type));
  w.u16(0);  // reserved
}

// A batch's fields from the codec byte to the payload: codec, raw_length, for a chained
// batch chain_index and check, for a filtered one the filter table. Returns the offset of the
// check field (0 when unchained).
size_t writeBatchFields(ByteWriter& w, const CmdBatch& b) {
  w.u8(static_cast<uint8_t>(static_cast<uint8_t>(b.codec) | (b.chained ? kChainedBit : 0) |
                            (b.filters.empty() ? 0 : kFilteredBit)));
  w.u32(b.raw_length);
  size_t check_at = 0;
  if (b.chained) {
    w.u32(b.chain_index);
    check_at = w.size();
    w.u32(b.check);
  }
  if (!b.filters.empty()) {
    const size_t n = std::min(b.filters.size(), kMaxFilterRanges);
    w.u8(static_cast<uint8_t>(n));
    for (size_t k = 0; k < n; ++k) {
      const FilterRange& r = b.filters[k];
      w.u32(r.offset);
      w.u32(r.length);
      w.u8(static_cast<uint8_t>(r.kind));
      w.u8(r.bpp);
      w.u32(r.row_bytes);
    }
  }
  return check_at;
}

// The CmdBatch fields before the payload. Returns the offset of the check (0: unchained).
size_t writeCmdBatchHeader(ByteWriter& w, const CmdBatch& b) {
  writeHeader(w, MessageType::kCmdBatch);
  w.u64(b.frame);
  w.u32(b.batch_index);
  return writeBatchFields(w, b);
}

// FrameBegin's bytes after master_time_us (offset 24 on): head, has_camera, camera, tracked
// bodies, stereo override.
void writeBeginTail(ByteWriter& w, const FrameBegin& m) {
  for (float v : m.head.position) w.f32(v);
  for (float v : m.head.orientation) w.f32(v);
  w.u8(m.camera ? 1 : 0);
  if (m.camera) {
    for (float v : m.camera->view) w.f32(v);
    for (float v : m.camera->projection) w.f32(v);
  }
  const bool stereo = m.stereo != StereoOverride::kConfigured;
  if (!m.tracked.empty() || stereo) {
    size_t n = std::min(m.tracked.size(), kMaxTracked);
    w.u8(static_cast<uint8_t>(n));
    for (size_t k = 0; k < n; ++k) {
      w.u8(m.tracked[k].body);
      for (float v : m.tracked[k].pose.position) w.f32(v);
      for (float v : m.tracked[k].pose.orientation) w.f32(v);
    }
  }
  if (stereo) w.u8(static_cast<uint8_t>(m.stereo));
}

// The tail of a FrameBegin with the default head (position 0, 0, 0, orientation 0, 0, 0, 1),
// no camera, no tracked bodies and no override: a SmallFrame leaves exactly these bytes out.
// A constant without a destructor: the shim's last frame is written from an atexit handler.
constexpr std::array<uint8_t, 29> kDefaultBeginTail = {
    0, 0, 0,    0,    0, 0, 0, 0, 0, 0, 0, 0,  // position
    0, 0, 0,    0,    0, 0, 0, 0, 0, 0, 0, 0,  // orientation x, y, z
    0, 0, 0x80, 0x3F,                          // orientation w = 1.0f
    0,                                         // has_camera
};
const std::array<uint8_t, 29>& defaultBeginTail() {
  return kDefaultBeginTail;
}

// SmallFrame up to its payload. Returns the offset of the check (0: unchained).
size_t writeSmallFrameHeader(ByteWriter& w, std::vector<uint8_t>& out, const SmallFrame& m) {
  writeHeader(w, MessageType::kSmallFrame);
  w.u64(m.begin.frame);
  w.i64(m.begin.master_time_us);
  const size_t len_at = w.size();
  w.u16(0);
  writeBeginTail(w, m.begin);
  const size_t tail = w.size() - len_at - 2;
  const auto& def = defaultBeginTail();
  if (tail == def.size() &&
      std::equal(def.begin(), def.end(), out.begin() + static_cast<long>(len_at) + 2)) {
    out.resize(len_at + 2);
  } else {
    w.patchU16(len_at, static_cast<uint16_t>(tail));
  }
  w.u32(m.command_count);
  return writeBatchFields(w, m.batch);
}

struct Encoder {
  ByteWriter& w;
  void operator()(const Hello& m) {
    writeHeader(w, MessageType::kHello);
    w.u32(m.protocol_version);
    w.str16(clipString(m.codec));
    w.u32(m.max_batch_bytes);
    w.u32(m.flags);
    w.str16(clipString(m.master_name));
  }
  std::vector<uint8_t>& out;
  void operator()(const FrameBegin& m) {
    writeHeader(w, MessageType::kFrameBegin);
    w.u64(m.frame);
    w.i64(m.master_time_us);
    writeBeginTail(w, m);
  }
  void operator()(const SmallFrame& m) {
    writeSmallFrameHeader(w, out, m);
    w.bytes(m.batch.payload);
  }
  void operator()(const Control& m) {
    writeHeader(w, MessageType::kControl);
    w.u8(static_cast<uint8_t>(m.kind));
    w.u64(m.seen_frame);
    w.u32(m.counter);
    w.str16(clipString(m.from));
    if (m.kind == Control::Kind::kRestart) {
      w.str16(clipString(m.node));
      w.u32(m.boot);
      return;
    }
    w.u8(m.paused ? 1 : 0);
    for (float v : m.head_offset) w.f32(v);
    w.u8(static_cast<uint8_t>(m.stereo));
  }
  void operator()(const CmdBatch& m) {
    writeCmdBatchHeader(w, m);
    w.bytes(m.payload);
  }
  void operator()(const FrameEnd& m) {
    writeHeader(w, MessageType::kFrameEnd);
    w.u64(m.frame);
    w.u32(m.batch_count);
    w.u32(m.command_count);
    w.u64(m.raw_bytes);
  }
  void operator()(const Ready& m) {
    writeHeader(w, MessageType::kReady);
    w.str16(clipString(m.node));
    w.u64(m.frame);
  }
  void operator()(const Bye& m) {
    writeHeader(w, MessageType::kBye);
    w.str16(clipString(m.reason));
  }
};

// ---- decoding ----

// Reads named fields; remembers the first field that failed and why.
class FieldReader {
 public:
  FieldReader(std::span<const uint8_t> in, std::string_view type) : r_(in), type_(type) {}

  bool u8(uint8_t& v, const char* field) { return (v = r_.u8(), check(field)); }
  bool u32(uint32_t& v, const char* field) { return (v = r_.u32(), check(field)); }
  bool u64(uint64_t& v, const char* field) { return (v = r_.u64(), check(field)); }
  bool i64(int64_t& v, const char* field) { return (v = r_.i64(), check(field)); }
  bool str16(std::string& v, const char* field) { return (v = r_.str16(), check(field)); }
  template <size_t N>
  bool floats(std::array<float, N>& v, const char* field) {
    for (float& f : v) {
      const size_t at = r_.pos();
      f = r_.f32();
      if (!check(field)) return false;
      if (!std::isfinite(f)) return invalid(at, field, "non-finite value");
    }
    return true;
  }
  bool invalid(size_t at, const char* field, const std::string& what) {
    message_ = "noglp: " + std::string(type_) + ": " + what + " at offset " + std::to_string(at) +
               " (field " + field + ")";
    return false;
  }
  bool fail(std::string what) {
    message_ = std::move(what);
    return false;
  }
  bool end() {
    if (r_.remaining() == 0) return true;
    message_ = "noglp: " + std::string(type_) + ": " + std::to_string(r_.remaining()) +
               " unexpected bytes after the message at offset " + std::to_string(r_.pos());
    return false;
  }
  ByteReader& reader() { return r_; }
  const std::string& message() const { return message_; }

 private:
  bool check(const char* field) {
    if (r_.ok()) return true;
    if (message_.empty()) {
      message_ = "noglp: " + std::string(type_) + ": truncated at offset " +
                 std::to_string(r_.failedAt()) + " (field " + field + ")";
    }
    return false;
  }
  ByteReader r_;
  std::string_view type_;
  std::string message_;
};

bool decodeBody(FieldReader& f, Hello& m) {
  return f.u32(m.protocol_version, "protocol_version") && f.str16(m.codec, "codec") &&
         f.u32(m.max_batch_bytes, "max_batch_bytes") && f.u32(m.flags, "flags") &&
         f.str16(m.master_name, "master_name");
}

bool decodeBody(FieldReader& f, FrameBegin& m) {
  uint8_t has_camera = 0;
  if (!(f.u64(m.frame, "frame") && f.i64(m.master_time_us, "master_time_us") &&
        f.floats(m.head.position, "head.position") &&
        f.floats(m.head.orientation, "head.orientation"))) {
    return false;
  }
  const size_t at = f.reader().pos();
  if (!f.u8(has_camera, "has_camera")) return false;
  if (has_camera > 1) {
    return f.invalid(at, "has_camera", "value " + std::to_string(has_camera) + " is not 0 or 1");
  }
  if (has_camera) {
    AppCamera cam;
    if (!(f.floats(cam.view, "camera.view") && f.floats(cam.projection, "camera.projection"))) {
      return false;
    }
    m.camera = cam;
  }
  // Tracked bodies: absent (the message ends here) or a count and that many poses; then the
  // stereo override, when there is one (the count is 0 when only it follows).
  if (f.reader().remaining() == 0) return true;
  uint8_t n = 0;
  const size_t count_at = f.reader().pos();
  if (!f.u8(n, "tracked_count")) return false;
  if (n > kMaxTracked)
    return f.invalid(count_at, "tracked_count",
                     "value " + std::to_string(n) + " is not 0.." + std::to_string(kMaxTracked));
  if (n == 0 && f.reader().remaining() == 0)
    return f.invalid(count_at, "tracked_count", "0 with no stereo override after it");
  for (uint8_t k = 0; k < n; ++k) {
    TrackedPose t;
    const size_t body_at = f.reader().pos();
    if (!f.u8(t.body, "tracked.body")) return false;
    if (t.body == 0) return f.invalid(body_at, "tracked.body", "body id 0");
    if (!(f.floats(t.pose.position, "tracked.position") &&
          f.floats(t.pose.orientation, "tracked.orientation")))
      return false;
    m.tracked.push_back(t);
  }
  if (f.reader().remaining() == 0) return true;
  uint8_t stereo = 0;
  const size_t stereo_at = f.reader().pos();
  if (!f.u8(stereo, "stereo")) return false;
  if (stereo == 0 || stereo > kMaxStereoOverride)
    return f.invalid(stereo_at, "stereo",
                     "value " + std::to_string(stereo) + " is not 1.." +
                         std::to_string(kMaxStereoOverride) + " (written only when set)");
  m.stereo = static_cast<StereoOverride>(stereo);
  return true;
}

}  // namespace

std::string bodyName(uint8_t body) {
  if (body == static_cast<uint8_t>(Body::kLeftHand)) return "left hand";
  if (body == static_cast<uint8_t>(Body::kRightHand)) return "right hand";
  return "body " + std::to_string(body);
}

namespace {

// The codec byte to the end: codec, raw_length, chain fields, filter table, payload.
bool decodeBatchFields(FieldReader& f, CmdBatch& m, bool allow_filters) {
  uint8_t codec = 0;
  const size_t at = f.reader().pos();
  if (!f.u8(codec, "codec")) return false;
  m.chained = (codec & kChainedBit) != 0;
  const bool filtered = (codec & kFilteredBit) != 0;
  codec = static_cast<uint8_t>(codec & ~(kChainedBit | kFilteredBit));
  if (!isKnownCodec(codec)) {
    return f.invalid(at, "codec", "unknown codec id " + std::to_string(codec));
  }
  m.codec = static_cast<Codec>(codec);
  if (m.chained && !canChain(m.codec)) {
    return f.invalid(at, "codec",
                     "codec " + std::string(codecIdName(m.codec)) + " is never chained");
  }
  if (filtered && !allow_filters) return f.invalid(at, "codec", "a SmallFrame is never filtered");
  if (filtered && m.codec == Codec::kNone)
    return f.invalid(at, "codec", "codec none is never filtered");
  if (!f.u32(m.raw_length, "raw_length")) return false;
  if (m.chained && !(f.u32(m.chain_index, "chain_index") && f.u32(m.check, "check"))) return false;
  if (filtered) {
    uint8_t n = 0;
    const size_t count_at = f.reader().pos();
    if (!f.u8(n, "filter_count")) return false;
    if (n == 0 || n > kMaxFilterRanges)
      return f.invalid(
          count_at, "filter_count",
          "value " + std::to_string(n) + " is not 1.." + std::to_string(kMaxFilterRanges));
    m.filters.resize(n);
    for (auto& r : m.filters) {
      uint8_t kind = 0;
      if (!(f.u32(r.offset, "filter.offset") && f.u32(r.length, "filter.length") &&
            f.u8(kind, "filter.kind") && f.u8(r.bpp, "filter.bpp") &&
            f.u32(r.row_bytes, "filter.row_bytes")))
        return false;
      r.kind = static_cast<FilterKind>(kind);
    }
    std::string why;
    if (!checkFilterRanges(m.filters, m.raw_length, &why))
      return f.invalid(count_at, "filters", why);
  }
  const auto rest = f.reader().rest();
  m.payload.assign(rest.begin(), rest.end());
  return true;
}

bool decodeBody(FieldReader& f, CmdBatch& m) {
  if (!(f.u64(m.frame, "frame") && f.u32(m.batch_index, "batch_index"))) return false;
  return decodeBatchFields(f, m, true);
}

bool decodeBody(FieldReader& f, SmallFrame& m) {
  if (!(f.u64(m.begin.frame, "frame") && f.i64(m.begin.master_time_us, "master_time_us")))
    return false;
  uint16_t n = 0;
  const size_t len_at = f.reader().pos();
  n = f.reader().u16();
  if (!f.reader().ok())
    return f.fail("noglp: SmallFrame: truncated at offset " + std::to_string(len_at) +
                  " (field begin_length)");
  const auto tail = f.reader().bytes(n);
  if (!f.reader().ok())
    return f.invalid(len_at, "begin_length",
                     std::to_string(n) + " bytes of FrameBegin fields pass the message's end");
  if (n > 0) {
    const auto& def = defaultBeginTail();
    if (n == def.size() && std::equal(def.begin(), def.end(), tail.begin()))
      return f.invalid(len_at, "begin_length",
                       "the default head with nothing else is written as length 0");
    // The FrameBegin decoder checks these bytes, as in a FrameBegin (offsets from 24).
    std::vector<uint8_t> as_begin;
    ByteWriter w(as_begin);
    writeHeader(w, MessageType::kFrameBegin);
    w.u64(m.begin.frame);
    w.i64(m.begin.master_time_us);
    w.bytes(tail);
    FieldReader fb(as_begin, "SmallFrame");
    fb.reader().bytes(kHeaderSize);
    FrameBegin b;
    if (!decodeBody(fb, b) || !fb.end())
      return f.fail(fb.message() + " (the FrameBegin fields from offset " +
                    std::to_string(len_at + 2) + " on; offsets as in a FrameBegin)");
    m.begin = std::move(b);
  }
  if (!f.u32(m.command_count, "command_count")) return false;
  m.batch.frame = m.begin.frame;
  m.batch.batch_index = 0;
  const size_t codec_at = f.reader().pos();
  if (!decodeBatchFields(f, m.batch, false)) return false;
  if (m.batch.raw_length == 0 &&
      (m.batch.codec != Codec::kNone || m.batch.chained || !m.batch.payload.empty()))
    return f.invalid(codec_at, "raw_length",
                     "0 (no commands) with a codec or payload (written as codec none, no payload)");
  return true;
}

bool decodeBody(FieldReader& f, FrameEnd& m) {
  return f.u64(m.frame, "frame") && f.u32(m.batch_count, "batch_count") &&
         f.u32(m.command_count, "command_count") && f.u64(m.raw_bytes, "raw_bytes");
}

bool decodeBody(FieldReader& f, Ready& m) {
  return f.str16(m.node, "node") && f.u64(m.frame, "frame");
}

bool decodeBody(FieldReader& f, Bye& m) {
  return f.str16(m.reason, "reason");
}

bool decodeBody(FieldReader& f, Control& m) {
  uint8_t kind = 0;
  const size_t kind_at = f.reader().pos();
  if (!f.u8(kind, "kind")) return false;
  if (kind != static_cast<uint8_t>(Control::Kind::kState) &&
      kind != static_cast<uint8_t>(Control::Kind::kRestart))
    return f.invalid(kind_at, "kind", "value " + std::to_string(kind) + " is not 1 or 2");
  m.kind = static_cast<Control::Kind>(kind);
  if (!(f.u64(m.seen_frame, "seen_frame") && f.u32(m.counter, "counter") &&
        f.str16(m.from, "from")))
    return false;
  if (m.kind == Control::Kind::kRestart) {
    if (!f.str16(m.node, "node")) return false;
    if (m.node.empty()) return f.invalid(f.reader().pos() - 2, "node", "empty");
    return f.u32(m.boot, "boot");
  }
  uint8_t paused = 0, stereo = 0;
  const size_t paused_at = f.reader().pos();
  if (!f.u8(paused, "paused")) return false;
  if (paused > 1)
    return f.invalid(paused_at, "paused", "value " + std::to_string(paused) + " is not 0 or 1");
  m.paused = paused == 1;
  if (!f.floats(m.head_offset, "head_offset")) return false;
  const size_t stereo_at = f.reader().pos();
  if (!f.u8(stereo, "stereo")) return false;
  if (stereo > kMaxStereoOverride)
    return f.invalid(
        stereo_at, "stereo",
        "value " + std::to_string(stereo) + " is not 0.." + std::to_string(kMaxStereoOverride));
  m.stereo = static_cast<StereoOverride>(stereo);
  return true;
}

template <class T>
std::optional<Message> decodeAs(FieldReader& f, std::string* error) {
  T m;
  if (!decodeBody(f, m) || !f.end()) {
    setError(error, f.message());
    return std::nullopt;
  }
  return Message(std::move(m));
}

}  // namespace

std::string_view typeName(MessageType type) {
  switch (type) {
    case MessageType::kHello:
      return "Hello";
    case MessageType::kFrameBegin:
      return "FrameBegin";
    case MessageType::kCmdBatch:
      return "CmdBatch";
    case MessageType::kFrameEnd:
      return "FrameEnd";
    case MessageType::kReady:
      return "Ready";
    case MessageType::kBye:
      return "Bye";
    case MessageType::kControl:
      return "Control";
    case MessageType::kSmallFrame:
      return "SmallFrame";
  }
  return "unknown";
}

MessageType typeOf(const Message& message) {
  return static_cast<MessageType>(message.index() + 1);
}

void encodeTo(const Message& message, std::vector<uint8_t>& out) {
  ByteWriter w(out);
  std::visit(Encoder{w, out}, message);
}

std::vector<uint8_t> encode(const Message& message) {
  std::vector<uint8_t> out;
  encodeTo(message, out);
  return out;
}

std::optional<Message> decode(std::span<const uint8_t> bytes, std::string* error) {
  FieldReader f(bytes, "message");
  uint32_t magic = 0;
  uint8_t version = 0, type = 0;
  uint16_t reserved = 0;
  if (!f.u32(magic, "magic")) {
    setError(error, f.message());
    return std::nullopt;
  }
  if (magic != kMagic) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08x", magic);
    setError(error, std::string("noglp: bad magic ") + hex +
                        " at offset 0 (expected \"NGL1\", 0x314c474e)");
    return std::nullopt;
  }
  if (!f.u8(version, "version") || !f.u8(type, "type")) {
    setError(error, f.message());
    return std::nullopt;
  }
  if (version != kVersion) {
    setError(error, "noglp: unsupported version " + std::to_string(version) +
                        " at offset 4 (this build speaks version 1)");
    return std::nullopt;
  }
  reserved = f.reader().u16();  // reserved: written as 0, ignored when read
  (void)reserved;
  if (!f.reader().ok()) {
    setError(error, "noglp: message: truncated at offset 6 (field reserved)");
    return std::nullopt;
  }
  FieldReader body(bytes, typeName(static_cast<MessageType>(type)));
  body.reader().bytes(kHeaderSize);
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello:
      return decodeAs<Hello>(body, error);
    case MessageType::kFrameBegin:
      return decodeAs<FrameBegin>(body, error);
    case MessageType::kCmdBatch:
      return decodeAs<CmdBatch>(body, error);
    case MessageType::kFrameEnd:
      return decodeAs<FrameEnd>(body, error);
    case MessageType::kReady:
      return decodeAs<Ready>(body, error);
    case MessageType::kBye:
      return decodeAs<Bye>(body, error);
    case MessageType::kControl:
      return decodeAs<Control>(body, error);
    case MessageType::kSmallFrame:
      return decodeAs<SmallFrame>(body, error);
  }
  setError(error, "noglp: unknown message type " + std::to_string(type) + " at offset 5");
  return std::nullopt;
}

namespace {
// The check of a chained batch: CRC-32 of what follows the check field (the filter table, if
// any, and the payload).
uint32_t batchCheck(const CmdBatch& b) {
  if (b.filters.empty()) return payloadCheck(b.payload);
  std::vector<uint8_t> bytes;
  ByteWriter w(bytes);
  CmdBatch table = b;
  table.payload.clear();
  table.chained = false;  // only the table: codec byte and raw_length come first, dropped below
  writeBatchFields(w, table);
  bytes.erase(bytes.begin(), bytes.begin() + 5);
  w.bytes(b.payload);
  return payloadCheck(bytes);
}
}  // namespace

// ---- FrameWriter ----

FrameWriter::FrameWriter(CodecSpec codec, Sink sink, Options options)
    : codec_(codec),
      sink_(std::move(sink)),
      threshold_(std::clamp<size_t>(options.batch_threshold, 1, kHardMaxBatchBytes)),
      options_(options) {
  if (options.chain_frames > 0 && canChain(codec.codec))
    chain_ = std::make_unique<ChainCompressor>(codec);
}

Hello FrameWriter::hello(std::string master_name, uint32_t flags) const {
  Hello h;
  h.codec = codecName(codec_);
  h.max_batch_bytes = static_cast<uint32_t>(threshold_);
  h.flags = flags;
  h.master_name = std::move(master_name);
  return h;
}

void FrameWriter::writeHello(std::string master_name, uint32_t flags) {
  sink_(encode(hello(std::move(master_name), flags)));
}

void FrameWriter::writeBye(std::string reason) {
  sink_(encode(Bye{std::move(reason)}));
}

bool FrameWriter::beginFrame(const FrameBegin& begin) {
  if (in_frame_ || (any_frame_ && begin.frame <= frame_)) return false;
  in_frame_ = true;
  any_frame_ = true;
  frame_ = begin.frame;
  if (chain_) {
    const bool due =
        restart_chain_ || chain_frame_count_ >= options_.chain_frames ||
        (options_.chain_us > 0 && begin.master_time_us - chain_start_us_ >= options_.chain_us);
    if (due) {
      restart_chain_ = false;
      fresh_pending_ = true;
      chain_frame_count_ = 0;
      chain_start_us_ = begin.master_time_us;
    }
    ++chain_frame_count_;
  }
  batch_index_ = 0;
  commands_ = 0;
  frame_raw_bytes_ = 0;
  raw_.clear();
  // Sent with the first batch, or with the whole frame as a SmallFrame at endFrame().
  begin_ = begin;
  begin_sent_ = false;
  return true;
}

void FrameWriter::sendBegin() {
  if (begin_sent_) return;
  begin_sent_ = true;
  sink_(encode(begin_));
}

bool FrameWriter::append(std::span<const uint8_t> bytes, uint32_t commands) {
  if (!in_frame_) return false;
  commands_ += commands;
  appendBytes(bytes);
  return true;
}

bool FrameWriter::appendReserved(std::vector<uint8_t>& buf, uint32_t commands) {
  if (buf.size() < kReservedHeader) return false;
  const auto bytes = std::span<const uint8_t>(buf).subspan(kReservedHeader);
  const bool ok = in_frame_;
  if (ok && !chain_ && codec_.codec == Codec::kNone && bytes.size() >= threshold_) {
    commands_ += commands;
    if (!raw_.empty()) {  // it goes first (with bytes it would pass the threshold)
      cutBatch(raw_);
      raw_.clear();
    }
    // What follows the first batch waits in raw_ while buf is sent.
    raw_.assign(bytes.begin() + static_cast<long>(threshold_), bytes.end());
    const CmdBatch b{frame_, batch_index_, Codec::kNone, static_cast<uint32_t>(threshold_), {}};
    std::vector<uint8_t> header;
    header.reserve(kReservedHeader);
    ByteWriter w(header);
    writeCmdBatchHeader(w, b);
    static_assert(kReservedHeader == kHeaderSize + 17, "the unchained CmdBatch header");
    std::copy(header.begin(), header.end(), buf.begin());
    buf.resize(kReservedHeader + threshold_);
    ++batch_index_;
    countBatch(threshold_, threshold_);
    sendBegin();
    sink_(std::move(buf));
    if (raw_.size() >= threshold_) {
      std::vector<uint8_t> rest;
      rest.swap(raw_);
      appendBytes(rest);
    }
  } else if (ok) {
    append(bytes, commands);
  }
  buf.clear();  // moved from, or left to be reused
  buf.resize(kReservedHeader);
  return ok;
}

void FrameWriter::appendBytes(std::span<const uint8_t> bytes) {
  if (!raw_.empty() && raw_.size() + bytes.size() > threshold_) {
    cutBatch(raw_);
    raw_.clear();
  }
  // Whole threshold-sized pieces of a big append go out straight from the caller's bytes.
  while (bytes.size() >= threshold_) {
    cutBatch(bytes.first(threshold_));
    bytes = bytes.subspan(threshold_);
  }
  raw_.insert(raw_.end(), bytes.begin(), bytes.end());
}

bool FrameWriter::endFrame() {
  if (!in_frame_) return false;
  if (!begin_sent_ && options_.small_frame_bytes > 0 && raw_.size() <= options_.small_frame_bytes) {
    // Nothing went out yet and little is pending: the whole frame in one message.
    SmallFrame sf;
    sf.begin = std::move(begin_);
    sf.command_count = commands_;
    const auto src = prepareBatch(sf.batch, raw_, false);
    if (raw_.empty()) sf.batch.codec = Codec::kNone;  // no commands: no codec, no payload
    msg_.clear();
    ByteWriter w(msg_);
    const size_t check_at = writeSmallFrameHeader(w, msg_, sf);
    const size_t header = msg_.size();
    if (!raw_.empty()) {
      finishBatch(sf.batch, src, check_at);
      ++batch_index_;
      countBatch(raw_.size(), msg_.size() - header);
      raw_.clear();
    }
    begin_sent_ = true;
    ++stats_.small_frames;
    sink_(std::move(msg_));
    msg_.clear();
    in_frame_ = false;
    ++stats_.frames;
    return true;
  }
  sendBegin();
  if (!raw_.empty()) {
    cutBatch(raw_);
    raw_.clear();
  }
  FrameEnd end{frame_, batch_index_, commands_, frame_raw_bytes_};
  sink_(encode(end));
  in_frame_ = false;
  ++stats_.frames;
  return true;
}

std::span<const uint8_t> FrameWriter::prepareBatch(CmdBatch& b, std::span<const uint8_t> raw,
                                                   bool allow_filters) {
  b.frame = frame_;
  b.batch_index = batch_index_;
  b.codec = codec_.codec;
  b.raw_length = static_cast<uint32_t>(raw.size());
  b.chained = chain_ && !raw.empty();
  if (b.chained) {
    if (fresh_pending_) {
      chain_->reset();
      chain_index_ = 0;
      fresh_pending_ = false;
      ++stats_.fresh_contexts;
    }
    b.chain_index = chain_index_++;
  }
  b.filters.clear();
  if (!options_.plan_filters || b.codec == Codec::kNone) return raw;
  // The planner sees every batch, also a SmallFrame's, which is never filtered: it may follow
  // state across batches (ImageFilterPlanner: records cut by a batch, the unpack state).
  ranges_.clear();
  options_.plan_filters(raw, ranges_);
  if (!allow_filters || ranges_.empty() || !checkFilterRanges(ranges_, raw.size(), nullptr))
    return raw;
  // The filtered copy: the bytes between the ranges as they are, each range transformed.
  filtered_.resize(raw.size());
  size_t done = 0;
  for (const auto& r : ranges_) {
    std::copy(raw.begin() + static_cast<long>(done), raw.begin() + r.offset,
              filtered_.begin() + static_cast<long>(done));
    filterRange(r, raw.data() + r.offset, filtered_.data() + r.offset, filter_scratch_);
    done = size_t{r.offset} + r.length;
    stats_.filtered_bytes += r.length;
  }
  std::copy(raw.begin() + static_cast<long>(done), raw.end(),
            filtered_.begin() + static_cast<long>(done));
  b.filters = ranges_;
  ++stats_.filtered_batches;
  return filtered_;
}

void FrameWriter::finishBatch(const CmdBatch& b, std::span<const uint8_t> src, size_t check_at) {
  if (b.chained) {
    chain_->compress(src, msg_);
    const auto checked = std::span<const uint8_t>(msg_).subspan(check_at + 4);
    ByteWriter(msg_).patchU32(check_at, payloadCheck(checked));
  } else {
    compress(codec_, src, msg_);
  }
}

void FrameWriter::cutBatch(std::span<const uint8_t> raw) {
  sendBegin();
  CmdBatch b;
  const auto src = prepareBatch(b, raw, true);
  // One message buffer for every batch: the sinks only read it (a sink that keeps it takes
  // it, and the next batch allocates again). `none` needs exactly header + raw bytes.
  msg_.clear();
  msg_.reserve(kHeaderSize + 25 + kFilterRangeBytes * b.filters.size() +
               (codec_.codec == Codec::kNone ? raw.size() : raw.size() / 2));
  ByteWriter w(msg_);
  const size_t check_at = writeCmdBatchHeader(w, b);
  const size_t header = msg_.size();
  finishBatch(b, src, check_at);
  ++batch_index_;
  countBatch(raw.size(), msg_.size() - header);
  sink_(std::move(msg_));
  msg_.clear();  // moved from, or left to be reused
}

void FrameWriter::countBatch(size_t raw, size_t payload) {
  frame_raw_bytes_ += raw;
  ++stats_.batches;
  stats_.raw_bytes += raw;
  stats_.payload_bytes += payload;
}

// ---- FrameReader ----

FrameReader::FrameReader(FrameSink on_frame, Options options)
    : on_frame_(std::move(on_frame)), options_(options) {}

uint32_t FrameReader::maxBatchBytes() const {
  return hello_ ? std::min(hello_->max_batch_bytes, kHardMaxBatchBytes) : kHardMaxBatchBytes;
}

bool FrameReader::fail(std::string what, std::string* error) {
  ++stats_.errors;
  setError(error, std::move(what));
  return false;
}

void FrameReader::discardFrame() {
  chain_.lose();  // a batch of it may be missing from the context
  if (!in_frame_) return;
  in_frame_ = false;
  discarding_ = frame_.begin.frame;
  ++stats_.frames_discarded;
  frame_.commands.clear();
}

bool FrameReader::failFrame(std::string what, std::string* error) {
  const uint64_t f = frame_.begin.frame;
  discardFrame();
  return fail("noglp: frame " + std::to_string(f) + ": " + what +
                  "; frame discarded, waiting for the next FrameBegin",
              error);
}

bool FrameReader::feed(std::span<const uint8_t> message, std::string* error) {
  ++stats_.messages;
  auto decoded = decode(message, &scratch_error_);
  if (!decoded) {
    if (in_frame_) return failFrame(scratch_error_, error);
    return fail(scratch_error_, error);
  }
  switch (typeOf(*decoded)) {
    case MessageType::kHello:
      return onHelloMsg(std::get<Hello>(*decoded), error);
    case MessageType::kFrameBegin:
      return onFrameBegin(std::move(std::get<FrameBegin>(*decoded)), error);
    case MessageType::kCmdBatch:
      return onCmdBatch(std::get<CmdBatch>(*decoded), error);
    case MessageType::kFrameEnd:
      return onFrameEnd(std::get<FrameEnd>(*decoded), error);
    case MessageType::kSmallFrame:
      return onSmallFrame(std::move(std::get<SmallFrame>(*decoded)), error);
    case MessageType::kReady:
    case MessageType::kControl:  // out-of-band only: never part of a frame
      ++stats_.ignored;
      return true;
    case MessageType::kBye: {
      const bool ok = in_frame_ ? failFrame("Bye before FrameEnd", error) : true;
      if (on_bye_) on_bye_(std::get<Bye>(*decoded));
      return ok;
    }
  }
  return fail("noglp: unexpected message type", error);
}

bool FrameReader::onHelloMsg(const Hello& h, std::string* error) {
  std::string why;
  if (h.protocol_version != kProtocolVersion) {
    why = "protocol version " + std::to_string(h.protocol_version) + " (this build speaks " +
          std::to_string(kProtocolVersion) + ")";
  } else if (!parseCodecSpec(h.codec, nullptr)) {
    why = "unknown codec \"" + h.codec + "\"";
  } else if (h.max_batch_bytes == 0 || h.max_batch_bytes > kHardMaxBatchBytes) {
    why = "max batch " + std::to_string(h.max_batch_bytes) + " bytes is not in 1.." +
          std::to_string(kHardMaxBatchBytes);
  }
  bool ok = true;
  if (in_frame_) {
    failFrame("Hello before FrameEnd", error);
    ok = false;
  }
  if (!why.empty()) {
    return fail("noglp: Hello from \"" + h.master_name + "\" rejected: " + why, error);
  }
  // A new session: frame numbers and compression contexts start afresh.
  hello_ = h;
  last_frame_.reset();
  discarding_.reset();
  chain_.lose();
  waiting_fresh_ = false;
  if (on_hello_) on_hello_(h);
  return ok;
}

bool FrameReader::onFrameBegin(FrameBegin&& b, std::string* error) {
  bool ok = true;
  if (in_frame_) {
    // Report the open frame, then resynchronise at this FrameBegin.
    failFrame("FrameBegin of frame " + std::to_string(b.frame) + " before FrameEnd", error);
    ok = false;
  }
  discarding_.reset();
  if (last_frame_ && b.frame <= *last_frame_) {
    discarding_ = b.frame;
    ++stats_.frames_discarded;
    return fail("noglp: frame " + std::to_string(b.frame) +
                    ": frame number not greater than the previous frame " +
                    std::to_string(*last_frame_) +
                    "; frame discarded, waiting for the next FrameBegin",
                error);
  }
  last_frame_ = b.frame;
  in_frame_ = true;
  frame_.begin = std::move(b);
  frame_.commands.clear();
  frame_.batch_count = frame_.command_count = 0;
  frame_.raw_bytes = 0;
  next_batch_ = 0;
  return ok;
}

bool FrameReader::onCmdBatch(const CmdBatch& b, std::string* error) {
  if (!in_frame_) {
    chain_.lose();
    if (discarding_ && *discarding_ == b.frame) {
      ++stats_.skipped;
      return true;
    }
    return fail("noglp: frame " + std::to_string(b.frame) + ": CmdBatch " +
                    std::to_string(b.batch_index) + " outside a frame (no FrameBegin); ignored",
                error);
  }
  const std::string at = "CmdBatch " + std::to_string(b.batch_index);
  if (b.frame != frame_.begin.frame) {
    return failFrame(at + " belongs to frame " + std::to_string(b.frame), error);
  }
  if (b.batch_index != next_batch_) {
    return failFrame(at + " out of order, expected batch " + std::to_string(next_batch_), error);
  }
  if (b.raw_length > maxBatchBytes()) {
    return failFrame(at + " raw length " + std::to_string(b.raw_length) +
                         " exceeds the max batch of " + std::to_string(maxBatchBytes()) + " bytes",
                     error);
  }
  if (frame_.commands.size() + b.raw_length > options_.max_frame_bytes) {
    return failFrame(at + " takes the frame past its limit of " +
                         std::to_string(options_.max_frame_bytes) + " raw bytes",
                     error);
  }
  const size_t start = frame_.commands.size();
  if (b.chained) return onChainedBatch(b, at, error);
  if (!decompress(b.codec, b.payload, b.raw_length, frame_.commands, &scratch_error_)) {
    return failFrame(at + ": " + scratch_error_, error);
  }
  if (!unfilter(b, start, at, error)) return false;
  ++next_batch_;
  return true;
}

bool FrameReader::unfilter(const CmdBatch& b, size_t at, const std::string& where,
                           std::string* error) {
  if (b.filters.empty()) return true;
  // decode() checked the ranges against raw_length, and the batch decompressed to exactly
  // raw_length bytes at `at`; checked again here, as this writes into the frame.
  if (frame_.commands.size() - at != b.raw_length ||
      !checkFilterRanges(b.filters, b.raw_length, &scratch_error_)) {
    return failFrame(where + ": " + scratch_error_, error);
  }
  for (const auto& r : b.filters)
    unfilterRange(r, frame_.commands.data() + at + r.offset, unfilter_scratch_);
  return true;
}

bool FrameReader::onChainedBatch(const CmdBatch& b, const std::string& at, std::string* error) {
  const bool fresh = b.chain_index == 0;
  const uint32_t check = batchCheck(b);
  if (check != b.check) {
    return failFrame(at + ": payload check " + std::to_string(check) + " is not the " +
                         std::to_string(b.check) + " sent (corrupted)",
                     error);
  }
  if (!fresh && (!chain_.inSync() || b.chain_index != next_chain_)) {
    // Joined mid-chain, or a batch of the chain was lost: this cannot be decoded, nor can
    // anything after it until the writer starts a fresh context (docs/noglp.md).
    const uint64_t f = frame_.begin.frame;
    const bool had_context = chain_.inSync();
    discardFrame();
    ++stats_.frames_unsynced;
    if (waiting_fresh_) return true;
    waiting_fresh_ = true;
    const std::string why =
        had_context ? " is batch " + std::to_string(b.chain_index) +
                          " of its compression context, this reader expected batch " +
                          std::to_string(next_chain_) + " (a batch was lost)"
                    : " continues a compression context that this reader does not have (it "
                      "joined mid-chain or lost a frame)";
    return fail("noglp: frame " + std::to_string(f) + ": " + at + why +
                    "; skipping frames until a batch that starts a fresh context",
                error);
  }
  const size_t start = frame_.commands.size();
  if (!chain_.decompress(b.codec, fresh, b.payload, b.raw_length, frame_.commands,
                         &scratch_error_)) {
    return failFrame(at + ": " + scratch_error_, error);
  }
  if (!unfilter(b, start, at, error)) return false;
  if (fresh) waiting_fresh_ = false;
  next_chain_ = b.chain_index + 1;
  ++next_batch_;
  return true;
}

bool FrameReader::onFrameEnd(const FrameEnd& e, std::string* error) {
  if (!in_frame_) {
    if (discarding_ && *discarding_ == e.frame) {
      ++stats_.skipped;
      discarding_.reset();
      return true;
    }
    return fail("noglp: frame " + std::to_string(e.frame) +
                    ": FrameEnd outside a frame (no FrameBegin); ignored",
                error);
  }
  if (e.frame != frame_.begin.frame) {
    return failFrame("FrameEnd belongs to frame " + std::to_string(e.frame), error);
  }
  if (e.batch_count != next_batch_) {
    return failFrame("FrameEnd says " + std::to_string(e.batch_count) + " batches, " +
                         std::to_string(next_batch_) + " arrived",
                     error);
  }
  if (e.raw_bytes != frame_.commands.size()) {
    return failFrame("FrameEnd says " + std::to_string(e.raw_bytes) + " raw bytes, batches held " +
                         std::to_string(frame_.commands.size()),
                     error);
  }
  in_frame_ = false;
  frame_.batch_count = e.batch_count;
  frame_.command_count = e.command_count;
  frame_.raw_bytes = e.raw_bytes;
  ++stats_.frames;
  if (on_frame_) on_frame_(std::move(frame_));
  frame_.commands.clear();
  return true;
}

bool FrameReader::onSmallFrame(SmallFrame&& s, std::string* error) {
  // The three messages it stands for, with their checks and their errors.
  const uint64_t frame = s.begin.frame;
  const uint32_t raw = s.batch.raw_length;
  bool ok = onFrameBegin(std::move(s.begin), error);
  if (!in_frame_) return ok;  // refused (an old frame number): nothing else of it is taken
  if (raw > 0 && !onCmdBatch(s.batch, error)) return false;
  if (!in_frame_) return ok;  // unsynced chain: skipped quietly (reported once)
  return onFrameEnd(FrameEnd{frame, raw > 0 ? 1u : 0u, s.command_count, raw}, error) && ok;
}

}  // namespace glcave::noglp
