// Validated transport settings of glcave: how FDP datagrams travel (multicast, broadcast or
// unicast), their size limits and the optional authentication key. Field reference with
// defaults, ranges and error messages: docs/config-net.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/wire.h"

namespace glcave {

// Limits that are not wire constants (those live in wire.h).
inline constexpr size_t kMaxMessageLimit = size_t{1} << 30;  // 1 GiB reassembly buffer
inline constexpr size_t kMinSocketBuffer = 4096;
inline constexpr size_t kMaxSocketBuffer = size_t{1} << 30;  // kernel doubles it into an int

struct NetConfig {
  enum class Mode { kMulticast, kBroadcast, kUnicast };
  Mode mode = Mode::kMulticast;
  // Destination of the group: an IPv4 multicast address (multicast mode) or a broadcast
  // address (broadcast mode). Unused in unicast mode.
  std::string group = "239.255.42.99";
  uint16_t port = 42999;
  // IPv4 address of the interface to send and join on ("0.0.0.0": the kernel's choice).
  std::string interface_addr = "127.0.0.1";
  int ttl = 1;           // multicast hops; 1 keeps datagrams on the local network
  bool loopback = true;  // IP_MULTICAST_LOOP: deliver to receivers on the sending host
  std::vector<std::string> unicast_peers;  // "a.b.c.d:port", unicast mode (needs one or more)
  size_t datagram_size = fdp::kDefaultDatagramSize;  // UDP payload bytes per datagram
  size_t max_message = size_t{64} << 20;             // largest FDP message (reassembly limit)
  size_t recv_buffer = size_t{8} << 20;              // SO_RCVBUF(FORCE) request
  size_t send_buffer = size_t{256} << 10;            // SO_SNDBUF(FORCE) request
  // Real-time priority (SCHED_FIFO 1..99) of a node's thread from its arrival at the swap
  // barrier to its swap, so it is woken at once when the barrier opens (0: never raised).
  int swap_priority = 0;
  std::string key_hex;       // empty = no authentication; else 64 hex characters (32-byte key)
  std::vector<uint8_t> key;  // filled by validateNetConfig from key_hex (empty or 32 bytes)
};

// Checks every field; on success fills `key` and returns "". Otherwise returns one line
// naming the field, what is wrong and what is allowed, e.g.
// "net.port: 0 out of range 1..65535". The config is not modified on failure.
std::string validateNetConfig(NetConfig& config);

const char* modeName(NetConfig::Mode mode);  // "multicast", "broadcast", "unicast"
std::optional<NetConfig::Mode> parseMode(std::string_view name);

// Strict dotted-quad IPv4 ("a.b.c.d", each part 0..255, no leading zeros); the address in
// host byte order.
std::optional<uint32_t> parseIpv4(std::string_view text);
std::string formatIpv4(uint32_t addr_host);
// "a.b.c.d:port" with port 0..65535; address in host byte order.
struct HostPort {
  uint32_t addr_host = 0;
  uint16_t port = 0;
};
std::optional<HostPort> parseHostPort(std::string_view text);

}  // namespace glcave
