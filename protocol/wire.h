// FDP datagram wire format: the one definition of every field on the wire.
// Byte diagrams and versioning rules: docs/protocol.md. All fields little-endian.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace glcave::fdp {

inline constexpr uint32_t kMagic = 0x31504446;  // "FDP1" in little-endian byte order
inline constexpr uint8_t kVersion = 1;

// Common header of every datagram (32 bytes), then a type-specific body, then a trailer:
// CRC32C (4 bytes) without a key, a 16-byte keyed BLAKE2b MAC with one.
inline constexpr size_t kHeaderSize = 32;
inline constexpr size_t kCrcSize = 4;
inline constexpr size_t kMacSize = 16;
inline constexpr size_t kKeySize = 32;
// DATA body before the payload: seq, msg id, fragment index, fragment count.
inline constexpr size_t kDataBodySize = 16;
// The most bytes a DATA datagram spends outside its payload.
inline constexpr size_t kMaxOverhead = kHeaderSize + kDataBodySize + kMacSize;
// Smallest and largest configurable datagram size (UDP payload bytes).
inline constexpr size_t kMinDatagramSize = 128;
inline constexpr size_t kMaxDatagramSize = 65507;  // 65535 - 8 (UDP) - 20 (IPv4)
inline constexpr size_t kDefaultDatagramSize = 1400;

enum class Type : uint8_t {
  kData = 1,       // sender -> group: one fragment of a message
  kAck = 2,        // receiver -> sender: cumulative ack + credit
  kNack = 3,       // receiver -> group: missing sequence ranges
  kHeartbeat = 4,  // sender -> group: next sequence number, liveness, ack request
  kJoin = 5,       // receiver -> group: announce with node name
  kWelcome = 6,    // sender -> group: admit a receiver, its first sequence number
  kLeave = 7,      // either way: orderly goodbye
  kOob = 8,        // anyone -> group: unreliable small message (swap barrier Ready)
};

}  // namespace glcave::fdp

