#include "protocol/noglp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace glcave::noglp {
namespace {

using Bytes = std::vector<uint8_t>;

FrameBegin sampleBegin(uint64_t frame, bool camera) {
  FrameBegin b;
  b.frame = frame;
  b.master_time_us = -1234567890123;
  b.head.position = {0.1f, 1.7f, -0.3f};
  b.head.orientation = {0.0f, 0.7071f, 0.0f, 0.7071f};
  if (camera) {
    AppCamera c;
    for (int i = 0; i < 16; ++i) {
      c.view[i] = static_cast<float>(i) * 0.5f;
      c.projection[i] = static_cast<float>(16 - i);
    }
    b.camera = c;
  }
  return b;
}

std::vector<Message> sampleMessages() {
  return {
      Hello{kProtocolVersion, "zstd:3", 1u << 20, 0, "master-01"},
      Hello{kProtocolVersion, "", 1, 7, ""},
      sampleBegin(1, false),
      sampleBegin(2, true),
      CmdBatch{2, 0, Codec::kLz4, 100, Bytes{1, 2, 3, 4, 5}},
      CmdBatch{2, 1, Codec::kNone, 0, Bytes{}},
      FrameEnd{2, 2, 57, 100},
      Ready{"wall-front", 99},
      Ready{"", 0},
      Bye{"master shutting down"},
      Bye{""},
  };
}

std::string decodeError(const Bytes& bytes) {
  std::string error;
  EXPECT_FALSE(decode(bytes, &error).has_value());
  EXPECT_EQ(error.find('\n'), std::string::npos);
  return error;
}

TEST(Noglp, RoundTripEveryMessage) {
  for (const Message& m : sampleMessages()) {
    const Bytes bytes = encode(m);
    std::string error;
    const auto back = decode(bytes, &error);
    ASSERT_TRUE(back.has_value()) << error;
    EXPECT_EQ(*back, m) << typeName(typeOf(m));
  }
}

TEST(Noglp, HeaderLayout) {
  const Bytes b = encode(Bye{"x"});
  ASSERT_GE(b.size(), kHeaderSize);
  EXPECT_EQ(b[0], 'N');
  EXPECT_EQ(b[1], 'G');
  EXPECT_EQ(b[2], 'L');
  EXPECT_EQ(b[3], '1');
  EXPECT_EQ(b[4], kVersion);
  EXPECT_EQ(b[5], static_cast<uint8_t>(MessageType::kBye));
  EXPECT_EQ(b[6], 0);
  EXPECT_EQ(b[7], 0);
  EXPECT_EQ(b.size(), kHeaderSize + 2 + 1);
}

TEST(Noglp, FixedSizes) {
  EXPECT_EQ(encode(sampleBegin(1, false)).size(), 53u);
  EXPECT_EQ(encode(sampleBegin(1, true)).size(), 181u);
  EXPECT_EQ(encode(FrameEnd{}).size(), 32u);
  EXPECT_EQ(encode(CmdBatch{}).size(), 25u);
  EXPECT_EQ(encode(Ready{"ab", 1}).size(), 8u + 2 + 2 + 8);
  EXPECT_EQ(encode(Hello{1, "lz4", 1, 0, "m"}).size(), 8u + 4 + 2 + 3 + 4 + 4 + 2 + 1);
}

TEST(Noglp, FieldsAreLittleEndian) {
  const Bytes b = encode(FrameEnd{0x0102030405060708ull, 0x11121314u, 0x21222324u, 0x31ull});
  EXPECT_EQ(b[8], 0x08);
  EXPECT_EQ(b[15], 0x01);
  EXPECT_EQ(b[16], 0x14);
  EXPECT_EQ(b[20], 0x24);
  EXPECT_EQ(b[24], 0x31);
}

TEST(Noglp, EveryTruncationFailsWithTypeFieldAndOffset) {
  for (const Message& m : sampleMessages()) {
    const Bytes full = encode(m);
    // A CmdBatch's payload is "the rest": it can only be truncated before the payload.
    const size_t min_ok = std::holds_alternative<CmdBatch>(m) ? 25 : full.size();
    for (size_t n = 0; n < min_ok; ++n) {
      const std::string error = decodeError(Bytes(full.begin(), full.begin() + n));
      EXPECT_NE(error.find("truncated at offset"), std::string::npos) << error;
      EXPECT_NE(error.find("(field "), std::string::npos) << error;
      if (n >= kHeaderSize) {
        EXPECT_NE(error.find(std::string(typeName(typeOf(m)))), std::string::npos) << error;
      }
    }
  }
}

TEST(Noglp, TruncationMessageNamesTheExactField) {
  const Bytes full = encode(sampleBegin(1, true));
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 40)),
            "noglp: FrameBegin: truncated at offset 40 (field head.orientation)");
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 20)),
            "noglp: FrameBegin: truncated at offset 16 (field master_time_us)");
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 52)),
            "noglp: FrameBegin: truncated at offset 52 (field has_camera)");
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 150)),
            "noglp: FrameBegin: truncated at offset 149 (field camera.projection)");
  EXPECT_EQ(decodeError(Bytes{'N', 'G'}), "noglp: message: truncated at offset 0 (field magic)");
  const Bytes hello = encode(Hello{1, "zstd:3", 5, 0, "master"});
  EXPECT_EQ(decodeError(Bytes(hello.begin(), hello.begin() + 15)),
            "noglp: Hello: truncated at offset 14 (field codec)");
}

