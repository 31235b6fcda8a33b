#include "vlfplugin/render_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "vlfplugin/directions.h"

namespace glcave::vlf {

#define VLF_GL_FUNCS(X)                                        \
  X(PFNGLGETSTRINGPROC, GetString)                             \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                         \
  X(PFNGLGETERRORPROC, GetError)                               \
  X(PFNGLGENTEXTURESPROC, GenTextures)                         \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                   \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                         \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                           \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                     \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                     \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                         \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                 \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)           \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                 \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)       \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)   \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)               \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)         \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)               \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)         \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                         \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                           \
  X(PFNGLREADPIXELSPROC, ReadPixels)                           \
  X(PFNGLVIEWPORTPROC, Viewport)                               \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                     \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv)                   \
  X(PFNGLCLEARBUFFERFIPROC, ClearBufferfi)                     \
  X(PFNGLENABLEPROC, Enable)                                   \
  X(PFNGLDISABLEPROC, Disable)                                 \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                             \
  X(PFNGLDEPTHMASKPROC, DepthMask)                             \
  X(PFNGLSTENCILFUNCPROC, StencilFunc)                         \
  X(PFNGLSTENCILOPPROC, StencilOp)                             \
  X(PFNGLSTENCILMASKPROC, StencilMask)                         \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                             \
  X(PFNGLCREATESHADERPROC, CreateShader)                       \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                       \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                     \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                         \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)               \
  X(PFNGLDELETESHADERPROC, DeleteShader)                       \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                     \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                     \
  X(PFNGLATTACHSHADERPROC, AttachShader)                       \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                         \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)             \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)           \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                             \
  X(PFNGLUNIFORM1IVPROC, Uniform1iv)                           \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                           \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                             \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                           \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)               \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)           \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                     \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                           \
  X(PFNGLBUFFERDATAPROC, BufferData)                           \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)         \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)       \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                           \
  X(PFNGLFINISHPROC, Finish)                                   \
  X(PFNGLISENABLEDPROC, IsEnabled)                             \
  X(PFNGLGETBOOLEANVPROC, GetBooleanv)                         \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)             \
  X(PFNGLUNIFORM2IPROC, Uniform2i)

namespace {

// The base face code of direction v as the shaders compute it (kLookup's faceCode): 0..7 the
// octant faces by the signs of v, 8..19 the others, by which of the scores is largest.
int faceCode(const glm::dvec3& v) {
  const double phi2 = (3.0 + std::sqrt(5.0)) / 2.0;
  const glm::dvec3 a = glm::abs(v);
  const int sx = v.x < 0.0, sy = v.y < 0.0, sz = v.z < 0.0;
  double best = (a.x + a.y + a.z) / std::sqrt(3.0);
  int code = sx + 2 * sy + 4 * sz;
  const double edge = 1.0 / std::sqrt(1.0 + phi2 * phi2);
  const double s1 = (a.x + phi2 * a.z) * edge, s2 = (phi2 * a.y + a.z) * edge,
               s3 = (phi2 * a.x + a.y) * edge;
  if (s1 > best) best = s1, code = 8 + sx + 2 * sz;
  if (s2 > best) best = s2, code = 12 + sy + 2 * sz;
  if (s3 > best) code = 16 + sx + 2 * sy;
  return code;
}

// Shared by the G-buffer and the plain diffuse pass: texel of the barycentrics exactly as
// TexelLayout::texelOf, and its place in the atlas.
const char* kCommon = R"(
uniform usampler2D triInfo;   // 2 texels per triangle: (atlas x, atlas y, T, flags), (tile rows)
uniform sampler2D atlas;      // RGB radiance Le + Kd E / pi per texel side
uvec4 triFetch(uint tri, uint k) {
  uint i = 2u * tri + k;
  return texelFetch(triInfo, ivec2(int(i % 2048u), int(i / 2048u)), 0);
}
void texelOf(uint T, vec2 b, out uint i, out uint j, out bool upper) {
  float x = max(b.x, 0.0) * float(T), y = max(b.y, 0.0) * float(T);
  i = min(uint(x), T - 1u);
  j = min(uint(y), T - 1u);
  if (i + j > T - 1u) { if (i > j) i = T - 1u - j; else j = T - 1u - i; }
  upper = (i + j < T - 1u) && (x - float(i)) + (y - float(j)) > 1.0;
}
uint localTexel(uint T, uint i, uint j, bool upper) {
  if (!upper) return j * T - (j * (j - 1u)) / 2u + i;
  return (T * (T + 1u)) / 2u + j * (T - 1u) - (j * (j - 1u)) / 2u + i;
}
vec3 atlasRadiance(uvec4 info, uint i, uint j, bool upper, uint side) {
  ivec2 p = ivec2(int(info.x + 2u * i + (upper ? 1u : 0u)), int(info.y + j + side * info.z));
  return texelFetch(atlas, p, 0).rgb;
}
)";

const char* kSceneVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec2 bary;
layout(location = 2) in uint tri;
uniform mat4 viewProjection;  // the name CAVE walls reproject (docs/gl-stream.md)
out vec3 worldPos;
out vec2 vBary;
flat out uint vTri;
invariant gl_Position;  // the depth pre-pass's depths are the shading pass's (GL_EQUAL)
void main() {
  worldPos = position;
  vBary = bary;
  vTri = tri;
  gl_Position = viewProjection * vec4(position, 1.0);
}
)";

const char* kGbufferFragment = R"(
in vec3 worldPos;
in vec2 vBary;
flat in uint vTri;
layout(location = 0) out vec4 radiance;
layout(location = 1) out vec4 position;
layout(location = 2) out uvec4 face;
void main() {
  uvec4 info = triFetch(vTri, 0u);
  uint side = gl_FrontFacing ? 0u : 1u;
  uint i, j; bool upper;
  texelOf(info.z, vBary, i, j, upper);
  radiance = vec4(atlasRadiance(info, i, j, upper, side), 1.0);
  position = vec4(worldPos, float(side));
  face = uvec4(vTri + 1u, localTexel(info.z, i, j, upper), side, 0u);
}
)";

const char* kDiffuseFragment = R"(
in vec3 worldPos;
in vec2 vBary;
flat in uint vTri;
layout(location = 0) out vec4 radiance;
void main() {
  uvec4 info = triFetch(vTri, 0u);
  uint i, j; bool upper;
  texelOf(info.z, vBary, i, j, upper);
  radiance = vec4(atlasRadiance(info, i, j, upper, gl_FrontFacing ? 0u : 1u), 1.0);
}
)";

// The depth pre-pass: the scene vertex shader's positions, no colour.
const char* kDepthFragment = R"(#version 330 core
void main() {}
)";

const char* kScreenVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// The view-dependent lookups take the eye from the camera matrix (the point viewProjection maps
// to x = y = w = 0), not from a uniform of its own, so that on a CAVE wall, where the slave
// replaces viewProjection by its eye's off-axis one (docs/cave-config.md), the view-dependent
// radiance (mirrors, glossy surfaces) is looked up from that eye too. One function for every
// shader that needs it, so that they all compute the same eye.
const char* kEye = R"(
vec3 eyeOf(mat4 m) {
  vec4 e = inverse(m) * vec4(0.0, 0.0, 1.0, 0.0);
  return e.xyz / e.w;
}
)";

// The non-diffuse triangles of the one-pass render (the default): the scene vertex shader plus,
// per triangle (flat), its normal, its two sides' tile rows and the eye.
const char* kTiledVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec2 bary;
layout(location = 2) in uint tri;
layout(location = 3) in vec3 normal;
layout(location = 4) in uvec2 rows;
layout(location = 5) in uvec3 atlasInfo;
uniform mat4 viewProjection;  // the name CAVE walls reproject (docs/gl-stream.md)
out vec3 worldPos;
out vec2 vBary;
flat out uint vTri;
flat out vec3 vNormal;
flat out uvec2 vRows;
flat out uvec3 vInfo;
flat out vec3 vEye;
invariant gl_Position;  // the depth pre-pass's depths are the shading pass's (GL_EQUAL)
void main() {
  worldPos = position;
  vBary = bary;
  vTri = tri;
  vNormal = normal;
  vRows = rows;
  vInfo = atlasInfo;
  vEye = eyeOf(viewProjection);
  gl_Position = viewProjection * vec4(position, 1.0);
}
)";

