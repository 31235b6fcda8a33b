// bench_codec: compression ratio and speed of the NOGLP batch codecs (and LZO1X-1, the
// codec of the original XVR Network Renderer, for comparison) on a synthetic GL command
// stream, cut into batches as FrameWriter cuts them. Prints a markdown table.
// Usage: bench_codec [MiB of stream, default 8]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/synthetic_gl.h"
#include "protocol/codec.h"

#ifdef GLCAVE_HAVE_LZO
#include <lzo/lzo1x.h>
#endif

using namespace glcave::noglp;
using glcave::synthetic::syntheticStream;

namespace {

using Bytes = std::vector<uint8_t>;

struct Row {
  std::string name;
  std::function<void(const uint8_t*, size_t, Bytes&)> pack;
  std::function<bool(const Bytes&, size_t, Bytes&)> unpack;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const size_t mib = argc > 1 ? static_cast<size_t>(std::max(1, std::atoi(argv[1]))) : 8;
  constexpr size_t kBatch = size_t{1} << 20;
  constexpr int kRuns = 5;
  const Bytes data = syntheticStream(mib << 20);

  std::vector<Row> rows;
  auto ours = [&](const std::string& name, CodecSpec spec) {
    rows.push_back(
        {name,
         [spec](const uint8_t* p, size_t n, Bytes& out) { compress(spec, std::span(p, n), out); },
         [spec](const Bytes& in, size_t raw, Bytes& out) {
           std::string error;
           return decompress(spec.codec, in, raw, out, &error);
         }});
  };
  ours("none", {Codec::kNone, 0});
  ours("lz4", {Codec::kLz4, 0});
  for (int l : {1, 6, 9}) ours("zlib:" + std::to_string(l), {Codec::kZlib, l});
  for (int l : {1, 3, 9}) ours("zstd:" + std::to_string(l), {Codec::kZstd, l});
#ifdef GLCAVE_HAVE_LZO
  if (lzo_init() != LZO_E_OK) {
    std::fprintf(stderr, "bench_codec: lzo_init failed\n");
    return 1;
  }
  static std::vector<unsigned char> lzo_work(LZO1X_1_MEM_COMPRESS);
  rows.push_back({"lzo1x-1 (liblzo2, comparison only)",
                  [](const uint8_t* p, size_t n, Bytes& out) {
                    out.resize(n + n / 16 + 64 + 3);
                    lzo_uint len = out.size();
                    lzo1x_1_compress(p, n, out.data(), &len, lzo_work.data());
                    out.resize(len);
                  },
                  [](const Bytes& in, size_t raw, Bytes& out) {
                    out.resize(raw);
                    lzo_uint len = raw;
                    const int rc =
                        lzo1x_decompress_safe(in.data(), in.size(), out.data(), &len, nullptr);
                    return rc == LZO_E_OK && len == raw;
                  }});
#endif

  std::printf(
      "Synthetic GL command stream (generated with a fixed seed, not captured from a "
      "real program): %zu MiB of small calls (glVertex3f, glColor4f, glUniform4fv, "
      "glDrawElements, ...) mixed with bulk uploads (smooth-mesh vertex and index "
      "arrays, noisy-gradient RGBA textures), cut into %zu KiB batches. Median of %d "
      "runs, one thread.\n\n",
      mib, kBatch >> 10, kRuns);
  std::printf("| codec | ratio | compress MB/s | decompress MB/s |\n");
  std::printf("|---|---:|---:|---:|\n");
  using Clock = std::chrono::steady_clock;
  const size_t batches = (data.size() + kBatch - 1) / kBatch;
  for (const Row& row : rows) {
    std::vector<Bytes> packed(batches);
    std::vector<double> ct, dt;
    size_t packed_total = 0;
    Bytes out;
    out.reserve(kBatch);
    for (int run = 0; run < kRuns; ++run) {
      const auto t0 = Clock::now();
      packed_total = 0;
      for (size_t b = 0; b < batches; ++b) {
        const size_t n = std::min(kBatch, data.size() - b * kBatch);
        packed[b].clear();
        row.pack(data.data() + b * kBatch, n, packed[b]);
        packed_total += packed[b].size();
      }
      const auto t1 = Clock::now();
      for (size_t b = 0; b < batches; ++b) {
        const size_t n = std::min(kBatch, data.size() - b * kBatch);
        out.clear();
        if (!row.unpack(packed[b], n, out) ||
            std::memcmp(out.data(), data.data() + b * kBatch, n) != 0) {
          std::fprintf(stderr, "bench_codec: %s failed to round-trip batch %zu\n", row.name.c_str(),
                       b);
          return 1;
        }
      }
      const auto t2 = Clock::now();
      ct.push_back(std::chrono::duration<double>(t1 - t0).count());
      dt.push_back(std::chrono::duration<double>(t2 - t1).count());
    }
    const double mb = static_cast<double>(data.size()) / 1e6;
    std::printf("| %s | %.2f | %.0f | %.0f |\n", row.name.c_str(),
                static_cast<double>(data.size()) / static_cast<double>(packed_total),
                mb / median(ct), mb / median(dt));
  }
  return 0;
}
