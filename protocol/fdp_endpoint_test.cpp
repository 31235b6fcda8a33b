// FdpSender::flush on real sockets (loopback multicast): the master calls it at exit so the
// walls get the end of the stream. It must wait for a receiver that is slow but still
// acknowledging, and give up on one that stopped. The receiver's window is kept small, so
// the receiver acknowledges only as fast as its application reads.
#include "protocol/fdp_endpoint.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace glcave::fdp {
namespace {

using Clock = std::chrono::steady_clock;

uint16_t freePort() {
  std::string err;
  auto s = UdpSocket::openBound(Endpoint::fromHost(0, 0), &err);
  EXPECT_TRUE(s.has_value()) << err;
  return s ? s->localEndpoint().port : 0;
}

NetConfig loopbackGroup(int salt) {
  NetConfig c;
  unsigned pid = static_cast<unsigned>(::getpid());
  c.group = "239.255." + std::to_string(100 + (pid % 100)) + "." +
            std::to_string(1 + ((pid / 100 + 200 + static_cast<unsigned>(salt)) % 250));
  c.port = freePort();
  c.interface_addr = "127.0.0.1";
  EXPECT_EQ(validateNetConfig(c), "");
  return c;
}

constexpr size_t kMessages = 40;
constexpr size_t kMessageBytes = 16 << 10;  // 640 KiB in all, ten times the receiver's window

struct Pair {
  std::unique_ptr<FdpSender> tx;
  std::unique_ptr<FdpReceiver> rx;
};

Pair openPair(int salt) {
  NetConfig net = loopbackGroup(salt);
  ReceiverConfig rc;
  rc.name = "slow";
  rc.window_bytes = 64 << 10;
  std::string err;
  Pair p;
  p.rx = FdpReceiver::open(net, rc, &err);
  EXPECT_TRUE(p.rx) << err;
  p.tx = FdpSender::open(net, SenderConfig{}, &err);
  EXPECT_TRUE(p.tx) << err;
  if (p.tx && p.rx) {
    EXPECT_TRUE(p.tx->waitForMembers({"slow"}, 5000));
  }
  return p;
}

void sendAll(FdpSender& tx) {
  std::vector<uint8_t> m(kMessageBytes);
  for (size_t k = 0; k < kMessages; ++k) {
    m.assign(kMessageBytes, static_cast<uint8_t>(k));
    std::string err;
    ASSERT_TRUE(tx.send(m, 5000, &err)) << err;
  }
}

TEST(FdpEndpoint, FlushWaitsForASlowReceiverThatKeepsAcknowledging) {
  Pair p = openPair(1);
  ASSERT_TRUE(p.tx && p.rx);
  sendAll(*p.tx);
  // The application reads one message every 60 ms: 2.4 s in all, each read opening the
  // window for the next datagrams, so an acknowledgement comes about every 60 ms (a loaded
  // machine may stretch one gap, hence the stall limit of a second).
  std::atomic<size_t> read{0};
  std::thread reader([&] {
    for (size_t k = 0; k < kMessages; ++k) {
      auto m = p.rx->receive(5000);
      if (!m || m->size() != kMessageBytes || (*m)[0] != static_cast<uint8_t>(k)) return;
      read = k + 1;
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
    }
  });
  auto t0 = Clock::now();
  EXPECT_TRUE(p.tx->flush(1000));  // far less than the 2.4 s the receiver takes
  auto waited = std::chrono::duration<double>(Clock::now() - t0).count();
  reader.join();
  EXPECT_EQ(read.load(), kMessages);
  EXPECT_GT(waited, 1.6) << "flush returned before the receiver could have read the stream";
}

TEST(FdpEndpoint, FlushGivesUpOnAReceiverThatStopsReading) {
  Pair p = openPair(2);
  ASSERT_TRUE(p.tx && p.rx);
  sendAll(*p.tx);
  // Nobody reads: the window fills and no acknowledgement moves the stream on, although the
  // receiver is alive (its keep-alives reach the sender; the 10 s stall timeout is far).
  auto t0 = Clock::now();
  EXPECT_FALSE(p.tx->flush(300));
  auto waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(waited, 0.3);
  EXPECT_LT(waited, 3.0) << "flush waited on although nothing was acknowledged";
  EXPECT_EQ(p.tx->members().size(), 1u);
}

// The sender's round-trip estimate (the master's status report shows it as srtt) is measured
// on a lossless loopback transfer, where no NACK ever comes: it read 0 in every run when only
// NACKs gave samples.
TEST(FdpEndpoint, SenderMeasuresTheRoundTripWithoutLoss) {
  Pair p = openPair(3);
  ASSERT_TRUE(p.tx && p.rx);
  std::thread reader([&] {
    for (size_t k = 0; k < kMessages; ++k)
      if (!p.rx->receive(5000)) return;
  });
  sendAll(*p.tx);
  EXPECT_TRUE(p.tx->flush(5000));
  reader.join();
  auto st = p.tx->stats();
  EXPECT_EQ(st.sender.nacks_received, 0u);
  EXPECT_GT(st.sender.srtt, 0);
  EXPECT_LT(st.sender.srtt, 1'000'000) << "a loopback round trip of a second";
}

}  // namespace
}  // namespace glcave::fdp
