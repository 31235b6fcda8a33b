#include "protocol/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace glcave::noglp {
namespace {

std::vector<uint8_t> randomBytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

// Looks like a GL command stream: ids and slowly varying floats.
std::vector<uint8_t> structuredBytes(size_t n) {
  std::vector<uint8_t> v;
  v.reserve(n + 32);
  uint32_t i = 0;
  while (v.size() < n) {
    const uint32_t id = 100 + (i % 7);
    const float args[3] = {std::sin(static_cast<float>(i) * 0.01f), static_cast<float>(i) * 0.5f,
                           1.0f};
    uint8_t rec[16];
    std::memcpy(rec, &id, 4);
    std::memcpy(rec + 4, args, 12);
    v.insert(v.end(), rec, rec + 16);
    ++i;
  }
  v.resize(n);
  return v;
}

std::vector<CodecSpec> allSpecs() {
  std::vector<CodecSpec> specs = {{Codec::kNone, 0}, {Codec::kLz4, 0}};
  for (int l = kZlibMinLevel; l <= kZlibMaxLevel; ++l) specs.push_back({Codec::kZlib, l});
  for (int l = kZstdMinLevel; l <= kZstdMaxLevel; ++l) specs.push_back({Codec::kZstd, l});
  return specs;
}

void expectRoundTrip(CodecSpec spec, const std::vector<uint8_t>& raw) {
  SCOPED_TRACE(codecName(spec) + " size " + std::to_string(raw.size()));
  std::vector<uint8_t> packed = {0xAA};  // compress appends: the prefix must survive
  compress(spec, raw, packed);
  ASSERT_EQ(packed[0], 0xAA);
  std::vector<uint8_t> back = {0x55};
  std::string error;
  ASSERT_TRUE(decompress(spec.codec, std::span(packed).subspan(1), raw.size(), back, &error))
      << error;
  ASSERT_EQ(back.size(), raw.size() + 1);
  EXPECT_EQ(back[0], 0x55);
  EXPECT_TRUE(std::equal(raw.begin(), raw.end(), back.begin() + 1));
}

TEST(Codec, RoundTripAllCodecsAndLevels) {
  const auto random = randomBytes(70000, 1);
  const std::vector<uint8_t> zeros(200000, 0);
  const auto structured = structuredBytes(150000);
  for (const CodecSpec& spec : allSpecs()) {
    expectRoundTrip(spec, random);
    expectRoundTrip(spec, zeros);
    expectRoundTrip(spec, structured);
  }
}

TEST(Codec, RoundTripEmptyAndTiny) {
  for (const CodecSpec& spec : allSpecs()) {
    expectRoundTrip(spec, {});
    expectRoundTrip(spec, {42});
    expectRoundTrip(spec, randomBytes(3, 9));
  }
}

TEST(Codec, RoundTripLarge) {
  const auto big = structuredBytes(5 << 20);
  for (CodecSpec spec :
       {CodecSpec{Codec::kLz4, 0}, CodecSpec{Codec::kZlib, 1}, CodecSpec{Codec::kZstd, 3}}) {
    expectRoundTrip(spec, big);
  }
}

TEST(Codec, CompressesStructuredData) {
  const auto structured = structuredBytes(1 << 20);
  for (CodecSpec spec :
       {CodecSpec{Codec::kLz4, 0}, CodecSpec{Codec::kZlib, 6}, CodecSpec{Codec::kZstd, 3}}) {
    std::vector<uint8_t> packed;
    compress(spec, structured, packed);
    EXPECT_LT(packed.size(), structured.size() * 9 / 10) << codecName(spec);
    const std::vector<uint8_t> zeros(1 << 20, 0);
    packed.clear();
    compress(spec, zeros, packed);
    EXPECT_LT(packed.size(), zeros.size() / 100) << codecName(spec);
  }
}

TEST(Codec, ContextsAreReusedAcrossLevels) {
  // Alternating levels on the same thread must not leak state between batches.
  const auto a = structuredBytes(30000);
  const auto b = randomBytes(30000, 5);
  for (int round = 0; round < 3; ++round) {
    expectRoundTrip({Codec::kZlib, 1}, a);
    expectRoundTrip({Codec::kZlib, 9}, b);
    expectRoundTrip({Codec::kZstd, 19}, a);
    expectRoundTrip({Codec::kZstd, 1}, b);
  }
}

TEST(Codec, LevelZeroMeansDefaultAndOutOfRangeClamps) {
  const auto data = structuredBytes(10000);
  expectRoundTrip({Codec::kZlib, 0}, data);
  expectRoundTrip({Codec::kZstd, 0}, data);
  expectRoundTrip({Codec::kZlib, 42}, data);
  expectRoundTrip({Codec::kZstd, 99}, data);
}

TEST(Codec, TruncatedInputFails) {
  const auto raw = structuredBytes(50000);
  for (CodecSpec spec :
       {CodecSpec{Codec::kLz4, 0}, CodecSpec{Codec::kZlib, 6}, CodecSpec{Codec::kZstd, 3}}) {
    std::vector<uint8_t> packed;
    compress(spec, raw, packed);
    for (size_t cut : {size_t{0}, size_t{1}, packed.size() / 2, packed.size() - 1}) {
      SCOPED_TRACE(codecName(spec) + " cut to " + std::to_string(cut));
      std::vector<uint8_t> out = {7};
      std::string error;
      EXPECT_FALSE(decompress(spec.codec, std::span(packed).first(cut), raw.size(), out, &error));
      EXPECT_FALSE(error.empty());
      EXPECT_EQ(error.find('\n'), std::string::npos);
      EXPECT_EQ(out, std::vector<uint8_t>{7}) << "out must be left as it was";
    }
  }
}

TEST(Codec, CorruptedInputFailsOrIsDetected) {
  // Flipping bytes must never crash; it either fails with an error or (for codecs without a
  // checksum) decodes to exactly raw_len bytes.
  const auto raw = structuredBytes(40000);
  std::mt19937 rng(3);
  for (CodecSpec spec :
       {CodecSpec{Codec::kLz4, 0}, CodecSpec{Codec::kZlib, 6}, CodecSpec{Codec::kZstd, 3}}) {
    std::vector<uint8_t> packed;
    compress(spec, raw, packed);
    int failures = 0;
    for (int trial = 0; trial < 200; ++trial) {
      auto bad = packed;
      for (int k = 0; k < 4; ++k) bad[rng() % bad.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
      std::vector<uint8_t> out;
      std::string error;
      if (decompress(spec.codec, bad, raw.size(), out, &error)) {
        EXPECT_EQ(out.size(), raw.size());
      } else {
        EXPECT_TRUE(out.empty());
        EXPECT_FALSE(error.empty());
        ++failures;
      }
    }
    EXPECT_GT(failures, 0) << codecName(spec);
  }
}

TEST(Codec, ZlibCorruptHeaderNamesTheProblem) {
  std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<uint8_t> out;
  std::string error;
  EXPECT_FALSE(decompress(Codec::kZlib, junk, 10, out, &error));
  EXPECT_NE(error.find("zlib: corrupt"), std::string::npos) << error;
}

TEST(Codec, WrongRawLengthFails) {
  const auto raw = structuredBytes(20000);
  for (CodecSpec spec : {CodecSpec{Codec::kNone, 0}, CodecSpec{Codec::kLz4, 0},
                         CodecSpec{Codec::kZlib, 6}, CodecSpec{Codec::kZstd, 3}}) {
    std::vector<uint8_t> packed;
    compress(spec, raw, packed);
    for (size_t len : {size_t{0}, raw.size() - 1, raw.size() + 1, raw.size() * 2}) {
      SCOPED_TRACE(codecName(spec) + " raw_len " + std::to_string(len));
      std::vector<uint8_t> out;
      std::string error;
      EXPECT_FALSE(decompress(spec.codec, packed, len, out, &error));
      EXPECT_TRUE(out.empty());
      EXPECT_FALSE(error.empty());
    }
  }
}

TEST(Codec, ImpossibleRawLengthFailsWithoutDecoding) {
  for (Codec codec : {Codec::kLz4, Codec::kZlib}) {
    std::vector<uint8_t> packed;
    compress({codec, 0}, std::vector<uint8_t>(1000, 0), packed);
    std::vector<uint8_t> out;
    std::string error;
    EXPECT_FALSE(decompress(codec, packed, size_t{1} << 30, out, &error));
    EXPECT_NE(error.find("is impossible for"), std::string::npos) << error;
  }
  std::vector<uint8_t> packed;
  compress({Codec::kZstd, 3}, std::vector<uint8_t>(1000, 0), packed);
  std::vector<uint8_t> out;
  std::string error;
  EXPECT_FALSE(decompress(Codec::kZstd, packed, size_t{1} << 30, out, &error));
  EXPECT_EQ(error, "zstd: frame holds 1000 bytes, raw length says 1073741824");
}

TEST(Codec, TrailingBytesFail) {
  const auto raw = structuredBytes(5000);
  for (CodecSpec spec : {CodecSpec{Codec::kZlib, 6}, CodecSpec{Codec::kZstd, 3}}) {
    std::vector<uint8_t> packed;
    compress(spec, raw, packed);
    packed.push_back(0x11);
    packed.push_back(0x22);
    std::vector<uint8_t> out;
    std::string error;
    EXPECT_FALSE(decompress(spec.codec, packed, raw.size(), out, &error)) << codecName(spec);
    EXPECT_FALSE(error.empty());
  }
}

TEST(Codec, UnknownCodecIdFails) {
  std::vector<uint8_t> out;
  std::string error;
  EXPECT_FALSE(decompress(static_cast<Codec>(9), std::vector<uint8_t>{1, 2}, 2, out, &error));
  EXPECT_NE(error.find("unknown codec id 9"), std::string::npos) << error;
  EXPECT_FALSE(isKnownCodec(4));
  EXPECT_TRUE(isKnownCodec(3));
}

TEST(Codec, ParseAcceptsAllowedForms) {
  std::string error;
  EXPECT_EQ(parseCodecSpec("none", &error), (CodecSpec{Codec::kNone, 0}));
  EXPECT_EQ(parseCodecSpec("lz4", &error), (CodecSpec{Codec::kLz4, 0}));
  EXPECT_EQ(parseCodecSpec("zlib", &error), (CodecSpec{Codec::kZlib, 6}));
  EXPECT_EQ(parseCodecSpec("zstd", &error), (CodecSpec{Codec::kZstd, 3}));
  for (int l = 1; l <= 9; ++l) {
    EXPECT_EQ(parseCodecSpec("zlib:" + std::to_string(l), &error), (CodecSpec{Codec::kZlib, l}));
  }
  for (int l = 1; l <= 19; ++l) {
    EXPECT_EQ(parseCodecSpec("zstd:" + std::to_string(l), &error), (CodecSpec{Codec::kZstd, l}));
  }
}

TEST(Codec, ParseRejectsBadForms) {
  for (const char* bad :
       {"", "gzip", "ZSTD", "zlib:", "zlib:0", "zlib:10", "zstd:20", "zstd:-1", "zstd:+3",
        "zstd:03x", "lz4:1", "none:1", "zstd:3:4", "zlib:1 ", " zlib"}) {
    std::string error;
    EXPECT_FALSE(parseCodecSpec(bad, &error).has_value()) << bad;
    EXPECT_NE(error.find(std::string("\"") + bad + "\""), std::string::npos) << error;
    EXPECT_NE(error.find("allowed: none, lz4"), std::string::npos) << error;
  }
  EXPECT_FALSE(parseCodecSpec("x", nullptr).has_value());  // null error is fine
}

TEST(Codec, NameRoundTrips) {
  for (const CodecSpec& spec : allSpecs()) {
    const auto parsed = parseCodecSpec(codecName(spec), nullptr);
    ASSERT_TRUE(parsed.has_value()) << codecName(spec);
    EXPECT_EQ(*parsed, spec);
  }
  EXPECT_EQ(codecName({Codec::kZstd, 7}), "zstd:7");
  EXPECT_EQ(codecName({Codec::kZlib, 0}), "zlib");
  EXPECT_EQ(codecName({Codec::kLz4, 0}), "lz4");
}

}  // namespace
}  // namespace glcave::noglp
