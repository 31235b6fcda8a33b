#include "tools/console/stream_monitor.h"

#include <gtest/gtest.h>

#include "protocol/noglp.h"

namespace glcave::console {
namespace {

fdp::Header hdr(fdp::Type t, uint32_t session, uint32_t source, uint64_t packet) {
  fdp::Header h;
  h.type = t;
  h.session = session;
  h.source = source;
  h.packet = packet;
  return h;
}

std::vector<uint8_t> data(uint32_t session, uint32_t seq, size_t payload, uint64_t packet) {
  std::vector<uint8_t> p(payload, 0xAB), out;
  fdp::DataBody b;
  b.seq = seq;
  b.payload = p;
  fdp::encodeData(hdr(fdp::Type::kData, session, 7, packet), b, nullptr, out);
  return out;
}

std::vector<uint8_t> ready(uint32_t session, const std::string& node, uint64_t frame) {
  auto msg = noglp::encode(noglp::Ready{node, frame});
  std::vector<uint8_t> out;
  fdp::encodeOob(hdr(fdp::Type::kOob, session, 7, frame + 1000), fdp::OobBody{msg}, nullptr, out);
  return out;
}

TEST(StreamMonitor, TheMasterRowComesFromItsReadysAndItsDataOnTheWire) {
  StreamMonitor m;
  EXPECT_FALSE(m.report(0));  // nothing heard yet
  size_t bytes = 0;
  for (uint32_t k = 0; k < 10; ++k) {
    auto d = data(42, 100 + k, 1000, k);
    bytes += d.size();
    m.onDatagram(d, 0, 0);
  }
  m.onDatagram(data(42, 105, 1000, 11), 0, 0);  // a repair (seq heard before)
  bytes += data(42, 105, 1000, 11).size();
  for (uint64_t f = 1; f <= 30; ++f) m.onDatagram(ready(42, "master", f), 0, 5'000 + f);
  m.onDatagram(ready(42, "front", 99), 0, 0);  // a wall's Ready: not the master's frame
  auto s = m.report(500'000);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->origin.node, "master");
  EXPECT_EQ(s->origin.boot, 42u);
  EXPECT_EQ(s->frames, 30u);
  EXPECT_EQ(s->last_frame, 30u);
  EXPECT_EQ(s->last_swap_us, 5'030);
  EXPECT_EQ(s->repairs, 1u);
  EXPECT_EQ(s->fps, 0.0f);  // no earlier report to measure a rate from
  for (uint64_t f = 31; f <= 60; ++f) m.onDatagram(ready(42, "master", f), 0, 0);
  auto d = data(42, 200, 500, 50);
  m.onDatagram(d, 0, 0);
  s = m.report(1'000'000);  // 0.5 s later: 30 frames, d.size() bytes
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ(s->fps, 60.0f);
  EXPECT_FLOAT_EQ(s->bytes_per_s, static_cast<float>(d.size()) * 2);
  EXPECT_FALSE(m.report(1'500'000));  // the master fell silent: no report, the row goes silent
  (void)bytes;
}

TEST(StreamMonitor, ANewSessionStartsTheCountOverAndBadDatagramsAreCounted) {
  StreamMonitor m;
  m.onDatagram(data(1, 10, 100, 1), 0, 0);
  m.onDatagram(ready(1, "master", 500), 0, 0);
  m.report(0);
  m.onDatagram(data(2, 7, 100, 1), 0, 0);  // another master (restarted)
  m.onDatagram(ready(2, "master", 3), 0, 0);
  auto s = m.report(250'000);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->origin.boot, 2u);
  EXPECT_EQ(s->frames, 3u);
  EXPECT_EQ(s->repairs, 0u);
  std::vector<uint8_t> junk = {1, 2, 3};
  m.onDatagram(junk, 0, 0);
  auto d = data(2, 8, 100, 2);
  d[d.size() / 2] ^= 0xFF;  // CRC no longer matches
  m.onDatagram(d, 0, 0);
  EXPECT_EQ(m.bad(), 2u);
}

}  // namespace
}  // namespace glcave::console