TEST(Noglp, BadHeaderFields) {
  Bytes b = encode(Bye{"x"});
  b[0] = 'X';
  EXPECT_NE(decodeError(b).find("bad magic"), std::string::npos);
  b = encode(Bye{"x"});
  b[4] = 2;
  EXPECT_NE(decodeError(b).find("unsupported version 2 at offset 4"), std::string::npos);
  b = encode(Bye{"x"});
  b[5] = 0;
  EXPECT_NE(decodeError(b).find("unknown message type 0 at offset 5"), std::string::npos);
  b[5] = 200;
  EXPECT_NE(decodeError(b).find("unknown message type 200"), std::string::npos);
  b = encode(Bye{"x"});
  b[6] = 0xff;  // reserved: ignored
  EXPECT_TRUE(decode(b, nullptr).has_value());
}

TEST(Noglp, InvalidFieldValues) {
  Bytes b = encode(sampleBegin(1, false));
  b[52] = 2;
  EXPECT_EQ(decodeError(b),
            "noglp: FrameBegin: value 2 is not 0 or 1 at offset 52 (field has_camera)");

  FrameBegin nan = sampleBegin(1, false);
  nan.head.position[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(decodeError(encode(nan)),
            "noglp: FrameBegin: non-finite value at offset 28 (field head.position)");
  FrameBegin inf = sampleBegin(1, true);
  inf.camera->projection[0] = std::numeric_limits<float>::infinity();
  EXPECT_NE(decodeError(encode(inf)).find("(field camera.projection)"), std::string::npos);

  b = encode(CmdBatch{1, 0, Codec::kZstd, 3, Bytes{1, 2, 3}});
  b[20] = 4;
  EXPECT_EQ(decodeError(b), "noglp: CmdBatch: unknown codec id 4 at offset 20 (field codec)");
}

TEST(Noglp, TrailingBytesAreAnError) {
  Bytes b = encode(FrameEnd{1, 2, 3, 4});
  b.push_back(0);
  b.push_back(0);
  EXPECT_EQ(decodeError(b), "noglp: FrameEnd: 2 unexpected bytes after the message at offset 32");
}

TEST(Noglp, LongStringsAreClipped) {
  const std::string long_name(70000, 'n');
  const auto back = decode(encode(Ready{long_name, 5}), nullptr);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(std::get<Ready>(*back).node.size(), kMaxStringBytes);
  EXPECT_EQ(std::get<Ready>(*back).frame, 5u);
}

TEST(Noglp, RandomBytesNeverCrash) {
  std::mt19937 rng(11);
  for (int i = 0; i < 20000; ++i) {
    Bytes b(rng() % 64);
    for (auto& x : b) x = static_cast<uint8_t>(rng());
    if (b.size() >= 8 && (i % 2)) {  // valid header half of the time, to reach the bodies
      b[0] = 'N', b[1] = 'G', b[2] = 'L', b[3] = '1', b[4] = 1;
      b[5] = static_cast<uint8_t>(1 + rng() % 6);
    }
    std::string error;
    (void)decode(b, &error);
  }
}

}  // namespace
}  // namespace glcave::noglp
