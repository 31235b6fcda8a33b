// The console as its hosts use it, on real sockets: the controls of a cluster's console, the
// host's word on a node, and the master's row from datagrams on the stream's group.
#include "tools/console/console.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "protocol/noglp.h"
#include "protocol/udp_socket.h"
#include "protocol/wire.h"
#include "tools/console/console_cmd.h"

namespace glcave::console {
namespace {

// One request on a fresh connection; the whole answer (the server closes after it).
std::string request(const std::string& url, const std::string& head) {
  auto at = url.rfind(':');
  int port = std::stoi(url.substr(at + 1));
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  EXPECT_EQ(send(fd, head.data(), head.size(), 0), static_cast<ssize_t>(head.size()));
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

nlohmann::json stateOf(const Console& c) {
  std::string url = c.url();
  url.pop_back();  // the trailing '/'
  std::string r = request(url, "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  auto body = r.find("\r\n\r\n");
  EXPECT_NE(body, std::string::npos) << r;
  return nlohmann::json::parse(r.substr(body + 4));
}

nlohmann::json nodeOf(const nlohmann::json& st, const std::string& name) {
  for (auto& n : st["state"]["nodes"])
    if (n["node"] == name) return n;
  return nullptr;
}

ConsoleOptions options(uint16_t stream_port) {
  ConsoleOptions o;
  o.liveness_ms = 1000;
  o.expected_nodes = {"front"};
  o.controls = standardControls();
  NetConfig n;
  n.group = "239.255.82.7";
  n.port = stream_port;
  n.interface_addr = "127.0.0.1";
  o.stream = n;
  return o;
}

std::string post(const Console& c, const std::string& query) {
  std::string url = c.url();
  url.pop_back();
  return request(url, "POST /api/control?" + query +
                          " HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Glcave-Console: 1\r\n\r\n");
}

TEST(Console, AClustersRestartOfANodeNotReportingSaysWhy) {
  std::string err;
  ConsoleOptions o = options(48231);
  ControlDesk desk({0, 0, 0}, sendStateToMaster);
  installClusterControls(o.controls, desk);
  auto c = Console::start(std::move(o), &err);
  ASSERT_TRUE(c) << err;
  std::string r = post(*c, "action=restart&node=front");
  EXPECT_NE(r.find("HTTP/1.1 409"), std::string::npos) << r;
  EXPECT_NE(r.find("'front' is not reporting"), std::string::npos) << r;
  // No master heard yet: a pause cannot name the master's session and frame.
  r = post(*c, "action=pause");
  EXPECT_NE(r.find("HTTP/1.1 409"), std::string::npos) << r;
  EXPECT_NE(r.find("no master heard on the stream yet"), std::string::npos) << r;
}

// A cluster's Pause: once the master's Readys were heard, three copies of one Control (the
// whole run control, the master's session and newest frame) go out on the stream's group.
TEST(Console, AClustersPauseGoesToTheGroupAsAControlOfTheMastersSession) {
  std::string err;
  ConsoleOptions o = options(48234);
  ControlDesk desk({0, 0, 0}, sendStateToMaster);
  installClusterControls(o.controls, desk);
  NetConfig n = *o.stream;
  auto c = Console::start(std::move(o), &err);
  ASSERT_TRUE(c) << err;
  auto listener = UdpSocket::openGroupReceiver(n, &err);
  ASSERT_TRUE(listener) << err;
  auto tx = UdpSocket::openSender(n, &err);
  ASSERT_TRUE(tx) << err;
  fdp::Header h;
  h.session = 4321;
  h.source = 9;
  std::vector<uint8_t> d;
  std::vector<uint8_t> payload(64, 1);
  fdp::DataBody b;
  b.payload = payload;
  h.type = fdp::Type::kData;
  h.packet = 1;
  fdp::encodeData(h, b, nullptr, d);
  tx->sendTo(tx->groupEndpoint(), d);
  for (uint64_t f = 1; f <= 5; ++f) {
    auto msg = noglp::encode(noglp::Ready{"master", f});
    h.type = fdp::Type::kOob;
    h.packet = 1 + f;
    d.clear();
    fdp::encodeOob(h, fdp::OobBody{msg}, nullptr, d);
    tx->sendTo(tx->groupEndpoint(), d);
  }
  std::string r;
  for (int k = 0; k < 100; ++k) {  // the console drains the group every 20 ms
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    r = post(*c, "action=pause");
    if (r.find("HTTP/1.1 200") != std::string::npos) break;
  }
  ASSERT_NE(r.find("HTTP/1.1 200"), std::string::npos) << r;
  std::vector<noglp::Control> heard;
  std::vector<uint32_t> sources;
  RecvBatch batch(64);
  for (int k = 0; k < 50 && heard.size() < 3; ++k) {
    listener->waitReadable(20);
    size_t got = listener->receiveBatch(batch);
    for (size_t i = 0; i < got; ++i) {
      fdp::ParseError pe;
      auto dg = fdp::parse(batch.data(i), nullptr, &pe);
      if (!dg || dg->header.type != fdp::Type::kOob) continue;
      auto m = noglp::decode(dg->oob.payload, nullptr);
      if (!m || !std::holds_alternative<noglp::Control>(*m)) continue;
      EXPECT_EQ(dg->header.session, 4321u);
      sources.push_back(dg->header.source);
      heard.push_back(std::get<noglp::Control>(*m));
    }
  }
  ASSERT_EQ(heard.size(), 3u);
  for (const auto& m : heard) {
    EXPECT_EQ(m.kind, noglp::Control::Kind::kState);
    EXPECT_TRUE(m.paused);
    EXPECT_EQ(m.seen_frame, 5u);
    EXPECT_EQ(m.counter, heard[0].counter);  // copies: the gate acts on one
    EXPECT_EQ(m.from, "console");
    EXPECT_EQ(sources.back(), sources.front());
  }
  EXPECT_TRUE(desk.control().paused);
}

TEST(Console, TheHostsWordShowsAtOnce) {
  std::string err;
  auto c = Console::start(options(48232), &err);
  ASSERT_TRUE(c) << err;
  c->noteNode("front", "restarting", "died (signal 9): started again (1 of 5)");
  nlohmann::json n;
  for (int k = 0; k < 50; ++k) {  // applied by the console's thread
    n = nodeOf(stateOf(*c), "front");
    if (n["state"] == "restarting") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(n["state"], "restarting");
  EXPECT_EQ(n["host_note"], "died (signal 9): started again (1 of 5)");
  EXPECT_FALSE(n["alive"]);
}

TEST(Console, TheMastersRowComesFromItsDatagramsOnTheGroup) {
  std::string err;
  auto c = Console::start(options(48233), &err);
  ASSERT_TRUE(c) << err;
  c->setMasterPid(4242);
  auto st = stateOf(*c);
  EXPECT_EQ(nodeOf(st, "master")["state"], "not reporting");
  EXPECT_EQ(st["master"], "from the stream");
  NetConfig n = *options(48233).stream;
  auto tx = UdpSocket::openSender(n, &err);
  ASSERT_TRUE(tx) << err;
  auto to = Endpoint::parse("239.255.82.7:48233");
  ASSERT_TRUE(to);
  fdp::Header h;
  h.session = 77;
  h.source = 9;
  uint64_t frame = 0;
  nlohmann::json m;
  for (int k = 0; k < 100; ++k) {  // 1 s of a master at 100 fps
    std::vector<uint8_t> payload(200, 1), d;
    h.type = fdp::Type::kData;
    h.packet = static_cast<uint64_t>(2 * k);
    fdp::DataBody b;
    b.seq = static_cast<uint32_t>(k);
    b.payload = payload;
    fdp::encodeData(h, b, nullptr, d);
    tx->sendTo(*to, d);
    auto msg = noglp::encode(noglp::Ready{"master", ++frame});
    std::vector<uint8_t> o;
    h.type = fdp::Type::kOob;
    h.packet = static_cast<uint64_t>(2 * k + 1);
    fdp::encodeOob(h, fdp::OobBody{msg}, nullptr, o);
    tx->sendTo(*to, o);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  m = nodeOf(stateOf(*c), "master");
  EXPECT_EQ(m["state"], "running");
  EXPECT_TRUE(m["alive"]);
  EXPECT_EQ(m["source"], "stream");
  EXPECT_EQ(m["pid"], 4242);
  EXPECT_GE(m["frames"].get<uint64_t>(), 70u);  // the last report may be up to 250 ms old
  EXPECT_GT(m["bytes_per_s"].get<double>(), 0.0);
  EXPECT_EQ(m["repairs"], 0);
  // Silent for the liveness timeout: the row goes dead.
  std::this_thread::sleep_for(std::chrono::milliseconds(1400));
  m = nodeOf(stateOf(*c), "master");
  EXPECT_FALSE(m["alive"]);
  EXPECT_EQ(m["state"], "silent");
}

}  // namespace
}  // namespace glcave::console
