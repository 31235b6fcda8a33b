// CRC32C throughput of each implementation (protocol/wire.h) over buffers the size of FDP
// datagrams (the trailer covers datagram size - 4 bytes) and of whole messages, data in
// cache. Alternating implementations in each round; prints the best round's GB/s.
//   bench_crc [--rounds N]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "protocol/wire.h"

using glcave::fdp::CrcImpl;

int main(int argc, char** argv) {
  int rounds = 7;
  for (int i = 1; i + 1 < argc; i += 2)
    if (std::strcmp(argv[i], "--rounds") == 0) rounds = std::stoi(argv[i + 1]);
  const CrcImpl impls[] = {CrcImpl::kPortable, CrcImpl::kSse42, CrcImpl::kSse42Clmul,
                           CrcImpl::kAvx512Fold};
  const char* names[] = {"portable", "sse42", "sse42+clmul", "avx512 fold"};
  constexpr int kImpls = 4;
  const size_t sizes[] = {64, 1396, 8968, 59996, 4u << 20};
  std::vector<uint8_t> buf(4u << 20);
  uint64_t x = 88172645463325252ull;
  for (auto& b : buf) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    b = static_cast<uint8_t>(x);
  }
  std::printf("| bytes |");
  for (const char* name : names) std::printf(" %s |", name);
  std::printf("\n|---|---|---|---|---|\n");
  for (size_t n : sizes) {
    double best[kImpls] = {};
    size_t reps = std::max<size_t>(1, (256u << 20) / n);  // ~256 MiB per measurement
    uint32_t sink = 0;
    for (int r = 0; r < rounds; ++r)
      for (int i = 0; i < kImpls; ++i) {
        if (!glcave::fdp::crc32cAvailable(impls[i])) continue;
        size_t k = impls[i] == CrcImpl::kPortable ? std::max<size_t>(1, reps / 8) : reps;
        auto t0 = std::chrono::steady_clock::now();
        for (size_t j = 0; j < k; ++j)
          sink ^= glcave::fdp::crc32cWith(impls[i], std::span<const uint8_t>(buf.data(), n), sink);
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        best[i] = std::max(best[i], double(n) * double(k) / s / 1e9);
      }
    std::printf("| %zu |", n);
    for (double b : best) std::printf(" %.2f GB/s |", b);
    std::printf("  (%08x)\n", sink);
  }
  return 0;
}
