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