const char* kLookupVertex = R"(
uniform mat4 viewProjection;
flat out vec3 vEye;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
  vEye = eyeOf(viewProjection);
}
)";

// The spherical triangle of the direction set around the view direction, as
// DirectionSet::lookup (base face, gnomonic cell, side of its diagonal), and the blend weights
// of its three PSFs renormalised over the corners above the side's horizon, as blendSlots.
// Everything from arithmetic except one fetch (the three PSF indices) and one base-face matrix:
// - the base face is the one with the nearest centre. The icosahedron's vertices are (0, ±1, ±φ)
//   and their cyclic permutations, so its face centres point along (±1, ±1, ±1) (8 faces) and
//   (±1, 0, ±φ²), (0, ±φ², ±1), (±φ², ±1, 0) (12): the nearest is the best of four scores of
//   |v| and the signs of v (faceCode), and the base-face matrices and the triangle table are
//   uploaded in face-code order, so the code indexes them directly;
// - the directions are the normalised grid points g = B (f - i - j, i, j) of the base face B, so
//   the spherical barycentrics of v are the flat ones in the grid cell times |g| of each corner
//   (renormalised), and a corner counts where it is above the horizon: both per (PSF, surface
//   side), in the tile texels' alpha (kTileBlend).
const char* kLookup = R"(
uniform usampler2D triCorners;  // (psf0, psf1, psf2, reversed bits) per spherical triangle
uniform mat3 baseInverse[20];  // by face code
uniform int frequency;
const float kPhi2 = 2.6180339887498949;     // φ²
const float kOctant = 0.57735026918962576;  // 1 / |(1, 1, 1)|
const float kEdge = 0.35682208977308993;    // 1 / |(1, 0, φ²)|
const float kGram = 0.44721359549995794;    // cos of the angle between adjacent vertices, 1/√5
int faceCode(vec3 v) {
  vec3 a = abs(v);
  int sx = v.x < 0.0 ? 1 : 0, sy = v.y < 0.0 ? 1 : 0, sz = v.z < 0.0 ? 1 : 0;
  float best = (a.x + a.y + a.z) * kOctant;
  int code = sx + 2 * sy + 4 * sz;
  float s1 = (a.x + kPhi2 * a.z) * kEdge, s2 = (kPhi2 * a.y + a.z) * kEdge,
        s3 = (kPhi2 * a.x + a.y) * kEdge;
  if (s1 > best) { best = s1; code = 8 + sx + 2 * sz; }
  if (s2 > best) { best = s2; code = 12 + sy + 2 * sz; }
  if (s3 > best) code = 16 + sx + 2 * sy;
  return code;
}
// kᵀ G x for the integer corner weights k.
float gram(vec3 k, vec3 x) { return dot(k, (1.0 - kGram) * x + kGram * (x.x + x.y + x.z)); }
// v: direction towards the eye (any length > 0: the face code and the gnomonic cell do not
// depend on it). corners: the spherical triangle's three PSFs and, in .w,
// which corners are the PSF direction reversed; lambda: v's flat barycentrics in the gnomonic
// grid cell, which times each corner's |g| (from the tile texel's alpha, tileBlend) are its
// spherical barycentrics.
void lookupView(vec3 v, out uvec4 corners, out vec3 lambda) {
  int face = faceCode(v);
  vec3 wb = baseInverse[face] * v;
  wb /= (wb.x + wb.y + wb.z);
  int f = frequency;
  int ci = clamp(int(floor(wb.y * float(f))), 0, f - 1);
  int cj = clamp(int(floor(wb.z * float(f))), 0, f - 1);
  // Great circles are straight lines in the gnomonic projection, so the spherical triangles of
  // the face are exactly its flat grid triangles: the cell and the side of its diagonal name the
  // triangle (the CPU also tries the neighbours against rounding; here a point within rounding of
  // an edge may take the neighbour, whose third weight is then ~0 either way).
  if (ci + cj > f - 1) { if (ci > cj) ci = f - 1 - cj; else cj = f - 1 - ci; }
  float fx = wb.y * float(f) - float(ci), fy = wb.z * float(f) - float(cj);
  int tri = face * f * f + cj * (2 * f - cj) + 2 * ci;
  // Corners in DirectionSet's order: lower (i, j), (i + 1, j), (i, j + 1); upper (i + 1, j),
  // (i + 1, j + 1), (i, j + 1); flat barycentrics in the cell.
  if (ci + cj < f - 1 && fx + fy > 1.0) {
    tri += 1;
    lambda = vec3(1.0 - fy, fx + fy - 1.0, 1.0 - fx);
  } else {
    lambda = vec3(1.0 - fx - fy, fx, fy);
  }
  lambda = max(lambda, vec3(0.0));
  uint t = uint(tri);
  corners = texelFetch(triCorners, ivec2(int(t % 1024u), int(t / 1024u)), 0);
}
)";

// The blend of the three PSFs' radiance in tile row `row` (the hit's texel on its side). A tile
// texel holds that texel side's whole radiance leaving along the PSF: its diffuse part (the
// atlas texel's) plus its directional part, so the blend, whose weights sum to 1, is the
// pixel's radiance without an atlas fetch. Its alpha is the PSF direction's |g| (the grid point's
// length before normalising: the factor from flat to spherical barycentrics), signed by the side
// of the row's surface the PSF direction d lies on (+: d above the horizon, -: -d above, 0: on
// it), so a corner's weight is lambda x |g| where the corner (d, or -d where reversed) is above
// the horizon and 0 below, and the weights are renormalised over the corners above it, as
// blendSlots. wsum 0: no corner above the horizon, and the caller takes the atlas texel alone.
const char* kTileBlend = R"(
uniform sampler2D tiles;    // rows of psfCount RGBA, 4096 texels per texture row
uniform uint psfCount;
vec3 tileBlend(uint row, uvec4 corners, vec3 lambda, out float wsum) {
  vec3 sum = vec3(0.0);
  wsum = 0.0;
  for (int c = 0; c < 3; ++c) {
    uint idx = row * psfCount + corners[c];
    vec4 r = texelFetch(tiles, ivec2(int(idx % 4096u), int(idx / 4096u)), 0);
    float w = lambda[c] * max(((corners.w >> uint(c)) & 1u) != 0u ? -r.a : r.a, 0.0);
    sum += w * r.rgb;
    wsum += w;
  }
  return wsum > 0.0 ? sum / wsum : vec3(0.0);
}
)";

// The one-pass render's non-diffuse triangles (the default): the G-buffer's outputs, with the
// blended tile radiance added to the diffuse part in the shader.
const char* kTiledFragment = R"(
in vec3 worldPos;
in vec2 vBary;
flat in uint vTri;
flat in vec3 vNormal;
flat in uvec2 vRows;
flat in uvec3 vInfo;  // the triangle's atlas x, y and T (triInfo's first texel, as attributes)
flat in vec3 vEye;
layout(location = 0) out vec4 radiance;
layout(location = 1) out vec4 position;
layout(location = 2) out uvec4 face;
void main() {
  uint side = gl_FrontFacing ? 0u : 1u;
  uint i, j; bool upper;
  texelOf(vInfo.z, vBary, i, j, upper);
  uint local = localTexel(vInfo.z, i, j, upper);
  uint row = side == 0u ? vRows.x : vRows.y;
  vec3 L = vec3(0.0);
  float wsum = 0.0;
  if (row != 0xFFFFFFFFu) {
    uvec4 corners;
    vec3 lambda;
    lookupView(vEye - worldPos, corners, lambda);
    L = tileBlend(row + local, corners, lambda, wsum);
  }
  if (wsum == 0.0) L = atlasRadiance(uvec4(vInfo, 0u), i, j, upper, side);
  radiance = vec4(L, 1.0);
  position = vec4(worldPos, float(side));
  face = uvec4(vTri + 1u, local, side, 0u);
}
)";

