#include "vlfplugin/scene.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include <tiny_obj_loader.h>

#include "vlfplugin/texture_decode.h"

namespace glcave::vlf {

Vector3f Triangle::normal() const {
  const glm::dvec3 a(p[0]), b(p[1]), c(p[2]);
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double len = glm::length(n);
  return len > 0.0 ? Vector3f(n / len) : Vector3f(0.0f);
}

float Triangle::area() const {
  const glm::dvec3 a(p[0]), b(p[1]), c(p[2]);
  return static_cast<float>(0.5 * glm::length(glm::cross(b - a, c - a)));
}

Color3f Texture::texel(long x, long y) const {
  auto wrap = [](long i, long n, Wrap w) {
    switch (w) {
      case Wrap::Clamp:
        return std::clamp(i, 0L, n - 1);
      case Wrap::Mirror: {
        const long m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
      }
      case Wrap::Repeat:
        break;
    }
    return ((i % n) + n) % n;
  };
  const size_t k = (size_t(wrap(y, height, wrapT)) * size_t(width) + size_t(wrap(x, width, wrapS)));
  return Color3f(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
}

Color3f Texture::mipTexel(int level, long x, long y) const {
  if (level <= 0) return texel(x, y);
  const long b = 1L << level;
  glm::dvec3 sum(0.0);
  for (long j = 0; j < b; ++j)
    for (long i = 0; i < b; ++i) sum += glm::dvec3(texel(x * b + i, y * b + j));
  return Color3f(sum / double(b * b));
}

Color3f Texture::at(const glm::vec2& uv) const {
  const double x = double(uv.x) * width, y = double(uv.y) * height;
  if (filter == Filter::Nearest) return texel(long(std::floor(x)), long(std::floor(y)));
  // Bilinear between the four nearest texel centres (GL_LINEAR), wrapped per index.
  const double fx = std::floor(x - 0.5), fy = std::floor(y - 0.5);
  const float s = float(x - 0.5 - fx), t = float(y - 0.5 - fy);
  const long x0 = long(fx), y0 = long(fy);
  return (1.0f - t) * ((1.0f - s) * texel(x0, y0) + s * texel(x0 + 1, y0)) +
         t * ((1.0f - s) * texel(x0, y0 + 1) + s * texel(x0 + 1, y0 + 1));
}

namespace {

// Sutherland-Hodgman: the part of polygon `in` with coordinate axis (0 x, 1 y) >= lo (sign +1) or
// <= lo (sign -1).
void clipAxis(const std::vector<glm::dvec2>& in, int axis, double lo, double sign,
              std::vector<glm::dvec2>* out) {
  out->clear();
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec2& a = in[i];
    const glm::dvec2& b = in[(i + 1) % n];
    const double da = sign * (a[axis] - lo), db = sign * (b[axis] - lo);
    if (da >= 0.0) out->push_back(a);
    if ((da >= 0.0) != (db >= 0.0)) {
      const double t = da / (da - db);
      glm::dvec2 p = a + t * (b - a);
      p[axis] = lo;
      out->push_back(p);
    }
  }
}

// Integrals of 1, s, t and s t over a polygon (Green's theorem; orientation-free), the
// coordinates taken relative to `o`.
struct Moments {
  double area = 0.0, s = 0.0, t = 0.0, st = 0.0;
};
Moments polygonMoments(const std::vector<glm::dvec2>& p, const glm::dvec2& o) {
  Moments m;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 u = p[i] - o, v = p[(i + 1) % p.size()] - o;
    const double c = u.x * v.y - v.x * u.y;
    m.area += c;
    m.s += (u.x + v.x) * c;
    m.t += (u.y + v.y) * c;
    m.st += (u.x * v.y + 2.0 * u.x * u.y + 2.0 * v.x * v.y + v.x * u.y) * c;
  }
  const double sign = m.area < 0.0 ? -1.0 : 1.0;
  m.area *= 0.5 * sign;
  m.s *= sign / 6.0;
  m.t *= sign / 6.0;
  m.st *= sign / 24.0;
  return m;
}

}  // namespace

