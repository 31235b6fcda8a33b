// FDP state machines on a seeded simulated network: every message arrives once, in order,
// byte-identical, under loss, reordering, duplication, corruption and delay; the credit
// window is never exceeded; bad and foreign datagrams are rejected and counted.
#include "protocol/fdp_sim.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace glcave::fdp {
namespace {

struct Scenario {
  uint64_t seed = 1;
  LinkModel link;
  size_t receivers = 4;
  size_t messages = 300;
  size_t max_size = 20000;
  size_t datagram_size = 1400;
  size_t window_bytes = 256 << 10;
  uint32_t initial_seq = 1000;
  std::optional<Key> key;
  // Receiver r pops at most one message every slow_pop[r] µs (0 = as fast as it can).
  std::vector<Micros> slow_pop;
  Micros limit = 120'000'000;
  Micros repair_holdoff_max = SenderConfig{}.repair_holdoff_max;
};

struct Outcome {
  bool finished = false;
  std::vector<size_t> got;  // messages delivered per receiver
  std::vector<std::string> errors;
};

// Runs a full transfer and checks every delivered message against the sent one.
Outcome transfer(SimNet& net, const Scenario& s) {
  Outcome out;
  out.got.assign(s.receivers, 0);
  size_t queued = 0;
  std::vector<Micros> last_pop(s.receivers, 0);
  auto done = [&] {
    for (size_t r = 0; r < s.receivers; ++r)
      if (out.got[r] < s.messages) return false;
    return true;
  };
  auto step = [&](Micros now) {
    Sender& tx = net.sender();
    bool ready = tx.readyMembers() == s.receivers;
    while (ready && queued < s.messages && tx.unsentBytes() < 2 * s.window_bytes) {
      auto m = testMessage(s.seed, queued, s.max_size);
      EXPECT_TRUE(tx.queue(m));
      ++queued;
    }
    for (size_t r = 0; r < s.receivers; ++r) {
      Receiver& rx = *net.receivers()[r];
      Micros gap = r < s.slow_pop.size() ? s.slow_pop[r] : 0;
      while (gap == 0 || now - last_pop[r] >= gap) {
        auto m = rx.pop();
        if (!m) break;
        last_pop[r] = now;
        auto want = testMessage(s.seed, out.got[r], s.max_size);
        if (*m != want && out.errors.size() < 5)
          out.errors.push_back("receiver " + std::to_string(r) + " message " +
                               std::to_string(out.got[r]) + " differs");
        ++out.got[r];
      }
      for (auto& e : rx.takeEvents())
        if (e.kind == Event::Kind::kProtocolError || e.kind == Event::Kind::kDataLost)
          out.errors.push_back(e.text);
    }
    for (auto& e : tx.takeEvents())
      if (e.kind == Event::Kind::kMemberDead) out.errors.push_back(e.text);
  };
  out.finished = net.run(s.limit, done, step);
  return out;
}

SimNet makeNet(const Scenario& s) {
  SimNet net(s.seed, s.link);
  SenderConfig sc;
  sc.session = 0x5e551011;
  sc.node_id = 1;
  sc.initial_seq = s.initial_seq;
  sc.datagram_size = s.datagram_size;
  sc.key = s.key;
  sc.repair_holdoff_max = s.repair_holdoff_max;
  net.addSender(sc);
  for (size_t r = 0; r < s.receivers; ++r) {
    ReceiverConfig rc;
    rc.name = "wall" + std::to_string(r);
    rc.node_id = 100 + static_cast<uint32_t>(r);
    rc.window_bytes = s.window_bytes;
    rc.key = s.key;
    rc.seed = s.seed * 31 + r;
    net.addReceiver(rc);
  }
  return net;
}

void expectClean(SimNet& net, const Scenario& s, const Outcome& o) {
  EXPECT_TRUE(o.finished) << "timed out at " << net.now() << " µs";
  for (size_t r = 0; r < s.receivers; ++r) EXPECT_EQ(o.got[r], s.messages) << "receiver " << r;
  for (auto& e : o.errors) ADD_FAILURE() << e;
  for (auto& rx : net.receivers()) {
    const auto& st = rx->stats();
    EXPECT_EQ(st.overflow, 0u) << "window exceeded at " << rx->config().name;
    EXPECT_EQ(st.lost_messages, 0u);
    EXPECT_LE(st.max_held, rx->windowDatagrams());
  }
}

class LossyNetwork : public ::testing::TestWithParam<double> {};

TEST_P(LossyNetwork, EveryMessageOnceInOrderByteIdentical) {
  Scenario s;
  s.seed = 7 + static_cast<uint64_t>(GetParam() * 1000);
  s.link = LinkModel{GetParam(), 0.02, 0.0, 200, 400};
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  const auto& tx = net.sender().stats();
  std::printf("loss %.0f%%: %llu datagrams, %llu retransmits, %llu NACKs, %.1f ms simulated\n",
              GetParam() * 100, (unsigned long long)tx.datagrams_sent,
              (unsigned long long)tx.retransmits, (unsigned long long)tx.nacks_received,
              double(net.now()) / 1000);
  if (GetParam() == 0) {
    EXPECT_EQ(tx.retransmits, 0u);  // reordering within the NACK delay is not a loss
  } else if (GetParam() >= 0.05) {
    EXPECT_GT(tx.retransmits, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Loss, LossyNetwork, ::testing::Values(0.0, 0.01, 0.05, 0.10, 0.20));

TEST(Fdp, CorruptedDatagramsAreRejectedAndCounted) {
  Scenario s;
  s.link = LinkModel{0.01, 0.01, 0.03, 150, 300};
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  uint64_t rejected = net.sender().stats().rejected;
  for (auto& rx : net.receivers()) rejected += rx->stats().rejected;
  EXPECT_GT(rejected, 0u);
}

TEST(Fdp, SequenceNumbersWrapAround) {
  Scenario s;
  s.initial_seq = 0xFFFFFF00u;  // wraps within the first few messages
  s.link = LinkModel{0.05, 0.0, 0.0, 100, 300};
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
}

TEST(Fdp, LargeMessagesAndJumboDatagrams) {
  Scenario s;
  s.messages = 20;
  s.max_size = 3 << 20;  // larger than the window: the window is over datagrams in flight
  s.datagram_size = 8972;
  s.window_bytes = 1 << 20;
  s.link = LinkModel{0.02, 0.0, 0.0, 100, 200};
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
}

TEST(Fdp, SlowReceiverSlowsTheSenderWithoutOverflow) {
  Scenario s;
  s.messages = 200;
  s.max_size = 8000;
  s.window_bytes = 64 << 10;
  s.slow_pop = {0, 0, 0, 5000};  // receiver 3 takes one message every 5 ms
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  // The fast receivers cannot have run more than a window ahead of the slow one's pace:
  // the whole transfer takes at least the slow consumer's time.
  EXPECT_GE(net.now(), Micros(199) * 5000);
  EXPECT_GT(net.sender().stats().window_stalls, 0u);
}

TEST(Fdp, DeadReceiverIsDeclaredAndNoLongerHoldsTheWindow) {
  Scenario s;
  s.messages = 400;
  SimNet net = makeNet(s);
  std::vector<size_t> got(s.receivers, 0);
  size_t queued = 0;
  std::vector<std::string> dead;
  auto done = [&] { return got[0] == s.messages && got[1] == s.messages && got[2] == s.messages; };
  // (receiver 3's messages are popped while it lives, so only the crash can stop it)
  bool killed = false;
  auto step = [&](Micros) {
    Sender& tx = net.sender();
    if (queued >= 50 && !killed) {
      net.setAlive(3, false);  // receiver 3 crashes
      killed = true;
    }
    while (tx.liveMembers() >= 3 && queued < s.messages && tx.unsentBytes() < 100000) {
      tx.queue(testMessage(s.seed, queued, s.max_size));
      ++queued;
    }
    for (size_t r = 0; r < 4; ++r)
      while (auto m = net.receivers()[r]->pop()) {
        EXPECT_EQ(*m, testMessage(s.seed, got[r], s.max_size));
        ++got[r];
      }
    for (auto& e : tx.takeEvents())
      if (e.kind == Event::Kind::kMemberDead) dead.push_back(e.name);
  };
  ASSERT_TRUE(net.run(60'000'000, done, step))
      << "got " << got[0] << " " << got[1] << " " << got[2] << " queued " << queued << " dead "
      << dead.size() << " live " << net.sender().liveMembers();
  ASSERT_EQ(dead.size(), 1u);
  EXPECT_EQ(dead[0], "wall3");
  EXPECT_EQ(net.sender().liveMembers(), 3u);
  // Declared after the 2 s silence timeout, not before, and not much after.
  EXPECT_GE(net.now(), 2'000'000);
  EXPECT_LT(net.now(), 10'000'000);
}

TEST(Fdp, ForeignSessionDatagramsAreIgnored) {
  Scenario s;
  s.messages = 100;
  SimNet net = makeNet(s);
  // Another master on the same group: valid datagrams of session 999.
  for (uint32_t i = 0; i < 50; ++i) {
    std::vector<uint8_t> b;
    Header h;
    h.session = 999;
    h.source = 55;
    h.packet = i + 1;
    std::vector<uint8_t> junk(100, static_cast<uint8_t>(i));
    encodeData(h, DataBody{1000 + i, 0, 0, 1, junk}, nullptr, b);
    net.injectToReceivers(b);
  }
  Outcome first = transfer(net, s);  // the forged ones arrive before the join finishes
  expectClean(net, s, first);
  // After joining, more foreign datagrams are counted and ignored.
  for (uint32_t i = 0; i < 20; ++i) {
    std::vector<uint8_t> b;
    Header h;
    h.session = 999;
    h.source = 55;
    h.packet = 100 + i;
    encodeHeartbeat(h, HeartbeatBody{5000, 0}, nullptr, b);
    net.injectToReceivers(b);
  }
  net.run(
      net.now() + 10'000, [] { return false; }, [](Micros) {});
  for (auto& rx : net.receivers()) {
    EXPECT_EQ(rx->stats().foreign, 20u);
    EXPECT_EQ(rx->stats().lost_messages, 0u);
  }
}

TEST(Fdp, AuthenticationRejectsForgeriesAndReplays) {
  Scenario s;
  Key key{};
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(0xC0 + i);
  s.key = key;
  s.messages = 150;
  // Lossless and in order, so each captured datagram reached every receiver once, after its
  // WELCOME, before its replay (a datagram overtaking the WELCOME is ignored unrecorded).
  s.link = LinkModel{0.0, 0.0, 0.0, 100, 0};
  SimNet net = makeNet(s);
  net.setCapture(true);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);

  // Forger: knows the session and the sender's id (it watched the wire) but not the key.
  Key wrong = key;
  wrong[3] ^= 0xFF;
  const auto captured = net.senderCapture();
  size_t forged = 0;
  for (uint32_t i = 0; i < 200; ++i) {
    std::vector<uint8_t> b;
    Header h;
    h.session = 0x5e551011;
    h.source = 1;
    h.packet = 1'000'000 + i;
    std::vector<uint8_t> junk(64, 0xEE);
    encodeData(h, DataBody{5000 + i, 9999, 0, 1, junk}, &wrong, b);
    net.injectToReceivers(b);
    ++forged;
    // Unauthenticated datagrams of the right shape.
    b.clear();
    encodeData(h, DataBody{5000 + i, 9999, 0, 1, junk}, nullptr, b);
    net.injectToReceivers(b);
    ++forged;
  }
  // Replayer: re-sends every captured authentic datagram.
  std::vector<uint64_t> replays_before;
  for (auto& rx : net.receivers()) replays_before.push_back(rx->stats().replays);
  for (const auto& c : captured) net.injectToReceivers(c);
  net.run(
      net.now() + 100'000, [] { return false; }, [](Micros) {});

  for (size_t r = 0; r < net.receivers().size(); ++r) {
    auto& rx = net.receivers()[r];
    const auto& st = rx->stats();
    EXPECT_EQ(st.rejected_auth, forged) << rx->config().name;
    EXPECT_EQ(st.replays - replays_before[r], captured.size()) << rx->config().name;
    EXPECT_EQ(st.messages, s.messages) << "a forged or replayed message was delivered";
    EXPECT_FALSE(rx->pop()) << "a forged or replayed message was delivered";
  }
}

TEST(Fdp, LateJoinerStartsAtAMessageBoundaryWithoutRewind) {
  Scenario s;
  s.receivers = 2;
  SimNet net = makeNet(s);
  net.setAlive(1, false);  // receiver 1 is not up yet
  size_t queued = 0;
  std::vector<std::vector<uint8_t>> got1;
  size_t got0 = 0;
  bool joined = false;
  auto done = [&] { return queued == 200 && got0 == 200 && net.sender().idle(); };
  auto step = [&](Micros) {
    Sender& tx = net.sender();
    if (queued == 100 && !joined) {
      net.setAlive(1, true);
      joined = true;
    }
    bool wait = joined && tx.liveMembers() < 2;
    while (!wait && tx.liveMembers() >= 1 && queued < 200 && tx.unsentBytes() < 50000) {
      tx.queue(testMessage(s.seed, queued, s.max_size));
      ++queued;
      if (queued == 100) break;
    }
    while (auto m = net.receivers()[0]->pop()) {
      EXPECT_EQ(*m, testMessage(s.seed, got0, s.max_size));
      ++got0;
    }
    while (auto m = net.receivers()[1]->pop()) got1.push_back(*m);
  };
  ASSERT_TRUE(net.run(30'000'000, done, step));
  EXPECT_EQ(got0, 200u);
  // The late joiner has exactly the messages queued after it was welcomed, whole.
  ASSERT_FALSE(got1.empty());
  size_t first = 200 - got1.size();
  EXPECT_GE(first, 100u);
  for (size_t i = 0; i < got1.size(); ++i)
    EXPECT_EQ(got1[i], testMessage(s.seed, first + i, s.max_size)) << i;
}

TEST(Fdp, OversizeMessageIsRefusedWithAReason) {
  SenderConfig c;
  c.max_message = 1000;
  Sender tx(c);
  std::string err;
  std::vector<uint8_t> big(1001);
  EXPECT_FALSE(tx.queue(big, &err));
  EXPECT_NE(err.find("max_message"), std::string::npos) << err;
  EXPECT_TRUE(tx.queue(std::vector<uint8_t>(1000)));
}

// The sender measures the round trip (first transmission of a seq to its first NACK) and,
// when allowed to (repair_holdoff_max above repair_holdoff), ignores repeated NACKs of a seq
// repaired less than about one round trip ago.
TEST(Fdp, RepairHoldOffFollowsTheMeasuredRoundTrip) {
  for (Micros delay : {Micros{200}, Micros{10'000}}) {
    Scenario s;
    s.messages = 100;
    s.link = LinkModel{0.05, 0.0, 0.0, delay, 100};
    s.repair_holdoff_max = 50'000;
    SimNet net = makeNet(s);
    Outcome o = transfer(net, s);
    expectClean(net, s, o);
    const auto& tx = net.sender().stats();
    const auto& cfg = net.sender().config();
    EXPECT_GE(tx.srtt, 2 * delay) << "one-way delay " << delay;  // at least there and back
    EXPECT_LE(tx.srtt, 2 * delay + 20'000) << "one-way delay " << delay;
    EXPECT_GE(tx.repair_holdoff,
              std::max(cfg.repair_holdoff, std::min(tx.srtt, cfg.repair_holdoff_max)));
    EXPECT_LE(tx.repair_holdoff, cfg.repair_holdoff_max);
    if (delay >= 10'000) {
      EXPECT_GE(tx.repair_holdoff, 2 * delay);
    }
  }
}

// The round trip is measured without any loss too (a seq's first transmission to the ACK
// that first covers it): the master's status report showed srtt 0 in every run when only
// NACKs gave samples. It is at least there and back, and at most that plus the receivers'
// ACK delay (ack_interval at a burst's tail).
TEST(Fdp, RoundTripIsMeasuredFromAcksWithoutLoss) {
  for (Micros delay : {Micros{200}, Micros{10'000}}) {
    Scenario s;
    s.messages = 100;
    s.link = LinkModel{0.0, 0.0, 0.0, delay, 0};
    s.repair_holdoff_max = 50'000;
    SimNet net = makeNet(s);
    Outcome o = transfer(net, s);
    expectClean(net, s, o);
    const auto& tx = net.sender().stats();
    const Micros ack_delay = ReceiverConfig{}.ack_interval;
    EXPECT_EQ(tx.nacks_received, 0u);
    EXPECT_GE(tx.srtt, 2 * delay) << "one-way delay " << delay;
    EXPECT_LE(tx.srtt, 2 * delay + ack_delay + 100) << "one-way delay " << delay;
    // The hold-off follows it (within its bounds) although no NACK ever came.
    const auto& cfg = net.sender().config();
    EXPECT_GE(tx.repair_holdoff,
              std::min(std::max(cfg.repair_holdoff, 2 * delay), cfg.repair_holdoff_max));
  }
}

// Karn's rule: an ACK whose advance waited for a repair gives no sample, so at heavy loss
// with a long repair path the estimate stays near the round trip, not the repair time.
TEST(Fdp, RoundTripIgnoresAcksThatWaitedForARepair) {
  Scenario s;
  s.messages = 100;
  const Micros delay = 5'000;
  s.link = LinkModel{0.20, 0.0, 0.0, delay, 0};
  s.link.loss_to_sender = false;
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  const auto& tx = net.sender().stats();
  EXPECT_GT(tx.retransmits, 0u);
  EXPECT_GE(tx.srtt, 2 * delay);
  // A repaired seq's ACK comes at least a NACK delay and another round trip later.
  EXPECT_LE(tx.srtt, 2 * delay + ReceiverConfig{}.ack_interval + 500);
}

TEST(Fdp, NackSuppressionLimitsDuplicateRepairs) {
  // Eight receivers losing the same datagrams (loss on the shared sender link is modelled
  // per receiver here, so losses differ; suppression still caps repeats).
  Scenario s;
  s.receivers = 8;
  s.messages = 200;
  s.link = LinkModel{0.05, 0.0, 0.0, 300, 100};
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  const auto& tx = net.sender().stats();
  uint64_t suppressed = 0;
  for (auto& rx : net.receivers()) suppressed += rx->stats().nacks_suppressed;
  EXPECT_GT(suppressed + tx.repairs_suppressed, 0u);
  // Repairs stay within a small multiple of the datagrams actually lost somewhere.
  EXPECT_LT(tx.retransmits, tx.datagrams_sent);
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

TEST(Fdp, ReceiverThatNeverConsumesIsDeclaredStalled) {
  Scenario s;
  s.receivers = 2;
  s.messages = 300;
  s.window_bytes = 32 << 10;
  SimNet net = makeNet(s);
  SenderConfig sc = net.sender().config();
  sc.stall_timeout = 3'000'000;
  net.addSender(sc);
  size_t queued = 0, got = 0;
  std::vector<std::string> dead;
  auto done = [&] { return got == s.messages; };
  auto step = [&](Micros) {
    Sender& tx = net.sender();
    while (tx.liveMembers() >= 1 && queued < s.messages && tx.unsentBytes() < 50000) {
      tx.queue(testMessage(s.seed, queued, s.max_size));
      ++queued;
    }
    while (auto m = net.receivers()[0]->pop()) ++got;  // receiver 1 never pops
    for (auto& e : tx.takeEvents())
      if (e.kind == Event::Kind::kMemberDead) dead.push_back(e.text);
  };
  ASSERT_TRUE(net.run(60'000'000, done, step))
      << "got " << got << " queued " << queued << " dead " << dead.size() << " live "
      << net.sender().liveMembers() << " pending " << net.receivers()[1]->pendingMessages() << " "
      << (dead.size() > 1 ? dead[1] : "");
  ASSERT_EQ(dead.size(), 1u);
  EXPECT_NE(dead[0].find("wall1"), std::string::npos) << dead[0];
  EXPECT_NE(dead[0].find("no progress"), std::string::npos) << dead[0];
  EXPECT_GE(net.now(), 3'000'000);
  EXPECT_LT(net.now(), 8'000'000);  // once declared, it no longer holds the others
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

// Many seeds with every fault at once: loss, duplication, corruption, heavy reordering.
TEST(Fdp, SeedSweepWithAllFaults) {
  for (uint64_t seed = 100; seed < 130; ++seed) {
    Scenario s;
    s.seed = seed;
    s.messages = 120;
    s.link = LinkModel{0.02 + double(seed % 5) * 0.04, 0.05, 0.01, 100, 2000};
    s.initial_seq = static_cast<uint32_t>(0xFFFFFFFFull - seed * 37);
    s.receivers = 1 + seed % 5;
    if (seed % 3 == 0) {
      Key k{};
      k[0] = static_cast<uint8_t>(seed);
      s.key = k;
    }
    SimNet net = makeNet(s);
    Outcome o = transfer(net, s);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expectClean(net, s, o);
  }
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

TEST(Fdp, DroppedMemberNoLongerHoldsTheWindow) {
  Scenario s;
  s.receivers = 2;
  s.messages = 100;
  s.window_bytes = 16 << 10;
  SimNet net = makeNet(s);
  size_t queued = 0, got = 0;
  bool dropped = false;
  auto done = [&] { return got == s.messages; };
  auto step = [&](Micros now) {
    Sender& tx = net.sender();
    if (!dropped && queued >= 10) {
      net.setAlive(1, false);
      if (now > 100'000) {  // long before the 2 s dead timeout
        EXPECT_TRUE(tx.dropMember("wall1", "swap barrier timeout"));
        EXPECT_FALSE(tx.dropMember("nobody", "test"));
        dropped = true;
      }
    }
    while (tx.readyMembers() >= 1 && queued < s.messages && tx.unsentBytes() < 20000) {
      tx.queue(testMessage(s.seed, queued, s.max_size));
      ++queued;
    }
    while (auto m = net.receivers()[0]->pop()) ++got;
    while (net.receivers()[1]->pop()) {
    }
  };
  ASSERT_TRUE(net.run(10'000'000, done, step))
      << "got " << got << " queued " << queued << " dropped " << dropped << " ready "
      << net.sender().readyMembers() << " live " << net.sender().liveMembers();
  EXPECT_LT(net.now(), 2'000'000);
  auto events = net.sender().takeEvents();
  bool reported = false;
  for (auto& e : events)
    if (e.kind == Event::Kind::kMemberDead && e.name == "wall1") reported = true;
  EXPECT_TRUE(reported);
}

TEST(Fdp, ABarrierDropSparesAMemberStillHeardFrom) {
  // The swap barrier gives up on a wall that is merely slow: its transport still ACKs, so
  // dropMember with a hearing window leaves it in the stream; once it is really gone (no
  // datagram for longer than the window) the same call drops it.
  Scenario s;
  s.receivers = 2;
  s.messages = 20;
  SimNet net = makeNet(s);
  Outcome o = transfer(net, s);
  expectClean(net, s, o);
  Sender& tx = net.sender();
  net.run(
      net.now() + 300'000, [] { return false; }, [](Micros) {});  // keepalives flow
  EXPECT_FALSE(tx.dropMember("wall1", "swap barrier timeout", net.now(), 400'000));
  EXPECT_EQ(tx.liveMembers(), 2u);
  EXPECT_EQ(tx.stats().drops_spared, 1u);
  net.setAlive(1, false);
  net.run(
      net.now() + 600'000, [] { return false; }, [](Micros) {});
  EXPECT_TRUE(tx.dropMember("wall1", "swap barrier timeout", net.now(), 400'000));
  EXPECT_EQ(tx.liveMembers(), 1u);
}

TEST(Fdp, RestartedMasterIsFollowedIntoItsNewSession) {
  // A master's process dies mid-stream (nothing more from session A) and a new one starts
  // on the same group (session B): the receivers stay in A while B is merely foreign, then
  // once A has been silent past the sender timeout they drop A and join B, which delivers
  // its own messages from the first, in order.
  Scenario s;
  s.receivers = 3;
  s.messages = 50;
  s.link = LinkModel{0.02, 0.0, 0.0, 200, 400};
  SimNet net = makeNet(s);
  Outcome first = transfer(net, s);
  expectClean(net, s, first);
  for (auto& rx : net.receivers()) EXPECT_EQ(rx->session(), 0x5e551011u);
  // The old master starts one more large message and dies with it on the wire.
  net.sender().queue(testMessage(s.seed, 999, 100000));
  net.run(
      net.now() + 100, [] { return false; }, [](Micros) {});
  Micros died = net.now();
  SenderConfig sc;
  sc.session = 0xb0b0;
  sc.node_id = 7;
  sc.initial_seq = 4000000000u;  // near the wrap, unrelated to A's numbers
  net.addSender(sc);
  size_t queued = 0;
  std::vector<size_t> got(s.receivers, 0);
  std::vector<int> switched(s.receivers, 0);
  auto done = [&] {
    for (size_t n : got)
      if (n < s.messages) return false;
    return true;
  };
  auto step = [&](Micros now) {
    Sender& tx = net.sender();
    while (tx.readyMembers() == s.receivers && queued < s.messages)
      tx.queue(testMessage(77, queued++, 5000));
    for (size_t r = 0; r < s.receivers; ++r) {
      Receiver& rx = *net.receivers()[r];
      while (auto m = rx.pop()) {
        if (rx.session() == 0x5e551011u) {  // A's last message, if it got through
          EXPECT_EQ(got[r], 0u) << "receiver " << r << ": A after B";
          continue;
        }
        EXPECT_EQ(rx.session(), 0xb0b0u);
        EXPECT_GE(now - died, 2'000'000) << "receiver " << r << " left A too early";
        EXPECT_EQ(*m, testMessage(77, got[r], 5000)) << "receiver " << r << " message " << got[r];
        ++got[r];
      }
      for (auto& e : rx.takeEvents())
        if (e.kind == Event::Kind::kNewSession) {
          ++switched[r];
          EXPECT_NE(e.text.find("joining session 45232"), std::string::npos) << e.text;
        }
    }
  };
  ASSERT_TRUE(net.run(net.now() + 20'000'000, done, step));
  for (size_t r = 0; r < s.receivers; ++r) {
    EXPECT_EQ(switched[r], 1) << "receiver " << r;
    EXPECT_EQ(net.receivers()[r]->stats().sessions_changed, 1u);
    EXPECT_EQ(net.receivers()[r]->stats().lost_messages, 0u);
  }
}

}  // namespace
}  // namespace glcave::fdp

namespace glcave::fdp {
namespace {

// A bulk transfer on the throughput model (tests/bench/fdp_sim_bench.cpp measures the same
// over seeds): 4 receivers at 100 MB/s behind a 125 MB/s sender link, 50 µs one way.
struct BulkRun {
  Micros micros = 0;
  uint64_t queue_drops = 0, overflow = 0, retransmits = 0, unicast_repairs = 0, dead = 0;
  uint64_t duplicates = 0;  // at the receivers, all together
  bool finished = false, intact = true;
};

BulkRun bulk(uint64_t seed, double loss, size_t bytes, size_t in_flight, size_t queue,
             size_t datagram_size = 1400, size_t in_flight_min = 256, bool unicast_repairs = true) {
  LinkModel link;
  link.loss = loss;
  link.delay = 50;
  link.sender_rate = 125e6;
  link.receiver_rate = 100e6;
  link.receiver_queue = queue;
  link.loss_to_sender = false;
  SimNet net(seed, link);
  SenderConfig sc;
  sc.initial_seq = 0xFFFFF000u;  // wraps during the run
  sc.datagram_size = datagram_size;
  sc.unicast_repairs = unicast_repairs;
  net.addSender(sc);
  for (uint32_t r = 0; r < 4; ++r) {
    ReceiverConfig rc;
    rc.name = "wall" + std::to_string(r);
    rc.node_id = 10 + r;
    rc.seed = seed * 7 + r;
    rc.in_flight_bytes = in_flight;
    rc.in_flight_min_datagrams = in_flight_min;
    rc.socket_bytes = in_flight ? queue / 3 : 0;  // as the endpoint: a third of the buffer
    net.addReceiver(rc);
  }
  BulkRun out;
  size_t queued = 0, sent_msgs = 0;
  std::vector<size_t> got(4, 0), bytes_got(4, 0);
  Micros start = -1;
  auto done = [&] {
    if (queued < bytes || !net.sender().idle()) return false;
    for (size_t g : bytes_got)
      if (g < queued) return false;
    return true;
  };
  auto step = [&](Micros now) {
    Sender& tx = net.sender();
    if (tx.readyMembers() == 4) {
      if (start < 0) start = now;
      while (queued < bytes && tx.unsentBytes() < (4u << 20)) {
        auto m = testMessage(seed, sent_msgs++, 1u << 20);
        EXPECT_TRUE(tx.queue(m));
        queued += m.size();
      }
    }
    for (size_t r = 0; r < 4; ++r) {
      Receiver& rx = *net.receivers()[r];
      while (auto m = rx.pop()) {
        if (*m != testMessage(seed, got[r], 1u << 20)) out.intact = false;
        ++got[r];
        bytes_got[r] += m->size();
      }
      rx.takeEvents();
    }
    for (auto& e : tx.takeEvents())
      if (e.kind == Event::Kind::kMemberDead) {
        ADD_FAILURE() << e.text;
        ++out.dead;
      }
  };
  out.finished = net.run(60'000'000, done, step);
  out.micros = net.now() - std::max<Micros>(start, 0);
  out.queue_drops = net.queueDrops();
  out.retransmits = net.sender().stats().retransmits;
  out.unicast_repairs = net.sender().stats().unicast_repairs;
  for (auto& rx : net.receivers()) {
    out.overflow += rx->stats().overflow;
    out.duplicates += rx->stats().duplicates;
  }
  return out;
}

// Issue 2's target on the simulated network: at 5 % loss on every receiver the transfer
// keeps at least 70 % of its lossless goodput (a missing seq no longer shuts the window, and
// a lost repair is asked for again as soon as later data shows it), everything intact.
TEST(Fdp, FivePercentLossKeepsSeventyPercentOfLosslessGoodput) {
  const size_t bytes = 16u << 20;
  std::vector<double> ratios;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    BulkRun clean = bulk(seed, 0, bytes, ReceiverConfig{}.in_flight_bytes, 16u << 20);
    BulkRun lossy = bulk(seed, 0.05, bytes, ReceiverConfig{}.in_flight_bytes, 16u << 20);
    ASSERT_TRUE(clean.finished && lossy.finished);
    EXPECT_TRUE(clean.intact && lossy.intact);
    EXPECT_EQ(clean.retransmits, 0u);
    EXPECT_GT(lossy.retransmits, 0u);
    EXPECT_EQ(lossy.overflow + clean.overflow, 0u);
    EXPECT_EQ(lossy.queue_drops + clean.queue_drops, 0u);
    ratios.push_back(double(clean.micros) / double(lossy.micros));
    std::printf("seed %llu simulated: lossless %.1f ms, 5%% loss %.1f ms (%llu repairs): %.0f %%\n",
                (unsigned long long)seed, double(clean.micros) / 1000, double(lossy.micros) / 1000,
                (unsigned long long)lossy.retransmits, ratios.back() * 100);
  }
  std::sort(ratios.begin(), ratios.end());
  EXPECT_GE(ratios[1], 0.70);  // the median of the three seeds
}

// The in-flight cap keeps what the sender has beyond the highest seq received within the
// socket buffer, though the window (32 MiB) is far larger: no datagram is dropped for a full
// queue. Without the cap the same window overruns a 512 KiB queue.
TEST(Fdp, InFlightCapKeepsTheSocketQueueFromOverflowing) {
  const size_t bytes = 4u << 20, queue = 512u << 10;
  BulkRun capped = bulk(5, 0, bytes, queue / 3, queue);
  BulkRun uncapped = bulk(5, 0, bytes, 0, queue);
  ASSERT_TRUE(capped.finished && uncapped.finished);
  EXPECT_TRUE(capped.intact && uncapped.intact);
  EXPECT_EQ(capped.queue_drops, 0u);
  EXPECT_EQ(capped.retransmits, 0u);
  EXPECT_GT(uncapped.queue_drops, 0u);  // repaired, but lost first
}

// A repair asked for by one receiver goes to that receiver only: at 5 % independent loss
// most repairs are unicast, and the other receivers no longer take a copy of each (with
// repairs to the group every receiver got every other receiver's repairs).
TEST(Fdp, RepairsAskedForByOneReceiverGoToItAlone) {
  const size_t bytes = 4u << 20, in_flight = ReceiverConfig{}.in_flight_bytes;
  BulkRun unicast = bulk(11, 0.05, bytes, in_flight, 16u << 20);
  BulkRun group = bulk(11, 0.05, bytes, in_flight, 16u << 20, 1400, 256, false);
  ASSERT_TRUE(unicast.finished && group.finished);
  EXPECT_TRUE(unicast.intact && group.intact);
  EXPECT_EQ(unicast.overflow + group.overflow, 0u);
  EXPECT_GT(unicast.unicast_repairs, unicast.retransmits / 2);
  EXPECT_EQ(group.unicast_repairs, 0u);
  // Each group repair is a duplicate at about 3 of the 4 receivers.
  EXPECT_GT(group.duplicates, 2 * group.retransmits);
  EXPECT_LT(unicast.duplicates, unicast.retransmits / 2);
}

// Jumbo and 60 000-byte datagrams with the 1 MiB in-flight cap alone (no 256-datagram
// minimum: 17 datagrams of 60 000 bytes in flight), at 5 % loss: every receiver stays alive
// (none is declared dead, nothing is retired that one still needs) and gets everything.
// Issue 2 saw a receiver declared dead ("silent for 2000 ms") in net.loopback_1GB under load
// with this cap; the simulated protocol does not do it (docs/performance.md).
TEST(Fdp, LargeDatagramsWithTheInFlightCapAloneKeepEveryReceiverAlive) {
  for (size_t dg : {size_t{8972}, size_t{60000}}) {
    BulkRun r = bulk(3, 0.05, 8u << 20, 1u << 20, 16u << 20, dg, 0);
    ASSERT_TRUE(r.finished) << dg;
    EXPECT_TRUE(r.intact) << dg;
    EXPECT_EQ(r.dead, 0u) << dg;
    EXPECT_EQ(r.overflow + r.queue_drops, 0u) << dg;
    EXPECT_GT(r.retransmits, 0u) << dg;
  }
}

}  // namespace
}  // namespace glcave::fdp
