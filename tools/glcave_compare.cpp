// glcave-compare: compares the same-named PNG frames of two folders, one line per frame and a
// summary (tools/compare_dirs.h; `glcave compare` runs the same code).
//   glcave-compare DIR_A DIR_B [--max-diff N] [--max-pixels K] [--min-psnr X]
//       [--ignore-alpha]
// Exit status: 0 every frame within the thresholds, 1 some frame past one, 2 bad input.
#include "tools/compare_dirs.h"

int main(int argc, char** argv) {
  return glcave::compareFrameFolders(argc, argv, "glcave-compare");
}
