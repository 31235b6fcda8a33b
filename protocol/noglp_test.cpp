#include "protocol/noglp.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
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
      CmdBatch{2, 2, Codec::kZstd, 50, Bytes{9, 8, 7}, true, 4, 0xdeadbeef},
      CmdBatch{2, 3, Codec::kLz4, 0, Bytes{}, true, 0, 0},
      FrameEnd{2, 2, 57, 100},
      Ready{"wall-front", 99},
      Ready{"", 0},
      Bye{"master shutting down"},
      Bye{""},
      Control{Control::Kind::kState,
              1234,
              7,
              "console",
              true,
              {0.1f, 0, -0.25f, 30},
              StereoOverride::kSideBySide,
              "",
              0},
      Control{
          Control::Kind::kState, 1, 1, "", false, {0, 0, 0, 0}, StereoOverride::kConfigured, "", 0},
      Control{Control::Kind::kRestart,
              99,
              8,
              "console",
              false,
              {0, 0, 0, 0},
              StereoOverride::kConfigured,
              "front",
              0xdeadbeef},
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
    const auto* batch = std::get_if<CmdBatch>(&m);
    const size_t min_ok = batch ? (batch->chained ? 33 : 25) : full.size();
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

FrameBegin beginWithHands(bool camera) {
  FrameBegin b = sampleBegin(7, camera);
  b.tracked.push_back(
      {static_cast<uint8_t>(Body::kLeftHand), {{-0.2f, 1.2f, -0.3f}, {0, 0, 0, 1}}});
  b.tracked.push_back(
      {static_cast<uint8_t>(Body::kRightHand), {{0.25f, 1.1f, -0.35f}, {0.5f, 0.5f, 0.5f, 0.5f}}});
  return b;
}

TEST(Noglp, TrackedBodiesRoundTripAndAreOptionalOnTheWire) {
  for (bool camera : {false, true}) {
    FrameBegin b = beginWithHands(camera);
    Bytes bytes = encode(b);
    EXPECT_EQ(bytes.size(), encode(sampleBegin(7, camera)).size() + 1 + 2 * 29);
    std::string error;
    auto back = decode(bytes, &error);
    ASSERT_TRUE(back) << error;
    EXPECT_EQ(std::get<FrameBegin>(*back), b);
  }
  // None: the older message exactly (53 bytes without a camera), and it decodes with none.
  EXPECT_EQ(encode(sampleBegin(7, false)).size(), 53u);
  EXPECT_EQ(bodyName(1), "left hand");
  EXPECT_EQ(bodyName(2), "right hand");
  EXPECT_EQ(bodyName(9), "body 9");
}

