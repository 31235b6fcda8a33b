// Real sockets on loopback only (127.0.0.1, multicast groups on lo). Ports are taken from
// the kernel's ephemeral range and groups are derived from the process id, so parallel test
// runs on one host do not hear each other.
#include "protocol/udp_socket.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <thread>

namespace glcave {
namespace {

std::span<const uint8_t> bytesOf(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

std::string textOf(std::span<const uint8_t> b) {
  return std::string(b.begin(), b.end());
}

// A port nobody on the host holds right now.
uint16_t freePort() {
  std::string err;
  auto s = UdpSocket::openBound(Endpoint::fromHost(0, 0), &err);
  EXPECT_TRUE(s.has_value()) << err;
  return s ? s->localEndpoint().port : 0;
}

std::string testGroup(int salt) {
  unsigned pid = static_cast<unsigned>(::getpid());
  return "239.255." + std::to_string(100 + (pid % 100)) + "." +
         std::to_string(1 + ((pid / 100 + static_cast<unsigned>(salt)) % 250));
}

NetConfig multicastConfig(int salt) {
  NetConfig c;
  c.group = testGroup(salt);
  c.port = freePort();
  c.interface_addr = "127.0.0.1";
  return c;
}

// Linux lets lo carry multicast when IP_MULTICAST_IF names 127.0.0.1 even without the
// MULTICAST flag on some kernels; where it does not, `ip link set lo multicast on` is needed.
bool loHasMulticastFlag() {
  std::ifstream f("/sys/class/net/lo/flags");
  unsigned long flags = 0;
  f >> std::hex >> flags;
  return (flags & 0x1000) != 0;  // IFF_MULTICAST
}

// Waits up to timeout for one datagram; empty optional when none came.
std::optional<std::pair<std::string, Endpoint>> receiveOne(UdpSocket& s, int timeout_ms = 1000) {
  RecvBatch b(4);
  if (!s.waitReadable(timeout_ms)) return std::nullopt;
  if (s.receiveBatch(b) == 0) return std::nullopt;
  return std::make_pair(textOf(b.data(0)), b.source(0));
}

TEST(Endpoint, ParseAndFormat) {
  auto e = Endpoint::parse("127.0.0.1:42999");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->port, 42999);
  EXPECT_EQ(e->addr_be, Endpoint::fromHost(0x7F000001u, 0).addr_be);
  EXPECT_EQ(e->str(), "127.0.0.1:42999");
  EXPECT_EQ(Endpoint::fromSockaddr(e->toSockaddr()), *e);
  EXPECT_FALSE(Endpoint::parse("127.0.0.1").has_value());
  EXPECT_FALSE(Endpoint::parse("localhost:80").has_value());
  EXPECT_FALSE(Endpoint::parse("1.2.3.4:99999").has_value());
}

TEST(UdpSocket, TwoGroupReceiversBothGetMulticast) {
  NetConfig c = multicastConfig(1);
  std::string err;
  auto r1 = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(r1.has_value()) << err;
  auto r2 = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(r2.has_value()) << err;
  auto tx = UdpSocket::openSender(c, &err);
  ASSERT_TRUE(tx.has_value()) << err;
  EXPECT_EQ(tx->groupEndpoint().str(), c.group + ":" + std::to_string(c.port));
  EXPECT_EQ(tx->localEndpoint().str().rfind("127.0.0.1:", 0), 0u);

  ASSERT_TRUE(tx->sendTo(tx->groupEndpoint(), bytesOf("frame 1"))) << tx->stats().last_send_errno;
  auto got1 = receiveOne(*r1);
  auto got2 = receiveOne(*r2);
  if ((!got1 || !got2) && !loHasMulticastFlag()) {
    GTEST_SKIP() << "multicast on lo did not arrive and lo lacks the MULTICAST flag: run "
                    "`ip link set lo multicast on` (as root) before the tests";
  }
  ASSERT_TRUE(got1.has_value());
  ASSERT_TRUE(got2.has_value());
  EXPECT_EQ(got1->first, "frame 1");
  EXPECT_EQ(got2->first, "frame 1");
  EXPECT_EQ(got1->second, tx->localEndpoint());
  EXPECT_EQ(tx->stats().datagrams_sent, 1u);
  EXPECT_EQ(r1->stats().datagrams_received, 1u);

  // A receiver can talk to the group too (NACKs, JOIN): the other receiver hears it.
  ASSERT_TRUE(r1->sendTo(r1->groupEndpoint(), bytesOf("nack")));
  auto nack = receiveOne(*r2);
  ASSERT_TRUE(nack.has_value());
  EXPECT_EQ(nack->first, "nack");
}

TEST(UdpSocket, OtherGroupOnSamePortIsNotDelivered) {
  NetConfig a = multicastConfig(2);
  NetConfig b = a;
  b.group = testGroup(3);
  ASSERT_NE(a.group, b.group);
  std::string err;
  auto ra = UdpSocket::openGroupReceiver(a, &err);
  ASSERT_TRUE(ra.has_value()) << err;
  auto rb = UdpSocket::openGroupReceiver(b, &err);
  ASSERT_TRUE(rb.has_value()) << err;
  auto tx = UdpSocket::openSender(b, &err);
  ASSERT_TRUE(tx.has_value()) << err;
  ASSERT_TRUE(tx->sendTo(tx->groupEndpoint(), bytesOf("for b")));
  auto got = receiveOne(*rb);
  if (!got && !loHasMulticastFlag()) GTEST_SKIP() << "lo carries no multicast";
  ASSERT_TRUE(got.has_value());
  EXPECT_FALSE(receiveOne(*ra, 100).has_value());
}

TEST(UdpSocket, BroadcastOnLoopback) {
  NetConfig c;
  c.mode = NetConfig::Mode::kBroadcast;
  c.group = "127.255.255.255";
  c.port = freePort();
  std::string err;
  auto r1 = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(r1.has_value()) << err;
  auto r2 = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(r2.has_value()) << err;
  auto tx = UdpSocket::openSender(c, &err);
  ASSERT_TRUE(tx.has_value()) << err;
  ASSERT_TRUE(tx->sendTo(tx->groupEndpoint(), bytesOf("bcast"))) << tx->stats().last_send_errno;
  auto g1 = receiveOne(*r1);
  auto g2 = receiveOne(*r2);
  ASSERT_TRUE(g1.has_value());
  ASSERT_TRUE(g2.has_value());
  EXPECT_EQ(g1->first, "bcast");
  EXPECT_EQ(g2->first, "bcast");
}

TEST(UdpSocket, UnicastRoundTrip) {
  std::string err;
  auto a = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(a.has_value()) << err;
  auto b = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(b.has_value()) << err;
  ASSERT_NE(a->localEndpoint().port, 0);
  ASSERT_TRUE(a->sendTo(b->localEndpoint(), bytesOf("ping")));
  auto got = receiveOne(*b);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->first, "ping");
  EXPECT_EQ(got->second, a->localEndpoint());
  ASSERT_TRUE(b->sendTo(got->second, bytesOf("pong")));
  auto back = receiveOne(*a);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->first, "pong");
}

