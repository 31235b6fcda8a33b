#include "scripts/host/gltf_scene.h"

#include "scripts/host/gltf_material.h"
#include "scripts/host/gltf_read.h"

#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/matrix_decompose.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>

namespace glcave::host {
namespace {

using gltf::Bad;
using gltf::readAccessor;

std::vector<uint32_t> readIndices(const tinygltf::Model& m, int index) {
  const auto& a = m.accessors.at(static_cast<size_t>(index));
  switch (a.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      auto v = readAccessor<uint8_t>(m, index, 1, a.componentType, "indices");
      return {v.begin(), v.end()};
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      auto v = readAccessor<uint16_t>(m, index, 1, a.componentType, "indices");
      return {v.begin(), v.end()};
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return readAccessor<uint32_t>(m, index, 1, a.componentType, "indices");
  }
  throw Bad{"indices: accessor " + std::to_string(index) + " is not an unsigned integer type"};
}

glm::mat4 trs(const NodeData& n) {
  glm::quat q(n.rotation.w, n.rotation.x, n.rotation.y, n.rotation.z);
  return glm::translate(glm::mat4(1), n.translation) * glm::mat4_cast(q) *
         glm::scale(glm::mat4(1), n.scale);
}

NodeData nodeOf(const tinygltf::Node& n, int index) {
  NodeData d;
  d.name = n.name.empty() ? "node" + std::to_string(index) : n.name;
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = n.matrix[static_cast<size_t>(i)];
    glm::vec3 skew;
    glm::vec4 persp;
    glm::quat q;
    if (!glm::decompose(glm::mat4(m), d.scale, q, d.translation, skew, persp))
      throw Bad{"node " + std::to_string(index) + ": its matrix is not a TRS transform"};
    d.rotation = glm::vec4(q.x, q.y, q.z, q.w);
    return d;
  }
  if (n.translation.size() == 3)
    d.translation = glm::vec3(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4)
    d.rotation = glm::vec4(n.rotation[0], n.rotation[1], n.rotation[2], n.rotation[3]);
  if (n.scale.size() == 3) d.scale = glm::vec3(n.scale[0], n.scale[1], n.scale[2]);
  return d;
}

// Converts a decoded glTF image to RGBA8.
TextureData textureOf(const tinygltf::Image& im, int index) {
  TextureData t;
  t.name = !im.uri.empty() && im.uri.rfind("data:", 0) != 0
               ? im.uri
               : (im.name.empty() ? "image " + std::to_string(index) : im.name);
  const std::string what = "image " + std::to_string(index) + " (" + t.name + ")";
  if (im.image.empty() && !im.uri.empty() && im.uri.rfind("data:", 0) != 0)
    throw Bad{what + ": the file cannot be read (missing?)"};
  if (im.width <= 0 || im.height <= 0 || im.component < 1 || im.component > 4 ||
      (im.bits != 8 && im.bits != 16))
    throw Bad{what + ": not decoded (no pixels, or an unsupported pixel format)"};
  size_t bpc = static_cast<size_t>(im.bits / 8), nc = static_cast<size_t>(im.component);
  size_t n = static_cast<size_t>(im.width) * static_cast<size_t>(im.height);
  if (im.image.size() < n * nc * bpc) throw Bad{what + ": fewer pixels than its size says"};
  t.width = im.width;
  t.height = im.height;
  t.rgba.resize(n * 4);
  for (size_t i = 0; i < n; ++i) {
    uint8_t c[4] = {0, 0, 0, 255};
    for (size_t k = 0; k < nc; ++k)  // 16 bits: the high byte (little-endian storage)
      c[k] = im.image[(i * nc + k) * bpc + (bpc - 1)];
    if (nc <= 2) {  // grey (+ alpha)
      c[3] = nc == 2 ? c[1] : 255;
      c[1] = c[2] = c[0];
    }
    std::memcpy(&t.rgba[i * 4], c, 4);
  }
  return t;
}

// Decodes images through tinygltf's stb_image, naming the image when it fails.
bool loadImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
               int req_w, int req_h, const unsigned char* bytes, int size, void* user) {
  if (size <= 0) {
    if (err) *err += "image " + std::to_string(index) + " (" + image->uri + "): empty file";
    return false;
  }
  std::string e;
  if (tinygltf::LoadImageData(image, index, &e, warn, req_w, req_h, bytes, size, user)) return true;
  std::string name =
      image->uri.empty() || image->uri.rfind("data:", 0) == 0 ? "embedded" : image->uri;
  if (err)
    *err += "image " + std::to_string(index) + " (" + name +
            "): cannot decode it (not a PNG/JPEG/BMP/GIF stb_image can read)";
  return false;
}

}  // namespace

