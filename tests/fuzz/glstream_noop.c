/* fuzz_glstream's stand-in for every GL function it does not check by hand: called through
 * pointers of every GL signature (the x86-64 and AArch64 C ABIs let a function that takes no
 * arguments be called with any), it reads nothing and returns 0. C, not C++, so that clang's
 * -fsanitize=function (C++ only) does not flag the mismatched call types, which are the point. */
#include <stdint.h>

uintptr_t glcave_fuzz_noop(void);
uintptr_t glcave_fuzz_noop(void) {
  return 0;
}
