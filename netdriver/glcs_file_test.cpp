#include "netdriver/glcs_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace glcave::glcs {
namespace {

std::string tempPath(const char* name) {
  return ::testing::TempDir() + name;
}

std::vector<uint8_t> readAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)),
                              std::istreambuf_iterator<char>());
}
void writeAll(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(Glcs, RoundTrip) {
  std::string p = tempPath("rt.glcs");
  Writer w;
  std::string err;
  ASSERT_TRUE(w.open(p, Header{kVersion, 0x1234, 77}, &err)) << err;
  ASSERT_TRUE(w.write({1, 2, 3}, &err));
  ASSERT_TRUE(w.write({}, &err));
  ASSERT_TRUE(w.close(&err));
  Reader r;
  ASSERT_TRUE(r.open(p, &err)) << err;
  EXPECT_EQ(r.header().model_hash, 0x1234u);
  EXPECT_EQ(r.header().command_count, 77);
  std::vector<uint8_t> m;
  ASSERT_EQ(r.next(m, &err), Reader::Result::kMessage);
  EXPECT_EQ(m, (std::vector<uint8_t>{1, 2, 3}));
  ASSERT_EQ(r.next(m, &err), Reader::Result::kMessage);
  EXPECT_TRUE(m.empty());
  EXPECT_EQ(r.next(m, &err), Reader::Result::kEnd);
}

TEST(Glcs, BadMagicAndTruncation) {
  std::string p = tempPath("bad.glcs");
  writeAll(p, {'N', 'O', 'P', 'E', 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  Reader r;
  std::string err;
  EXPECT_FALSE(r.open(p, &err));
  EXPECT_NE(err.find("bad magic"), std::string::npos) << err;

  writeAll(p, {'G', 'L', 'C'});
  EXPECT_FALSE(r.open(p, &err));
  EXPECT_NE(err.find("truncated header"), std::string::npos) << err;

  Writer w;
  ASSERT_TRUE(w.open(p, Header{}, &err));
  ASSERT_TRUE(w.write({9, 9, 9, 9, 9}, &err));
  ASSERT_TRUE(w.close(&err));
  auto bytes = readAll(p);
  bytes.resize(bytes.size() - 2);  // cut the record short
  writeAll(p, bytes);
  ASSERT_TRUE(r.open(p, &err)) << err;
  std::vector<uint8_t> m;
  EXPECT_EQ(r.next(m, &err), Reader::Result::kError);
  EXPECT_NE(err.find("record 0 at offset 16: truncated (3 of 5 bytes)"), std::string::npos) << err;
}

TEST(Glcs, HugeLengthIsRejected) {
  std::string p = tempPath("huge.glcs");
  Writer w;
  std::string err;
  ASSERT_TRUE(w.open(p, Header{}, &err));
  ASSERT_TRUE(w.close(&err));
  auto bytes = readAll(p);
  for (int i = 0; i < 4; ++i) bytes.push_back(0xFF);
  writeAll(p, bytes);
  Reader r;
  ASSERT_TRUE(r.open(p, &err));
  std::vector<uint8_t> m;
  EXPECT_EQ(r.next(m, &err), Reader::Result::kError);
  EXPECT_NE(err.find("too large"), std::string::npos) << err;
}

}  // namespace
}  // namespace glcave::glcs