// The paper's separate passes (--separate-passes), after the G-buffer pass. Direction pass, on
// the stencilled pixels: the view direction from the G-buffer's world position, the three PSFs and
// their weights into two targets.
const char* kDirectionFragment = R"(
uniform sampler2D gPosition;
flat in vec3 vEye;
layout(location = 0) out uvec4 psfs;
layout(location = 1) out vec4 weights;
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec3 p = texelFetch(gPosition, px, 0).xyz;
  uvec4 corners;
  vec3 lambda;
  lookupView(vEye - p, corners, lambda);
  psfs = corners;
  weights = vec4(lambda, 0.0);
}
)";

// Final pass of the separate passes, on the stencilled pixels: each PSF's radiance for the hit's
// texel from the radiance tiles (which hold the diffuse part too), blended with the direction
// pass's weights, replacing the G-buffer's diffuse part.
const char* kFinalFragment = R"(
uniform usampler2D gFace;
uniform usampler2D dPsf;
uniform sampler2D dWeight;
layout(location = 0) out vec4 radiance;
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  uvec4 face = texelFetch(gFace, px, 0);
  uvec4 info = triFetch(face.x - 1u, 1u);
  uint row = face.z == 0u ? info.x : info.y;
  if (row == 0xFFFFFFFFu) discard;
  float wsum;
  vec3 L = tileBlend(row + face.y, texelFetch(dPsf, px, 0), texelFetch(dWeight, px, 0).xyz, wsum);
  if (wsum == 0.0) discard;  // no corner above the horizon: the G-buffer's diffuse part stays
  radiance = vec4(L, 1.0);
}
)";

// Into the host's frame (GlVlfRenderer::draw): the G-buffer's radiance, sRGB-encoded as
// writeSrgbPng does, with the depth of its world position, on the pixels a surface covers.
// The composite pass addresses the G-buffer by where the fragment is in the viewport (0..1),
// not by gl_FragCoord: on a CAVE wall the same pass runs at the wall's viewport (an eye's half,
// another size), and must still read the whole G-buffer.
const char* kCompositeVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  uv = p;
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";
const char* kCompositeFragment = R"(#version 330 core
uniform sampler2D gRadiance;
uniform sampler2D gPosition;
uniform usampler2D gFace;
uniform mat4 viewProjection;
in vec2 uv;
layout(location = 0) out vec4 color;
float srgb(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
void main() {
  ivec2 size = textureSize(gFace, 0);
  ivec2 p = clamp(ivec2(uv * vec2(size)), ivec2(0), size - 1);
  if (texelFetch(gFace, p, 0).x == 0u) discard;
  vec4 c = viewProjection * vec4(texelFetch(gPosition, p, 0).xyz, 1.0);
  gl_FragDepth = clamp(0.5 * c.z / c.w + 0.5, 0.0, 1.0);
  vec3 r = texelFetch(gRadiance, p, 0).rgb;
  color = vec4(srgb(r.r), srgb(r.g), srgb(r.b), 1.0);
}
)";

constexpr int kDataWidth = 2048;  // triInfo texels per row
constexpr int kTileWidth = 4096;  // radiance tile texels per row

}  // namespace

