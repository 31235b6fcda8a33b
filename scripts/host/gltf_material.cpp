// glTF 2.0 metallic-roughness materials (section 3.9) for glcave-host: the factors, the five
// textures with their samplers and texture-coordinate sets, and the tangents a normal texture
// needs (TANGENT, or derived from the texture coordinates).
#include "scripts/host/gltf_material.h"

#include <cmath>

namespace glcave::host {

const char* textureSlotName(int slot) {
  switch (slot) {
    case kBaseColorTex:
      return "baseColorTexture";
    case kMetalRoughTex:
      return "metallicRoughnessTexture";
    case kNormalTex:
      return "normalTexture";
    case kOcclusionTex:
      return "occlusionTexture";
    case kEmissiveTex:
      return "emissiveTexture";
  }
  return "?";
}

std::vector<glm::vec4> deriveTangents(const MeshData& m, int uv) {
  const size_t n = m.positions.size();
  const auto& tc = m.texcoords[uv];
  std::vector<glm::vec3> t(n, glm::vec3(0)), b(n, glm::vec3(0));
  if (tc.size() == n)
    for (size_t k = 0; k + 2 < m.indices.size(); k += 3) {
      const uint32_t i[3] = {m.indices[k], m.indices[k + 1], m.indices[k + 2]};
      const glm::vec3 e1 = m.positions[i[1]] - m.positions[i[0]],
                      e2 = m.positions[i[2]] - m.positions[i[0]];
      const glm::vec2 d1 = tc[i[1]] - tc[i[0]], d2 = tc[i[2]] - tc[i[0]];
      const float det = d1.x * d2.y - d2.x * d1.y;
      if (!(std::fabs(det) > 1e-20f)) continue;  // no area in texture space
      // [e1 e2] = [dP/du dP/dv] [d1 d2]: invert the 2x2 texture-space matrix.
      glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) / det, dpdv = (e2 * d1.x - e1 * d2.x) / det;
      const float area = glm::length(glm::cross(e1, e2));
      if (!(glm::length(dpdu) > 0) || !(glm::length(dpdv) > 0) || !std::isfinite(area)) continue;
      dpdu = glm::normalize(dpdu) * area;
      dpdv = glm::normalize(dpdv) * area;
      for (uint32_t v : i) {
        t[v] += dpdu;
        b[v] -= dpdv;  // the image's up is -v
      }
    }
  std::vector<glm::vec4> out(n);
  for (size_t v = 0; v < n; ++v) {
    const glm::vec3 nv = v < m.normals.size() ? m.normals[v] : glm::vec3(0, 0, 1);
    glm::vec3 tv = t[v] - nv * glm::dot(nv, t[v]);
    if (!(glm::length(tv) > 1e-12f)) {  // any direction perpendicular to the normal
      glm::vec3 any = std::fabs(nv.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
      tv = any - nv * glm::dot(nv, any);
    }
    tv = glm::normalize(tv);
    out[v] = glm::vec4(tv, glm::dot(glm::cross(nv, tv), b[v]) < 0 ? -1.0f : 1.0f);
  }
  return out;
}

namespace gltf {

void readMaterial(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                  const std::string& where, MeshData* mesh) {
  if (prim.material < 0) return;
  if (prim.material >= static_cast<int>(model.materials.size()))
    throw Bad{where + ": material " + std::to_string(prim.material) + " does not exist"};
  const auto& mat = model.materials[static_cast<size_t>(prim.material)];
  const std::string what = "material " + std::to_string(prim.material) + " ('" + mat.name + "')";
  const auto& pbr = mat.pbrMetallicRoughness;
  const auto& bc = pbr.baseColorFactor;
  if (bc.size() == 4) mesh->base_color = glm::vec4(bc[0], bc[1], bc[2], bc[3]);
  mesh->metallic = static_cast<float>(pbr.metallicFactor);
  mesh->roughness = static_cast<float>(pbr.roughnessFactor);
  if (!(mesh->metallic >= 0 && mesh->metallic <= 1 && mesh->roughness >= 0 && mesh->roughness <= 1))
    throw Bad{what + ": metallicFactor and roughnessFactor must be in 0..1"};
  if (mat.emissiveFactor.size() == 3)
    mesh->emissive = glm::vec3(mat.emissiveFactor[0], mat.emissiveFactor[1], mat.emissiveFactor[2]);
  mesh->normal_scale = static_cast<float>(mat.normalTexture.scale);
  mesh->occlusion_strength = static_cast<float>(mat.occlusionTexture.strength);
  if (!std::isfinite(mesh->normal_scale))
    throw Bad{what + ": normalTexture.scale is not a finite number"};
  if (!(mesh->occlusion_strength >= 0 && mesh->occlusion_strength <= 1))
    throw Bad{what + ": occlusionTexture.strength must be in 0..1"};

  struct Use {
    int index, tex_coord;
  };
  const Use uses[kTexSlots] = {
      {pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord},
      {pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord},
      {mat.normalTexture.index, mat.normalTexture.texCoord},
      {mat.occlusionTexture.index, mat.occlusionTexture.texCoord},
      {mat.emissiveTexture.index, mat.emissiveTexture.texCoord}};
  int sets[2] = {-1, -1}, first_user[2] = {-1, -1};  // the TEXCOORD_n of each slot, who uses it
  for (int s = 0; s < kTexSlots; ++s) {
    const Use& u = uses[s];
    if (u.index < 0) continue;
    const std::string prop = what + ": " + textureSlotName(s);
    if (u.index >= static_cast<int>(model.textures.size()))
      throw Bad{prop + " names texture " + std::to_string(u.index) + ", but the file has " +
                std::to_string(model.textures.size()) +
                (model.textures.size() == 1 ? " texture" : " textures")};
    const auto& tex = model.textures[static_cast<size_t>(u.index)];
    if (tex.source < 0 || tex.source >= static_cast<int>(model.images.size()))
      throw Bad{"texture " + std::to_string(u.index) + " has no image"};
    if (u.tex_coord < 0)
      throw Bad{prop + ": texCoord " + std::to_string(u.tex_coord) + " is negative"};
    TextureRef& ref = mesh->maps[s];
    ref.image = tex.source;
    if (u.tex_coord == sets[0] || sets[0] < 0) {
      ref.uv = 0;
    } else if (u.tex_coord == sets[1] || sets[1] < 0) {
      ref.uv = 1;
    } else {
      throw Bad{what + ": its textures use three texture-coordinate sets (TEXCOORD_" +
                std::to_string(sets[0]) + ", _" + std::to_string(sets[1]) + ", _" +
                std::to_string(u.tex_coord) + "); the host reads two per primitive"};
    }
    if (sets[ref.uv] < 0) sets[ref.uv] = u.tex_coord, first_user[ref.uv] = s;
    if (tex.sampler >= 0 && tex.sampler < static_cast<int>(model.samplers.size())) {
      const auto& sm = model.samplers[static_cast<size_t>(tex.sampler)];
      ref.wrap_s = sm.wrapS;
      ref.wrap_t = sm.wrapT;
      if (sm.minFilter > 0) ref.min_filter = sm.minFilter;
      if (sm.magFilter > 0) ref.mag_filter = sm.magFilter;
    }
  }
  for (int k = 0; k < 2; ++k) {
    if (sets[k] < 0) continue;
    const std::string set = "TEXCOORD_" + std::to_string(sets[k]);
    auto tc = prim.attributes.find(set);
    if (tc == prim.attributes.end())
      throw Bad{what + ": " + textureSlotName(first_user[k]) + " reads " + set + ", but " + where +
                " has no " + set};
    auto uv = readAccessor<float>(model, tc->second, 2, TINYGLTF_COMPONENT_TYPE_FLOAT, set.c_str());
    if (uv.size() / 2 != mesh->positions.size()) throw Bad{set + ": not one coordinate per vertex"};
    for (size_t i = 0; i + 1 < uv.size(); i += 2) mesh->texcoords[k].emplace_back(uv[i], uv[i + 1]);
  }
  if (mesh->maps[kNormalTex].image < 0) return;
  if (auto t = prim.attributes.find("TANGENT"); t != prim.attributes.end()) {
    auto tv = readAccessor<float>(model, t->second, 4, TINYGLTF_COMPONENT_TYPE_FLOAT, "TANGENT");
    if (tv.size() / 4 != mesh->positions.size())
      throw Bad{where + ": TANGENT: not one tangent per vertex"};
    for (size_t i = 0; i + 3 < tv.size(); i += 4) {
      glm::vec3 d(tv[i], tv[i + 1], tv[i + 2]);
      if (!(glm::length(d) > 0) || !std::isfinite(glm::length(d)))
        throw Bad{where + ": TANGENT " + std::to_string(i / 4) + " is not a direction"};
      mesh->tangents.emplace_back(glm::normalize(d), tv[i + 3] < 0 ? -1.0f : 1.0f);
    }
  } else {
    mesh->tangents = deriveTangents(*mesh, mesh->maps[kNormalTex].uv);
  }
}

}  // namespace gltf
}  // namespace glcave::host
