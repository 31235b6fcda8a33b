#include "protocol/wire.h"

#include <gtest/gtest.h>

#include <cstring>

namespace glcave::fdp {
namespace {

std::span<const uint8_t> bytesOf(const char* s) {
  return {reinterpret_cast<const uint8_t*>(s), std::strlen(s)};
}

TEST(Crc32c, KnownVectors) {
  // RFC 3720 B.4 check value and an all-zero block.
  EXPECT_EQ(crc32c(bytesOf("123456789")), 0xE3069283u);
  std::vector<uint8_t> zeros(32, 0);
  EXPECT_EQ(crc32c(zeros), 0x8A9136AAu);
  // Incremental computation equals one pass.
  auto all = bytesOf("The quick brown fox jumps over the lazy dog");
  EXPECT_EQ(crc32c(all.subspan(10), crc32c(all.first(10))), crc32c(all));
}

Header hdr(Type t) {
  Header h;
  h.type = t;
  h.session = 0xA1B2C3D4;
  h.source = 77;
  h.packet = 0x0102030405060708ull;
  h.dest = 9;
  return h;
}

// The three-lane hardware CRC against a bit-at-a-time reference, over every length around
// the lane boundaries and unaligned starts.
TEST(Crc32c, AgreesWithBitwiseReferenceAtEveryLengthAndOffset) {
  auto reference = [](std::span<const uint8_t> b, uint32_t crc) {
    crc = ~crc;
    for (uint8_t x : b) {
      crc ^= x;
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
    }
    return ~crc;
  };
  // Long enough for every lane length of the hardware path (3 x 2048 bytes and more).
  std::vector<uint8_t> buf(16000);
  uint64_t x = 88172645463325252ull;
  for (auto& b : buf) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    b = static_cast<uint8_t>(x);
  }
  for (size_t off : {0, 1, 3, 7}) {
    for (size_t n = 0; n + off <= buf.size(); n += (n < 800 ? 1 : 97)) {
      auto s = std::span<const uint8_t>(buf).subspan(off, n);
      ASSERT_EQ(crc32c(s), reference(s, 0)) << "offset " << off << " length " << n;
      ASSERT_EQ(crc32c(s, 0x12345678u), reference(s, 0x12345678u)) << "length " << n;
    }
  }
}

// Every implementation the CPU has gives the same CRC as the bitwise reference: known
// vectors, then random buffers of random lengths (around the lane boundaries and long ones)
// at random alignments and start values, and incremental use.
TEST(Crc32c, EveryImplementationAgreesOnKnownVectorsAndRandomBuffers) {
  auto reference = [](std::span<const uint8_t> b, uint32_t crc) {
    crc = ~crc;
    for (uint8_t x : b) {
      crc ^= x;
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
    }
    return ~crc;
  };
  std::vector<CrcImpl> impls;
  for (CrcImpl i :
       {CrcImpl::kPortable, CrcImpl::kSse42, CrcImpl::kSse42Clmul, CrcImpl::kAvx512Fold})
    if (crc32cAvailable(i)) impls.push_back(i);
  ASSERT_FALSE(impls.empty());
  std::vector<uint8_t> zeros(32, 0), ones(32, 0xFF);
  for (CrcImpl i : impls) {
    SCOPED_TRACE(static_cast<int>(i));
    EXPECT_EQ(crc32cWith(i, bytesOf("123456789")), 0xE3069283u);
    EXPECT_EQ(crc32cWith(i, zeros), 0x8A9136AAu);  // RFC 3720 B.4
    EXPECT_EQ(crc32cWith(i, ones), 0x62A8AB43u);
    EXPECT_EQ(crc32cWith(i, {}), 0u);
  }
  // Which ones this CPU ran (the test log says what was covered).
  std::printf("crc32c implementations tested:");
  for (CrcImpl i : impls) std::printf(" %d", static_cast<int>(i));
  std::printf("\n");
  std::vector<uint8_t> buf(40'000);
  uint64_t x = 0x9E3779B97F4A7C15ull;
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return x;
  };
  for (auto& b : buf) b = static_cast<uint8_t>(next());
  for (int round = 0; round < 3000; ++round) {
    size_t off = next() % 64;
    // Mostly datagram-sized lengths, some up to the whole buffer (several long lanes).
    size_t n = round % 10 == 0 ? next() % (buf.size() - off) : next() % 9000;
    uint32_t start = round % 3 == 0 ? 0 : static_cast<uint32_t>(next());
    auto s = std::span<const uint8_t>(buf).subspan(off, n);
    uint32_t want = reference(s, start);
    size_t cut = n ? next() % n : 0;
    for (CrcImpl i : impls) {
      ASSERT_EQ(crc32cWith(i, s, start), want)
          << "impl " << static_cast<int>(i) << " offset " << off << " length " << n;
      ASSERT_EQ(crc32cWith(i, s.subspan(cut), crc32cWith(i, s.first(cut), start)), want)
          << "impl " << static_cast<int>(i) << " split at " << cut << " of " << n;
    }
  }
}

TEST(Wire, DataRoundTripAndLayout) {
  std::vector<uint8_t> payload{1, 2, 3, 4, 5};
  std::vector<uint8_t> out;
  encodeData(hdr(Type::kData), DataBody{0xFFFFFFFF, 42, 3, 7, payload}, nullptr, out);
  ASSERT_EQ(out.size(), kHeaderSize + kDataBodySize + payload.size() + kCrcSize);
  // Spot-check the byte diagram of docs/protocol.md.
  EXPECT_EQ(out[0], 'F');
  EXPECT_EQ(out[3], '1');
  EXPECT_EQ(out[4], kVersion);
  EXPECT_EQ(out[5], static_cast<uint8_t>(Type::kData));
  EXPECT_EQ(out[8], 0xD4);                             // session, little-endian
  EXPECT_EQ(out[16], 0x08);                            // packet number, little-endian
  EXPECT_EQ(out[28], kDataBodySize + payload.size());  // body length
  ParseError e{};
  auto d = parse(out, nullptr, &e);
  ASSERT_TRUE(d) << parseErrorName(e);
  EXPECT_EQ(d->header.session, 0xA1B2C3D4u);
  EXPECT_EQ(d->header.source, 77u);
  EXPECT_EQ(d->header.packet, 0x0102030405060708ull);
  EXPECT_EQ(d->header.dest, 9u);
  EXPECT_EQ(d->data.seq, 0xFFFFFFFFu);
  EXPECT_EQ(d->data.msg_id, 42u);
  EXPECT_EQ(d->data.frag_index, 3u);
  EXPECT_EQ(d->data.frag_count, 7u);
  EXPECT_EQ(std::vector<uint8_t>(d->data.payload.begin(), d->data.payload.end()), payload);
}

TEST(Wire, EveryTypeRoundTrips) {
  std::vector<uint8_t> out;
  encodeAck(hdr(Type::kAck), AckBody{10, 20}, nullptr, out);
  auto a = parse(out, nullptr, nullptr);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->ack.next_expected, 10u);
  EXPECT_EQ(a->ack.limit, 20u);