TEST(Noglp, BadTrackedBodiesAreNamed) {
  const Bytes full = encode(beginWithHands(false));
  // Cut anywhere inside the tracked part (after its count byte at 53): truncated, named.
  for (size_t n = 54; n < full.size(); ++n) {
    std::string e = decodeError(Bytes(full.begin(), full.begin() + n));
    EXPECT_NE(e.find("noglp: FrameBegin: truncated at offset"), std::string::npos) << e;
    EXPECT_NE(e.find("(field tracked."), std::string::npos) << e;
  }
  Bytes b = full;
  b[53] = 0;  // no bodies: the first body id is read as the stereo override, the rest is left
  EXPECT_NE(decodeError(b).find("unexpected bytes after the message"), std::string::npos);
  b[53] = 9;
  EXPECT_EQ(decodeError(b),
            "noglp: FrameBegin: value 9 is not 0..8 at offset 53 (field tracked_count)");
  b = full;
  b[54] = 0;
  EXPECT_EQ(decodeError(b), "noglp: FrameBegin: body id 0 at offset 54 (field tracked.body)");
  FrameBegin nan = beginWithHands(false);
  nan.tracked[1].pose.orientation[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(decodeError(encode(nan)).find("non-finite value at offset"), std::string::npos);
  b = full;
  b.push_back(9);  // after the bodies comes only the stereo override
  EXPECT_NE(decodeError(b).find("value 9 is not 1..4"), std::string::npos);
  b.back() = 1;
  b.push_back(1);
  EXPECT_NE(decodeError(b).find("1 unexpected bytes after the message"), std::string::npos);
  // More than kMaxTracked are not written (the first eight go).
  FrameBegin many = sampleBegin(1, false);
  for (int k = 0; k < 12; ++k) many.tracked.push_back({uint8_t(k + 1), {}});
  auto back = decode(encode(many), nullptr);
  ASSERT_TRUE(back);
  EXPECT_EQ(std::get<FrameBegin>(*back).tracked.size(), kMaxTracked);
}

TEST(Noglp, StereoOverrideFollowsTheTrackedBodiesOnlyWhenSet) {
  FrameBegin plain = sampleBegin(7, false);
  FrameBegin sbs = plain;
  sbs.stereo = StereoOverride::kSideBySide;
  Bytes bytes = encode(sbs);
  ASSERT_EQ(bytes.size(), 53u + 1 + 1);  // a tracked count of 0, then the mode
  EXPECT_EQ(bytes[53], 0);
  EXPECT_EQ(bytes[54], 2);
  std::string error;
  auto back = decode(bytes, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(std::get<FrameBegin>(*back), sbs);
  FrameBegin both = beginWithHands(true);
  both.stereo = StereoOverride::kAnaglyph;
  back = decode(encode(both), &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(std::get<FrameBegin>(*back), both);
  EXPECT_EQ(encode(both).size(), encode(beginWithHands(true)).size() + 1);
  // Bad values: a mode past the last, the 0 that is never written, a count 0 with nothing
  // after it.
  Bytes b = bytes;
  b[54] = 5;
  EXPECT_EQ(decodeError(b),
            "noglp: FrameBegin: value 5 is not 1..4 (written only when set) at offset 54 "
            "(field stereo)");
  b[54] = 0;
  EXPECT_NE(decodeError(b).find("value 0 is not 1..4"), std::string::npos);
  b.pop_back();
  EXPECT_EQ(decodeError(b),
            "noglp: FrameBegin: 0 with no stereo override after it at offset 53 (field "
            "tracked_count)");
}

TEST(Noglp, BadControlFieldsAreNamed) {
  Control c{Control::Kind::kState, 5,  1, "console", true, {0, 0, 0, 0},
            StereoOverride::kMono, "", 0};
  Bytes b = encode(c);
  // Layout: kind at 8, seen_frame 9, counter 17, from (str16 "console") 21..29, paused 30,
  // head_offset 31..46, stereo 47.
  ASSERT_EQ(b.size(), 48u);
  Bytes bad = b;
  bad[8] = 3;
  EXPECT_EQ(decodeError(bad), "noglp: Control: value 3 is not 1 or 2 at offset 8 (field kind)");
  bad = b;
  bad[30] = 2;
  EXPECT_EQ(decodeError(bad), "noglp: Control: value 2 is not 0 or 1 at offset 30 (field paused)");
  bad = b;
  bad[47] = 9;
  EXPECT_EQ(decodeError(bad), "noglp: Control: value 9 is not 0..4 at offset 47 (field stereo)");
  c.head_offset[3] = std::numeric_limits<float>::infinity();
  EXPECT_NE(decodeError(encode(c)).find("non-finite value at offset"), std::string::npos);
  Control r{Control::Kind::kRestart, 5, 1, "", false, {}, StereoOverride::kConfigured, "", 1};
  EXPECT_NE(decodeError(encode(r)).find("(field node)"), std::string::npos);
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

// ---- FrameWriter / FrameReader ----

struct Wire {
  std::vector<Bytes> messages;
  FrameWriter::Sink sink() {
    return [this](Bytes&& m) { messages.push_back(std::move(m)); };
  }
  std::vector<Message> decoded() const {
    std::vector<Message> out;
    for (const Bytes& b : messages) {
      std::string error;
      auto m = decode(b, &error);
      EXPECT_TRUE(m.has_value()) << error;
      if (m) out.push_back(std::move(*m));
    }
    return out;
  }
};

Bytes commandBytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  uint8_t v = 0;
  for (auto& x : b) x = (rng() % 4 == 0) ? static_cast<uint8_t>(rng()) : v++;
  return b;
}

struct Collected {
  std::vector<FrameReader::Frame> frames;
  std::vector<std::string> errors;
  FrameReader reader{[this](FrameReader::Frame&& f) { frames.push_back(std::move(f)); }};
  void feed(const Bytes& b) {
    std::string error;
    if (!reader.feed(b, &error)) {
      EXPECT_FALSE(error.empty());
      EXPECT_EQ(error.find('\n'), std::string::npos);
      errors.push_back(error);
    }
  }
  void feedAll(const std::vector<Bytes>& all) {
    for (const Bytes& b : all) feed(b);
  }
};

TEST(FrameWriter, SmallFrameIsOneBatch) {
  Wire wire;
  FrameWriter w({Codec::kZstd, 3}, wire.sink(), {.small_frame_bytes = 0});
  w.writeHello("master");
  ASSERT_TRUE(w.beginFrame(sampleBegin(1, true)));
  const Bytes cmd = commandBytes(100, 1);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(w.append(cmd, 2));
  ASSERT_TRUE(w.endFrame());
  const auto msgs = wire.decoded();
  ASSERT_EQ(msgs.size(), 4u);
  const auto& hello = std::get<Hello>(msgs[0]);
  EXPECT_EQ(hello.codec, "zstd:3");
  EXPECT_EQ(hello.max_batch_bytes, kDefaultBatchThreshold);
  EXPECT_EQ(hello.master_name, "master");
  EXPECT_EQ(std::get<FrameBegin>(msgs[1]), sampleBegin(1, true));
  const auto& batch = std::get<CmdBatch>(msgs[2]);
  EXPECT_EQ(batch.frame, 1u);
  EXPECT_EQ(batch.batch_index, 0u);
  EXPECT_EQ(batch.codec, Codec::kZstd);
  EXPECT_EQ(batch.raw_length, 1000u);
  EXPECT_EQ(std::get<FrameEnd>(msgs[3]), (FrameEnd{1, 1, 20, 1000}));
}

TEST(FrameWriter, EmptyFrameHasNoBatches) {
  Wire wire;
  FrameWriter w({Codec::kLz4, 0}, wire.sink(), {.small_frame_bytes = 0});
  ASSERT_TRUE(w.beginFrame(sampleBegin(5, false)));
  ASSERT_TRUE(w.endFrame());
  const auto msgs = wire.decoded();
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(std::get<FrameEnd>(msgs[1]), (FrameEnd{5, 0, 0, 0}));
}

TEST(FrameWriter, CutsBatchesAtTheThresholdWhileRecording) {
  Wire wire;
  FrameWriter w({Codec::kLz4, 0}, wire.sink(), {.batch_threshold = 1000});
  ASSERT_TRUE(w.beginFrame(sampleBegin(1, false)));
  const Bytes cmd = commandBytes(300, 2);
  ASSERT_TRUE(w.append(cmd, 1));
  ASSERT_TRUE(w.append(cmd, 1));
  ASSERT_TRUE(w.append(cmd, 1));
  EXPECT_EQ(wire.messages.size(), 0u);  // 900 bytes pending, FrameBegin with the first batch
  ASSERT_TRUE(w.append(cmd, 1));        // would pass 1000: the 900 go out first
  EXPECT_EQ(wire.messages.size(), 2u);
  const Bytes upload = commandBytes(3500, 3);
  ASSERT_TRUE(w.append(upload, 1));  // 300 pending + 3500: cut 300, then 3 x 1000, keep 500
  EXPECT_EQ(wire.messages.size(), 6u);
  ASSERT_TRUE(w.endFrame());
  const auto msgs = wire.decoded();
  ASSERT_EQ(msgs.size(), 8u);
  std::vector<uint32_t> sizes;
  for (size_t i = 1; i + 1 < msgs.size(); ++i) {
    const auto& b = std::get<CmdBatch>(msgs[i]);
    EXPECT_EQ(b.batch_index, i - 1);
    sizes.push_back(b.raw_length);
  }
  EXPECT_EQ(sizes, (std::vector<uint32_t>{900, 300, 1000, 1000, 1000, 500}));
  EXPECT_EQ(std::get<FrameEnd>(msgs.back()), (FrameEnd{1, 6, 5, 4700}));
  EXPECT_EQ(w.stats().batches, 6u);
  EXPECT_EQ(w.stats().raw_bytes, 4700u);
}

TEST(FrameWriter, MisuseIsRefused) {
  Wire wire;
  FrameWriter w({Codec::kNone, 0}, wire.sink(), {.small_frame_bytes = 0});
  EXPECT_FALSE(w.append(Bytes{1}, 1));
  EXPECT_FALSE(w.endFrame());
  ASSERT_TRUE(w.beginFrame(sampleBegin(3, false)));
  EXPECT_FALSE(w.beginFrame(sampleBegin(4, false)));  // frame already open
  ASSERT_TRUE(w.endFrame());
  EXPECT_FALSE(w.beginFrame(sampleBegin(3, false)));  // not increasing
  EXPECT_FALSE(w.beginFrame(sampleBegin(2, false)));
  EXPECT_TRUE(w.beginFrame(sampleBegin(4, false)));
  EXPECT_EQ(wire.messages.size(), 2u);  // frame 4's FrameBegin waits for its first batch
}

TEST(FrameWriter, ThresholdIsClamped) {
  Wire wire;
  EXPECT_EQ(FrameWriter({Codec::kNone, 0}, wire.sink(), {.batch_threshold = 0}).batchThreshold(),
            1u);
  EXPECT_EQ(FrameWriter({Codec::kNone, 0}, wire.sink(), {.batch_threshold = size_t{1} << 40})
                .batchThreshold(),
            kHardMaxBatchBytes);
}

TEST(FrameReader, WriterToReaderAllCodecs) {
  for (const char* name : {"none", "lz4", "zlib:1", "zlib:9", "zstd:1", "zstd:19"}) {
    SCOPED_TRACE(name);
    Wire wire;
    FrameWriter w(*parseCodecSpec(name, nullptr), wire.sink(), {.batch_threshold = 4096});
    w.writeHello("m");
    std::vector<Bytes> expected;
    for (uint64_t f = 1; f <= 4; ++f) {
      ASSERT_TRUE(w.beginFrame(sampleBegin(f * 10, f % 2 == 0)));
      Bytes all;
      for (int i = 0; i < 20; ++i) {
        const Bytes cmd =
            commandBytes(static_cast<size_t>(i) * i * 13 % 3000, uint32_t(f * 100 + i));
        w.append(cmd, 1);
        all.insert(all.end(), cmd.begin(), cmd.end());
      }
      ASSERT_TRUE(w.endFrame());
      expected.push_back(all);
    }
    Collected c;
    c.feedAll(wire.messages);
    EXPECT_TRUE(c.errors.empty()) << c.errors.front();
    ASSERT_EQ(c.frames.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(c.frames[i].begin, sampleBegin((i + 1) * 10, (i + 1) % 2 == 0));
      EXPECT_EQ(c.frames[i].commands, expected[i]);
      EXPECT_EQ(c.frames[i].command_count, 20u);
      EXPECT_EQ(c.frames[i].raw_bytes, expected[i].size());
      EXPECT_GT(c.frames[i].batch_count, 1u);
    }
    ASSERT_TRUE(c.reader.hello().has_value());
    EXPECT_EQ(c.reader.hello()->codec, name);
    EXPECT_EQ(c.reader.maxBatchBytes(), 4096u);
  }
}

// Builds a stream by hand so violations can be injected.
struct Stream {
  std::vector<Bytes> m;
  Stream& hello(uint32_t max_batch = 1 << 20) {
    m.push_back(encode(Hello{kProtocolVersion, "lz4", max_batch, 0, "m"}));
    return *this;
  }
  Stream& begin(uint64_t f) {
    m.push_back(encode(sampleBegin(f, false)));
    return *this;
  }
  Stream& batch(uint64_t f, uint32_t index, const Bytes& raw, Codec codec = Codec::kLz4) {
    CmdBatch b{f, index, codec, static_cast<uint32_t>(raw.size()), {}};
    compress({codec, 0}, raw, b.payload);
    m.push_back(encode(b));
    return *this;
  }
  Stream& raw(CmdBatch b) {
    m.push_back(encode(b));
    return *this;
  }
  Stream& end(uint64_t f, uint32_t batches, uint64_t raw_bytes, uint32_t commands = 1) {
    m.push_back(encode(FrameEnd{f, batches, commands, raw_bytes}));
    return *this;
  }
  // A good frame of two 10-byte batches.
  Stream& good(uint64_t f) {
    return begin(f).batch(f, 0, Bytes(10, 1)).batch(f, 1, Bytes(10, 2)).end(f, 2, 20);
  }
};

// Feeds `s`; expects exactly the frames `delivered` and one error containing `what`.
void expectViolation(const Stream& s, const std::vector<uint64_t>& delivered,
                     const std::string& what) {
  Collected c;
  c.feedAll(s.m);
  std::vector<uint64_t> got;
  for (const auto& f : c.frames) got.push_back(f.begin.frame);
  EXPECT_EQ(got, delivered) << what;
  ASSERT_EQ(c.errors.size(), 1u) << what << (c.errors.empty() ? "" : ": " + c.errors[0]);
  EXPECT_NE(c.errors[0].find(what), std::string::npos) << c.errors[0];
  EXPECT_FALSE(c.reader.inFrame());
}

TEST(FrameReader, HelloIsOptional) {
  Collected c;
  c.feedAll(Stream().good(1).good(2).m);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.reader.maxBatchBytes(), kHardMaxBatchBytes);
}

TEST(FrameReader, FrameNumbersMustIncrease) {
  expectViolation(Stream().good(5).good(5).good(6), {5, 6},
                  "noglp: frame 5: frame number not greater than the previous frame 5");
  expectViolation(Stream().good(5).good(3).good(7), {5, 7}, "previous frame 5");
}

TEST(FrameReader, BatchIndicesMustBeConsecutive) {
  expectViolation(Stream()
                      .good(1)
                      .begin(2)
                      .batch(2, 0, Bytes(5, 0))
                      .batch(2, 2, Bytes(5, 0))
                      .end(2, 3, 15)
                      .good(3),
                  {1, 3},
                  "noglp: frame 2: CmdBatch 2 out of order, expected batch 1; frame discarded");
  expectViolation(Stream().begin(1).batch(1, 1, Bytes(5, 0)).end(1, 1, 5).good(2), {2},
                  "CmdBatch 1 out of order, expected batch 0");
}

TEST(FrameReader, BatchOfAnotherFrame) {
  expectViolation(Stream().begin(1).batch(9, 0, Bytes(5, 0)).end(1, 1, 5).good(2), {2},
                  "noglp: frame 1: CmdBatch 0 belongs to frame 9");
}

TEST(FrameReader, RawLengthLimits) {
  expectViolation(Stream().hello(64).begin(1).batch(1, 0, Bytes(65, 0)).end(1, 1, 65).good(2), {2},
                  "CmdBatch 0 raw length 65 exceeds the max batch of 64 bytes");
  // Without a Hello the hard cap applies (the payload is never decompressed).
  expectViolation(Stream()
                      .begin(1)
                      .raw(CmdBatch{1, 0, Codec::kZstd, kHardMaxBatchBytes + 1, Bytes{1}})
                      .end(1, 1, 5)
                      .good(2),
                  {2}, "exceeds the max batch of 67108864 bytes");
}

TEST(FrameReader, FrameSizeLimit) {
  Collected c;
  c.reader = FrameReader([&](FrameReader::Frame&& f) { c.frames.push_back(std::move(f)); },
                         {.max_frame_bytes = 15});
  c.feedAll(Stream().good(1).good(2).m);  // 20 bytes each
  EXPECT_TRUE(c.frames.empty());
  ASSERT_EQ(c.errors.size(), 2u);
  EXPECT_NE(c.errors[0].find("past its limit of 15 raw bytes"), std::string::npos);
}

TEST(FrameReader, CorruptBatchPayload) {
  CmdBatch bad{1, 0, Codec::kZstd, 10, Bytes{1, 2, 3, 4, 5, 6, 7, 8, 9}};
  expectViolation(Stream().begin(1).raw(bad).end(1, 1, 10).good(2), {2},
                  "noglp: frame 1: CmdBatch 0: zstd: corrupt");
  CmdBatch wrong_len{1, 0, Codec::kNone, 10, Bytes(9, 0)};
  expectViolation(Stream().begin(1).raw(wrong_len).end(1, 1, 10).good(2), {2},
                  "none: payload is 9 bytes, raw length says 10");
}

TEST(FrameReader, FrameEndMustMatch) {
  expectViolation(Stream().begin(1).batch(1, 0, Bytes(5, 0)).end(2, 1, 5).good(3), {3},
                  "noglp: frame 1: FrameEnd belongs to frame 2");
  expectViolation(Stream().begin(1).batch(1, 0, Bytes(5, 0)).end(1, 2, 5).good(3), {3},
                  "FrameEnd says 2 batches, 1 arrived");
  expectViolation(Stream().begin(1).batch(1, 0, Bytes(5, 0)).end(1, 1, 6).good(3), {3},
                  "FrameEnd says 6 raw bytes, batches held 5");
}

TEST(FrameReader, MissingFrameEndResyncsAtNextFrameBegin) {
  // Frame 2 is reported, frame 3 (whose FrameBegin revealed the problem) is kept.
  expectViolation(Stream().good(1).begin(2).batch(2, 0, Bytes(5, 0)).good(3), {1, 3},
                  "noglp: frame 2: FrameBegin of frame 3 before FrameEnd");
}

TEST(FrameReader, MessagesOutsideAFrame) {
  expectViolation(Stream().good(1).batch(1, 0, Bytes(5, 0)).good(2), {1, 2},
                  "noglp: frame 1: CmdBatch 0 outside a frame");
  expectViolation(Stream().end(7, 0, 0).good(8), {8}, "noglp: frame 7: FrameEnd outside a frame");
}

TEST(FrameReader, RestOfADiscardedFrameIsSkippedQuietly) {
  Stream s;
  s.begin(1).batch(1, 1, Bytes(5, 0)).batch(1, 2, Bytes(5, 0)).batch(1, 3, Bytes(5, 0));
  s.end(1, 4, 20).good(2);
  Collected c;
  c.feedAll(s.m);
  EXPECT_EQ(c.errors.size(), 1u);
  EXPECT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.reader.stats().skipped, 3u);
  EXPECT_EQ(c.reader.stats().frames_discarded, 1u);
}

TEST(FrameReader, UndecodableMessageDiscardsTheFrame) {
  Stream s;
  s.begin(1).batch(1, 0, Bytes(5, 0));
  Bytes junk = encode(FrameEnd{1, 1, 1, 5});
  junk.pop_back();
  s.m.push_back(junk);
  s.good(2);
  expectViolation(s, {2}, "noglp: frame 1: noglp: FrameEnd: truncated at offset 24");
}

TEST(FrameReader, HelloRules) {
  Stream bad_version;
  bad_version.m.push_back(encode(Hello{2, "lz4", 100, 0, "m"}));
  bad_version.good(1);
  expectViolation(bad_version, {1}, "Hello from \"m\" rejected: protocol version 2");

  Stream bad_codec;
  bad_codec.m.push_back(encode(Hello{1, "brotli", 100, 0, "m"}));
  expectViolation(bad_codec, {}, "unknown codec \"brotli\"");

  Stream bad_max;
  bad_max.m.push_back(encode(Hello{1, "lz4", 0, 0, "m"}));
  expectViolation(bad_max, {}, "max batch 0 bytes");

  // Hello inside a frame: the frame is discarded, the new session starts (numbers restart).
  expectViolation(Stream().good(10).begin(11).hello().good(1), {10, 1},
                  "noglp: frame 11: Hello before FrameEnd");
}

TEST(FrameReader, ByeAndReady) {
  Collected c;
  int byes = 0;
  c.reader.onBye([&](const Bye& b) {
    EXPECT_EQ(b.reason, "done");
    ++byes;
  });
  Stream s;
  s.good(1);
  s.m.push_back(encode(Ready{"n", 1}));
  s.m.push_back(encode(Bye{"done"}));
  c.feedAll(s.m);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_EQ(byes, 1);
  EXPECT_EQ(c.reader.stats().ignored, 1u);

  Stream early;
  early.begin(1);
  early.m.push_back(encode(Bye{"crash"}));
  expectViolation(early, {}, "noglp: frame 1: Bye before FrameEnd");
}

TEST(FrameReader, RandomStreamsNeverCrashAndRecover) {
  // Take a valid stream, damage it at random, then append good frames: the reader must
  // deliver the good tail.
  std::mt19937 rng(21);
  for (int trial = 0; trial < 300; ++trial) {
    Wire wire;
    FrameWriter w({Codec::kLz4, 0}, wire.sink(), {.batch_threshold = 256});
    for (uint64_t f = 1; f <= 5; ++f) {
      w.beginFrame(sampleBegin(f, false));
      w.append(commandBytes(rng() % 2000, static_cast<uint32_t>(rng())), 3);
      w.endFrame();
    }
    auto msgs = wire.messages;
    for (int k = 0; k < 3; ++k) {
      const size_t i = rng() % msgs.size();
      switch (rng() % 4) {
        case 0:
          msgs.erase(msgs.begin() + static_cast<long>(i));
          break;
        case 1:
          msgs.insert(msgs.begin() + static_cast<long>(i), msgs[rng() % msgs.size()]);
          break;
        case 2:
          if (!msgs[i].empty()) msgs[i][rng() % msgs[i].size()] ^= 0x5a;
          break;
        default:
          msgs[i].resize(rng() % (msgs[i].size() + 1));
          break;
      }
    }
    Collected c;
    c.feedAll(msgs);
    const size_t before = c.frames.size();
    const uint64_t top = std::numeric_limits<uint64_t>::max();
    c.feedAll(Stream().good(top - 1).good(top).m);
    ASSERT_EQ(c.frames.size(), before + 2) << "trial " << trial;
    EXPECT_EQ(c.frames.back().commands.size(), 20u);
  }
}

// ---- chained batches (docs/noglp.md "Chained batches") ----

TEST(Noglp, ChainedBatchLayout) {
  const CmdBatch b{0x0102030405060708ull, 5,    Codec::kZlib, 0x11223344,
                   Bytes{0xAB, 0xCD},     true, 0x01020304,   0xA1B2C3D4};
  const Bytes bytes = encode(b);
  ASSERT_EQ(bytes.size(), 33u + 2);
  EXPECT_EQ(bytes[20], 0x82);  // codec id 2 with the chained bit
  EXPECT_EQ(bytes[21], 0x44);  // raw_length
  EXPECT_EQ(bytes[25], 0x04);  // chain_index
  EXPECT_EQ(bytes[29], 0xD4);  // check
  EXPECT_EQ(bytes[33], 0xAB);  // payload
  auto back = decode(bytes, nullptr);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(std::get<CmdBatch>(*back), b);
  // An unchained batch is the older message, byte for byte.
  EXPECT_EQ(encode(CmdBatch{1, 0, Codec::kLz4, 3, Bytes{1}})[20], 0x01);
}

TEST(Noglp, BadChainedBatchFieldsAreNamed) {
  Bytes none = encode(CmdBatch{1, 0, Codec::kNone, 1, Bytes{1}, true, 0, 0});
  EXPECT_EQ(decodeError(none),
            "noglp: CmdBatch: codec none is never chained at offset 20 (field codec)");
  Bytes unknown = encode(CmdBatch{1, 0, Codec::kLz4, 1, Bytes{1}, true, 0, 0});
  unknown[20] = 0x84;
  EXPECT_EQ(decodeError(unknown), "noglp: CmdBatch: unknown codec id 4 at offset 20 (field codec)");
  unknown[20] = 0x11;  // bits 4-5 are not flags
  EXPECT_EQ(decodeError(unknown),
            "noglp: CmdBatch: unknown codec id 17 at offset 20 (field codec)");
  const Bytes full = encode(CmdBatch{1, 0, Codec::kLz4, 1, Bytes{1}, true, 0, 0});
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 27)),
            "noglp: CmdBatch: truncated at offset 25 (field chain_index)");
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 31)),
            "noglp: CmdBatch: truncated at offset 29 (field check)");
}

