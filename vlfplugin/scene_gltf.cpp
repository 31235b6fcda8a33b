// glTF 2.0 input of the VLF (docs/vlf.md "glTF input"): tinygltf from Debian (libtinygltf-dev)
// reads the file, buffers and images; this file maps meshes, node transforms and the
// metallic-roughness materials onto the VLF scene and material model.
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <numbers>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "vlfplugin/scene.h"
#include "vlfplugin/texture_decode.h"

namespace glcave::vlf {
namespace {

struct Bad {
  std::string what;
};

std::string oneLine(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      while (!out.empty() && out.back() == ' ') out.pop_back();
      if (!out.empty() && out.back() != ';') out += "; ";
      continue;
    }
    out += c;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

const char* modeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "points";
    case TINYGLTF_MODE_LINE:
      return "lines";
    case TINYGLTF_MODE_LINE_LOOP:
      return "line loop";
    case TINYGLTF_MODE_LINE_STRIP:
      return "line strip";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      return "triangle strip";
    case TINYGLTF_MODE_TRIANGLE_FAN:
      return "triangle fan";
  }
  return "unknown";
}

// Accessor `index` with its buffer view and buffer, each index checked, and where its `elem`-byte
// elements start and how far apart, checked to lie inside the view and the buffer. `acc` names
// it for messages ("WHAT: accessor N").
struct AccessorBytes {
  const tinygltf::Accessor& a;
  const unsigned char* data;  // the first element
  size_t stride;
  std::string acc;
};

AccessorBytes accessorBytes(
    const tinygltf::Model& m, int index, const std::string& what, const char* noun,
    const std::function<size_t(const tinygltf::Accessor&, const std::string&)>& elem_of) {
  if (index < 0 || index >= int(m.accessors.size()))
    throw Bad{what + ": accessor " + std::to_string(index) + " does not exist"};
  const auto& a = m.accessors[size_t(index)];
  std::string acc = what + ": accessor " + std::to_string(index);
  const size_t elem = elem_of(a, acc);
  if (a.bufferView < 0 || a.bufferView >= int(m.bufferViews.size()))
    throw Bad{acc + " has no buffer view"};
  const auto& v = m.bufferViews[size_t(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= int(m.buffers.size()))
    throw Bad{acc + ": buffer view " + std::to_string(a.bufferView) + " has no buffer"};
  const auto& b = m.buffers[size_t(v.buffer)];
  if (a.count > b.data.size() / elem)  // also keeps count x stride from overflowing
    throw Bad{acc + ": " + std::to_string(a.count) + " " + noun + " do not fit its buffer (" +
              std::to_string(b.data.size()) + " bytes)"};
  const size_t stride = v.byteStride ? v.byteStride : elem;
  const size_t start = v.byteOffset + a.byteOffset;
  const size_t end = a.count ? start + stride * (a.count - 1) + elem : start;
  if (v.byteOffset + v.byteLength > b.data.size() || end > v.byteOffset + v.byteLength)
    throw Bad{acc + " reaches past its buffer (" + std::to_string(end) + " > " +
              std::to_string(std::min(b.data.size(), v.byteOffset + v.byteLength)) + " bytes)"};
  return {a, b.data.data() + start, stride, std::move(acc)};
}

// Bytes of accessor `index`, every range checked; element e's components as doubles (float, or
// normalised unsigned byte/short where `normalisedOk`).
std::vector<double> readAccessor(const tinygltf::Model& m, int index, int components,
                                 bool normalisedOk, const std::string& what) {
  size_t cb = 0;
  const AccessorBytes r = accessorBytes(
      m, index, what, "elements", [&](const tinygltf::Accessor& a, const std::string& acc) {
        if (a.sparse.isSparse) throw Bad{acc + " is sparse (not supported)"};
        const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        if (ncomp != components)
          throw Bad{acc + " has " + std::to_string(ncomp) + " components, expected " +
                    std::to_string(components)};
        const bool isFloat = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
        const bool isU8 = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
        const bool isU16 = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        if (!isFloat && !(normalisedOk && a.normalized && (isU8 || isU16)))
          throw Bad{acc + " has an unsupported component type " + std::to_string(a.componentType)};
        cb = isFloat ? 4 : isU16 ? 2 : 1;
        return cb * size_t(ncomp);
      });
  const auto& a = r.a;
  const std::string& acc = r.acc;
  const bool isFloat = cb == 4, isU16 = cb == 2;
  std::vector<double> out(a.count * size_t(components));
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < components; ++c) {
      const unsigned char* p = r.data + i * r.stride + size_t(c) * cb;
      double x;
      if (isFloat) {
        float f;
        std::memcpy(&f, p, 4);
        x = f;
      } else if (isU16) {
        uint16_t u;
        std::memcpy(&u, p, 2);
        x = u / 65535.0;
      } else {
        x = p[0] / 255.0;
      }
      if (!std::isfinite(x)) throw Bad{acc + ": element " + std::to_string(i) + " is not finite"};
      out[i * size_t(components) + size_t(c)] = x;
    }
  return out;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& m, int index, const std::string& what) {
  size_t cb = 0;
  const AccessorBytes r = accessorBytes(
      m, index, what, "indices", [&](const tinygltf::Accessor& a, const std::string& acc) {
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            cb = 1;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            cb = 2;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            cb = 4;
            break;
          default:
            throw Bad{acc + " is not of an unsigned integer type"};
        }
        if (a.type != TINYGLTF_TYPE_SCALAR) throw Bad{acc + " is not scalar"};
        return cb;
      });
  std::vector<uint32_t> out(r.a.count);
  for (size_t i = 0; i < r.a.count; ++i) {
    const unsigned char* p = r.data + i * r.stride;
    uint32_t x = 0;
    std::memcpy(&x, p, cb);  // little-endian host
    out[i] = x;
  }
  return out;
}

