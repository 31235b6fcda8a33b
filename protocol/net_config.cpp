#include "protocol/net_config.h"

#include <algorithm>
#include <bit>
#include <charconv>

namespace glcave {

namespace {

// Parses a decimal without sign or leading zeros into [0, max].
std::optional<uint32_t> parseDecimal(std::string_view s, uint32_t max) {
  if (s.empty() || s.size() > 5 || (s.size() > 1 && s[0] == '0')) return std::nullopt;
  uint32_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v > max) return std::nullopt;
  return v;
}

bool isMulticast(uint32_t a) {
  return (a >> 28) == 0xE;
}  // 224.0.0.0/4

// 255.255.255.255, or a unicast-range address whose host part is all ones for some prefix
// of /8../30 (at least the two lowest bits set): the broadcast address of a subnet.
bool isBroadcastCapable(uint32_t a) {
  if (a == 0xFFFFFFFFu) return true;
  uint32_t first = a >> 24;
  if (first == 0 || first >= 224) return false;
  return std::countr_one(a) >= 2;
}

std::string hexError(const std::string& key_hex, std::vector<uint8_t>& out) {
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < key_hex.size(); ++i) {
    if (nibble(key_hex[i]) < 0) {
      return "net.key: not hexadecimal at character " + std::to_string(i + 1) + " (use 0-9, a-f)";
    }
  }
  if (key_hex.size() != 2 * fdp::kKeySize) {
    return "net.key: " + std::to_string(key_hex.size()) + " hex characters, need " +
           std::to_string(2 * fdp::kKeySize) + " (a " + std::to_string(fdp::kKeySize) +
           "-byte key)";
  }
  out.clear();
  for (size_t i = 0; i < key_hex.size(); i += 2) {
    out.push_back(static_cast<uint8_t>(nibble(key_hex[i]) * 16 + nibble(key_hex[i + 1])));
  }
  return "";
}

std::string rangeError(const char* field, size_t v, size_t lo, size_t hi) {
  return std::string("net.") + field + ": " + std::to_string(v) + " out of range " +
         std::to_string(lo) + ".." + std::to_string(hi);
}

}  // namespace

const char* modeName(NetConfig::Mode mode) {
  switch (mode) {
    case NetConfig::Mode::kMulticast:
      return "multicast";
    case NetConfig::Mode::kBroadcast:
      return "broadcast";
    case NetConfig::Mode::kUnicast:
      return "unicast";
  }
  return "?";
}

std::optional<NetConfig::Mode> parseMode(std::string_view name) {
  if (name == "multicast") return NetConfig::Mode::kMulticast;
  if (name == "broadcast") return NetConfig::Mode::kBroadcast;
  if (name == "unicast") return NetConfig::Mode::kUnicast;
  return std::nullopt;
}

std::optional<uint32_t> parseIpv4(std::string_view text) {
  uint32_t addr = 0;
  for (int part = 0; part < 4; ++part) {
    size_t dot = text.find('.');
    bool last = part == 3;
    if (last != (dot == std::string_view::npos)) return std::nullopt;
    std::string_view digits = last ? text : text.substr(0, dot);
    if (digits.size() > 3) return std::nullopt;
    auto v = parseDecimal(digits, 255);
    if (!v) return std::nullopt;
    addr = (addr << 8) | *v;
    if (!last) text.remove_prefix(dot + 1);
  }
  return addr;
}

std::string formatIpv4(uint32_t a) {
  return std::to_string(a >> 24) + "." + std::to_string((a >> 16) & 0xFF) + "." +
         std::to_string((a >> 8) & 0xFF) + "." + std::to_string(a & 0xFF);
}

std::optional<HostPort> parseHostPort(std::string_view text) {
  size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) return std::nullopt;
  auto addr = parseIpv4(text.substr(0, colon));
  auto port = parseDecimal(text.substr(colon + 1), 65535);
  if (!addr || !port) return std::nullopt;
  return HostPort{*addr, static_cast<uint16_t>(*port)};
}

