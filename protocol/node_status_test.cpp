#include "protocol/node_status.h"

#include <gtest/gtest.h>

#include <cmath>

namespace glcave::status {
namespace {

Status sample() {
  Status s;
  s.origin = {"front", "front", 0xdeadbeef, 7};
  s.state = State::kRunning;
  s.eye = 1;
  s.interval_ms = 250;
  s.pid = 4242;
  s.frames = 1234;
  s.last_frame = 1240;
  s.last_swap_us = 1700000000016000;
  s.frames_failed = 1;
  s.decode_errors = 2;
  s.fps = 59.5f;
  s.bytes_per_s = 1.5e6f;
  s.codec_ratio = 3.25f;
  s.nacks_sent = 5;
  s.repairs = 9;
  s.lost = 0;
  s.barrier_wait_ms = 1.25f;
  s.barrier_max_ms = 4.5f;
  s.head_position = {0.1f, 1.7f, -0.2f};
  s.head_orientation = {0, 0.7071f, 0, 0.7071f};
  s.swaps = {{1239, 1700000000000000}, {1240, 1700000000016000}};
  s.last_error = "frame 3: glFoo: unknown name 12";
  return s;
}

TEST(NodeStatus, StatusRoundTrips) {
  Status s = sample();
  auto bytes = encode(s);
  EXPECT_LE(bytes.size(), kMaxDatagram);
  std::string err;
  auto m = decode(bytes, &err);
  ASSERT_TRUE(m) << err;
  ASSERT_TRUE(m->status);
  EXPECT_FALSE(m->thumb);
  EXPECT_EQ(*m->status, s);
}

TEST(NodeStatus, HeaderIsLittleEndianMagicVersionType) {
  auto b = encode(sample());
  ASSERT_GE(b.size(), 8u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "GCNS");
  EXPECT_EQ(b[4], kVersion);
  EXPECT_EQ(b[5], 1);
  EXPECT_EQ(b[8], 5);  // node name length, u16 LE
  EXPECT_EQ(b[9], 0);
}

TEST(NodeStatus, LargestStatusFitsOneDatagram) {
  Status s = sample();
  s.origin.node.assign(kMaxName, 'n');
  s.origin.wall.assign(kMaxName, 'w');
  s.last_error.assign(kMaxError, 'e');
  s.swaps.assign(kMaxSwaps, {1, 2});
  s.tracked.assign(kMaxTracked, {3, {1, 2, 3}, {0, 0, 0, 1}});
  s.sender = SenderFigures{};
  auto b = encode(s);
  EXPECT_LE(b.size(), kMaxDatagram);
  std::string err;
  ASSERT_TRUE(decode(b, &err)) << err;
}

TEST(NodeStatus, EncoderKeepsTheMostRecentSwaps) {
  Status s = sample();
  s.swaps.clear();
  for (uint64_t f = 0; f < 40; ++f) s.swaps.push_back({f, static_cast<int64_t>(f)});
  auto m = decode(encode(s), nullptr);
  ASSERT_TRUE(m);
  ASSERT_EQ(m->status->swaps.size(), kMaxSwaps);
  EXPECT_EQ(m->status->swaps.front().frame, 40 - kMaxSwaps);
  EXPECT_EQ(m->status->swaps.back().frame, 39u);
}

TEST(NodeStatus, EveryTruncationIsRefusedWithAnOffset) {
  auto b = encode(sample());
  for (size_t n = 0; n < b.size(); ++n) {
    std::string err;
    EXPECT_FALSE(decode(std::span(b.data(), n), &err)) << n;
    EXPECT_EQ(err.rfind("node status: byte ", 0), 0u) << err;
  }
}

Status masterSample() {
  Status s = sample();
  s.origin = {"master", "", 0x5e55, 3};
  s.sender = SenderFigures{120, 100, 40, 130, 1, 7, 5'000'000, 4000, 3, 0, 250};
  return s;
}

TEST(NodeStatus, SenderFiguresRoundTripBehindTheirFlag) {
  Status m = masterSample();
  auto b = encode(m);
  auto plain = encode(sample());
  EXPECT_EQ(b[6], kFlagSender);
  EXPECT_EQ(plain[6], 0);  // a slave's report is as before
  std::string err;
  auto d = decode(b, &err);
  ASSERT_TRUE(d && d->status) << err;
  EXPECT_EQ(*d->status, m);
  ASSERT_TRUE(d->status->sender);
  EXPECT_EQ(d->status->sender->groupRepairs(), 20u);
  // With hands after the section too.
  m.tracked = {{1, {0.1f, 0.2f, 0.3f}, {0, 0, 0, 1}}};
  d = decode(encode(m), &err);
  ASSERT_TRUE(d && d->status) << err;
  EXPECT_EQ(*d->status, m);
  // A slave's report decodes with no sender figures.
  d = decode(plain, &err);
  ASSERT_TRUE(d && d->status) << err;
  EXPECT_FALSE(d->status->sender);
}

TEST(NodeStatus, TruncatedOrCorruptSenderFiguresAreRefused) {
  Status m = masterSample();
  auto b = encode(m);
  Status plain = m;
  plain.sender.reset();
  const size_t section = encode(plain).size();  // where the figures start
  ASSERT_EQ(b.size(), section + kSenderBytes);
  for (size_t n = 0; n < b.size(); ++n) {
    std::string err;
    EXPECT_FALSE(decode(std::span(b.data(), n), &err)) << n;
    EXPECT_EQ(err.rfind("node status: byte ", 0), 0u) << err;
    if (n < section) continue;
    EXPECT_NE(err.find("sender figures of " + std::to_string(n - section) + " bytes (need 72)"),
              std::string::npos)
        << err;
  }
  std::string err;
  // More unicast repairs than retransmits (the encoder never writes it).
  auto bad = b;
  bad[section + 8] = 0xff;  // unicast_repairs' low byte: 255 > 120
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("255 unicast repairs of 120 retransmits"), std::string::npos) << err;
  bad = b;
  bad[section + 66] = 1;  // reserved
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("reserved field is not 0"), std::string::npos) << err;
  EXPECT_EQ(err.rfind("node status: byte " + std::to_string(section + 66) + ":", 0), 0u) << err;
  // The flag without the section, and the section without its flag (as a reader that does
  // not know the flag sees it: the figures' first byte read as a hand count).
  bad = encode(plain);
  bad[6] = kFlagSender;
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("sender figures of 0 bytes"), std::string::npos) << err;
  bad = b;
  bad[6] = 0;
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("tracked bodies"), std::string::npos) << err;
  // Only a Status may carry them.
  auto part = splitThumbnail(m.origin, 1, 1, 2, 2, std::vector<uint8_t>(12, 7)).at(0);
  auto t = encode(part);
  t[6] = kFlagSender;
  EXPECT_FALSE(decode(t, &err));
  EXPECT_NE(err.find("not a status"), std::string::npos) << err;
  // Flags this build does not know are still ignored.
  bad = b;
  bad[7] = 0x80;
  EXPECT_TRUE(decode(bad, &err)) << err;
}

