// Shared pieces of the transport benchmarks (tcp_bench, norm_bench, fdp_bench): the payload
// every sender generates (the same mix glcave-fdp sends: deterministic filler, mixed sizes,
// a check over the stream chosen with --verify blake2b|crc32c|none, common/bulk_stream.h),
// command-line flags, clocks, CPU time and percentiles.
// Benchmarks only: nothing here is part of the product.
#pragma once

#include <sodium.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "common/bulk_stream.h"

namespace bench {

using namespace glcave::bulk;  // kEndIndex, putU64, getU64, Source, Sink, Verify

inline int64_t nowMicros() {
  // steady_clock is CLOCK_MONOTONIC on Linux: one clock for every network namespace of the
  // host, so a sender's timestamp can be compared with a receiver's.
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// User + system CPU seconds of this process so far.
inline double cpuSeconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto sec = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) / 1e6; };
  return sec(ru.ru_utime) + sec(ru.ru_stime);
}

// "--name value" flags; sizes accept K, M, G suffixes (powers of two).
class Flags {
 public:
  Flags(int argc, char** argv, int first) {
    for (int i = first; i + 1 < argc; i += 2) {
      if (std::strncmp(argv[i], "--", 2) != 0)
        bad("expected --flag, got '" + std::string(argv[i]) + "'");
      values_[argv[i] + 2] = argv[i + 1];
    }
    if ((argc - first) % 2 != 0) bad(std::string("flag ") + argv[argc - 1] + " needs a value");
  }
  std::string str(const std::string& k, const std::string& def) const {
    auto it = values_.find(k);
    return it == values_.end() ? def : it->second;
  }
  uint64_t size(const std::string& k, uint64_t def) const {
    auto it = values_.find(k);
    if (it == values_.end()) return def;
    char* end = nullptr;
    uint64_t v = std::strtoull(it->second.c_str(), &end, 10);
    switch (*end) {
      case 'K':
        v <<= 10;
        break;
      case 'M':
        v <<= 20;
        break;
      case 'G':
        v <<= 30;
        break;
      case '\0':
        break;
      default:
        bad("--" + k + ": '" + it->second + "' is not a size");
    }
    return v;
  }
  double real(const std::string& k, double def) const {
    auto it = values_.find(k);
    return it == values_.end() ? def : std::strtod(it->second.c_str(), nullptr);
  }
  // --verify blake2b (default) | crc32c | none: the bulk stream's end-to-end check.
  Verify verify() const {
    Verify v = Verify::kBlake2b;
    std::string s = str("verify", "blake2b");
    if (!parseVerify(s, &v)) bad("--verify '" + s + "': expected blake2b, crc32c or none");
    return v;
  }
  [[noreturn]] static void bad(const std::string& what) {
    std::fprintf(stderr, "bench: %s\n", what.c_str());
    std::exit(2);
  }

 private:
  std::map<std::string, std::string> values_;
};

// Latency stream: message k is [u64 k][u64 send time, steady µs][filler]; end as above
// without a hash (index ~0, count).
inline void latencyMessage(std::vector<uint8_t>& m, size_t size, uint64_t index) {
  m.assign(std::max<size_t>(size, 16), 0);
  putU64(m.data(), index);
  putU64(m.data() + 8, static_cast<uint64_t>(nowMicros()));
}

class LatencySink {
 public:
  // Returns true at the end message.
  bool add(std::span<const uint8_t> m) {
    int64_t now = nowMicros();
    if (m.size() < 16) return ++errors_, false;
    uint64_t index = getU64(m.data());
    if (index == kEndIndex) {
      want_count_ = getU64(m.data() + 8);
      return true;
    }
    if (index != count_) ++errors_;
    ++count_;
    samples_.push_back(now - static_cast<int64_t>(getU64(m.data() + 8)));
    return false;
  }
  bool complete() const { return errors_ == 0 && want_count_ == count_; }
  uint64_t messages() const { return count_; }
  // Percentile p (0..100) in microseconds.
  int64_t percentile(double p) {
    if (samples_.empty()) return -1;
    std::sort(samples_.begin(), samples_.end());
    size_t k = static_cast<size_t>(p / 100.0 * double(samples_.size() - 1) + 0.5);
    return samples_[std::min(k, samples_.size() - 1)];
  }
  void print(const char* who, const std::string& name) {
    std::printf(
        "%s name=%s messages=%llu complete=%d p50_us=%lld p90_us=%lld p99_us=%lld max_us=%lld\n",
        who, name.c_str(), (unsigned long long)count_, complete() ? 1 : 0,
        (long long)percentile(50), (long long)percentile(90), (long long)percentile(99),
        (long long)percentile(100));
  }

 private:
  std::vector<int64_t> samples_;
  uint64_t count_ = 0, errors_ = 0, want_count_ = ~0ull;
};

// Sleeps until steady time `t_us`.
inline void sleepUntil(int64_t t_us) {
  int64_t d = t_us - nowMicros();
  if (d > 0) {
    timespec ts{static_cast<time_t>(d / 1000000), static_cast<long>(d % 1000000) * 1000};
    nanosleep(&ts, nullptr);
  }
}

}  // namespace bench
