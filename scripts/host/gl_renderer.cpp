#include "scripts/host/gl_renderer.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::host {

// The GL 3.3 entry points the renderer uses, resolved through the host's display.
struct GlRenderer::Gl {
#define GLCAVE_GL_FUNCS(X)                                                                   \
  X(unsigned, glCreateShader, (unsigned))                                                    \
  X(void, glShaderSource, (unsigned, int, const char* const*, const int*))                   \
  X(void, glCompileShader, (unsigned))                                                       \
  X(void, glGetShaderiv, (unsigned, unsigned, int*))                                         \
  X(void, glGetShaderInfoLog, (unsigned, int, int*, char*))                                  \
  X(unsigned, glCreateProgram, ())                                                           \
  X(void, glAttachShader, (unsigned, unsigned))                                              \
  X(void, glBindAttribLocation, (unsigned, unsigned, const char*))                           \
  X(void, glLinkProgram, (unsigned))                                                         \
  X(void, glGetProgramiv, (unsigned, unsigned, int*))                                        \
  X(void, glGetProgramInfoLog, (unsigned, int, int*, char*))                                 \
  X(void, glUseProgram, (unsigned))                                                          \
  X(int, glGetUniformLocation, (unsigned, const char*))                                      \
  X(void, glUniformMatrix4fv, (int, int, unsigned char, const float*))                       \
  X(void, glUniform3fv, (int, int, const float*))                                            \
  X(void, glUniform4fv, (int, int, const float*))                                            \
  X(void, glGenVertexArrays, (int, unsigned*))                                               \
  X(void, glBindVertexArray, (unsigned))                                                     \
  X(void, glGenBuffers, (int, unsigned*))                                                    \
  X(void, glBindBuffer, (unsigned, unsigned))                                                \
  X(void, glBufferData, (unsigned, long, const void*, unsigned))                             \
  X(void, glVertexAttribPointer, (unsigned, int, unsigned, unsigned char, int, const void*)) \
  X(void, glEnableVertexAttribArray, (unsigned))                                             \
  X(void, glDrawElements, (unsigned, int, unsigned, const void*))                            \
  X(void, glEnable, (unsigned))                                                              \
  X(void, glViewport, (int, int, int, int))                                                  \
  X(void, glClearColor, (float, float, float, float))                                        \
  X(void, glClear, (unsigned))                                                               \
  X(void, glDeleteBuffers, (int, const unsigned*))                                           \
  X(void, glDeleteVertexArrays, (int, const unsigned*))                                      \
  X(void, glDeleteProgram, (unsigned))
#define GLCAVE_DECLARE(ret, name, args) ret(*name) args = nullptr;
  GLCAVE_GL_FUNCS(GLCAVE_DECLARE)
#undef GLCAVE_DECLARE
};

namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 viewProjection;  // a name CAVE walls take for a combined matrix
out vec3 worldPos;
out vec3 worldNormal;
void main() {
  worldPos = position;
  worldNormal = normal;
  gl_Position = viewProjection * vec4(position, 1.0);
}
)";

const char* kFragment = R"(#version 330 core
in vec3 worldPos;
in vec3 worldNormal;
uniform vec3 eye;
uniform vec4 baseColor;
uniform vec3 emissive;
out vec4 color;
void main() {
  // A head light: diffuse with the light at the eye, plus a little ambient, plus emission.
  vec3 n = normalize(worldNormal);
  vec3 l = normalize(eye - worldPos);
  float diffuse = abs(dot(n, l));
  color = vec4(emissive + baseColor.rgb * (0.2 + 0.8 * diffuse), baseColor.a);
}
)";

constexpr unsigned kVertexShader = 0x8B31, kFragmentShader = 0x8B30, kCompileStatus = 0x8B81,
                   kLinkStatus = 0x8B82, kArrayBuffer = 0x8892, kElementBuffer = 0x8893,
                   kStaticDraw = 0x88E4, kFloat = 0x1406, kUnsignedInt = 0x1405,
                   kTriangles = 0x0004, kDepthTest = 0x0B71;

}  // namespace