TEST(NodeStatus, TrackedBodiesRoundTripAndAreRefusedWhenBad) {
  Status s = sample();
  size_t without = encode(s).size();
  s.tracked = {{1, {-0.2f, 1.2f, -0.3f}, {0, 0, 0, 1}},
               {2, {0.2f, 1.1f, -0.3f}, {0.5f, 0.5f, 0.5f, 0.5f}}};
  auto b = encode(s);
  EXPECT_EQ(b.size(), without + 1 + 2 * 29);
  std::string err;
  auto m = decode(b, &err);
  ASSERT_TRUE(m) << err;
  EXPECT_EQ(m->status->tracked, s.tracked);
  for (size_t n = without + 1; n < b.size(); ++n) {
    EXPECT_FALSE(decode(std::span(b.data(), n), &err)) << n;
    EXPECT_EQ(err.rfind("node status: byte ", 0), 0u) << err;
  }
  auto bad = b;
  bad[without] = 9;
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("9 tracked bodies (1..8)"), std::string::npos) << err;
  bad = b;
  bad[without + 1] = 0;
  EXPECT_FALSE(decode(bad, &err));
  EXPECT_NE(err.find("tracked body id 0"), std::string::npos) << err;
  Status nan = s;
  nan.tracked[1].position[0] = std::nanf("");
  EXPECT_FALSE(decode(encode(nan), &err));
  EXPECT_NE(err.find("tracked position is not a finite number"), std::string::npos) << err;
  Status many = sample();
  many.tracked.assign(20, {1, {}, {0, 0, 0, 1}});
  m = decode(encode(many), &err);
  ASSERT_TRUE(m) << err;
  EXPECT_EQ(m->status->tracked.size(), kMaxTracked);
}

