#include "avatar/assimp_character.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cal3d/cal3d.h>
#include <cal3d/corekeyframe.h>
#include <cal3d/coretrack.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <map>
#include <set>

namespace fs = std::filesystem;

namespace glcave::avatar {

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

glm::mat4 toGlm(const aiMatrix4x4& a) {  // assimp is row-major, glm column-major
  glm::mat4 g;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g[c][r] = a[static_cast<unsigned>(r)][c];
  return g;
}

CalQuaternion toCal(const glm::quat& g) {  // the inverse of fromCal (cal3d_character.h)
  return CalQuaternion(-g.x, -g.y, -g.z, g.w);
}

// A rigid transform: rotation and translation (*r, *t always set: the rotation of the
// normalised columns). False when the linear part scales (by more than 1 %) or mirrors;
// *scale gets the column lengths.
bool rigid(const glm::mat4& m, glm::quat* r, glm::vec3* t, glm::vec3* scale) {
  glm::mat3 l(m);
  *scale = {glm::length(l[0]), glm::length(l[1]), glm::length(l[2])};
  *t = glm::vec3(m[3]);
  bool ok = glm::determinant(l) > 0;
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs((*scale)[k] - 1) < 1e-2f)) ok = false;
    if ((*scale)[k] > 0) l[k] /= (*scale)[k];
  }
  const glm::quat q = glm::quat_cast(l);
  const float n = glm::length(q);
  *r = n > 0 && std::isfinite(n) ? q / n : glm::quat(1, 0, 0, 0);
  return ok;
}

std::string vec3Text(const glm::vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
  return b;
}

std::string meshName(const aiMesh* m, unsigned i) {
  return m->mName.length ? "mesh '" + std::string(m->mName.C_Str()) + "'"
                         : "mesh " + std::to_string(i);
}

void collectGlobals(const aiNode* n, const glm::mat4& parent,
                    std::map<const aiNode*, glm::mat4>* out) {
  const glm::mat4 g = parent * toGlm(n->mTransformation);
  (*out)[n] = g;
  for (unsigned i = 0; i < n->mNumChildren; ++i) collectGlobals(n->mChildren[i], g, out);
}

void collectMeshNodes(const aiNode* n, std::map<unsigned, std::vector<const aiNode*>>* out) {
  for (unsigned i = 0; i < n->mNumMeshes; ++i) (*out)[n->mMeshes[i]].push_back(n);
  for (unsigned i = 0; i < n->mNumChildren; ++i) collectMeshNodes(n->mChildren[i], out);
}

// The skeleton's nodes in depth-first order (parents first).
void orderSkeleton(const aiNode* n, const std::set<const aiNode*>& in,
                   std::vector<const aiNode*>* out) {
  if (in.count(n)) out->push_back(n);
  for (unsigned i = 0; i < n->mNumChildren; ++i) orderSkeleton(n->mChildren[i], in, out);
}

glm::vec3 samplePosition(const aiNodeAnim* ch, double t) {
  const unsigned n = ch->mNumPositionKeys;
  const aiVectorKey* k = ch->mPositionKeys;
  auto v = [](const aiVector3D& a) { return glm::vec3(a.x, a.y, a.z); };
  if (t <= k[0].mTime) return v(k[0].mValue);
  for (unsigned i = 1; i < n; ++i)
    if (t <= k[i].mTime) {
      const double span = k[i].mTime - k[i - 1].mTime;
      const float f = span > 0 ? static_cast<float>((t - k[i - 1].mTime) / span) : 1.f;
      return glm::mix(v(k[i - 1].mValue), v(k[i].mValue), f);
    }
  return v(k[n - 1].mValue);
}

