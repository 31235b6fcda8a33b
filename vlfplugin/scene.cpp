#include "vlfplugin/scene.h"

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <utility>

#include <tiny_obj_loader.h>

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
    scene.materials.push_back(out);
  }
  const uint32_t defaultMaterial = static_cast<uint32_t>(scene.materials.size());
  scene.materials.push_back(Material{"(default)", Color3f(0.8f), Color3f(0.0f), Color3f(0.0f), 0});

  const size_t vertexCount = attrib.vertices.size() / 3;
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
      scene.triangles.push_back(t);
    }
  }
  scene.finalize();
  if (scene.triangles.empty()) return fail("no (non-degenerate) triangles");
  if (warning && scene.degenerateRefused > 0)
    *warning = path + ": refused " + std::to_string(scene.degenerateRefused) +
               " degenerate (zero-area) triangle(s)";
  if (warning && scene.duplicatesDropped > 0)
    *warning += (warning->empty() ? path + ": " : "; ") + std::string("dropped ") +
                std::to_string(scene.duplicatesDropped) +
                " duplicate triangle(s) (same vertices as an earlier one)";
  return scene;
}

}  // namespace glcave::vlf
