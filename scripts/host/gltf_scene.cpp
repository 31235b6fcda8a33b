#include "scripts/host/gltf_scene.h"

#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cstring>
#include <functional>

namespace glcave::host {
namespace {

struct Bad {
  std::string what;
};

// A typed view of an accessor, with every byte range checked.
template <class T>
std::vector<T> readAccessor(const tinygltf::Model& m, int index, int components, int type_code,
                            const char* what) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) + " does not exist"};
  const auto& a = m.accessors[static_cast<size_t>(index)];
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size()))
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) + " has no buffer view"};
  const auto& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size()))
    throw Bad{std::string(what) + ": buffer view " + std::to_string(a.bufferView) +
              " has no buffer"};
  const auto& b = m.buffers[static_cast<size_t>(v.buffer)];
  int comp_bytes = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  int ncomp = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (a.componentType != type_code || ncomp != components)
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) +
              " has an unsupported type"};
  size_t elem = static_cast<size_t>(comp_bytes) * static_cast<size_t>(ncomp);
  size_t stride = v.byteStride ? v.byteStride : elem;
  size_t start = v.byteOffset + a.byteOffset;
  size_t end = a.count ? start + stride * (a.count - 1) + elem : start;
  if (end > v.byteOffset + v.byteLength || v.byteOffset + v.byteLength > b.data.size())
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) +
              " reaches past its buffer (" + std::to_string(end) + " > " +
              std::to_string(b.data.size()) + " bytes)"};
  std::vector<T> out(a.count * static_cast<size_t>(components));
  for (size_t i = 0; i < a.count; ++i)
    std::memcpy(&out[i * static_cast<size_t>(components)], b.data.data() + start + i * stride,
                elem);
  return out;
}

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

glm::mat4 localMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 d;
    for (int i = 0; i < 16; ++i) glm::value_ptr(d)[i] = n.matrix[static_cast<size_t>(i)];
    return glm::mat4(d);
  }
  glm::mat4 t(1), r(1), s(1);
  if (n.translation.size() == 3)
    t = glm::translate(glm::mat4(1),
                       glm::vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    r = glm::mat4_cast(glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]),
                                 float(n.rotation[2])));
  if (n.scale.size() == 3)
    s = glm::scale(glm::mat4(1), glm::vec3(n.scale[0], n.scale[1], n.scale[2]));
  return t * r * s;
}

}  // namespace

std::optional<SceneData> loadGltf(const std::string& path, std::string* error) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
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
    std::function<void(int, const glm::mat4&, int)> visit = [&](int ni, const glm::mat4& parent,
                                                                int depth) {
      if (ni < 0 || ni >= static_cast<int>(model.nodes.size()))
        throw Bad{"node " + std::to_string(ni) + " does not exist"};
      if (depth > 64) throw Bad{"node hierarchy deeper than 64 (a cycle?)"};
      const auto& node = model.nodes[static_cast<size_t>(ni)];
      ++scene.nodes;
      glm::mat4 world = parent * localMatrix(node);
      glm::mat3 normal_m = glm::transpose(glm::inverse(glm::mat3(world)));
      if (node.mesh >= 0) {
        if (node.mesh >= static_cast<int>(model.meshes.size()))
          throw Bad{"node " + std::to_string(ni) + " names a missing mesh"};
        for (const auto& prim : model.meshes[static_cast<size_t>(node.mesh)].primitives) {
          if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
          auto it = prim.attributes.find("POSITION");
          if (it == prim.attributes.end()) throw Bad{"a primitive has no POSITION"};
          MeshData mesh;
          auto p =
              readAccessor<float>(model, it->second, 3, TINYGLTF_COMPONENT_TYPE_FLOAT, "POSITION");
          for (size_t i = 0; i + 2 < p.size(); i += 3) {
            glm::vec3 w = glm::vec3(world * glm::vec4(p[i], p[i + 1], p[i + 2], 1));
            mesh.positions.push_back(w);
            scene.min = first ? w : glm::min(scene.min, w);
            scene.max = first ? w : glm::max(scene.max, w);
            first = false;
          }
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
              mesh.normals.push_back(
                  glm::normalize(normal_m * glm::vec3(nv[i], nv[i + 1], nv[i + 2])));
          }
          if (mesh.normals.size() != mesh.positions.size()) {  // flat normals from the faces
            mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
            for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
              glm::vec3 a = mesh.positions[mesh.indices[t]],
                        b = mesh.positions[mesh.indices[t + 1]],
                        c = mesh.positions[mesh.indices[t + 2]];
              glm::vec3 fn = glm::cross(b - a, c - a);
              if (glm::length(fn) > 0) fn = glm::normalize(fn);
              for (int k = 0; k < 3; ++k)
                mesh.normals[mesh.indices[t + static_cast<size_t>(k)]] = fn;
            }
          }
          if (prim.material >= 0 && prim.material < static_cast<int>(model.materials.size())) {
            const auto& mat = model.materials[static_cast<size_t>(prim.material)];
            const auto& bc = mat.pbrMetallicRoughness.baseColorFactor;
            if (bc.size() == 4) mesh.base_color = glm::vec4(bc[0], bc[1], bc[2], bc[3]);
            if (mat.emissiveFactor.size() == 3)
              mesh.emissive =
                  glm::vec3(mat.emissiveFactor[0], mat.emissiveFactor[1], mat.emissiveFactor[2]);
          }
          scene.meshes.push_back(std::move(mesh));
        }
      }
      for (int c : node.children) visit(c, world, depth + 1);
    };
    int si = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (model.scenes.empty()) {
      for (size_t i = 0; i < model.nodes.size(); ++i) visit(static_cast<int>(i), glm::mat4(1), 0);
    } else {
      if (si >= static_cast<int>(model.scenes.size()))
        throw Bad{"the default scene does not exist"};
      for (int n : model.scenes[static_cast<size_t>(si)].nodes) visit(n, glm::mat4(1), 0);
    }
  } catch (const Bad& b) {
    if (error) *error = path + ": " + b.what;
    return std::nullopt;
  }
  return scene;
}

}  // namespace glcave::host