glm::quat sampleRotation(const aiNodeAnim* ch, double t) {
  const unsigned n = ch->mNumRotationKeys;
  const aiQuatKey* k = ch->mRotationKeys;
  auto q = [](const aiQuaternion& a) { return glm::normalize(glm::quat(a.w, a.x, a.y, a.z)); };
  if (t <= k[0].mTime) return q(k[0].mValue);
  for (unsigned i = 1; i < n; ++i)
    if (t <= k[i].mTime) {
      const double span = k[i].mTime - k[i - 1].mTime;
      const float f = span > 0 ? static_cast<float>((t - k[i - 1].mTime) / span) : 1.f;
      return glm::slerp(q(k[i - 1].mValue), q(k[i].mValue), f);  // shortest arc
    }
  return q(k[n - 1].mValue);
}

struct Influence {
  int bone;
  float weight;
};

}  // namespace

bool parseAssimpOptions(const std::string& text, AssimpOptions* out, std::string* error) {
  size_t at = 0;
  while (at <= text.size()) {
    size_t end = text.find(',', at);
    if (end == std::string::npos) end = text.size();
    std::string item = text.substr(at, end - at);
    at = end + 1;
    item.erase(0, item.find_first_not_of(" \t"));
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.pop_back();
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "up") {
      if (value != "y" && value != "z")
        return *error = "option up='" + value + "': expected y or z", false;
      out->up = value;
    } else if (key == "scale") {
      char* e = nullptr;
      const float s = std::strtof(value.c_str(), &e);
      if (value.empty() || *e || !(s > 0) || !std::isfinite(s))
        return *error = "option scale='" + value + "': expected a positive number", false;
      out->scale = s;
    } else if (key == "ground") {
      if (eq != std::string::npos && value != "0" && value != "1")
        return *error = "option ground='" + value + "': expected 0 or 1 (or ground alone)", false;
      out->ground = eq == std::string::npos || value == "1";
    } else {
      return *error = "unknown option '" + item + "' (expected up=y|z, scale=S, ground)", false;
    }
  }
  return true;
}

const char* assimpSkinFormats() {
  return ".x .fbx .dae .smd .md5mesh .ms3d .b3d .iqm .blend";
}

bool isAssimpSkinFormat(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  for (const char* e :
       {".x", ".fbx", ".dae", ".smd", ".md5mesh", ".ms3d", ".b3d", ".iqm", ".blend"})
    if (ext == e) return true;
  return false;
}

unsigned assimpImportFlags() {
  return aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
         aiProcess_ValidateDataStructure;
}

