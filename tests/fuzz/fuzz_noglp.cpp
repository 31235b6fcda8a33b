// libFuzzer target for NOGLP: decode() on the whole input, then the input split into
// messages (u16 little-endian length + bytes, repeated) fed to a FrameReader and a
// SwapBarrier. Seed corpus: tests/fuzz/corpus/noglp/ (written by this file built with
// -DGLCAVE_WRITE_CORPUS, see main() at the end).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "protocol/bytes.h"
#include "protocol/noglp.h"
#include "protocol/swap_barrier.h"

using namespace glcave;
using namespace glcave::noglp;

namespace {

// A message that decodes must encode back to the same bytes (reserved bytes aside).
void checkRoundTrip(std::span<const uint8_t> in, const Message& m) {
  std::vector<uint8_t> again = encode(m);
  std::vector<uint8_t> expect(in.begin(), in.end());
  if (expect.size() >= kHeaderSize) expect[6] = expect[7] = 0;
  if (again != expect) {
    std::fprintf(stderr, "fuzz_noglp: re-encoding a decoded %s differs from its input\n",
                 std::string(typeName(typeOf(m))).c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> input(data, size);
  std::string error;
  if (auto m = decode(input, &error)) {
    checkRoundTrip(input, *m);
  } else if (error.empty()) {
    std::abort();  // a failure must say why
  }

  FrameReader::Options options;
  options.max_frame_bytes = 1 << 24;
  uint64_t delivered_bytes = 0;
  FrameReader reader([&](FrameReader::Frame&& f) { delivered_bytes += f.commands.size(); },
                     options);
  SwapBarrier barrier("self", {"self", "a", "b"});
  std::vector<std::vector<uint8_t>> out;
  ByteReader r(input);
  int64_t now = 0;
  for (int i = 0; i < 256 && r.remaining() >= 2; ++i) {
    const uint16_t n = r.u16();
    const auto msg = r.bytes(std::min<size_t>(n, r.remaining()));
    if (!reader.feed(msg, &error) && error.empty()) std::abort();
    barrier.onReady(msg, now, &error);
    if (i == 0) barrier.arrive(1, now);
    now += 1000;
    out.clear();
    barrier.poll(now, out);
  }
  (void)delivered_bytes;
  return 0;
}

#ifdef GLCAVE_WRITE_CORPUS
// Writes the seed corpus: c++ -std=c++20 -I. -DGLCAVE_WRITE_CORPUS tests/fuzz/fuzz_noglp.cpp
// protocol/{noglp,codec,codec_chain,codec_filter,swap_barrier}.cpp -lz -llz4 -lzstd && ./a.out
// tests/fuzz/corpus/noglp
int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  auto write = [&](const std::string& name, const std::vector<uint8_t>& bytes) {
    const std::string path = dir + "/" + name;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      std::exit(1);
    }
    std::fclose(f);
  };
  FrameBegin begin;
  begin.frame = 7;
  begin.master_time_us = 123456789;
  begin.head.position = {0.0f, 1.7f, 0.2f};
  write("hello", encode(Hello{kProtocolVersion, "zstd:3", 1 << 20, 0, "master"}));
  write("frame_begin", encode(begin));
  AppCamera cam;
  for (int i = 0; i < 16; ++i) cam.view[i] = cam.projection[i] = (i % 5 == 0) ? 1.0f : 0.0f;
  begin.camera = cam;
  write("frame_begin_camera", encode(begin));
  write("frame_end", encode(FrameEnd{7, 2, 30, 4000}));
  write("ready", encode(Ready{"wall-front", 7}));
  write("bye", encode(Bye{"done"}));

  // Whole frames for every codec, as the split stream the fuzzer feeds to FrameReader.
  std::vector<uint8_t> commands;
  for (int i = 0; i < 600; ++i) commands.push_back(static_cast<uint8_t>(i * 7 % 13));
  // stream_*: every batch on its own (chain_frames 0, the format before chained batches);
  // chain_*: chained batches over 3 frames with a fresh context at frame 3.
  for (const uint32_t chain : {0u, 2u}) {
    for (const char* codec : {"none", "lz4", "zlib:6", "zstd:3"}) {
      if (chain && std::string(codec) == "none") continue;  // none is never chained
      std::vector<std::vector<uint8_t>> msgs;
      FrameWriter w(*parseCodecSpec(codec, nullptr),
                    [&](std::vector<uint8_t>&& m) { msgs.push_back(std::move(m)); },
                    {.batch_threshold = 256, .chain_frames = chain});
      w.writeHello("master");
      for (uint64_t f = 1; f <= (chain ? 3u : 2u); ++f) {
        begin.frame = f;
        w.beginFrame(begin);
        if (chain) commands[5] = static_cast<uint8_t>(f);  // a frame differs a little
        w.append(commands, 12);
        w.endFrame();
      }
      commands[5] = 5 * 7 % 13;
      std::vector<uint8_t> stream;
      ByteWriter bw(stream);
      for (const auto& m : msgs) {
        bw.u16(static_cast<uint16_t>(m.size()));
        bw.bytes(m);
      }
      std::string name = std::string(chain ? "chain_" : "stream_") + codec;
      for (char& c : name) c = (c == ':') ? '_' : c;
      write(name, stream);
      if (std::string(codec) == "lz4")
        write(chain ? "cmd_batch_lz4_chained" : "cmd_batch_lz4", msgs[2]);
    }
  }

  // small_*: frames small enough for one SmallFrame message each (docs/noglp.md), chained,
  // one with a camera, one without commands. filtered_*: a frame with two image uploads (the
  // records of glTexImage2D-like commands, ids 811 and 827), pre-filtered (Filtered batches).
  auto split = [](const std::vector<std::vector<uint8_t>>& msgs) {
    std::vector<uint8_t> stream;
    ByteWriter bw(stream);
    for (const auto& m : msgs) {
      bw.u16(static_cast<uint16_t>(m.size()));
      bw.bytes(m);
    }
    return stream;
  };
  auto upload = [](std::vector<uint8_t>& out, uint16_t id, uint32_t w, uint32_t h, uint32_t format,
                   uint32_t bpp) {
    ByteWriter bw(out);
    const uint32_t n = w * h * bpp;
    bw.u16(id);
    bw.u16(0);
    bw.u32(36 + n);
    const uint32_t width_at = id == 811 ? 3 : 4;
    for (uint32_t k = 0; k < 8; ++k)
      bw.u32(k == width_at ? w : k == width_at + 1 ? h : k == 6 ? format : k == 7 ? 0x1401 : 0);
    bw.u32(n);
    for (uint32_t i = 0; i < n; ++i) bw.u8(static_cast<uint8_t>(i / bpp + (i % bpp) * 9));
  };
  for (const char* codec : {"none", "lz4", "zstd:3"}) {
    std::vector<std::vector<uint8_t>> msgs;
    FrameWriter w(*parseCodecSpec(codec, nullptr),
                  [&](std::vector<uint8_t>&& m) { msgs.push_back(std::move(m)); },
                  {.chain_frames = 3});
    w.writeHello("master");
    std::vector<uint8_t> small(commands.begin(), commands.begin() + 120);
    for (uint64_t f = 1; f <= 4; ++f) {
      FrameBegin b;
      b.frame = f;
      b.master_time_us = static_cast<int64_t>(f) * 16000;
      if (f == 2) b.camera = cam;
      w.beginFrame(b);
      small[3] = static_cast<uint8_t>(f);
      if (f != 3) w.append(small, 3);
      w.endFrame();
    }
    std::string name = std::string("small_") + codec;
    for (char& c : name) c = (c == ':') ? '_' : c;
    write(name, split(msgs));
    if (std::string(codec) == "zstd:3") write("small_frame_zstd_3_chained", msgs[2]);
  }
  for (const uint32_t chain : {0u, 60u}) {
    std::vector<std::vector<uint8_t>> msgs;
    FrameWriter::Options o{.chain_frames = chain, .small_frame_bytes = 0};
    o.plan_filters = [](std::span<const uint8_t> raw, std::vector<FilterRange>& out) {
      planImageFilters(raw, ImageUploadIds{811, 827, 844}, out);
    };
    FrameWriter w(
        *parseCodecSpec("zstd:3", nullptr),
        [&](std::vector<uint8_t>&& m) { msgs.push_back(std::move(m)); }, o);
    w.writeHello("master");
    std::vector<uint8_t> frame;
    upload(frame, 811, 48, 32, 0x1907, 3);  // RGB: image-green
    upload(frame, 827, 64, 70, 0x1909, 1);  // LUMINANCE: image
    begin.frame = 1;
    begin.camera.reset();
    w.beginFrame(begin);
    w.append(frame, 2);
    w.endFrame();
    write(chain ? "filtered_zstd_3_chained" : "filtered_zstd_3", split(msgs));
    if (!chain) write("cmd_batch_filtered", msgs[2]);
  }
  // filtered_padded_zstd_3: rows with padding (RGB 45 wide at the default alignment 4: 136-byte
  // rows, 1 byte of padding each), the stream planner (ImageFilterPlanner).
  {
    std::vector<std::vector<uint8_t>> msgs;
    FrameWriter::Options o{.chain_frames = 0, .small_frame_bytes = 0};
    auto planner = std::make_shared<ImageFilterPlanner>(
        ImageUploadIds{811, 827, 844, 813, 828, 845, 590, 589, 0xFF02});
    o.plan_filters = [planner](std::span<const uint8_t> raw, std::vector<FilterRange>& out) {
      planner->plan(raw, out);
    };
    FrameWriter w(
        *parseCodecSpec("zstd:3", nullptr),
        [&](std::vector<uint8_t>&& m) { msgs.push_back(std::move(m)); }, o);
    w.writeHello("master");
    std::vector<uint8_t> frame;
    ByteWriter bw(frame);
    const uint32_t n = 136 * 39 + 135;
    bw.u16(811);
    bw.u16(0);
    bw.u32(36 + n);
    for (uint32_t k = 0; k < 8; ++k)
      bw.u32(k == 3 ? 45 : k == 4 ? 40 : k == 6 ? 0x1907 : k == 7 ? 0x1401 : 0);
    bw.u32(n);
    for (uint32_t i = 0; i < n; ++i) bw.u8(static_cast<uint8_t>(i % 136 + i / 136 * 3));
    begin.frame = 1;
    w.beginFrame(begin);
    w.append(frame, 1);
    w.endFrame();
    write("filtered_padded_zstd_3", split(msgs));
    write("cmd_batch_filtered_padded", msgs[2]);
  }
  return 0;
}
#endif