glm::dmat4 localMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = n.matrix[size_t(i)];
    return m;
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (n.translation.size() == 3)
    t = glm::translate(glm::dmat4(1.0),
                       glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)  // glTF: x, y, z, w
    r = glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  if (n.scale.size() == 3)
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return t * r * s;
}

Texture::Wrap wrapOf(int mode) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
      return Texture::Wrap::Clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
      return Texture::Wrap::Mirror;
  }
  return Texture::Wrap::Repeat;
}

class Loader {
 public:
  Loader(const tinygltf::Model& model, Scene* scene) : m_(model), s_(*scene) {}

  void run() {
    const int si = m_.defaultScene >= 0 ? m_.defaultScene : 0;
    std::vector<int> roots;
    if (m_.scenes.empty()) {
      for (size_t i = 0; i < m_.nodes.size(); ++i) roots.push_back(int(i));
    } else {
      if (si >= int(m_.scenes.size())) throw Bad{"the default scene does not exist"};
      roots = m_.scenes[size_t(si)].nodes;
    }
    for (int r : roots) visit(r, glm::dmat4(1.0), 0);
  }

 private:
  // Texture `index` (of the model's textures) decoded as linear RGB (sRGB-decoded: base colour
  // and emissive textures are sRGB in glTF), with its sampler's wrap modes and magnification
  // filter (glTF's defaults without a sampler: repeat, linear).
  // Decoded once into the scene's textures (textures_ maps the model's index to the slot); the
  // reference holds until the next texture is decoded.
  const Texture& texture(int index, const std::string& what) {
    if (auto it = textures_.find(index); it != textures_.end())
      return s_.textures[size_t(it->second)];
    if (index < 0 || index >= int(m_.textures.size()))
      throw Bad{what + ": texture " + std::to_string(index) + " does not exist"};
    const auto& t = m_.textures[size_t(index)];
    if (t.source < 0 || t.source >= int(m_.images.size()))
      throw Bad{what + ": texture " + std::to_string(index) + " has no image"};
    const auto& im = m_.images[size_t(t.source)];
    const bool external = !im.uri.empty() && im.uri.rfind("data:", 0) != 0;
    const std::string name = external          ? im.uri
                             : im.name.empty() ? "image " + std::to_string(t.source)
                                               : im.name;
    if (im.image.empty())
      throw Bad{what + ": texture image '" + name + "' " +
                (external ? "cannot be read (missing?)" : "has no pixels")};
    std::string why;
    auto tex = textureFromPixels(im.image.data(), im.image.size(), im.width, im.height,
                                 im.component, im.bits, name, true, &why);
    if (!tex) throw Bad{what + ": " + why};
    tex->filter = Texture::Filter::Linear;
    tex->mipmaps = true;  // no sampler or no minFilter: glcave-host's default, LINEAR_MIPMAP_LINEAR
    if (t.sampler >= 0 && t.sampler < int(m_.samplers.size())) {
      const auto& sampler = m_.samplers[size_t(t.sampler)];
      tex->wrapS = wrapOf(sampler.wrapS);
      tex->wrapT = wrapOf(sampler.wrapT);
      if (sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST)
        tex->filter = Texture::Filter::Nearest;
      if (sampler.minFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ||
          sampler.minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR)
        tex->mipmaps = false;
    }
    textures_[index] = int32_t(s_.textures.size());
    s_.textures.push_back(std::move(*tex));
    return s_.textures.back();
  }

