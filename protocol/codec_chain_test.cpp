#include "protocol/codec_chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace glcave::noglp {
namespace {

using Bytes = std::vector<uint8_t>;

// A GL-like frame: records of ids and floats that drift a little with `frame`.
Bytes frameBytes(size_t n, int frame) {
  Bytes v;
  uint32_t i = 0;
  while (v.size() < n) {
    const uint32_t id = 100 + (i % 11);
    const float args[3] = {std::sin(static_cast<float>(i) * 0.01f), static_cast<float>(i),
                           i % 17 == 0 ? static_cast<float>(frame) * 0.01f : 1.0f};
    uint8_t rec[16];
    std::memcpy(rec, &id, 4);
    std::memcpy(rec + 4, args, 12);
    v.insert(v.end(), rec, rec + 16);
    ++i;
  }
  v.resize(n);
  return v;
}

Bytes randomBytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

const CodecSpec kChainable[] = {
    {Codec::kLz4, 0}, {Codec::kZlib, 6}, {Codec::kZstd, 3}, {Codec::kZlib, 1}, {Codec::kZstd, 19}};

struct Packed {
  Bytes payload;
  bool fresh = false;
  size_t raw = 0;
};

std::vector<Packed> packAll(ChainCompressor& c, const std::vector<Bytes>& batches) {
  std::vector<Packed> out;
  for (const Bytes& b : batches) {
    Packed p;
    p.raw = b.size();
    p.fresh = c.compress(b, p.payload);
    out.push_back(std::move(p));
  }
  return out;
}

TEST(ChainCodec, ChainRoundTripsAcrossBatches) {
  std::vector<Bytes> batches;
  for (int f = 0; f < 12; ++f) batches.push_back(frameBytes(3000 + 997 * (f % 5), f));
  batches.push_back(randomBytes(70000, 4));   // more than lz4's and zlib's window
  batches.push_back(frameBytes(200000, 99));  // one big batch
  batches.push_back(frameBytes(5000, 1));     // back to a frame seen long ago
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    const auto packed = packAll(c, batches);
    ASSERT_TRUE(packed[0].fresh);
    for (size_t i = 1; i < packed.size(); ++i) EXPECT_FALSE(packed[i].fresh);
    ChainDecompressor d;
    Bytes out = {0xEE};
    for (size_t i = 0; i < packed.size(); ++i) {
      std::string error;
      ASSERT_TRUE(
          d.decompress(spec.codec, packed[i].fresh, packed[i].payload, packed[i].raw, out, &error))
          << "batch " << i << ": " << error;
    }
    Bytes expect = {0xEE};
    for (const Bytes& b : batches) expect.insert(expect.end(), b.begin(), b.end());
    EXPECT_EQ(out, expect);
  }
}

TEST(ChainCodec, RepeatedFrameCostsAFewBytes) {
  const Bytes frame = frameBytes(6000, 1);
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    Bytes first, second;
    c.compress(frame, first);
    c.compress(frame, second);
    Bytes alone;
    noglp::compress(spec, frame, alone);
    EXPECT_LT(second.size(), 128u);
    EXPECT_LT(second.size() * 10, alone.size()) << second.size() << " vs " << alone.size();
    ChainDecompressor d;
    Bytes out;
    ASSERT_TRUE(d.decompress(spec.codec, true, first, frame.size(), out, nullptr));
    ASSERT_TRUE(d.decompress(spec.codec, false, second, frame.size(), out, nullptr));
    EXPECT_EQ(out.size(), 2 * frame.size());
    EXPECT_TRUE(std::equal(frame.begin(), frame.end(), out.begin() + 6000));
  }
}

TEST(ChainCodec, ResetStartsAContextAReaderCanJoinAt) {
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    Bytes a, b, fresh, next;
    c.compress(frameBytes(4000, 1), a);
    c.compress(frameBytes(4000, 2), b);
    c.reset();
    EXPECT_TRUE(c.compress(frameBytes(4000, 3), fresh));
    EXPECT_FALSE(c.compress(frameBytes(4000, 4), next));
    // A reader that starts here has never seen a or b.
    ChainDecompressor d;
    EXPECT_FALSE(d.inSync());
    Bytes out;
    std::string error;
    ASSERT_TRUE(d.decompress(spec.codec, true, fresh, 4000, out, &error)) << error;
    ASSERT_TRUE(d.decompress(spec.codec, false, next, 4000, out, &error)) << error;
    Bytes expect = frameBytes(4000, 3);
    const Bytes four = frameBytes(4000, 4);
    expect.insert(expect.end(), four.begin(), four.end());
    EXPECT_EQ(out, expect);
  }
}

