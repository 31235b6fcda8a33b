#include "protocol/net_config.h"

#include <gtest/gtest.h>

namespace glcave {
namespace {

std::string check(NetConfig c) {
  return validateNetConfig(c);
}

TEST(NetConfig, DefaultsAreValid) {
  NetConfig c;
  EXPECT_EQ(validateNetConfig(c), "");
  EXPECT_TRUE(c.key.empty());
  EXPECT_EQ(c.mode, NetConfig::Mode::kMulticast);
  EXPECT_EQ(c.datagram_size, fdp::kDefaultDatagramSize);
  EXPECT_EQ(c.max_message, size_t{64} << 20);
}

TEST(NetConfig, GroupMustBeMulticast) {
  NetConfig c;
  c.group = "10.1.2.3";
  EXPECT_EQ(check(c), "net.group: 10.1.2.3 is not an IPv4 multicast address (224.0.0.0/4)");
  c.group = "239.300.1.1";
  EXPECT_EQ(check(c), "net.group: '239.300.1.1' is not an IPv4 address (a.b.c.d)");
  c.group = "wall-group";
  EXPECT_EQ(check(c), "net.group: 'wall-group' is not an IPv4 address (a.b.c.d)");
  for (const char* ok : {"224.0.0.1", "239.255.255.255", "239.255.42.99"}) {
    c.group = ok;
    EXPECT_EQ(check(c), "") << ok;
  }
}

TEST(NetConfig, BroadcastAddress) {
  NetConfig c;
  c.mode = NetConfig::Mode::kBroadcast;
  EXPECT_EQ(check(c),
            "net.group: 239.255.42.99 is not a broadcast address (255.255.255.255 or a subnet "
            "broadcast such as 127.255.255.255)");
  c.group = "10.0.0.1";
  EXPECT_NE(check(c), "");
  for (const char* ok : {"255.255.255.255", "127.255.255.255", "192.168.1.255", "10.0.0.127"}) {
    c.group = ok;
    EXPECT_EQ(check(c), "") << ok;
  }
}

TEST(NetConfig, Port) {
  NetConfig c;
  c.port = 0;
  EXPECT_EQ(check(c), "net.port: 0 out of range 1..65535");
  c.port = 65535;
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, Interface) {
  NetConfig c;
  c.interface_addr = "lo";
  EXPECT_EQ(check(c),
            "net.interface: 'lo' is not an IPv4 address (a.b.c.d of the interface to send and "
            "join on)");
  c.interface_addr = "239.1.1.1";
  EXPECT_EQ(check(c),
            "net.interface: 239.1.1.1 is not a unicast interface address (e.g. 127.0.0.1, or "
            "0.0.0.0 for any)");
  c.interface_addr = "0.0.0.0";
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, SwapPriority) {
  NetConfig c;
  EXPECT_EQ(c.swap_priority, 0);
  c.swap_priority = 100;
  EXPECT_EQ(check(c),
            "net.swap_priority: 100 out of range 0..99 (0: off; else SCHED_FIFO at that priority)");
  c.swap_priority = -1;
  EXPECT_NE(check(c).find("net.swap_priority: -1 out of range 0..99"), std::string::npos);
  c.swap_priority = 99;
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, Ttl) {
  NetConfig c;
  c.ttl = 256;
  EXPECT_EQ(check(c), "net.ttl: 256 out of range 0..255");
  c.ttl = -1;
  EXPECT_EQ(check(c), "net.ttl: -1 out of range 0..255");
  c.ttl = 0;
  EXPECT_EQ(check(c), "");
  c.ttl = 255;
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, UnicastPeers) {
  NetConfig c;
  c.mode = NetConfig::Mode::kUnicast;
  c.group = "not used in unicast mode";
  EXPECT_EQ(check(c), "net.peers: unicast mode needs at least one peer (\"a.b.c.d:port\")");
  c.unicast_peers = {"127.0.0.1:43000", "wall2"};
  EXPECT_EQ(check(c),
            "net.peers[1]: 'wall2' is not host:port with an IPv4 host (e.g. 127.0.0.1:42999)");
  c.unicast_peers = {"127.0.0.1:0"};
  EXPECT_EQ(check(c), "net.peers[0]: 127.0.0.1:0 has port 0, need 1..65535");
  c.unicast_peers = {"127.0.0.1:70000"};
  EXPECT_NE(check(c), "");
  c.unicast_peers = {"239.1.1.1:5000"};
  EXPECT_EQ(check(c), "net.peers[0]: 239.1.1.1:5000 is not a unicast host address");
  c.unicast_peers = {"127.0.0.1:5000", "127.0.0.1:5000"};
  EXPECT_EQ(check(c), "net.peers[1]: 127.0.0.1:5000 is listed twice");
  c.unicast_peers = {"127.0.0.1:5000", "127.0.0.2:5000"};
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, DatagramSize) {
  NetConfig c;
  c.datagram_size = 40;
  EXPECT_EQ(check(c), "net.datagram_size: 40 below 128 (FDP header + trailer need 64)");
  c.datagram_size = 70000;
  EXPECT_EQ(check(c), "net.datagram_size: 70000 above 65507 (the largest UDP payload over IPv4)");
  c.datagram_size = 128;
  EXPECT_EQ(check(c), "");
  c.datagram_size = 65507;
  EXPECT_EQ(check(c), "");
}

TEST(NetConfig, MaxMessageAndBuffers) {
  NetConfig c;
  c.max_message = 0;
  EXPECT_EQ(check(c), "net.max_message: 0 out of range 1..1073741824");
  c.max_message = kMaxMessageLimit + 1;
  EXPECT_NE(check(c), "");
  c.max_message = 1;
  EXPECT_EQ(check(c), "");
  c.recv_buffer = 100;
  EXPECT_EQ(check(c), "net.recv_buffer: 100 out of range 4096..1073741824");
  c.recv_buffer = 4096;
  c.send_buffer = kMaxSocketBuffer + 1;
  EXPECT_EQ(check(c), "net.send_buffer: 1073741825 out of range 4096..1073741824");
}

TEST(NetConfig, Key) {
  NetConfig c;
  c.key_hex = "0123456789";
  EXPECT_EQ(check(c), "net.key: 10 hex characters, need 64 (a 32-byte key)");
  c.key_hex = "0123g56789";
  EXPECT_EQ(check(c), "net.key: not hexadecimal at character 5 (use 0-9, a-f)");
  c.key_hex = std::string(64, 'A');
  c.key_hex[0] = '0';
  c.key_hex[1] = 'f';
  ASSERT_EQ(validateNetConfig(c), "");
  ASSERT_EQ(c.key.size(), fdp::kKeySize);
  EXPECT_EQ(c.key[0], 0x0F);
  EXPECT_EQ(c.key[31], 0xAA);
  c.key_hex.clear();
  ASSERT_EQ(validateNetConfig(c), "");
  EXPECT_TRUE(c.key.empty());
}

TEST(NetConfig, FailureLeavesConfigUntouched) {
  NetConfig c;
  c.key_hex = std::string(64, '1');
  c.port = 0;
  EXPECT_NE(validateNetConfig(c), "");
  EXPECT_TRUE(c.key.empty());
}

TEST(NetConfig, Ipv4Parsing) {
  EXPECT_EQ(parseIpv4("127.0.0.1"), 0x7F000001u);
  EXPECT_EQ(parseIpv4("255.255.255.255"), 0xFFFFFFFFu);
  EXPECT_EQ(parseIpv4("0.0.0.0"), 0u);
  for (const char* bad : {"", "1.2.3", "1.2.3.4.5", "1.2.3.256", "01.2.3.4", "1..2.3", "1.2.3.4 ",
                          "-1.2.3.4", "+1.2.3.4", "1.2.3.0x1", "a.b.c.d", "1.2.3.4."}) {
    EXPECT_FALSE(parseIpv4(bad).has_value()) << bad;
  }
  EXPECT_EQ(formatIpv4(0xEFFF2A63u), "239.255.42.99");
  auto hp = parseHostPort("10.0.0.2:42999");
  ASSERT_TRUE(hp.has_value());
  EXPECT_EQ(hp->addr_host, 0x0A000002u);
  EXPECT_EQ(hp->port, 42999);
  EXPECT_FALSE(parseHostPort("10.0.0.2").has_value());
  EXPECT_FALSE(parseHostPort("10.0.0.2:").has_value());
  EXPECT_FALSE(parseHostPort("10.0.0.2:65536").has_value());
  EXPECT_FALSE(parseHostPort("10.0.0.2:01").has_value());
}

TEST(NetConfig, ModeNames) {
  for (auto m :
       {NetConfig::Mode::kMulticast, NetConfig::Mode::kBroadcast, NetConfig::Mode::kUnicast}) {
    EXPECT_EQ(parseMode(modeName(m)), m);
  }
  EXPECT_FALSE(parseMode("Multicast").has_value());
}

}  // namespace
}  // namespace glcave