std::unique_ptr<Cal3dCharacter> loadAssimp(const std::string& path, const AssimpOptions& options,
                                           std::string* error) {
  auto fail = [&](const std::string& why) {
    *error = path + ": " + why;
    return nullptr;
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) return fail("file not found");
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0)
    return fail("file is empty or not a regular file");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, assimpImportFlags());
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    std::string why = importer.GetErrorString();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    for (auto& c : why)
      if (c == '\n' || c == '\r') c = ' ';
    return fail("assimp cannot read it: " + (why.empty() ? std::string("incomplete scene") : why));
  }
  std::vector<std::string> warnings;
  auto warn = [&](const std::string& w) { warnings.push_back(path + ": " + w); };

  std::map<const aiNode*, glm::mat4> global;
  collectGlobals(scene->mRootNode, glm::mat4(1), &global);
  std::map<unsigned, std::vector<const aiNode*>> mesh_nodes;
  collectMeshNodes(scene->mRootNode, &mesh_nodes);

  // The skinned meshes, and the nodes their bones name.
  std::vector<unsigned> skinned;
  std::set<const aiNode*> in_skeleton;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* m = scene->mMeshes[mi];
    if (m->mNumBones == 0 || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) {
      warn(meshName(m, mi) + " has no bones (or no triangles); left out");
      continue;
    }
    if (mesh_nodes[mi].empty()) {
      warn(meshName(m, mi) + " is on no node; left out");
      continue;
    }
    if (mesh_nodes[mi].size() > 1)
      warn(meshName(m, mi) + " is on " + std::to_string(mesh_nodes[mi].size()) +
           " nodes; skinned once, on the first");
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const aiNode* n = scene->mRootNode->FindNode(m->mBones[b]->mName);
      if (!n)
        return fail(meshName(m, mi) + ": bone '" + m->mBones[b]->mName.C_Str() +
                    "' names no node of the scene");
      for (; n && n != scene->mRootNode; n = n->mParent) in_skeleton.insert(n);
    }
    skinned.push_back(mi);
  }
  if (skinned.empty())
    return fail("no skinned mesh (none of its " + std::to_string(scene->mNumMeshes) +
                " meshes has bones)");
  std::vector<const aiNode*> nodes;
  orderSkeleton(scene->mRootNode, in_skeleton, &nodes);
  std::map<const aiNode*, int> bone_id;
  for (size_t i = 0; i < nodes.size(); ++i) bone_id[nodes[i]] = static_cast<int>(i);

  // The model frame: up axis, then (ground) the rest pose's lowest vertex moved to y = 0.
  glm::mat4 model(1);
  if (options.up == "z")
    model = glm::rotate(glm::mat4(1), -glm::half_pi<float>(), glm::vec3(1, 0, 0));
  if (options.ground) {
    float low = std::numeric_limits<float>::max();
    for (unsigned mi : skinned) {
      const aiMesh* m = scene->mMeshes[mi];
      std::vector<glm::vec3> p(m->mNumVertices, glm::vec3(0));
      std::vector<float> sum(m->mNumVertices, 0.f);
      for (unsigned b = 0; b < m->mNumBones; ++b) {
        const aiBone* bone = m->mBones[b];
        const glm::mat4 skin =
            model * global[scene->mRootNode->FindNode(bone->mName)] * toGlm(bone->mOffsetMatrix);
        for (unsigned w = 0; w < bone->mNumWeights; ++w) {
          const aiVertexWeight& vw = bone->mWeights[w];
          if (vw.mVertexId >= m->mNumVertices || !(vw.mWeight > 0)) continue;  // reported below
          const aiVector3D& v = m->mVertices[vw.mVertexId];
          p[vw.mVertexId] += vw.mWeight * glm::vec3(skin * glm::vec4(v.x, v.y, v.z, 1));
          sum[vw.mVertexId] += vw.mWeight;
        }
      }
      const glm::mat4 bind = model * global[mesh_nodes[mi][0]];
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        const aiVector3D& a = m->mVertices[v];
        // Unweighted vertices stay at bind; the others as renormalised below.
        const glm::vec3 q =
            sum[v] > 0 ? p[v] / sum[v] : glm::vec3(bind * glm::vec4(a.x, a.y, a.z, 1));
        low = std::min(low, q.y);
      }
    }
    model = glm::translate(glm::mat4(1), glm::vec3(0, -low, 0)) * model;
  }
  const glm::mat4 model_inv = glm::inverse(model);

  // Bones: rest pose from the nodes (the skeleton's roots carry the model frame and the scene
  // root's transform).
  const glm::mat4 root_frame = model * toGlm(scene->mRootNode->mTransformation);
  auto localOf = [&](const aiNode* n, const glm::mat4& local) {
    return bone_id.count(n->mParent) ? local : root_frame * local;
  };
  CalCoreSkeletonPtr skel = new CalCoreSkeleton();
  for (const aiNode* n : nodes) {
    glm::quat r;
    glm::vec3 t, s;
    if (!rigid(localOf(n, toGlm(n->mTransformation)), &r, &t, &s))
      return fail(std::string("node '") + n->mName.C_Str() + "' scales by " + vec3Text(s) +
                  " or mirrors; Cal3D bones are rigid (rotation and translation only)");
    auto* b = new CalCoreBone(n->mName.C_Str());
    const int parent = bone_id.count(n->mParent) ? bone_id[n->mParent] : -1;
    b->setParentId(parent);
    b->setTranslation(CalVector(t.x, t.y, t.z));
    b->setRotation(toCal(r));
    b->setCoreSkeleton(skel.get());
    const int id = skel->addCoreBone(b);
    skel->mapCoreBoneName(id, b->getName());
    if (parent >= 0) skel->getCoreBone(parent)->addChildId(id);
  }
  skel->calculateState();

  // Bone spaces: bone space from model space at bind, offset * inverse(mesh node) *
  // inverse(model frame); bones that skin nothing get the inverse of their rest pose.
  std::vector<bool> bound(nodes.size(), false);
  std::vector<glm::mat4> bind(nodes.size());
  std::vector<std::string> bound_by(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) bind[i] = glm::inverse(model * global[nodes[i]]);
  for (unsigned mi : skinned) {
    const aiMesh* m = scene->mMeshes[mi];
    const glm::mat4 mesh_inv = glm::inverse(global[mesh_nodes[mi][0]]);
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const int id = bone_id[scene->mRootNode->FindNode(m->mBones[b]->mName)];
      const glm::mat4 bs = toGlm(m->mBones[b]->mOffsetMatrix) * mesh_inv * model_inv;
      if (bound[static_cast<size_t>(id)]) {
        float d = 0;
        for (int c = 0; c < 4; ++c)
          d = std::max(d, glm::length(bs[c] - bind[static_cast<size_t>(id)][c]));
        if (d > 1e-4f)
          warn("bone '" + std::string(m->mBones[b]->mName.C_Str()) + "': " + meshName(m, mi) +
               " binds it elsewhere than " + bound_by[static_cast<size_t>(id)] + "; using " +
               bound_by[static_cast<size_t>(id)] + "'s");
        continue;
      }
      bound[static_cast<size_t>(id)] = true;
      bound_by[static_cast<size_t>(id)] = meshName(m, mi);
      bind[static_cast<size_t>(id)] = bs;
    }
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    glm::quat r;
    glm::vec3 t, s;
    if (!rigid(bind[i], &r, &t, &s))
      return fail(std::string("bone '") + nodes[i]->mName.C_Str() +
                  "': its offset matrix scales by " + vec3Text(s) +
                  " or mirrors; Cal3D bone spaces are rigid");
    CalCoreBone* b = skel->getCoreBone(static_cast<int>(i));
    b->setRotationBoneSpace(toCal(r));
    b->setTranslationBoneSpace(CalVector(t.x, t.y, t.z));
  }

  auto core = std::make_unique<CalCoreModel>("assimp");
  core->setCoreSkeleton(skel.get());
  Cal3dCharacter::InMemory what;
  what.warnings = warnings;  // the ones so far; meshes and animations add theirs below
  auto mwarn = [&](const std::string& w) { what.warnings.push_back(path + ": " + w); };

  // Materials: every one of the file's, by index (diffuse colour; a diffuse texture file).
  const std::string dir = fs::path(path).parent_path().string();
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    const aiMaterial* am = scene->mMaterials[i];
    CalCoreMaterialPtr mat = new CalCoreMaterial();
    aiColor4D d(0.8f, 0.8f, 0.8f, 1);
    am->Get(AI_MATKEY_COLOR_DIFFUSE, d);
    auto byte = [](float f) {
      return static_cast<unsigned char>(std::lround(std::clamp(f, 0.f, 1.f) * 255));
    };
    mat->getDiffuseColor() = {byte(d.r), byte(d.g), byte(d.b), byte(d.a)};
    mat->getAmbientColor() = {byte(d.r * 0.25f), byte(d.g * 0.25f), byte(d.b * 0.25f), 255};
    mat->getSpecularColor() = {0, 0, 0, 255};
    aiString tex;
    if (am->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS && tex.length) {
      if (tex.data[0] == '*') {
        mwarn("material " + std::to_string(i) +
              ": embedded texture not read; drawing with its diffuse colour");
      } else {
        mat->reserve(1);
        CalCoreMaterial::Map map;
        map.strFilename = tex.C_Str();
        map.userData = nullptr;
        mat->setMap(0, map);
        if (!fs::exists(fs::path(dir) / map.strFilename, ec))
          mwarn("material " + std::to_string(i) + ": texture '" + map.strFilename +
                "' not found; drawing with its diffuse colour");
      }
    }
    const int id = core->addCoreMaterial(mat.get());
    core->createCoreMaterialThread(id);
    core->setCoreMaterialId(id, 0, id);
    what.texture_dirs.push_back(dir);
  }

  // Meshes: model-space vertices, at most four influences each, renormalised.
  for (unsigned mi : skinned) {
    const aiMesh* m = scene->mMeshes[mi];
    const glm::mat4 to_model = model * global[mesh_nodes[mi][0]];
    const glm::mat3 normal_to_model = glm::transpose(glm::inverse(glm::mat3(to_model)));
    std::vector<std::vector<Influence>> inf(m->mNumVertices);
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const aiBone* bone = m->mBones[b];
      const int id = bone_id[scene->mRootNode->FindNode(bone->mName)];
      for (unsigned w = 0; w < bone->mNumWeights; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        if (vw.mVertexId >= m->mNumVertices)
          return fail(meshName(m, mi) + ": bone '" + bone->mName.C_Str() + "' weighs vertex " +
                      std::to_string(vw.mVertexId) + ", the mesh has " +
                      std::to_string(m->mNumVertices));
        if (vw.mWeight > 0) inf[vw.mVertexId].push_back({id, vw.mWeight});
      }
    }
    int over = 0, unweighted = 0, unnormalised = 0;
    auto* sub = new CalCoreSubmesh();
    const bool uv = m->HasTextureCoords(0);
    int faces = 0;
    for (unsigned f = 0; f < m->mNumFaces; ++f) faces += m->mFaces[f].mNumIndices == 3;
    sub->reserve(static_cast<int>(m->mNumVertices), uv ? 1 : 0, faces, 0);
    sub->setCoreMaterialThreadId(
        m->mMaterialIndex < scene->mNumMaterials ? static_cast<int>(m->mMaterialIndex) : -1);
    sub->setLodCount(0);
    for (unsigned vi = 0; vi < m->mNumVertices; ++vi) {
      CalCoreSubmesh::Vertex v;
      const aiVector3D& p = m->mVertices[vi];
      const glm::vec3 pm = glm::vec3(to_model * glm::vec4(p.x, p.y, p.z, 1));
      v.position = CalVector(pm.x, pm.y, pm.z);
      glm::vec3 nm(0, 1, 0);
      if (m->HasNormals()) {
        nm = normal_to_model * glm::vec3(m->mNormals[vi].x, m->mNormals[vi].y, m->mNormals[vi].z);
        const float len = glm::length(nm);
        nm = len > 1e-12f ? nm / len : glm::vec3(0, 1, 0);
      }
      v.normal = CalVector(nm.x, nm.y, nm.z);
      v.collapseId = -1;
      v.faceCollapseCount = 0;
      auto& list = inf[vi];
      std::stable_sort(list.begin(), list.end(),
                       [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
      if (list.size() > 4) ++over, list.resize(4);
      float sum = 0;
      for (const auto& i : list) sum += i.weight;
      if (list.empty() || !(sum > 0)) {
        ++unweighted;
      } else {
        float raw = 0;
        for (const auto& i : inf[vi]) raw += i.weight;
        if (std::abs(raw - 1) > 1e-3f && list.size() == inf[vi].size()) ++unnormalised;
        for (const auto& i : list) v.vectorInfluence.push_back({i.bone, i.weight / sum});
      }
      sub->setVertex(static_cast<int>(vi), v);
      if (uv)
        sub->setTextureCoordinate(static_cast<int>(vi), 0,
                                  {m->mTextureCoords[0][vi].x, m->mTextureCoords[0][vi].y});
    }
    int fi = 0;
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;
      sub->setFace(
          fi++, {{static_cast<CalIndex>(face.mIndices[0]), static_cast<CalIndex>(face.mIndices[1]),
                  static_cast<CalIndex>(face.mIndices[2])}});
    }
    const std::string name = meshName(m, mi);
    if (faces != static_cast<int>(m->mNumFaces))
      mwarn(name + ": " + std::to_string(m->mNumFaces - static_cast<unsigned>(faces)) +
            " points or lines left out");
    if (over)
      mwarn(name + ": " + std::to_string(over) +
            " vertices have more than 4 influences; kept the 4 strongest, renormalised");
    if (unnormalised)
      mwarn(name + ": " + std::to_string(unnormalised) +
            " vertices have weights that do not sum to 1; renormalised");
    if (unweighted)
      mwarn(name + ": " + std::to_string(unweighted) +
            " vertices have no bone weight; they stay in the bind pose");
    CalCoreMeshPtr mesh = new CalCoreMesh();
    mesh->addCoreSubmesh(sub);
    core->addCoreMesh(mesh.get());
    what.mesh_names.push_back(path + " " + name);
  }

  // Animations: one track per skeleton node with a channel, keyed at the union of its
  // position and rotation key times (the other sampled there: linear, slerp).
  std::set<std::string> names;
  for (unsigned ai = 0; ai < scene->mNumAnimations; ++ai) {
    const aiAnimation* an = scene->mAnimations[ai];
    std::string name = an->mName.length ? an->mName.C_Str() : "animation" + std::to_string(ai);
    while (names.count(name)) name += "_" + std::to_string(ai);
    names.insert(name);
    double tps = an->mTicksPerSecond;
    if (!(tps > 0)) {
      tps = 25;
      mwarn("animation '" + name + "' gives no ticks per second; using 25");
    }
    CalCoreAnimationPtr anim = new CalCoreAnimation();
    anim->setDuration(static_cast<float>(an->mDuration / tps));
    bool scaled = false;
    for (unsigned c = 0; c < an->mNumChannels; ++c) {
      const aiNodeAnim* ch = an->mChannels[c];
      const aiNode* n = scene->mRootNode->FindNode(ch->mNodeName);
      if (!n || !bone_id.count(n)) {
        if (ch->mNumPositionKeys > 1 || ch->mNumRotationKeys > 1 || ch->mNumScalingKeys > 1)
          mwarn("animation '" + name + "': channel '" + ch->mNodeName.C_Str() +
                "' moves a node outside the skeleton; left out");
        continue;
      }
      if (ch->mNumPositionKeys == 0 || ch->mNumRotationKeys == 0) {
        mwarn("animation '" + name + "': channel '" + ch->mNodeName.C_Str() +
              "' has no position or no rotation keys; left out");
        continue;
      }
      for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
        const aiVector3D& s = ch->mScalingKeys[k].mValue;
        if (std::abs(s.x - 1) > 1e-3f || std::abs(s.y - 1) > 1e-3f || std::abs(s.z - 1) > 1e-3f)
          scaled = true;
      }
      std::set<double> times;
      for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) times.insert(ch->mPositionKeys[k].mTime);
      for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) times.insert(ch->mRotationKeys[k].mTime);
      auto* track = new CalCoreTrack();
      track->create();
      track->setCoreBoneId(bone_id[n]);
      for (double t : times) {
        glm::mat4 local = glm::translate(glm::mat4(1), samplePosition(ch, t)) *
                          glm::mat4_cast(sampleRotation(ch, t));
        glm::quat r;
        glm::vec3 tr, s;
        rigid(localOf(n, local), &r, &tr, &s);  // rigid: the node's own rest was checked
        auto* key = new CalCoreKeyframe();
        key->create();
        key->setTime(static_cast<float>(t / tps));
        key->setTranslation(CalVector(tr.x, tr.y, tr.z));
        key->setRotation(toCal(r));
        track->addCoreKeyframe(key);
      }
      anim->addCoreTrack(track);
    }
    if (scaled) mwarn("animation '" + name + "': scaling keys ignored (Cal3D bones are rigid)");
    what.animation_ids.push_back(core->addCoreAnimation(anim.get()));
    what.animation_names.push_back(name);
  }
  if (options.scale != 1) core->scale(options.scale);
  return Cal3dCharacter::fromCore(std::move(core), what);
}

}  // namespace glcave::avatar