glm::dvec3 Texture::meanOver(const glm::dvec2 uv[3]) const {
  const glm::dvec2 scale(width, height);
  const glm::dvec2 q[3] = {uv[0] * scale, uv[1] * scale, uv[2] * scale};
  const double area =
      0.5 * std::abs((q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[2].x - q[0].x) * (q[1].y - q[0].y));
  const glm::dvec2 centroid = (q[0] + q[1] + q[2]) / 3.0;
  if (!(area > 1e-12)) return glm::dvec3(at(glm::vec2(centroid / scale)));
  // The cells on which the function is one piece: texels (nearest), or the squares between four
  // texel centres (linear), i.e. the grid shifted by half a texel.
  const bool linear = filter == Filter::Linear;
  const double shift = linear ? 0.5 : 0.0;
  const glm::dvec2 lo = glm::min(q[0], glm::min(q[1], q[2])) - shift;
  const glm::dvec2 hi = glm::max(q[0], glm::max(q[1], q[2])) - shift;
  const long x0 = long(std::floor(lo.x)), x1 = long(std::ceil(hi.x));
  const long y0 = long(std::floor(lo.y)), y1 = long(std::ceil(hi.y));
  glm::dvec3 sum(0.0);
  if (double(x1 - x0) * double(y1 - y0) > double(1 << 22)) {
    // A triangle covering millions of texels (a repeated texture): the mean of 128^2 equal-area
    // sub-triangle centroids instead of the exact integral; where the sampler asks for mipmaps,
    // each centroid reads (nearest) the mip level whose texels are about the samples' spacing,
    // as GL's *_MIPMAP_NEAREST would, so a pattern finer than the samples does not alias.
    const int n = 128;
    int level = 0;
    if (mipmaps) {
      const double spacing = std::sqrt(area / double(n * n));
      const int top = int(std::floor(std::log2(double(std::max(width, height)))));
      level = std::clamp(int(std::lround(std::log2(std::max(1.0, spacing)))), 0, top);
    }
    const long lw = std::max(1L, long(width) >> level), lh = std::max(1L, long(height) >> level);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i)
        for (int up = 0; up < 2; ++up) {
          if (up && i + j >= n - 1) continue;
          const double a = (i + (up ? 2.0 : 1.0) / 3.0) / n, b = (j + (up ? 2.0 : 1.0) / 3.0) / n;
          const glm::dvec2 p = q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]);
          if (level == 0) {
            sum += glm::dvec3(at(glm::vec2(p / scale)));
          } else {
            const glm::dvec2 t = p / scale * glm::dvec2(double(lw), double(lh));
            sum += glm::dvec3(mipTexel(level, long(std::floor(t.x)), long(std::floor(t.y))));
          }
        }
    return sum / double(n * n);
  }
  std::vector<glm::dvec2> tri, row, tmp, cell;
  for (const glm::dvec2& p : q) tri.push_back(p - shift);
  for (long y = y0; y < y1; ++y) {
    clipAxis(tri, 1, double(y), 1.0, &tmp);
    clipAxis(tmp, 1, double(y + 1), -1.0, &row);
    if (row.size() < 3) continue;
    double rx0 = row[0].x, rx1 = row[0].x;
    for (const auto& p : row) rx0 = std::min(rx0, p.x), rx1 = std::max(rx1, p.x);
    for (long x = std::max(x0, long(std::floor(rx0))); x < std::min(x1, long(std::ceil(rx1)));
         ++x) {
      clipAxis(row, 0, double(x), 1.0, &tmp);
      clipAxis(tmp, 0, double(x + 1), -1.0, &cell);
      if (cell.size() < 3) continue;
      const Moments m = polygonMoments(cell, glm::dvec2(double(x), double(y)));
      if (!linear) {
        sum += m.area * glm::dvec3(texel(x, y));
        continue;
      }
      // f = f00 + (f10 - f00) s + (f01 - f00) t + (f11 - f10 - f01 + f00) s t on this cell.
      const glm::dvec3 f00(texel(x, y)), f10(texel(x + 1, y)), f01(texel(x, y + 1)),
          f11(texel(x + 1, y + 1));
      sum += m.area * f00 + m.s * (f10 - f00) + m.t * (f01 - f00) + m.st * (f11 - f10 - f01 + f00);
    }
  }
  return sum / area;
}

