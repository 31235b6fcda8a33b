#include "avatar/cal3d_character.h"

#include <cal3d/cal3d.h>
#include <cal3d/corekeyframe.h>
#include <cal3d/coretrack.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>

namespace fs = std::filesystem;

namespace glcave::avatar {

glm::quat fromCal(float x, float y, float z, float w) {
  return glm::quat(w, -x, -y, -z);
}

namespace {

glm::quat toGlm(const CalQuaternion& q) {
  return fromCal(q.x, q.y, q.z, q.w);
}
CalQuaternion toCal(const glm::quat& g) {
  return CalQuaternion(-g.x, -g.y, -g.z, g.w);
}

std::string calError() {
  std::string s = CalError::getLastErrorDescription();
  const std::string& text = CalError::getLastErrorText();
  if (!text.empty()) s += " (" + text + ")";
  return s;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A file libcal3d is about to read: there, a regular file, not empty, a known extension.
bool checkFile(const std::string& path, const char* kind, const char* xml_ext, const char* bin_ext,
               std::string* error) {
  std::error_code ec;
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != xml_ext && ext != bin_ext) {
    *error = path + ": not a Cal3D " + kind + " file (expected " + xml_ext + " or " + bin_ext + ")";
    return false;
  }
  if (!fs::exists(path, ec)) {
    *error = path + ": " + kind + " file not found";
    return false;
  }
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0) {
    *error = path + ": " + kind + " file is empty or not a regular file";
    return false;
  }
  return true;
}

// The quirk of ../shared/assets/cal3d-base/base.xsf: <SKELETON NUMBONES="12"> with 19 bones.
// libcal3d 0.11 reads every <BONE>, so the header is only reported.
void checkXmlBoneCount(const std::string& path, size_t loaded, std::vector<std::string>* warnings) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const size_t at = text.find("NUMBONES=\"");
  if (at == std::string::npos) return;
  const size_t from = at + 10, to = text.find('"', from);
  if (to == std::string::npos || to == from || to - from > 9) return;
  const std::string count = text.substr(from, to - from);
  if (count.find_first_not_of("0123456789") != std::string::npos) return;
  if (std::stol(count) != static_cast<long>(loaded))
    warnings->push_back(path + ": header says NUMBONES=\"" + count + "\" but the file has " +
                        std::to_string(loaded) + " bones; using the " + std::to_string(loaded) +
                        " bones");
}

}  // namespace

Cal3dCharacter::Cal3dCharacter() = default;
// libcal3d 0.11's CalCoreAnimation deletes neither its tracks nor their keyframes
// (LeakSanitizer shows its own loader's leaking); take them out and free them before the
// animation goes.
void freeTracks(CalCoreAnimation* anim) {
  if (!anim) return;
  for (CalCoreTrack* track : anim->getListCoreTrack()) {
    while (track->getCoreKeyframeCount() > 0) {
      CalCoreKeyframe* k = track->getCoreKeyframe(0);
      track->removeCoreKeyFrame(0);
      delete k;
    }
    delete track;
  }
  anim->getListCoreTrack().clear();
}

Cal3dCharacter::~Cal3dCharacter() {
  model_.reset();  // before the core model it points into
  if (core_)
    for (int i = 0; i < core_->getCoreAnimationCount(); ++i) freeTracks(core_->getCoreAnimation(i));
  core_.reset();
}

std::unique_ptr<Cal3dCharacter> Cal3dCharacter::loadCfg(const std::string& cfg_path,
                                                        std::string* error) {
  std::ifstream in(cfg_path);
  if (!in) {
    *error = cfg_path + ": cannot open the model file";
    return nullptr;
  }
  Files files;
  fs::path dir = fs::path(cfg_path).parent_path();
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const size_t eq = line.find('=');
    const std::string where = cfg_path + ":" + std::to_string(n);
    if (eq == std::string::npos) {
      *error = where + ": expected key=value, got '" + line + "'";
      return nullptr;
    }
    std::string key = lower(line.substr(first, eq - first)), value = line.substr(eq + 1);
    while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
    value.erase(0, value.find_first_not_of(" \t"));
    while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.pop_back();
    if (key == "scale") {
      char* end = nullptr;
      files.scale = std::strtof(value.c_str(), &end);
      if (*end || !(files.scale > 0)) {
        *error = where + ": scale '" + value + "' is not a positive number";
        return nullptr;
      }
      continue;
    }
    if (key == "path") {
      dir = fs::path(cfg_path).parent_path() / value;
      continue;
    }
    const std::string file = (dir / value).string();
    std::vector<std::string>* list = nullptr;
    if (key == "skeleton") {
      files.skeleton = file;
    } else if (key == "mesh") {
      list = &files.meshes;
    } else if (key == "animation") {
      list = &files.animations;
    } else if (key == "material") {
      list = &files.materials;
    } else {
      *error = where + ": unknown key '" + key +
               "' (expected skeleton, mesh, animation, material, scale or path)";
      return nullptr;
    }
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      *error = where + ": " + key + " file '" + value + "' not found (looked for " + file + ")";
      return nullptr;
    }
    if (list) list->push_back(file);
  }
  if (files.skeleton.empty()) {
    *error = cfg_path + ": names no skeleton (a line skeleton=FILE.csf or .xsf)";
    return nullptr;
  }
  return load(files, error);
}

