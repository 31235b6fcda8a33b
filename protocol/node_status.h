// Node status datagrams: what each slave reports to the operator's console a few times a
// second (docs/protocol.md "Node status", docs/console.md). One UDP datagram per message,
// sent to the console's address (unicast or a multicast group); never part of the FDP
// stream, so a console that is absent or slow costs the CAVE nothing.
//
// Two message types share one header: Status (the node's figures) and ThumbPart (one
// fragment of a small RGB picture of the wall, sent about once a second).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace glcave::status {

inline constexpr uint32_t kMagic = 0x53'4E'43'47;  // "GCNS" on the wire
inline constexpr uint8_t kVersion = 1;
inline constexpr size_t kMaxName = 64;         // node and wall names
inline constexpr size_t kMaxError = 256;       // last error text
inline constexpr size_t kMaxSwaps = 16;        // swap times per Status
inline constexpr int kMaxThumbSide = 128;      // thumbnail width and height limit
inline constexpr size_t kMaxThumbPart = 1200;  // pixel bytes per ThumbPart (fits 1400 B)
inline constexpr size_t kMaxThumbParts = 64;
inline constexpr size_t kMaxDatagram = 1400;  // every encoded message fits one of these

// Header flags (version 1 readers before them ignored the flags field): bit 0 says a
// Status carries a SenderFigures section after its error text.
inline constexpr uint16_t kFlagSender = 1;
inline constexpr size_t kSenderBytes = 72;  // the section's fixed size on the wire

enum class Type : uint8_t { kStatus = 1, kThumbPart = 2 };
enum class State : uint8_t { kStarting = 0, kWaiting = 1, kRunning = 2, kEnded = 3, kFailed = 4 };
const char* stateName(State s);

// Who sent a message. `boot` is drawn at random when the process starts, so the console can
// tell a restarted node from a late datagram of the old one.
struct Origin {
  std::string node;  // 1..kMaxName bytes, printable ASCII
  std::string wall;  // 0..kMaxName bytes, printable ASCII
  uint32_t boot = 0;
  uint32_t seq = 0;  // per sender, +1 per message of either type
  friend bool operator==(const Origin&, const Origin&) = default;
};

struct Swap {
  uint64_t frame = 0;
  int64_t wall_clock_us = 0;  // CLOCK_REALTIME of the swap (comparable across synced hosts)
  friend bool operator==(const Swap&, const Swap&) = default;
};

// A tracked body other than the head, from the last frame's FrameBegin (noglp.h TrackedPose).
struct TrackedBody {
  uint8_t body = 0;                              // 1 left hand, 2 right hand, others by number
  std::array<float, 3> position{0, 0, 0};        // metres, tracker space
  std::array<float, 4> orientation{0, 0, 0, 1};  // x, y, z, w
  friend bool operator==(const TrackedBody&, const TrackedBody&) = default;
};
inline constexpr size_t kMaxTracked = 8;

// The FDP sender's own counters (fdp::SenderStats and its socket's), reported by the master
// (the shim) about once a second: what the console cannot hear on the group now that repairs
// asked by one receiver go to it alone and NACKs to the sender alone (docs/protocol.md).
struct SenderFigures {
  uint64_t retransmits = 0;      // repairs sent, to one receiver or the group
  uint64_t unicast_repairs = 0;  // of which to the one receiver that asked (<= retransmits)
  uint64_t nacks_received = 0;   // NACK datagrams the receivers sent
  uint64_t nacked_seqs = 0;      // sequence numbers they asked for
  uint64_t members_dead = 0;     // receivers declared dead (silent, stalled or dropped)
  uint64_t window_stalls = 0;    // polls that had data but no credit
  uint64_t bytes_sent = 0;       // every datagram's bytes on the wire (first sends and repairs)
  uint64_t datagrams_sent = 0;   // every datagram on the wire
  uint16_t receivers = 0;        // live receivers now
  uint16_t reserved = 0;         // 0 on the wire
  uint32_t srtt_us = 0;          // smoothed round trip to the receivers (0: no sample yet)
  uint64_t groupRepairs() const { return retransmits - unicast_repairs; }
  friend bool operator==(const SenderFigures&, const SenderFigures&) = default;
};