namespace {

glm::dvec2 interpolate(const glm::vec2 uv[3], double b1, double b2) {
  return glm::dvec2(uv[0]) + b1 * glm::dvec2(uv[1] - uv[0]) + b2 * glm::dvec2(uv[2] - uv[0]);
}

// factor x texture at the point (b1, b2) of a triangle with these UVs; factor alone without one.
Color3f texturedAt(const Scene& s, int32_t texture, const Color3f& factor, const glm::vec2 uv[3],
                   double b1, double b2) {
  if (texture < 0) return factor;
  return factor * s.textures[size_t(texture)].at(glm::vec2(interpolate(uv, b1, b2)));
}

// factor x the texture's mean over the sub-triangle with corners c[3] in (b1, b2).
glm::dvec3 texturedMean(const Scene& s, int32_t texture, const Color3f& factor,
                        const glm::vec2 uv[3], const glm::dvec2 c[3]) {
  if (texture < 0) return glm::dvec3(factor);
  glm::dvec2 q[3];
  for (int k = 0; k < 3; ++k) q[k] = interpolate(uv, c[k].x, c[k].y);
  return glm::dvec3(factor) * s.textures[size_t(texture)].meanOver(q);
}

}  // namespace

bool Scene::hasTexturedEmitters() const {
  for (const Triangle& t : triangles) {
    const Material& m = materialOf(t);
    if (m.emissive() && m.emissionTexture >= 0) return true;
  }
  return false;
}

bool Scene::hasTexturedAlbedo() const {
  for (const Triangle& t : triangles)
    if (materialOf(t).albedoTexture >= 0) return true;
  return false;
}

Color3f Scene::emission(uint32_t tri, double b1, double b2) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  return texturedAt(*this, m.emissive() ? m.emissionTexture : -1, m.ke, t.uv, b1, b2);
}

glm::dvec3 Scene::meanEmission(uint32_t tri, const glm::dvec2 c[3]) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  return texturedMean(*this, m.emissive() ? m.emissionTexture : -1, m.ke, t.uv, c);
}

glm::dvec3 Scene::meanEmission(uint32_t tri) const {
  const glm::dvec2 c[3] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
  return meanEmission(tri, c);
}

Color3f Scene::albedo(uint32_t tri, double b1, double b2) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  return texturedAt(*this, m.albedoTexture, m.kd, t.uvAlbedo, b1, b2);
}

glm::dvec3 Scene::meanAlbedo(uint32_t tri, const glm::dvec2 c[3]) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  return texturedMean(*this, m.albedoTexture, m.kd, t.uvAlbedo, c);
}

bool Scene::hasTexturedSpecular() const {
  for (const Triangle& t : triangles)
    if (materialOf(t).specularTexture >= 0) return true;
  return false;
}

Color3f Scene::specular(uint32_t tri, double b1, double b2) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  if (m.specularTexture < 0) return m.ks;
  return texturedAt(*this, m.specularTexture, m.ksFactor, t.uvAlbedo, b1, b2);
}

glm::dvec3 Scene::meanSpecular(uint32_t tri, const glm::dvec2 c[3]) const {
  const Triangle& t = triangles[tri];
  const Material& m = materialOf(t);
  if (m.specularTexture < 0) return glm::dvec3(m.ks);
  return texturedMean(*this, m.specularTexture, m.ksFactor, t.uvAlbedo, c);
}

Scene Scene::withoutTextures() const {
  Scene s;
  s.materials = materials;
  for (Material& m : s.materials) m.emissionTexture = m.albedoTexture = m.specularTexture = -1;
  s.surfaces = surfaces;
  s.triangles = triangles;
  s.bounds = bounds;
  s.degenerateRefused = degenerateRefused;
  s.duplicatesDropped = duplicatesDropped;
  return s;
}

uint32_t Scene::emissiveTriangleCount() const {
  uint32_t n = 0;
  for (const Triangle& t : triangles) n += materialOf(t).emissive() ? 1u : 0u;
  return n;
}

