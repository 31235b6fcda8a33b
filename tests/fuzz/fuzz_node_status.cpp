// libFuzzer target for node status datagrams (protocol/node_status.h): decode() on the
// input; whatever decodes must encode back to the same bytes (undefined flags aside) and
// thumbnail parts go through a ThumbAssembler. Seed corpus: tests/fuzz/corpus/node_status/
// (written by this file built with -DGLCAVE_WRITE_CORPUS, see main() at the end).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "protocol/node_status.h"

using namespace glcave::status;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static ThumbAssembler assembler;
  std::span<const uint8_t> in(data, size);
  std::string err;
  auto m = decode(in, &err);
  if (!m) {
    if (err.empty()) std::abort();  // every refusal says why
    return 0;
  }
  std::vector<uint8_t> again = m->status ? encode(*m->status) : encode(*m->thumb);
  std::vector<uint8_t> expect(in.begin(), in.end());
  expect[6] &= static_cast<uint8_t>(kFlagSender);  // the only flag defined (a Status's)
  expect[7] = 0;
  if (again != expect) {
    std::fprintf(stderr, "fuzz_node_status: re-encoding differs from the input\n");
    std::abort();
  }
  if (m->thumb) {
    auto pic = assembler.add(*m->thumb);
    if (pic && pic->rgb.size() != static_cast<size_t>(pic->width) * pic->height * 3) std::abort();
  }
  return 0;
}

#ifdef GLCAVE_WRITE_CORPUS
// Writes the seed corpus: c++ -std=c++20 -I. -DGLCAVE_WRITE_CORPUS
// tests/fuzz/fuzz_node_status.cpp protocol/node_status.cpp && ./a.out tests/fuzz/corpus/node_status
int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: %s DIR\n", argv[0]), 2;
  auto write = [&](const std::string& name, const std::vector<uint8_t>& bytes) {
    std::string path = std::string(argv[1]) + "/" + name;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::exit(1);
    std::fclose(f);
  };
  Status s;
  s.origin = {"front", "front", 0x12345678, 1};
  s.state = State::kRunning;
  s.frames = 100;
  s.last_frame = 101;
  s.fps = 60;
  s.swaps = {{100, 1700000000000000}, {101, 1700000000016666}};
  s.last_error = "no data for 1000 ms";
  write("status", encode(s));
  s.swaps.clear();
  s.last_error.clear();
  s.origin.wall.clear();
  write("status_minimal", encode(s));
  s.origin.node = "master";
  s.sender = SenderFigures{120, 100, 40, 130, 1, 7, 5000000, 4000, 3, 0, 250};
  write("status_master", encode(s));
  s.sender.reset();
  std::vector<uint8_t> rgb(20 * 30 * 3, 0x80);
  auto parts = splitThumbnail(s.origin, 1, 101, 20, 30, rgb);
  for (size_t k = 0; k < parts.size(); ++k) write("thumb_" + std::to_string(k), encode(parts[k]));
  return 0;
}
#endif