std::unique_ptr<Cal3dCharacter> Cal3dCharacter::load(const Files& files, std::string* error) {
  std::unique_ptr<Cal3dCharacter> c(new Cal3dCharacter());
  try {
    if (!c->finish(files, error)) return nullptr;
  } catch (const std::bad_alloc&) {
    *error = "out of memory while loading (a corrupt count in a Cal3D file?)";
    return nullptr;
  } catch (const std::length_error&) {
    *error = "corrupt Cal3D file (a count past what it can hold)";
    return nullptr;
  }
  return c;
}

bool Cal3dCharacter::finish(const Files& files, std::string* error) {
  core_ = std::make_unique<CalCoreModel>("character");
  if (!checkFile(files.skeleton, "skeleton", ".xsf", ".csf", error)) return false;
  if (!core_->loadCoreSkeleton(files.skeleton)) {
    *error = files.skeleton + ": cannot load the skeleton (truncated or corrupt?): cal3d says " +
             calError();
    return false;
  }
  const size_t bones = core_->getCoreSkeleton()->getVectorCoreBone().size();
  if (bones == 0) {
    *error = files.skeleton + ": the skeleton has no bones";
    return false;
  }
  if (lower(fs::path(files.skeleton).extension().string()) == ".xsf")
    checkXmlBoneCount(files.skeleton, bones, &warnings_);
  for (const auto& m : files.meshes) {
    if (!checkFile(m, "mesh", ".xmf", ".cmf", error)) return false;
    if (core_->loadCoreMesh(m) < 0) {
      *error = m + ": cannot load the mesh (truncated or corrupt?): cal3d says " + calError();
      return false;
    }
  }
  for (const auto& a : files.animations) {
    if (!checkFile(a, "animation", ".xaf", ".caf", error)) return false;
    const int id = core_->loadCoreAnimation(a);
    if (id < 0) {
      *error = a + ": cannot load the animation (truncated or corrupt?): cal3d says " + calError();
      return false;
    }
    animation_names_.push_back(fs::path(a).stem().string());
    animation_ids_.push_back(id);
  }
  for (const auto& m : files.materials) {
    if (!checkFile(m, "material", ".xrf", ".crf", error)) return false;
    const int id = core_->loadCoreMaterial(m);
    if (id < 0) {
      *error = m + ": cannot load the material (truncated or corrupt?): cal3d says " + calError();
      return false;
    }
    CalCoreMaterial* mat = core_->getCoreMaterial(id);
    for (auto& map : mat->getVectorMap()) {
      const fs::path tex = fs::path(m).parent_path() / map.strFilename;
      std::error_code ec;
      if (!fs::exists(tex, ec))
        warnings_.push_back(m + ": texture '" + map.strFilename +
                            "' not found; drawing with the material's diffuse colour");
    }
    core_->createCoreMaterialThread(id);
    core_->setCoreMaterialId(id, 0, id);
  }
  // Bones must be checked against the meshes' influences: a mesh made for another skeleton
  // would index past it.
  for (int mi = 0; mi < core_->getCoreMeshCount(); ++mi)
    for (auto* sub : core_->getCoreMesh(mi)->getVectorCoreSubmesh())
      for (auto& v : sub->getVectorVertex())
        for (auto& inf : v.vectorInfluence)
          if (inf.boneId < 0 || inf.boneId >= static_cast<int>(bones)) {
            *error = files.meshes[mi] + ": an influence names bone " + std::to_string(inf.boneId) +
                     ", the skeleton " + files.skeleton + " has " + std::to_string(bones);
            return false;
          }
  if (files.scale != 1) core_->scale(files.scale);
  std::vector<std::string> texture_dirs;
  for (const auto& m : files.materials) texture_dirs.push_back(fs::path(m).parent_path().string());
  build(files.meshes, texture_dirs);
  return true;
}

