// Uniform location queries (semantics.txt "hook"): the master's driver answers them as
// always, and each answer is also sent as a UniformLocation record (u32 program, u32
// location, the NUL-terminated name), so a slave whose driver numbers uniforms differently
// maps the master's locations to its own per program (docs/gl-stream.md).
#include <cstdint>

#include "gl_model.h"
#include "netdriver/recorder.h"
#include "shim_hooks.h"

namespace glcave::nd {
namespace {

constexpr uint32_t kUniform = 0x92E1;  // GL_UNIFORM (glGetProgramResourceLocation interface)

void sendLocation(GLuint program, const GLchar* name, GLint location) {
  if (location < 0 || !name || !recordingActive()) return;
  if (Encoder* e = beginCommand(kRecUniformLocation)) {
    e->u32(program);
    e->u32(static_cast<uint32_t>(location));
    e->string(name);
    e->end(true);
  }
}

}  // namespace

GLint hook_glGetUniformLocation(PFN_glGetUniformLocation real, GLuint program, const GLchar* name) {
  GLint location = real(program, name);
  sendLocation(program, name, location);
  return location;
}

GLint hook_glGetProgramResourceLocation(PFN_glGetProgramResourceLocation real, GLuint program,
                                        GLenum interface, const GLchar* name) {
  GLint location = real(program, interface, name);
  if (interface == kUniform) sendLocation(program, name, location);
  return location;
}

}  // namespace glcave::nd
