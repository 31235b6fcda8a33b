// The run-control file's cost on the program (common/run_control.h): what the shim pays once
// per frame while the file is unchanged (one stat). Prints the median of RUNS runs of N polls.
//   bench_run_control [N (200000)] [RUNS (5)]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/run_control.h"

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200000;
  const int runs = argc > 2 ? std::atoi(argv[2]) : 5;
  if (n <= 0 || runs <= 0) return std::fprintf(stderr, "usage: bench_run_control [N] [RUNS]\n"), 2;
  std::string path = "/tmp/glcave_run_control_bench_" + std::to_string(getpid());
  std::string err;
  if (!glcave::runctl::writeRunControl(path, {}, &err))
    return std::fprintf(stderr, "bench_run_control: %s\n", err.c_str()), 1;
  glcave::runctl::RunControlWatcher w(path);
  w.poll(&err);
  std::vector<double> us;
  for (int r = 0; r < runs; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) w.poll(&err);
    auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / n);
  }
  std::remove(path.c_str());
  std::sort(us.begin(), us.end());
  std::printf(
      "run-control poll (file unchanged): median %.3f us, min %.3f, max %.3f over %d runs of %d\n",
      us[us.size() / 2], us.front(), us.back(), runs, n);
}