std::unique_ptr<Cal3dCharacter> Cal3dCharacter::fromCore(std::unique_ptr<CalCoreModel> core,
                                                         const InMemory& what) {
  std::unique_ptr<Cal3dCharacter> c(new Cal3dCharacter());
  c->core_ = std::move(core);
  c->animation_names_ = what.animation_names;
  c->animation_ids_ = what.animation_ids;
  c->warnings_ = what.warnings;
  c->build(what.mesh_names, what.texture_dirs);
  return c;
}

void Cal3dCharacter::build(const std::vector<std::string>& mesh_names,
                           const std::vector<std::string>& texture_dirs) {
  const size_t bones = core_->getCoreSkeleton()->getVectorCoreBone().size();
  model_ = std::make_unique<CalModel>(core_.get());
  for (int mi = 0; mi < core_->getCoreMeshCount(); ++mi) model_->attachMesh(mi);
  if (core_->getCoreMaterialCount() > 0) model_->setMaterialSet(0);
  model_->getSkeleton()->calculateState();

  // The bind mesh for the GPU: every submesh, influences sorted by weight, at most four.
  mesh_.bone_count = static_cast<int>(bones);
  for (int mi = 0; mi < core_->getCoreMeshCount(); ++mi) {
    auto& subs = core_->getCoreMesh(mi)->getVectorCoreSubmesh();
    for (int si = 0; si < static_cast<int>(subs.size()); ++si) {
      CalCoreSubmesh* sub = subs[si];
      SkinPart part;
      const uint32_t base = static_cast<uint32_t>(mesh_.vertices.size());
      auto& verts = sub->getVectorVertex();
      auto& uvs = sub->getVectorVectorTextureCoordinate();
      for (int vi = 0; vi < static_cast<int>(verts.size()); ++vi) {
        const auto& v = verts[vi];
        SkinVertex sv;
        sv.position = {v.position.x, v.position.y, v.position.z};
        sv.normal = {v.normal.x, v.normal.y, v.normal.z};
        if (!uvs.empty() && vi < static_cast<int>(uvs[0].size()))
          sv.uv = {uvs[0][vi].u, uvs[0][vi].v};
        auto inf = v.vectorInfluence;
        std::sort(inf.begin(), inf.end(),
                  [](const auto& a, const auto& b) { return a.weight > b.weight; });
        for (size_t k = 0; k < inf.size() && k < 4; ++k) {
          sv.influences.bone[k] = inf[k].boneId;
          sv.influences.weight[k] = inf[k].weight;
        }
        if (inf.size() > 4) {  // CalPhysique uses all; renormalise the four kept
          float kept = 0;
          for (int k = 0; k < 4; ++k) kept += sv.influences.weight[k];
          if (kept > 0)
            for (int k = 0; k < 4; ++k) sv.influences.weight[k] /= kept;
          warnings_.push_back(mesh_names[static_cast<size_t>(mi)] + ": a vertex has " +
                              std::to_string(inf.size()) +
                              " influences, the GPU uses the 4 strongest, renormalised");
        }
        mesh_.vertices.push_back(sv);
        source_.push_back({mi, si, vi});
      }
      for (const auto& f : sub->getVectorFace())
        for (int k = 0; k < 3; ++k)
          part.indices.push_back(base + static_cast<uint32_t>(f.vertexId[k]));
      const int mat = sub->getCoreMaterialThreadId();
      if (mat >= 0 && mat < core_->getCoreMaterialCount()) {
        auto& d = core_->getCoreMaterial(mat)->getDiffuseColor();
        part.diffuse = {d.red / 255.f, d.green / 255.f, d.blue / 255.f, d.alpha / 255.f};
        CalCoreMaterial* cm = core_->getCoreMaterial(mat);
        if (cm->getMapCount() > 0 && mat < static_cast<int>(texture_dirs.size())) {
          const fs::path tex =
              fs::path(texture_dirs[static_cast<size_t>(mat)]) / cm->getMapFilename(0);
          std::error_code ec;
          if (fs::exists(tex, ec)) part.texture = tex.string();
        }
      }
      mesh_.parts.push_back(std::move(part));
    }
  }
}

int Cal3dCharacter::animationId(const std::string& name) const {
  for (size_t i = 0; i < animation_names_.size(); ++i)
    if (animation_names_[i] == name) return animation_ids_[i];
  return -1;
}

