// NOGLP: the messages that carry GL command frames from the master to the walls, each one
// FDP message (FDP gives ordered, exactly-once delivery of byte messages). The one definition
// of every field; byte diagrams and rules: docs/noglp.md. All fields little-endian.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "protocol/codec.h"
#include "protocol/codec_chain.h"
#include "protocol/codec_filter.h"

namespace glcave::noglp {

inline constexpr uint32_t kMagic = 0x314C474E;   // "NGL1" in little-endian byte order
inline constexpr uint8_t kVersion = 1;           // message header version
inline constexpr uint32_t kProtocolVersion = 1;  // session protocol version in Hello
inline constexpr size_t kHeaderSize = 8;         // magic, version, type, reserved
// No CmdBatch may carry more raw bytes than this, whatever Hello says.
inline constexpr uint32_t kHardMaxBatchBytes = 64u << 20;
inline constexpr size_t kDefaultBatchThreshold = size_t{1} << 20;
// FrameWriter's default limit for a SmallFrame's raw command bytes.
inline constexpr size_t kDefaultSmallFrameBytes = 16384;
// Strings (str16) are cut to this many bytes when encoded.
inline constexpr size_t kMaxStringBytes = 65535;

enum class MessageType : uint8_t {
  kHello = 1,
  kFrameBegin = 2,
  kCmdBatch = 3,
  kFrameEnd = 4,
  kReady = 5,
  kBye = 6,
  kControl = 7,
  kSmallFrame = 8,
};

// "Hello", "FrameBegin", ...; "unknown" for other values.
std::string_view typeName(MessageType type);

// Session configuration, sent by the master first (and again to late joiners).
struct Hello {
  uint32_t protocol_version = kProtocolVersion;
  std::string codec;  // codecName() of the session CodecSpec, e.g. "zstd:3"
  uint32_t max_batch_bytes = static_cast<uint32_t>(kDefaultBatchThreshold);
  uint32_t flags = 0;  // no flags are defined yet; senders write 0
  std::string master_name;
  friend bool operator==(const Hello&, const Hello&) = default;
};

struct HeadPose {
  std::array<float, 3> position{0, 0, 0};        // metres, tracker space
  std::array<float, 4> orientation{0, 0, 0, 1};  // unit quaternion x, y, z, w
  friend bool operator==(const HeadPose&, const HeadPose&) = default;
};

// The application's own camera, where the shim could capture it.
struct AppCamera {
  std::array<float, 16> view{};        // column-major
  std::array<float, 16> projection{};  // column-major
  friend bool operator==(const AppCamera&, const AppCamera&) = default;
};

// A tracked body other than the head (docs/noglp.md "Tracked bodies").
enum class Body : uint8_t { kLeftHand = 1, kRightHand = 2 };
inline constexpr size_t kMaxTracked = 8;
struct TrackedPose {
  uint8_t body = 0;  // Body, or another non-zero id (shown as "body N")
  HeadPose pose;
  friend bool operator==(const TrackedPose&, const TrackedPose&) = default;
};
// "left hand", "right hand", "body N".
std::string bodyName(uint8_t body);

// The operator's stereo switch, carried in every FrameBegin so all walls change mode at the
// same frame (docs/noglp.md "Stereo override"). kConfigured: each wall's own mode.
enum class StereoOverride : uint8_t {
  kConfigured = 0,
  kMono = 1,
  kSideBySide = 2,
  kTopBottom = 3,
  kAnaglyph = 4,
};
inline constexpr uint8_t kMaxStereoOverride = 4;

struct FrameBegin {
  uint64_t frame = 0;
  int64_t master_time_us = 0;
  HeadPose head;
  std::optional<AppCamera> camera;
  // The other tracked poses of this frame (hands), at most kMaxTracked; on the wire only
  // when there is one, so a FrameBegin without them is byte for byte the older message.
  std::vector<TrackedPose> tracked;
  // The operator's stereo switch (StereoOverride); on the wire only when not kConfigured.
  StereoOverride stereo = StereoOverride::kConfigured;
  friend bool operator==(const FrameBegin&, const FrameBegin&) = default;
};

// The codec byte of a chained CmdBatch has this bit set (docs/noglp.md "Chained batches").
inline constexpr uint8_t kChainedBit = 0x80;
// ... and this bit when it carries filter ranges (docs/noglp.md "Filtered batches").
inline constexpr uint8_t kFilteredBit = 0x40;
// FrameWriter's default: a fresh compression context at least every 60 frames and every
// second of master time.
inline constexpr uint32_t kDefaultChainFrames = 60;
inline constexpr int64_t kDefaultChainMicros = 1'000'000;

struct CmdBatch {
  uint64_t frame = 0;
  uint32_t batch_index = 0;  // 0, 1, 2, ... within the frame
  Codec codec = Codec::kNone;
  uint32_t raw_length = 0;       // bytes after decompression
  std::vector<uint8_t> payload;  // compressed bytes
  // Chained (lz4, zlib, zstd only): the payload continues the compression context of the
  // chain's previous batch, across frames. Unchained batches decode on their own.
  // chain_index: 0 starts a fresh context, n is the n-th batch after the one that did.
  // check: CRC-32 of the payload (payloadCheck).
  // A chained batch with filters: the check covers the filter table and the payload.
  bool chained = false;
  uint32_t chain_index = 0;
  uint32_t check = 0;
  // Filtered (lz4, zlib, zstd only): these ranges of the raw bytes were pre-filtered before
  // compression and are unfiltered after it (protocol/codec_filter.h). Empty: not filtered.
  std::vector<FilterRange> filters{};
  friend bool operator==(const CmdBatch&, const CmdBatch&) = default;
};

struct FrameEnd {
  uint64_t frame = 0;
  uint32_t batch_count = 0;
  uint32_t command_count = 0;
  uint64_t raw_bytes = 0;  // sum of the batches' raw lengths
  friend bool operator==(const FrameEnd&, const FrameEnd&) = default;
};

// Swap barrier: "node has arrived at `frame`" (sent unreliably, see swap_barrier.h).
struct Ready {
  std::string node;
  uint64_t frame = 0;
  friend bool operator==(const Ready&, const Ready&) = default;
};

struct Bye {
  std::string reason;
  friend bool operator==(const Bye&, const Bye&) = default;
};

// The operator's console to the master (or to one wall), as an FDP out-of-band datagram on
// the group: never in the stream. docs/noglp.md "Control" and docs/console.md.
struct Control {
  enum class Kind : uint8_t {
    kState = 1,    // to the master: the whole run control (pause, head offset, stereo)
    kRestart = 2,  // to the wall `node` whose process has boot id `boot`: start again
  };
  Kind kind = Kind::kState;
  // The newest frame the sender heard of, and its own counter (one per message, increasing):
  // the receiver refuses what is stale or seen before (protocol/control_gate.h).
  uint64_t seen_frame = 0;
  uint32_t counter = 0;
  std::string from;  // who sent it, for the logs
  // kState
  bool paused = false;
  std::array<float, 4> head_offset{0, 0, 0, 0};  // dx, dy, dz (metres), yaw (degrees)
  StereoOverride stereo = StereoOverride::kConfigured;
  // kRestart
  std::string node;
  uint32_t boot = 0;
  friend bool operator==(const Control&, const Control&) = default;
};

// A whole small frame in one message (docs/noglp.md "SmallFrame"): its FrameBegin, at most
// one batch (batch 0, unfiltered) and its FrameEnd's counts, so it costs one FDP datagram.
// batch.raw_length 0: a frame without commands (then codec none and no payload).
struct SmallFrame {
  FrameBegin begin;
  uint32_t command_count = 0;
  CmdBatch batch;  // frame = begin.frame, batch_index 0 (neither is on the wire)
  friend bool operator==(const SmallFrame&, const SmallFrame&) = default;
};

using Message =
    std::variant<Hello, FrameBegin, CmdBatch, FrameEnd, Ready, Bye, Control, SmallFrame>;

MessageType typeOf(const Message& message);

// Encodes one message (header + body).
std::vector<uint8_t> encode(const Message& message);
// Appends the encoding of `message` to `out`.
void encodeTo(const Message& message, std::vector<uint8_t>& out);

// Decodes one message. Checks every length, the magic, the version, the type, has_camera
// (0 or 1), the codec id, that floats are finite and that no bytes are left over. On failure
// returns nullopt and sets *error (if given) to one line naming the message type, the field
// and the byte offset, e.g. "noglp: FrameBegin: truncated at offset 40 (field
// head.orientation)".
std::optional<Message> decode(std::span<const uint8_t> bytes, std::string* error);

// Master side: cuts a frame's command bytes into compressed CmdBatch messages as they are
// recorded, so a huge upload streams while the frame is still being recorded.
class FrameWriter {
 public:
  using Sink = std::function<void(std::vector<uint8_t>&&)>;
  struct Options {
    // A batch carries at most this many raw bytes (clamped to 1..kHardMaxBatchBytes); it is
    // also the max batch announced in Hello.
    size_t batch_threshold = kDefaultBatchThreshold;
    // Chained batches (docs/noglp.md "Chained batches"): with lz4, zlib or zstd each batch
    // continues the compression context of the batch before it, across frames. A fresh context
    // starts at the first batch, and at the first batch of a frame once chain_frames frames or
    // chain_us of master time (FrameBegin::master_time_us) have passed since the last fresh
    // one, or restartChain() was called. chain_frames 0: every batch is compressed on its own.
    uint32_t chain_frames = kDefaultChainFrames;
    int64_t chain_us = kDefaultChainMicros;
    // A frame whose commands are at most this many raw bytes and were not cut into a batch
    // before endFrame() goes out as one SmallFrame message instead of FrameBegin, CmdBatch
    // and FrameEnd (docs/noglp.md "SmallFrame"). 0: always the three messages.
    size_t small_frame_bytes = kDefaultSmallFrameBytes;
    // With lz4, zlib or zstd: picks the ranges of a batch's raw bytes to pre-filter before
    // compression (e.g. ImageFilterPlanner); unset or none picked: the batch is not filtered.
    // Called for every batch in stream order, a SmallFrame's too (its picks are dropped).
    std::function<void(std::span<const uint8_t>, std::vector<FilterRange>&)> plan_filters{};
  };
  struct Stats {
    uint64_t frames = 0;
    uint64_t batches = 0;
    uint64_t fresh_contexts = 0;  // chained batches that started a fresh context
    uint64_t raw_bytes = 0;
    uint64_t payload_bytes = 0;  // compressed CmdBatch payloads
    uint64_t small_frames = 0;   // frames sent as one SmallFrame
    uint64_t filtered_batches = 0;
    uint64_t filtered_bytes = 0;  // raw bytes inside filter ranges
  };