std::unique_ptr<GlRenderer> GlRenderer::create(const std::function<void*(const char*)>& load,
                                               std::string* error) {
  std::unique_ptr<GlRenderer> r(new GlRenderer());
  r->gl_ = std::make_unique<Gl>();
  Gl& g = *r->gl_;
#define GLCAVE_LOAD(ret, name, args)                                         \
  g.name = reinterpret_cast<ret(*) args>(load(#name));                       \
  if (!g.name) {                                                             \
    if (error) *error = "renderer: the GL has no " #name " (GL 3.3 needed)"; \
    return nullptr;                                                          \
  }
  GLCAVE_GL_FUNCS(GLCAVE_LOAD)
#undef GLCAVE_LOAD
  auto compile = [&](unsigned kind, const char* src) -> unsigned {
    unsigned s = g.glCreateShader(kind);
    g.glShaderSource(s, 1, &src, nullptr);
    g.glCompileShader(s);
    int ok = 0;
    g.glGetShaderiv(s, kCompileStatus, &ok);
    if (!ok) {
      char log[1024] = "";
      g.glGetShaderInfoLog(s, sizeof log, nullptr, log);
      if (error) *error = std::string("renderer: shader does not compile: ") + log;
      return 0;
    }
    return s;
  };
  unsigned vs = compile(kVertexShader, kVertex), fs = compile(kFragmentShader, kFragment);
  if (!vs || !fs) return nullptr;
  r->program_ = g.glCreateProgram();
  g.glAttachShader(r->program_, vs);
  g.glAttachShader(r->program_, fs);
  g.glLinkProgram(r->program_);
  int ok = 0;
  g.glGetProgramiv(r->program_, kLinkStatus, &ok);
  if (!ok) {
    char log[1024] = "";
    g.glGetProgramInfoLog(r->program_, sizeof log, nullptr, log);
    if (error) *error = std::string("renderer: program does not link: ") + log;
    return nullptr;
  }
  r->u_clip_ = g.glGetUniformLocation(r->program_, "viewProjection");
  // The CAVE camera call (docs/gl-stream.md): under the shim the walls then know the camera
  // exactly. EGL answers null without the shim; GLX gives a do-nothing stub.
  r->camera_ = reinterpret_cast<void (*)(const float*, const float*)>(load("glcaveCameraMatrices"));
  r->u_eye_ = g.glGetUniformLocation(r->program_, "eye");
  r->u_color_ = g.glGetUniformLocation(r->program_, "baseColor");
  r->u_emissive_ = g.glGetUniformLocation(r->program_, "emissive");
  return r;
}

GlRenderer::~GlRenderer() {
  if (!gl_) return;
  for (auto& m : meshes_) {
    gl_->glDeleteBuffers(2, m.vbo);
    gl_->glDeleteBuffers(1, &m.ibo);
    gl_->glDeleteVertexArrays(1, &m.vao);
  }
  if (program_) gl_->glDeleteProgram(program_);
}

void GlRenderer::add(const MeshData& data) {
  Gl& g = *gl_;
  Mesh m;
  m.count = static_cast<int>(data.indices.size());
  m.color = data.base_color;
  m.emissive = data.emissive;
  g.glGenVertexArrays(1, &m.vao);
  g.glBindVertexArray(m.vao);
  g.glGenBuffers(2, m.vbo);
  const std::vector<glm::vec3>* attrs[2] = {&data.positions, &data.normals};
  for (unsigned a = 0; a < 2; ++a) {
    g.glBindBuffer(kArrayBuffer, m.vbo[a]);
    g.glBufferData(kArrayBuffer, static_cast<long>(attrs[a]->size() * sizeof(glm::vec3)),
                   attrs[a]->data(), kStaticDraw);
    g.glVertexAttribPointer(a, 3, kFloat, 0, 0, nullptr);
    g.glEnableVertexAttribArray(a);
  }
  g.glGenBuffers(1, &m.ibo);
  g.glBindBuffer(kElementBuffer, m.ibo);
  g.glBufferData(kElementBuffer, static_cast<long>(data.indices.size() * sizeof(uint32_t)),
                 data.indices.data(), kStaticDraw);
  g.glBindVertexArray(0);
  meshes_.push_back(m);
}

void GlRenderer::render(const Camera& cam, int width, int height, const float clear[4]) {
  Gl& g = *gl_;
  g.glViewport(0, 0, width, height);
  g.glClearColor(clear[0], clear[1], clear[2], clear[3]);
  g.glEnable(kDepthTest);
  g.glClear(0x00004000 | 0x00000100);
  if (meshes_.empty()) return;
  glm::mat4 proj = glm::perspective(glm::radians(cam.fovy_degrees),
                                    float(width) / float(std::max(1, height)), 0.05f, 1000.0f);
  glm::mat4 view = glm::lookAt(cam.eye, cam.target, cam.up);
  glm::mat4 clip = proj * view;
  if (camera_) camera_(glm::value_ptr(view), glm::value_ptr(proj));
  g.glUseProgram(program_);
  g.glUniformMatrix4fv(u_clip_, 1, 0, glm::value_ptr(clip));
  g.glUniform3fv(u_eye_, 1, glm::value_ptr(cam.eye));
  for (const auto& m : meshes_) {
    g.glUniform4fv(u_color_, 1, glm::value_ptr(m.color));
    g.glUniform3fv(u_emissive_, 1, glm::value_ptr(m.emissive));
    g.glBindVertexArray(m.vao);
    g.glDrawElements(kTriangles, m.count, kUnsignedInt, nullptr);
  }
  g.glBindVertexArray(0);
  g.glUseProgram(0);
}

}  // namespace glcave::host
