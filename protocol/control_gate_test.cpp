#include "protocol/control_gate.h"

#include <gtest/gtest.h>

namespace glcave::noglp {
namespace {

Control at(uint64_t seen_frame, uint32_t counter) {
  Control c;
  c.seen_frame = seen_frame;
  c.counter = counter;
  c.from = "console";
  return c;
}

using V = ControlGate::Verdict;

TEST(ControlGate, EachMessageActsOnceAndCopiesAreDuplicates) {
  ControlGate g;
  std::string why;
  EXPECT_EQ(g.check(7, at(100, 1), 100, &why), V::kApply);
  EXPECT_EQ(g.check(7, at(100, 1), 101, &why), V::kDuplicate);  // the console's second copy
  EXPECT_EQ(g.check(7, at(100, 1), 102, &why), V::kDuplicate);
  EXPECT_EQ(g.check(7, at(100, 2), 102, &why), V::kApply);  // the next press, same frame (paused)
  EXPECT_EQ(g.check(7, at(90, 1), 102, &why), V::kDuplicate);  // counters only go up
}

TEST(ControlGate, StaleFutureAndFramelessMessagesAreRefusedWithALine) {
  ControlGate g(600);
  std::string why;
  EXPECT_EQ(g.check(1, at(0, 1), 50, &why), V::kRefused);
  EXPECT_EQ(why, "control 1 from 'console' refused: its sender has heard no frame of this session");
  EXPECT_EQ(g.check(1, at(100, 2), 1000, &why), V::kRefused);
  EXPECT_NE(why.find("more than 600 frames ago (replayed?)"), std::string::npos) << why;
  EXPECT_EQ(g.check(1, at(1009, 3), 1000, &why), V::kRefused);
  EXPECT_NE(why.find("ahead of frame 1000"), std::string::npos) << why;
  EXPECT_EQ(g.check(1, at(1008, 4), 1000, &why), V::kApply);   // a few frames ahead is fine
  EXPECT_EQ(g.check(1, at(400, 5), 1000, &why), V::kRefused);  // behind what was applied
  EXPECT_NE(why.find("before a control already applied (frame 1008)"), std::string::npos) << why;
}

TEST(ControlGate, AnOldMessageOfAnotherSenderCannotUndoANewerOne) {
  ControlGate g;
  std::string why;
  EXPECT_EQ(g.check(1, at(200, 1), 200, &why), V::kApply);  // console A pauses
  EXPECT_EQ(g.check(2, at(300, 1), 300, &why), V::kApply);  // console B resumes
  // A's pause recorded and sent again: a new source id to the gate, but an old frame.
  EXPECT_EQ(g.check(3, at(200, 1), 310, &why), V::kRefused);
}

TEST(ControlGate, SendersAreBounded) {
  ControlGate g;
  std::string why;
  for (uint32_t s = 1; s <= 100; ++s) EXPECT_EQ(g.check(s, at(10, 1), 10, &why), V::kApply);
  // The first senders were forgotten: their copies look new, but their frame still counts.
  EXPECT_EQ(g.check(100, at(10, 1), 10, &why), V::kDuplicate);
  EXPECT_EQ(g.check(1, at(10, 1), 10, &why), V::kApply);
}

}  // namespace
}  // namespace glcave::noglp
