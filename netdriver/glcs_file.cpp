#include "netdriver/glcs_file.h"

#include <cerrno>
#include <cstring>

#include "protocol/bytes.h"

namespace glcave::glcs {

Writer::~Writer() {
  close(nullptr);
}

bool Writer::open(const std::string& path, const Header& header, std::string* error) {
  close(nullptr);
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    if (error) *error = "glcs: cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  path_ = path;
  std::vector<uint8_t> h;
  ByteWriter w(h);
  w.u32(kMagic);
  w.u32(header.version);
  w.u32(header.model_hash);
  w.u16(header.command_count);
  w.u16(0);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) {
    if (error) *error = "glcs: cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  bytes_ = h.size();
  return true;
}

bool Writer::write(const std::vector<uint8_t>& message, std::string* error) {
  if (!file_) {
    if (error) *error = "glcs: file not open";
    return false;
  }
  uint8_t len[4];
  uint32_t n = static_cast<uint32_t>(message.size());
  for (int i = 0; i < 4; ++i) len[i] = static_cast<uint8_t>(n >> (8 * i));
  // An empty message has no data pointer to give fwrite (UBSan: null argument).
  if (std::fwrite(len, 1, 4, file_) != 4 ||
      (!message.empty() &&
       std::fwrite(message.data(), 1, message.size(), file_) != message.size())) {
    if (error) *error = "glcs: cannot write " + path_ + ": " + std::strerror(errno);
    return false;
  }
  bytes_ += 4 + message.size();
  return true;
}

bool Writer::close(std::string* error) {
  if (!file_) return true;
  bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok && error) *error = "glcs: cannot close " + path_ + ": " + std::strerror(errno);
  return ok;
}

Reader::~Reader() {
  if (file_) std::fclose(file_);
}

bool Reader::open(const std::string& path, std::string* error) {
  if (file_) std::fclose(file_);
  path_ = path;
  offset_ = 0;
  record_ = 0;
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) {
    if (error) *error = "glcs: cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  uint8_t h[kHeaderSize];
  size_t got = std::fread(h, 1, kHeaderSize, file_);
  ByteReader r(std::span<const uint8_t>(h, got));
  uint32_t magic = r.u32();
  header_.version = r.u32();
  header_.model_hash = r.u32();
  header_.command_count = r.u16();
  r.u16();
  if (!r.ok()) {
    if (error)
      *error = "glcs: " + path + ": truncated header (" + std::to_string(got) + " of 16 bytes)";
    return false;
  }
  if (magic != kMagic) {
    if (error) *error = "glcs: " + path + ": not a .glcs file (bad magic)";
    return false;
  }
  if (header_.version != kVersion) {
    if (error)
      *error = "glcs: " + path + ": version " + std::to_string(header_.version) +
               " (this build reads 1)";
    return false;
  }
  offset_ = kHeaderSize;
  return true;
}

Reader::Result Reader::next(std::vector<uint8_t>& message, std::string* error) {
  if (!file_) {
    if (error) *error = "glcs: file not open";
    return Result::kError;
  }
  uint8_t len[4];
  size_t got = std::fread(len, 1, 4, file_);
  if (got == 0) return Result::kEnd;
  auto where = [&] {
    return path_ + ": record " + std::to_string(record_) + " at offset " + std::to_string(offset_);
  };
  if (got != 4) {
    if (error) *error = "glcs: " + where() + ": truncated length";
    return Result::kError;
  }
  uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= static_cast<uint32_t>(len[i]) << (8 * i);
  if (n > kMaxMessage) {
    if (error) *error = "glcs: " + where() + ": length " + std::to_string(n) + " is too large";
    return Result::kError;
  }
  message.resize(n);
  got = n ? std::fread(message.data(), 1, n, file_) : 0;
  if (got != n) {
    if (error)
      *error = "glcs: " + where() + ": truncated (" + std::to_string(got) + " of " +
               std::to_string(n) + " bytes)";
    return Result::kError;
  }
  offset_ += 4 + n;
  ++record_;
  return Result::kMessage;
}

}  // namespace glcave::glcs
