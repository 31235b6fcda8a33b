#include "avatar/gpu_skinner.h"

#include <GL/glcorearb.h>

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>

#include "avatar/texture_io.h"

namespace glcave::avatar {

#define GLCAVE_AVATAR_GL(X)                                          \
  X(PFNGLCREATESHADERPROC, glCreateShader)                           \
  X(PFNGLSHADERSOURCEPROC, glShaderSource)                           \
  X(PFNGLCOMPILESHADERPROC, glCompileShader)                         \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv)                             \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                   \
  X(PFNGLDELETESHADERPROC, glDeleteShader)                           \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                         \
  X(PFNGLATTACHSHADERPROC, glAttachShader)                           \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram)                             \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                           \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                 \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                         \
  X(PFNGLUSEPROGRAMPROC, glUseProgram)                               \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)               \
  X(PFNGLUNIFORM4FVPROC, glUniform4fv)                               \
  X(PFNGLUNIFORM3FVPROC, glUniform3fv)                               \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                   \
  X(PFNGLTRANSFORMFEEDBACKVARYINGSPROC, glTransformFeedbackVaryings) \
  X(PFNGLBEGINTRANSFORMFEEDBACKPROC, glBeginTransformFeedback)       \
  X(PFNGLENDTRANSFORMFEEDBACKPROC, glEndTransformFeedback)           \
  X(PFNGLBINDBUFFERBASEPROC, glBindBufferBase)                       \
  X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                     \
  X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                     \
  X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)               \
  X(PFNGLGENBUFFERSPROC, glGenBuffers)                               \
  X(PFNGLBINDBUFFERPROC, glBindBuffer)                               \
  X(PFNGLBUFFERDATAPROC, glBufferData)                               \
  X(PFNGLGETBUFFERSUBDATAPROC, glGetBufferSubData)                   \
  X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                         \
  X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)             \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray)     \
  X(PFNGLDRAWELEMENTSBASEVERTEXPROC, glDrawElementsBaseVertex)       \
  X(PFNGLDRAWARRAYSPROC, glDrawArrays)                               \
  X(PFNGLENABLEPROC, glEnable)                                       \
  X(PFNGLDISABLEPROC, glDisable)                                     \
  X(PFNGLISENABLEDPROC, glIsEnabled)                                 \
  X(PFNGLGETINTEGERVPROC, glGetIntegerv)                             \
  X(PFNGLFINISHPROC, glFinish)                                       \
  X(PFNGLGENTEXTURESPROC, glGenTextures)                             \
  X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                       \
  X(PFNGLBINDTEXTUREPROC, glBindTexture)                             \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                         \
  X(PFNGLTEXIMAGE2DPROC, glTexImage2D)                               \
  X(PFNGLTEXPARAMETERIPROC, glTexParameteri)                         \
  X(PFNGLPIXELSTOREIPROC, glPixelStorei)                             \
  X(PFNGLUNIFORM1IPROC, glUniform1i)

struct GlApi {
#define GLCAVE_DECLARE(type, name) type name = nullptr;
  GLCAVE_AVATAR_GL(GLCAVE_DECLARE)
#undef GLCAVE_DECLARE
};