// A writer's stream of `frames` frames whose commands barely change from frame to frame.
struct ChainStream {
  Wire wire;
  std::vector<Bytes> raw;                  // per frame
  std::vector<std::vector<size_t>> index;  // per frame: its messages in wire.messages
  FrameWriter w;
  ChainStream(CodecSpec codec, FrameWriter::Options o) : w(codec, wire.sink(), o) {}
  void frames(uint64_t first, uint64_t last, int64_t us_per_frame = 1000) {
    for (uint64_t f = first; f <= last; ++f) {
      const size_t at = wire.messages.size();
      FrameBegin b = sampleBegin(f, false);
      b.master_time_us = static_cast<int64_t>(f) * us_per_frame;
      w.beginFrame(b);
      Bytes all;
      for (int i = 0; i < 6; ++i) {
        Bytes cmd = commandBytes(700, static_cast<uint32_t>(i));
        cmd[3] = static_cast<uint8_t>(f);  // what changes per frame
        w.append(cmd, 1);
        all.insert(all.end(), cmd.begin(), cmd.end());
      }
      w.endFrame();
      raw.push_back(all);
      index.emplace_back();
      for (size_t k = at; k < wire.messages.size(); ++k) index.back().push_back(k);
    }
  }
  // The messages of frames [first, last] (1-based frame numbers as written from 1).
  std::vector<Bytes> messagesOf(uint64_t first, uint64_t last) const {
    std::vector<Bytes> out;
    for (uint64_t f = first; f <= last; ++f)
      for (size_t k : index[f - 1]) out.push_back(wire.messages[k]);
    return out;
  }
  CmdBatch batch(uint64_t f, size_t k) const {
    return std::get<CmdBatch>(*decode(wire.messages[index[f - 1][1 + k]], nullptr));
  }
};

