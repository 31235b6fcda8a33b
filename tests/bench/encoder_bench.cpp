// The shim's encoder throughput (issue 3): a synthetic GL program that calls the GL entry
// points it gets from dlopen("libGL.so.1") + dlsym, as glmark2 does. Run under the shim
// (LD_PRELOAD=libglcave_netdriver.so GLCAVE_STREAM=1 GLCAVE_CODEC=none, no slave: every
// message is encoded and framed, then dropped), the loops time the shim's wrappers and
// encoder; run without the shim they time the bare calls into libGL (no context is current,
// so Mesa's no-op dispatch answers), which is the floor. The bulk loop is compared with
// memcpy of the same bytes in the same process. Benchmarks only: never a CTest test.
//
// Usage: bench_encoder [--small N] [--bulk-bytes B] [--bulk-mib M] [--reps R]
// Prints one line per measurement: "small_calls_per_s=...", "bulk_bytes_per_s=...",
// "memcpy_bytes_per_s=..." (medians of R repetitions).
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  long small = 2000000;
  long bulk_bytes = 1 << 20;  // one glBufferSubData call
  long bulk_mib = 512;        // total per repetition
  int reps = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    long v = std::strtol(argv[i + 1], nullptr, 10);
    if (a == "--small")
      small = v;
    else if (a == "--bulk-bytes")
      bulk_bytes = v;
    else if (a == "--bulk-mib")
      bulk_mib = v;
    else if (a == "--reps")
      reps = static_cast<int>(v);
    else {
      std::fprintf(stderr, "bench_encoder: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (small <= 0 || bulk_bytes <= 0 || bulk_mib <= 0 || reps <= 0) {
    std::fprintf(stderr, "bench_encoder: every option must be positive\n");
    return 2;
  }
  void* gl = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!gl) {
    std::fprintf(stderr, "bench_encoder: dlopen libGL.so.1: %s\n", dlerror());
    return 1;
  }
  using Color4f = void (*)(float, float, float, float);
  using BufferSubData = void (*)(unsigned, intptr_t, intptr_t, const void*);
  using BindBuffer = void (*)(unsigned, unsigned);
  auto color = reinterpret_cast<Color4f>(dlsym(gl, "glColor4f"));
  auto sub = reinterpret_cast<BufferSubData>(dlsym(gl, "glBufferSubData"));
  auto bind = reinterpret_cast<BindBuffer>(dlsym(gl, "glBindBuffer"));
  if (!color || !sub || !bind) {
    std::fprintf(stderr, "bench_encoder: libGL lacks glColor4f, glBufferSubData or glBindBuffer\n");
    return 1;
  }
  // A buffer bound first, so that under the shim the state journal sees uploads into a live
  // buffer (each superseding the last), as in a program, not writes into no buffer.
  bind(0x8892 /* GL_ARRAY_BUFFER */, 1);

  std::vector<uint8_t> src(static_cast<size_t>(bulk_bytes)), dst(src.size());
  for (size_t i = 0; i < src.size(); ++i) src[i] = static_cast<uint8_t>(i * 2654435761u >> 24);
  const long calls = std::max(1L, bulk_mib * (1L << 20) / bulk_bytes);
  const double total = double(calls) * double(bulk_bytes);

  std::vector<double> small_rate, bulk_rate, copy_rate;
  for (int r = 0; r < reps; ++r) {
    double t0 = seconds();
    for (long i = 0; i < small; ++i) color(float(i & 255) / 255.f, 0.5f, 0.25f, 1.f);
    small_rate.push_back(double(small) / (seconds() - t0));

    t0 = seconds();
    for (long i = 0; i < calls; ++i) sub(0x8892 /* GL_ARRAY_BUFFER */, 0, bulk_bytes, src.data());
    bulk_rate.push_back(total / (seconds() - t0));

    t0 = seconds();
    for (long i = 0; i < calls; ++i) {
      src[0] = static_cast<uint8_t>(i);  // the copy cannot be hoisted out of the loop
      std::memcpy(dst.data(), src.data(), src.size());
      asm volatile("" : : "r"(dst.data()) : "memory");
    }
    copy_rate.push_back(total / (seconds() - t0));
  }
  std::printf("small_calls_per_s=%.0f (glColor4f x %ld, median of %d)\n", median(small_rate), small,
              reps);
  std::printf("bulk_bytes_per_s=%.0f (glBufferSubData of %ld bytes x %ld, median of %d)\n",
              median(bulk_rate), bulk_bytes, calls, reps);
  std::printf("memcpy_bytes_per_s=%.0f (memcpy of %ld bytes x %ld, median of %d)\n",
              median(copy_rate), bulk_bytes, calls, reps);
  std::printf("bulk_vs_memcpy=%.3f\n", median(bulk_rate) / median(copy_rate));
  return 0;
}