namespace {

// Interleaved vertex: position 3, normal 3, uv 2, bone slots 4 (as floats), weights 4.
constexpr int kFloatsPerVertex = 16;

std::string prelude(Skinning mode, int max_bones) {
  std::string s = "#version 330 core\n#define GLCAVE_MAX_BONES " + std::to_string(max_bones) +
                  "\n#define GLCAVE_DQS " + (mode == Skinning::Dqs ? "1" : "0") + "\n";
  s += R"(layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_bones;
layout(location = 4) in vec4 a_weights;
uniform mat4 u_clipFromWorld;
uniform mat4 u_worldFromModel;
#if GLCAVE_DQS
// Two vec4 per bone: the real part (x, y, z, w) and the dual part of a unit dual quaternion.
uniform vec4 u_bones[2 * GLCAVE_MAX_BONES];
void glcaveSkin(out vec3 position, out vec3 normal) {
  int b0 = int(a_bones[0] + 0.5);
  vec4 pivot = u_bones[2 * b0];
  vec4 br = vec4(0.0), bd = vec4(0.0);
  float total = 0.0;
  for (int k = 0; k < 4; ++k) {
    float w = a_weights[k];
    if (w == 0.0) continue;
    int b = int(a_bones[k] + 0.5);
    vec4 r = u_bones[2 * b], d = u_bones[2 * b + 1];
    if (dot(pivot, r) < 0.0) w = -w;  // antipodality: blend on the pivot's hemisphere
    br += w * r;
    bd += w * d;
    total += a_weights[k];
  }
  if (total <= 0.0) {
    position = a_position;
    normal = a_normal;
    return;
  }
  float len = length(br);  // Kavan et al. 2007: c = b / |b_0|
  br /= len;
  bd /= len;
  vec3 t = 2.0 * (br.w * bd.xyz - bd.w * br.xyz + cross(br.xyz, bd.xyz));
  position = a_position + 2.0 * cross(br.xyz, cross(br.xyz, a_position) + br.w * a_position) + t;
  normal = a_normal + 2.0 * cross(br.xyz, cross(br.xyz, a_normal) + br.w * a_normal);
}
#else
// Three vec4 per bone: the rows of the 3x4 matrix [R | t].
uniform vec4 u_bones[3 * GLCAVE_MAX_BONES];
void glcaveSkin(out vec3 position, out vec3 normal) {
  vec4 p = vec4(a_position, 1.0);
  vec3 acc = vec3(0.0), nacc = vec3(0.0);
  float total = 0.0;
  for (int k = 0; k < 4; ++k) {
    float w = a_weights[k];
    if (w == 0.0) continue;
    int b = 3 * int(a_bones[k] + 0.5);
    vec4 r0 = u_bones[b], r1 = u_bones[b + 1], r2 = u_bones[b + 2];
    acc += w * vec3(dot(r0, p), dot(r1, p), dot(r2, p));
    nacc += w * vec3(dot(r0.xyz, a_normal), dot(r1.xyz, a_normal), dot(r2.xyz, a_normal));
    total += w;
  }
  if (total <= 0.0) {
    position = a_position;
    normal = a_normal;
    return;
  }
  position = acc;
  normal = nacc;
}
#endif
)";
  return s;
}

const char* kVertexMain = R"(out vec3 v_skinned;
out vec3 v_skinnedNormal;
out vec3 v_worldPos;
out vec3 v_worldNormal;
out vec2 v_uv;
void main() {
  vec3 p, n;
  glcaveSkin(p, n);
  v_skinned = p;
  v_skinnedNormal = n;
  vec4 w = u_worldFromModel * vec4(p, 1.0);
  v_worldPos = w.xyz;
  v_worldNormal = mat3(u_worldFromModel) * n;
  v_uv = a_uv;
  gl_Position = u_clipFromWorld * w;
}
)";

const char* kFragment = R"(#version 330 core
in vec3 v_worldPos;
in vec3 v_worldNormal;
in vec2 v_uv;
uniform vec3 u_eye;
uniform vec4 u_diffuse;
uniform sampler2D u_texture;
uniform int u_hasTexture;
out vec4 color;
void main() {
  // A head light at the eye, 20 % ambient (as the host's renderer); the colour map, if any,
  // modulates the material's diffuse colour.
  vec3 n = normalize(v_worldNormal);
  float d = abs(dot(n, normalize(u_eye - v_worldPos)));
  vec4 base = u_diffuse;
  if (u_hasTexture != 0) base *= texture(u_texture, v_uv);
  color = vec4(base.rgb * (0.2 + 0.8 * d), base.a);
}
)";