std::string validateNetConfig(NetConfig& c) {
  using Mode = NetConfig::Mode;
  if (c.mode != Mode::kMulticast && c.mode != Mode::kBroadcast && c.mode != Mode::kUnicast) {
    return "net.mode: unknown mode " + std::to_string(static_cast<int>(c.mode)) +
           " (use multicast, broadcast or unicast)";
  }
  if (c.mode != Mode::kUnicast) {
    auto g = parseIpv4(c.group);
    if (!g) {
      return "net.group: '" + c.group + "' is not an IPv4 address (a.b.c.d)";
    }
    if (c.mode == Mode::kMulticast && !isMulticast(*g)) {
      return "net.group: " + c.group + " is not an IPv4 multicast address (224.0.0.0/4)";
    }
    if (c.mode == Mode::kBroadcast && !isBroadcastCapable(*g)) {
      return "net.group: " + c.group +
             " is not a broadcast address (255.255.255.255 or a subnet broadcast such as "
             "127.255.255.255)";
    }
  }
  if (c.port == 0) return rangeError("port", 0, 1, 65535);
  auto ifa = parseIpv4(c.interface_addr);
  if (!ifa) {
    return "net.interface: '" + c.interface_addr +
           "' is not an IPv4 address (a.b.c.d of the interface to send and join on)";
  }
  if (isMulticast(*ifa) || *ifa >= 0xF0000000u) {
    return "net.interface: " + c.interface_addr +
           " is not a unicast interface address (e.g. 127.0.0.1, or 0.0.0.0 for any)";
  }
  if (c.ttl < 0 || c.ttl > 255) {
    return "net.ttl: " + std::to_string(c.ttl) + " out of range 0..255";
  }
  if (c.swap_priority < 0 || c.swap_priority > 99) {
    return "net.swap_priority: " + std::to_string(c.swap_priority) +
           " out of range 0..99 (0: off; else SCHED_FIFO at that priority)";
  }
  std::vector<HostPort> seen;
  for (size_t i = 0; i < c.unicast_peers.size(); ++i) {
    std::string field = "net.peers[" + std::to_string(i) + "]: ";
    auto hp = parseHostPort(c.unicast_peers[i]);
    if (!hp) {
      return field + "'" + c.unicast_peers[i] +
             "' is not host:port with an IPv4 host (e.g. 127.0.0.1:42999)";
    }
    if (hp->port == 0) return field + c.unicast_peers[i] + " has port 0, need 1..65535";
    if (hp->addr_host == 0 || isMulticast(hp->addr_host) || hp->addr_host >= 0xF0000000u) {
      return field + c.unicast_peers[i] + " is not a unicast host address";
    }
    bool dup = std::any_of(seen.begin(), seen.end(), [&](const HostPort& s) {
      return s.addr_host == hp->addr_host && s.port == hp->port;
    });
    if (dup) return field + c.unicast_peers[i] + " is listed twice";
    seen.push_back(*hp);
  }
  if (c.mode == Mode::kUnicast && c.unicast_peers.empty()) {
    return "net.peers: unicast mode needs at least one peer (\"a.b.c.d:port\")";
  }
  if (c.datagram_size < fdp::kMinDatagramSize) {
    return "net.datagram_size: " + std::to_string(c.datagram_size) + " below " +
           std::to_string(fdp::kMinDatagramSize) + " (FDP header + trailer need " +
           std::to_string(fdp::kMaxOverhead) + ")";
  }
  if (c.datagram_size > fdp::kMaxDatagramSize) {
    return "net.datagram_size: " + std::to_string(c.datagram_size) + " above " +
           std::to_string(fdp::kMaxDatagramSize) + " (the largest UDP payload over IPv4)";
  }
  if (c.max_message < 1 || c.max_message > kMaxMessageLimit) {
    return rangeError("max_message", c.max_message, 1, kMaxMessageLimit);
  }
  if (c.recv_buffer < kMinSocketBuffer || c.recv_buffer > kMaxSocketBuffer) {
    return rangeError("recv_buffer", c.recv_buffer, kMinSocketBuffer, kMaxSocketBuffer);
  }
  if (c.send_buffer < kMinSocketBuffer || c.send_buffer > kMaxSocketBuffer) {
    return rangeError("send_buffer", c.send_buffer, kMinSocketBuffer, kMaxSocketBuffer);
  }
  std::vector<uint8_t> key;
  if (!c.key_hex.empty()) {
    std::string err = hexError(c.key_hex, key);
    if (!err.empty()) return err;
  }
  c.key = std::move(key);
  return "";
}

}  // namespace glcave