struct GlVlfRenderer::Impl {
#define VLF_DECLARE(type, name) type name = nullptr;
  VLF_GL_FUNCS(VLF_DECLARE)
#undef VLF_DECLARE
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLContext ctx = EGL_NO_CONTEXT;
  bool terminate = true;  // false inside a process that already uses EGL (the host's plugin)
  // The context current on this thread when a call began, restored when it ends (a plugin
  // must leave the host's context current).
  struct Saved {
    EGLDisplay dpy;
    EGLSurface draw, read;
    EGLContext ctx;
  };
  Saved save() const {
    return {eglGetCurrentDisplay(), eglGetCurrentSurface(EGL_DRAW), eglGetCurrentSurface(EGL_READ),
            eglGetCurrentContext()};
  }
  void restore(const Saved& s) const {
    if (s.ctx != EGL_NO_CONTEXT && s.ctx != ctx) eglMakeCurrent(s.dpy, s.draw, s.read, s.ctx);
  }
  // Occlusion queries for setCountTiledPixels (own context only; loaded apart, so that a host
  // loader without them still draws).
  PFNGLGENQUERIESPROC GenQueries = nullptr;
  PFNGLBEGINQUERYPROC BeginQuery = nullptr;
  PFNGLENDQUERYPROC EndQuery = nullptr;
  PFNGLGETQUERYOBJECTUI64VPROC GetQueryObjectui64v = nullptr;
  GLuint query = 0;
  bool countTiled = false;
  bool passTimes = false;  // GlVlfRenderer::setPassTimes
  double passCpu[3] = {0, 0, 0};
  static double cpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
  uint64_t tiledPixels = 0;
  void beginCount() {
    if (countTiled && BeginQuery) {
      if (!query) GenQueries(1, &query);
      BeginQuery(GL_SAMPLES_PASSED, query);
    }
  }
  void endCount() {
    if (countTiled && BeginQuery) {
      EndQuery(GL_SAMPLES_PASSED);
      GLuint64 n = 0;
      GetQueryObjectui64v(query, GL_QUERY_RESULT, &n);
      tiledPixels = n;
    }
  }
  GLuint gbufferProgram = 0, diffuseProgram = 0, directionProgram = 0, finalProgram = 0,
         tiledProgram = 0, compositeProgram = 0, depthProgram = 0;
  bool depthPrepass = true;  // GlVlfRenderer::setDepthPrepass
  // Drawing into a context that is not ours (the host's): createInCurrentContext.
  bool hostContext = false;
  void (*cameraMatrices)(const float*, const float*) = nullptr;  // glcaveCameraMatrices
  static constexpr int kUnits = 12;  // texture units the passes bind (0..10)
  // The host's GL state that the upload and draw change, put back as found.
  struct HostState {
    GLint program, vao, arrayBuffer, activeTexture, drawFbo, readFbo, renderbuffer;
    GLint viewport[4], textures[kUnits];
    GLboolean depthTest, stencilTest, blend, cull, scissor, depthMask;
    GLint depthFunc, stencilFunc, stencilRef, stencilValueMask, stencilWriteMask, stencilFail,
        stencilZFail, stencilZPass, srcRgb, dstRgb, srcAlpha, dstAlpha;
  };
  HostState saveState() {
    HostState h{};
    GetIntegerv(GL_CURRENT_PROGRAM, &h.program);
    GetIntegerv(GL_VERTEX_ARRAY_BINDING, &h.vao);
    GetIntegerv(GL_ARRAY_BUFFER_BINDING, &h.arrayBuffer);
    GetIntegerv(GL_ACTIVE_TEXTURE, &h.activeTexture);
    GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &h.drawFbo);
    GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &h.readFbo);
    GetIntegerv(GL_RENDERBUFFER_BINDING, &h.renderbuffer);
    GetIntegerv(GL_VIEWPORT, h.viewport);
    for (int u = 0; u < kUnits; ++u) {
      ActiveTexture(GLenum(GL_TEXTURE0 + u));
      GetIntegerv(GL_TEXTURE_BINDING_2D, &h.textures[u]);
    }
    ActiveTexture(GLenum(h.activeTexture));
    h.depthTest = IsEnabled(GL_DEPTH_TEST);
    h.stencilTest = IsEnabled(GL_STENCIL_TEST);
    h.blend = IsEnabled(GL_BLEND);
    h.cull = IsEnabled(GL_CULL_FACE);
    h.scissor = IsEnabled(GL_SCISSOR_TEST);
    GetBooleanv(GL_DEPTH_WRITEMASK, &h.depthMask);
    GetIntegerv(GL_DEPTH_FUNC, &h.depthFunc);
    GetIntegerv(GL_STENCIL_FUNC, &h.stencilFunc);
    GetIntegerv(GL_STENCIL_REF, &h.stencilRef);
    GetIntegerv(GL_STENCIL_VALUE_MASK, &h.stencilValueMask);
    GetIntegerv(GL_STENCIL_WRITEMASK, &h.stencilWriteMask);
    GetIntegerv(GL_STENCIL_FAIL, &h.stencilFail);
    GetIntegerv(GL_STENCIL_PASS_DEPTH_FAIL, &h.stencilZFail);
    GetIntegerv(GL_STENCIL_PASS_DEPTH_PASS, &h.stencilZPass);
    GetIntegerv(GL_BLEND_SRC_RGB, &h.srcRgb);
    GetIntegerv(GL_BLEND_DST_RGB, &h.dstRgb);
    GetIntegerv(GL_BLEND_SRC_ALPHA, &h.srcAlpha);
    GetIntegerv(GL_BLEND_DST_ALPHA, &h.dstAlpha);
    return h;
  }
  void enable(GLenum cap, GLboolean on) {
    on ? Enable(cap) : Disable(cap);
  }
  void restoreState(const HostState& h) {
    UseProgram(GLuint(h.program));
    BindVertexArray(GLuint(h.vao));
    BindBuffer(GL_ARRAY_BUFFER, GLuint(h.arrayBuffer));
    BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(h.drawFbo));
    BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(h.readFbo));
    BindRenderbuffer(GL_RENDERBUFFER, GLuint(h.renderbuffer));
    Viewport(h.viewport[0], h.viewport[1], h.viewport[2], h.viewport[3]);
    for (int u = 0; u < kUnits; ++u) {
      ActiveTexture(GLenum(GL_TEXTURE0 + u));
      BindTexture(GL_TEXTURE_2D, GLuint(h.textures[u]));
    }
    ActiveTexture(GLenum(h.activeTexture));
    enable(GL_DEPTH_TEST, h.depthTest);
    enable(GL_STENCIL_TEST, h.stencilTest);
    enable(GL_BLEND, h.blend);
    enable(GL_CULL_FACE, h.cull);
    enable(GL_SCISSOR_TEST, h.scissor);
    DepthMask(h.depthMask);
    DepthFunc(GLenum(h.depthFunc));
    StencilFunc(GLenum(h.stencilFunc), h.stencilRef, GLuint(h.stencilValueMask));
    StencilMask(GLuint(h.stencilWriteMask));
    StencilOp(GLenum(h.stencilFail), GLenum(h.stencilZFail), GLenum(h.stencilZPass));
    BlendFuncSeparate(GLenum(h.srcRgb), GLenum(h.dstRgb), GLenum(h.srcAlpha), GLenum(h.dstAlpha));
  }
  // In the host's context the objects are ours to delete (our own context takes them along).
  void deleteObjects() {
    const GLuint programs[] = {gbufferProgram, diffuseProgram,   directionProgram, finalProgram,
                               tiledProgram,   compositeProgram, depthProgram};
    for (GLuint p : programs)
      if (p) DeleteProgram(p);
    const GLuint vaos[] = {vao, emptyVao};
    DeleteVertexArrays(2, vaos);
    DeleteBuffers(1, &vbo);
    const GLuint ts[] = {texAtlas,      texTriInfo,  texTriNormal, texTiles,
                         texTriCorners, texRadiance, texPosition,  texFace,
                         texPsf,        texWeight,   texOut};
    DeleteTextures(GLsizei(sizeof ts / sizeof ts[0]), ts);
    const GLuint fbos[] = {fbo, dirFbo, outFbo};
    DeleteFramebuffers(3, fbos);
    DeleteRenderbuffers(1, &depthStencil);
  }
  GLuint vao = 0, vbo = 0, emptyVao = 0;
  GLuint texAtlas = 0, texTriInfo = 0, texTriNormal = 0, texTiles = 0, texTriCorners = 0;
  GLint diffuseFirst = 0, diffuseCount = 0, ndFirst = 0, ndCount = 0;
  // Framebuffers (recreated on size change).
  int fbW = 0, fbH = 0;
  GLuint fbo = 0, dirFbo = 0, outFbo = 0, texOut = 0, texRadiance = 0, texPosition = 0, texFace = 0,
         texPsf = 0, texWeight = 0, depthStencil = 0;
  uint32_t psfCount = 0;
  int frequency = 1;
  std::vector<glm::mat3> baseInverse;
  glm::vec3 lo{0}, hi{0};
  std::vector<glm::dvec3> corners3;  // triangle corners, for the near plane

  ~Impl() {
    if (hostContext) {
      if (Uniform2i) deleteObjects();  // the last entry point loaded: all were
      return;
    }
    const Saved before = save();
    if (ctx != EGL_NO_CONTEXT) {
      if (before.ctx == ctx) eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(dpy, ctx);
    }
    if (dpy != EGL_NO_DISPLAY && terminate) eglTerminate(dpy);
  }

  GLuint compile(GLenum type, const std::string& src, std::string* error) {
    GLuint s = CreateShader(type);
    const char* p = src.c_str();
    ShaderSource(s, 1, &p, nullptr);
    CompileShader(s);
    GLint ok = 0;
    GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      GetShaderInfoLog(s, sizeof log, nullptr, log);
      for (char* c = log; *c; ++c)
        if (*c == '\n') *c = ' ';
      *error = std::string("GLSL compile failed: ") + log;
      return 0;
    }
    return s;
  }
  GLuint program(const std::string& vs, const std::string& fs, std::string* error) {
    GLuint v = compile(GL_VERTEX_SHADER, vs, error);
    if (!v) return 0;
    GLuint f = compile(GL_FRAGMENT_SHADER, fs, error);
    if (!f) return 0;
    GLuint p = CreateProgram();
    AttachShader(p, v);
    AttachShader(p, f);
    LinkProgram(p);
    DeleteShader(v);
    DeleteShader(f);
    GLint ok = 0;
    GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      GetProgramInfoLog(p, sizeof log, nullptr, log);
      *error = std::string("GLSL link failed: ") + log;
      return 0;
    }
    return p;
  }
  GLuint texture(GLint internal, int w, int h, GLenum format, GLenum type, const void* data) {
    GLuint t = 0;
    GenTextures(1, &t);
    BindTexture(GL_TEXTURE_2D, t);
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    TexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, data);
    return t;
  }
  void bindTex(GLuint prog, const char* name, int unit, GLuint tex) {
    ActiveTexture(GL_TEXTURE0 + unit);
    BindTexture(GL_TEXTURE_2D, tex);
    Uniform1i(GetUniformLocation(prog, name), unit);
  }
  bool framebuffers(int w, int h, GpuMemory* mem, std::string* error) {
    if (w == fbW && h == fbH) return true;
    if (fbo) {
      DeleteFramebuffers(1, &fbo);
      DeleteFramebuffers(1, &dirFbo);
      DeleteFramebuffers(1, &outFbo);
      GLuint ts[] = {texRadiance, texPosition, texFace, texPsf, texWeight, texOut};
      DeleteTextures(6, ts);
      DeleteRenderbuffers(1, &depthStencil);
    }
    texRadiance = texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
    texPosition = texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
    texFace = texture(GL_RGBA32UI, w, h, GL_RGBA_INTEGER, GL_UNSIGNED_INT, nullptr);
    texPsf = texture(GL_RGBA32UI, w, h, GL_RGBA_INTEGER, GL_UNSIGNED_INT, nullptr);
    texWeight = texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
    texOut = texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
    GenRenderbuffers(1, &depthStencil);
    BindRenderbuffer(GL_RENDERBUFFER, depthStencil);
    RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH32F_STENCIL8, w, h);
    GenFramebuffers(1, &fbo);
    BindFramebuffer(GL_FRAMEBUFFER, fbo);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texRadiance, 0);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, texPosition, 0);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, texFace, 0);
    FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            depthStencil);
    if (CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "G-buffer framebuffer incomplete";
      return false;
    }
    GenFramebuffers(1, &dirFbo);
    BindFramebuffer(GL_FRAMEBUFFER, dirFbo);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texPsf, 0);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, texWeight, 0);
    FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            depthStencil);
    if (CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "direction framebuffer incomplete";
      return false;
    }
    GenFramebuffers(1, &outFbo);
    BindFramebuffer(GL_FRAMEBUFFER, outFbo);
    FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texOut, 0);
    if (CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "output framebuffer incomplete";
      return false;
    }
    fbW = w;
    fbH = h;
    mem->framebuffers = uint64_t(w) * uint64_t(h) * (16 * 6 + 4);
    return true;
  }
  // All passes of one frame into the G-buffer (fbo), at (0, 0, cam.width, cam.height). With
  // `gbuffer` (draw(): the composite reads them) the world position and face targets are written
  // too; render() reads the radiance target only.
  void passes(const glm::mat4& clip, const Camera& cam, bool diffuseOnly, bool separate,
              bool gbuffer) {
    Impl& g = *this;
    if (separate && !diffuseOnly) gbuffer = true;  // the direction pass reads them
    g.BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    g.Viewport(0, 0, cam.width, cam.height);
    const GLenum all[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    const bool targets3 = gbuffer && !diffuseOnly;
    g.DrawBuffers(targets3 ? 3 : 1, all);
    const float zero[4] = {0, 0, 0, 0};
    const GLuint zeroU[4] = {0, 0, 0, 0};
    g.ClearBufferfv(GL_COLOR, 0, zero);
    if (targets3) {
      g.ClearBufferfv(GL_COLOR, 1, zero);
      g.ClearBufferuiv(GL_COLOR, 2, zeroU);
    }
    // Clears obey the write masks, which the direction pass of the previous frame left off.
    g.DepthMask(GL_TRUE);
    g.StencilMask(0xFF);
    g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LESS);
    g.DepthMask(GL_TRUE);
    g.Disable(GL_BLEND);
    g.BindVertexArray(g.vao);
    auto useScene = [&](GLuint prog) {
      g.UseProgram(prog);
      g.UniformMatrix4fv(g.GetUniformLocation(prog, "viewProjection"), 1, GL_FALSE,
                         glm::value_ptr(clip));
      g.bindTex(prog, "triInfo", 0, g.texTriInfo);
      g.bindTex(prog, "atlas", 1, g.texAtlas);
    };
    auto lookupUniforms = [&](GLuint lp, int unit) {
      g.bindTex(lp, "triCorners", unit, g.texTriCorners);
      g.UniformMatrix3fv(g.GetUniformLocation(lp, "baseInverse"), 20, GL_FALSE,
                         glm::value_ptr(g.baseInverse[0]));
      g.Uniform1i(g.GetUniformLocation(lp, "frequency"), g.frequency);
      g.UniformMatrix4fv(g.GetUniformLocation(lp, "viewProjection"), 1, GL_FALSE,
                         glm::value_ptr(clip));
    };
    auto tileUniforms = [&](GLuint tp, int unit) {
      g.bindTex(tp, "tiles", unit, g.texTiles);
      g.Uniform1ui(g.GetUniformLocation(tp, "psfCount"), g.psfCount);
    };
    g.Disable(GL_STENCIL_TEST);
    if (diffuseOnly) {
      useScene(g.diffuseProgram);
      g.DrawArrays(GL_TRIANGLES, 0, g.diffuseCount + g.ndCount);
      return;
    }
    // setPassTimes: each pass ended by a glFinish, its CPU time into passCpu (the one-pass
    // render's three passes; the separate passes' stages into the same slots in order).
    int passIndex = 0;
    double last = cpuSeconds();
    auto mark = [&] {
      if (!passTimes) return;
      g.Finish();
      const double now = cpuSeconds();
      if (passIndex < 3) passCpu[passIndex] = now - last;
      ++passIndex;
      last = now;
    };
    if (!separate) {
      // One pass (the default): the diffuse triangles as the plain diffuse render (plus the
      // G-buffer targets for draw()), then the triangles with a radiance tile, which look up the
      // view direction and blend the tiles in the same shader. Without the pre-pass they are
      // drawn after the diffuse ones so that their hidden parts fail the depth test before their
      // shader runs (hidden diffuse fragments are still shaded, in the order drawn).
      if (g.depthPrepass) {
        // Depth pre-pass: every triangle's depth, no colour; then the shading passes keep only
        // the fragments at that depth (GL_EQUAL on the same invariant positions), so each pixel
        // runs one fragment shader whatever the viewpoint's overdraw (docs/vlf.md).
        useScene(g.depthProgram);
        const GLenum none = GL_NONE;
        g.DrawBuffers(1, &none);
        g.DrawArrays(GL_TRIANGLES, 0, g.diffuseCount + g.ndCount);
        g.DrawBuffers(gbuffer ? 3 : 1, all);
        g.DepthFunc(GL_EQUAL);
        g.DepthMask(GL_FALSE);
        mark();  // depth pre-pass
      } else {
        passIndex = 1;
      }
      useScene(gbuffer ? g.gbufferProgram : g.diffuseProgram);
      if (g.diffuseCount) g.DrawArrays(GL_TRIANGLES, g.diffuseFirst, g.diffuseCount);
      mark();  // diffuse triangles
      if (g.ndCount) {
        useScene(g.tiledProgram);
        lookupUniforms(g.tiledProgram, 2);
        tileUniforms(g.tiledProgram, 3);
        g.beginCount();
        g.DrawArrays(GL_TRIANGLES, g.ndFirst, g.ndCount);
        g.endCount();
        mark();  // tiled triangles
      }
      g.DepthFunc(GL_LESS);
      g.DepthMask(GL_TRUE);
      return;
    }
    // The paper's passes. G-buffer, stencil 1 where the visible surface has a radiance tile.
    useScene(g.gbufferProgram);
    g.Enable(GL_STENCIL_TEST);
    g.StencilMask(0xFF);
    g.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    g.StencilFunc(GL_ALWAYS, 0, 0xFF);
    if (g.diffuseCount) g.DrawArrays(GL_TRIANGLES, g.diffuseFirst, g.diffuseCount);
    g.StencilFunc(GL_ALWAYS, 1, 0xFF);
    if (g.ndCount) g.DrawArrays(GL_TRIANGLES, g.ndFirst, g.ndCount);
    mark();  // gbuffer
    if (g.ndCount) {
      g.Disable(GL_DEPTH_TEST);
      g.DepthMask(GL_FALSE);
      g.StencilMask(0);
      g.StencilFunc(GL_EQUAL, 1, 0xFF);
      g.BindVertexArray(g.emptyVao);
      // Direction pass on the stencilled pixels: PSF indices and weights into two targets.
      g.BindFramebuffer(GL_FRAMEBUFFER, g.dirFbo);
      g.DrawBuffers(2, all);
      const GLuint dp = g.directionProgram;
      g.UseProgram(dp);
      g.bindTex(dp, "gPosition", 0, g.texPosition);
      lookupUniforms(dp, 3);
      g.beginCount();
      g.DrawArrays(GL_TRIANGLES, 0, 3);
      g.endCount();
      mark();  // direction
      // Final pass on the stencilled pixels: the blended tile radiance (diffuse and directional
      // parts, kTileBlend) replaces the diffuse part in the G-buffer's radiance target (which it
      // does not read).
      const GLuint fp = g.finalProgram;
      g.BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
      g.DrawBuffers(1, all);
      g.UseProgram(fp);
      g.bindTex(fp, "triInfo", 0, g.texTriInfo);
      g.bindTex(fp, "gFace", 2, g.texFace);
      g.bindTex(fp, "dPsf", 3, g.texPsf);
      g.bindTex(fp, "dWeight", 4, g.texWeight);
      tileUniforms(fp, 7);
      g.DrawArrays(GL_TRIANGLES, 0, 3);
      mark();  // final
    }
    g.Disable(GL_STENCIL_TEST);
  }
};

