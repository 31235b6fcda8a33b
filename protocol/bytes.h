// Little-endian byte writer and bounds-checked reader: the only way wire formats in
// glcave are encoded and decoded (DESIGN principle 3: explicit little-endian, every
// length checked).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace glcave {

// Appends little-endian fields to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}

  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void i64(int64_t v) { put(static_cast<uint64_t>(v), 8); }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void bytes(std::span<const uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  // A string as u16 length + bytes (no terminator).
  void str16(std::string_view s) {
    u16(static_cast<uint16_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  // A string as u32 length + bytes (file formats with long names).
  void str32(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  size_t size() const { return out_.size(); }
  // Overwrites a u16/u32 written earlier at `at` (for lengths known only later).
  void patchU16(size_t at, uint16_t v) { patch(at, v, 2); }
  void patchU32(size_t at, uint32_t v) { patch(at, v, 4); }

 private:
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void patch(size_t at, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_[at + i] = static_cast<uint8_t>(v >> (8 * i));
  }
  std::vector<uint8_t>& out_;
};

// Reads little-endian fields from a span. Reading past the end never touches memory out
// of range: it sets the failure flag, records the offset and returns zero. Check ok()
// once after a group of reads.
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> in) : in_(in) {}

  uint8_t u8() { return static_cast<uint8_t>(get(1)); }
  uint16_t u16() { return static_cast<uint16_t>(get(2)); }
  uint32_t u32() { return static_cast<uint32_t>(get(4)); }
  uint64_t u64() { return get(8); }
  int64_t i64() { return static_cast<int64_t>(get(8)); }
  float f32() {
    uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double f64() {
    uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  // A view of the next n bytes (empty and failed if fewer remain).
  std::span<const uint8_t> bytes(size_t n) {
    if (!need(n)) return {};
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::string str16() {
    uint16_t n = u16();
    auto b = bytes(n);
    return std::string(b.begin(), b.end());
  }
  std::string str32() {
    uint32_t n = u32();
    auto b = bytes(n);
    return std::string(b.begin(), b.end());
  }
  // A count of items of at least item_bytes each, failing the reader if they cannot fit in
  // what is left (so a corrupt count never drives a huge allocation).
  uint32_t count(size_t item_bytes) {
    uint32_t n = u32();
    if (ok_ && static_cast<uint64_t>(n) * item_bytes > remaining()) {
      failed_at_ = pos_;
      ok_ = false;
    }
    return ok_ ? n : 0;
  }
  std::span<const uint8_t> rest() { return bytes(remaining()); }

  bool ok() const { return ok_; }
  size_t pos() const { return pos_; }
  size_t remaining() const { return in_.size() - pos_; }
  // Offset of the first read that failed (valid when !ok()).
  size_t failedAt() const { return failed_at_; }

 private:
  bool need(size_t n) {
    if (!ok_ || n > remaining()) {
      if (ok_) failed_at_ = pos_;
      ok_ = false;
      return false;
    }
    return true;
  }
  uint64_t get(int n) {
    if (!need(static_cast<size_t>(n))) return 0;
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(in_[pos_ + i]) << (8 * i);
    pos_ += static_cast<size_t>(n);
    return v;
  }
  std::span<const uint8_t> in_;
  size_t pos_ = 0;
  size_t failed_at_ = 0;
  bool ok_ = true;
};

}  // namespace glcave
