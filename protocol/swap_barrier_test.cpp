#include "protocol/swap_barrier.h"

#include <gtest/gtest.h>

#include <queue>
#include <random>

namespace glcave::noglp {
namespace {

using Out = std::vector<std::vector<uint8_t>>;

std::vector<Ready> readysIn(const Out& out) {
  std::vector<Ready> r;
  for (const auto& b : out) {
    auto m = decode(b, nullptr);
    EXPECT_TRUE(m && std::holds_alternative<Ready>(*m));
    if (m) r.push_back(std::get<Ready>(*m));
  }
  return r;
}

const std::vector<std::string> kThree = {"a", "b", "c"};

TEST(SwapBarrier, OpensWhenEveryNodeArrived) {
  SwapBarrier a("a", kThree);
  EXPECT_FALSE(a.open(1));
  EXPECT_TRUE(a.arrive(1, 0));
  EXPECT_FALSE(a.open(1));
  Out out;
  a.poll(0, out);
  ASSERT_EQ(readysIn(out).size(), 1u);
  EXPECT_EQ(readysIn(out)[0], (Ready{"a", 1}));
  a.onReady(Ready{"b", 1}, 100);
  EXPECT_FALSE(a.open(1));
  a.onReady(Ready{"c", 1}, 200);
  EXPECT_TRUE(a.open(1));
  EXPECT_FALSE(a.open(2));
  EXPECT_EQ(a.stats().readys_received, 2u);
}

TEST(SwapBarrier, ReadyForALaterFrameCounts) {
  SwapBarrier a("a", kThree);
  a.onReady(Ready{"b", 7}, 0);
  a.onReady(Ready{"c", 9}, 0);
  a.arrive(5, 10);
  EXPECT_TRUE(a.open(5));
  EXPECT_TRUE(a.open(3));  // earlier frames stay open
  Out out;
  a.poll(10, out);  // the Ready still goes out once, for the others
  EXPECT_EQ(readysIn(out).size(), 1u);
  a.arrive(9, 20);
  EXPECT_FALSE(a.open(9));  // b is only at 7
  a.onReady(Ready{"b", 9}, 30);
  EXPECT_TRUE(a.open(9));
}

TEST(SwapBarrier, ArriveMustIncrease) {
  SwapBarrier a("a", kThree);
  EXPECT_TRUE(a.arrive(3, 0));
  EXPECT_FALSE(a.arrive(3, 1));
  EXPECT_FALSE(a.arrive(2, 1));
  EXPECT_EQ(a.arrived(), 3u);
}

TEST(SwapBarrier, AloneOpensAtOnce) {
  SwapBarrier a("a", {"a"});
  a.arrive(1, 0);
  EXPECT_TRUE(a.open(1));
}

TEST(SwapBarrier, RepeatsUntilOpenThenStops) {
  SwapBarrier a("a", {"a", "b"}, {.repeat_interval_us = 5000, .timeout_us = 500000});
  a.arrive(1, 1000);
  Out out;
  a.poll(1000, out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(a.nextDeadline(1000), 6000);
  a.poll(5999, out);
  EXPECT_EQ(out.size(), 1u);
  a.poll(6000, out);
  EXPECT_EQ(out.size(), 2u);
  a.poll(11000, out);
  EXPECT_EQ(out.size(), 3u);
  a.onReady(Ready{"b", 1}, 12000);
  EXPECT_TRUE(a.open(1));
  a.poll(16000, out);
  a.poll(100000, out);
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(a.nextDeadline(100000), SwapBarrier::kNever);
  EXPECT_EQ(a.stats().readys_sent, 3u);
}

TEST(SwapBarrier, DuplicatesAndOwnEchoAreHarmless) {
  SwapBarrier a("a", kThree);
  a.arrive(1, 0);
  for (int i = 0; i < 5; ++i) a.onReady(Ready{"b", 1}, i);
  a.onReady(Ready{"a", 1}, 5);  // our own Ready looped back
  EXPECT_FALSE(a.open(1));
  a.onReady(Ready{"c", 1}, 6);
  EXPECT_TRUE(a.open(1));
  EXPECT_EQ(a.stats().readys_received, 6u);
}

TEST(SwapBarrier, UnknownNamesAreIgnoredAndCounted) {
  SwapBarrier a("a", {"a", "b"});
  a.arrive(1, 0);
  a.onReady(Ready{"intruder", 1}, 0);
  a.onReady(Ready{"intruder", 2}, 0);
  EXPECT_FALSE(a.open(1));
  EXPECT_EQ(a.stats().unknown_readys, 2u);
  EXPECT_FALSE(a.isLive("intruder"));
  EXPECT_TRUE(a.isLive("b"));
}

TEST(SwapBarrier, BytesInterface) {
  SwapBarrier a("a", {"a", "b"});
  a.arrive(1, 0);
  std::string error;
  EXPECT_TRUE(a.onReady(encode(Ready{"b", 1}), 0, &error)) << error;
  EXPECT_TRUE(a.open(1));
  EXPECT_FALSE(a.onReady(encode(Bye{"x"}), 0, &error));
  EXPECT_EQ(error, "swap barrier: expected a Ready message, got Bye");
  auto bytes = encode(Ready{"b", 2});
  bytes.pop_back();
  EXPECT_FALSE(a.onReady(bytes, 0, &error));
  EXPECT_EQ(error, "swap barrier: noglp: Ready: truncated at offset 11 (field frame)");
  EXPECT_EQ(a.stats().bad_messages, 2u);
}

TEST(SwapBarrier, TimeoutDropsOnceAndOpens) {
  SwapBarrier a("a", kThree);
  a.onReady(Ready{"c", 0}, 0);  // heard from once: the normal timeout applies
  a.arrive(1, 1'000'000);
  a.onReady(Ready{"b", 1}, 1'001'000);
  Out out;
  a.poll(1'001'000, out);
  EXPECT_EQ(a.nextDeadline(1'001'000), 1'006'000);
  for (int64_t t = 1'006'000; t < 1'500'000; t += 5000) a.poll(t, out);
  EXPECT_EQ(a.nextDeadline(1'496'000), 1'500'000);
  a.poll(1'499'999, out);
  EXPECT_FALSE(a.open(1));
  a.poll(1'500'000, out);
  EXPECT_TRUE(a.open(1));
  auto events = a.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, SwapBarrier::Event::Kind::kDropped);
  EXPECT_EQ(events[0].text,
            "node c dropped from the swap barrier at frame 1 (no Ready within 500 ms)");
  EXPECT_FALSE(a.isLive("c"));
  EXPECT_EQ(a.stats().timeouts, 1u);
  // The next frame does not wait for c again.
  a.arrive(2, 1'600'000);
  a.onReady(Ready{"b", 2}, 1'601'000);
  EXPECT_TRUE(a.open(2));
  a.poll(5'000'000, out);
  EXPECT_TRUE(a.takeEvents().empty());
}

TEST(SwapBarrier, ANodeNeverHeardFromGetsTheFirstFrameTimeout) {
  // A slave still creating its context when the first frame arrives is not dropped after
  // 500 ms; one that has been heard from is.
  SwapBarrier a("a", kThree);
  a.onReady(Ready{"b", 0}, 0);
  a.arrive(1, 1'000'000);
  Out out;
  a.poll(1'500'000, out);
  auto events = a.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].text,
            "node b dropped from the swap barrier at frame 1 (no Ready within 500 ms)");
  EXPECT_TRUE(a.isLive("c"));
  a.poll(5'999'999, out);
  EXPECT_FALSE(a.open(1));
  EXPECT_EQ(a.nextDeadline(5'999'999), 6'000'000);
  a.poll(6'000'000, out);
  EXPECT_TRUE(a.open(1));
  events = a.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].text,
            "node c dropped from the swap barrier at frame 1 (no Ready within 5 s)");
}

