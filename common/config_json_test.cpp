#include "common/config_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

namespace glcave {
namespace {

std::string errorOf(std::string_view text) {
  std::string err;
  auto c = parseNetConfigJson(text, "cave.json", &err);
  EXPECT_FALSE(c.has_value()) << text;
  return err;
}

TEST(ConfigJson, EmptyObjectGivesDefaults) {
  std::string err;
  auto c = parseNetConfigJson("{}", "x.json", &err);
  ASSERT_TRUE(c.has_value()) << err;
  NetConfig d;
  EXPECT_EQ(c->group, d.group);
  EXPECT_EQ(c->port, d.port);
  EXPECT_EQ(c->datagram_size, d.datagram_size);
}

TEST(ConfigJson, EveryField) {
  const char* text = R"({
    "mode": "unicast",
    "group": "239.1.2.3",
    "port": 43000,
    "interface": "127.0.0.1",
    "ttl": 4,
    "loopback": false,
    "peers": ["127.0.0.1:43001", "127.0.0.2:43001"],
    "datagram_size": 8972,
    "max_message": 1048576,
    "recv_buffer": 1048576,
    "send_buffer": 524288,
    "swap_priority": 7,
    "key": "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f"
  })";
  std::string err;
  auto c = parseNetConfigJson(text, "x.json", &err);
  ASSERT_TRUE(c.has_value()) << err;
  EXPECT_EQ(c->mode, NetConfig::Mode::kUnicast);
  EXPECT_EQ(c->group, "239.1.2.3");
  EXPECT_EQ(c->port, 43000);
  EXPECT_EQ(c->interface_addr, "127.0.0.1");
  EXPECT_EQ(c->ttl, 4);
  EXPECT_FALSE(c->loopback);
  ASSERT_EQ(c->unicast_peers.size(), 2u);
  EXPECT_EQ(c->unicast_peers[1], "127.0.0.2:43001");
  EXPECT_EQ(c->datagram_size, 8972u);
  EXPECT_EQ(c->max_message, 1048576u);
  EXPECT_EQ(c->recv_buffer, 1048576u);
  EXPECT_EQ(c->send_buffer, 524288u);
  EXPECT_EQ(c->swap_priority, 7);
  ASSERT_EQ(c->key.size(), 32u);
  EXPECT_EQ(c->key[31], 0x1F);
}

TEST(ConfigJson, NestedUnderNetIgnoresOtherSections) {
  const char* text = R"({
    // a CAVE config has other sections
    "walls": [{"name": "front"}],
    "net": {"port": 43010, "ttl": 0}
  })";
  std::string err;
  auto c = parseNetConfigJson(text, "cave.json", &err);
  ASSERT_TRUE(c.has_value()) << err;
  EXPECT_EQ(c->port, 43010);
  EXPECT_EQ(c->ttl, 0);
  EXPECT_EQ(errorOf(R"({"net": 5})"), "cave.json: net: expected an object, got the integer 5");
  EXPECT_EQ(errorOf(R"({"net": {"walls": 1}})"),
            "cave.json: net.walls: unknown key (known: mode, group, port, interface, ttl, "
            "loopback, peers, datagram_size, max_message, recv_buffer, send_buffer, key, "
            "swap_priority)");
}

TEST(ConfigJson, UnknownKey) {
  EXPECT_EQ(errorOf(R"({"port": 43000, "prot": 1})").substr(0, 33),
            "cave.json: net.prot: unknown key ");
}

TEST(ConfigJson, WrongTypes) {
  EXPECT_EQ(errorOf(R"({"port": "43000"})"),
            "cave.json: net.port: expected an integer, got a string");
  EXPECT_EQ(errorOf(R"({"port": 43000.5})"),
            "cave.json: net.port: expected an integer, got the number 43000.5");
  EXPECT_EQ(errorOf(R"({"loopback": 1})"),
            "cave.json: net.loopback: expected a boolean, got the integer 1");
  EXPECT_EQ(errorOf(R"({"group": 239})"),
            "cave.json: net.group: expected a string (an IPv4 address), got the integer 239");
  EXPECT_EQ(errorOf(R"({"peers": "127.0.0.1:5"})"),
            "cave.json: net.peers: expected an array of \"a.b.c.d:port\" strings, got a string");
  EXPECT_EQ(errorOf(R"({"peers": ["127.0.0.1:5", 7]})"),
            "cave.json: net.peers[1]: expected a string, got the integer 7");
  EXPECT_EQ(errorOf(R"({"mode": "anycast"})"),
            "cave.json: net.mode: 'anycast' is not one of multicast, broadcast, unicast");
  EXPECT_EQ(errorOf(R"({"key": null})"),
            "cave.json: net.key: expected a string (64 hex characters), got null");
  EXPECT_EQ(errorOf("[1, 2]"), "cave.json: expected a JSON object at the top level, got an array");
}

