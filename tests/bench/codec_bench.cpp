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

#include "protocol/codec.h"

#ifdef GLCAVE_HAVE_LZO
#include <lzo/lzo1x.h>
#endif

using namespace glcave::noglp;

namespace {

using Bytes = std::vector<uint8_t>;

class Stream {
 public:
  void u32(uint32_t v) { put(&v, 4); }
  void i32(int32_t v) { put(&v, 4); }
  void u64(uint64_t v) { put(&v, 8); }
  void f32(float v) { put(&v, 4); }
  void put(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  Bytes bytes;
};

// Command ids (arbitrary but fixed, as a generated encoder would assign them).
enum : uint32_t {
  kVertex3f = 101,
  kNormal3f = 102,
  kColor4f = 103,
  kTexCoord2f = 104,
  kUniform4fv = 201,
  kUniformMatrix4fv = 202,
  kDrawElements = 301,
  kBindTexture = 302,
  kBufferData = 401,
  kTexImage2D = 402,
};

// Immediate-mode geometry and per-object state changes with slowly varying values.
void smallCalls(Stream& s, std::mt19937& rng, int frame, int count) {
  std::uniform_real_distribution<float> jitter(-0.001f, 0.001f);
  const float t = static_cast<float>(frame) * 0.016f;
  for (int i = 0; i < count; ++i) {
    const float a = static_cast<float>(i) * 0.01f + t;
    switch (i % 8) {
      case 0:
        s.u32(kColor4f);
        s.f32(0.5f + 0.5f * std::sin(a));
        s.f32(0.5f + 0.5f * std::cos(a));
        s.f32(0.25f);
        s.f32(1.0f);
        break;
      case 1:
      case 4:
        s.u32(kNormal3f);
        s.f32(std::cos(a));
        s.f32(std::sin(a));
        s.f32(0.0f);
        break;
      case 2:
        s.u32(kTexCoord2f);
        s.f32(static_cast<float>(i % 64) / 64.0f);
        s.f32(static_cast<float>(i / 64 % 64) / 64.0f);
        break;
      case 3:
      case 5:
      case 6:
        s.u32(kVertex3f);
        s.f32(std::cos(a) * 2.0f + jitter(rng));
        s.f32(std::sin(a) * 2.0f + jitter(rng));
        s.f32(static_cast<float>(i) * 0.001f);
        break;
      default:
        if (i % 64 == 7) {
          s.u32(kUniformMatrix4fv);
          s.i32(3);
          s.i32(1);
          s.u32(0);
          for (int k = 0; k < 16; ++k) s.f32(k % 5 == 0 ? std::cos(t) : (k == 12 ? t : 0.0f));
        } else if (i % 32 == 7) {
          s.u32(kBindTexture);
          s.u32(0x0DE1);
          s.u32(1 + static_cast<uint32_t>(i / 32 % 4));
          s.u32(kDrawElements);
          s.u32(4);
          s.i32(6 * 1024);
          s.u32(0x1405);
          s.u64(static_cast<uint64_t>(i / 32 % 4) * 24576);
        } else {
          s.u32(kUniform4fv);
          s.i32(1 + i % 3);
          s.i32(1);
          s.f32(std::sin(t));
          s.f32(std::cos(t));
          s.f32(0.5f);
          s.f32(1.0f);
        }
    }
  }
}

// A smooth height-field mesh: positions and normals as float32, then its index array.
void meshUpload(Stream& s, int n, float phase) {
  s.u32(kBufferData);
  s.u32(0x8892);
  s.u64(static_cast<uint64_t>(n) * n * 24);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const float u = static_cast<float>(x) / static_cast<float>(n - 1);
      const float v = static_cast<float>(y) / static_cast<float>(n - 1);
      const float h = 0.2f * std::sin(6.0f * u + phase) * std::cos(4.0f * v);
      s.f32(u * 10.0f - 5.0f);
      s.f32(h);
      s.f32(v * 10.0f - 5.0f);
      const float dx = 1.2f * std::cos(6.0f * u + phase) * std::cos(4.0f * v);
      const float dz = -0.8f * std::sin(6.0f * u + phase) * std::sin(4.0f * v);
      const float len = std::sqrt(dx * dx + 1.0f + dz * dz);
      s.f32(-dx / len);
      s.f32(1.0f / len);
      s.f32(-dz / len);
    }
  }
  s.u32(kBufferData);
  s.u32(0x8893);
  s.u64(static_cast<uint64_t>(n - 1) * (n - 1) * 24);
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      const uint32_t i = static_cast<uint32_t>(y * n + x);
      const uint32_t q[6] = {i,
                             i + 1,
                             i + static_cast<uint32_t>(n),
                             i + 1,
                             i + 1 + static_cast<uint32_t>(n),
                             i + static_cast<uint32_t>(n)};
      for (uint32_t k : q) s.u32(k);
    }
  }
}

// An RGBA8 texture: a smooth gradient with a little noise, like a photo or a baked map.
void textureUpload(Stream& s, std::mt19937& rng, int w, int h) {
  s.u32(kTexImage2D);
  s.u32(0x0DE1);
  s.i32(w);
  s.i32(h);
  std::uniform_int_distribution<int> noise(-6, 6);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int r = 255 * x / w + noise(rng);
      const int g = 255 * y / h + noise(rng);
      const int b = static_cast<int>(128 + 100 * std::sin(0.02 * (x + y))) + noise(rng);
      const uint8_t px[4] = {static_cast<uint8_t>(std::clamp(r, 0, 255)),
                             static_cast<uint8_t>(std::clamp(g, 0, 255)),
                             static_cast<uint8_t>(std::clamp(b, 0, 255)), 255};
      s.put(px, 4);
    }
  }
}

Bytes syntheticStream(size_t target) {
  std::mt19937 rng(20240611);
  Stream s;
  textureUpload(s, rng, 512, 512);
  meshUpload(s, 200, 0.0f);
  for (int frame = 0; s.bytes.size() < target; ++frame) {
    smallCalls(s, rng, frame, 20000);
    if (frame % 4 == 3) meshUpload(s, 64, static_cast<float>(frame) * 0.1f);  // animated
    if (frame % 8 == 7) textureUpload(s, rng, 128, 128);
  }
  s.bytes.resize(target);
  return s.bytes;
}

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
