// Types shared by the FDP sender and receiver state machines.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace glcave::fdp {

// Time in microseconds on a monotonic clock chosen by the caller. The state machines never
// read a clock themselves (DESIGN principle 5), so tests drive them with simulated time.
using Micros = int64_t;

// Where an outgoing datagram goes. kGroup: the multicast group (or every peer in unicast
// mode). kSender: back to the session's sender only (the endpoint knows its address).
// kMember (sender only): to the one receiver whose node id is the datagram's header `dest`
// (a repair only it asked for); the endpoint sends it to the group instead where it does
// not know that receiver's address or another receiver shares it.
enum class Route : uint8_t { kGroup, kSender, kMember };

// Byte offsets in a datagram's header (docs/protocol.md, "Datagram header") that the state
// machines and endpoints read without parsing: the type, the source node id and the
// destination.
inline constexpr size_t kHeaderTypeOffset = 5;
inline constexpr size_t kHeaderSourceOffset = 12;
inline constexpr size_t kHeaderDestOffset = 24;

// Receives each datagram a state machine emits; the span is valid only during the call.
using Emit = std::function<void(Route, std::span<const uint8_t>)>;

struct Event {
  enum class Kind : uint8_t {
    kMemberJoined,   // sender: a receiver joined (name)
    kMemberDead,     // sender: a receiver went silent or stalled past its timeout (name)
    kMemberLeft,     // sender: a receiver said goodbye (name)
    kWelcomed,       // receiver: admitted to a session
    kSenderLost,     // receiver: nothing heard from the sender past its timeout
    kSenderBack,     // receiver: the sender was heard again after kSenderLost
    kDataLost,       // receiver: a gap the sender can no longer repair (messages lost)
    kProtocolError,  // either: a well-formed datagram that breaks the protocol's rules
    kOob,            // either: an out-of-band datagram (payload in `payload`)
    kNewSession,     // receiver: its sender was lost and another session's sender took over
  };
  Kind kind;
  std::string name;  // node name where one applies
  std::string text;  // one line for a log
  std::vector<uint8_t> payload;
  uint32_t source = 0;
};

}  // namespace glcave::fdp