TEST(UdpSocket, UnicastModeSendsToPeers) {
  NetConfig c;
  c.mode = NetConfig::Mode::kUnicast;
  c.port = freePort();
  c.unicast_peers = {"127.0.0.1:" + std::to_string(c.port)};
  std::string err;
  auto rx = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(rx.has_value()) << err;
  EXPECT_EQ(rx->localEndpoint().str(), c.unicast_peers[0]);
  auto tx = UdpSocket::openSender(c, &err);
  ASSERT_TRUE(tx.has_value()) << err;
  ASSERT_EQ(tx->destinations().size(), 1u);
  EXPECT_EQ(tx->destinations()[0], rx->localEndpoint());
  ASSERT_TRUE(tx->sendTo(tx->destinations()[0], bytesOf("direct")));
  auto got = receiveOne(*rx);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->first, "direct");

  // A unicast receiver owns its port: a second one fails with a clear line.
  auto again = UdpSocket::openGroupReceiver(c, &err);
  EXPECT_FALSE(again.has_value());
  EXPECT_EQ(err, "udp: bind " + c.unicast_peers[0] + ": " + std::strerror(EADDRINUSE));
}

TEST(UdpSocket, BatchOfHundred) {
  std::string err;
  auto tx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(tx.has_value()) << err;
  auto rx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(rx.has_value()) << err;
  std::vector<std::vector<uint8_t>> payloads;
  std::vector<std::span<const uint8_t>> views;
  for (int i = 0; i < 100; ++i) {
    std::vector<uint8_t> p(static_cast<size_t>(1 + i * 13), static_cast<uint8_t>(i));
    payloads.push_back(std::move(p));
  }
  for (const auto& p : payloads) views.emplace_back(p);
  ASSERT_EQ(tx->sendBatch(rx->localEndpoint(), views), 100u) << tx->stats().last_send_errno;
  EXPECT_EQ(tx->stats().datagrams_sent, 100u);

  RecvBatch batch(32);
  size_t next = 0;
  int calls = 0;
  while (next < 100 && rx->waitReadable(1000)) {
    size_t n = rx->receiveBatch(batch);
    ++calls;
    ASSERT_LE(n, 32u);
    for (size_t i = 0; i < n; ++i, ++next) {
      ASSERT_EQ(batch.data(i).size(), payloads[next].size()) << next;
      EXPECT_EQ(batch.data(i)[0], static_cast<uint8_t>(next));
      EXPECT_FALSE(batch.truncated(i));
      EXPECT_EQ(batch.source(i), tx->localEndpoint());
    }
  }
  EXPECT_EQ(next, 100u);
  EXPECT_LE(calls, 10);                    // batched, not one call per datagram
  EXPECT_EQ(rx->receiveBatch(batch), 0u);  // nothing left; non-blocking
  EXPECT_EQ(rx->stats().recv_errors, 0u);
}

