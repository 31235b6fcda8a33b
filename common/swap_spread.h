// The swap lock's quality: per frame, the spread (latest minus earliest) of the swap times
// the nodes logged ("frame microseconds ..." lines, one file per node), over the frames that
// every node logged. A last line without its newline (a node killed mid-write) is skipped.
// `field` picks the time: 1 (the second field, what every swap log has) is the release from
// the barrier; glcave-slave's and the shim's logs have more (docs/performance.md "Swap
// barrier"), 5 is when the swap call returned. Lines without that field are skipped.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace glcave {

struct SwapSpread {
  size_t frames = 0;  // frames every node swapped
  size_t nodes = 0;
  double median_ms = 0, p99_ms = 0, max_ms = 0;
};

// Nullopt with *error for an unreadable file, fewer than two files or no common frame.
std::optional<SwapSpread> swapSpread(const std::vector<std::string>& logs, std::string* error,
                                     size_t field = 1);

}  // namespace glcave