TEST(NodeStatus, TrailingBytesBadMagicVersionTypeStateAreRefused) {
  auto good = encode(sample());
  std::string err;
  auto b = good;
  b.push_back(0);  // read as a count of tracked bodies
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("0 tracked bodies (1..8)"), std::string::npos) << err;
  Status hands = sample();
  hands.tracked = {{1, {0, 1, 0}, {0, 0, 0, 1}}};
  b = encode(hands);
  b.push_back(0);
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("1 bytes after the message"), std::string::npos) << err;
  b = good;
  b[0] = 'X';
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("bad magic"), std::string::npos) << err;
  b = good;
  b[4] = 2;
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("byte 4: version 2"), std::string::npos) << err;
  b = good;
  b[5] = 9;
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("unknown message type 9"), std::string::npos) << err;
  // The state byte follows the header: 8 + 2+5 + 2+5 + 4 + 4 = 30.
  b = good;
  b[30] = 17;
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("byte 30: unknown state 17"), std::string::npos) << err;
}

TEST(NodeStatus, LongOrBinaryNamesAndLongErrorsAreRefused) {
  Status s = sample();
  auto b = encode(s);
  b[8] = 70;  // node name length 70 > 64
  std::string err;
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("byte 8: node name of 70 bytes (max 64)"), std::string::npos) << err;
  b = encode(s);
  b[10] = 0x07;  // a control character in the node name
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("not printable"), std::string::npos) << err;
  b = encode(s);
  b[8] = 0;  // empty node name (the rest then misparses too, but this is first)
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("empty node name"), std::string::npos) << err;
  // Error text length field claims more than the maximum.
  b = encode(s);
  size_t len_at = b.size() - s.last_error.size() - 2;
  b[len_at] = 0x01;
  b[len_at + 1] = 0x04;  // 1025
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("error text of 1025 bytes"), std::string::npos) << err;
}

TEST(NodeStatus, NonFiniteFiguresAreRefused) {
  Status s = sample();
  s.fps = std::numeric_limits<float>::quiet_NaN();
  std::string err;
  EXPECT_FALSE(decode(encode(s), &err));
  EXPECT_NE(err.find("fps is not a finite number"), std::string::npos) << err;
}

TEST(NodeStatus, TooManySwapsAreRefused) {
  Status s = sample();
  s.swaps.clear();
  auto b = encode(s);
  // The swap count sits right before the (u16) error length and text.
  size_t count_at = b.size() - s.last_error.size() - 2 - 1;
  ASSERT_EQ(b[count_at], 0);
  b[count_at] = 17;
  std::string err;
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("17 swaps (max 16)"), std::string::npos) << err;
  b[count_at] = 3;  // fewer bytes than 3 swaps need
  EXPECT_FALSE(decode(b, &err));
  EXPECT_NE(err.find("swap list runs past the end"), std::string::npos) << err;
}