struct Status {
  Origin origin;
  State state = State::kStarting;
  uint8_t eye = 0;             // 0 centre, 1 left, 2 right
  uint16_t interval_ms = 0;    // the sender's report period
  uint32_t pid = 0;            // process id on its host
  uint64_t frames = 0;         // frames replayed
  uint64_t last_frame = 0;     // the master's number of the last frame replayed
  int64_t last_swap_us = 0;    // CLOCK_REALTIME of that frame's swap (0: none yet)
  uint64_t frames_failed = 0;  // frames that did not replay cleanly
  uint64_t decode_errors = 0;  // NOGLP violations
  float fps = 0;               // over the last period
  float bytes_per_s = 0;       // datagram bytes received per second, last period
  float codec_ratio = 0;       // raw command bytes / message bytes since start (0: unknown)
  uint64_t nacks_sent = 0;     // NACK datagrams sent
  uint64_t repairs = 0;        // sequence numbers asked for again (nacked)
  uint64_t lost = 0;           // messages the sender could not repair
  float barrier_wait_ms = 0;   // mean wait at the swap barrier per frame, last period
  float barrier_max_ms = 0;    // longest wait, last period
  std::array<float, 3> head_position{0, 0, 0};        // metres, tracker space (last frame)
  std::array<float, 4> head_orientation{0, 0, 0, 1};  // x, y, z, w
  // Up to kMaxSwaps recent swaps of frames whose number is a multiple of the sender's
  // stride (a power of two, larger at high frame rates), so that nodes reporting at
  // different moments still report the same frames.
  std::vector<Swap> swaps;
  std::string last_error;  // 0..kMaxError bytes, UTF-8 not checked (shown as text)
  // The hands (0..kMaxTracked); on the wire only when there is one.
  std::vector<TrackedBody> tracked;
  // The master's sender figures (header flag kFlagSender); slaves send none.
  std::optional<SenderFigures> sender;
  friend bool operator==(const Status&, const Status&) = default;
};

struct ThumbPart {
  Origin origin;
  uint32_t image = 0;          // +1 per thumbnail of this sender
  uint64_t frame = 0;          // the master's frame number it shows
  uint16_t width = 0;          // 1..kMaxThumbSide
  uint16_t height = 0;         // 1..kMaxThumbSide
  uint16_t index = 0;          // < count
  uint16_t count = 0;          // 1..kMaxThumbParts
  uint32_t offset = 0;         // of these bytes in the image's width*height*3 RGB bytes
  std::vector<uint8_t> bytes;  // 1..kMaxThumbPart bytes, offset + size <= width*height*3
  friend bool operator==(const ThumbPart&, const ThumbPart&) = default;
};

std::vector<uint8_t> encode(const Status& s);
std::vector<uint8_t> encode(const ThumbPart& t);

// Decoded message: exactly one of the two is set.
struct Message {
  std::optional<Status> status;
  std::optional<ThumbPart> thumb;
};

// Checks every field and length; on failure nullopt and one line in *error naming the field
// and the byte offset ("node status: byte 8: node name of 70 bytes (max 64)").
std::optional<Message> decode(std::span<const uint8_t> datagram, std::string* error);

// Splits an RGB image (width*height*3 bytes) into ThumbParts of at most kMaxThumbPart bytes.
std::vector<ThumbPart> splitThumbnail(const Origin& origin, uint32_t image, uint64_t frame,
                                      int width, int height, std::span<const uint8_t> rgb);

// Collects the parts of one sender's thumbnails; a part of a newer image drops an incomplete
// older one. Returns the complete image when its last part arrives.
class ThumbAssembler {
 public:
  struct Picture {
    uint32_t image = 0;
    uint64_t frame = 0;
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
  };
  std::optional<Picture> add(const ThumbPart& part);

 private:
  Picture cur_;
  uint16_t count_ = 0;
  std::vector<bool> got_;
  size_t have_ = 0;
  bool active_ = false;
  bool any_done_ = false;
  uint32_t last_done_ = 0;
};

}  // namespace glcave::status