GlVlfRenderer::GlVlfRenderer() : impl_(std::make_unique<Impl>()) {}
GlVlfRenderer::~GlVlfRenderer() = default;

std::unique_ptr<GlVlfRenderer> GlVlfRenderer::create(const VlfData& d, std::string* error) {
  std::unique_ptr<GlVlfRenderer> r(new GlVlfRenderer());
  Impl& g = *r->impl_;
  auto fail = [&](const std::string& why) -> std::unique_ptr<GlVlfRenderer> {
    *error = why;
    return nullptr;
  };
  const Impl::Saved before = g.save();
  g.terminate = before.ctx == EGL_NO_CONTEXT;
  struct Restore {
    const Impl& g;
    Impl::Saved s;
    ~Restore() { g.restore(s); }
  } restoreOnExit{g, before};
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) return fail("egl: eglGetPlatformDisplayEXT missing");
  g.dpy = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (g.dpy == EGL_NO_DISPLAY || !eglInitialize(g.dpy, &major, &minor)) {
    g.dpy = EGL_NO_DISPLAY;
    return fail("egl: the surfaceless platform does not initialise (Mesa EGL needed)");
  }
  if (!eglBindAPI(EGL_OPENGL_API)) return fail("egl: eglBindAPI(EGL_OPENGL_API) failed");
  const EGLint cfgAttribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(g.dpy, cfgAttribs, &cfg, 1, &n) || n < 1)
    return fail("egl: no desktop-GL config");
  const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                               3,
                               EGL_CONTEXT_MINOR_VERSION,
                               3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  g.ctx = eglCreateContext(g.dpy, cfg, EGL_NO_CONTEXT, ctxAttribs);
  if (g.ctx == EGL_NO_CONTEXT) return fail("egl: no OpenGL 3.3 core context");
  if (!eglMakeCurrent(g.dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, g.ctx))
    return fail("egl: eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context)");