  out.clear();
  encodeNack(hdr(Type::kNack), NackBody{{{5, 3}, {100, 1}}}, nullptr, out);
  auto n = parse(out, nullptr, nullptr);
  ASSERT_TRUE(n);
  ASSERT_EQ(n->nack.ranges.size(), 2u);
  EXPECT_EQ(n->nack.ranges[1].first, 100u);

  out.clear();
  encodeHeartbeat(hdr(Type::kHeartbeat), HeartbeatBody{50, 40}, nullptr, out);
  auto hb = parse(out, nullptr, nullptr);
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->heartbeat.next_seq, 50u);

  out.clear();
  encodeJoin(hdr(Type::kJoin), JoinBody{1 << 20, "front"}, nullptr, out);
  auto j = parse(out, nullptr, nullptr);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->join.name, "front");
  EXPECT_EQ(j->join.window_bytes, 1u << 20);

  out.clear();
  encodeWelcome(hdr(Type::kWelcome), WelcomeBody{7, 1400, 1 << 26, "front"}, nullptr, out);
  auto w = parse(out, nullptr, nullptr);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->welcome.start_seq, 7u);
  EXPECT_EQ(w->welcome.datagram_size, 1400u);

  out.clear();
  encodeLeave(hdr(Type::kLeave), LeaveBody{"bye"}, nullptr, out);
  auto l = parse(out, nullptr, nullptr);
  ASSERT_TRUE(l);
  EXPECT_EQ(l->leave.reason, "bye");
}

// parseInto reuses one Datagram: each parse sets the header and the body of its own type.
TEST(Wire, ParseIntoReusesOneDatagram) {
  Header h;
  h.session = 3;
  h.source = 4;
  std::vector<uint8_t> nack3, data, nack1;
  encodeNack(h, NackBody{{{10, 2}, {20, 1}, {30, 5}}}, nullptr, nack3);
  std::vector<uint8_t> payload(100, 0xAB);
  encodeData(h, DataBody{7, 1, 0, 1, payload}, nullptr, data);
  encodeNack(h, NackBody{{{40, 3}}}, nullptr, nack1);
  Datagram d;
  ParseError err = ParseError::kNone;
  ASSERT_TRUE(parseInto(nack3, nullptr, d, &err));
  EXPECT_EQ(d.header.type, Type::kNack);
  ASSERT_EQ(d.nack.ranges.size(), 3u);
  ASSERT_TRUE(parseInto(data, nullptr, d, &err));
  EXPECT_EQ(d.header.type, Type::kData);
  EXPECT_EQ(d.data.seq, 7u);
  EXPECT_EQ(d.data.payload.size(), 100u);
  ASSERT_TRUE(parseInto(nack1, nullptr, d, &err));
  ASSERT_EQ(d.nack.ranges.size(), 1u);
  EXPECT_EQ(d.nack.ranges[0].first, 40u);
  EXPECT_EQ(d.nack.ranges[0].count, 3u);
  data[40] ^= 1;
  EXPECT_FALSE(parseInto(data, nullptr, d, &err));
  EXPECT_EQ(err, ParseError::kBadCrc);
}

