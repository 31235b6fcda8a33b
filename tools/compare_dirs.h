// Compares the same-named PNG frames of two folders (master dump against slave dump, or a
// run against a reference) with common/image_compare.h: one line per frame and a summary.
// The body of glcave-compare and of `glcave compare`.
//   PROG DIR_A DIR_B [--max-diff N] [--max-pixels K] [--min-psnr X]
//       [--ignore-alpha]
// Exit status: 0 every frame within the thresholds, 1 some frame past one, 2 bad input (a
// missing folder, a frame without its counterpart, a size mismatch, an unreadable PNG).
#pragma once

namespace glcave {

// argv[0] is skipped (the command's own name); `prog` prefixes usage and error lines.
int compareFrameFolders(int argc, char** argv, const char* prog);

}  // namespace glcave