#define VLF_LOAD(type, name)                                      \
  g.name = reinterpret_cast<type>(eglGetProcAddress("gl" #name)); \
  if (!g.name) return fail("gl: entry point gl" #name " missing");
  VLF_GL_FUNCS(VLF_LOAD)
#undef VLF_LOAD
  g.GenQueries = reinterpret_cast<PFNGLGENQUERIESPROC>(eglGetProcAddress("glGenQueries"));
  g.BeginQuery = reinterpret_cast<PFNGLBEGINQUERYPROC>(eglGetProcAddress("glBeginQuery"));
  g.EndQuery = reinterpret_cast<PFNGLENDQUERYPROC>(eglGetProcAddress("glEndQuery"));
  g.GetQueryObjectui64v =
      reinterpret_cast<PFNGLGETQUERYOBJECTUI64VPROC>(eglGetProcAddress("glGetQueryObjectui64v"));
  if (!g.GenQueries || !g.EndQuery || !g.GetQueryObjectui64v) g.BeginQuery = nullptr;
  if (!upload(*r, d, error)) return nullptr;
  return r;
}

// Compiles the programs and uploads the VLF into the context current now, through the entry
// points already in r's Impl.
bool GlVlfRenderer::upload(GlVlfRenderer& r, const VlfData& d, std::string* error) {
  Impl& g = *r.impl_;
  auto fail = [&](const std::string& why) {
    *error = why;
    return false;
  };
  r.renderer_ = reinterpret_cast<const char*>(g.GetString(GL_RENDERER));

  const std::string head = "#version 330 core\n";
  if (!(g.gbufferProgram = g.program(kSceneVertex, head + kCommon + kGbufferFragment, error)) ||
      !(g.depthProgram = g.program(kSceneVertex, kDepthFragment, error)) ||
      !(g.diffuseProgram = g.program(kSceneVertex, head + kCommon + kDiffuseFragment, error)) ||
      !(g.tiledProgram =
            g.program(head + kEye + kTiledVertex,
                      head + kCommon + kLookup + kTileBlend + kTiledFragment, error)) ||
      !(g.directionProgram =
            g.program(head + kEye + kLookupVertex, head + kLookup + kDirectionFragment, error)) ||
      !(g.finalProgram =
            g.program(kScreenVertex, head + kCommon + kTileBlend + kFinalFragment, error)) ||
      !(g.compositeProgram = g.program(kCompositeVertex, kCompositeFragment, error)))
    return false;

  GLint maxTex = 0;
  g.GetIntegerv(GL_MAX_TEXTURE_SIZE, &maxTex);
  const Scene& s = d.scene;
  const size_t nt = s.triangles.size();
  // Irradiance atlas: a 2T x 2T block per triangle (cell (i, j): lower sub-triangle at x = 2i,
  // upper at 2i + 1; the back side T rows below the front), packed on shelves.
  const int atlasW = std::min(maxTex, 4096);
  std::vector<glm::uvec4> info(2 * nt, glm::uvec4(0));
  int x = 0, y = 0, shelf = 0;
  std::vector<uint32_t> order(nt);
  for (uint32_t t = 0; t < nt; ++t) order[t] = t;
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return d.layout.res[a] > d.layout.res[b]; });
  for (uint32_t t : order) {
    const int T = int(d.layout.res[t]);
    if (x + 2 * T > atlasW) x = 0, y += shelf, shelf = 0;
    info[2 * t] = glm::uvec4(uint32_t(x), uint32_t(y), uint32_t(T), 0u);
    x += 2 * T;
    shelf = std::max(shelf, 2 * T);
  }
  const int atlasH = std::max(1, y + shelf);
  if (atlasH > maxTex)
    return fail("irradiance atlas needs " + std::to_string(atlasW) + "x" + std::to_string(atlasH) +
                " texels, GL_MAX_TEXTURE_SIZE is " + std::to_string(maxTex));
  std::vector<float> atlas(size_t(atlasW) * size_t(atlasH) * 3, 0.0f);
  const double invPi = 1.0 / 3.14159265358979323846;
  std::vector<float> diffuseOf(size_t(d.layout.count) * 6, 0.0f);  // the atlas's per texel side
  for (uint32_t t = 0; t < nt; ++t) {
    const uint32_t T = d.layout.res[t];
    for (uint32_t j = 0; j < T; ++j)
      for (uint32_t i = 0; i + j < T; ++i)
        for (int up = 0; up < 2; ++up) {
          if (up && i + j >= T - 1) continue;
          const uint32_t texel = d.layout.offset[t] + subTriangleIndex(T, i, j, up != 0);
          const Color3f le = d.emissionOf(t, texel), kd = d.albedoOf(t, texel);
          for (uint32_t side = 0; side < 2; ++side) {
            const size_t ax = info[2 * t].x + 2 * i + up, ay = info[2 * t].y + j + side * T;
            float* dst = atlas.data() + (ay * size_t(atlasW) + ax) * 3;
            const float* E = d.irradiance.data() + 6 * size_t(texel) + 3 * side;
            for (int c = 0; c < 3; ++c) {
              dst[c] = float(kd[c] * E[c] * invPi) + (side == 0 ? le[c] : 0.0f);
              diffuseOf[(2 * size_t(texel) + side) * 3 + size_t(c)] = dst[c];
            }
          }
        }
  }
  g.texAtlas = g.texture(GL_RGB32F, atlasW, atlasH, GL_RGB, GL_FLOAT, atlas.data());
  r.memory_.atlas = uint64_t(atlasW) * uint64_t(atlasH) * 12;
  // Tiles.
  const uint64_t tileTexels = d.tiles.rows() * d.tiles.psfs;
  const int tileH = int(std::max<uint64_t>(1, (tileTexels + kTileWidth - 1) / kTileWidth));
  if (tileH > maxTex) return fail("radiance tiles exceed the largest texture");
  // RGBA32F: RGB the radiance leaving the texel side along the PSF, its diffuse part (the atlas
  // texel's) included, so that a tiled pixel needs no atlas fetch; alpha the weight factor of
  // kTileBlend: the PSF direction's |g|
  // (the length of its grid point B k, k summing to f, on a base face containing it: f over the
  // sum of the face's barycentrics of it), signed by which side of the row's surface the PSF
  // direction lies on, in double as blendSlots decides it. The fragment shader then needs
  // neither the normal nor the corners' norms (docs/vlf.md).
  const DirectionSet dirs(int(std::max(1u, d.info.frequency)));
  if (d.tiles.rows() && d.tiles.psfs != dirs.psfCount())
    return fail("radiance tiles: " + std::to_string(d.tiles.psfs) +
                " PSFs per row, the direction set has " + std::to_string(dirs.psfCount()));
  std::vector<double> gridLength(dirs.psfCount(), 1.0);
  for (size_t p = 0; p < dirs.psfCount(); ++p) {
    double bestMin = -1e30;
    for (const glm::dmat3& m : dirs.baseInverses()) {
      const glm::dvec3 wb = m * dirs.psfDirection(p);
      const double lo = std::min({wb.x, wb.y, wb.z});
      if (lo > bestMin)
        bestMin = lo, gridLength[p] = double(dirs.frequency()) / (wb.x + wb.y + wb.z);
    }
  }
  std::vector<float> tiles(size_t(kTileWidth) * size_t(tileH) * 4, 0.0f);
  for (size_t i = 0; i < d.tiles.data.size() / 3; ++i)
    std::copy_n(d.tiles.data.begin() + ptrdiff_t(3 * i), 3, tiles.begin() + ptrdiff_t(4 * i));
  for (uint32_t t = 0; t < nt; ++t)
    for (uint32_t side = 0; side < 2; ++side) {
      if (!d.tiles.has(t, side)) continue;
      const glm::dvec3 n = glm::dvec3(s.triangles[t].normal()) * (side ? -1.0 : 1.0);
      const size_t rows = size_t(d.layout.res[t]) * d.layout.res[t];
      for (size_t p = 0; p < dirs.psfCount(); ++p) {
        const double dn = glm::dot(dirs.psfDirection(p), n);
        const float a = float(dn > 0.0 ? gridLength[p] : dn < 0.0 ? -gridLength[p] : 0.0);
        for (size_t k = 0; k < rows; ++k) {
          float* texel = &tiles[((d.tiles.row[2 * t + side] + k) * d.tiles.psfs + p) * 4];
          const float* diffuse = &diffuseOf[(2 * (d.layout.offset[t] + k) + side) * 3];
          for (int c = 0; c < 3; ++c) texel[c] += diffuse[c];
          texel[3] = a;
        }
      }
    }
  g.texTiles = g.texture(GL_RGBA32F, kTileWidth, tileH, GL_RGBA, GL_FLOAT, tiles.data());
  r.memory_.tiles = tileTexels * 16;
  for (uint32_t t = 0; t < nt; ++t) {
    const bool has = d.tiles.has(t, 0) || d.tiles.has(t, 1);
    info[2 * t].w = has ? 1u : 0u;
    info[2 * t + 1] = glm::uvec4(d.tiles.has(t, 0) ? d.tiles.row[2 * t] : 0xFFFFFFFFu,
                                 d.tiles.has(t, 1) ? d.tiles.row[2 * t + 1] : 0xFFFFFFFFu, 0u, 0u);
  }
  info.resize(size_t(kDataWidth) * ((info.size() + kDataWidth - 1) / kDataWidth), glm::uvec4(0));
  g.texTriInfo = g.texture(GL_RGBA32UI, kDataWidth, int(info.size() / kDataWidth), GL_RGBA_INTEGER,
                           GL_UNSIGNED_INT, info.data());
  std::vector<glm::vec3> normals(size_t(kDataWidth) * ((nt + kDataWidth - 1) / kDataWidth));
  for (size_t t = 0; t < nt; ++t) normals[t] = s.triangles[t].normal();
  // Direction set.
  g.frequency = dirs.frequency();
  g.psfCount = uint32_t(dirs.psfCount());
  // The base faces in the order of the shaders' face code (faceCode: the code of a face's
  // centre), their inverse matrices and the triangle table following it.
  int faceOfCode[20];
  std::fill(std::begin(faceOfCode), std::end(faceOfCode), -1);
  for (size_t f = 0; f < dirs.baseInverses().size(); ++f) {
    const glm::dmat3& m = dirs.baseInverses()[f];
    // Face centre: the direction whose barycentric weights are equal, inverse(M)^-1 (1, 1, 1).
    const int code = faceCode(glm::inverse(m) * glm::dvec3(1.0));
    if (code < 0 || code >= 20 || faceOfCode[code] >= 0 || dirs.baseInverses().size() != 20)
      return fail("direction set: the base faces do not match the icosahedron's face codes");
    faceOfCode[code] = int(f);
  }
  g.baseInverse.clear();
  for (int code = 0; code < 20; ++code)
    g.baseInverse.push_back(glm::mat3(dirs.baseInverses()[size_t(faceOfCode[code])]));
  // Per spherical triangle (f² per base face, the faces in code order) its corners' PSFs and
  // reversed bits; the weights come from the cell (kLookup) and the tiles' alpha (kTileBlend).
  const size_t ntri = dirs.triangles().size(), perFace = ntri / 20;
  const size_t rowsDir = (ntri + 1023) / 1024;
  std::vector<glm::uvec4> corners(1024 * rowsDir);
  for (size_t t = 0; t < ntri; ++t) {
    const auto& tri = dirs.triangles()[size_t(faceOfCode[t / perFace]) * perFace + t % perFace];
    uint32_t rev = 0;
    for (int c = 0; c < 3; ++c) rev |= dirs.isReversed(tri[c]) ? (1u << c) : 0u;
    corners[t] = glm::uvec4(dirs.psfOf(tri[0]), dirs.psfOf(tri[1]), dirs.psfOf(tri[2]), rev);
  }
  g.texTriCorners =
      g.texture(GL_RGBA32UI, 1024, int(rowsDir), GL_RGBA_INTEGER, GL_UNSIGNED_INT, corners.data());
  r.memory_.directions = corners.size() * 16 + g.baseInverse.size() * 36;
  // Geometry: non-indexed, diffuse triangles first, then those with a radiance tile (which
  // carry their normal and their sides' tile rows for the one-pass render; kTiledVertex).
  struct Vertex {
    float p[3];
    float b[2];
    uint32_t tri;
    float n[3];
    uint32_t rows[2];
    uint32_t atlas[3];  // the triangle's atlas x, y and T (kTiledVertex)
  };
  std::vector<Vertex> verts;
  verts.reserve(3 * nt);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) g.ndFirst = GLint(verts.size());
    for (uint32_t t = 0; t < nt; ++t) {
      const bool nd = info[2 * t].w != 0;
      if (nd != (pass == 1)) continue;
      const float bb[3][2] = {{0, 0}, {1, 0}, {0, 1}};
      for (int k = 0; k < 3; ++k)
        verts.push_back({{s.triangles[t].p[k].x, s.triangles[t].p[k].y, s.triangles[t].p[k].z},
                         {bb[k][0], bb[k][1]},
                         t,
                         {normals[t].x, normals[t].y, normals[t].z},
                         {info[2 * t + 1].x, info[2 * t + 1].y},
                         {info[2 * t].x, info[2 * t].y, info[2 * t].z}});
    }
  }
  g.diffuseFirst = 0;
  g.diffuseCount = g.ndFirst;
  g.ndCount = GLint(verts.size()) - g.ndFirst;
  g.GenVertexArrays(1, &g.vao);
  g.BindVertexArray(g.vao);
  g.GenBuffers(1, &g.vbo);
  g.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
  g.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(Vertex)), verts.data(),
               GL_STATIC_DRAW);
  g.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
  g.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, b)));
  g.VertexAttribIPointer(2, 1, GL_UNSIGNED_INT, sizeof(Vertex),
                         reinterpret_cast<void*>(offsetof(Vertex, tri)));
  g.VertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, n)));
  g.VertexAttribIPointer(4, 2, GL_UNSIGNED_INT, sizeof(Vertex),
                         reinterpret_cast<void*>(offsetof(Vertex, rows)));
  g.VertexAttribIPointer(5, 3, GL_UNSIGNED_INT, sizeof(Vertex),
                         reinterpret_cast<void*>(offsetof(Vertex, atlas)));
  for (GLuint a = 0; a < 6; ++a) g.EnableVertexAttribArray(a);
  g.GenVertexArrays(1, &g.emptyVao);
  r.memory_.geometry = verts.size() * sizeof(Vertex) + normals.size() * 12 + info.size() * 16;
  for (const Triangle& t : s.triangles)
    for (const auto& p : t.p) g.corners3.push_back(glm::dvec3(p));
  g.lo = s.bounds.lo;
  g.hi = s.bounds.hi;
  if (g.GetError() != GL_NO_ERROR) return fail("gl: error while uploading the VLF");
  return true;
}