TEST(ChainCodec, ContinuationWithoutItsContextIsRefused) {
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    Bytes a, b, c2;
    c.compress(frameBytes(4000, 1), a);
    c.compress(frameBytes(4000, 2), b);
    c.compress(frameBytes(4000, 3), c2);
    ChainDecompressor d;
    Bytes out = {1};
    std::string error;
    EXPECT_FALSE(d.decompress(spec.codec, false, b, 4000, out, &error));
    EXPECT_NE(error.find("does not have"), std::string::npos) << error;
    EXPECT_EQ(out, Bytes{1});
    // After a, a lost b makes c undecodable in general; the caller tracks that (chain index)
    // and calls lose(): then c is refused too.
    ASSERT_TRUE(d.decompress(spec.codec, true, a, 4000, out, &error)) << error;
    EXPECT_TRUE(d.inSync());
    d.lose();
    EXPECT_FALSE(d.decompress(spec.codec, false, c2, 4000, out, &error));
    EXPECT_EQ(out.size(), 4001u);
  }
}

TEST(ChainCodec, AfterAFailureOnlyAFreshBatchDecodes) {
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    Bytes a, b, again, fresh;
    c.compress(frameBytes(5000, 1), a);
    c.compress(frameBytes(5000, 2), b);
    c.compress(frameBytes(5000, 3), again);
    c.reset();
    c.compress(frameBytes(5000, 4), fresh);
    ChainDecompressor d;
    Bytes out;
    std::string error;
    ASSERT_TRUE(d.decompress(spec.codec, true, a, 5000, out, &error)) << error;
    // A truncated continuation, then a wrong raw length: each fails and loses the context.
    EXPECT_FALSE(
        d.decompress(spec.codec, false, std::span(b).first(b.size() / 2), 5000, out, &error));
    EXPECT_FALSE(error.empty());
    EXPECT_FALSE(d.inSync());
    EXPECT_FALSE(d.decompress(spec.codec, false, again, 5000, out, &error));
    EXPECT_EQ(out.size(), 5000u);
    ASSERT_TRUE(d.decompress(spec.codec, true, fresh, 5000, out, &error)) << error;
    EXPECT_TRUE(std::equal(out.begin() + 5000, out.end(), frameBytes(5000, 4).begin()));
  }
}

TEST(ChainCodec, WrongRawLengthAndCodecAreRefused) {
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    Bytes a, b;
    c.compress(frameBytes(5000, 1), a);
    c.compress(frameBytes(5000, 2), b);
    for (size_t len : {size_t{4999}, size_t{5001}, size_t{10000}}) {
      ChainDecompressor d;
      Bytes out;
      std::string error;
      EXPECT_FALSE(d.decompress(spec.codec, true, a, len, out, &error)) << len;
      EXPECT_TRUE(out.empty());
      EXPECT_FALSE(error.empty());
    }
    ChainDecompressor d;
    Bytes out;
    std::string error;
    ASSERT_TRUE(d.decompress(spec.codec, true, a, 5000, out, &error)) << error;
    const Codec other = spec.codec == Codec::kLz4 ? Codec::kZstd : Codec::kLz4;
    EXPECT_FALSE(d.decompress(other, false, b, 5000, out, &error));
    EXPECT_NE(error.find("continues a"), std::string::npos) << error;
    EXPECT_FALSE(d.decompress(Codec::kNone, true, b, b.size(), out, &error));
    EXPECT_NE(error.find("cannot be chained"), std::string::npos) << error;
  }
}

TEST(ChainCodec, CorruptedBatchesNeverCrash) {
  std::mt19937 rng(8);
  for (CodecSpec spec : kChainable) {
    SCOPED_TRACE(codecName(spec));
    ChainCompressor c(spec);
    std::vector<Bytes> batches;
    for (int f = 0; f < 6; ++f) batches.push_back(frameBytes(3000, f));
    const auto packed = packAll(c, batches);
    for (int trial = 0; trial < 100; ++trial) {
      ChainDecompressor d;
      Bytes out;
      for (size_t i = 0; i < packed.size(); ++i) {
        Bytes bad = packed[i].payload;
        if (i == 2 && !bad.empty())
          for (int k = 0; k < 3; ++k)
            bad[rng() % bad.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
        const size_t before = out.size();
        std::string error;
        if (d.decompress(spec.codec, packed[i].fresh, bad, packed[i].raw, out, &error)) {
          EXPECT_EQ(out.size(), before + packed[i].raw);
        } else {
          EXPECT_EQ(out.size(), before);
          EXPECT_FALSE(error.empty());
          EXPECT_EQ(error.find('\n'), std::string::npos);
        }
      }
    }
  }
}

TEST(ChainCodec, PayloadCheckIsCrc32) {
  const uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(payloadCheck(text), 0xCBF43926u);  // the CRC-32 check value
  EXPECT_EQ(payloadCheck({}), 0u);
}

}  // namespace
}  // namespace glcave::noglp
