// bench_filter: what the batch pre-filters (docs/noglp.md "Filtered batches") gain on a
// recording, and how fast they run. For each frame of FILE.glcs (any codec), the frame's raw
// commands are compressed as one unchained batch by each codec with and without the image
// filters that the shim's planner picks; then the filter and its inverse are timed over every
// picked range against memcpy of the same bytes. Prints a markdown table.
// Usage: bench_filter FILE.glcs [--runs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gl_model.h"
#include "netdriver/glcs_file.h"
#include "protocol/codec.h"
#include "protocol/codec_filter.h"
#include "protocol/noglp.h"

using namespace glcave;
using Bytes = std::vector<uint8_t>;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_filter FILE.glcs [--runs N]\n");
    return 2;
  }
  int runs = 5;
  if (argc >= 4 && std::strcmp(argv[2], "--runs") == 0) runs = std::max(1, std::atoi(argv[3]));
  glcs::Reader file;
  std::string err;
  if (!file.open(argv[1], &err)) return std::fprintf(stderr, "bench_filter: %s\n", err.c_str()), 1;
  std::vector<Bytes> frames;
  noglp::FrameReader reader(
      [&](noglp::FrameReader::Frame&& f) { frames.push_back(std::move(f.commands)); });
  Bytes msg;
  while (file.next(msg, &err) == glcs::Reader::Result::kMessage) reader.feed(msg, &err);
  // The shim's planner (netdriver/recorder.cpp), over the frames in order: it follows the
  // unpack state from frame to frame.
  const noglp::ImageUploadIds ids{
      gl::k_glTexImage2D,  gl::k_glTexSubImage2D, gl::k_glTextureSubImage2D,
      gl::k_glTexImage3D,  gl::k_glTexSubImage3D, gl::k_glTextureSubImage3D,
      gl::k_glPixelStorei, gl::k_glPixelStoref,   0xFF02 /* MakeCurrent */};
  noglp::ImageFilterPlanner planner(ids);
  // The frames with something to filter, and their ranges.
  std::vector<std::vector<noglp::FilterRange>> plans(frames.size());
  uint64_t raw_total = 0, filtered_total = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    planner.plan(frames[i], plans[i]);
    raw_total += frames[i].size();
    for (const auto& r : plans[i]) filtered_total += r.length;
  }
  std::printf("%s: %zu frames, %llu raw bytes, %llu of them in image ranges\n\n", argv[1],
              frames.size(), static_cast<unsigned long long>(raw_total),
              static_cast<unsigned long long>(filtered_total));
  if (filtered_total == 0) return 0;
  // Gain: the frames with ranges, each compressed on its own, unfiltered vs filtered.
  std::printf(
      "| codec | frames with images, compressed | filtered | filtered / plain | compress MB/s "
      "plain / filtered | decompress MB/s plain / filtered |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  for (const char* name : {"lz4", "zlib:6", "zstd:3", "zstd:19"}) {
    const auto spec = *noglp::parseCodecSpec(name, nullptr);
    uint64_t plain = 0, filt = 0, bytes = 0;
    double tc[2] = {0, 0}, td[2] = {0, 0};
    Bytes scratch;
    for (size_t i = 0; i < frames.size(); ++i) {
      if (plans[i].empty()) continue;
      Bytes f(frames[i]);
      for (const auto& r : plans[i])
        noglp::filterRange(r, frames[i].data() + r.offset, f.data() + r.offset, scratch);
      bytes += f.size();
      for (int k = 0; k < 2; ++k) {
        const Bytes& in = k ? f : frames[i];
        Bytes out, back;
        auto t0 = std::chrono::steady_clock::now();
        noglp::compress(spec, in, out);
        tc[k] += seconds(t0);
        t0 = std::chrono::steady_clock::now();
        if (!noglp::decompress(spec.codec, out, in.size(), back, nullptr) || back != in) {
          std::fprintf(stderr, "bench_filter: %s did not decompress\n", name);
          return 1;
        }
        td[k] += seconds(t0);
        (k ? filt : plain) += out.size();
      }
    }
    const double mb = static_cast<double>(bytes) / 1e6;
    std::printf("| %s | %llu | %llu | %.3f | %.0f / %.0f | %.0f / %.0f |\n", name,
                static_cast<unsigned long long>(plain), static_cast<unsigned long long>(filt),
                static_cast<double>(filt) / static_cast<double>(plain), mb / tc[0], mb / tc[1],
                mb / td[0], mb / td[1]);
  }
  // Speed over every range, median of `runs`.
  std::vector<double> fw, inv, cp;
  Bytes scratch;
  for (int k = 0; k < runs; ++k) {
    double t_f = 0, t_i = 0, t_c = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      for (const auto& r : plans[i]) {
        Bytes dst(r.length), copy(r.length);
        auto t0 = std::chrono::steady_clock::now();
        noglp::filterRange(r, frames[i].data() + r.offset, dst.data(), scratch);
        t_f += seconds(t0);
        t0 = std::chrono::steady_clock::now();
        noglp::unfilterRange(r, dst.data(), scratch);
        t_i += seconds(t0);
        if (std::memcmp(dst.data(), frames[i].data() + r.offset, r.length) != 0) {
          std::fprintf(stderr, "bench_filter: the inverse did not give the bytes back\n");
          return 1;
        }
        t0 = std::chrono::steady_clock::now();
        std::memcpy(copy.data(), frames[i].data() + r.offset, r.length);
        t_c += seconds(t0);
      }
    }
    const double mb = static_cast<double>(filtered_total) / 1e6;
    fw.push_back(mb / t_f);
    inv.push_back(mb / t_i);
    cp.push_back(mb / t_c);
  }
  std::printf(
      "\nfilter %.0f MB/s, inverse %.0f MB/s, memcpy %.0f MB/s (medians of %d runs over "
      "%llu bytes)\n",
      median(fw), median(inv), median(cp), runs, static_cast<unsigned long long>(filtered_total));
  return 0;
}