std::optional<LightData::Type> parseLightType(const std::string& s) {
  if (s == "directional") return LightData::kDirectional;
  if (s == "point") return LightData::kPoint;
  if (s == "spot") return LightData::kSpot;
  return std::nullopt;
}

const char* lightTypeName(LightData::Type t) {
  switch (t) {
    case LightData::kDirectional:
      return "directional";
    case LightData::kPoint:
      return "point";
    case LightData::kSpot:
      return "spot";
  }
  return "?";
}

std::optional<SceneData> loadGltf(const std::string& path, std::string* error) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(loadImage, nullptr);
  std::string err, warn;
  bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
  bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                   : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) {
    for (auto& c : err)
      if (c == '\n') c = ' ';
    while (!err.empty() && err.back() == ' ') err.pop_back();
    if (error) *error = path + ": " + (err.empty() ? "cannot load the glTF file" : err);
    return std::nullopt;
  }
  SceneData scene;
  bool first = true;
  try {
    for (size_t i = 0; i < model.images.size(); ++i)
      scene.textures.push_back(textureOf(model.images[i], static_cast<int>(i)));
    for (size_t i = 0; i < model.lights.size(); ++i) {
      const auto& l = model.lights[i];
      const std::string what = "light " + std::to_string(i) + " ('" + l.name + "')";
      auto type = parseLightType(l.type);
      if (!type)
        throw Bad{what + ": unknown type '" + l.type + "' (expected directional, point or spot)"};
      LightData d;
      d.type = *type;
      if (l.color.size() == 3) d.color = glm::vec3(l.color[0], l.color[1], l.color[2]);
      d.intensity = static_cast<float>(l.intensity);
      d.range = static_cast<float>(l.range);
      d.inner_cone = static_cast<float>(l.spot.innerConeAngle);
      d.outer_cone = static_cast<float>(l.spot.outerConeAngle);
      if (!(d.intensity >= 0) || !(d.range >= 0) || !(d.inner_cone >= 0) ||
          !(d.outer_cone > d.inner_cone) || d.outer_cone > 1.5707964f)
        throw Bad{what + ": intensity and range must be >= 0 and 0 <= inner < outer <= pi/2"};
      scene.lights.push_back(d);
    }
    for (size_t i = 0; i < model.cameras.size(); ++i) {
      const auto& c = model.cameras[i];
      const std::string what = "camera " + std::to_string(i) + " ('" + c.name + "')";
      CameraData d;
      d.name = c.name;
      if (c.type == "perspective") {
        const auto& p = c.perspective;
        d.yfov = static_cast<float>(p.yfov);
        d.aspect = static_cast<float>(p.aspectRatio);
        d.znear = static_cast<float>(p.znear);
        d.zfar = static_cast<float>(p.zfar);
        if (!(p.yfov > 0 && p.yfov < 3.14159265) || !(p.znear > 0) || !(p.aspectRatio >= 0) ||
            !(p.zfar == 0 || p.zfar > p.znear) || !std::isfinite(p.zfar) ||
            !std::isfinite(p.aspectRatio))
          throw Bad{what +
                    ": a perspective camera needs 0 < yfov < pi, znear > 0, zfar > znear "
                    "(or none) and aspectRatio >= 0"};
      } else if (c.type == "orthographic") {
        const auto& o = c.orthographic;
        d.orthographic = true;
        d.xmag = static_cast<float>(o.xmag);
        d.ymag = static_cast<float>(o.ymag);
        d.znear = static_cast<float>(o.znear);
        d.zfar = static_cast<float>(o.zfar);
        if (!(o.xmag != 0 && o.ymag != 0 && std::isfinite(o.xmag) && std::isfinite(o.ymag)) ||
            !(o.znear >= 0) || !(o.zfar > o.znear) || !std::isfinite(o.zfar))
          throw Bad{what +
                    ": an orthographic camera needs xmag, ymag non-zero and "
                    "zfar > znear >= 0"};
      } else {
        throw Bad{what + ": unknown type '" + c.type + "' (expected perspective or orthographic)"};
      }
      scene.cameras.push_back(d);
    }
    // Meshes: one MeshData per triangle primitive, shared by every node that uses the mesh.
    std::map<int, std::vector<int>> mesh_parts;
    auto meshParts = [&](int mi) -> const std::vector<int>& {
      if (auto it = mesh_parts.find(mi); it != mesh_parts.end()) return it->second;
      std::vector<int>& parts = mesh_parts[mi];
      const auto& prims = model.meshes[static_cast<size_t>(mi)].primitives;
      for (size_t pi = 0; pi < prims.size(); ++pi) {
        const auto& prim = prims[pi];
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
        auto it = prim.attributes.find("POSITION");
        if (it == prim.attributes.end()) throw Bad{"a primitive has no POSITION"};
        MeshData mesh;
        auto p =
            readAccessor<float>(model, it->second, 3, TINYGLTF_COMPONENT_TYPE_FLOAT, "POSITION");
        for (size_t i = 0; i + 2 < p.size(); i += 3)
          mesh.positions.emplace_back(p[i], p[i + 1], p[i + 2]);
        if (prim.indices >= 0) {
          mesh.indices = readIndices(model, prim.indices);
        } else {
          for (uint32_t i = 0; i < mesh.positions.size(); ++i) mesh.indices.push_back(i);
        }
        for (uint32_t i : mesh.indices)
          if (i >= mesh.positions.size()) throw Bad{"an index points past the vertices"};
        auto n = prim.attributes.find("NORMAL");
        if (n != prim.attributes.end()) {
          auto nv =
              readAccessor<float>(model, n->second, 3, TINYGLTF_COMPONENT_TYPE_FLOAT, "NORMAL");
          for (size_t i = 0; i + 2 < nv.size(); i += 3)
            mesh.normals.push_back(glm::normalize(glm::vec3(nv[i], nv[i + 1], nv[i + 2])));
        }
        if (mesh.normals.size() != mesh.positions.size()) {  // flat normals from the faces
          mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
          for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::vec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
                      c = mesh.positions[mesh.indices[t + 2]];
            glm::vec3 fn = glm::cross(b - a, c - a);
            if (glm::length(fn) > 0) fn = glm::normalize(fn);
            for (int k = 0; k < 3; ++k) mesh.normals[mesh.indices[t + static_cast<size_t>(k)]] = fn;
          }
        }
        gltf::readMaterial(
            model, prim, "mesh " + std::to_string(mi) + " primitive " + std::to_string(pi), &mesh);
        parts.push_back(static_cast<int>(scene.meshes.size()));
        scene.meshes.push_back(std::move(mesh));
      }
      return parts;
    };
    for (size_t i = 0; i < model.nodes.size(); ++i) {
      const auto& n = model.nodes[i];
      NodeData d = nodeOf(n, static_cast<int>(i));
      if (n.mesh >= static_cast<int>(model.meshes.size()))
        throw Bad{"node " + std::to_string(i) + " names a missing mesh"};
      if (n.mesh >= 0) d.meshes = meshParts(n.mesh);
      if (auto e = n.extensions.find("KHR_lights_punctual"); e != n.extensions.end()) {
        const auto& li = e->second.Get("light");
        if (!li.IsInt() || li.Get<int>() < 0 ||
            li.Get<int>() >= static_cast<int>(scene.lights.size()))
          throw Bad{"node " + std::to_string(i) +
                    ": KHR_lights_punctual.light is not a light index"};
        d.light = li.Get<int>();
      }
      if (n.camera >= static_cast<int>(scene.cameras.size()))
        throw Bad{"node " + std::to_string(i) + " names a missing camera"};
      d.camera = n.camera;
      for (int c : n.children) {
        if (c < 0 || c >= static_cast<int>(model.nodes.size()))
          throw Bad{"node " + std::to_string(c) + " does not exist"};
        d.children.push_back(c);
      }
      scene.nodes.push_back(std::move(d));
    }
    // Bounds, and a check that the hierarchy is a tree of bounded depth.
    std::function<void(int, const glm::mat4&, int)> visit = [&](int ni, const glm::mat4& parent,
                                                                int depth) {
      if (ni < 0 || ni >= static_cast<int>(scene.nodes.size()))
        throw Bad{"node " + std::to_string(ni) + " does not exist"};
      if (depth > 64) throw Bad{"node hierarchy deeper than 64 (a cycle?)"};
      const NodeData& node = scene.nodes[static_cast<size_t>(ni)];
      ++scene.nodes_visited;
      glm::mat4 world = parent * trs(node);
      for (int mi : node.meshes)
        for (const auto& p : scene.meshes[static_cast<size_t>(mi)].positions) {
          glm::vec3 w = glm::vec3(world * glm::vec4(p, 1));
          scene.min = first ? w : glm::min(scene.min, w);
          scene.max = first ? w : glm::max(scene.max, w);
          first = false;
        }
      for (int c : node.children) visit(c, world, depth + 1);
    };
    int si = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (model.scenes.empty()) {
      for (size_t i = 0; i < model.nodes.size(); ++i) scene.roots.push_back(static_cast<int>(i));
    } else {
      if (si >= static_cast<int>(model.scenes.size()))
        throw Bad{"the default scene does not exist"};
      scene.roots = model.scenes[static_cast<size_t>(si)].nodes;
    }
    for (int n : scene.roots) visit(n, glm::mat4(1), 0);
  } catch (const Bad& b) {
    if (error) *error = path + ": " + b.what;
    return std::nullopt;
  }
  return scene;
}

}  // namespace glcave::host