std::vector<uint64_t> frameNumbers(const Collected& c) {
  std::vector<uint64_t> got;
  for (const auto& f : c.frames) got.push_back(f.begin.frame);
  return got;
}

std::vector<uint64_t> range(uint64_t a, uint64_t b) {
  std::vector<uint64_t> v;
  for (uint64_t f = a; f <= b; ++f) v.push_back(f);
  return v;
}

const char* const kChainCodecs[] = {"lz4", "zlib:6", "zstd:3"};

TEST(FrameReader, ChainAcrossFrames) {
  for (const char* name : kChainCodecs) {
    SCOPED_TRACE(name);
    ChainStream s(*parseCodecSpec(name, nullptr), {.batch_threshold = 1500});
    s.frames(1, 10);
    EXPECT_TRUE(s.w.chained());
    EXPECT_EQ(s.w.stats().fresh_contexts, 1u);
    // One chain: frame 1's first batch starts it, every later batch continues it.
    EXPECT_EQ(s.batch(1, 0).chain_index, 0u);
    EXPECT_TRUE(s.batch(1, 0).chained);
    EXPECT_EQ(s.batch(2, 0).chain_index, s.batch(1, 2).chain_index + 1);
    // A frame that repeats the last one (but for a byte per command) costs a few bytes.
    size_t first = 0, later = 0;
    for (size_t k = 0; k < 3; ++k) {
      first += s.batch(1, k).payload.size();
      later += s.batch(9, k).payload.size();
    }
    EXPECT_LT(later * 4, first) << later << " vs " << first;
    Collected c;
    c.feedAll(s.wire.messages);
    EXPECT_TRUE(c.errors.empty()) << c.errors.front();
    ASSERT_EQ(frameNumbers(c), range(1, 10));
    for (size_t i = 0; i < 10; ++i) EXPECT_EQ(c.frames[i].commands, s.raw[i]);
  }
}