TEST(UdpSocket, SizesUpToLargestUdpPayload) {
  std::string err;
  auto tx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(tx.has_value()) << err;
  auto rx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(rx.has_value()) << err;
  RecvBatch batch(2);
  for (size_t size : {size_t{0}, size_t{1}, size_t{1400}, size_t{9000}, fdp::kMaxDatagramSize}) {
    std::vector<uint8_t> p(size);
    for (size_t i = 0; i < size; ++i) p[i] = static_cast<uint8_t>(i * 7);
    ASSERT_TRUE(tx->sendTo(rx->localEndpoint(), p)) << size;
    ASSERT_TRUE(rx->waitReadable(1000)) << size;
    ASSERT_EQ(rx->receiveBatch(batch), 1u) << size;
    ASSERT_EQ(batch.data(0).size(), size);
    EXPECT_TRUE(std::equal(p.begin(), p.end(), batch.data(0).begin())) << size;
  }
  std::vector<uint8_t> too_big(fdp::kMaxDatagramSize + 1);
  EXPECT_FALSE(tx->sendTo(rx->localEndpoint(), too_big));
  EXPECT_EQ(tx->stats().send_errors, 1u);
  EXPECT_EQ(tx->stats().last_send_errno, EMSGSIZE);
  std::vector<std::span<const uint8_t>> views{too_big};
  EXPECT_EQ(tx->sendBatch(rx->localEndpoint(), views), 0u);
  EXPECT_EQ(tx->stats().send_errors, 2u);
}

TEST(UdpSocket, BadConfigIsRefusedWithTheValidationLine) {
  NetConfig c;
  c.group = "10.1.2.3";
  std::string err;
  EXPECT_FALSE(UdpSocket::openGroupReceiver(c, &err).has_value());
  EXPECT_EQ(err, "net.group: 10.1.2.3 is not an IPv4 multicast address (224.0.0.0/4)");
  err.clear();
  EXPECT_FALSE(UdpSocket::openSender(c, &err).has_value());
  EXPECT_EQ(err, "net.group: 10.1.2.3 is not an IPv4 multicast address (224.0.0.0/4)");
  c = NetConfig{};
  c.mode = NetConfig::Mode::kUnicast;
  EXPECT_FALSE(UdpSocket::openSender(c, &err).has_value());
  EXPECT_NE(err.find("net.peers"), std::string::npos);
}

