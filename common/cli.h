// Minimal command-line option parsing shared by glcave's tools: "--name value" and
// "--flag" options, with one-line errors naming the option.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "protocol/net_config.h"

namespace glcave {

class Args {
 public:
  // `flags` take no value; every other "--x" takes one. Unknown options are errors.
  Args(int argc, char** argv, int first, const std::set<std::string>& valued,
       const std::set<std::string>& flags);
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string str(const std::string& name, const std::string& def = "") const;
  // Integers accept k/M/G suffixes (powers of 1024). Sets error() on a bad value.
  uint64_t size(const std::string& name, uint64_t def);
  double number(const std::string& name, double def);
  std::vector<std::string> list(const std::string& name) const;  // comma separated

 private:
  std::map<std::string, std::string> values_;
  std::string error_;
};

// Options every FDP tool understands: --config FILE (JSON, see docs/config-net.md) or
// --mode, --group, --port, --interface, --ttl, --peers, --datagram-size, --max-message,
// --key, --swap-priority. Returns nullopt with a one-line *error naming the option or field.
extern const std::set<std::string> kNetOptions;
std::optional<NetConfig> netConfigFromArgs(Args& args, std::string* error);

}  // namespace glcave