TEST(FrameWriter, FreshContextEveryNFramesEverySecondAndOnRequest) {
  ChainStream s({Codec::kLz4, 0},
                {.chain_frames = 4, .chain_us = 1'000'000, .small_frame_bytes = 0});
  s.frames(1, 9);  // 1 ms per frame: fresh at 1, 5, 9
  EXPECT_EQ(s.batch(1, 0).chain_index, 0u);
  EXPECT_EQ(s.batch(5, 0).chain_index, 0u);
  EXPECT_EQ(s.batch(9, 0).chain_index, 0u);
  EXPECT_NE(s.batch(8, 0).chain_index, 0u);
  s.w.restartChain();  // a journal was cut at the end of frame 9
  s.frames(10, 11);
  EXPECT_EQ(s.batch(10, 0).chain_index, 0u);
  EXPECT_NE(s.batch(11, 0).chain_index, 0u);
  EXPECT_EQ(s.w.stats().fresh_contexts, 4u);

  ChainStream slow({Codec::kZstd, 3},
                   {.chain_frames = 60, .chain_us = 1'000'000, .small_frame_bytes = 0});
  slow.frames(1, 5, 400'000);  // 0.4 s per frame: fresh at 0.4 s, 1.6 s (after 1.2 s)
  EXPECT_EQ(slow.batch(1, 0).chain_index, 0u);
  EXPECT_NE(slow.batch(3, 0).chain_index, 0u);
  EXPECT_EQ(slow.batch(4, 0).chain_index, 0u);

  ChainStream off({Codec::kZlib, 6}, {.chain_frames = 0, .small_frame_bytes = 0});
  off.frames(1, 3);
  EXPECT_FALSE(off.w.chained());
  EXPECT_FALSE(off.batch(2, 0).chained);
  EXPECT_EQ(off.wire.messages[off.index[1][1]][20], 0x02);  // the unchained byte
  Collected c;
  c.feedAll(off.wire.messages);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_EQ(frameNumbers(c), range(1, 3));

  ChainStream none({Codec::kNone, 0}, {});
  none.frames(1, 2);
  EXPECT_FALSE(none.w.chained());
}

TEST(FrameReader, JoiningMidChainSkipsToTheNextFreshContext) {
  for (const char* name : kChainCodecs) {
    SCOPED_TRACE(name);
    ChainStream s(*parseCodecSpec(name, nullptr), {.batch_threshold = 1500, .chain_frames = 5});
    s.frames(1, 12);  // fresh at 1, 6, 11
    Collected c;
    c.feedAll(s.messagesOf(3, 12));
    ASSERT_EQ(c.errors.size(), 1u);  // reported once, not once per frame
    EXPECT_NE(c.errors[0].find("noglp: frame 3: CmdBatch 0 continues a compression context"),
              std::string::npos)
        << c.errors[0];
    EXPECT_NE(c.errors[0].find("skipping frames until a batch that starts a fresh context"),
              std::string::npos);
    EXPECT_EQ(frameNumbers(c), range(6, 12));
    EXPECT_EQ(c.reader.stats().frames_unsynced, 3u);
    for (size_t i = 0; i < c.frames.size(); ++i) EXPECT_EQ(c.frames[i].commands, s.raw[5 + i]);
  }
}

TEST(FrameReader, DiscardedFrameMidChainSkipsToTheNextFreshContext) {
  for (const char* name : kChainCodecs) {
    SCOPED_TRACE(name);
    ChainStream s(*parseCodecSpec(name, nullptr), {.batch_threshold = 1500, .chain_frames = 5});
    s.frames(1, 12);
    // Frame 3 loses its last batch: its FrameEnd discards it, and frames 4 and 5 continue a
    // context this reader no longer has.
    auto msgs = s.messagesOf(1, 12);
    const size_t last_batch_of_3 = s.index[0].size() + s.index[1].size() + s.index[2].size() - 2;
    ASSERT_TRUE(std::get<CmdBatch>(*decode(msgs[last_batch_of_3], nullptr)).frame == 3);
    msgs.erase(msgs.begin() + static_cast<long>(last_batch_of_3));
    Collected c;
    c.feedAll(msgs);
    ASSERT_EQ(c.errors.size(), 2u);
    EXPECT_NE(c.errors[0].find("noglp: frame 3: FrameEnd says"), std::string::npos) << c.errors[0];
    EXPECT_NE(c.errors[1].find("noglp: frame 4: CmdBatch 0 continues a compression context"),
              std::string::npos)
        << c.errors[1];
    std::vector<uint64_t> expect = {1, 2};
    for (uint64_t f = 6; f <= 12; ++f) expect.push_back(f);
    EXPECT_EQ(frameNumbers(c), expect);
    for (size_t i = 2; i < c.frames.size(); ++i) EXPECT_EQ(c.frames[i].commands, s.raw[3 + i]);
  }
}

TEST(FrameReader, LostFrameMidChainIsNoticedByTheChainIndex) {
  for (const char* name : kChainCodecs) {
    SCOPED_TRACE(name);
    ChainStream s(*parseCodecSpec(name, nullptr), {.batch_threshold = 1500, .chain_frames = 5});
    s.frames(1, 7);
    // Frame 3 never arrives at all: every message the reader gets is well formed.
    auto msgs = s.messagesOf(1, 2);
    for (auto& m : s.messagesOf(4, 7)) msgs.push_back(m);
    Collected c;
    c.feedAll(msgs);
    ASSERT_EQ(c.errors.size(), 1u);
    EXPECT_NE(c.errors[0].find("CmdBatch 0 is batch 9 of its compression context, this reader "
                               "expected batch 6 (a batch was lost)"),
              std::string::npos)
        << c.errors[0];
    EXPECT_EQ(frameNumbers(c), (std::vector<uint64_t>{1, 2, 6, 7}));
  }
}

TEST(FrameReader, CorruptedContinuationIsCaughtByItsCheck) {
  for (const char* name : kChainCodecs) {
    SCOPED_TRACE(name);
    ChainStream s(*parseCodecSpec(name, nullptr), {.batch_threshold = 1500, .chain_frames = 5});
    s.frames(1, 8);
    auto msgs = s.messagesOf(1, 8);
    const size_t k = s.index[0].size() + 2;  // frame 2's second batch
    ASSERT_EQ(std::get<CmdBatch>(*decode(msgs[k], nullptr)).frame, 2u);
    msgs[k][msgs[k].size() - 1] ^= 0x20;  // one bit of the payload
    Collected c;
    c.feedAll(msgs);
    ASSERT_EQ(c.errors.size(), 2u);
    EXPECT_NE(c.errors[0].find("noglp: frame 2: CmdBatch 1: payload check"), std::string::npos)
        << c.errors[0];
    EXPECT_NE(c.errors[0].find("(corrupted)"), std::string::npos);
    EXPECT_NE(c.errors[1].find("noglp: frame 3: CmdBatch 0 continues a compression context"),
              std::string::npos)
        << c.errors[1];
    EXPECT_EQ(frameNumbers(c), (std::vector<uint64_t>{1, 6, 7, 8}));
    for (size_t i = 1; i < c.frames.size(); ++i) EXPECT_EQ(c.frames[i].commands, s.raw[4 + i]);
  }
}

TEST(FrameReader, UnchainedAndChainedBatchesMix) {
  // Old recordings (every batch on its own) decode as before, and in the middle of a chain an
  // unchained batch neither needs nor breaks the context.
  ChainStream s({Codec::kLz4, 0}, {.batch_threshold = 1500});
  s.frames(1, 2);
  auto msgs = s.messagesOf(1, 2);
  Stream old;
  old.good(3);
  msgs.insert(msgs.end(), old.m.begin(), old.m.end());
  const size_t before = s.wire.messages.size();
  s.frames(4, 5);
  msgs.insert(msgs.end(), s.wire.messages.begin() + static_cast<long>(before),
              s.wire.messages.end());
  Collected c;
  c.feedAll(msgs);
  EXPECT_TRUE(c.errors.empty()) << c.errors.front();
  EXPECT_EQ(frameNumbers(c), (std::vector<uint64_t>{1, 2, 3, 4, 5}));
}

TEST(FrameReader, ANewSessionForgetsTheChain) {
  ChainStream a({Codec::kZstd, 3}, {.batch_threshold = 1500});
  a.frames(1, 3);
  ChainStream b({Codec::kZstd, 3}, {.batch_threshold = 1500});
  b.w.writeHello("second master");
  b.frames(1, 2);
  Collected c;
  c.feedAll(a.wire.messages);
  c.feedAll(b.wire.messages);
  EXPECT_TRUE(c.errors.empty()) << c.errors.front();
  EXPECT_EQ(frameNumbers(c), (std::vector<uint64_t>{1, 2, 3, 1, 2}));
}

TEST(FrameWriter, AppendReservedSendsWhatAppendSends) {
  // The same appends through append() and appendReserved(): the same messages, byte for byte,
  // for none (sent from the caller's buffer) and a chained codec (copied as usual).
  for (const char* name : {"none", "lz4"}) {
    SCOPED_TRACE(name);
    std::mt19937 rng(5);
    Wire plain, reserved;
    FrameWriter a(*parseCodecSpec(name, nullptr), plain.sink(), {.batch_threshold = 1000});
    FrameWriter b(*parseCodecSpec(name, nullptr), reserved.sink(), {.batch_threshold = 1000});
    Bytes buf(FrameWriter::kReservedHeader, 0xEE);
    for (uint64_t f = 1; f <= 4; ++f) {
      a.beginFrame(sampleBegin(f, false));
      b.beginFrame(sampleBegin(f, false));
      for (int i = 0; i < 12; ++i) {
        const size_t n = std::array<size_t, 6>{1, 10, 999, 1000, 1001, 3500}[rng() % 6];
        const Bytes cmd = commandBytes(n, static_cast<uint32_t>(rng()));
        ASSERT_TRUE(a.append(cmd, 1));
        buf.insert(buf.end(), cmd.begin(), cmd.end());
        ASSERT_TRUE(b.appendReserved(buf, 1));
        ASSERT_EQ(buf.size(), FrameWriter::kReservedHeader);
      }
      a.endFrame();
      b.endFrame();
    }
    EXPECT_EQ(reserved.messages, plain.messages);
    EXPECT_EQ(b.stats().payload_bytes, a.stats().payload_bytes);
    EXPECT_EQ(b.stats().batches, a.stats().batches);
    // Outside a frame the bytes are dropped, as append() drops them.
    buf.resize(FrameWriter::kReservedHeader + 5);
    EXPECT_FALSE(b.appendReserved(buf, 1));
    EXPECT_EQ(buf.size(), FrameWriter::kReservedHeader);
    Bytes short_buf(3);
    EXPECT_FALSE(b.appendReserved(short_buf, 1));
  }
}

struct ByteWriterHelper {
  static void put(Bytes& b, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
};

size_t compressedSize(CodecSpec spec, const Bytes& raw) {
  Bytes out;
  compress(spec, raw, out);
  return out.size();
}

// ---- SmallFrame (docs/noglp.md "SmallFrame") ----

SmallFrame sampleSmall(uint64_t frame, bool default_head, bool chained) {
  SmallFrame m;
  m.begin = default_head ? FrameBegin{} : sampleBegin(frame, true);
  m.begin.frame = frame;
  m.begin.master_time_us = 77;
  m.command_count = 3;
  m.batch = chained ? CmdBatch{frame, 0, Codec::kLz4, 40, Bytes{1, 2, 3}, true, 5, 0x01020304}
                    : CmdBatch{frame, 0, Codec::kLz4, 40, Bytes{1, 2, 3}};
  return m;
}

TEST(Noglp, SmallFrameLayoutAndRoundTrip) {
  const Bytes b = encode(sampleSmall(9, true, false));
  // header 8, frame 8, time 8, begin_length 2 (0), command_count 4, codec 1, raw_length 4.
  ASSERT_EQ(b.size(), 35u + 3);
  EXPECT_EQ(b[5], static_cast<uint8_t>(MessageType::kSmallFrame));
  EXPECT_EQ(b[8], 9);
  EXPECT_EQ(b[24], 0);
  EXPECT_EQ(b[25], 0);
  EXPECT_EQ(b[26], 3);     // command_count
  EXPECT_EQ(b[30], 0x01);  // lz4, unchained
  EXPECT_EQ(encode(sampleSmall(9, true, true)).size(), 43u + 3);
  SmallFrame empty;
  empty.begin.frame = empty.batch.frame = 4;
  EXPECT_EQ(encode(empty).size(), 35u);
  for (const SmallFrame& m : {sampleSmall(9, true, false), sampleSmall(9, false, true), empty}) {
    std::string error;
    const auto back = decode(encode(m), &error);
    ASSERT_TRUE(back.has_value()) << error;
    EXPECT_EQ(std::get<SmallFrame>(*back), m);
  }
  // The FrameBegin fields are those of a FrameBegin from its offset 24 on.
  const Bytes full = encode(sampleSmall(9, false, false));
  const Bytes begin = encode(sampleSmall(9, false, false).begin);
  EXPECT_EQ(full[24] | full[25] << 8, static_cast<int>(begin.size() - 24));
  EXPECT_TRUE(std::equal(begin.begin() + 24, begin.end(), full.begin() + 26));
}

TEST(Noglp, BadSmallFrameFieldsAreNamed) {
  const Bytes full = encode(sampleSmall(9, true, true));
  for (size_t n = kHeaderSize; n < 43; ++n) {
    const std::string e = decodeError(Bytes(full.begin(), full.begin() + static_cast<long>(n)));
    EXPECT_NE(e.find("noglp: SmallFrame: truncated at offset"), std::string::npos) << e;
  }
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 25)),
            "noglp: SmallFrame: truncated at offset 24 (field begin_length)");
  Bytes past = full;
  past[24] = 0xFF;
  EXPECT_EQ(decodeError(past),
            "noglp: SmallFrame: 255 bytes of FrameBegin fields pass the message's end at offset "
            "24 (field begin_length)");
  // The default head written out is not the one encoding of it.
  Bytes spelled;
  {
    const Bytes begin = encode(FrameBegin{});
    spelled.assign(full.begin(), full.begin() + 24);
    spelled.push_back(static_cast<uint8_t>(begin.size() - 24));
    spelled.push_back(0);
    spelled.insert(spelled.end(), begin.begin() + 24, begin.end());
    spelled.insert(spelled.end(), full.begin() + 26, full.end());
  }
  EXPECT_EQ(decodeError(spelled),
            "noglp: SmallFrame: the default head with nothing else is written as length 0 at "
            "offset 24 (field begin_length)");
  Bytes camera = spelled;
  camera[26 + 28] = 2;  // has_camera
  EXPECT_EQ(decodeError(camera),
            "noglp: SmallFrame: value 2 is not 0 or 1 at offset 52 (field has_camera) (the "
            "FrameBegin fields from offset 26 on; offsets as in a FrameBegin)");
  Bytes filtered = full;
  filtered[30] |= kFilteredBit;
  EXPECT_EQ(decodeError(filtered),
            "noglp: SmallFrame: a SmallFrame is never filtered at offset 30 (field codec)");
  SmallFrame empty;
  Bytes codec = encode(empty);
  codec[30] = 1;
  EXPECT_EQ(decodeError(codec),
            "noglp: SmallFrame: 0 (no commands) with a codec or payload (written as codec none, "
            "no payload) at offset 30 (field raw_length)");
}

