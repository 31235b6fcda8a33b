// The state journal's cost on the master (netdriver/journal.h): a .glcs recording's frames
// fed to a Journal as the shim feeds it (every batch of records, then endFrame), timed side
// by side with a plain copy of the same bytes (what the shim does with them anyway), plus the
// snapshot a joining slave costs. Prints medians over --runs runs. The journal is timed twice:
// fed by add (it copies what it keeps) and fed as the shim's journal thread feeds it (each
// frame's buffer handed over with addBatch, bulk records kept by reference).
//   bench_journal FILE.glcs [--runs 7] [--check N] [--fast 0|1]
// --check N: no timing; a snapshot every N frames (and at the end), one line each with its
// size and an FNV-1a hash of its bytes, to compare two builds of the journal.
// Benchmark only: never a CTest test (docs/performance.md has its numbers).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "netdriver/glcs_file.h"
#include "netdriver/journal.h"
#include "protocol/noglp.h"

using namespace glcave;

namespace {
double nowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_journal FILE.glcs [--runs N]\n");
    return 2;
  }
  int runs = 7;
  long check = 0;
  bool fast = true;  // --fast 0: the journal's general path for every record
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--check") check = std::max(1L, std::atol(argv[i + 1]));
    if (std::string(argv[i]) == "--fast") fast = std::atoi(argv[i + 1]) != 0;
  }
  glcs::Reader file;
  std::string err;
  if (!file.open(argv[1], &err)) return std::fprintf(stderr, "bench_journal: %s\n", err.c_str()), 1;
  std::vector<std::vector<uint8_t>> frames;
  noglp::FrameReader reader(
      [&](noglp::FrameReader::Frame&& f) { frames.push_back(std::move(f.commands)); });
  std::vector<uint8_t> msg;
  while (file.next(msg, &err) == glcs::Reader::Result::kMessage) reader.feed(msg, &err);
  size_t bytes = 0;
  for (auto& f : frames) bytes += f.size();
  if (frames.empty()) return std::fprintf(stderr, "bench_journal: no frames in %s\n", argv[1]), 1;
  if (check) {
    auto line = [](uint64_t frame, const std::vector<uint8_t>& snap) {
      uint64_t h = 1469598103934665603ull;
      for (uint8_t b : snap) h = (h ^ b) * 1099511628211ull;
      std::printf("frame %llu: %zu bytes, hash %016llx\n", static_cast<unsigned long long>(frame),
                  snap.size(), static_cast<unsigned long long>(h));
    };
    journal::Journal j;
    j.setFastPaths(fast);
    uint64_t n = 0;
    for (auto& f : frames) {
      if (!j.add(f, &err)) std::fprintf(stderr, "bench_journal: %s\n", err.c_str());
      j.endFrame(++n);
      if (n % static_cast<uint64_t>(check) == 0) line(n, j.snapshot());
    }
    auto last = j.snapshot();
    line(n, last);
    std::printf("%s\n", journal::summarize(last).c_str());
    return 0;
  }
  std::vector<double> journal_ms, copy_ms, snap_ms, handed_ms;
  size_t snap_bytes = 0;
  journal::Stats st;
  for (int r = 0; r < runs; ++r) {
    std::vector<uint8_t> sink;
    double t0 = nowMs();
    for (auto& f : frames) {
      sink.assign(f.begin(), f.end());
    }
    copy_ms.push_back(nowMs() - t0);
    journal::Journal j;
    j.setFastPaths(fast);
    t0 = nowMs();
    uint64_t n = 0;
    for (auto& f : frames) {
      if (!j.add(f, &err)) std::fprintf(stderr, "bench_journal: %s\n", err.c_str());
      j.endFrame(++n);
    }
    journal_ms.push_back(nowMs() - t0);
    {
      // As the shim's journal thread gets them: each frame in a buffer of its own, handed
      // over (addBatch), the buffers it gives back reused; only the journal's calls timed.
      journal::Journal h;
      h.setFastPaths(fast);
      std::vector<std::vector<uint8_t>> pool;
      double in = 0;
      uint64_t k = 0;
      for (auto& f : frames) {
        std::vector<uint8_t> batch;
        if (!pool.empty()) {
          batch = std::move(pool.back());
          pool.pop_back();
        }
        batch.assign(f.begin(), f.end());
        const double t1 = nowMs();
        if (!h.addBatch(batch, &err)) std::fprintf(stderr, "bench_journal: %s\n", err.c_str());
        h.endFrame(++k);
        h.takeRecycled(pool);
        in += nowMs() - t1;
        if (batch.capacity() && pool.size() < 4) pool.push_back(std::move(batch));
        if (pool.size() > 4) pool.resize(4);
      }
      handed_ms.push_back(in);
    }
    t0 = nowMs();
    auto snap = j.snapshot();
    snap_ms.push_back(nowMs() - t0);
    snap_bytes = snap.size();
    st = j.stats();
  }
  double jm = median(journal_ms), cm = median(copy_ms);
  const double nframes = static_cast<double>(frames.size()), mb = static_cast<double>(bytes);
  std::printf("bench_journal %s: %zu frames, %.1f MB of records\n", argv[1], frames.size(),
              mb / 1e6);
  std::printf(
      "  journal (add + endFrame, compactions included): %.1f ms median of %d = %.1f us/frame, "
      "%.0f MB/s\n",
      jm, runs, jm * 1000 / nframes, mb / 1e3 / jm);
  std::printf(
      "  copy of the same bytes:                          %.1f ms median = %.1f us/frame "
      "(journal/copy %.1fx)\n",
      cm, cm * 1000 / nframes, jm / cm);
  const double hm = median(handed_ms);
  std::printf(
      "  journal, frames handed over (addBatch, as in the shim): %.1f ms median = %.1f us/frame "
      "(/copy %.1fx)\n",
      hm, hm * 1000 / nframes, hm / cm);
  std::printf(
      "  snapshot at the end: %.2f ms median, %zu bytes, %zu records, %zu live objects, %llu "
      "compactions\n",
      median(snap_ms), snap_bytes, st.records, st.live_objects,
      static_cast<unsigned long long>(st.compactions));
  return 0;
}
