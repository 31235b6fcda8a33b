#include "common/swap_spread.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>

namespace glcave {

std::optional<SwapSpread> swapSpread(const std::vector<std::string>& logs, std::string* error,
                                     size_t field) {
  if (field == 0) {
    if (error) *error = "field 0 is the frame number, not a time";
    return std::nullopt;
  }
  if (logs.size() < 2) {
    if (error) *error = "need two or more swap logs";
    return std::nullopt;
  }
  std::map<uint64_t, std::vector<int64_t>> by_frame;
  for (const auto& path : logs) {
    std::ifstream in(path);
    if (!in) {
      if (error) *error = path + ": cannot read the swap log";
      return std::nullopt;
    }
    std::string line;
    while (std::getline(in, line)) {
      // A last line with no newline was cut off (the node was killed mid-write): its time
      // may have lost digits, so it is not counted.
      if (in.eof()) break;
      std::istringstream fields(line);
      uint64_t f;
      int64_t t = 0;
      std::string skip;
      if (!(fields >> f)) continue;
      bool ok = true;
      for (size_t k = 1; k < field && ok; ++k) ok = static_cast<bool>(fields >> skip);
      if (ok && fields >> t) by_frame[f].push_back(t);
    }
  }
  std::vector<double> spread;
  for (auto& [f, ts] : by_frame) {
    if (ts.size() != logs.size()) continue;
    auto [lo, hi] = std::minmax_element(ts.begin(), ts.end());
    spread.push_back(double(*hi - *lo) / 1000);
  }
  if (spread.empty()) {
    if (error) *error = "no frame was swapped by every node";
    return std::nullopt;
  }
  std::sort(spread.begin(), spread.end());
  SwapSpread s;
  s.frames = spread.size();
  s.nodes = logs.size();
  s.median_ms = spread[spread.size() / 2];
  s.p99_ms = spread[spread.size() * 99 / 100];
  s.max_ms = spread.back();
  return s;
}

}  // namespace glcave
