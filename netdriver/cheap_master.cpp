// The cheap master (GLCAVE_CHEAP=1, docs/gl-stream.md): the generated wrappers of the
// commands marked `raster` in gen/semantics.txt (draws, clears, blits, display list calls)
// record and stream the call but skip the real one, as XVR sets the master's output to the
// minimum. Only while recording: with nothing recorded the program draws as usual.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "netdriver/recorder.h"

namespace glcave::nd {

bool cheapMaster() {
  static const bool on = [] {
    const char* v = std::getenv("GLCAVE_CHEAP");
    if (!v || !*v || std::strcmp(v, "0") == 0) return false;
    if (!recordingActive()) {
      std::fprintf(stderr, "glcave: GLCAVE_CHEAP ignored: nothing is recorded or streamed\n");
      return false;
    }
    std::fprintf(stderr,
                 "glcave: cheap master: draws, clears and blits are streamed but not run here\n");
    return true;
  }();
  return on;
}

}  // namespace glcave::nd