TEST(UdpSocket, BuffersAreLarge) {
  NetConfig c = multicastConfig(4);
  std::string err;
  auto rx = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(rx.has_value()) << err;
  // The kernel doubles the request; with CAP_NET_ADMIN the FORCE variants pass rmem_max.
  size_t got_recv = rx->recvBufferBytes();
  size_t got_send = rx->sendBufferBytes();
  RecordProperty("recv_buffer_bytes", std::to_string(got_recv));
  RecordProperty("send_buffer_bytes", std::to_string(got_send));
  EXPECT_GT(got_recv, 0u);
  EXPECT_GT(got_send, 0u);
  if (::geteuid() == 0) {
    EXPECT_GE(got_recv, c.recv_buffer);
    EXPECT_GE(got_send, c.send_buffer);
  }
  c.recv_buffer = 64 << 10;
  c.port = freePort();
  auto small = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(small.has_value()) << err;
  EXPECT_LT(small->recvBufferBytes(), got_recv);
}

TEST(UdpSocket, MoveOnly) {
  std::string err;
  auto a = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(a.has_value()) << err;
  int fd = a->fd();
  UdpSocket b = std::move(*a);
  EXPECT_FALSE(a->valid());
  EXPECT_EQ(b.fd(), fd);
  UdpSocket c;
  c = std::move(b);
  EXPECT_EQ(c.fd(), fd);
  EXPECT_FALSE(b.valid());
  static_assert(!std::is_copy_constructible_v<UdpSocket>);
  static_assert(std::is_nothrow_move_constructible_v<UdpSocket>);
}

TEST(UdpSocket, NothingWaitingReturnsZero) {
  std::string err;
  auto a = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(a.has_value()) << err;
  RecvBatch b(8);
  EXPECT_FALSE(a->waitReadable(10));
  EXPECT_EQ(a->receiveBatch(b), 0u);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(a->stats().recv_errors, 0u);
  EXPECT_TRUE(a->waitWritable(10));
}

TEST(UdpSocket, ReceiveCoalescingTakesWhatArrivesDuringTheWait) {
  std::string err;
  auto tx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(tx.has_value()) << err;
  auto rx = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  ASSERT_TRUE(rx.has_value()) << err;
  std::vector<uint8_t> p(100, 7);
  RecvBatch batch(16);

  // Off (the default): one datagram waiting is taken alone, no wait.
  ASSERT_TRUE(tx->sendTo(rx->localEndpoint(), p));
  ASSERT_TRUE(rx->waitReadable(1000));
  EXPECT_EQ(rx->receiveBatch(batch), 1u);
  EXPECT_EQ(rx->stats().recv_coalesce_waits, 0u);

  // On: fewer than 4 waiting, so the call waits once and takes the second datagram, sent
  // while it waits, in the same batch.
  rx->setReceiveCoalescing(300'000, 4);
  ASSERT_TRUE(tx->sendTo(rx->localEndpoint(), p));
  ASSERT_TRUE(rx->waitReadable(1000));
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    tx->sendTo(rx->localEndpoint(), p);
  });
  size_t got = rx->receiveBatch(batch);
  late.join();
  EXPECT_EQ(got, 2u);
  EXPECT_EQ(rx->stats().recv_coalesce_waits, 1u);

  // At least min_buffers waiting: taken at once, no wait.
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(tx->sendTo(rx->localEndpoint(), p));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rx->receiveBatch(batch), 5u);
  EXPECT_EQ(rx->stats().recv_coalesce_waits, 1u);
  EXPECT_EQ(rx->receiveBatch(batch), 0u);  // nothing waiting: no wait either
  EXPECT_EQ(rx->stats().recv_coalesce_waits, 1u);
  EXPECT_EQ(rx->stats().recv_errors, 0u);
}

}  // namespace
}  // namespace glcave