TEST(FrameWriter, SmallFramesAreOneMessageEach) {
  for (const char* name : {"none", "lz4", "zlib:6", "zstd:3"}) {
    SCOPED_TRACE(name);
    Wire wire;
    FrameWriter w(*parseCodecSpec(name, nullptr), wire.sink(),
                  {.batch_threshold = 4096, .small_frame_bytes = 2000});
    std::vector<Bytes> expected;
    for (uint64_t f = 1; f <= 8; ++f) {
      FrameBegin b = sampleBegin(f, f == 3);
      if (f % 2) b.head = HeadPose{};
      ASSERT_TRUE(w.beginFrame(b));
      Bytes all;
      // Frame 5: 3000 bytes (above small_frame_bytes): the three messages. Frame 6: 9000
      // (cut while recording). Frame 7: no commands.
      const size_t n = f == 5 ? 3000 : f == 6 ? 9000 : f == 7 ? 0 : 600;
      if (n) {
        Bytes cmd = commandBytes(n, static_cast<uint32_t>(f));
        cmd[0] = static_cast<uint8_t>(f);
        ASSERT_TRUE(w.append(cmd, 2));
        all = cmd;
      }
      ASSERT_TRUE(w.endFrame());
      expected.push_back(all);
    }
    const auto msgs = wire.decoded();
    size_t small = 0;
    for (const auto& m : msgs) small += std::holds_alternative<SmallFrame>(m) ? 1 : 0;
    EXPECT_EQ(small, 6u);
    EXPECT_EQ(w.stats().small_frames, 6u);
    EXPECT_EQ(msgs.size(), 6u + 3 + 5);  // frame 6: FrameBegin, 3 batches, FrameEnd
    Collected c;
    c.feedAll(wire.messages);
    EXPECT_TRUE(c.errors.empty()) << c.errors[0];
    ASSERT_EQ(frameNumbers(c), range(1, 8));
    for (size_t i = 0; i < 8; ++i) {
      EXPECT_EQ(c.frames[i].commands, expected[i]) << i;
      EXPECT_EQ(c.frames[i].command_count, expected[i].empty() ? 0u : 2u);
      FrameBegin b = sampleBegin(i + 1, i + 1 == 3);
      if ((i + 1) % 2) b.head = HeadPose{};
      EXPECT_EQ(c.frames[i].begin, b);
    }
  }
}

