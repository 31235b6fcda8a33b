#include "avatar/skin_mesh.h"

#include <algorithm>
#include <unordered_map>

namespace glcave::avatar {

float SkinMesh::size() const {
  if (vertices.empty()) return 0;
  glm::vec3 lo = vertices[0].position, hi = lo;
  for (const auto& v : vertices) lo = glm::min(lo, v.position), hi = glm::max(hi, v.position);
  return glm::length(hi - lo);
}

void skinOnCpu(const SkinMesh& mesh, const std::vector<Mat3x4>& palette, Skinning mode,
               std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals) {
  std::vector<DualQuat> dq;
  if (mode == Skinning::Dqs)
    for (const auto& m : palette) dq.push_back(DualQuat::fromRigid(m));
  positions->resize(mesh.vertices.size());
  normals->resize(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const SkinVertex& v = mesh.vertices[i];
    bool ok = !palette.empty();
    for (int k = 0; k < 4; ++k)
      if (v.influences.weight[k] > 0 && static_cast<size_t>(v.influences.bone[k]) >= palette.size())
        ok = false;
    glm::vec3 p = v.position, n = v.normal;
    if (ok && mode == Skinning::Dqs) {
      const DualQuat c = blendDqs(dq.data(), v.influences);
      p = c.transformPoint(v.position);
      n = c.transformVector(v.normal);
    } else if (ok) {
      p = skinLbs(palette.data(), v.influences, v.position);
      // LBS of a vector: the translations cancel in the difference.
      n = skinLbs(palette.data(), v.influences, v.position + v.normal) - p;
    }
    const float len = glm::length(n);
    (*positions)[i] = p;
    (*normals)[i] = len > 1e-12f ? n / len : glm::vec3(0, 1, 0);
  }
}

bool splitPalettes(const SkinMesh& mesh, int max_bones, std::vector<PaletteBatch>* batches,
                   std::string* error) {
  batches->clear();
  for (size_t p = 0; p < mesh.parts.size(); ++p) {
    const auto& idx = mesh.parts[p].indices;
    PaletteBatch cur;
    cur.part = static_cast<int>(p);
    std::unordered_map<int, int> slot_of;            // bone -> slot in cur
    std::unordered_map<uint32_t, uint32_t> vert_of;  // mesh vertex -> cur vertex
    auto flush = [&] {
      if (!cur.indices.empty()) batches->push_back(std::move(cur));
      cur = PaletteBatch();
      cur.part = static_cast<int>(p);
      slot_of.clear();
      vert_of.clear();
    };
    auto bonesNeeded = [&](size_t t) {  // bones triangle t adds to the current batch
      std::vector<int> need;
      for (int k = 0; k < 3; ++k) {
        const auto& in = mesh.vertices[idx[t + k]].influences;
        for (int j = 0; j < 4; ++j)
          if (in.weight[j] != 0 && !slot_of.count(in.bone[j]) &&
              std::find(need.begin(), need.end(), in.bone[j]) == need.end())
            need.push_back(in.bone[j]);
      }
      return need;
    };
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      std::vector<int> need = bonesNeeded(t);
      if (cur.bones.size() + need.size() > static_cast<size_t>(max_bones)) {
        flush();
        need = bonesNeeded(t);
        if (need.size() > static_cast<size_t>(max_bones)) {
          *error = "triangle " + std::to_string(t / 3) + " of part " + std::to_string(p) +
                   " needs " + std::to_string(need.size()) + " bones, the palette holds " +
                   std::to_string(max_bones);
          return false;
        }
      }
      for (int b : need) {
        slot_of[b] = static_cast<int>(cur.bones.size());
        cur.bones.push_back(b);
      }
      for (int k = 0; k < 3; ++k) {
        const uint32_t mv = idx[t + k];
        auto it = vert_of.find(mv);
        if (it == vert_of.end()) {
          SkinVertex v = mesh.vertices[mv];
          for (int j = 0; j < 4; ++j)
            v.influences.bone[j] = v.influences.weight[j] != 0 ? slot_of[v.influences.bone[j]] : 0;
          it = vert_of.emplace(mv, static_cast<uint32_t>(cur.vertices.size())).first;
          cur.vertices.push_back(v);
          cur.source.push_back(mv);
        }
        cur.indices.push_back(it->second);
      }
    }
    flush();
  }
  return true;
}

}  // namespace glcave::avatar