namespace glcave::fdp {

// Header flag bits.
inline constexpr uint16_t kFlagAuth = 1 << 0;        // trailer is a keyed MAC, not a CRC32C
inline constexpr uint16_t kFlagRetransmit = 1 << 1;  // DATA sent again to repair a loss
inline constexpr uint16_t kFlagAckRequest = 1 << 2;  // HEARTBEAT: receivers should ACK now

using Key = std::array<uint8_t, kKeySize>;

struct Header {
  Type type = Type::kData;
  uint16_t flags = 0;
  uint32_t session = 0;  // random per master run; 0 in a JOIN (the joiner does not know it)
  uint32_t source = 0;   // node id of whoever sent this datagram (random per process)
  uint64_t packet = 0;   // per-source transmission counter: strictly increasing, anti-replay
  uint32_t dest = 0;     // node id this datagram is for (ACK, WELCOME), 0 = everyone
};

struct DataBody {
  uint32_t seq = 0;         // stream sequence number (serial arithmetic, wraps)
  uint32_t msg_id = 0;      // message number (wraps)
  uint32_t frag_index = 0;  // 0 .. frag_count-1
  uint32_t frag_count = 1;
  std::span<const uint8_t> payload;
};
struct AckBody {
  uint32_t next_expected = 0;  // every seq before this was received
  uint32_t limit = 0;          // the receiver buffers any seq before this (credit window)
};
struct SeqRange {
  uint32_t first = 0;
  uint16_t count = 0;
};
struct NackBody {
  std::vector<SeqRange> ranges;
};
struct HeartbeatBody {
  uint32_t next_seq = 0;  // first seq not yet sent
  uint32_t oldest = 0;    // oldest seq the sender can still repair
};
struct JoinBody {
  uint32_t window_bytes = 0;  // informational: the receiver's buffer (credit comes by ACK)
  std::string name;
};
struct WelcomeBody {
  uint32_t start_seq = 0;  // first seq this receiver gets (a message boundary)
  uint32_t datagram_size = 0;
  uint32_t max_message = 0;
  std::string name;
};
struct LeaveBody {
  std::string reason;
};
struct OobBody {
  std::span<const uint8_t> payload;
};

// Why a datagram was rejected.
enum class ParseError : uint8_t {
  kNone = 0,
  kTooShort,
  kBadMagic,
  kBadVersion,
  kBadType,
  kBadLength,
  kBadCrc,
  kBadMac,
  kAuthMissing,     // a key is configured but the datagram has a CRC trailer
  kAuthUnexpected,  // no key configured but the datagram claims a MAC
  kBadBody,
};
const char* parseErrorName(ParseError e);
// A MAC that does not match, or a datagram whose authentication does not fit the key setting.
inline bool isAuthFailure(ParseError e) {
  return e == ParseError::kBadMac || e == ParseError::kAuthMissing ||
         e == ParseError::kAuthUnexpected;
}

// A decoded datagram. Spans point into the buffer given to parse().
struct Datagram {
  Header header;
  DataBody data;
  AckBody ack;
  NackBody nack;
  HeartbeatBody heartbeat;
  JoinBody join;
  WelcomeBody welcome;
  LeaveBody leave;
  OobBody oob;
};

// Checks magic, version, length and trailer (CRC32C, or the MAC when key is set), then
// decodes the body of its type. On failure returns nullopt and sets *error; *offset (if
// given) is the byte offset of the bad field.
std::optional<Datagram> parse(std::span<const uint8_t> bytes, const Key* key, ParseError* error,
                              size_t* offset = nullptr);
// The same checks, decoding into `out` (reused by the state machines: no Datagram with its
// strings and vectors is built per datagram). True on success; then out.header and the body
// of out.header.type are set, the other bodies keep whatever they held. False as parse().
bool parseInto(std::span<const uint8_t> bytes, const Key* key, Datagram& out, ParseError* error,
               size_t* offset = nullptr);

// Size of the trailer for the given key setting.
inline size_t trailerSize(const Key* key) {
  return key ? kMacSize : kCrcSize;
}
// Payload bytes a DATA datagram of datagram_size carries.
inline size_t dataPayloadSize(size_t datagram_size, const Key* key) {
  return datagram_size - kHeaderSize - kDataBodySize - trailerSize(key);
}

// Encoding. Each function appends one sealed datagram (header + body + trailer) to out.
// header.flags' kFlagAuth bit is set from key.
// With compute_trailer false the trailer is left zero, for a datagram that restamp() will
// seal before it is sent (saves computing the CRC or MAC twice).
void encodeData(Header h, const DataBody& b, const Key* key, std::vector<uint8_t>& out,
                bool compute_trailer = true);
void encodeAck(Header h, const AckBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeNack(Header h, const NackBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeHeartbeat(Header h, const HeartbeatBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeJoin(Header h, const JoinBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeWelcome(Header h, const WelcomeBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeLeave(Header h, const LeaveBody& b, const Key* key, std::vector<uint8_t>& out);
void encodeOob(Header h, const OobBody& b, const Key* key, std::vector<uint8_t>& out);

// Re-stamps a sealed datagram for another transmission: new packet number and extra flags,
// trailer recomputed. Used for retransmissions without re-encoding the payload.
void restamp(std::span<uint8_t> datagram, uint64_t packet, uint16_t add_flags, const Key* key);

// Most ranges one NACK carries (fits the smallest datagram size).
inline constexpr size_t kMaxNackRanges = 10;

// CRC32C (Castagnoli), hardware accelerated: the fastest implementation the CPU has.
uint32_t crc32c(std::span<const uint8_t> bytes, uint32_t crc = 0);
// One implementation by name, for tests and benchmarks: the portable slicing-by-8 tables;
// SSE4.2 (three crc32 chains over fixed lanes, joined by table lookups); SSE4.2 + PCLMULQDQ
// (lanes of any length joined by carry-less multiplies); AVX-512 VPCLMULQDQ folding of
// 256 bytes per step (buffers of 256 bytes or more; shorter ones take the previous one).
// An implementation the CPU lacks falls back to the portable one.
enum class CrcImpl { kPortable, kSse42, kSse42Clmul, kAvx512Fold };
bool crc32cAvailable(CrcImpl impl);
uint32_t crc32cWith(CrcImpl impl, std::span<const uint8_t> bytes, uint32_t crc = 0);

// Serial-number arithmetic on 32-bit sequence numbers (RFC 1982).
inline bool seqLess(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b) < 0;
}
inline bool seqLessEq(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b) <= 0;
}
inline int32_t seqDiff(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b);
}

// Sliding anti-replay window over a source's packet numbers (1024 wide): accepts each
// packet number once, rejects numbers older than the window.
class ReplayWindow {
 public:
  // True (and records it) if packet was not seen before and is not too old.
  bool accept(uint64_t packet);
  // Treats every packet number up to and including `packet` as already seen (a receiver
  // admitted at that point has no business with anything older).
  void startAt(uint64_t packet);

 private:
  static constexpr uint64_t kBits = 1024;
  uint64_t highest_ = 0;
  bool any_ = false;
  std::array<uint64_t, kBits / 64> seen_{};
};

}  // namespace glcave::fdp