std::string oneLine(std::string s) {
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace

std::unique_ptr<GpuSkinner> GpuSkinner::create(const GetProc& load, const SkinMesh& mesh,
                                               int max_bones, std::string* error) {
  std::unique_ptr<GpuSkinner> s(new GpuSkinner());
  s->gl_ = std::make_unique<GlApi>();
  GlApi& g = *s->gl_;
#define GLCAVE_LOAD(type, name)                                    \
  g.name = reinterpret_cast<type>(load(#name));                    \
  if (!g.name) {                                                   \
    *error = "avatar: the GL has no " #name " (GL 3.3 is needed)"; \
    return nullptr;                                                \
  }
  GLCAVE_AVATAR_GL(GLCAVE_LOAD)
#undef GLCAVE_LOAD
  // Uniform room: GL_MAX_VERTEX_UNIFORM_COMPONENTS floats; 16 vec4 stay for the matrices.
  GLint comps = 0;
  g.glGetIntegerv(GL_MAX_VERTEX_UNIFORM_COMPONENTS, &comps);
  const int limit = std::min(256, (comps / 4 - 16) / 3);
  if (limit < 12) {
    *error = "avatar: the GL has room for " + std::to_string(limit) +
             " bones per palette, 12 are needed";
    return nullptr;
  }
  s->max_bones_ = max_bones > 0 ? std::min(max_bones, limit) : limit;
  if (!splitPalettes(mesh, s->max_bones_, &s->batches_, error)) return nullptr;
  s->vertex_main_ = kVertexMain;
  s->fragment_ = kFragment;
  for (Skinning m : {Skinning::Lbs, Skinning::Dqs}) {
    const int k = static_cast<int>(m);
    if (!s->build(m, false, s->vertex_main_, s->fragment_, &s->draw_[k], error)) return nullptr;
  }

  // One vertex buffer and one index buffer for every batch: uploaded once.
  std::vector<float> vbuf;
  std::vector<uint32_t> ibuf;
  for (const auto& b : s->batches_) {
    s->first_vertex_.push_back(static_cast<int>(vbuf.size() / kFloatsPerVertex));
    s->first_index_.push_back(static_cast<int>(ibuf.size()));
    for (const auto& v : b.vertices) {
      const float f[kFloatsPerVertex] = {v.position.x,
                                         v.position.y,
                                         v.position.z,
                                         v.normal.x,
                                         v.normal.y,
                                         v.normal.z,
                                         v.uv.x,
                                         v.uv.y,
                                         static_cast<float>(v.influences.bone[0]),
                                         static_cast<float>(v.influences.bone[1]),
                                         static_cast<float>(v.influences.bone[2]),
                                         static_cast<float>(v.influences.bone[3]),
                                         v.influences.weight[0],
                                         v.influences.weight[1],
                                         v.influences.weight[2],
                                         v.influences.weight[3]};
      vbuf.insert(vbuf.end(), f, f + kFloatsPerVertex);
    }
    ibuf.insert(ibuf.end(), b.indices.begin(), b.indices.end());
    s->diffuse_.push_back(mesh.parts[b.part].diffuse);
  }
  s->total_vertices_ = vbuf.size() / kFloatsPerVertex;
  // Colour maps, one per part that names one; a file that does not decode is a warning.
  std::vector<GLuint> part_texture(mesh.parts.size(), 0);
  for (size_t p = 0; p < mesh.parts.size(); ++p) {
    if (mesh.parts[p].texture.empty() && !mesh.parts[p].image) continue;
    TextureImage loaded;
    std::string why;
    if (!mesh.parts[p].image && !loadTexture(mesh.parts[p].texture, &loaded, &why)) {
      s->warnings_.push_back(why + "; drawing with the material's diffuse colour");
      continue;
    }
    const TextureImage& img = mesh.parts[p].image ? *mesh.parts[p].image : loaded;
    g.glGenTextures(1, &part_texture[p]);
    g.glBindTexture(GL_TEXTURE_2D, part_texture[p]);
    g.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    g.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, img.width, img.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                   img.rgba.data());
    g.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    g.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    g.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    g.glBindTexture(GL_TEXTURE_2D, 0);
    s->textures_.push_back(part_texture[p]);
  }
  for (const auto& b : s->batches_)
    s->batch_texture_.push_back(part_texture[static_cast<size_t>(b.part)]);
  GLint old_vao = 0;
  g.glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &old_vao);
  g.glGenVertexArrays(1, &s->vao_);
  g.glBindVertexArray(s->vao_);
  g.glGenBuffers(1, &s->vbo_);
  g.glBindBuffer(GL_ARRAY_BUFFER, s->vbo_);
  g.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vbuf.size() * sizeof(float)), vbuf.data(),
                 GL_STATIC_DRAW);
  const int sizes[5] = {3, 3, 2, 4, 4};
  size_t offset = 0;
  for (GLuint a = 0; a < 5; ++a) {
    g.glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float),
                            reinterpret_cast<const void*>(offset * sizeof(float)));
    g.glEnableVertexAttribArray(a);
    offset += static_cast<size_t>(sizes[a]);
  }
  g.glGenBuffers(1, &s->ibo_);
  g.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s->ibo_);
  g.glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(ibuf.size() * sizeof(uint32_t)),
                 ibuf.data(), GL_STATIC_DRAW);
  g.glBindVertexArray(static_cast<GLuint>(old_vao));
  s->lbs_.assign(static_cast<size_t>(mesh.bone_count), Mat3x4());
  s->dqs_.assign(static_cast<size_t>(mesh.bone_count), DualQuat());
  return s;
}