TEST(ConfigJson, RangesOfNarrowFields) {
  EXPECT_EQ(errorOf(R"({"port": 70000})"), "cave.json: net.port: 70000 out of range 1..65535");
  EXPECT_EQ(errorOf(R"({"port": 0})"), "cave.json: net.port: 0 out of range 1..65535");
  EXPECT_EQ(errorOf(R"({"port": -1})"), "cave.json: net.port: -1 out of range 1..65535");
  EXPECT_EQ(errorOf(R"({"ttl": 300})"), "cave.json: net.ttl: 300 out of range 0..255");
  EXPECT_EQ(errorOf(R"({"ttl": -2})"), "cave.json: net.ttl: -2 out of range 0..255");
  EXPECT_EQ(errorOf(R"({"swap_priority": 100})"),
            "cave.json: net.swap_priority: 100 out of range 0..99");
  EXPECT_EQ(errorOf(R"({"swap_priority": "high"})"),
            "cave.json: net.swap_priority: expected an integer, got a string");
  EXPECT_EQ(errorOf(R"({"datagram_size": -5})"),
            "cave.json: net.datagram_size: -5 is negative (need a non-negative integer)");
  EXPECT_EQ(errorOf(R"({"port": 18446744073709551615})"),
            "cave.json: net.port: 18446744073709551615 out of range 1..65535");
}

TEST(ConfigJson, ValidationErrorsCarryTheSource) {
  EXPECT_EQ(errorOf(R"({"group": "10.1.2.3"})"),
            "cave.json: net.group: 10.1.2.3 is not an IPv4 multicast address (224.0.0.0/4)");
  EXPECT_EQ(errorOf(R"({"datagram_size": 70000})"),
            "cave.json: net.datagram_size: 70000 above 65507 (the largest UDP payload over IPv4)");
  EXPECT_EQ(errorOf(R"({"key": "0123456789"})"),
            "cave.json: net.key: 10 hex characters, need 64 (a 32-byte key)");
  EXPECT_EQ(errorOf(R"({"mode": "unicast"})"),
            "cave.json: net.peers: unicast mode needs at least one peer (\"a.b.c.d:port\")");
}

TEST(ConfigJson, SyntaxErrorsHaveLineAndColumn) {
  EXPECT_EQ(errorOf("{\n  \"port\": 43000,\n  \"ttl\": tru\n}").substr(0, 20),
            "cave.json:3:13: synt");
  EXPECT_EQ(errorOf("{\n  \"port\": 43000,\n}").substr(0, 18), "cave.json:3:1: syn");
  std::string eof = errorOf("{\"port\": ");
  EXPECT_EQ(eof.substr(0, 15), "cave.json:1:10:") << eof;
  EXPECT_NE(eof.find("unexpected end of input"), std::string::npos) << eof;
  EXPECT_EQ(errorOf("").substr(0, 14), "cave.json:1:1:");
  EXPECT_EQ(errorOf("{\"port\": 1} x").substr(0, 15), "cave.json:1:13:");
}

TEST(ConfigJson, DuplicateKeys) {
  EXPECT_EQ(errorOf(R"({"port": 1, "port": 2})"), "cave.json: key 'port' appears twice");
}

TEST(ConfigJson, FirstErrorInDocumentOrder) {
  EXPECT_EQ(errorOf(R"({"ttl": "x", "group": 5})"),
            "cave.json: net.ttl: expected an integer, got a string");
}

TEST(ConfigJson, LoadFile) {
  std::string path = ::testing::TempDir() + "glcave_net_" + std::to_string(::getpid()) + ".json";
  {
    std::ofstream out(path);
    out << R"({"net": {"port": 43020, "group": "239.255.1.2"}})";
  }
  std::string err;
  auto c = loadNetConfigFile(path, &err);
  ASSERT_TRUE(c.has_value()) << err;
  EXPECT_EQ(c->port, 43020);
  EXPECT_EQ(c->group, "239.255.1.2");
  {
    std::ofstream out(path);
    out << "{\n\"port\": 99999}";
  }
  EXPECT_FALSE(loadNetConfigFile(path, &err).has_value());
  EXPECT_EQ(err, path + ": net.port: 99999 out of range 1..65535");
  std::remove(path.c_str());

  EXPECT_FALSE(loadNetConfigFile(path, &err).has_value());
  EXPECT_EQ(err, path + ": cannot open the net config file: No such file or directory");
}

}  // namespace
}  // namespace glcave
