// Reads the transport settings (protocol/net_config.h) from JSON: an object with the keys of
// docs/config-net.md, either the whole document or under a top-level "net" key.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "protocol/net_config.h"

namespace glcave {

// Parses `text` and validates the result (validateNetConfig). On failure returns nullopt
// and sets *error (if given) to one line starting with `source_name`:
//   "cave.json:3:14: syntax error while parsing value - ..."   (JSON syntax)
//   "cave.json: net.ttl: expected an integer, got string"       (types)
//   "cave.json: net.speed: unknown key (known: mode, group, ...)"
//   "cave.json: net.group: 10.1.2.3 is not an IPv4 multicast address (224.0.0.0/4)"
// When the document has a top-level "net" key its value is read and the other top-level
// keys (other sections of a CAVE config) are left alone; otherwise the whole document is
// the net object. Comments (// and /* */) are allowed. Keys absent keep their defaults.
std::optional<NetConfig> parseNetConfigJson(std::string_view text, std::string_view source_name,
                                            std::string* error);

// Reads the file at `path` and parses it as above (source name = path).
std::optional<NetConfig> loadNetConfigFile(const std::string& path, std::string* error);

}  // namespace glcave
