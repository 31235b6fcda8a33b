// The journal worker gives the same snapshot as a journal fed on the caller's thread.
#include "netdriver/journal_worker.h"

#include <gtest/gtest.h>

#include "gl_model.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"

using namespace glcave;

namespace {
std::vector<uint8_t> frameRecords(uint32_t frame) {
  std::vector<uint8_t> b;
  ByteWriter w(b);
  auto rec = [&](uint16_t id, std::initializer_list<uint32_t> fields) {
    w.u16(id);
    w.u16(0);
    w.u32(static_cast<uint32_t>(fields.size() * 4));
    for (uint32_t f : fields) w.u32(f);
  };
  if (frame == 1) {
    rec(nd::kRecContextCreate, {1, 0});
    rec(nd::kRecMakeCurrent, {1});
  }
  rec(nd::kRecDrawableSize, {64, 64});
  rec(gl::k_glEnable, {0x0B71 + frame % 3});  // a few enables, the same ones again and again
  rec(gl::k_glDisable, {0x0B71 + (frame + 1) % 3});
  return b;
}
}  // namespace

TEST(JournalWorker, SnapshotEqualsTheSynchronousJournals) {
  nd::JournalWorker worker(nullptr, 1000000);
  journal::Journal direct;
  for (uint32_t f = 1; f <= 500; ++f) {
    auto recs = frameRecords(f);
    ASSERT_TRUE(direct.add(recs));
    direct.endFrame(f);
    worker.add(recs);
    EXPECT_TRUE(recs.empty());  // handed over, not copied
    worker.endFrame(f);
  }
  std::vector<uint8_t> snap;
  ASSERT_TRUE(worker.caughtUp([&](journal::Journal& j) { snap = j.snapshot(); }));
  EXPECT_EQ(snap, direct.snapshot());
  EXPECT_EQ(worker.failure(), "");
}

TEST(JournalWorker, AMalformedBatchStopsItWithTheReason) {
  nd::JournalWorker worker(nullptr, 1000000);
  std::vector<uint8_t> bad = {1, 0, 0, 0, 200, 0, 0, 0};
  worker.add(bad);
  worker.endFrame(1);
  EXPECT_FALSE(
      worker.caughtUp([](journal::Journal&) { ADD_FAILURE() << "ran on a failed journal"; }));
  EXPECT_NE(worker.failure().find("past the end"), std::string::npos) << worker.failure();
}

TEST(JournalWorker, BulkRecordsHandedOverEqualTheCopiedOnes) {
  // Big uploads (kept by reference to the handed-over batch) into two buffers, each frame
  // superseding the last; the program reuses the buffers the worker gives back.
  nd::JournalWorker worker(nullptr, 1000000);
  journal::Journal direct;
  for (uint32_t f = 1; f <= 60; ++f) {
    std::vector<uint8_t> b;
    ByteWriter w(b);
    if (f == 1) {
      w.u16(nd::kRecContextCreate), w.u16(0), w.u32(8), w.u32(1), w.u32(0);
      w.u16(nd::kRecMakeCurrent), w.u16(0), w.u32(4), w.u32(1);
    }
    const uint32_t n = 40000 + f % 3;  // now and then a size of its own: a new region
    w.u16(nd::kRecBufferWrite), w.u16(0), w.u32(16 + n), w.u32(1 + f % 2), w.u64(0), w.u32(n);
    b.resize(b.size() + n, static_cast<uint8_t>(f));
    ASSERT_TRUE(direct.add(b));
    direct.endFrame(f);
    worker.add(b);
    b.assign(100000, 0xEE);  // the program fills what it got back
    worker.endFrame(f);
  }
  std::vector<uint8_t> snap;
  ASSERT_TRUE(worker.caughtUp([&](journal::Journal& j) { snap = j.snapshot(); }));
  EXPECT_EQ(snap, direct.snapshot());
  EXPECT_GT(snap.size(), 80000u);  // both buffers' last data
}
