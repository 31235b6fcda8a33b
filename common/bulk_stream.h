// The bulk test stream of glcave-fdp and the transport benchmarks: message k is
// [u64 k][filler] with sizes mixed from 1 byte to a maximum, then an end message
// [u64 ~0][u64 count][u64 payload bytes][check name ':' digest], so each receiver proves it
// got the stream. The check (Verify) is chosen on both ends:
//   blake2b  BLAKE2b-256 over every message, length-prefixed (the default; the tests use it)
//   crc32c   CRC32C over the same bytes (protocol/wire.h's hardware one, ~20x cheaper)
//   none     message order (the index prefix), count and payload bytes only
// The filler is a slice of one pseudo-random pattern made once per stream, at an offset that
// changes from message to message, stamped every 512 bytes with (message, position): making
// a message is a copy, the same for every transport, and a fragment reordered, duplicated or
// put in another message still changes the check.
// Test and benchmark use only.
#pragma once

#include <sodium.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "protocol/wire.h"

namespace glcave::bulk {

inline constexpr uint64_t kEndIndex = ~0ull;

enum class Verify { kBlake2b, kCrc32c, kNone };

inline const char* verifyName(Verify v) {
  switch (v) {
    case Verify::kCrc32c:
      return "crc32c";
    case Verify::kNone:
      return "none";
    default:
      return "blake2b";
  }
}
// Parses a --verify value; false for anything but blake2b, crc32c, none.
inline bool parseVerify(const std::string& s, Verify* v) {
  for (Verify c : {Verify::kBlake2b, Verify::kCrc32c, Verify::kNone})
    if (s == verifyName(c)) return *v = c, true;
  return false;
}

// xorshift64* filler.
inline void fill(uint8_t* p, size_t n, uint64_t seed) {
  uint64_t x = seed | 1;
  for (size_t k = 0; k < n; k += 8) {
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    uint64_t v = x * 0x2545F4914F6CDD1Dull;
    std::memcpy(p + k, &v, std::min<size_t>(8, n - k));
  }
}

// Mixed message sizes, 1 byte .. max_size, weighted towards small and towards huge.
inline size_t messageSize(std::mt19937_64& g, size_t max_size) {
  switch (g() % 6) {
    case 0:
      return 1 + g() % 16;
    case 1:
      return 1 + g() % 1500;
    case 2:
      return 1 + g() % 65536;
    case 3:
      return 1 + g() % (1 << 20);
    case 4:
      return 1 + g() % max_size;
    default:
      return max_size;
  }
}

inline void putU64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
inline uint64_t getU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}

// The running check over a stream of messages (each length-prefixed, so message boundaries
// count too).
class StreamCheck {
 public:
  explicit StreamCheck(Verify v) : v_(v) {
    if (v_ == Verify::kBlake2b) crypto_generichash_init(&st_, nullptr, 0, 32);
  }
  void add(std::span<const uint8_t> b) {
    uint8_t len[8];
    putU64(len, b.size());
    if (v_ == Verify::kBlake2b) {
      crypto_generichash_update(&st_, len, 8);
      crypto_generichash_update(&st_, b.data(), b.size());
    } else if (v_ == Verify::kCrc32c) {
      crc_ = fdp::crc32c(b, fdp::crc32c(len, crc_));
    }
  }
  // "name:hex" (once).
  std::string digest() {
    std::string out = std::string(verifyName(v_)) + ":";
    if (v_ == Verify::kBlake2b) {
      uint8_t h[32];
      crypto_generichash_final(&st_, h, 32);
      char buf[65];
      sodium_bin2hex(buf, sizeof buf, h, 32);
      out += buf;
    } else if (v_ == Verify::kCrc32c) {
      char buf[9];
      std::snprintf(buf, sizeof buf, "%08x", crc_);
      out += buf;
    } else {
      out += "-";
    }
    return out;
  }