TEST(FrameReader, SmallFramesFollowTheFrameRules) {
  Wire wire;
  FrameWriter w({Codec::kZstd, 3}, wire.sink(), {.chain_frames = 4});
  for (uint64_t f = 1; f <= 10; ++f) {
    w.beginFrame(sampleBegin(f, false));
    w.append(commandBytes(500, static_cast<uint32_t>(f % 3)), 1);
    w.endFrame();
  }
  ASSERT_EQ(wire.messages.size(), 10u);
  // Joining mid-chain (frame 3): skipped quietly after one line until frame 5's fresh context.
  Collected late;
  late.feedAll(std::vector<Bytes>(wire.messages.begin() + 2, wire.messages.end()));
  ASSERT_EQ(late.errors.size(), 1u);
  EXPECT_NE(late.errors[0].find("noglp: frame 3: CmdBatch 0 continues a compression context"),
            std::string::npos)
      << late.errors[0];
  EXPECT_EQ(frameNumbers(late), range(5, 10));
  // An old frame number is refused as a FrameBegin's is, and the reader goes on.
  Collected again;
  again.feedAll(wire.messages);
  again.feed(wire.messages[9]);
  ASSERT_EQ(again.errors.size(), 1u);
  EXPECT_NE(again.errors[0].find("frame number not greater than the previous frame 10"),
            std::string::npos);
  // A SmallFrame inside an open frame reports that frame and is taken as the next one.
  Collected open;
  open.feed(encode(sampleBegin(20, false)));
  SmallFrame sf;
  sf.begin.frame = 21;
  open.feed(encode(sf));
  ASSERT_EQ(open.errors.size(), 1u);
  EXPECT_NE(open.errors[0].find("noglp: frame 20: FrameBegin of frame 21 before FrameEnd"),
            std::string::npos);
  EXPECT_EQ(frameNumbers(open), (std::vector<uint64_t>{21}));
  // A corrupted payload discards the frame with the CmdBatch's error.
  SmallFrame bad;
  bad.begin.frame = 22;
  bad.batch = CmdBatch{22, 0, Codec::kLz4, 100, Bytes{0xFF, 0xFF}};
  open.feed(encode(bad));
  ASSERT_EQ(open.errors.size(), 2u);
  EXPECT_NE(open.errors[1].find("noglp: frame 22: CmdBatch 0:"), std::string::npos)
      << open.errors[1];
  EXPECT_EQ(frameNumbers(open), (std::vector<uint64_t>{21}));
}

// ---- filtered batches (docs/noglp.md "Filtered batches") ----

constexpr ImageUploadIds kIds{811, 827, 844};

// A record of a glTexImage2D-like upload: 8 u32 params, pointer tag n, n pixel bytes.
Bytes imageRecord(uint16_t id, uint32_t w, uint32_t h, uint32_t format, uint32_t bpp,
                  uint32_t seed) {
  const uint32_t n = w * h * bpp;
  Bytes r;
  ByteWriterHelper::put(r, id, 2);
  ByteWriterHelper::put(r, 0, 2);
  ByteWriterHelper::put(r, 36 + n, 4);
  const uint32_t width_at = id == 811 ? 12 : 16;
  for (uint32_t k = 0; k < 8; ++k) {
    uint32_t v = k == 6 ? format : k == 7 ? 0x1401 : 0;
    if (k * 4 == width_at) v = w;
    if (k * 4 == width_at + 4) v = h;
    ByteWriterHelper::put(r, v, 4);
  }
  ByteWriterHelper::put(r, n, 4);
  std::mt19937 rng(seed);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w * bpp; ++x)
      r.push_back(static_cast<uint8_t>(x / bpp * 3 + y * 2 + (x % bpp) * 40 + rng() % 3));
  return r;
}

TEST(Noglp, FilteredBatchLayoutAndRoundTrip) {
  CmdBatch b{1, 0, Codec::kZstd, 5000, Bytes{1, 2, 3}, true, 2, 7};
  b.filters = {{10, 3000, FilterKind::kImageGreen, 3, 300},
               {4000, 1000, FilterKind::kImage, 1, 10}};
  const Bytes bytes = encode(b);
  EXPECT_EQ(bytes.size(), 33u + 1 + 2 * kFilterRangeBytes + 3);
  EXPECT_EQ(bytes[20], 0x80 | kFilteredBit | 3);
  EXPECT_EQ(bytes[33], 2);  // filter_count
  std::string error;
  const auto back = decode(bytes, &error);
  ASSERT_TRUE(back.has_value()) << error;
  EXPECT_EQ(std::get<CmdBatch>(*back), b);
  b.chained = false;
  b.chain_index = b.check = 0;
  const auto plain = decode(encode(b), &error);
  ASSERT_TRUE(plain.has_value()) << error;
  EXPECT_EQ(std::get<CmdBatch>(*plain), b);
}

TEST(Noglp, BadFilterFieldsAreNamed) {
  CmdBatch b{1, 0, Codec::kLz4, 5000, Bytes{1}};
  b.filters = {{10, 3000, FilterKind::kImageGreen, 3, 300}};
  auto err = [&](const std::function<void(CmdBatch&)>& edit) {
    CmdBatch c = b;
    edit(c);
    return decodeError(encode(c));
  };
  EXPECT_EQ(err([](CmdBatch& c) { c.codec = Codec::kNone; }),
            "noglp: CmdBatch: codec none is never filtered at offset 20 (field codec)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].kind = static_cast<FilterKind>(9); }),
            "noglp: CmdBatch: filter range 0: unknown kind 9 at offset 25 (field filters)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].bpp = 2; }),
            "noglp: CmdBatch: filter range 0: bpp 2 is not 3 or 4 for image-green at offset 25 "
            "(field filters)");
  EXPECT_EQ(err([](CmdBatch& c) {
              c.filters[0] = {0, 90, FilterKind::kImage, 9, 9};
            }),
            "noglp: CmdBatch: filter range 0: bpp 9 is not 1..8 for image at offset 25 (field "
            "filters)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].row_bytes = 2; }),
            "noglp: CmdBatch: filter range 0: row_bytes 2 is less than bpp 3 at offset 25 (field "
            "filters)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].row_bytes = 0; }),
            "noglp: CmdBatch: filter range 0: row_bytes 0 is less than bpp 3 at offset 25 (field "
            "filters)");
  // Padded rows (row_bytes not a multiple of bpp: the alignment's padding) are valid.
  {
    CmdBatch c = b;
    c.filters[0] = {10, 3010, FilterKind::kImageGreen, 3, 301};
    std::string e;
    const auto back = decode(encode(c), &e);
    ASSERT_TRUE(back.has_value()) << e;
    EXPECT_EQ(std::get<CmdBatch>(*back), c);
  }
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].length = 3001; }),
            "noglp: CmdBatch: filter range 0: length 3001 is not a non-zero multiple of "
            "row_bytes 300 at offset 25 (field filters)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].offset = 2001; }),
            "noglp: CmdBatch: filter range 0: bytes 2001..5001 pass the batch's raw length 5000 "
            "at offset 25 (field filters)");
  EXPECT_EQ(err([](CmdBatch& c) { c.filters[0].offset = 0xFFFFFFFFu; }),
            "noglp: CmdBatch: filter range 0: bytes 4294967295..4294970295 pass the batch's raw "
            "length 5000 at offset 25 (field filters)");
  EXPECT_EQ(err([](CmdBatch& c) {
              c.filters.push_back({100, 300, FilterKind::kImage, 3, 300});
            }),
            "noglp: CmdBatch: filter range 1: offset 100 overlaps or precedes the range before it "
            "(ends at 3010) at offset 25 (field filters)");
  Bytes zero = encode(b);
  zero[25] = 0;
  EXPECT_EQ(decodeError(zero),
            "noglp: CmdBatch: value 0 is not 1..64 at offset 25 (field filter_count)");
  Bytes many = encode(b);
  many[25] = 65;
  EXPECT_EQ(decodeError(many),
            "noglp: CmdBatch: value 65 is not 1..64 at offset 25 (field filter_count)");
  const Bytes full = encode(b);
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 30)),
            "noglp: CmdBatch: truncated at offset 30 (field filter.length)");
  EXPECT_EQ(decodeError(Bytes(full.begin(), full.begin() + 25)),
            "noglp: CmdBatch: truncated at offset 25 (field filter_count)");
}