GpuSkinner::~GpuSkinner() {
  if (!gl_) return;
  GlApi& g = *gl_;
  for (auto* p : {&draw_[0], &draw_[1], &capture_[0], &capture_[1]})
    if (p->id) g.glDeleteProgram(p->id);
  if (vao_) g.glDeleteVertexArrays(1, &vao_);
  for (GLuint b : {vbo_, ibo_, tf_buffer_})
    if (b) g.glDeleteBuffers(1, &b);
  for (GLuint t : textures_) g.glDeleteTextures(1, &t);
}

bool GpuSkinner::build(Skinning mode, bool capture, const std::string& vertex_main,
                       const std::string& fragment, Program* out, std::string* error) {
  GlApi& g = *gl_;
  const char* label = capture ? "capture" : "draw";
  auto compile = [&](GLenum kind, const std::string& src, const char* what) -> GLuint {
    GLuint sh = g.glCreateShader(kind);
    const char* text = src.c_str();
    g.glShaderSource(sh, 1, &text, nullptr);
    g.glCompileShader(sh);
    GLint ok = 0;
    g.glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = "";
      g.glGetShaderInfoLog(sh, sizeof log, nullptr, log);
      *error = std::string("avatar: the ") + what + " shader (" + skinningName(mode) + ", " +
               label + ") does not compile: " + oneLine(log);
      g.glDeleteShader(sh);
      return 0;
    }
    return sh;
  };
  const GLuint vs = compile(GL_VERTEX_SHADER, prelude(mode, max_bones_) + vertex_main, "vertex");
  if (!vs) return false;
  GLuint fs = 0;
  if (!capture) {
    fs = compile(GL_FRAGMENT_SHADER, fragment, "fragment");
    if (!fs) {
      g.glDeleteShader(vs);
      return false;
    }
  }
  const GLuint p = g.glCreateProgram();
  g.glAttachShader(p, vs);
  if (fs) g.glAttachShader(p, fs);
  if (capture) {
    const char* varyings[2] = {"v_skinned", "v_skinnedNormal"};
    g.glTransformFeedbackVaryings(p, 2, varyings, GL_INTERLEAVED_ATTRIBS);
  }
  g.glLinkProgram(p);
  g.glDeleteShader(vs);
  if (fs) g.glDeleteShader(fs);
  GLint ok = 0;
  g.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = "";
    g.glGetProgramInfoLog(p, sizeof log, nullptr, log);
    *error = std::string("avatar: the ") + skinningName(mode) + " " + label +
             " program does not link: " + oneLine(log);
    g.glDeleteProgram(p);
    return false;
  }
  if (out->id) g.glDeleteProgram(out->id);
  out->id = p;
  out->clip = g.glGetUniformLocation(p, "u_clipFromWorld");
  out->world = g.glGetUniformLocation(p, "u_worldFromModel");
  out->eye = g.glGetUniformLocation(p, "u_eye");
  out->diffuse = g.glGetUniformLocation(p, "u_diffuse");
  out->bones = g.glGetUniformLocation(p, "u_bones");
  out->texture = g.glGetUniformLocation(p, "u_texture");
  out->has_texture = g.glGetUniformLocation(p, "u_hasTexture");
  return true;
}

