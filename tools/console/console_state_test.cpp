#include "tools/console/console_state.h"

#include <gtest/gtest.h>

namespace glcave::console {
namespace {

status::Status st(const std::string& node, uint32_t seq, uint64_t frame) {
  status::Status s;
  s.origin = {node, node, 100, seq};
  s.state = status::State::kRunning;
  s.frames = frame;
  s.last_frame = frame;
  s.fps = 30;
  return s;
}

TEST(ConsoleState, ExpectedNodesShowBeforeTheyReport) {
  ConsoleState c(1000, {"front", "left"});
  auto j = c.nodesJson(0);
  ASSERT_EQ(j["nodes"].size(), 2u);
  EXPECT_EQ(j["nodes"][0]["state"], "not reporting");
  EXPECT_FALSE(j["nodes"][0]["alive"]);
}

TEST(ConsoleState, ANodeGoesSilentAfterTheLivenessTimeout) {
  ConsoleState c(1000, {});
  c.onStatus(st("front", 1, 10), 0);
  EXPECT_TRUE(c.alive("front", 1000));
  EXPECT_FALSE(c.alive("front", 1001));
  auto j = c.nodesJson(1500);
  EXPECT_EQ(j["nodes"][0]["state"], "silent");
  EXPECT_EQ(j["nodes"][0]["silent_ms"], 1500);
}

TEST(ConsoleState, EndedNodesAreNotAlive) {
  ConsoleState c(1000, {});
  auto s = st("front", 1, 10);
  s.state = status::State::kEnded;
  c.onStatus(s, 0);
  EXPECT_FALSE(c.alive("front", 10));
  EXPECT_EQ(c.nodesJson(10)["nodes"][0]["state"], "ended");
}

TEST(ConsoleState, OldDatagramsDoNotOverwriteNewerOnesAndRestartsAreCounted) {
  ConsoleState c(1000, {});
  c.onStatus(st("front", 5, 50), 0);
  c.onStatus(st("front", 4, 40), 10);  // late
  EXPECT_EQ(c.nodesJson(10)["nodes"][0]["frames"], 50);
  auto s = st("front", 1, 2);
  s.origin.boot = 200;  // a new process
  c.onStatus(s, 20);
  auto j = c.nodesJson(20)["nodes"][0];
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["restarts"], 1);
}

TEST(ConsoleState, FrameLagIsBehindTheLeadingLiveNodeAtOneInstant) {
  ConsoleState c(1000, {});
  auto a = st("front", 1, 100), b = st("left", 1, 97), d = st("right", 1, 95);
  a.last_swap_us = 1'000'000;
  b.last_swap_us = 1'000'000;
  d.last_swap_us = 900'000;  // reported 0.1 s earlier: at 30 fps it is 3 frames further now
  c.onStatus(a, 0);
  c.onStatus(b, 0);
  c.onStatus(d, 0);
  EXPECT_EQ(c.nodesJson(0)["nodes"][2]["frame_lag"], 2);
  auto j = c.nodesJson(0);
  EXPECT_EQ(j["lead_frame"], 100);
  EXPECT_EQ(j["nodes"][0]["node"], "front");
  EXPECT_EQ(j["nodes"][0]["frame_lag"], 0);
  EXPECT_EQ(j["nodes"][1]["frame_lag"], 3);
}

TEST(ConsoleState, SwapSpreadOfFramesEveryLiveNodeReported) {
  ConsoleState c(1000, {});
  auto a = st("a", 1, 11), b = st("b", 1, 11);
  a.swaps = {{10, 1'000'000}, {11, 1'016'000}};
  b.swaps = {{10, 1'000'400}};
  c.onStatus(a, 0);
  c.onStatus(b, 0);
  auto s = c.takeSpreads();
  ASSERT_EQ(s.size(), 1u);  // frame 10 only: b has not reported 11 yet
  EXPECT_DOUBLE_EQ(s[0], 0.4);
  b.origin.seq = 2;
  b.swaps = {{11, 1'015'000}};
  c.onStatus(b, 100);
  s = c.takeSpreads();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  auto sample = c.sample(100, 1.0);
  EXPECT_TRUE(sample["spread_ms"].is_null());  // taken above
  EXPECT_EQ(sample["fps"]["a"], 30);
  EXPECT_EQ(c.historyJson().size(), 1u);
}

TEST(ConsoleState, HistoryIsBounded) {
  ConsoleState c(1000, {}, 5);
  for (int i = 0; i < 20; ++i) c.sample(i, i);
  auto h = c.historyJson();
  ASSERT_EQ(h.size(), 5u);
  EXPECT_EQ(h[0]["t"], 15);
}

TEST(ConsoleState, ThumbnailsOfReportingNodesOnly) {
  ConsoleState c(1000, {});
  std::vector<uint8_t> rgb(4 * 2 * 3, 200);
  auto parts = status::splitThumbnail({"front", "front", 100, 0}, 1, 9, 4, 2, rgb);
  EXPECT_FALSE(c.onThumb(parts[0], 0));  // no status yet
  c.onStatus(st("front", 1, 9), 0);
  EXPECT_TRUE(c.onThumb(parts[0], 0));
  auto j = c.thumbJson("front");
  EXPECT_EQ(j["frame"], 9);
  EXPECT_EQ(j["width"], 4);
  EXPECT_EQ(j["rgb"], base64(rgb));
  EXPECT_TRUE(c.thumbJson("left").is_null());
}

TEST(ConsoleState, Base64) {
  EXPECT_EQ(base64({}), "");
  EXPECT_EQ(base64({'f'}), "Zg==");
  EXPECT_EQ(base64({'f', 'o'}), "Zm8=");
  EXPECT_EQ(base64({'f', 'o', 'o'}), "Zm9v");
}

}  // namespace
}  // namespace glcave::console