  // The texture coordinates a texture reference reads, per vertex: its TEXCOORD_n, with its
  // KHR_texture_transform applied (offset, rotation, scale as the extension's matrix
  // T(offset) R(rotation) S(scale), and its texCoord replacing the reference's). The transform
  // is affine, so applying it to the vertices is exact for the UVs interpolated over the
  // triangles. `which` names the reference in messages ("material 0 ('m') baseColorTexture").
  std::vector<glm::dvec2> texcoords(const tinygltf::Primitive& prim,
                                    const tinygltf::TextureInfo& info, size_t vertices,
                                    const std::string& what, const std::string& which) {
    int set = info.texCoord;
    glm::dmat3 transform(1.0);  // column-major: uv' = transform * (u, v, 1)
    if (auto e = info.extensions.find("KHR_texture_transform"); e != info.extensions.end()) {
      const std::string ext = which + " KHR_texture_transform";
      const tinygltf::Value& x = e->second;
      if (!x.IsObject()) throw Bad{ext + " is not an object"};
      auto pair = [&](const char* key, glm::dvec2 fallback) {
        if (!x.Has(key)) return fallback;
        const tinygltf::Value& v = x.Get(key);
        if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
          throw Bad{ext + ": " + key + " must be two numbers"};
        const glm::dvec2 out(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
        if (!std::isfinite(out.x) || !std::isfinite(out.y))
          throw Bad{ext + ": " + key + " is not finite"};
        return out;
      };
      const glm::dvec2 offset = pair("offset", glm::dvec2(0.0)),
                       scale = pair("scale", glm::dvec2(1.0));
      double rotation = 0.0;
      if (x.Has("rotation")) {
        const tinygltf::Value& v = x.Get("rotation");
        if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble()))
          throw Bad{ext + ": rotation must be a finite number"};
        rotation = v.GetNumberAsDouble();
      }
      if (x.Has("texCoord")) {
        const tinygltf::Value& v = x.Get("texCoord");
        if (!v.IsInt() || v.GetNumberAsInt() < 0)
          throw Bad{ext + ": texCoord must be an integer >= 0"};
        set = v.GetNumberAsInt();
      }
      const double c = std::cos(rotation), sn = std::sin(rotation);
      // T R S with R = [[cos, sin], [-sin, cos]] (rows), as the extension defines it.
      transform = glm::dmat3(glm::dvec3(c * scale.x, -sn * scale.x, 0.0),
                             glm::dvec3(sn * scale.y, c * scale.y, 0.0),
                             glm::dvec3(offset.x, offset.y, 1.0));
    }
    const std::string name = "TEXCOORD_" + std::to_string(set);
    auto it = prim.attributes.find(name);
    if (it == prim.attributes.end()) throw Bad{what + ": has a texture but no " + name};
    const auto uv = readAccessor(m_, it->second, 2, true, what + " " + name);
    if (uv.size() / 2 != vertices) throw Bad{what + ": " + name + " is not one per vertex"};
    std::vector<glm::dvec2> out(vertices);
    for (size_t i = 0; i < vertices; ++i) {
      out[i] = glm::dvec2(transform * glm::dvec3(uv[2 * i], uv[2 * i + 1], 1.0));
      if (!(std::abs(out[i].x) <= 1e6 && std::abs(out[i].y) <= 1e6))
        throw Bad{what + ": " + name + " " + std::to_string(i) + " lies beyond +-1e6"};
    }
    return out;
  }

  void visit(int ni, const glm::dmat4& parent, int depth) {
    if (ni < 0 || ni >= int(m_.nodes.size()))
      throw Bad{"node " + std::to_string(ni) + " does not exist"};
    if (depth > 64) throw Bad{"node hierarchy deeper than 64 (a cycle?)"};
    const auto& n = m_.nodes[size_t(ni)];
    const glm::dmat4 world = parent * localMatrix(n);
    if (n.mesh >= int(m_.meshes.size()))
      throw Bad{"node " + std::to_string(ni) + " names a missing mesh " + std::to_string(n.mesh)};
    if (n.mesh >= 0) addMesh(ni, n.mesh, world);
    for (int c : n.children) visit(c, world, depth + 1);
  }

  void addMesh(int node, int mi, const glm::dmat4& world) {
    const auto& mesh = m_.meshes[size_t(mi)];
    const std::string nodeName = m_.nodes[size_t(node)].name.empty() ? "node" + std::to_string(node)
                                                                     : m_.nodes[size_t(node)].name;
    // A mirroring transform reverses the winding; glTF keeps the front side by flipping it.
    const bool flip = glm::determinant(glm::dmat3(world)) < 0.0;
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const auto& prim = mesh.primitives[pi];
      const std::string what =
          "mesh " + std::to_string(mi) + " ('" + mesh.name + "') primitive " + std::to_string(pi);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
        throw Bad{what + ": mode " + std::to_string(prim.mode) + " (" + modeName(prim.mode) +
                  ") is not triangles; only triangle primitives are supported"};
      auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) throw Bad{what + ": no POSITION"};
      const auto p = readAccessor(m_, pos->second, 3, false, what + " POSITION");
      const size_t nv = p.size() / 3;
      std::vector<uint32_t> idx;
      if (prim.indices >= 0) {
        idx = readIndices(m_, prim.indices, what + " indices");
      } else {
        for (uint32_t i = 0; i < nv; ++i) idx.push_back(i);
      }
      if (idx.size() % 3 != 0)
        throw Bad{what + ": " + std::to_string(idx.size()) + " indices, not a multiple of 3"};
      for (uint32_t i : idx)
        if (i >= nv)
          throw Bad{what + ": index " + std::to_string(i) + " points past the " +
                    std::to_string(nv) + " vertices"};
      std::vector<glm::dvec3> wp(nv);
      for (size_t i = 0; i < nv; ++i) {
        wp[i] = glm::dvec3(world * glm::dvec4(p[3 * i], p[3 * i + 1], p[3 * i + 2], 1.0));
        if (!(std::abs(wp[i].x) < 1e30 && std::abs(wp[i].y) < 1e30 && std::abs(wp[i].z) < 1e30))
          throw Bad{what + " under node " + std::to_string(node) +
                    ": a vertex is not finite in world space (bad node transform?)"};
      }

      const auto [mat, emissionUv, albedoUv] = material(prim, wp, idx, what);
      const auto key = std::make_pair(node, mat);
      auto it = surfaceOf_.find(key);
      if (it == surfaceOf_.end()) {
        it = surfaceOf_.emplace(key, uint32_t(s_.surfaces.size())).first;
        s_.surfaces.push_back(Surface{nodeName + "/" + s_.materials[mat].name, mat});
      }
      for (size_t t = 0; t + 2 < idx.size(); t += 3) {
        Triangle tri;
        uint32_t v[3] = {idx[t], idx[t + 1], idx[t + 2]};
        if (flip) std::swap(v[1], v[2]);
        for (int k = 0; k < 3; ++k) {
          tri.p[k] = Point3f(wp[v[k]]);
          if (!emissionUv.empty()) tri.uv[k] = glm::vec2(emissionUv[v[k]]);
          if (!albedoUv.empty()) tri.uvAlbedo[k] = glm::vec2(albedoUv[v[k]]);
        }
        tri.material = mat;
        tri.surface = it->second;
        s_.triangles.push_back(tri);
      }
    }
  }

  struct PrimitiveMaterial {
    uint32_t id;
    std::vector<glm::dvec2> emissionUv, albedoUv;  // per vertex, empty without that texture
  };
  // The VLF material of a primitive (docs/vlf.md "glTF input"), and the emission and base-colour
  // textures' UVs per vertex where it has them. The base-colour texture is the diffuse albedo per
  // point (Material::albedoTexture) and, for a metallic material (m > 0), the specular
  // reflectance per point (Material::specularTexture, Ks = f m x texel); Material::ks is then the
  // base colour's mean over the primitive (texture mean per triangle weighted by world area) for
  // the per-material users, so a textured metallic glTF material gives one VLF material per
  // primitive.
  PrimitiveMaterial material(const tinygltf::Primitive& prim, const std::vector<glm::dvec3>& wp,
                             const std::vector<uint32_t>& idx, const std::string& what) {
    if (prim.material < 0) {
      if (defaultMaterial_ == UINT32_MAX) {
        defaultMaterial_ = uint32_t(s_.materials.size());
        s_.materials.push_back(
            Material{"(default)", Color3f(0.8f), Color3f(0.0f), Color3f(0.0f), 0.0f, -1, -1});
      }
      return {defaultMaterial_, {}, {}};
    }
    if (prim.material >= int(m_.materials.size()))
      throw Bad{what + ": material " + std::to_string(prim.material) + " does not exist"};
    const auto& gm = m_.materials[size_t(prim.material)];
    const std::string mw = "material " + std::to_string(prim.material) + " ('" + gm.name + "')";
    const auto& pbr = gm.pbrMetallicRoughness;
    glm::dvec3 base(1.0);
    if (pbr.baseColorFactor.size() >= 3)
      base = glm::dvec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
    const double metallic = pbr.metallicFactor, roughness = pbr.roughnessFactor;
    if (!(metallic >= 0.0 && metallic <= 1.0 && roughness >= 0.0 && roughness <= 1.0))
      throw Bad{mw + ": metallicFactor and roughnessFactor must be in 0..1"};
    for (int c = 0; c < 3; ++c)
      if (!(base[c] >= 0.0 && base[c] <= 1.0)) throw Bad{mw + ": baseColorFactor must be in 0..1"};
    glm::dvec3 emissive(0.0);
    if (gm.emissiveFactor.size() == 3)
      emissive = glm::dvec3(gm.emissiveFactor[0], gm.emissiveFactor[1], gm.emissiveFactor[2]);
    double strength = 1.0;
    if (auto e = gm.extensions.find("KHR_materials_emissive_strength");
        e != gm.extensions.end() && e->second.Has("emissiveStrength")) {
      const auto& v = e->second.Get("emissiveStrength");
      if (!v.IsNumber()) throw Bad{mw + ": emissiveStrength is not a number"};
      strength = v.GetNumberAsDouble();
    }
    for (int c = 0; c < 3; ++c)
      if (!(emissive[c] >= 0.0) || !std::isfinite(emissive[c]))
        throw Bad{mw + ": emissiveFactor must be >= 0"};
    if (!(strength >= 0.0) || !std::isfinite(strength))
      throw Bad{mw + ": emissiveStrength must be >= 0"};

    // Base-colour texture: the albedo and (metallic) the specular reflectance per point; its mean
    // over this primitive for Material::ks.
    bool perPrimitive = false;
    glm::dvec3 meanBase = base;
    std::vector<glm::dvec2> albedoUv;
    if (pbr.baseColorTexture.index >= 0) {
      const Texture& tex = texture(pbr.baseColorTexture.index, mw + " baseColorTexture");
      albedoUv = texcoords(prim, pbr.baseColorTexture, wp.size(), what, mw + " baseColorTexture");
      if (metallic > 0.0) {
        glm::dvec3 sum(0.0);
        double area = 0.0;
        for (size_t t = 0; t + 2 < idx.size(); t += 3) {
          const double a = 0.5 * glm::length(glm::cross(wp[idx[t + 1]] - wp[idx[t]],
                                                        wp[idx[t + 2]] - wp[idx[t]]));
          const glm::dvec2 c[3] = {albedoUv[idx[t]], albedoUv[idx[t + 1]], albedoUv[idx[t + 2]]};
          sum += a * tex.meanOver(c);
          area += a;
        }
        if (area > 0.0) meanBase *= sum / area;
        perPrimitive = true;
      }
    }
    Material out;
    out.name = gm.name.empty() ? "material" + std::to_string(prim.material) : gm.name;
    out.kd = Color3f(base * (1.0 - metallic));
    out.ks = Color3f(meanBase * metallic);
    out.ke = Color3f(emissive * strength);
    if (out.specular()) {
      // Roughness r: GGX/Beckmann alpha = r^2, Phong-about-the-mirror-direction exponent
      // 1 / (2 alpha^2) - 1/2 (the Blinn-Phong half-vector exponent 2 / alpha^2 - 2, over 4);
      // at or above kMirrorNs (r <= 0.1495) a perfect mirror.
      const double alpha = roughness * roughness;
      const double ns = alpha > 0.0 ? 1.0 / (2.0 * alpha * alpha) - 0.5 : 1e30;
      out.ns = float(std::clamp(ns, 1.0, double(Material::kMirrorNs)));
    }
    std::vector<glm::dvec2> emissionUv;
    if (gm.emissiveTexture.index >= 0 && out.emissive()) {
      texture(gm.emissiveTexture.index, mw + " emissiveTexture");
      emissionUv = texcoords(prim, gm.emissiveTexture, wp.size(), what, mw + " emissiveTexture");
    }
    // The texture's UVs stay for the specular texture of a metal (perPrimitive); a pure metal has
    // no diffuse albedo texture.
    const bool albedoTextured = !albedoUv.empty() && out.kd != Color3f(0.0f);
    if (!albedoTextured && !perPrimitive) albedoUv.clear();
    // One VLF material per glTF material, unless Ks was averaged per primitive.
    if (!perPrimitive)
      if (auto it = materialOf_.find(prim.material); it != materialOf_.end())
        return {it->second, std::move(emissionUv), std::move(albedoUv)};
    if (!emissionUv.empty()) out.emissionTexture = sceneTexture(gm.emissiveTexture.index);
    if (albedoTextured) out.albedoTexture = sceneTexture(pbr.baseColorTexture.index);
    if (perPrimitive && out.specular()) {
      out.specularTexture = sceneTexture(pbr.baseColorTexture.index);
      out.ksFactor = Color3f(base * metallic);
    }
    const uint32_t id = uint32_t(s_.materials.size());
    s_.materials.push_back(out);
    if (!perPrimitive) materialOf_[prim.material] = id;
    return {id, std::move(emissionUv), std::move(albedoUv)};
  }

  // The Scene::textures slot of decoded model texture `ti`.
  int32_t sceneTexture(int ti) const { return textures_.at(ti); }

  const tinygltf::Model& m_;
  Scene& s_;
  std::map<int, int32_t> textures_;     // model texture index -> Scene::textures (decoded)
  std::map<int, uint32_t> materialOf_;  // glTF material -> VLF material (not per primitive)
  std::map<std::pair<int, uint32_t>, uint32_t> surfaceOf_;  // (node, material) -> surface
  uint32_t defaultMaterial_ = UINT32_MAX;
};

}  // namespace

std::optional<Scene> loadGltf(const std::string& path, std::string* error, std::string* warning) {
  auto fail = [&](const std::string& why) -> std::optional<Scene> {
    if (error) *error = path + ": " + oneLine(why);
    return std::nullopt;
  };
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool binary = path.size() > 4 && (path.compare(path.size() - 4, 4, ".glb") == 0 ||
                                          path.compare(path.size() - 4, 4, ".GLB") == 0);
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) return fail(err.empty() ? "cannot load the glTF file" : err);
  Scene scene;
  try {
    Loader(model, &scene).run();
  } catch (const Bad& b) {
    return fail(b.what);
  }
  if (std::string why = scene.finishLoad(path, warning); !why.empty()) return fail(why);
  return scene;
}

}  // namespace glcave::vlf