bool GpuSkinner::setShader(const std::string& stage, const std::string& source,
                           std::string* error) {
  std::string vmain = vertex_main_, frag = fragment_;
  if (stage == "vertex") {
    vmain = source.empty() ? kVertexMain : source;
  } else if (stage == "fragment") {
    frag = source.empty() ? kFragment : source;
  } else {
    *error = "avatar: shader stage '" + stage + "' is not 'vertex' or 'fragment'";
    return false;
  }
  Program built[2];
  for (int k = 0; k < 2; ++k)
    if (!build(static_cast<Skinning>(k), false, vmain, frag, &built[k], error)) {
      if (k == 1) gl_->glDeleteProgram(built[0].id);
      return false;
    }
  for (int k = 0; k < 2; ++k) {
    gl_->glDeleteProgram(draw_[k].id);
    draw_[k] = built[k];
  }
  vertex_main_ = vmain;
  fragment_ = frag;
  return true;
}

void GpuSkinner::setPalette(const std::vector<Mat3x4>& bones) {
  const size_t n = std::min(bones.size(), lbs_.size());
  for (size_t i = 0; i < n; ++i) {
    lbs_[i] = bones[i];
    dqs_[i] = DualQuat::fromRigid(bones[i]);
  }
}

void GpuSkinner::uploadBatch(const Program& p, const PaletteBatch& b) {
  scratch_.clear();
  if (mode_ == Skinning::Dqs) {
    for (int bone : b.bones) {
      // The pivot test in the shader compares with the first influence; keep every real
      // part on one hemisphere (w >= 0) so neighbouring batches agree too.
      DualQuat q = dqs_[static_cast<size_t>(bone)];
      if (q.real.w < 0) q.real = -q.real, q.dual = -q.dual;
      scratch_.push_back(q.real);
      scratch_.push_back(q.dual);
    }
  } else {
    for (int bone : b.bones)
      for (const auto& r : lbs_[static_cast<size_t>(bone)].row) scratch_.push_back(r);
  }
  if (scratch_.empty()) return;  // a batch of vertices without influences (base.xmf)
  gl_->glUniform4fv(p.bones, static_cast<GLsizei>(scratch_.size()), glm::value_ptr(scratch_[0]));
  last_bytes_ += scratch_.size() * sizeof(glm::vec4);
}