  FrameWriter(CodecSpec codec, Sink sink) : FrameWriter(codec, std::move(sink), Options{}) {}
  FrameWriter(CodecSpec codec, Sink sink, Options options);

  // The session's Hello (codec name, max batch = threshold).
  Hello hello(std::string master_name, uint32_t flags = 0) const;
  void writeHello(std::string master_name, uint32_t flags = 0);
  void writeBye(std::string reason);

  // Starts a frame and emits FrameBegin. False (nothing emitted) when a frame is open or the
  // frame number is not greater than the previous frame's.
  bool beginFrame(const FrameBegin& begin);
  // Adds the bytes of `commands` recorded commands. A batch is cut before it would pass the
  // threshold, so batches end between appends; one append larger than the threshold is
  // split into threshold-sized batches. False outside a frame.
  bool append(std::span<const uint8_t> bytes, uint32_t commands);
  // The bytes an appendReserved() caller keeps free at the front of its buffer: the header of
  // an unchained CmdBatch.
  static constexpr size_t kReservedHeader = 25;
  // append(span(buf).subspan(kReservedHeader), commands) for a caller that records into
  // `buf` after kReservedHeader bytes it keeps free. With the codec none, a batch that
  // starts at the front of buf's bytes goes out from buf's own storage, its header written
  // into the free bytes, so bulk bytes are not copied a second time. buf comes back holding
  // kReservedHeader bytes (contents unspecified), in its storage unless the sink kept that.
  // False outside a frame (the bytes are dropped then too) or if buf is shorter.
  bool appendReserved(std::vector<uint8_t>& buf, uint32_t commands);
  // Emits the last batch (if any bytes are pending) and FrameEnd. False outside a frame.
  bool endFrame();