void Scene::finalize() {
  if (triangles.empty()) return;
  Bounds3f b{triangles[0].p[0], triangles[0].p[0]};
  for (const Triangle& t : triangles)
    for (const Point3f& q : t.p) {
      b.lo = glm::min(b.lo, q);
      b.hi = glm::max(b.hi, q);
    }
  // A triangle is degenerate when its area is zero or below float resolution at scene scale.
  const double diag = glm::length(glm::dvec3(b.hi - b.lo));
  const double minArea = 1e-14 * diag * diag;
  std::vector<Triangle> kept;
  kept.reserve(triangles.size());
  std::set<std::array<float, 9>> seen;
  for (const Triangle& t : triangles) {
    if (static_cast<double>(t.area()) <= minArea) {
      ++degenerateRefused;
      continue;
    }
    std::array<std::array<float, 3>, 3> v;
    for (int k = 0; k < 3; ++k) v[k] = {t.p[k].x, t.p[k].y, t.p[k].z};
    std::sort(v.begin(), v.end());
    std::array<float, 9> key;
    for (int k = 0; k < 9; ++k) key[k] = v[k / 3][k % 3];
    if (!seen.insert(key).second) {
      ++duplicatesDropped;
      continue;
    }
    kept.push_back(t);
  }
  triangles = std::move(kept);
  bounds = b;
}