 private:
  Verify v_;
  crypto_generichash_state st_{};
  uint32_t crc_ = 0;
};

// The bulk stream: message k is [u64 k][filler], then the end message.
class Source {
 public:
  Source(uint64_t total, size_t max_size, uint64_t seed, Verify verify = Verify::kBlake2b)
      : total_(total), max_size_(max_size), sizes_(seed), check_(verify) {
    pattern_.resize(kPeriod + max_size_);
    fill(pattern_.data(), pattern_.size(), seed * 1000003 + 7);
    offsets_.seed(seed ^ 0x5bd1e995);
  }
  // The next message, or false when the end message was already returned.
  bool next(std::vector<uint8_t>& m) {
    if (done_) return false;
    if (sent_ >= total_) {
      std::string d = check_.digest();
      m.assign(24 + d.size(), 0);
      putU64(m.data(), kEndIndex);
      putU64(m.data() + 8, count_);
      putU64(m.data() + 16, sent_);
      std::memcpy(m.data() + 24, d.data(), d.size());
      digest_ = d;
      done_ = true;
      return true;
    }
    size_t size = std::min<uint64_t>(messageSize(sizes_, max_size_), total_ - sent_);
    const uint8_t* from = pattern_.data() + offsets_() % kPeriod;
    m.resize(8 + size);
    putU64(m.data(), count_);
    std::memcpy(m.data() + 8, from, size);
    // Stamps of (message, position) every kStamp bytes: slices of the pattern repeat across
    // messages, a fragment put in the wrong message or place never does.
    for (size_t j = kStamp; j + 8 <= m.size(); j += kStamp)
      putU64(m.data() + j, (count_ << 32) ^ j);
    check_.add(m);
    sent_ += size;
    ++count_;
    return true;
  }
  uint64_t payloadBytes() const { return sent_; }
  uint64_t messages() const { return count_; }
  // "name:hex" of the check, once the end message was made.
  const std::string& digest() const { return digest_; }

 private:
  static constexpr size_t kPeriod = 65521;  // offsets into the pattern: a prime, so they vary
  static constexpr size_t kStamp = 512;     // below any datagram's payload
  uint64_t total_;
  size_t max_size_;
  std::mt19937_64 sizes_;
  std::minstd_rand offsets_;
  std::vector<uint8_t> pattern_;
  StreamCheck check_;
  uint64_t sent_ = 0, count_ = 0;
  bool done_ = false;
  std::string digest_;
};

// Checks a bulk stream message by message.
class Sink {
 public:
  explicit Sink(Verify verify = Verify::kBlake2b) : check_(verify) {}
  // Returns true when the end message arrived.
  bool add(std::span<const uint8_t> m) {
    if (m.size() < 8) return ++errors_, false;
    uint64_t index = getU64(m.data());
    if (index == kEndIndex) {
      if (m.size() < 24) return ++errors_, true;
      want_count_ = getU64(m.data() + 8);
      want_bytes_ = getU64(m.data() + 16);
      want_.assign(reinterpret_cast<const char*>(m.data() + 24), m.size() - 24);
      got_ = check_.digest();
      return true;
    }
    if (index != count_) ++errors_;
    check_.add(m);
    bytes_ += m.size() - 8;
    ++count_;
    return false;
  }
  // Order, count, bytes and the check all agree (a sender with another --verify never does).
  bool match() const {
    return errors_ == 0 && want_count_ == count_ && want_bytes_ == bytes_ && want_ == got_;
  }
  uint64_t bytes() const { return bytes_; }
  uint64_t messages() const { return count_; }
  // This receiver's "name:hex".
  const std::string& hash() const { return got_; }

 private:
  StreamCheck check_;
  uint64_t count_ = 0, bytes_ = 0, errors_ = 0, want_count_ = ~0ull, want_bytes_ = ~0ull;
  std::string want_, got_;
};

}  // namespace glcave::bulk