std::unique_ptr<GlVlfRenderer> GlVlfRenderer::createInCurrentContext(const VlfData& d,
                                                                     void* (*loader)(const char*),
                                                                     std::string* error) {
  if (!loader) {
    *error = "gl: the host has no GL context";
    return nullptr;
  }
  std::unique_ptr<GlVlfRenderer> r(new GlVlfRenderer());
  Impl& g = *r->impl_;
  g.hostContext = true;
  g.terminate = false;
#define VLF_LOAD(type, name)                           \
  g.name = reinterpret_cast<type>(loader("gl" #name)); \
  if (!g.name) {                                       \
    *error = "gl: entry point gl" #name " missing";    \
    return nullptr;                                    \
  }
  VLF_GL_FUNCS(VLF_LOAD)
#undef VLF_LOAD
  g.cameraMatrices =
      reinterpret_cast<void (*)(const float*, const float*)>(loader("glcaveCameraMatrices"));
  const Impl::HostState saved = g.saveState();
  const bool ok = upload(*r, d, error);
  g.restoreState(saved);
  if (!ok) return nullptr;
  return r;
}

bool GlVlfRenderer::draw(const Camera& in, double nearPlane, double farPlane, std::string* error) {
  Impl& g = *impl_;
  if (!g.hostContext) {
    *error = "draw: this renderer has its own context (render() it)";
    return false;
  }
  const Impl::HostState s = g.saveState();
  Camera cam = in;
  cam.width = s.viewport[2];
  cam.height = s.viewport[3];
  if (cam.width < 1 || cam.height < 1) {
    *error = "draw: the viewport is empty";
    return false;
  }
  const glm::mat4 view(glm::lookAt(cam.eye, cam.target, cam.up));
  const glm::mat4 proj(glm::perspective(
      glm::radians(cam.fovDegrees), double(cam.width) / double(cam.height), nearPlane, farPlane));
  const glm::mat4 clip = cam.viewProjection(nearPlane, farPlane);
  // The CAVE camera call: under the shim the walls reproject viewProjection with it.
  if (g.cameraMatrices && !cam.clipOverride)
    g.cameraMatrices(glm::value_ptr(view), glm::value_ptr(proj));
  bool ok = g.framebuffers(cam.width, cam.height, &memory_, error);
  if (ok) {
    g.Disable(GL_SCISSOR_TEST);
    g.Disable(GL_CULL_FACE);  // both sides of every surface are lit
    g.depthPrepass = depthPrepass_;
    g.passes(clip, cam, false, separatePasses_, true);
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(s.drawFbo));
    g.Viewport(s.viewport[0], s.viewport[1], s.viewport[2], s.viewport[3]);
    if (s.scissor) g.Enable(GL_SCISSOR_TEST);
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LESS);
    g.DepthMask(GL_TRUE);
    g.Disable(GL_STENCIL_TEST);
    g.Disable(GL_BLEND);
    const GLuint cp = g.compositeProgram;
    g.UseProgram(cp);
    g.bindTex(cp, "gRadiance", 0, g.texRadiance);
    g.bindTex(cp, "gPosition", 1, g.texPosition);
    g.bindTex(cp, "gFace", 2, g.texFace);
    g.UniformMatrix4fv(g.GetUniformLocation(cp, "viewProjection"), 1, GL_FALSE,
                       glm::value_ptr(clip));
    g.BindVertexArray(g.emptyVao);
    g.DrawArrays(GL_TRIANGLES, 0, 3);
    if (g.GetError() != GL_NO_ERROR) {
      *error = "gl: error while drawing the VLF";
      ok = false;
    }
  }
  g.restoreState(s);
  return ok;
}

