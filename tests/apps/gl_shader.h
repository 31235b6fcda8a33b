// gl_shader.h: compiling a shader in the project's GL and GLES test programs (tests/apps,
// tests/e2e), in one place. Include it after the program's GL or GLES headers (desktop GL with
// GL_GLEXT_PROTOTYPES): the calls are spelt the same in both.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace gl_app {

// A compiled shader of `type`. One that does not compile ends the program with
// "PROGRAM: a shader does not compile: LOG" and status 1.
inline GLuint shader(const char* program, GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = "";
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "%s: a shader does not compile: %s\n", program, log);
    std::exit(1);
  }
  return s;
}

}  // namespace gl_app
