// .glcs files: a recorded glcave GL stream (docs/gl-stream.md, "File format").
//   header: "GLCS" | u32 version (1) | u32 model hash | u16 command count | u16 reserved (0)
//   then records: u32 length | one NOGLP message (Hello, FrameBegin, CmdBatch, FrameEnd, Bye)
// All little-endian. The reader checks every length and says where a file is broken.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace glcave::glcs {

inline constexpr uint32_t kMagic = 0x53434C47;  // "GLCS" in little-endian byte order
inline constexpr uint32_t kVersion = 1;
inline constexpr size_t kHeaderSize = 16;
inline constexpr uint32_t kMaxMessage = (1u << 30) + 4096;  // NOGLP batches are far smaller

struct Header {
  uint32_t version = kVersion;
  uint32_t model_hash = 0;     // glcave::gl::kModelHash of the recording shim
  uint16_t command_count = 0;  // glcave::gl::kCommandCount of the recording shim
};

class Writer {
 public:
  Writer() = default;
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  bool open(const std::string& path, const Header& header, std::string* error);
  bool write(const std::vector<uint8_t>& message, std::string* error);
  bool close(std::string* error);
  bool isOpen() const { return file_ != nullptr; }
  uint64_t bytes() const { return bytes_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  uint64_t bytes_ = 0;
};

class Reader {
 public:
  enum class Result { kMessage, kEnd, kError };
  Reader() = default;
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  // Opens and checks the header; one-line *error naming the file on failure.
  bool open(const std::string& path, std::string* error);
  const Header& header() const { return header_; }
  // The next message; kEnd at a clean end of file; kError with *error naming the file, the
  // record number and the byte offset.
  Result next(std::vector<uint8_t>& message, std::string* error);
  uint64_t offset() const { return offset_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  Header header_;
  uint64_t offset_ = 0;
  uint64_t record_ = 0;
};

}  // namespace glcave::glcs
