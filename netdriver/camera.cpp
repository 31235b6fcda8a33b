// glcaveCameraMatrices: a program that knows it runs on a CAVE tells the slaves its camera
// exactly (CAVE issue), instead of leaving them to find it in its uniforms. Not exported by
// symbol: programs get it from glXGetProcAddress/eglGetProcAddress/dlsym on libGL, as an
// extension. Without the shim, GLX hands out a stub that does nothing and EGL answers null,
// so calling it unconditionally is safe. docs/gl-stream.md, "The camera call".
#include <cmath>

#include "netdriver/recorder.h"
#include "netdriver/recorder_format.h"

namespace glcave::nd {

void cameraMatrices(const float* view, const float* projection) {
  if (!view || !projection || !recordingActive()) return;
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(view[i]) || !std::isfinite(projection[i])) return;  // nothing to use
  if (Encoder* e = beginCommand(kRecCamera)) {
    for (int i = 0; i < 16; ++i) e->f32(view[i]);
    for (int i = 0; i < 16; ++i) e->f32(projection[i]);
    e->end(true);
  }
}

}  // namespace glcave::nd
