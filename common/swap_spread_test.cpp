#include "common/swap_spread.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace glcave {
namespace {

std::string writeLog(const std::string& name, const std::string& text) {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("glcave_swap_" + std::to_string(getpid()) + "_" + name))
                         .string();
  std::ofstream(path) << text;
  return path;
}

TEST(SwapSpread, SpreadOfFramesEveryNodeSwapped) {
  auto a = writeLog("a", "1 1000\n2 2000\n3 3000\n");
  auto b = writeLog("b", "2 2500\n3 3100\n4 4000\n");  // frame 1 and 4 not in both
  std::string err;
  auto s = swapSpread({a, b}, &err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->frames, 2u);
  EXPECT_EQ(s->nodes, 2u);
  EXPECT_DOUBLE_EQ(s->max_ms, 0.5);
  EXPECT_DOUBLE_EQ(s->median_ms, 0.5);  // sorted {0.1, 0.5}, the upper middle
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(SwapSpread, ACutOffLastLineIsNotCounted) {
  // The node was killed while writing "3 3000100": the digits that made it are lost.
  auto a = writeLog("cut_a", "1 1000000\n2 2000000\n3 30");
  auto b = writeLog("cut_b", "1 1000100\n2 2000200\n3 3000100\n");
  std::string err;
  auto s = swapSpread({a, b}, &err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->frames, 2u);
  EXPECT_DOUBLE_EQ(s->max_ms, 0.2);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(SwapSpread, AnotherFieldOfTheLongLogs) {
  // glcave-slave's and the shim's lines: frame release replayed finished ready returned ...
  auto a =
      writeLog("long_a", "1 1000 900 950 960 1100 b 1 1 0\n2 2000 1900 1950 1960 2300 - 0 1 0\n");
  auto b =
      writeLog("long_b", "1 1010 900 950 960 1600 a 1 1 2\n2 2010 1900 1950 1960 2400 a 2 1 1\n");
  auto c = writeLog("short_c", "1 1005\n2 2020\n");  // glcave-stream's two fields
  std::string err;
  auto release = swapSpread({a, b}, &err);
  ASSERT_TRUE(release) << err;
  EXPECT_DOUBLE_EQ(release->max_ms, 0.010);
  auto returned = swapSpread({a, b}, &err, 5);
  ASSERT_TRUE(returned) << err;
  EXPECT_EQ(returned->frames, 2u);
  EXPECT_DOUBLE_EQ(returned->max_ms, 0.5);
  EXPECT_DOUBLE_EQ(returned->median_ms, 0.5);  // sorted {0.1, 0.5}
  // A log without the field has no frame in common.
  EXPECT_FALSE(swapSpread({a, c}, &err, 5));
  EXPECT_NE(err.find("no frame was swapped by every node"), std::string::npos) << err;
  EXPECT_FALSE(swapSpread({a, b}, &err, 0));
  EXPECT_NE(err.find("field 0"), std::string::npos) << err;
  for (const auto& p : {a, b, c}) std::remove(p.c_str());
}

TEST(SwapSpread, MistakesAreNamed) {
  std::string err;
  EXPECT_FALSE(swapSpread({"/nonexistent/swap.log", "/nonexistent/b.log"}, &err));
  EXPECT_NE(err.find("/nonexistent/swap.log: cannot read"), std::string::npos) << err;
  EXPECT_FALSE(swapSpread({"one"}, &err));
  EXPECT_NE(err.find("two or more"), std::string::npos) << err;
  auto a = writeLog("none_a", "1 10\n");
  auto b = writeLog("none_b", "2 10\n");
  EXPECT_FALSE(swapSpread({a, b}, &err));
  EXPECT_NE(err.find("no frame was swapped by every node"), std::string::npos) << err;
  std::remove(a.c_str());
  std::remove(b.c_str());
}

}  // namespace
}  // namespace glcave