void GpuSkinner::draw(const glm::mat4& clip_from_world, const glm::mat4& world_from_model,
                      const glm::vec3& eye) {
  GlApi& g = *gl_;
  GLint old_program = 0, old_vao = 0;
  g.glGetIntegerv(GL_CURRENT_PROGRAM, &old_program);
  g.glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &old_vao);
  const Program& p = draw_[static_cast<int>(mode_)];
  g.glUseProgram(p.id);
  g.glUniformMatrix4fv(p.clip, 1, GL_FALSE, glm::value_ptr(clip_from_world));
  g.glUniformMatrix4fv(p.world, 1, GL_FALSE, glm::value_ptr(world_from_model));
  if (p.eye >= 0) g.glUniform3fv(p.eye, 1, glm::value_ptr(eye));
  g.glEnable(GL_DEPTH_TEST);
  g.glBindVertexArray(vao_);
  last_bytes_ = 0;
  if (p.texture >= 0) g.glUniform1i(p.texture, 0);
  GLint old_texture = 0;
  if (!textures_.empty()) {
    g.glActiveTexture(GL_TEXTURE0);
    g.glGetIntegerv(GL_TEXTURE_BINDING_2D, &old_texture);
  }
  for (size_t i = 0; i < batches_.size(); ++i) {
    if (p.diffuse >= 0) g.glUniform4fv(p.diffuse, 1, glm::value_ptr(diffuse_[i]));
    if (p.has_texture >= 0) g.glUniform1i(p.has_texture, batch_texture_[i] ? 1 : 0);
    if (batch_texture_[i]) g.glBindTexture(GL_TEXTURE_2D, batch_texture_[i]);
    uploadBatch(p, batches_[i]);
    g.glDrawElementsBaseVertex(
        GL_TRIANGLES, static_cast<GLsizei>(batches_[i].indices.size()), GL_UNSIGNED_INT,
        reinterpret_cast<const void*>(static_cast<size_t>(first_index_[i]) * sizeof(uint32_t)),
        first_vertex_[i]);
  }
  if (!textures_.empty()) g.glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(old_texture));
  g.glBindVertexArray(static_cast<GLuint>(old_vao));
  g.glUseProgram(static_cast<GLuint>(old_program));
}

bool GpuSkinner::capture(std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals,
                         std::string* error) {
  GlApi& g = *gl_;
  // Built on first use: only tests and capture() need it, and transform feedback is not
  // streamed to the walls (the draw path never uses it).
  Program& p = capture_[static_cast<int>(mode_)];
  if (!p.id && !build(mode_, true, kVertexMain, "", &p, error)) return false;
  const size_t bytes = total_vertices_ * 6 * sizeof(float);
  if (!tf_buffer_) g.glGenBuffers(1, &tf_buffer_);
  g.glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, tf_buffer_);
  g.glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr,
                 GL_STREAM_READ);
  g.glUseProgram(p.id);
  const glm::mat4 one(1.0f);
  g.glUniformMatrix4fv(p.clip, 1, GL_FALSE, glm::value_ptr(one));
  g.glUniformMatrix4fv(p.world, 1, GL_FALSE, glm::value_ptr(one));
  g.glBindVertexArray(vao_);
  g.glEnable(GL_RASTERIZER_DISCARD);
  // Each batch's vertices once, as points.
  for (size_t i = 0; i < batches_.size(); ++i) {
    uploadBatch(p, batches_[i]);
    g.glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, tf_buffer_);
    g.glBeginTransformFeedback(GL_POINTS);
    g.glDrawArrays(GL_POINTS, first_vertex_[i], static_cast<GLsizei>(batches_[i].vertices.size()));
    g.glEndTransformFeedback();
    // glBindBufferBase restarts at offset 0: copy this batch's result out before the next.
    std::vector<float> out(batches_[i].vertices.size() * 6);
    g.glGetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0,
                         static_cast<GLsizeiptr>(out.size() * sizeof(float)), out.data());
    for (size_t v = 0; v < out.size(); v += 6) {
      positions->push_back({out[v], out[v + 1], out[v + 2]});
      if (normals) normals->push_back({out[v + 3], out[v + 4], out[v + 5]});
    }
  }
  g.glDisable(GL_RASTERIZER_DISCARD);
  g.glBindVertexArray(0);
  g.glUseProgram(0);
  if (positions->size() != total_vertices_) {
    *error = "avatar: transform feedback returned " + std::to_string(positions->size()) +
             " vertices, expected " + std::to_string(total_vertices_);
    return false;
  }
  return true;
}

}  // namespace glcave::avatar
