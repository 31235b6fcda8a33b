// The journal channel: replies built and checked, and a real TCP exchange on loopback.
#include "protocol/journal_channel.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace glcave::fdp;

namespace {
const uint8_t kNonce[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
std::vector<uint8_t> key32(uint8_t v) {
  return std::vector<uint8_t>(32, v);
}
JournalReply sample() {
  JournalReply r;
  r.frame = 77;
  for (int i = 0; i < 100000; ++i) r.records.push_back(static_cast<uint8_t>(i * 7 % 13));
  return r;
}
}  // namespace

TEST(JournalChannel, ReplyRoundTripsWithAndWithoutKey) {
  for (const auto& key : {std::vector<uint8_t>{}, key32(9)}) {
    auto bytes = buildJournalReply(5, kNonce, key, true, sample(), "");
    EXPECT_LT(bytes.size(), sample().records.size());  // compressed
    JournalReply got;
    std::string err;
    ASSERT_TRUE(parseJournalReply(bytes, 5, kNonce, key, &got, &err)) << err;
    EXPECT_EQ(got.frame, 77u);
    EXPECT_EQ(got.records, sample().records);
  }
}

TEST(JournalChannel, BadRepliesAreRefusedSayingWhy) {
  auto key = key32(9);
  auto good = buildJournalReply(5, kNonce, key, true, sample(), "");
  JournalReply got;
  std::string err;
  auto expectRefused = [&](const std::vector<uint8_t>& b, uint32_t session,
                           const std::vector<uint8_t>& k, const uint8_t* nonce,
                           const std::string& says) {
    err.clear();
    EXPECT_FALSE(parseJournalReply(b, session, nonce, k, &got, &err));
    EXPECT_NE(err.find(says), std::string::npos) << err;
  };
  // A flipped payload byte fails the tag (which comes before the CRC check).
  auto flipped = good;
  flipped[60] ^= 1;
  expectRefused(flipped, 5, key, kNonce, "authentication tag");
  // Another key, another nonce (a replayed reply), no key on this side.
  expectRefused(good, 5, key32(8), kNonce, "authentication tag");
  uint8_t other[16] = {};
  expectRefused(good, 5, key, other, "authentication tag");
  expectRefused(good, 5, {}, kNonce, "no key");
  // Unkeyed: the CRC catches corruption.
  auto plain = buildJournalReply(5, kNonce, {}, true, sample(), "");
  plain[60] ^= 1;
  expectRefused(plain, 5, {}, kNonce, "CRC-32C");
  // The wrong session, truncation, a bad magic, a refusal.
  expectRefused(good, 6, key, kNonce, "for session 5");
  auto cut = good;
  cut.resize(cut.size() - 1);
  expectRefused(cut, 5, key, kNonce, "expected");
  auto magic = good;
  magic[0] ^= 0xFF;
  expectRefused(magic, 5, key, kNonce, "bad magic");
  expectRefused(buildJournalReply(5, kNonce, {}, false, {}, "no frame ended in 10 s"), 5, {},
                kNonce, "refused by the master: no frame ended in 10 s");
}

TEST(JournalChannel, FetchOverLoopback) {
  std::string err;
  auto key = key32(3);
  auto server = JournalServer::open(
      "127.0.0.1", 0, key,
      [](uint32_t session, JournalReply* r, std::string* why) {
        if (session != 42) return *why = "this master runs session 42", false;
        *r = sample();
        return true;
      },
      &err);
  ASSERT_TRUE(server) << err;
  JournalReply got;
  ASSERT_TRUE(fetchJournal("127.0.0.1", server->port(), 42, key, 5000, &got, &err)) << err;
  EXPECT_EQ(got.records, sample().records);
  EXPECT_EQ(got.frame, 77u);
  EXPECT_FALSE(fetchJournal("127.0.0.1", server->port(), 41, key, 5000, &got, &err));
  EXPECT_NE(err.find("this master runs session 42"), std::string::npos) << err;
  EXPECT_EQ(server->served(), 1u);
  EXPECT_EQ(server->refused(), 1u);
  server.reset();
  // Nobody listening any more.
  EXPECT_FALSE(fetchJournal("127.0.0.1", 1, 42, key, 1000, &got, &err));
  EXPECT_NE(err.find("journal from 127.0.0.1:1"), std::string::npos) << err;
}