namespace {
std::string unknownAnimation(const std::string& name, const std::vector<std::string>& names) {
  std::string s = "no animation '" + name + "' (loaded:";
  for (const auto& n : names) s += " " + n;
  return s + (names.empty() ? " none)" : ")");
}
}  // namespace

bool Cal3dCharacter::addAnimation(const std::string& name, CalCoreAnimation* animation,
                                  std::string* error) {
  if (animationId(name) >= 0) {
    freeTracks(animation);
    CalCoreAnimationPtr drop(animation);  // released here (nobody else holds it)
    return *error = "an animation '" + name + "' is there already", false;
  }
  const int id = core_->addCoreAnimation(animation);
  animation_names_.push_back(name);
  animation_ids_.push_back(id);
  model_ = std::make_unique<CalModel>(core_.get());
  for (int mi = 0; mi < core_->getCoreMeshCount(); ++mi) model_->attachMesh(mi);
  if (core_->getCoreMaterialCount() > 0) model_->setMaterialSet(0);
  model_->getSkeleton()->calculateState();
  return true;
}

bool Cal3dCharacter::blendCycle(const std::string& name, float weight, float delay,
                                std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknownAnimation(name, animation_names_), false;
  model_->getMixer()->blendCycle(id, weight, delay);
  return true;
}

bool Cal3dCharacter::clearCycle(const std::string& name, float delay, std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknownAnimation(name, animation_names_), false;
  model_->getMixer()->clearCycle(id, delay);
  return true;
}

bool Cal3dCharacter::executeAction(const std::string& name, float delay_in, float delay_out,
                                   float weight, std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknownAnimation(name, animation_names_), false;
  model_->getMixer()->executeAction(id, delay_in, delay_out, weight);
  return true;
}

void Cal3dCharacter::update(float dt) {
  model_->getMixer()->updateAnimation(dt);
  model_->getMixer()->updateSkeleton();
}

int Cal3dCharacter::boneCount() const {
  return mesh_.bone_count;
}
int Cal3dCharacter::boneId(const std::string& name) const {
  auto& bones = core_->getCoreSkeleton()->getVectorCoreBone();
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i]->getName() == name) return static_cast<int>(i);
  return -1;
}
std::string Cal3dCharacter::boneName(int id) const {
  return core_->getCoreSkeleton()->getCoreBone(id)->getName();
}
int Cal3dCharacter::boneParent(int id) const {
  return core_->getCoreSkeleton()->getCoreBone(id)->getParentId();
}

glm::quat Cal3dCharacter::boneRotationAbsolute(int id) const {
  return toGlm(model_->getSkeleton()->getBone(id)->getRotationAbsolute());
}
glm::vec3 Cal3dCharacter::boneTranslationAbsolute(int id) const {
  const CalVector& t = model_->getSkeleton()->getBone(id)->getTranslationAbsolute();
  return {t.x, t.y, t.z};
}
glm::quat Cal3dCharacter::boneRotationLocal(int id) const {
  return toGlm(model_->getSkeleton()->getBone(id)->getRotation());
}

void Cal3dCharacter::setBoneRotationLocal(int id, const glm::quat& local) {
  CalBone* b = model_->getSkeleton()->getBone(id);
  b->setRotation(toCal(glm::normalize(local)));
  b->calculateState();  // this bone and its children
}

void Cal3dCharacter::setBoneRotationAbsolute(int id, const glm::quat& absolute) {
  const int parent = boneParent(id);
  const glm::quat parent_abs = parent >= 0 ? boneRotationAbsolute(parent) : glm::quat(1, 0, 0, 0);
  setBoneRotationLocal(id, glm::inverse(parent_abs) * absolute);
}

void Cal3dCharacter::palette(std::vector<Mat3x4>* out) const {
  auto& bones = model_->getSkeleton()->getVectorBone();
  out->resize(bones.size());
  for (size_t i = 0; i < bones.size(); ++i) {
    // What CalPhysique::calculateVertices applies: the bone's transform matrix and its
    // translation in bone space.
    const CalMatrix& m = bones[i]->getTransformMatrix();
    const CalVector& t = bones[i]->getTranslationBoneSpace();
    (*out)[i].row[0] = {m.dxdx, m.dxdy, m.dxdz, t.x};
    (*out)[i].row[1] = {m.dydx, m.dydy, m.dydz, t.y};
    (*out)[i].row[2] = {m.dzdx, m.dzdy, m.dzdz, t.z};
  }
}

}  // namespace glcave::avatar