  // The next frame's first batch starts a fresh compression context: a slave that applies a
  // state snapshot cut at the end of this frame joins the stream at the next one.
  void restartChain() { restart_chain_ = true; }

  bool inFrame() const { return in_frame_; }
  bool chained() const { return chain_ != nullptr; }
  size_t batchThreshold() const { return threshold_; }
  const Stats& stats() const { return stats_; }

 private:
  void appendBytes(std::span<const uint8_t> bytes);
  void sendBegin();
  // Fills b's codec, chain and filter fields for `raw`; returns the bytes to compress (raw,
  // or the filtered copy).
  std::span<const uint8_t> prepareBatch(CmdBatch& b, std::span<const uint8_t> raw,
                                        bool allow_filters);
  // Appends the compressed `src` to msg_ (holding the header) and patches the chained check
  // (at check_at, over everything after it).
  void finishBatch(const CmdBatch& b, std::span<const uint8_t> src, size_t check_at);
  void cutBatch(std::span<const uint8_t> raw);
  void countBatch(size_t raw, size_t payload);

  CodecSpec codec_;
  Sink sink_;
  size_t threshold_;
  Options options_;
  std::unique_ptr<ChainCompressor> chain_;  // null: unchained batches
  bool restart_chain_ = true;               // at the next beginFrame
  bool fresh_pending_ = false;              // the next batch starts a fresh context
  uint32_t chain_index_ = 0;                // of the next chained batch
  uint32_t chain_frame_count_ = 0;          // frames begun since the last fresh context
  int64_t chain_start_us_ = 0;
  std::vector<uint8_t> msg_;  // the batch message, reused when the sink leaves it
  FrameBegin begin_;          // the open frame's, sent with its first batch or as SmallFrame
  bool begin_sent_ = true;
  std::vector<FilterRange> ranges_;
  std::vector<uint8_t> filtered_;  // the raw bytes with ranges_ filtered
  std::vector<uint8_t> filter_scratch_;
  bool in_frame_ = false;
  bool any_frame_ = false;
  uint64_t frame_ = 0;
  uint32_t batch_index_ = 0;
  uint32_t commands_ = 0;
  uint64_t frame_raw_bytes_ = 0;
  std::vector<uint8_t> raw_;
  Stats stats_;
};

// Slave side: checks the message sequence Hello? (FrameBegin CmdBatch* FrameEnd)*,
// decompresses, and hands out each complete frame at its FrameEnd. A violation discards the
// frame in progress, reports one line, and the reader resynchronises at the next FrameBegin.
class FrameReader {
 public:
  struct Frame {
    FrameBegin begin;
    std::vector<uint8_t> commands;  // the batches' raw bytes, concatenated
    uint32_t batch_count = 0;
    uint32_t command_count = 0;  // as FrameEnd says (batches do not carry counts)
    uint64_t raw_bytes = 0;
  };
  using FrameSink = std::function<void(Frame&&)>;
  struct Options {
    // A frame whose raw bytes pass this is discarded (bounds memory on bad input).
    uint64_t max_frame_bytes = uint64_t{1} << 30;
  };
  struct Stats {
    uint64_t messages = 0;
    uint64_t frames = 0;            // delivered
    uint64_t frames_discarded = 0;  // by a violation
    uint64_t errors = 0;            // violations reported
    uint64_t skipped = 0;           // messages of a discarded frame, dropped silently
    uint64_t ignored = 0;           // Ready messages (they belong to the barrier)
    // Frames skipped because a batch continued a compression context this reader does not
    // have (it joined mid-chain or lost a frame), until a batch that starts a fresh one.
    uint64_t frames_unsynced = 0;
  };

