// The receiver state machine alone, driven datagram by datagram with a hand-made sender:
// the timing of its NACKs for a loss whose repair does not come.
#include "protocol/fdp_receiver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace glcave::fdp {
namespace {

constexpr uint32_t kSession = 0x5e55;
constexpr uint32_t kSender = 7;
constexpr uint32_t kMe = 42;

struct Wire {
  uint64_t packet = 0;
  Header header(Type t, uint32_t dest = 0) {
    Header h;
    h.type = t;
    h.session = kSession;
    h.source = kSender;
    h.packet = ++packet;
    h.dest = dest;
    return h;
  }
  std::vector<uint8_t> welcome(uint32_t start) {
    std::vector<uint8_t> b;
    encodeWelcome(header(Type::kWelcome, kMe), WelcomeBody{start, 1400, 1 << 20, "r"}, nullptr, b);
    return b;
  }
  // Sends `msg` as message `id` from seq `next` on, cut into full fragments.
  void message(Receiver& rx, uint32_t& next, uint32_t id, const std::vector<uint8_t>& msg,
               Micros now) {
    size_t frag = dataPayloadSize(1400, nullptr);
    uint32_t count = static_cast<uint32_t>(std::max<size_t>(1, (msg.size() + frag - 1) / frag));
    for (uint32_t i = 0; i < count; ++i) {
      size_t off = i * frag, len = std::min(frag, msg.size() - off);
      std::vector<uint8_t> b;
      encodeData(header(Type::kData),
                 DataBody{next++, id, i, count, std::span<const uint8_t>(msg).subspan(off, len)},
                 nullptr, b);
      rx.onDatagram(b, now);
    }
  }
  std::vector<uint8_t> data(uint32_t seq, uint32_t msg) {
    std::vector<uint8_t> payload(10, static_cast<uint8_t>(seq));
    std::vector<uint8_t> b;
    encodeData(header(Type::kData), DataBody{seq, msg, 0, 1, payload}, nullptr, b);
    return b;
  }
};

// Times (µs) at which the receiver NACKed `seq`, polling every 100 µs until `until`.
std::vector<Micros> nackTimes(Receiver& rx, uint32_t seq, Micros from, Micros until) {
  std::vector<Micros> at;
  for (Micros now = from; now <= until; now += 100) {
    rx.poll(now, [&](Route, std::span<const uint8_t> bytes) {
      ParseError err;
      auto d = parse(bytes, nullptr, &err);
      ASSERT_TRUE(d.has_value());
      if (d->header.type != Type::kNack) return;
      for (auto& r : d->nack.ranges)
        if (!seqLess(seq, r.first) && seqLess(seq, r.first + r.count)) at.push_back(now);
    });
  }
  return at;
}

TEST(FdpReceiver, RepeatedNacksForOneSeqBackOffExponentially) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.nack_retry = 10'000;
  c.nack_retry_min = 10'000;
  c.nack_retry_max = 500'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  ASSERT_TRUE(rx.welcomed());
  rx.onDatagram(w.data(100, 0), 10);
  rx.onDatagram(w.data(102, 2), 20);  // 101 lost, its repair never comes
  auto at = nackTimes(rx, 101, 100, 200'000);
  ASSERT_GE(at.size(), 4u);
  // First request after the reordering delay and back-off (1..3 ms), then 10, 20, 40 ms.
  EXPECT_GE(at[0], 1'000);
  EXPECT_LE(at[0], 3'200);
  for (size_t k = 1; k < 4; ++k) {
    Micros gap = at[k] - at[k - 1];
    Micros want = Micros{10'000} << (k - 1);
    EXPECT_GE(gap, want) << "request " << k;
    EXPECT_LE(gap, want + 200) << "request " << k;
  }
  EXPECT_EQ(rx.stats().renacked_seqs, at.size() - 1);
  // The repair arrives: no more requests, and the message is delivered in order.
  rx.onDatagram(w.data(101, 1), 200'100);
  EXPECT_TRUE(nackTimes(rx, 101, 200'200, 400'000).empty());
  for (uint32_t m = 0; m < 3; ++m) {
    auto msg = rx.pop();
    ASSERT_TRUE(msg.has_value());
    EXPECT_EQ((*msg)[0], static_cast<uint8_t>(100 + m));
  }
}

TEST(FdpReceiver, BackOffIsCappedAtTheMaximumRetry) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.nack_retry = 10'000;
  c.nack_retry_min = 10'000;
  c.nack_retry_max = 25'000;
  c.sender_timeout = 10'000'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(5), 0);
  rx.onDatagram(w.data(5, 0), 10);
  rx.onDatagram(w.data(7, 2), 20);
  auto at = nackTimes(rx, 6, 100, 300'000);
  ASSERT_GE(at.size(), 6u);
  for (size_t k = 3; k < at.size(); ++k) {
    EXPECT_GE(at[k] - at[k - 1], 25'000);
    EXPECT_LE(at[k] - at[k - 1], 25'200);
  }
}

// Only the missing seqs are NACKed, each once, in merged ranges; one that arrives late
// (reordering) before its NACK is due is not asked for; one that arrives after is no more.
TEST(FdpReceiver, NacksExactlyTheMissingSeqs) {
  ReceiverConfig c;
  c.node_id = kMe;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(1000), 0);
  // seqs 1000..1099, one message each; 1010, 1020, ..., 1090 lost, and 1041..1043 too.
  for (uint32_t k = 0; k < 100; ++k) {
    bool lost = (k % 10 == 0 && k > 0) || (k >= 41 && k <= 43);
    if (!lost) rx.onDatagram(w.data(1000 + k, k), 10);
  }
  rx.onDatagram(w.data(1050, 50), 500);  // reordered, arrives before any NACK is due
  std::vector<uint32_t> asked;
  auto collect = [&](Micros from, Micros until) {
    for (Micros now = from; now <= until; now += 100)
      rx.poll(now, [&](Route, std::span<const uint8_t> bytes) {
        ParseError err;
        auto d = parse(bytes, nullptr, &err);
        ASSERT_TRUE(d.has_value());
        if (d->header.type != Type::kNack) return;
        for (auto& r : d->nack.ranges)
          for (uint32_t i = 0; i < r.count; ++i) asked.push_back(r.first + i);
      });
  };
  collect(600, 5'000);  // first requests only (the retry comes after 10 ms or more)
  std::sort(asked.begin(), asked.end());  // each seq has its own random back-off
  std::vector<uint32_t> want = {1010, 1020, 1030, 1040, 1041, 1042, 1043, 1060, 1070, 1080, 1090};
  EXPECT_EQ(asked, want);
  for (uint32_t s : want) rx.onDatagram(w.data(s, s - 1000), 5'100);
  asked.clear();
  collect(5'200, 600'000);
  EXPECT_TRUE(asked.empty());
  size_t delivered = 0;
  while (rx.pop()) ++delivered;
  EXPECT_EQ(delivered, 100u);
}

// NACKs go to the sender alone by default, and one NACK carries every missing seq that is due
// within nack_coalesce and old enough not to be reordering: here ten gaps found at once, each
// with its own random back-off in [1, 3) ms, are asked for in one datagram, not ten; a gap
// found just before that NACK (younger than nack_delay) waits for its own due time.
TEST(FdpReceiver, NacksGoToTheSenderAndCoalesceGapsDueSoon) {
  for (Micros coalesce : {Micros{2'000}, Micros{0}}) {
    ReceiverConfig c;
    c.node_id = kMe;
    c.nack_coalesce = coalesce;
    c.seed = 5;
    Receiver rx(c);
    Wire w;
    rx.onDatagram(w.welcome(1000), 0);
    for (uint32_t k = 0; k <= 20; k += 2) rx.onDatagram(w.data(1000 + k, k), 10);  // odd lost
    std::vector<std::pair<Micros, std::vector<uint32_t>>> nacks;
    bool young_sent = false;
    for (Micros now = 100; now <= 5'000; now += 100) {
      if (now == 900) rx.onDatagram(w.data(1022, 22), now);  // 1021 found missing at 0.9 ms
      rx.poll(now, [&](Route route, std::span<const uint8_t> bytes) {
        ParseError err;
        auto d = parse(bytes, nullptr, &err);
        ASSERT_TRUE(d.has_value());
        if (d->header.type != Type::kNack) return;
        EXPECT_EQ(route, Route::kSender);
        std::vector<uint32_t> seqs;
        for (auto& r : d->nack.ranges)
          for (uint32_t i = 0; i < r.count; ++i) seqs.push_back(r.first + i);
        if (std::count(seqs.begin(), seqs.end(), 1021u)) {
          young_sent = true;
          EXPECT_GE(now, 900 + c.nack_delay);
        }
        nacks.emplace_back(now, seqs);
      });
    }
    ASSERT_FALSE(nacks.empty());
    EXPECT_TRUE(young_sent);
    size_t asked = 0;
    for (auto& [t, seqs] : nacks) asked += seqs.size();
    EXPECT_EQ(asked, 11u);  // 1001, 1003, ..., 1021: each once
    if (coalesce > 0) {
      EXPECT_EQ(nacks[0].second.size(), 10u);  // 1001..1019 in the first NACK
      EXPECT_EQ(nacks.size(), 2u);
    } else {
      EXPECT_GT(nacks.size(), 3u);  // each at its own due time
    }
  }
}

// Fragments that arrive ahead of a missing one of the same message are written into the
// message at once (no ring buffer); a fragment of the next message that comes early is held.
TEST(FdpReceiver, FragmentsAheadOfAHoleGoStraightIntoTheirMessage) {
  ReceiverConfig c;
  c.node_id = kMe;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(500), 0);
  size_t frag = dataPayloadSize(1400, nullptr);
  std::mt19937 rng(3);
  std::vector<uint8_t> a(9 * frag + 123), b(2 * frag);
  for (auto& x : a) x = static_cast<uint8_t>(rng());
  for (auto& x : b) x = static_cast<uint8_t>(rng());
  auto fragment = [&](const std::vector<uint8_t>& msg, uint32_t id, uint32_t first_seq,
                      uint32_t i) {
    uint32_t count = static_cast<uint32_t>((msg.size() + frag - 1) / frag);
    size_t off = i * frag, len = std::min(frag, msg.size() - off);
    std::vector<uint8_t> d;
    encodeData(
        w.header(Type::kData),
        DataBody{first_seq + i, id, i, count, std::span<const uint8_t>(msg).subspan(off, len)},
        nullptr, d);
    return d;
  };
  // a: seqs 500..509 (10 fragments, the last short); b: seqs 510..511.
  rx.onDatagram(fragment(a, 0, 500, 0), 10);
  rx.onDatagram(fragment(a, 0, 500, 9), 20);  // the short last one first
  for (uint32_t i = 3; i <= 8; ++i) rx.onDatagram(fragment(a, 0, 500, i), 30);
  rx.onDatagram(fragment(b, 1, 510, 1), 40);  // the next message's second fragment: held
  rx.onDatagram(fragment(a, 0, 500, 9), 45);  // a duplicate of one written ahead
  EXPECT_FALSE(rx.pop());
  EXPECT_EQ(rx.stats().max_held, 8u);
  EXPECT_EQ(rx.stats().slot_buffers, 1u);  // b's fragment only
  EXPECT_EQ(rx.stats().duplicates, 1u);
  rx.onDatagram(fragment(a, 0, 500, 2), 50);
  rx.onDatagram(fragment(a, 0, 500, 1), 60);  // the hole filled: a complete
  auto m = rx.pop();
  ASSERT_TRUE(m);
  EXPECT_EQ(*m, a);
  EXPECT_FALSE(rx.pop());
  rx.onDatagram(fragment(b, 1, 510, 0), 70);
  m = rx.pop();
  ASSERT_TRUE(m);
  EXPECT_EQ(*m, b);
  EXPECT_EQ(rx.stats().messages, 2u);
  for (auto& e : rx.takeEvents()) EXPECT_NE(e.kind, Event::Kind::kProtocolError) << e.text;
}

// Without a key, a DATA datagram of a seq already delivered or held is dropped before its CRC
// is checked (a multicast repair reaches every receiver): counted as a duplicate, whether or
// not it is intact. A damaged datagram of a new seq is still rejected.
TEST(FdpReceiver, KnownDuplicatesAreDroppedBeforeTheCrc) {
  ReceiverConfig c;
  c.node_id = kMe;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(10), 0);
  rx.onDatagram(w.data(10, 0), 10);  // delivered
  rx.onDatagram(w.data(12, 2), 20);  // held (11 missing)
  auto delivered = w.data(10, 0);
  auto held = w.data(12, 2);
  auto fresh = w.data(13, 3);
  delivered.back() ^= 0xFF;  // CRC no longer matches
  held.back() ^= 0xFF;
  fresh.back() ^= 0xFF;
  rx.onDatagram(delivered, 30);
  rx.onDatagram(held, 40);
  rx.onDatagram(w.data(12, 2), 45);  // an intact copy
  EXPECT_EQ(rx.stats().duplicates, 3u);
  EXPECT_EQ(rx.stats().rejected, 0u);
  rx.onDatagram(fresh, 50);
  EXPECT_EQ(rx.stats().rejected, 1u);
  EXPECT_EQ(rx.stats().datagrams, 2u);
  rx.onDatagram(w.data(11, 1), 60);
  rx.onDatagram(w.data(13, 3), 70);
  for (uint8_t m = 0; m < 4; ++m) {
    auto msg = rx.pop();
    ASSERT_TRUE(msg.has_value());
    EXPECT_EQ((*msg)[0], static_cast<uint8_t>(10 + m));
  }
  EXPECT_FALSE(rx.pop().has_value());
}

// While the endpoint reports unread datagrams (a full batch), a seq already NACKed is not
// asked for again (its repair may be among them); first requests still go out, and the
// repeat follows as soon as the backlog is gone.
TEST(FdpReceiver, NoRepeatNackWhileDatagramsWaitUnread) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.nack_retry = 10'000;
  c.nack_retry_min = 10'000;
  c.sender_timeout = 10'000'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  rx.onDatagram(w.data(100, 0), 10);
  rx.onDatagram(w.data(102, 2), 20);  // 101 lost
  rx.setBacklog(true);
  auto first = nackTimes(rx, 101, 100, 5'000);
  ASSERT_EQ(first.size(), 1u);           // the first request is not held back
  rx.onDatagram(w.data(104, 4), 5'000);  // 103 lost too, while the backlog lasts
  auto held = nackTimes(rx, 101, 5'100, 60'000);
  EXPECT_TRUE(held.empty());              // due after 10 ms, held while the backlog lasts
  EXPECT_EQ(rx.stats().nacked_seqs, 2u);  // 103's first request went out meanwhile
  EXPECT_EQ(rx.stats().renacked_seqs, 0u);
  rx.setBacklog(false);
  auto again = nackTimes(rx, 101, 60'100, 60'300);
  ASSERT_EQ(again.size(), 1u);  // at the first poll once drained
  EXPECT_EQ(again[0], 60'100);
  EXPECT_EQ(rx.stats().renacked_seqs, 2u);  // 101 and 103 both asked again at 60.1 ms
}

std::vector<uint8_t> randomBytes(size_t n, uint32_t seed) {
  std::mt19937 g(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(g());
  return v;
}

// A buffer given back with recycle() holds a later message (same memory, exact contents);
// a message the application still holds is never written to.
TEST(FdpReceiver, RecycledBuffersAreReusedAndHeldMessagesStayIntact) {
  ReceiverConfig c;
  c.node_id = kMe;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(0), 0);
  uint32_t seq = 0, id = 0;
  auto m0 = randomBytes(5000, 1);
  w.message(rx, seq, id++, m0, 10);
  auto got0 = rx.pop();
  ASSERT_TRUE(got0);
  EXPECT_EQ(*got0, m0);
  const uint8_t* mem0 = got0->data();
  rx.recycle(std::move(*got0));
  EXPECT_EQ(rx.spareBuffers(), 1u);

  // Smaller than the recycled buffer: assembled in it.
  auto m1 = randomBytes(3000, 2);
  w.message(rx, seq, id++, m1, 20);
  auto got1 = rx.pop();
  ASSERT_TRUE(got1);
  EXPECT_EQ(*got1, m1);
  EXPECT_EQ(got1->data(), mem0);
  EXPECT_EQ(rx.spareBuffers(), 0u);

  // got1 is held (not given back): the next messages go elsewhere and leave it alone.
  const size_t frag = dataPayloadSize(1400, nullptr);
  auto m2 = randomBytes(2 * frag + 10, 3);  // 3 fragments
  auto m3 = randomBytes(1, 4);
  w.message(rx, seq, id++, m2, 30);
  w.message(rx, seq, id++, m3, 40);
  auto got2 = rx.pop();
  auto got3 = rx.pop();
  ASSERT_TRUE(got2 && got3);
  EXPECT_EQ(*got2, m2);
  EXPECT_EQ(*got3, m3);
  EXPECT_NE(got2->data(), got1->data());
  EXPECT_NE(got3->data(), got1->data());
  EXPECT_EQ(*got1, m1);

  // Once recycling, new buffers get power-of-two room: a later, slightly larger message
  // still fits the one given back.
  EXPECT_GE(got2->capacity(), 3 * frag);
  EXPECT_EQ(got2->capacity() & (got2->capacity() - 1), 0u);
  const uint8_t* mem2 = got2->data();
  rx.recycle(std::move(*got2));
  auto m4 = randomBytes(3 * frag - 1, 5);
  w.message(rx, seq, id++, m4, 50);
  auto got4 = rx.pop();
  ASSERT_TRUE(got4);
  EXPECT_EQ(*got4, m4);
  EXPECT_EQ(got4->data(), mem2);

  // Larger than every spare: a fresh buffer, and the spare stays for a later small one.
  rx.recycle(std::move(*got1));
  auto m5 = randomBytes(100'000, 6);
  w.message(rx, seq, id++, m5, 60);
  auto got5 = rx.pop();
  ASSERT_TRUE(got5);
  EXPECT_EQ(*got5, m5);
  EXPECT_NE(got5->data(), mem0);
  EXPECT_EQ(rx.spareBuffers(), 1u);
  EXPECT_EQ(*got4, m4);
}

// Messages queued before the application pops them each have their own buffer, even when
// they were assembled in recycled ones; the pool keeps the largest spare_buffers buffers.
TEST(FdpReceiver, RecyclePoolIsBoundedAndQueuedMessagesDoNotShare) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.spare_buffers = 3;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(0), 0);
  for (size_t k = 1; k <= 5; ++k) {
    std::vector<uint8_t> b;
    b.reserve(k * 10'000);
    rx.recycle(std::move(b));
  }
  rx.recycle(std::vector<uint8_t>{});  // nothing to keep
  EXPECT_EQ(rx.spareBuffers(), 3u);    // 30, 40, 50 kB
  uint32_t seq = 0, id = 0;
  std::vector<std::vector<uint8_t>> sent;
  for (uint32_t k = 0; k < 4; ++k) {  // queued without popping
    sent.push_back(randomBytes(25'000 + k, 10 + k));
    w.message(rx, seq, id++, sent.back(), 10 + k);
  }
  EXPECT_EQ(rx.spareBuffers(), 0u);
  std::vector<std::vector<uint8_t>> got;
  while (auto m = rx.pop()) got.push_back(std::move(*m));
  ASSERT_EQ(got.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(got[k], sent[k]) << k;
    EXPECT_GE(got[k].capacity(), 25'000u);
    for (size_t j = 0; j < k; ++j) EXPECT_NE(got[k].data(), got[j].data());
  }
  // The three recycled ones held three of the messages.
  size_t big = 0;
  for (auto& m : got) big += m.capacity() >= 30'000;
  EXPECT_GE(big, 3u);
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

// The last ACK's limit, from the datagrams one poll emits.
std::optional<uint32_t> pollAckLimit(Receiver& rx, Micros now) {
  std::optional<uint32_t> limit;
  rx.poll(now, [&](Route, std::span<const uint8_t> bytes) {
    ParseError err;
    auto d = parse(bytes, nullptr, &err);
    ASSERT_TRUE(d.has_value());
    if (d->header.type == Type::kAck) limit = d->ack.limit;
  });
  return limit;
}

// A missing seq holds the window's start, but not the in-flight cap: while it is repaired the
// limit follows the highest seq received (what the socket must hold), up to the window.
TEST(FdpReceiver, InFlightCapFollowsTheHighestSeqReceivedAndTheWindowBoundsIt) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.window_bytes = 64 * 1400;     // 64 datagrams of the ring
  c.in_flight_bytes = 16 * 1400;  // 16 beyond the highest received
  c.in_flight_min_datagrams = 0;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  ASSERT_EQ(rx.windowDatagrams(), 64u);
  ASSERT_EQ(rx.inFlightDatagrams(), 16u);
  EXPECT_EQ(pollAckLimit(rx, 1), 116u);  // nothing received: start + 16
  // 100 lost; 101..110 arrive: the limit follows 111 + 16, not 100 + 64.
  for (uint32_t s = 101; s <= 110; ++s) rx.onDatagram(w.data(s, s - 100), 10);
  EXPECT_EQ(pollAckLimit(rx, 3'000), 127u);
  EXPECT_EQ(rx.nextExpected(), 100u);
  // The sender uses each limit: 127 + 16, 143 + 16, then the window (from the missing seq)
  // is the bound: 100 + 64.
  uint32_t next = 111;
  Micros now = 3'000;
  std::vector<uint32_t> limits;
  for (uint32_t limit = 127; next < limit;) {
    for (; next < limit; ++next) rx.onDatagram(w.data(next, next - 100), now + 100);
    now += 3'000;
    auto l = pollAckLimit(rx, now);
    ASSERT_TRUE(l.has_value());
    limits.push_back(*l);
    limit = *l;
  }
  EXPECT_EQ(limits, (std::vector<uint32_t>{143, 159, 164, 164}));
  EXPECT_EQ(rx.stats().overflow, 0u);
  // The repair arrives: everything is delivered, and the limit moves on from 164 + 16.
  rx.onDatagram(w.data(100, 0), now + 100);
  EXPECT_EQ(rx.nextExpected(), 164u);
  EXPECT_EQ(pollAckLimit(rx, now + 3'000), 180u);
  size_t n = 0;
  while (rx.pop()) ++n;
  EXPECT_EQ(n, 64u);
}

// Without a cap (in_flight_bytes 0) the limit is the window from the first missing seq, as
// before the cap existed. A cap is at least in_flight_min_datagrams and at most socket_bytes.
TEST(FdpReceiver, WithoutAnInFlightCapTheWindowAloneSetsTheLimit) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.window_bytes = 64 * 1400;
  c.in_flight_bytes = 0;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  EXPECT_EQ(pollAckLimit(rx, 1), 164u);
  for (uint32_t s = 101; s <= 110; ++s) rx.onDatagram(w.data(s, s - 100), 10);
  EXPECT_EQ(pollAckLimit(rx, 3'000), 164u);

  c.in_flight_bytes = 1400;  // 1 datagram, raised to the minimum of 8
  c.in_flight_min_datagrams = 8;
  Receiver small(c);
  small.onDatagram(w.welcome(100), 0);
  EXPECT_EQ(small.inFlightDatagrams(), 8u);
  c.in_flight_bytes = 1u << 20;  // 749 datagrams, cut to what the socket holds: 20
  c.socket_bytes = 20 * 1400;
  Receiver cut(c);
  cut.onDatagram(w.welcome(100), 0);
  EXPECT_EQ(cut.inFlightDatagrams(), 20u);
  c.in_flight_bytes = 0;  // no cap asked for: the socket's still applies
  Receiver socket_only(c);
  socket_only.onDatagram(w.welcome(100), 0);
  EXPECT_EQ(socket_only.inFlightDatagrams(), 20u);
}

// A NACKed seq whose repair was overtaken by data the sender could only send after the NACK
// reached it (a seq at or beyond the limit of the ACK before the NACK) is asked for again at
// once: not a repair timeout later, and not held back by a socket backlog. Data below that
// limit proves nothing and changes nothing.
TEST(FdpReceiver, RepairOvertakenByLaterDataIsAskedAgainAtOnce) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.window_bytes = 256 * 1400;
  c.in_flight_bytes = 16 * 1400;
  c.in_flight_min_datagrams = 0;
  c.nack_retry = 50'000;
  c.nack_retry_min = 50'000;
  c.sender_timeout = 10'000'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  rx.onDatagram(w.data(100, 0), 10);
  rx.onDatagram(w.data(102, 2), 20);  // 101 lost
  auto first = nackTimes(rx, 101, 100, 5'000);
  ASSERT_EQ(first.size(), 1u);
  // The ACK before that NACK granted up to 102 + 1 + 16 = 119 (it went out at 100 µs, after
  // 102 arrived). Data up to 118 could have left the sender before the NACK arrived.
  for (uint32_t s = 103; s <= 118; ++s) rx.onDatagram(w.data(s, s - 100), 5'000);
  rx.setBacklog(true);
  EXPECT_TRUE(nackTimes(rx, 101, 5'100, 6'000).empty());
  EXPECT_EQ(rx.stats().renacked_early, 0u);
  // 119 needed a later ACK, sent after the NACK: the repair should have come before it.
  rx.onDatagram(w.data(119, 19), 6'050);
  auto again = nackTimes(rx, 101, 6'100, 6'300);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0], 6'100);
  EXPECT_EQ(rx.stats().renacked_seqs, 1u);
  EXPECT_EQ(rx.stats().renacked_early, 1u);
  // Asked again with a new mark: more data below it does not ask a third time.
  rx.onDatagram(w.data(120, 20), 6'400);
  EXPECT_TRUE(nackTimes(rx, 101, 6'500, 7'000).empty());
  rx.setBacklog(false);
  rx.onDatagram(w.data(101, 1), 7'100);
  size_t n = 0;
  while (rx.pop()) ++n;
  EXPECT_EQ(n, 21u);
}

// A seq another receiver NACKed (ours postponed: the repair is multicast) whose repair is
// then overtaken by later data is asked for by us at once, not after the postponement.
TEST(FdpReceiver, OvertakenRepairOfAnotherReceiversNackIsAskedForAtOnce) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.window_bytes = 256 * 1400;
  c.in_flight_bytes = 16 * 1400;
  c.in_flight_min_datagrams = 0;
  c.nack_delay = 1'000;
  c.nack_backoff = 1;
  c.nack_retry = 50'000;
  c.nack_retry_min = 50'000;
  c.sender_timeout = 10'000'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  rx.onDatagram(w.data(100, 0), 10);
  rx.onDatagram(w.data(102, 2), 20);  // 101 lost here, due at 1.02 ms
  EXPECT_EQ(pollAckLimit(rx, 100), 119u);
  // Another receiver's NACK for 101 arrives first.
  std::vector<uint8_t> other;
  Header h;
  h.type = Type::kNack;
  h.session = kSession;
  h.source = 77;
  h.packet = 1;
  NackBody nb;
  nb.ranges.push_back(SeqRange{101, 1});
  encodeNack(h, nb, nullptr, other);
  rx.onDatagram(other, 500);
  EXPECT_EQ(rx.stats().nacks_suppressed, 1u);
  EXPECT_TRUE(nackTimes(rx, 101, 600, 5'000).empty());  // postponed by a repair timeout
  for (uint32_t s = 103; s <= 118; ++s) rx.onDatagram(w.data(s, s - 100), 5'000);
  EXPECT_EQ(pollAckLimit(rx, 5'050), 135u);  // 118 + 1 + 16; 101 still waits
  rx.onDatagram(w.data(119, 19), 5'080);     // beyond the mark: the repair was lost
  auto asked = nackTimes(rx, 101, 5'100, 5'300);
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_EQ(asked[0], 5'100);
  EXPECT_EQ(rx.stats().renacked_seqs, 0u);  // our first request of it
}

// Held seqs keep their payload in buffers given back on delivery: however many ring slots the
// stream passes through, the buffers allocated follow the most seqs held at once (the window
// is large, so one buffer per slot would be up to 32 MiB for a receiver that loses a little).
TEST(FdpReceiver, HeldPayloadBuffersFollowTheMostHeldNotTheRingSize) {
  ReceiverConfig c;
  c.node_id = kMe;
  c.window_bytes = 256 * 1400;
  c.in_flight_bytes = 0;
  c.sender_timeout = 100'000'000;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(0), 0);
  Micros now = 10;
  uint32_t delivered = 0;
  // 200 rounds of: seq k lost, k+1..k+3 held, k repaired. 800 seqs, the ring 3 times over.
  for (uint32_t k = 0; k < 800; k += 4) {
    for (uint32_t s = k + 1; s <= k + 3; ++s) rx.onDatagram(w.data(s, s), now);
    rx.onDatagram(w.data(k, k), now + 5);
    now += 10;
    rx.poll(now, [](Route, std::span<const uint8_t>) {});
    while (auto m = rx.pop()) {
      EXPECT_EQ((*m)[0], static_cast<uint8_t>(delivered));
      ++delivered;
    }
  }
  EXPECT_EQ(delivered, 800u);
  EXPECT_EQ(rx.stats().max_held, 3u);
  EXPECT_EQ(rx.stats().slot_buffers, 3u);
  EXPECT_EQ(rx.stats().overflow, 0u);
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

// Delivered messages the application has not taken yet are counted by their bytes at the
// most (they hold credit as held datagrams do); taking them does not lower the figure.
TEST(FdpReceiver, CountsTheMostBytesOfMessagesWaitingToBeTaken) {
  ReceiverConfig c;
  c.node_id = kMe;
  Receiver rx(c);
  Wire w;
  rx.onDatagram(w.welcome(100), 0);
  ASSERT_TRUE(rx.welcomed());
  uint32_t next = 100;
  std::vector<uint8_t> a(3000, 1), b(500, 2), d(2000, 3);
  w.message(rx, next, 0, a, 10);
  w.message(rx, next, 1, b, 20);
  EXPECT_EQ(rx.stats().max_queued_bytes, 3500u);
  ASSERT_TRUE(rx.pop());
  ASSERT_TRUE(rx.pop());
  w.message(rx, next, 2, d, 30);
  EXPECT_EQ(rx.stats().max_queued_bytes, 3500u);
  w.message(rx, next, 3, a, 40);
  EXPECT_EQ(rx.stats().max_queued_bytes, 5000u);
}

}  // namespace
}  // namespace glcave::fdp