TEST(FrameReader, FilteredBatchesReplayExactly) {
  for (const char* name : {"none", "lz4", "zlib:6", "zstd:3"}) {
    for (uint32_t chain : {0u, 60u}) {
      SCOPED_TRACE(std::string(name) + " chain " + std::to_string(chain));
      Wire wire;
      FrameWriter::Options o{.batch_threshold = 200000, .chain_frames = chain};
      o.plan_filters = [](std::span<const uint8_t> raw, std::vector<FilterRange>& out) {
        planImageFilters(raw, kIds, out);
      };
      FrameWriter w(*parseCodecSpec(name, nullptr), wire.sink(), o);
      std::vector<Bytes> expected;
      size_t plain_payload = 0;
      for (uint64_t f = 1; f <= 3; ++f) {
        w.beginFrame(sampleBegin(f, false));
        Bytes all;  // a record of another command, then the three uploads
        ByteWriterHelper::put(all, 7, 2);
        ByteWriterHelper::put(all, 0, 2);
        ByteWriterHelper::put(all, 100, 4);
        const Bytes other = commandBytes(100, 1);
        all.insert(all.end(), other.begin(), other.end());
        const Bytes rgb = imageRecord(811, 64, 48, 0x1907, 3, static_cast<uint32_t>(f));
        const Bytes la = imageRecord(827, 80, 40, 0x190A, 2, 9);
        const Bytes rgba = imageRecord(844, 40, 30, 0x80E1, 4, 10);
        for (const Bytes* r : {&rgb, &la, &rgba}) all.insert(all.end(), r->begin(), r->end());
        w.append(all, 4);
        w.endFrame();
        expected.push_back(all);
        plain_payload += compressedSize(*parseCodecSpec(name, nullptr), all);
      }
      Collected c;
      c.feedAll(wire.messages);
      EXPECT_TRUE(c.errors.empty()) << c.errors[0];
      ASSERT_EQ(frameNumbers(c), range(1, 3));
      for (size_t i = 0; i < 3; ++i) EXPECT_EQ(c.frames[i].commands, expected[i]);
      if (std::string(name) == "none") {
        EXPECT_EQ(w.stats().filtered_batches, 0u);
        continue;
      }
      EXPECT_EQ(w.stats().filtered_batches, 3u);
      EXPECT_EQ(w.stats().filtered_bytes, 3u * (64 * 48 * 3 + 80 * 40 * 2 + 40 * 30 * 4));
      if (chain == 0) {
        EXPECT_LT(w.stats().payload_bytes, plain_payload);
      }
      // The table is under the check of a chained batch.
      if (chain) {
        Bytes bad = wire.messages[1];
        ASSERT_EQ(bad[5], static_cast<uint8_t>(MessageType::kCmdBatch));
        ASSERT_EQ(bad[34 + 8], static_cast<uint8_t>(FilterKind::kImageGreen));
        bad[34 + 8] = static_cast<uint8_t>(FilterKind::kImage);  // range 0's kind: still valid
        Collected k;
        k.feed(wire.messages[0]);
        k.feed(bad);
        ASSERT_FALSE(k.errors.empty());
        EXPECT_NE(k.errors[0].find("payload check"), std::string::npos) << k.errors[0];
      }
    }
  }
}
// The shim's planner over a stream: the unpack state set in a SmallFrame, an upload with
// padded, skipped rows cut into several batches; every frame replays exactly.
TEST(FrameReader, PaddedUploadsAcrossBatchesReplayExactly) {
  constexpr ImageUploadIds ids{811, 827, 844, 813, 828, 845, 590, 589, 0xFF02};
  auto store = [](Bytes& out, uint32_t pname, uint32_t v) {
    ByteWriterHelper::put(out, 590, 2);
    ByteWriterHelper::put(out, 0, 2);
    ByteWriterHelper::put(out, 8, 4);
    ByteWriterHelper::put(out, pname, 4);
    ByteWriterHelper::put(out, v, 4);
  };
  // glTexImage2D of 150 x 100 RGB, row length 200 (600-byte rows), 2 rows skipped.
  constexpr uint32_t kPitch = 600, kN = (2 + 99) * kPitch + 150 * 3;
  Bytes upload;
  ByteWriterHelper::put(upload, 811, 2);
  ByteWriterHelper::put(upload, 0, 2);
  ByteWriterHelper::put(upload, 36 + kN, 4);
  for (uint32_t k = 0; k < 8; ++k)
    ByteWriterHelper::put(upload,
                          k == 3   ? 150
                          : k == 4 ? 100
                          : k == 6 ? 0x1907
                          : k == 7 ? 0x1401
                                   : 0,
                          4);
  ByteWriterHelper::put(upload, kN, 4);
  std::mt19937 rng(4);
  for (uint32_t i = 0; i < kN; ++i)
    upload.push_back(
        static_cast<uint8_t>(i % kPitch / 3 + i / kPitch * 2 + i % 3 * 40 + rng() % 4));
  for (const char* name : {"lz4", "zstd:3"}) {
    for (uint32_t chain : {0u, 60u}) {
      SCOPED_TRACE(std::string(name) + " chain " + std::to_string(chain));
      Wire wire;
      FrameWriter::Options o{.batch_threshold = 20000, .chain_frames = chain};
      auto planner = std::make_shared<ImageFilterPlanner>(ids);
      o.plan_filters = [planner](std::span<const uint8_t> raw, std::vector<FilterRange>& out) {
        planner->plan(raw, out);
      };
      FrameWriter w(*parseCodecSpec(name, nullptr), wire.sink(), o);
      Bytes state;
      store(state, 0x0CF2, 200);  // GL_UNPACK_ROW_LENGTH
      store(state, 0x0CF3, 2);    // GL_UNPACK_SKIP_ROWS
      w.beginFrame(sampleBegin(1, false));
      w.append(state, 2);
      w.endFrame();
      w.beginFrame(sampleBegin(2, false));
      w.append(upload, 1);
      w.endFrame();
      EXPECT_EQ(w.stats().small_frames, 1u);
      Collected c;
      c.feedAll(wire.messages);
      ASSERT_TRUE(c.errors.empty()) << c.errors[0];
      ASSERT_EQ(frameNumbers(c), range(1, 2));
      EXPECT_EQ(c.frames[0].commands, state);
      EXPECT_EQ(c.frames[1].commands, upload);
      // 3 batches of 20000 bytes and one of 1094 (under kMinFilterBytes); every row but the
      // three the cuts pass through and the one or two in the last batch.
      EXPECT_EQ(w.stats().filtered_batches, 3u);
      EXPECT_GE(w.stats().filtered_bytes, (kN / kPitch - 5) * kPitch);
      EXPECT_LT(w.stats().filtered_bytes, kN);
    }
  }
}
}  // namespace
}  // namespace glcave::noglp