namespace glcave {
namespace {

TEST(UdpSocket, KernelFilterDropsDatagramsByPayloadByte) {
  NetConfig c = multicastConfig(77);
  ASSERT_EQ(validateNetConfig(c), "");
  std::string err;
  auto rx = UdpSocket::openGroupReceiver(c, &err);
  ASSERT_TRUE(rx) << err;
  auto tx = UdpSocket::openSender(c, &err);
  ASSERT_TRUE(tx) << err;
  ASSERT_TRUE(rx->dropDatagramsWithByte(5, 1, &err)) << err;
  for (uint8_t type = 1; type <= 3; ++type) {
    std::string d(40, 'x');
    d[5] = static_cast<char>(type);
    ASSERT_TRUE(tx->sendTo(tx->groupEndpoint(), bytesOf(d)));
  }
  std::string got;
  RecvBatch batch(8);
  while (rx->waitReadable(300) && rx->receiveBatch(batch) > 0)
    for (size_t i = 0; i < batch.size(); ++i) got += std::to_string(int(batch.data(i)[5]));
  EXPECT_EQ(got, "23");  // byte 5 == 1 was dropped by the kernel
}

// ---- batched sends (sendmmsg, UDP GSO) and coalesced receives (UDP GRO) -------------------

namespace gso {

// 101 datagrams: 100 of 1000 bytes (one GSO run, if allowed, of at most 64) and a short
// 300-byte tail, each filled with its index.
std::vector<std::vector<uint8_t>> datagrams() {
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < 101; ++i) out.emplace_back(i == 100 ? 300 : 1000, static_cast<uint8_t>(i));
  return out;
}

// Receives `want` datagrams and checks each one's size and fill.
void expectArrive(UdpSocket& rx, const std::vector<std::vector<uint8_t>>& want) {
  RecvBatch batch(16);
  size_t next = 0;
  while (next < want.size() && rx.waitReadable(1000)) {
    size_t n = rx.receiveBatch(batch);
    for (size_t i = 0; i < n && next < want.size(); ++i, ++next) {
      ASSERT_EQ(batch.data(i).size(), want[next].size()) << "datagram " << next;
      EXPECT_TRUE(std::equal(want[next].begin(), want[next].end(), batch.data(i).begin()))
          << "datagram " << next;
      EXPECT_FALSE(batch.truncated(i));
    }
  }
  EXPECT_EQ(next, want.size());
  EXPECT_EQ(rx.receiveBatch(batch), 0u);
}

std::optional<UdpSocket> loopbackSocket() {
  std::string err;
  auto s = UdpSocket::openBound(*Endpoint::parse("127.0.0.1:0"), &err);
  EXPECT_TRUE(s.has_value()) << err;
  return s;
}

}  // namespace gso

TEST(SendBatch, ArenaFullRefusesAndClearStartsOver) {
  SendBatch b(fdp::kMaxDatagramSize);  // the smallest arena: one largest datagram
  std::vector<uint8_t> big(fdp::kMaxDatagramSize - 10, 1), small(20, 2);
  Endpoint to = *Endpoint::parse("127.0.0.1:9");
  EXPECT_TRUE(b.add(to, big));
  EXPECT_FALSE(b.add(to, small));  // 20 > 10 bytes left
  EXPECT_EQ(b.size(), 1u);
  b.clear();
  EXPECT_TRUE(b.empty());
  EXPECT_TRUE(b.add(to, small));
}

TEST(UdpSocket, GsoRunsArriveAsSeparateDatagrams) {
  auto tx = gso::loopbackSocket(), rx = gso::loopbackSocket();
  ASSERT_TRUE(tx && rx);
  bool have_gso = tx->enableGso();
  auto dgs = gso::datagrams();
  SendBatch b;
  for (auto& d : dgs) ASSERT_TRUE(b.add(rx->localEndpoint(), d));
  EXPECT_EQ(tx->sendQueued(b), dgs.size()) << tx->stats().last_send_errno;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(tx->stats().datagrams_sent, dgs.size());
  if (have_gso) {
    // 100 equal + 1 short: runs of at most 64 segments -> 2 GSO messages, 1 system call.
    EXPECT_EQ(tx->stats().gso_messages, 2u);
    EXPECT_EQ(tx->stats().send_calls, 1u);
  } else {
    EXPECT_EQ(tx->stats().gso_messages, 0u);
  }
  // A receiver without UDP_GRO gets them one by one, boundaries intact.
  gso::expectArrive(*rx, dgs);
}

// Datagrams staged in place (addRef: the FDP sender's retransmit buffer, one vector per
// datagram, nowhere adjacent) go out in GSO runs all the same, one iovec per datagram, and
// mixed with copied ones (add) keep their order and boundaries.
TEST(UdpSocket, GsoRunsOfDatagramsStagedInPlace) {
  auto tx = gso::loopbackSocket(), rx = gso::loopbackSocket();
  ASSERT_TRUE(tx && rx);
  bool have_gso = tx->enableGso();
  auto dgs = gso::datagrams();  // separate vectors
  SendBatch b;
  for (size_t k = 0; k < dgs.size(); ++k) {
    if (k == 70)
      ASSERT_TRUE(b.add(rx->localEndpoint(), dgs[k]));  // a copy in the middle of a run
    else
      b.addRef(rx->localEndpoint(), dgs[k]);
  }
  EXPECT_EQ(tx->sendQueued(b), dgs.size()) << tx->stats().last_send_errno;
  EXPECT_TRUE(b.empty());
  if (have_gso) {
    EXPECT_EQ(tx->stats().gso_messages, 2u);  // 64 + 37 (the copy joins the second run)
    EXPECT_EQ(tx->stats().send_calls, 1u);
  }
  gso::expectArrive(*rx, dgs);
}

TEST(UdpSocket, GroReceiverSplitsCoalescedDatagrams) {
  auto tx = gso::loopbackSocket(), rx = gso::loopbackSocket();
  ASSERT_TRUE(tx && rx);
  if (!tx->enableGso() || !rx->enableGro()) GTEST_SKIP() << "kernel without UDP GSO/GRO";
  auto dgs = gso::datagrams();
  SendBatch b;
  for (auto& d : dgs) ASSERT_TRUE(b.add(rx->localEndpoint(), d));
  ASSERT_EQ(tx->sendQueued(b), dgs.size());
  gso::expectArrive(*rx, dgs);
  EXPECT_GE(rx->stats().gro_coalesced, 1u);  // the kernel handed over whole GSO messages
  EXPECT_EQ(rx->stats().datagrams_received, dgs.size());
}

// After coalesced (large) buffers a receiveBatch asks for fewer of them (its byte budget),
// after datagram-sized ones for its whole capacity; nothing is lost either way.
TEST(UdpSocket, ReceiveBatchKeepsCoalescedCallsWithinTheByteBudget) {
  auto tx = gso::loopbackSocket(), rx = gso::loopbackSocket();
  ASSERT_TRUE(tx && rx);
  if (!tx->enableGso() || !rx->enableGro()) GTEST_SKIP() << "kernel without UDP GSO/GRO";
  // GSO runs of 40 x 1400 bytes (56 000 bytes a buffer once coalesced).
  std::vector<std::vector<uint8_t>> dgs;
  for (int k = 0; k < 320; ++k) dgs.emplace_back(1400, static_cast<uint8_t>(k));
  auto sendRuns = [&](size_t from, size_t to) {
    SendBatch b;
    for (size_t k = from; k < to; ++k) {
      ASSERT_TRUE(b.add(rx->localEndpoint(), dgs[k]));
      if (k % 40 == 39) {
        ASSERT_EQ(tx->sendQueued(b), 40u);
      }
    }
  };
  RecvBatch batch(64);
  batch.setByteBudget(128 << 10);  // two coalesced buffers a call
  EXPECT_EQ(batch.nextCallBuffers(), 64u);
  std::vector<std::vector<uint8_t>> got;
  auto take = [&] {
    size_t n = rx->receiveBatch(batch);
    for (size_t i = 0; i < n; ++i) got.emplace_back(batch.data(i).begin(), batch.data(i).end());
    return n;
  };
  sendRuns(0, 40);  // one run first: the budget then applies to the seven after it
  ASSERT_TRUE(rx->waitReadable(1000));
  ASSERT_EQ(take(), 40u);
  ASSERT_EQ(batch.buffersFilled(), 1u);
  EXPECT_EQ(batch.nextCallBuffers(), 2u);  // 128 KiB / 56 000 bytes
  sendRuns(40, 320);
  size_t calls = 0;
  for (int tries = 0; tries < 100 && got.size() < dgs.size(); ++tries) {
    size_t at_most = batch.nextCallBuffers();
    if (take() == 0) {
      rx->waitReadable(100);
      continue;
    }
    ++calls;
    EXPECT_LE(batch.buffersFilled(), at_most);
  }
  EXPECT_EQ(got, dgs);
  EXPECT_GE(calls, 4u);  // seven coalesced buffers, at most two a call
  // Datagram-sized buffers: the whole capacity again.
  std::vector<uint8_t> one(100, 7);
  ASSERT_TRUE(tx->sendTo(rx->localEndpoint(), one));
  ASSERT_TRUE(rx->waitReadable(1000));
  ASSERT_EQ(take(), 1u);
  EXPECT_EQ(batch.nextCallBuffers(), 64u);
}

TEST(UdpSocket, GsoRefusedByTheKernelFallsBackToPlainDatagrams) {
  auto tx = gso::loopbackSocket(), rx = gso::loopbackSocket();
  ASSERT_TRUE(tx && rx);
  if (!tx->enableGso()) GTEST_SKIP() << "kernel without UDP GSO";
  // Without UDP checksums the kernel refuses every GSO send (EINVAL).
  int one = 1;
  ASSERT_EQ(setsockopt(tx->fd(), SOL_SOCKET, SO_NO_CHECK, &one, sizeof one), 0);
  auto dgs = gso::datagrams();
  SendBatch b;
  for (auto& d : dgs) ASSERT_TRUE(b.add(rx->localEndpoint(), d));
  EXPECT_EQ(tx->sendQueued(b), dgs.size());
  EXPECT_EQ(tx->stats().gso_refused, 1u);
  EXPECT_EQ(tx->stats().last_send_errno, EINVAL);
  EXPECT_FALSE(tx->gsoEnabled());
  EXPECT_EQ(tx->stats().gso_messages, 0u);
  EXPECT_EQ(tx->stats().send_errors, 0u);  // a refusal is not a lost datagram
  gso::expectArrive(*rx, dgs);
}

// A scripted kernel: takes at most `per_call` messages, answers EAGAIN on every call listed
// in `eagain_calls`, and records the bytes of every message it took, in order.
struct ScriptedKernel {
  unsigned per_call = 3;
  std::set<int> eagain_calls;
  int calls = 0;
  std::vector<std::vector<uint8_t>> taken;
  SendmmsgFunction fn() {
    return [this](int, mmsghdr* msgs, unsigned count, int) -> int {
      int call = calls++;
      if (eagain_calls.count(call)) {
        errno = EAGAIN;
        return -1;
      }
      unsigned n = std::min(count, per_call);
      for (unsigned i = 0; i < n; ++i) {
        auto* p = static_cast<uint8_t*>(msgs[i].msg_hdr.msg_iov[0].iov_base);
        taken.emplace_back(p, p + msgs[i].msg_hdr.msg_iov[0].iov_len);
        msgs[i].msg_len = static_cast<unsigned>(msgs[i].msg_hdr.msg_iov[0].iov_len);
      }
      return static_cast<int>(n);
    };
  }
};

TEST(UdpSocket, PartialSendsAndEagainResumeWhereTheKernelStopped) {
  auto tx = gso::loopbackSocket();
  ASSERT_TRUE(tx);
  ScriptedKernel k;
  k.eagain_calls = {2, 3};  // after two partial calls the buffer is "full" twice
  tx->setSendFunctionForTest(k.fn());
  std::vector<std::vector<uint8_t>> dgs;
  for (int i = 0; i < 10; ++i) dgs.emplace_back(static_cast<size_t>(100 + i), uint8_t(i));
  SendBatch b;
  Endpoint to = *Endpoint::parse("127.0.0.1:9");
  for (auto& d : dgs) ASSERT_TRUE(b.add(to, d));
  // Calls 0 and 1 take 3 each, call 2 says EAGAIN: 6 sent, 4 pending, the error counted.
  EXPECT_EQ(tx->sendQueued(b), 6u);
  EXPECT_EQ(b.pending(), 4u);
  EXPECT_EQ(tx->stats().send_eagain, 1u);
  EXPECT_EQ(tx->stats().last_send_errno, EAGAIN);
  EXPECT_EQ(tx->sendQueued(b), 0u);  // call 3: still full
  EXPECT_EQ(tx->stats().send_eagain, 2u);
  EXPECT_EQ(tx->sendQueued(b), 4u);  // calls 4 and 5: the rest, in order
  EXPECT_TRUE(b.empty());
  ASSERT_EQ(k.taken.size(), dgs.size());
  for (size_t i = 0; i < dgs.size(); ++i) EXPECT_EQ(k.taken[i], dgs[i]) << i;
  EXPECT_EQ(tx->stats().datagrams_sent, dgs.size());
}

TEST(UdpSocket, GsoRunsStopAtADestinationOrSizeChange) {
  auto tx = gso::loopbackSocket();
  ASSERT_TRUE(tx);
  if (!tx->enableGso()) GTEST_SKIP() << "kernel without UDP GSO";
  ScriptedKernel k;
  k.per_call = 64;
  tx->setSendFunctionForTest(k.fn());
  Endpoint a = *Endpoint::parse("127.0.0.1:9"), c = *Endpoint::parse("127.0.0.1:10");
  SendBatch b;
  std::vector<uint8_t> full(500, 1), tail(200, 2), other(500, 3);
  // a: full full tail | a: full | c: other other | a: full (bigger after a short one: new run)
  for (auto* d : {&full, &full, &tail, &full}) ASSERT_TRUE(b.add(a, *d));
  for (auto* d : {&other, &other}) ASSERT_TRUE(b.add(c, *d));
  ASSERT_TRUE(b.add(a, full));
  EXPECT_EQ(tx->sendQueued(b), 7u);
  ASSERT_EQ(k.taken.size(), 4u);  // messages: [full full tail] [full] [other other] [full]
  EXPECT_EQ(k.taken[0].size(), 1200u);
  EXPECT_EQ(k.taken[1].size(), 500u);
  EXPECT_EQ(k.taken[2].size(), 1000u);
  EXPECT_EQ(k.taken[3].size(), 500u);
  EXPECT_EQ(tx->stats().gso_messages, 2u);
}

TEST(RecvBatch, SplitsCoalescedBuffersAtTheSegmentSize) {
  RecvBatch b(2);
  b.addReceived(0, 2500, 1000);  // 1000 + 1000 + 500
  b.addReceived(1, 700, 0);      // not coalesced
  b.addReceived(1, 700, 700);    // one segment exactly: one datagram
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(b.data(0).size(), 1000u);
  EXPECT_EQ(b.data(1).size(), 1000u);
  EXPECT_EQ(b.data(2).size(), 500u);
  EXPECT_EQ(b.data(1).data(), b.data(0).data() + 1000);
  EXPECT_EQ(b.data(3).size(), 700u);
  EXPECT_EQ(b.data(4).size(), 700u);
  EXPECT_EQ(b.data(3).data(), b.data(0).data() + fdp::kMaxDatagramSize);
  // A length beyond the buffer (a lying kernel or a bug) is clipped to the buffer.
  RecvBatch c(1);
  c.addReceived(0, fdp::kMaxDatagramSize + 100, 0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.data(0).size(), fdp::kMaxDatagramSize);
}

}  // namespace
}  // namespace glcave
