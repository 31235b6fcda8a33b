#include "common/image_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace glcave {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("glcave_image_io_" + std::to_string(getpid()) + "_" + name))
      .string();
}

TEST(ImageIo, PngRoundTripKeepsEveryByte) {
  Image in;
  in.width = 7;  // odd width: rows are not multiples of 8 bytes
  in.height = 3;
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x)
      for (int c = 0; c < 4; ++c) in.rgba.push_back(uint8_t(x * 37 + y * 11 + c * 64));
  std::string path = tempPath("roundtrip.png"), error;
  ASSERT_TRUE(writePng(path, in, &error)) << error;
  Image out;
  ASSERT_TRUE(readPng(path, &out, &error)) << error;
  EXPECT_EQ(out.width, 7);
  EXPECT_EQ(out.height, 3);
  EXPECT_EQ(out.rgba, in.rgba);
  std::remove(path.c_str());
}

TEST(ImageIo, RejectsMissingAndUnreadableFiles) {
  Image out;
  std::string error;
  EXPECT_FALSE(readPng(tempPath("does_not_exist.png"), &out, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;

  std::string junk = tempPath("junk.png");
  std::ofstream(junk) << "not a png at all";
  EXPECT_FALSE(readPng(junk, &out, &error));
  EXPECT_NE(error.find("not a readable PNG"), std::string::npos) << error;
  std::remove(junk.c_str());
}

TEST(ImageIo, RejectsInconsistentImageOnWrite) {
  Image bad;
  bad.width = 4;
  bad.height = 4;
  bad.rgba.resize(10);
  std::string error;
  EXPECT_FALSE(writePng(tempPath("bad.png"), bad, &error));
  EXPECT_NE(error.find("4x4"), std::string::npos) << error;
}

TEST(ImageIo, WriteReplacesTheFileWholeAndLeavesNoTemporary) {
  std::string dir = tempPath("atomic");
  std::filesystem::create_directories(dir);
  std::string path = dir + "/frame.png", error;
  std::ofstream(path) << "an older, truncated frame";
  Image in;
  in.width = 2;
  in.height = 2;
  in.rgba.assign(16, 200);
  ASSERT_TRUE(writePng(path, in, &error)) << error;
  Image out;
  ASSERT_TRUE(readPng(path, &out, &error)) << error;
  EXPECT_EQ(out.rgba, in.rgba);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  // A directory that cannot be written: the error names the file, nothing is left behind.
  EXPECT_FALSE(writePng(dir + "/missing/frame.png", in, &error));
  EXPECT_NE(error.find("missing/frame.png"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace glcave