  explicit FrameReader(FrameSink on_frame) : FrameReader(std::move(on_frame), Options{}) {}
  FrameReader(FrameSink on_frame, Options options);

  void onHello(std::function<void(const Hello&)> f) { on_hello_ = std::move(f); }
  void onBye(std::function<void(const Bye&)> f) { on_bye_ = std::move(f); }

  // Feeds one FDP message. Returns false on a violation and sets *error (if given) to one
  // line naming the frame and what was wrong.
  bool feed(std::span<const uint8_t> message, std::string* error);

  // The accepted Hello of this session, if any.
  const std::optional<Hello>& hello() const { return hello_; }
  bool inFrame() const { return in_frame_; }
  // Batches may carry at most this many raw bytes now.
  uint32_t maxBatchBytes() const;
  const Stats& stats() const { return stats_; }

 private:
  bool fail(std::string what, std::string* error);
  bool failFrame(std::string what, std::string* error);
  void discardFrame();
  bool onHelloMsg(const Hello& h, std::string* error);
  bool onFrameBegin(FrameBegin&& b, std::string* error);
  bool onCmdBatch(const CmdBatch& b, std::string* error);
  bool onChainedBatch(const CmdBatch& b, const std::string& at, std::string* error);
  bool onFrameEnd(const FrameEnd& e, std::string* error);
  bool onSmallFrame(SmallFrame&& s, std::string* error);
  bool unfilter(const CmdBatch& b, size_t at, const std::string& where, std::string* error);

  FrameSink on_frame_;
  std::function<void(const Hello&)> on_hello_;
  std::function<void(const Bye&)> on_bye_;
  Options options_;
  std::optional<Hello> hello_;
  bool in_frame_ = false;
  std::optional<uint64_t> last_frame_;  // the last FrameBegin's frame number
  std::optional<uint64_t> discarding_;  // skip this frame's batches/FrameEnd silently
  Frame frame_;
  uint32_t next_batch_ = 0;
  ChainDecompressor chain_;
  uint32_t next_chain_ = 0;     // the chain index the next continuing batch must have
  bool waiting_fresh_ = false;  // out of sync, already reported: skipping quietly
  std::string scratch_error_;
  std::vector<uint8_t> unfilter_scratch_;
  Stats stats_;
};

}  // namespace glcave::noglp
