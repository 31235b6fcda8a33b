#include "common/cli.h"

#include <cstdlib>

#include "common/config_json.h"

namespace glcave {

Args::Args(int argc, char** argv, int first, const std::set<std::string>& valued,
           const std::set<std::string>& flags) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      error_ = "unexpected argument '" + a + "'";
      return;
    }
    std::string name = a.substr(2);
    if (flags.count(name)) {
      values_[name] = "1";
    } else if (valued.count(name)) {
      if (i + 1 >= argc) {
        error_ = "option --" + name + " needs a value";
        return;
      }
      values_[name] = argv[++i];
    } else {
      error_ = "unknown option --" + name;
      return;
    }
  }
}

std::string Args::str(const std::string& name, const std::string& def) const {
  auto it = values_.find(name);
  return it == values_.end() ? def : it->second;
}

uint64_t Args::size(const std::string& name, uint64_t def) {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  const std::string& v = it->second;
  char* end = nullptr;
  unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  uint64_t mult = 1;
  if (end && *end) {
    std::string suffix = end;
    if (suffix == "k" || suffix == "K")
      mult = 1ull << 10;
    else if (suffix == "M")
      mult = 1ull << 20;
    else if (suffix == "G")
      mult = 1ull << 30;
    else
      mult = 0;
  }
  if (end == v.c_str() || mult == 0 || v[0] == '-') {
    if (error_.empty())
      error_ = "option --" + name + ": '" + v + "' is not a size (e.g. 1400, 64k, 16M, 1G)";
    return def;
  }
  return n * mult;
}

double Args::number(const std::string& name, double def) {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  char* end = nullptr;
  double d = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end) {
    if (error_.empty()) error_ = "option --" + name + ": '" + it->second + "' is not a number";
    return def;
  }
  return d;
}

std::vector<std::string> Args::list(const std::string& name) const {
  std::vector<std::string> out;
  std::string v = str(name);
  size_t start = 0;
  while (start < v.size()) {
    size_t comma = v.find(',', start);
    if (comma == std::string::npos) comma = v.size();
    if (comma > start) out.push_back(v.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

const std::set<std::string> kNetOptions = {"config",      "mode", "group",        "port",
                                           "interface",   "ttl",  "peers",        "datagram-size",
                                           "max-message", "key",  "swap-priority"};

std::optional<NetConfig> netConfigFromArgs(Args& args, std::string* error) {
  NetConfig c;
  if (args.has("config")) {
    auto loaded = loadNetConfigFile(args.str("config"), error);
    if (!loaded) return std::nullopt;
    c = *loaded;
  }
  if (args.has("mode")) {
    auto m = parseMode(args.str("mode"));
    if (!m) {
      *error = "option --mode: '" + args.str("mode") + "' is not multicast, broadcast or unicast";
      return std::nullopt;
    }
    c.mode = *m;
  }
  if (args.has("group")) c.group = args.str("group");
  if (args.has("interface")) c.interface_addr = args.str("interface");
  if (args.has("peers")) c.unicast_peers = args.list("peers");
  if (args.has("key")) c.key_hex = args.str("key");
  uint64_t port = args.size("port", c.port);
  if (port > 65535) {
    *error = "option --port: " + std::to_string(port) + " out of range 1..65535";
    return std::nullopt;
  }
  c.port = static_cast<uint16_t>(port);
  c.ttl = static_cast<int>(args.size("ttl", static_cast<uint64_t>(c.ttl)));
  c.datagram_size = args.size("datagram-size", c.datagram_size);
  c.max_message = args.size("max-message", c.max_message);
  c.swap_priority =
      static_cast<int>(args.size("swap-priority", static_cast<uint64_t>(c.swap_priority)));
  if (!args.ok()) {
    *error = args.error();
    return std::nullopt;
  }
  if (std::string e = validateNetConfig(c); !e.empty()) {
    *error = e;
    return std::nullopt;
  }
  return c;
}

}  // namespace glcave
