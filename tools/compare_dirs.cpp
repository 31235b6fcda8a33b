// Compares the same-named PNG frames of two folders (master dump against slave dump, or a
// run against a reference) with common/image_compare.h: one line per frame and a summary.
// The body of glcave-compare and of `glcave compare`.
//   PROG DIR_A DIR_B [--max-diff N] [--max-pixels K] [--min-psnr X] [--ignore-alpha]
// --max-pixels lets up to K pixels of a frame differ by more than N: llvmpipe may cover an
// edge pixel in one framebuffer kind and not in another, so whole-pixel flips at silhouettes
// are not errors for a window-against-pbuffer check (the default 0 allows none).
// Exit status: 0 every frame within the thresholds, 1 some frame past one, 2 bad input (a
// missing folder, a frame without its counterpart, a size mismatch, an unreadable PNG).
#include "tools/compare_dirs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/image_compare.h"
#include "common/image_io.h"

namespace fs = std::filesystem;
using namespace glcave;

namespace {

int usage(const char* prog) {
  std::fprintf(stderr,
               "usage: %s DIR_A DIR_B [--max-diff N] [--max-pixels K] [--min-psnr X] "
               "[--ignore-alpha]\n"
               "  compares the same-named *.png frames of two folders; exit 1 when a frame has "
               "more than K pixels (default 0) with a channel difference over N (default 0), "
               "or a PSNR under X dB (default none)\n",
               prog);
  return 2;
}

int fail(const char* prog, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", prog, message.c_str());
  return 2;
}

// The *.png file names of `dir`, sorted; false with *error when it is not a readable folder.
bool pngNames(const fs::path& dir, std::set<std::string>* names, std::string* error) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    *error = dir.string() + ": no such folder";
    return false;
  }
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".png") names->insert(entry.path().filename().string());
  }
  if (ec) {
    *error = dir.string() + ": cannot list (" + ec.message() + ")";
    return false;
  }
  return true;
}

std::string psnrText(double psnr) {
  if (std::isinf(psnr)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", psnr);
  return buf;
}

}  // namespace

int glcave::compareFrameFolders(int argc, char** argv, const char* prog) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    usage(prog);
    return 0;
  }
  std::vector<char*> positional;
  std::vector<char*> options{argv[0]};
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0) {
      options.push_back(argv[i]);
      if (a != "--ignore-alpha" && i + 1 < argc) options.push_back(argv[++i]);
    } else {
      positional.push_back(argv[i]);
    }
  }
  if (positional.size() != 2) return usage(prog);
  Args args(int(options.size()), options.data(), 1, {"max-diff", "max-pixels", "min-psnr"},
            {"ignore-alpha"});
  if (!args.ok()) return fail(prog, args.error());
  const double max_diff = args.number("max-diff", 0);
  const double max_pixels = args.number("max-pixels", 0);
  const double min_psnr = args.number("min-psnr", -1);
  if (!args.ok()) return fail(prog, args.error());
  if (max_diff < 0 || max_diff > 255 || max_diff != std::floor(max_diff))
    return fail(prog, "--max-diff: want a whole number 0..255");
  if (max_pixels < 0 || max_pixels != std::floor(max_pixels))
    return fail(prog, "--max-pixels: want a whole number 0 or more");
  CompareOptions compare;
  compare.ignore_alpha = args.has("ignore-alpha");
  compare.tolerance = int(max_diff);

  const fs::path dir_a = positional[0], dir_b = positional[1];
  std::set<std::string> names_a, names_b;
  std::string error;
  if (!pngNames(dir_a, &names_a, &error) || !pngNames(dir_b, &names_b, &error))
    return fail(prog, error);
  for (const auto& n : names_a)
    if (!names_b.count(n))
      return fail(prog, (dir_a / n).string() + ": no counterpart in " + dir_b.string());
  for (const auto& n : names_b)
    if (!names_a.count(n))
      return fail(prog, (dir_b / n).string() + ": no counterpart in " + dir_a.string());
  if (names_a.empty()) return fail(prog, dir_a.string() + ": no *.png frames to compare");

  int over = 0;
  int worst_diff = 0;
  double worst_psnr = std::numeric_limits<double>::infinity();
  std::string worst_diff_name, worst_psnr_name;
  for (const auto& n : names_a) {
    Image a, b;
    if (!readPng((dir_a / n).string(), &a, &error) || !readPng((dir_b / n).string(), &b, &error))
      return fail(prog, error);
    ImageDiff d;
    if (!compareImages(a, b, compare, &d, &error)) return fail(prog, n + ": " + error);
    bool bad = double(d.pixels_over) > max_pixels || (min_psnr >= 0 && d.psnr < min_psnr);
    over += bad;
    if (worst_diff_name.empty() || d.max_diff > worst_diff)
      worst_diff = d.max_diff, worst_diff_name = n;
    if (worst_psnr_name.empty() || d.psnr < worst_psnr) worst_psnr = d.psnr, worst_psnr_name = n;
    std::printf("%s %dx%d max_diff=%d psnr=%s differing=%lld/%lld over=%lld %s\n", n.c_str(),
                a.width, a.height, d.max_diff, psnrText(d.psnr).c_str(),
                (long long)d.differing_pixels, (long long)d.pixels, (long long)d.pixels_over,
                bad ? "FAIL" : "ok");
  }
  std::printf("frames=%zu over_threshold=%d worst_max_diff=%d (%s) worst_psnr=%s (%s)\n",
              names_a.size(), over, worst_diff, worst_diff_name.c_str(),
              psnrText(worst_psnr).c_str(), worst_psnr_name.c_str());
  return over ? 1 : 0;
}