TEST(Wire, RejectsMalformed) {
  std::vector<uint8_t> good;
  encodeAck(hdr(Type::kAck), AckBody{1, 2}, nullptr, good);
  ParseError e{};
  auto expect = [&](std::vector<uint8_t> b, ParseError want) {
    EXPECT_FALSE(parse(b, nullptr, &e));
    EXPECT_EQ(e, want) << parseErrorName(e);
  };
  expect({}, ParseError::kTooShort);
  expect(std::vector<uint8_t>(good.begin(), good.end() - 1), ParseError::kBadLength);
  auto b = good;
  b[0] ^= 1;
  expect(b, ParseError::kBadMagic);
  b = good;
  b[4] = 2;
  expect(b, ParseError::kBadVersion);
  b = good;
  b[5] = 99;
  expect(b, ParseError::kBadType);
  b = good;
  b[33] ^= 0x40;  // a body byte: the CRC catches it
  expect(b, ParseError::kBadCrc);
  // A NACK with zero ranges is malformed even with a good CRC.
  std::vector<uint8_t> n;
  encodeNack(hdr(Type::kNack), NackBody{}, nullptr, n);
  expect(n, ParseError::kBadBody);
  // A fragment index past the count.
  std::vector<uint8_t> d;
  encodeData(hdr(Type::kData), DataBody{1, 1, 5, 5, {}}, nullptr, d);
  expect(d, ParseError::kBadBody);
}

TEST(Wire, AuthenticatedDatagrams) {
  Key key{};
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(i * 7 + 1);
  Key other = key;
  other[0] ^= 1;
  std::vector<uint8_t> out;
  encodeHeartbeat(hdr(Type::kHeartbeat), HeartbeatBody{3, 1}, &key, out);
  ASSERT_EQ(out.size(), kHeaderSize + 8 + kMacSize);
  ParseError e{};
  EXPECT_TRUE(parse(out, &key, &e));
  EXPECT_FALSE(parse(out, &other, &e));
  EXPECT_EQ(e, ParseError::kBadMac);
  EXPECT_FALSE(parse(out, nullptr, &e));
  EXPECT_EQ(e, ParseError::kAuthUnexpected);
  std::vector<uint8_t> plain;
  encodeHeartbeat(hdr(Type::kHeartbeat), HeartbeatBody{3, 1}, nullptr, plain);
  EXPECT_FALSE(parse(plain, &key, &e));
  EXPECT_EQ(e, ParseError::kAuthMissing);
  // Altering any byte, header included, breaks the MAC.
  for (size_t i = 6; i < out.size(); i += 5) {
    auto b = out;
    b[i] ^= 0x10;
    EXPECT_FALSE(parse(b, &key, &e)) << "byte " << i;
  }
}

TEST(Wire, RestampChangesPacketKeepsPayload) {
  Key key{};
  key[5] = 9;
  std::vector<uint8_t> payload(100, 0xAB);
  for (const Key* k : std::vector<const Key*>{nullptr, &key}) {
    std::vector<uint8_t> out;
    encodeData(hdr(Type::kData), DataBody{5, 1, 0, 1, payload}, k, out);
    restamp(out, 999, kFlagRetransmit, k);
    auto d = parse(out, k, nullptr);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->header.packet, 999u);
    EXPECT_TRUE(d->header.flags & kFlagRetransmit);
    EXPECT_EQ(d->data.payload.size(), 100u);
  }
}

TEST(SerialNumbers, WrapAround) {
  EXPECT_TRUE(seqLess(0xFFFFFFFFu, 0u));
  EXPECT_TRUE(seqLess(0xFFFFFF00u, 5u));
  EXPECT_FALSE(seqLess(5u, 0xFFFFFF00u));
  EXPECT_EQ(seqDiff(3u, 0xFFFFFFFEu), 5);
}

TEST(ReplayWindow, AcceptsOnceRejectsOld) {
  ReplayWindow w;
  EXPECT_TRUE(w.accept(10));
  EXPECT_FALSE(w.accept(10));
  EXPECT_TRUE(w.accept(8));  // late but new
  EXPECT_FALSE(w.accept(8));
  EXPECT_TRUE(w.accept(2000));
  EXPECT_FALSE(w.accept(10));   // now too old to tell
  EXPECT_TRUE(w.accept(1999));  // within the window
  EXPECT_TRUE(w.accept(1000000));
  EXPECT_FALSE(w.accept(1000000));
}

}  // namespace
}  // namespace glcave::fdp