bool GlVlfRenderer::render(const Camera& cam, RgbImage* out, GpuTiming* timing, std::string* error,
                           bool diffuseOnly) {
  Impl& g = *impl_;
  if (g.hostContext) {
    *error = "render: this renderer draws into the host's frame (draw() it)";
    return false;
  }
  const Impl::Saved before = g.save();
  if (before.ctx != g.ctx && !eglMakeCurrent(g.dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, g.ctx)) {
    *error = "egl: cannot make the VLF renderer's context current";
    return false;
  }
  struct Restore {
    const Impl& g;
    Impl::Saved s;
    ~Restore() { g.restore(s); }
  } restoreOnExit{g, before};
  if (!g.framebuffers(cam.width, cam.height, &memory_, error)) return false;
  // Near and far planes from the bounds' distance to the eye.
  const glm::dvec3 c = (glm::dvec3(g.lo) + glm::dvec3(g.hi)) * 0.5;
  const double radius = 0.5 * glm::length(glm::dvec3(g.hi) - glm::dvec3(g.lo));
  const double dist = glm::length(c - cam.eye);
  const double farPlane = dist + radius * 1.01;
  // Near plane just short of the nearest surface point in view depth (depth precision decides
  // whether a mirror 1 cm off a wall wins the depth test): a point at distance >= nearest seen
  // through the frustum's corner has depth nearest x cos(corner angle), and the near plane clips
  // by depth, not distance (at 0.9 x nearest a wide view of a wall close by lost its corners).
  double nearest = farPlane;
  for (size_t k = 0; k + 2 < g.corners3.size(); k += 3)
    nearest =
        std::min(nearest, glm::length(closestOnTriangle(cam.eye, g.corners3[k], g.corners3[k + 1],
                                                        g.corners3[k + 2]) -
                                      cam.eye));
  const double tanY = std::tan(glm::radians(cam.fovDegrees) / 2.0),
               tanX = tanY * double(cam.width) / double(cam.height);
  const double cosCorner = 1.0 / std::sqrt(1.0 + tanX * tanX + tanY * tanY);
  const double nearPlane = std::max(farPlane * 1e-6, 0.9 * nearest * cosCorner);
  const glm::mat4 clip = cam.viewProjection(nearPlane, farPlane);
  auto cpuNow = [] { return Impl::cpuSeconds(); };
  g.countTiled = countTiled_;
  g.passTimes = passTimes_;
  std::fill(std::begin(g.passCpu), std::end(g.passCpu), 0.0);
  g.tiledPixels = 0;
  g.depthPrepass = depthPrepass_;
  g.Finish();
  const double c0 = cpuNow();
  const auto t0 = std::chrono::steady_clock::now();
  g.passes(clip, cam, diffuseOnly, separatePasses_, false);
  const GLuint lastFbo = g.fbo;
  g.Finish();
  const auto t1 = std::chrono::steady_clock::now();
  if (timing) {
    timing->seconds = std::chrono::duration<double>(t1 - t0).count();
    timing->cpuSeconds = cpuNow() - c0;
    timing->tiledPixels = g.tiledPixels;
    std::copy(std::begin(g.passCpu), std::end(g.passCpu), std::begin(timing->passCpuSeconds));
  }
  if (out) {
    std::vector<float> px(size_t(cam.width) * size_t(cam.height) * 4);
    g.BindFramebuffer(GL_FRAMEBUFFER, lastFbo);
    g.ReadBuffer(GL_COLOR_ATTACHMENT0);
    g.PixelStorei(GL_PACK_ALIGNMENT, 1);
    g.ReadPixels(0, 0, cam.width, cam.height, GL_RGBA, GL_FLOAT, px.data());
    *out = RgbImage(cam.width, cam.height);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        for (int ch = 0; ch < 3; ++ch)
          out->at(x, cam.height - 1 - y)[ch] =
              px[(size_t(y) * size_t(cam.width) + size_t(x)) * 4 + ch];
  }
  if (g.GetError() != GL_NO_ERROR) {
    *error = "gl: error while rendering";
    return false;
  }
  return true;
}

}  // namespace glcave::vlf
