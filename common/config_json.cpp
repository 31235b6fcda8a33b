#include "common/config_json.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

namespace glcave {

namespace {

using json = nlohmann::ordered_json;

constexpr const char* kKnownKeys[] = {
    "mode",          "group",       "port",        "interface",   "ttl", "loopback",      "peers",
    "datagram_size", "max_message", "recv_buffer", "send_buffer", "key", "swap_priority",
};

std::string knownKeyList() {
  std::string out;
  for (const char* k : kKnownKeys) {
    if (!out.empty()) out += ", ";
    out += k;
  }
  return out;
}

// "a string", "an integer", ... for the JSON value actually found.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_float:
      return "the number " + v.dump();
    default:
      return "the integer " + v.dump();
  }
}

// Reads the fields of one net object; the first problem wins.
class FieldReader {
 public:
  explicit FieldReader(NetConfig& c) : c_(c) {}

  std::string read(const json& obj) {
    for (const auto& [key, value] : obj.items()) {
      std::string e = readKey(key, value);
      if (!e.empty()) return e;
    }
    return "";
  }

 private:
  std::string readKey(const std::string& key, const json& v) {
    const std::string field = "net." + key;
    auto typeError = [&](const char* want) {
      return field + ": expected " + want + ", got " + describe(v);
    };
    // Integers: JSON integers only (1400.0 is refused); range-checked here where the
    // destination type could not hold the value, else by validateNetConfig.
    auto integer = [&](int64_t lo, uint64_t hi, uint64_t& out) -> std::string {
      if (!v.is_number_integer()) return typeError("an integer");
      if (v.is_number_unsigned()) {
        out = v.get<uint64_t>();
        if (out > hi)
          return field + ": " + v.dump() + " out of range " + std::to_string(lo) + ".." +
                 std::to_string(hi);
        return "";
      }
      int64_t s = v.get<int64_t>();
      if (s < 0 && lo >= 0) {
        if (lo == 0 && hi == std::numeric_limits<uint64_t>::max()) {
          return field + ": " + v.dump() + " is negative (need a non-negative integer)";
        }
        return field + ": " + v.dump() + " out of range " + std::to_string(lo) + ".." +
               std::to_string(hi);
      }
      out = static_cast<uint64_t>(s);
      if (out > hi)
        return field + ": " + v.dump() + " out of range " + std::to_string(lo) + ".." +
               std::to_string(hi);
      return "";
    };
    constexpr uint64_t kAny = std::numeric_limits<uint64_t>::max();
    uint64_t n = 0;
    std::string e;
    if (key == "mode") {
      if (!v.is_string()) return typeError("a string (multicast, broadcast or unicast)");
      auto m = parseMode(v.get<std::string>());
      if (!m) {
        return field + ": '" + v.get<std::string>() +
               "' is not one of multicast, broadcast, unicast";
      }
      c_.mode = *m;
    } else if (key == "group") {
      if (!v.is_string()) return typeError("a string (an IPv4 address)");
      c_.group = v.get<std::string>();
    } else if (key == "interface") {
      if (!v.is_string()) return typeError("a string (an IPv4 address)");
      c_.interface_addr = v.get<std::string>();
    } else if (key == "key") {
      if (!v.is_string()) return typeError("a string (64 hex characters)");
      c_.key_hex = v.get<std::string>();
    } else if (key == "port") {
      if (!(e = integer(1, 65535, n)).empty()) return e;
      c_.port = static_cast<uint16_t>(n);
    } else if (key == "ttl") {
      if (!(e = integer(0, 255, n)).empty()) return e;
      c_.ttl = static_cast<int>(n);
    } else if (key == "swap_priority") {
      if (!(e = integer(0, 99, n)).empty()) return e;
      c_.swap_priority = static_cast<int>(n);
    } else if (key == "loopback") {
      if (!v.is_boolean()) return typeError("a boolean");
      c_.loopback = v.get<bool>();
    } else if (key == "peers") {
      if (!v.is_array()) return typeError("an array of \"a.b.c.d:port\" strings");
      std::vector<std::string> peers;
      for (size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string()) {
          return field + "[" + std::to_string(i) + "]: expected a string, got " + describe(v[i]);
        }
        peers.push_back(v[i].get<std::string>());
      }
      c_.unicast_peers = std::move(peers);
    } else if (key == "datagram_size" || key == "max_message" || key == "recv_buffer" ||
               key == "send_buffer") {
      if (!(e = integer(0, kAny, n)).empty()) return e;
      size_t& dst = key == "datagram_size" ? c_.datagram_size
                    : key == "max_message" ? c_.max_message
                    : key == "recv_buffer" ? c_.recv_buffer
                                           : c_.send_buffer;
      dst = static_cast<size_t>(n);
    } else {
      return field + ": unknown key (known: " + knownKeyList() + ")";
    }
    return "";
  }

  NetConfig& c_;
};

// "source:line:column: message" from nlohmann's parse error (byte = 1-based position of the
// last character read).
std::string syntaxError(std::string_view text, std::string_view source,
                        const json::parse_error& pe) {
  size_t idx = pe.byte == 0 ? 0 : pe.byte - 1;
  if (idx > text.size()) idx = text.size();
  size_t line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < idx; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  size_t column = idx - line_start + 1;
  std::string what = pe.what();
  size_t p = what.find("parse error");
  if (p != std::string::npos) {
    size_t colon = what.find(": ", p);
    if (colon != std::string::npos) what = what.substr(colon + 2);
  }
  return std::string(source) + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
         what;
}

}  // namespace

std::optional<NetConfig> parseNetConfigJson(std::string_view text, std::string_view source_name,
                                            std::string* error) {
  auto fail = [&](const std::string& msg) -> std::optional<NetConfig> {
    if (error) *error = msg;
    return std::nullopt;
  };
  const std::string src(source_name);

  // nlohmann keeps the last of duplicate keys silently; the callback notices them.
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) {
      open_objects.emplace_back();
    } else if (ev == json::parse_event_t::object_end) {
      if (!open_objects.empty()) open_objects.pop_back();
    } else if (ev == json::parse_event_t::key && !open_objects.empty()) {
      const std::string& k = parsed.get_ref<const std::string&>();
      if (!open_objects.back().insert(k).second && duplicate.empty()) duplicate = k;
    }
    return true;
  };

  json doc;
  try {
    doc = json::parse(text.begin(), text.end(), cb, /*allow_exceptions=*/true,
                      /*ignore_comments=*/true);
  } catch (const json::parse_error& pe) {
    return fail(syntaxError(text, src, pe));
  }
  if (!duplicate.empty()) return fail(src + ": key '" + duplicate + "' appears twice");
  if (!doc.is_object()) {
    return fail(src + ": expected a JSON object at the top level, got " + describe(doc));
  }
  const json* net = &doc;
  if (auto it = doc.find("net"); it != doc.end()) {
    if (!it->is_object()) return fail(src + ": net: expected an object, got " + describe(*it));
    net = &*it;
  }

  NetConfig config;
  std::string e = FieldReader(config).read(*net);
  if (e.empty()) e = validateNetConfig(config);
  if (!e.empty()) return fail(src + ": " + e);
  return config;
}

std::optional<NetConfig> loadNetConfigFile(const std::string& path, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    int e = errno;
    if (error) {
      *error = path + ": cannot open the net config file: " +
               (e != 0 ? std::strerror(e) : "unknown error");
    }
    return std::nullopt;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    if (error) *error = path + ": cannot read the net config file";
    return std::nullopt;
  }
  return parseNetConfigJson(ss.str(), path, error);
}

}  // namespace glcave