std::vector<uint8_t> gradient(int w, int h) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 7);
  return rgb;
}

TEST(NodeStatus, ThumbnailSplitsDecodesAndReassembles) {
  Origin o{"left", "left", 1, 0};
  auto rgb = gradient(96, 80);
  auto parts = splitThumbnail(o, 3, 77, 96, 80, rgb);
  ASSERT_EQ(parts.size(), (rgb.size() + kMaxThumbPart - 1) / kMaxThumbPart);
  ThumbAssembler a;
  std::optional<ThumbAssembler::Picture> pic;
  // Out of order, with a duplicate: still one complete picture at the last new part.
  std::vector<size_t> order;
  for (size_t k = parts.size(); k-- > 0;) order.push_back(k);
  order.insert(order.begin() + 2, order[0]);
  for (size_t k : order) {
    auto bytes = encode(parts[k]);
    EXPECT_LE(bytes.size(), kMaxDatagram);
    std::string err;
    auto m = decode(bytes, &err);
    ASSERT_TRUE(m && m->thumb) << err;
    EXPECT_EQ(*m->thumb, parts[k]);
    EXPECT_FALSE(pic);
    pic = a.add(*m->thumb);
  }
  ASSERT_TRUE(pic);
  EXPECT_EQ(pic->frame, 77u);
  EXPECT_EQ(pic->width, 96);
  EXPECT_EQ(pic->height, 80);
  EXPECT_EQ(pic->rgb, rgb);
  // A late part of the finished image starts nothing.
  EXPECT_FALSE(a.add(parts[0]));
}

TEST(NodeStatus, ANewerThumbnailDropsAnIncompleteOlderOne) {
  Origin o{"left", "", 1, 0};
  auto old_parts = splitThumbnail(o, 1, 10, 32, 32, gradient(32, 32));
  auto new_parts = splitThumbnail(o, 2, 20, 16, 16, gradient(16, 16));
  ASSERT_GT(old_parts.size(), 1u);
  ASSERT_EQ(new_parts.size(), 1u);
  ThumbAssembler a;
  EXPECT_FALSE(a.add(old_parts[0]));
  auto pic = a.add(new_parts[0]);
  ASSERT_TRUE(pic);
  EXPECT_EQ(pic->image, 2u);
  for (size_t k = 1; k < old_parts.size(); ++k) EXPECT_FALSE(a.add(old_parts[k]));
}

TEST(NodeStatus, BadThumbnailGeometryIsRefused) {
  Origin o{"left", "", 1, 0};
  auto part = splitThumbnail(o, 1, 10, 8, 8, gradient(8, 8)).at(0);
  std::string err;
  auto t = part;
  t.width = 200;
  EXPECT_FALSE(decode(encode(t), &err));
  EXPECT_NE(err.find("thumbnail 200x8"), std::string::npos) << err;
  t = part;
  t.index = 1;  // of count 1
  EXPECT_FALSE(decode(encode(t), &err));
  EXPECT_NE(err.find("part 1 of 1"), std::string::npos) << err;
  t = part;
  t.offset = 100;  // 100 + 192 > 8*8*3
  EXPECT_FALSE(decode(encode(t), &err));
  EXPECT_NE(err.find("beyond the image's 192"), std::string::npos) << err;
  t = part;
  t.bytes.clear();
  EXPECT_FALSE(decode(encode(t), &err));
  EXPECT_NE(err.find("part of 0 bytes"), std::string::npos) << err;
  // The split refuses sizes it cannot send.
  EXPECT_TRUE(splitThumbnail(o, 1, 1, 200, 1, gradient(200, 1)).empty());
  EXPECT_TRUE(splitThumbnail(o, 1, 1, 8, 8, gradient(8, 7)).empty());
}

}  // namespace
}  // namespace glcave::status
