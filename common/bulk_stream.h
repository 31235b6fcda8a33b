// The bulk test stream of glcave-fdp and the transport benchmarks: message k is
// [u64 k][deterministic filler] with sizes mixed from 1 byte to a maximum, then an end
// message [u64 ~0][u64 count][64 hex chars of a BLAKE2b hash over every message], so each
// receiver proves it got the stream byte-identical. Test and benchmark use only.
#pragma once

#include <sodium.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace glcave::bulk {

inline constexpr uint64_t kEndIndex = ~0ull;

// xorshift64* filler, cheap next to sending.
inline void fill(std::vector<uint8_t>& m, size_t from, uint64_t seed) {
  uint64_t x = seed | 1;
  for (size_t k = from; k < m.size(); k += 8) {
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    uint64_t v = x * 0x2545F4914F6CDD1Dull;
    std::memcpy(m.data() + k, &v, std::min<size_t>(8, m.size() - k));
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

struct StreamHash {
  crypto_generichash_state st;
  StreamHash() { crypto_generichash_init(&st, nullptr, 0, 32); }
  void add(std::span<const uint8_t> b) {
    uint8_t len[8];
    putU64(len, b.size());
    crypto_generichash_update(&st, len, 8);
    crypto_generichash_update(&st, b.data(), b.size());
  }
  std::string hex() {
    uint8_t out[32];
    crypto_generichash_final(&st, out, 32);
    char buf[65];
    sodium_bin2hex(buf, sizeof buf, out, 32);
    return buf;
  }
};

// The bulk stream: message k is [u64 k][filler], then an end message [u64 ~0][u64 count]
// [64 hex chars of the hash].
class Source {
 public:
  Source(uint64_t total, size_t max_size, uint64_t seed)
      : total_(total), max_size_(max_size), seed_(seed), sizes_(seed) {}
  // The next message, or false when the end message was already returned.
  bool next(std::vector<uint8_t>& m) {
    if (done_) return false;
    if (sent_ >= total_) {
      std::string digest = hash_.hex();
      m.assign(16 + digest.size(), 0);
      putU64(m.data(), kEndIndex);
      putU64(m.data() + 8, count_);
      std::memcpy(m.data() + 16, digest.data(), digest.size());
      digest_ = digest;
      done_ = true;
      return true;
    }
    size_t size = std::min<uint64_t>(messageSize(sizes_, max_size_), total_ - sent_);
    m.resize(8 + size);
    putU64(m.data(), count_);
    fill(m, 8, seed_ * 1000003 + count_);
    hash_.add(m);
    sent_ += size;
    ++count_;
    return true;
  }
  uint64_t payloadBytes() const { return sent_; }
  uint64_t messages() const { return count_; }
  const std::string& digest() const { return digest_; }

 private:
  uint64_t total_;
  size_t max_size_;
  uint64_t seed_;
  std::mt19937_64 sizes_;
  StreamHash hash_;
  uint64_t sent_ = 0, count_ = 0;
  bool done_ = false;
  std::string digest_;
};

// Checks a bulk stream message by message.
class Sink {
 public:
  // Returns true when the end message arrived.
  bool add(std::span<const uint8_t> m) {
    if (m.size() < 8) return ++errors_, false;
    uint64_t index = getU64(m.data());
    if (index == kEndIndex) {
      if (m.size() != 16 + 64) ++errors_;
      want_count_ = m.size() >= 16 ? getU64(m.data() + 8) : 0;
      if (m.size() >= 80) want_.assign(reinterpret_cast<const char*>(m.data() + 16), 64);
      got_ = hash_.hex();
      return true;
    }
    if (index != count_) ++errors_;
    hash_.add(m);
    bytes_ += m.size() - 8;
    ++count_;
    return false;
  }
  bool match() const { return errors_ == 0 && want_count_ == count_ && want_ == got_; }
  uint64_t bytes() const { return bytes_; }
  uint64_t messages() const { return count_; }
  const std::string& hash() const { return got_; }

 private:
  StreamHash hash_;
  uint64_t count_ = 0, bytes_ = 0, errors_ = 0, want_count_ = 0;
  std::string want_, got_;
};

}  // namespace glcave::bulk