TEST(SwapBarrier, DroppedNodeRejoinsOnProgressNotOnStaleDuplicates) {
  SwapBarrier a("a", {"a", "b"});
  a.onReady(Ready{"b", 1}, 0);
  a.arrive(1, 0);
  a.arrive(2, 10);
  Out out;
  a.poll(600'000, out);
  EXPECT_TRUE(a.open(2));
  EXPECT_EQ(a.takeEvents().size(), 1u);
  a.onReady(Ready{"b", 1}, 600'100);  // a late copy of an old Ready
  EXPECT_FALSE(a.isLive("b"));
  EXPECT_TRUE(a.takeEvents().empty());
  a.onReady(Ready{"b", 2}, 600'200);  // b is making progress again
  EXPECT_TRUE(a.isLive("b"));
  auto events = a.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, SwapBarrier::Event::Kind::kRejoined);
  EXPECT_EQ(events[0].text, "node b rejoined the swap barrier at frame 2");
  // b counts again: frame 3 waits for it, with a fresh timeout.
  a.arrive(3, 700'000);
  EXPECT_FALSE(a.open(3));
  a.onReady(Ready{"b", 3}, 700'500);
  EXPECT_TRUE(a.open(3));
  EXPECT_EQ(a.stats().rejoins, 1u);
}

TEST(SwapBarrier, RejoinedNodeGetsAFreshTimeout) {
  SwapBarrier a("a", kThree);
  a.onReady(Ready{"b", 0}, 0);
  a.arrive(1, 0);
  a.onReady(Ready{"c", 1}, 0);
  Out out;
  a.poll(500'000, out);  // b dropped at frame 1
  EXPECT_TRUE(a.open(1));
  a.arrive(2, 510'000);  // waits for c
  a.poll(510'000, out);
  a.onReady(Ready{"b", 1}, 900'000);  // b is back, behind us: it counts again
  EXPECT_TRUE(a.isLive("b"));
  a.poll(1'010'000, out);  // c's time is up, b has 500 ms from its rejoining
  EXPECT_FALSE(a.isLive("c"));
  EXPECT_FALSE(a.open(2));
  a.poll(1'399'999, out);
  EXPECT_FALSE(a.open(2));
  a.poll(1'400'000, out);
  EXPECT_TRUE(a.open(2));
  std::vector<std::string> texts;
  for (const auto& e : a.takeEvents()) texts.push_back(e.text);
  EXPECT_EQ(texts, (std::vector<std::string>{
                       "node b dropped from the swap barrier at frame 1 (no Ready within 500 ms)",
                       "node b rejoined the swap barrier at frame 1",
                       "node c dropped from the swap barrier at frame 2 (no Ready within 500 ms)",
                       "node b dropped from the swap barrier at frame 2 (no Ready within 500 ms)",
                   }));
}

TEST(SwapBarrier, ANodeStillTalkingIsNotDropped) {
  // b is behind, waiting on someone else's barrier, but repeating its Ready: it is alive.
  SwapBarrier a("a", {"a", "b"});
  a.arrive(2, 0);
  Out out;
  for (int64_t t = 0; t <= 1'000'000; t += 5000) {
    a.onReady(Ready{"b", 1}, t);
    a.poll(t, out);
  }
  EXPECT_TRUE(a.isLive("b"));
  EXPECT_FALSE(a.open(2));
  EXPECT_EQ(a.nextDeadline(1'000'000), 1'005'000);  // the next repeat
  a.poll(1'499'999, out);
  EXPECT_FALSE(a.open(2));
  a.poll(1'500'000, out);  // silent for 500 ms
  EXPECT_TRUE(a.open(2));
  EXPECT_FALSE(a.isLive("b"));
}

TEST(SwapBarrier, AnswersANodeThatIsBehind) {
  SwapBarrier a("a", {"a", "b"});
  a.onReady(Ready{"b", 4}, 0);
  a.arrive(4, 0);
  EXPECT_TRUE(a.open(4));
  Out out;
  a.poll(0, out);  // first Ready for 4
  ASSERT_EQ(out.size(), 1u);
  // b keeps repeating Ready 4: it missed ours. We answer (rate-limited) with our latest.
  a.onReady(Ready{"b", 4}, 10'000);
  a.poll(10'000, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(readysIn(out)[1], (Ready{"a", 4}));
  a.onReady(Ready{"b", 4}, 10'100);
  a.poll(10'100, out);
  EXPECT_EQ(out.size(), 2u);  // too soon after the last answer
  EXPECT_EQ(a.nextDeadline(10'100), 11'250);
  a.poll(11'250, out);
  EXPECT_EQ(out.size(), 3u);
  // A node at an older frame also gets our latest Ready.
  a.arrive(5, 20'000);
  a.poll(20'000, out);
  a.onReady(Ready{"b", 4}, 30'000);
  a.poll(30'000, out);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(readysIn(out)[4], (Ready{"a", 5}));
}

// ---- seeded simulation: 5 nodes, lossy/duplicating/reordering network ----

struct SimResult {
  std::vector<uint64_t> frames_done;     // per node
  std::vector<int64_t> max_open_gap_us;  // per node, between consecutive opens
  std::vector<int> long_gaps;            // per node, gaps >= timeout / 2
  std::vector<std::vector<SwapBarrier::Event>> events;
  uint64_t violations = 0;
};

// kill_node dies at kill_at_frame: just after arriving (before its Ready goes out), or, with
// kill_while_rendering, just after opening the frame before (while it renders).
SimResult simulate(uint32_t seed, double loss, int kill_node, uint64_t kill_at_frame,
                   uint64_t frames, bool kill_while_rendering = false) {
  constexpr int kNodes = 5;
  constexpr int64_t kTick = 100;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::string> names;
  for (int i = 0; i < kNodes; ++i) names.push_back("node" + std::to_string(i));

  struct Node {
    std::optional<SwapBarrier> barrier;
    bool alive = true;
    bool waiting = false;
    uint64_t frame = 1;
    uint64_t arrived = 0;  // the truth: highest frame arrived at
    int64_t render_done = 0;
    int64_t last_open = 0;
  };
  std::vector<Node> nodes(kNodes);
  for (int i = 0; i < kNodes; ++i) {
    nodes[i].barrier.emplace(names[i], names);
    nodes[i].render_done = static_cast<int64_t>(rng() % 3000);
  }
  struct Packet {
    int64_t at;
    uint64_t seq;
    int to;
    std::vector<uint8_t> bytes;
    bool operator>(const Packet& o) const { return at != o.at ? at > o.at : seq > o.seq; }
  };
  std::priority_queue<Packet, std::vector<Packet>, std::greater<>> net;
  uint64_t seq = 0;

  SimResult r;
  r.frames_done.assign(kNodes, 0);
  r.max_open_gap_us.assign(kNodes, 0);
  r.long_gaps.assign(kNodes, 0);
  r.events.resize(kNodes);
  const int64_t timeout = SwapBarrier::Options{}.timeout_us;

  for (int64_t now = 0; now < 600'000'000; now += kTick) {
    while (!net.empty() && net.top().at <= now) {
      const Packet& p = net.top();
      if (nodes[p.to].alive) {
        std::string error;
        EXPECT_TRUE(nodes[p.to].barrier->onReady(p.bytes, now, &error)) << error;
      }
      net.pop();
    }
    bool all_done = true;
    for (int i = 0; i < kNodes; ++i) {
      Node& n = nodes[i];
      if (!n.alive) continue;
      // A node that has done all its frames keeps listening and answering.
      const bool done = n.frame > frames;
      if (!done) all_done = false;
      if (!done && !n.waiting && now >= n.render_done) {
        n.barrier->arrive(n.frame, now);
        n.arrived = n.frame;
        n.waiting = true;
        if (i == kill_node && n.frame == kill_at_frame && !kill_while_rendering) {
          n.alive = false;  // dies just after arriving, before its Ready goes out
          continue;
        }
      }
      Out out;
      n.barrier->poll(now, out);
      for (auto& bytes : out) {
        for (int j = 0; j < kNodes; ++j) {
          if (j == i || u(rng) < loss) continue;
          const int copies = u(rng) < 0.1 ? 2 : 1;
          for (int c = 0; c < copies; ++c) {
            net.push({now + static_cast<int64_t>(rng() % 3000), seq++, j, bytes});
          }
        }
      }
      if (n.waiting && n.barrier->open(n.frame)) {
        for (int j = 0; j < kNodes; ++j) {
          if (nodes[j].alive && nodes[j].arrived < n.frame) ++r.violations;
        }
        if (n.frame > 1) {
          const int64_t gap = now - n.last_open;
          r.max_open_gap_us[i] = std::max(r.max_open_gap_us[i], gap);
          if (gap >= timeout / 2) ++r.long_gaps[i];
        }
        n.last_open = now;
        r.frames_done[i] = n.frame;
        ++n.frame;
        n.waiting = false;
        n.render_done = now + 300 + static_cast<int64_t>(rng() % 2700);
        if (i == kill_node && n.frame == kill_at_frame && kill_while_rendering) n.alive = false;
      }
      for (auto& e : n.barrier->takeEvents()) r.events[i].push_back(e);
    }
    if (all_done) break;
  }
  return r;
}

TEST(SwapBarrierSim, LossyNetworkNeverOpensEarlyAndNeverTimesOut) {
  for (double loss : {0.0, 0.1, 0.2, 0.3}) {
    SCOPED_TRACE("loss " + std::to_string(loss));
    const SimResult r = simulate(42 + static_cast<uint32_t>(loss * 100), loss, -1, 0, 1000);
    EXPECT_EQ(r.violations, 0u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(r.frames_done[i], 1000u) << i;
      EXPECT_TRUE(r.events[i].empty()) << i << ": " << r.events[i].front().text;
      EXPECT_EQ(r.long_gaps[i], 0) << i;
      EXPECT_LT(r.max_open_gap_us[i], 100'000) << i;
    }
  }
}

TEST(SwapBarrierSim, KilledNodeStallsTheOthersOnceByTheTimeout) {
  for (double loss : {0.0, 0.15, 0.3})
    for (bool while_rendering : {false, true}) {
      SCOPED_TRACE("loss " + std::to_string(loss) + (while_rendering ? " rendering" : ""));
      const SimResult r =
          simulate(7 + static_cast<uint32_t>(loss * 100), loss, 3, 400, 1000, while_rendering);
      EXPECT_EQ(r.violations, 0u);
      for (int i = 0; i < 5; ++i) {
        if (i == 3) {
          EXPECT_EQ(r.frames_done[i], 399u);
          continue;
        }
        EXPECT_EQ(r.frames_done[i], 1000u) << i;
        EXPECT_EQ(r.long_gaps[i], 1) << i;
        EXPECT_GE(r.max_open_gap_us[i], 500'000) << i;
        EXPECT_LT(r.max_open_gap_us[i], 600'000) << i;
        ASSERT_EQ(r.events[i].size(), 1u) << i << ": " << r.events[i].back().text;
        // Frame 399 where node3's last Readys for 399 were all lost to this node.
        const auto& e = r.events[i][0];
        EXPECT_EQ(e.kind, SwapBarrier::Event::Kind::kDropped);
        EXPECT_TRUE(e.frame == 400 || e.frame == 399) << e.text;
        EXPECT_EQ(e.text, "node node3 dropped from the swap barrier at frame " +
                              std::to_string(e.frame) + " (no Ready within 500 ms)");
      }
    }
}

}  // namespace
}  // namespace glcave::noglp