std::optional<Scene> loadObj(const std::string& path, std::string* error, std::string* warning) {
  auto fail = [&](const std::string& why) -> std::optional<Scene> {
    if (error) *error = path + ": " + why;
    return std::nullopt;
  };
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    if (const auto nl = why.find('\n'); nl != std::string::npos) why = why.substr(0, nl);
    return fail(why.empty() ? "cannot parse OBJ" : why);
  }
  const auto& attrib = reader.GetAttrib();
  const auto& shapes = reader.GetShapes();
  const auto& mats = reader.GetMaterials();

  Scene scene;
  const std::filesystem::path baseDir = std::filesystem::path(path).parent_path();
  for (const auto& m : mats) {
    Material out;
    out.name = m.name;
    out.kd = Color3f(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
    out.ke = Color3f(m.emission[0], m.emission[1], m.emission[2]);
    out.ks = Color3f(m.specular[0], m.specular[1], m.specular[2]);
    out.ns = m.shininess;
    for (int c = 0; c < 3; ++c)
      if (!(out.kd[c] >= 0.0f && out.kd[c] <= 1.0f) || !(out.ke[c] >= 0.0f) ||
          !(out.ks[c] >= 0.0f) || !(out.kd[c] + out.ks[c] <= 1.0f))
        return fail("material '" + m.name + "': Kd, Ks must be >= 0 with Kd + Ks <= 1, Ke >= 0");
    if (out.specular() && !(out.ns >= 1.0f))
      return fail("material '" + m.name + "': a specular material needs Ns >= 1");
    // map_Ke multiplies Ke, map_Kd Kd (a map_Ke with Ke 0 counts as Ke 1).
    auto map = [&](const std::string& texname, const tinyobj::texture_option_t& opt,
                   const char* what, int32_t* slot) -> std::string {
      if (texname.empty()) return "";
      const std::string file = (baseDir / texname).string();
      std::string why;
      auto tex = readTextureFile(file, true, &why);
      if (!tex) return "material '" + m.name + "': " + what + " " + why;
      // OBJ's v points up the image; Texture's v = 0 is the top row (flipped at the vt).
      tex->wrapS = tex->wrapT = opt.clamp ? Texture::Wrap::Clamp : Texture::Wrap::Repeat;
      tex->filter = Texture::Filter::Nearest;  // MTL has no filter option
      *slot = static_cast<int32_t>(scene.textures.size());
      scene.textures.push_back(std::move(*tex));
      return "";
    };
    if (std::string why =
            map(m.emissive_texname, m.emissive_texopt, "map_Ke", &out.emissionTexture);
        !why.empty())
      return fail(why);
    if (out.emissionTexture >= 0 && !out.emissive()) out.ke = Color3f(1.0f);
    if (std::string why = map(m.diffuse_texname, m.diffuse_texopt, "map_Kd", &out.albedoTexture);
        !why.empty())
      return fail(why);
    if (out.albedoTexture >= 0 && out.kd == Color3f(0.0f)) out.kd = Color3f(1.0f) - out.ks;
    scene.materials.push_back(out);
  }
  const uint32_t defaultMaterial = static_cast<uint32_t>(scene.materials.size());
  scene.materials.push_back(Material{"(default)", Color3f(0.8f), Color3f(0.0f), Color3f(0.0f), 0});

  const size_t vertexCount = attrib.vertices.size() / 3;
  const size_t uvCount = attrib.texcoords.size() / 2;
  std::map<std::pair<size_t, uint32_t>, uint32_t> surfaceOf;  // (shape, material) -> surface id
  for (size_t s = 0; s < shapes.size(); ++s) {
    const auto& mesh = shapes[s].mesh;
    size_t index = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      const size_t fv = mesh.num_face_vertices[f];
      if (fv != 3) return fail("shape '" + shapes[s].name + "': face is not a triangle");
      Triangle t;
      for (size_t k = 0; k < 3; ++k) {
        const int vi = mesh.indices[index + k].vertex_index;
        if (vi < 0 || static_cast<size_t>(vi) >= vertexCount)
          return fail("shape '" + shapes[s].name + "' face " + std::to_string(f) +
                      ": vertex index out of range");
        t.p[k] = Point3f(attrib.vertices[3 * vi], attrib.vertices[3 * vi + 1],
                         attrib.vertices[3 * vi + 2]);
        const int ti = mesh.indices[index + k].texcoord_index;
        if (ti >= 0 && static_cast<size_t>(ti) < uvCount) {
          t.uv[k] = glm::vec2(attrib.texcoords[2 * ti], 1.0f - attrib.texcoords[2 * ti + 1]);
          t.uvAlbedo[k] = t.uv[k];
          if (!(std::abs(t.uv[k].x) <= 1e6f && std::abs(t.uv[k].y) <= 1e6f))
            return fail("shape '" + shapes[s].name + "' face " + std::to_string(f) +
                        ": texture coordinate beyond +-1e6");
        }
      }
      index += fv;
      const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      t.material = (mid >= 0 && static_cast<size_t>(mid) < mats.size()) ? static_cast<uint32_t>(mid)
                                                                        : defaultMaterial;
      const auto key = std::make_pair(s, t.material);
      auto it = surfaceOf.find(key);
      if (it == surfaceOf.end()) {
        it = surfaceOf.emplace(key, static_cast<uint32_t>(scene.surfaces.size())).first;
        scene.surfaces.push_back(
            Surface{shapes[s].name + "/" + scene.materials[t.material].name, t.material});
      }
      t.surface = it->second;
      if (const Material& tm = scene.materials[t.material];
          (tm.emissionTexture >= 0 || tm.albedoTexture >= 0) &&
          mesh.indices[index - fv].texcoord_index < 0)
        return fail("shape '" + shapes[s].name + "' face " + std::to_string(f) + ": material '" +
                    tm.name + "' has a " + (tm.emissionTexture >= 0 ? "map_Ke" : "map_Kd") +
                    " but the face has no texture coordinates (vt)");
      scene.triangles.push_back(t);
    }
  }
  if (std::string why = scene.finishLoad(path, warning); !why.empty()) return fail(why);
  return scene;
}

std::optional<Scene> loadScene(const std::string& path, std::string* error, std::string* warning) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".gltf" || ext == ".glb") return loadGltf(path, error, warning);
  return loadObj(path, error, warning);
}

std::string Scene::finishLoad(const std::string& path, std::string* warning) {
  finalize();
  if (triangles.empty()) return "no (non-degenerate) triangles";
  if (warning && degenerateRefused > 0)
    *warning = path + ": refused " + std::to_string(degenerateRefused) +
               " degenerate (zero-area) triangle(s)";
  if (warning && duplicatesDropped > 0)
    *warning += (warning->empty() ? path + ": " : "; ") + std::string("dropped ") +
                std::to_string(duplicatesDropped) +
                " duplicate triangle(s) (same vertices as an earlier one)";
  return "";
}

// By the Voronoi regions of the vertices, edges and face (Ericson, Real-Time Collision
// Detection 5.1.5).
glm::dvec3 closestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                             const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace glcave::vlf