namespace glcave::console {
namespace {

TEST(ConsoleState, TheHostsWordHoldsUntilANewProcessReports) {
  ConsoleState c(1000, {});
  c.onStatus(st("front", 1, 10), 0);
  c.onHostState("front", "restarting", "restarted by the operator");
  EXPECT_FALSE(c.alive("front", 10));
  auto j = c.nodesJson(10)["nodes"][0];
  EXPECT_EQ(j["state"], "restarting");
  EXPECT_EQ(j["host_note"], "restarted by the operator");
  c.onStatus(st("front", 2, 11), 20);  // a late report of the old process
  EXPECT_EQ(c.nodesJson(20)["nodes"][0]["state"], "restarting");
  auto s = st("front", 1, 0);
  s.origin.boot = 300;  // the new process, joining
  s.state = status::State::kStarting;
  c.onStatus(s, 25);
  EXPECT_EQ(c.nodesJson(25)["nodes"][0]["state"], "restarting");
  s = st("front", 2, 12);
  s.origin.boot = 300;  // now replaying
  c.onStatus(s, 30);
  EXPECT_TRUE(c.alive("front", 30));
  j = c.nodesJson(30)["nodes"][0];
  EXPECT_EQ(j["state"], "running");
  EXPECT_FALSE(j.contains("host_note"));
  EXPECT_EQ(j["restarts"], 1);
}

TEST(ConsoleState, TheStreamsMasterRowTakesNoPartInTheSwapSpread) {
  ConsoleState c(1000, {});
  auto a = st("front", 1, 10), b = st("left", 1, 10), m = st("master", 1, 10);
  a.swaps = {{8, 1'000'000}};
  b.swaps = {{8, 1'002'000}};
  c.onStreamStatus(m, 0);  // no swaps: it would hold every frame incomplete
  c.onStatus(a, 0);
  c.onStatus(b, 0);
  auto spreads = c.takeSpreads();
  ASSERT_EQ(spreads.size(), 1u);
  EXPECT_DOUBLE_EQ(spreads[0], 2.0);
  EXPECT_EQ(c.nodesJson(0)["nodes"][2]["source"], "stream");  // front, left, master
}

TEST(ConsoleState, TheMastersOwnReportTakesItsRowWhileFreshElseTheSniffedFigures) {
  ConsoleState c(1000, {});
  // The row from the stream: repairs and NACKs as heard on the group.
  auto sniffed = st("master", 1, 40);
  sniffed.origin.boot = 77;  // the session
  sniffed.repairs = 2;
  sniffed.nacks_sent = 1;
  sniffed.bytes_per_s = 1000;
  c.onStreamStatus(sniffed, 0);
  auto j = c.nodesJson(0)["nodes"][0];
  EXPECT_EQ(j["figures"], "sniffed");
  EXPECT_EQ(j["repairs"], 2);
  EXPECT_FALSE(j.contains("sender"));
  // The master's own report of the same session.
  auto own = st("master", 1, 42);
  own.origin.wall = "";
  own.origin.boot = 77;
  own.bytes_per_s = 5000;
  own.sender = status::SenderFigures{31, 29, 17, 40, 1, 3, 123456, 789, 4, 0, 1500};
  c.onStatus(own, 100);
  c.onStreamStatus(st("master", 2, 43), 150);  // the stream's figures go on arriving
  j = c.nodesJson(200)["nodes"][0];
  EXPECT_EQ(j["source"], "stream");  // still the master's row
  EXPECT_EQ(j["figures"], "reported");
  EXPECT_EQ(j["repairs"], 31);
  EXPECT_EQ(j["nacks_sent"], 17);
  EXPECT_EQ(j["frames"], 42);
  EXPECT_EQ(j["bytes_per_s"], 5000);
  EXPECT_EQ(j["silent_ms"], 100);
  EXPECT_EQ(j["sender"]["unicast_repairs"], 29);
  EXPECT_EQ(j["sender"]["group_repairs"], 2);
  EXPECT_EQ(j["sender"]["members_dead"], 1);
  EXPECT_EQ(j["sender"]["window_stalls"], 3);
  EXPECT_EQ(j["sender"]["bytes_sent"], 123456);
  EXPECT_EQ(j["sender"]["receivers"], 4);
  EXPECT_DOUBLE_EQ(j["sender"]["srtt_ms"].get<double>(), 1.5);
  EXPECT_EQ(c.sample(200, 0.2)["bytes_per_s"]["master"], 5000);
  // An older report of the same boot does not overwrite the newer one.
  auto old = own;
  old.origin.seq = 0;
  old.sender->retransmits = 5;
  c.onStatus(old, 300);
  EXPECT_EQ(c.nodesJson(300)["nodes"][0]["repairs"], 31);
  // The report goes stale (an older master, or its reports lost): the sniffed ones again.
  c.onStreamStatus(st("master", 3, 60), 1500);
  j = c.nodesJson(1500)["nodes"][0];
  EXPECT_EQ(j["figures"], "sniffed");
  EXPECT_EQ(j["frames"], 60);
  EXPECT_FALSE(j.contains("sender"));
  EXPECT_TRUE(c.alive("master", 1500));
}

TEST(ConsoleState, AReportingMasterAloneIsTheMastersRowNotAWall) {
  ConsoleState c(1000, {});
  auto own = st("master", 1, 10);
  own.sender = status::SenderFigures{};
  auto a = st("front", 1, 10), b = st("left", 1, 10);
  a.swaps = {{8, 1'000'000}};
  b.swaps = {{8, 1'003'000}};
  c.onStatus(own, 0);
  c.onStatus(a, 0);
  c.onStatus(b, 0);
  auto spreads = c.takeSpreads();  // the master's report has no swaps and holds none back
  ASSERT_EQ(spreads.size(), 1u);
  EXPECT_DOUBLE_EQ(spreads[0], 3.0);
  auto j = c.nodesJson(0)["nodes"];  // front, left, master
  EXPECT_EQ(j[2]["source"], "stream");
  EXPECT_EQ(j[2]["figures"], "reported");
  EXPECT_TRUE(j[2]["alive"]);
  EXPECT_TRUE(j[2]["frame_lag"].is_null());
  EXPECT_FALSE(c.liveBoot("master", 0));
  EXPECT_FALSE(c.alive("master", 1001));
  EXPECT_EQ(c.nodesJson(1001)["nodes"][2]["state"], "silent");
}

}  // namespace
}  // namespace glcave::console
