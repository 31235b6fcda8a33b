// libglcave_avatar.so: the avatar as a glcave-host plugin (ABI v1, scripts/host/plugin_abi.h).
// Characters are numbered handles; every function checks its arguments and raises one-line
// errors. Cal3D characters animate through CalMixer, glTF skins through GltfCharacter's
// mixer; after the mixer each update applies the script's bone rotations, the tracked head
// and the arm IK. draw() skins on the GPU (LBS or DQS) from the camera set with setCamera;
// call it from the scene's OnDraw(). docs/scripting.md lists the API.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "avatar/assimp_character.h"
#include "avatar/cal3d_character.h"
#include "avatar/gltf_skin.h"
#include "avatar/gpu_skinner.h"
#include "avatar/ik.h"
#include "avatar/plugin/avatar_mesh_export.h"
#include "avatar/procedural_walk.h"
#include "avatar/skin_math.h"
#include "avatar/synthetic_cal3d.h"
#include "common/tracking.h"
#include "scripts/host/plugin_abi.h"

using namespace glcave::avatar;

namespace {

const glcave_host_services* host;

struct Arm {
  int shoulder = -1, elbow = -1, hand = -1;
  bool active = false;
  glm::vec3 target{0}, pole{0, 0, -1};  // world space
  TwoBoneIk ik;
  // setHandPath: a recorded hand path (model frame) replayed at the character's own clock.
  std::optional<glcave::tracking::PoseLog> path;
  bool loop = true;
};

struct Avatar {
  std::unique_ptr<Cal3dCharacter> cal;
  std::unique_ptr<GltfCharacter> gltf;
  std::unique_ptr<GpuSkinner> skin;
  std::string format;  // info()'s: "cal3d", "gltf" or "assimp" (a Cal3D character built in memory)
  std::map<int, glm::quat> bone_overrides;  // local rotations from setBoneRotation
  int head = -1;
  bool head_active = false;
  glm::quat head_rotation{1, 0, 0, 0};  // world space
  Arm arms[2];
  glm::vec3 position{0};
  float yaw_degrees = 0;
  std::vector<std::string> warnings;
  // glcave_avatar_skinned_mesh's last result (world space)
  std::vector<float> cpu_positions, cpu_normals;
  std::vector<unsigned> cpu_indices;

  glm::mat4 worldFromModel() const {
    return glm::rotate(glm::translate(glm::mat4(1), position), glm::radians(yaw_degrees),
                       glm::vec3(0, 1, 0));
  }
  const SkinMesh& mesh() const { return cal ? cal->skinMesh() : gltf->skinMesh(); }
  int boneCount() const { return cal ? cal->boneCount() : gltf->jointCount(); }
  int boneId(const std::string& n) const { return cal ? cal->boneId(n) : gltf->jointId(n); }
  std::string boneName(int i) const { return cal ? cal->boneName(i) : gltf->jointName(i); }
  std::vector<std::string> animations() const {
    return cal ? cal->animationNames() : gltf->animationNames();
  }
  glm::vec3 boneT(int b) const {
    return cal ? cal->boneTranslationAbsolute(b) : gltf->boneTranslationAbsolute(b);
  }
  glm::quat boneR(int b) const {
    return cal ? cal->boneRotationAbsolute(b) : gltf->boneRotationAbsolute(b);
  }
  void setBoneAbs(int b, const glm::quat& q) {
    if (cal)
      cal->setBoneRotationAbsolute(b, q);
    else
      gltf->setBoneRotationAbsolute(b, q);
  }
  void setBoneLocal(int b, const glm::quat& q) {
    if (cal)
      cal->setBoneRotationLocal(b, q);
    else
      gltf->setJointRotationLocal(b, q);
  }
  double clock = 0;  // seconds of update() so far, the hand paths' time
  void update(float dt) {
    clock += dt;
    for (auto& arm : arms)
      if (arm.path) {
        const auto p = glcave::tracking::samplePoseLog(
            *arm.path, static_cast<int64_t>(std::llround(clock * 1e6)), arm.loop);
        arm.target = glm::vec3(worldFromModel() * glm::vec4(glm::vec3(p.position), 1));
        arm.active = true;
      }
    if (cal)
      cal->update(dt);
    else
      gltf->update(dt);
    for (const auto& [b, q] : bone_overrides) setBoneLocal(b, q);
    const glm::mat4 model_from_world = glm::inverse(worldFromModel());
    const glm::quat model_rot = glm::angleAxis(glm::radians(-yaw_degrees), glm::vec3(0, 1, 0));
    if (head_active && head >= 0) setBoneAbs(head, model_rot * head_rotation);
    for (auto& a : arms) {
      if (!a.active) continue;
      const glm::vec3 t = glm::vec3(model_from_world * glm::vec4(a.target, 1));
      const glm::vec3 p = model_rot * a.pole;
      if (cal)
        applyArmIk(*cal, a.shoulder, a.elbow, a.hand, t, p, a.ik);
      else
        applyArmIk(*gltf, a.shoulder, a.elbow, a.hand, t, p, a.ik);
    }
  }
  void palette(std::vector<Mat3x4>* out) const {
    if (cal)
      cal->palette(out);
    else
      gltf->palette(out);
  }
};

struct State {
  std::vector<std::unique_ptr<Avatar>> avatars;
  glm::vec3 eye{0, 1.5f, 4}, target{0, 1, 0};
  float fovy = 45;
  int temp_counter = 0;
};
// Never destroyed by exit handlers (as the VLF plugin's state): under glcave run the shim ends
// the program inside eglSwapBuffers, and deleting the skinners' GL objects then crashes (seen
// with scripts/scenes/library.js on the 4-wall cube); the host calls shutdown() on an orderly
// exit.
State& state = *new State;

// ---- argument helpers: false after raising the error ----
bool number(glcave_js_call* call, int i, const char* fn, double* out) {
  *out = host->arg_number(call, i);
  if (std::isnan(*out)) {
    host->raise_error(call, (std::string("avatar.") + fn + ": argument " + std::to_string(i + 1) +
                             " must be a number")
                                .c_str());
    return false;
  }
  return true;
}
bool text(glcave_js_call* call, int i, const char* fn, std::string* out) {
  const char* s = host->arg_string(call, i);
  if (!s) {
    host->raise_error(call, (std::string("avatar.") + fn + ": argument " + std::to_string(i + 1) +
                             " must be a string")
                                .c_str());
    return false;
  }
  *out = s;
  return true;
}
Avatar* avatarArg(glcave_js_call* call, const char* fn) {
  double id;
  if (!number(call, 0, fn, &id)) return nullptr;
  if (id < 0 || id >= static_cast<double>(state.avatars.size()) || id != std::floor(id) ||
      !state.avatars[static_cast<size_t>(id)]) {
    host->raise_error(call, (std::string("avatar.") + fn + ": no character " +
                             std::to_string(static_cast<long>(id)))
                                .c_str());
    return nullptr;
  }
  return state.avatars[static_cast<size_t>(id)].get();
}
void fail(glcave_js_call* call, const char* fn, const std::string& why) {
  host->raise_error(call, (std::string("avatar.") + fn + ": " + why).c_str());
}
int boneArg(glcave_js_call* call, Avatar* a, int i, const char* fn) {
  std::string name;
  if (!text(call, i, fn, &name)) return -1;
  const int b = a->boneId(name);
  if (b < 0) fail(call, fn, "no bone '" + name + "'");
  return b;
}
std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o + "\"";
}
std::string jsonList(const std::vector<std::string>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += (i ? "," : "") + jsonString(v[i]);
  return o + "]";
}

int addAvatar(glcave_js_call* call, std::unique_ptr<Avatar> a, const char* fn) {
  std::string err;
  a->skin = GpuSkinner::create(
      [](const char* n) {
        return host->gl_get_proc_address ? host->gl_get_proc_address(n) : nullptr;
      },
      a->mesh(), 0, &err);
  if (!a->skin) return fail(call, fn, err), -1;
  for (const auto& w : a->skin->warnings()) a->warnings.push_back(w);
  std::vector<Mat3x4> pal;
  a->update(0);
  a->palette(&pal);
  a->skin->setPalette(pal);
  for (const auto& w : a->warnings) host->log("avatar", w.c_str());
  state.avatars.push_back(std::move(a));
  return static_cast<int>(state.avatars.size()) - 1;
}

// ---- the script API ----
void jsLoad(glcave_js_call* call, void*) {
  std::string path, err, options;
  if (!text(call, 0, "load", &path)) return;
  if (host->arg_count(call) > 1 && !text(call, 1, "load", &options)) return;
  auto a = std::make_unique<Avatar>();
  const std::string ext = std::filesystem::path(path).extension().string();
  if (!options.empty() && !isAssimpSkinFormat(path))
    return fail(
        call, "load",
        path + ": options are for the formats read through assimp (" + assimpSkinFormats() + ")");
  if (isAssimpSkinFormat(path)) {
    // A skinned mesh through libassimp, built into a Cal3D core model (assimp_character.h).
    AssimpOptions o;
    if (!parseAssimpOptions(options, &o, &err)) return fail(call, "load", path + ": " + err);
    a->cal = loadAssimp(path, o, &err);
    a->format = "assimp";
  } else if (ext == ".gltf" || ext == ".glb") {
    a->gltf = GltfCharacter::load(path, &err);
  } else if (ext == ".cfg") {
    a->cal = Cal3dCharacter::loadCfg(path, &err);
  } else if (ext == ".xsf" || ext == ".csf") {
    // A skeleton with the mesh, animation and material files of the same name beside it.
    Cal3dCharacter::Files f;
    f.skeleton = path;
    const std::string stem = path.substr(0, path.size() - ext.size());
    const bool xml = ext == ".xsf";
    std::error_code ec;
    auto add = [&](const char* x, const char* b, std::vector<std::string>* list) {
      const std::string p = stem + (xml ? x : b);
      if (std::filesystem::exists(p, ec)) list->push_back(p);
    };
    add(".xmf", ".cmf", &f.meshes);
    add(".xaf", ".caf", &f.animations);
    add(".xrf", ".crf", &f.materials);
    a->cal = Cal3dCharacter::load(f, &err);
  } else {
    return fail(call, "load",
                path +
                    ": expected a Cal3D .cfg, .xsf or .csf, or a glTF .gltf/.glb, or a skinned " +
                    "mesh assimp reads (" + assimpSkinFormats() + ")");
  }
  if (!a->cal && !a->gltf) return fail(call, "load", err);
  if (a->cal) a->warnings = a->cal->warnings();
  if (a->gltf) a->warnings = a->gltf->warnings();
  const int id = addAvatar(call, std::move(a), "load");
  if (id >= 0) host->return_number(call, id);
}

// cylinder(bones, around, rings): a synthetic Cal3D cylinder (written with CalSaver to a
// temporary folder and loaded back); its animation is "bend".
void jsCylinder(glcave_js_call* call, void*) {
  double bones, around, rings;
  if (!number(call, 0, "cylinder", &bones) || !number(call, 1, "cylinder", &around) ||
      !number(call, 2, "cylinder", &rings))
    return;
  if (bones < 1 || bones > 64 || around < 3 || around > 1024 || rings < 1 || rings > 4096)
    return fail(call, "cylinder", "bones 1..64, around 3..1024, rings 1..4096");
  CylinderSpec spec;
  spec.bones = static_cast<int>(bones);
  spec.around = static_cast<int>(around);
  spec.rings = static_cast<int>(rings);
  spec.blend = std::min(0.2f, spec.length / static_cast<float>(spec.bones) / 2.5f);
  const auto dir =
      std::filesystem::temp_directory_path() / ("glcave_avatar_plugin_" + std::to_string(getpid()) +
                                                "_" + std::to_string(state.temp_counter++));
  std::string err;
  if (!writeCylinder(dir.string(), "bend", spec, false, &err)) return fail(call, "cylinder", err);
  auto a = std::make_unique<Avatar>();
  a->cal = Cal3dCharacter::loadCfg((dir / "bend.cfg").string(), &err);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (!a->cal) return fail(call, "cylinder", err);
  const int id = addAvatar(call, std::move(a), "cylinder");
  if (id >= 0) host->return_number(call, id);
}

void jsInfo(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "info");
  if (!a) return;
  size_t tris = 0;
  for (const auto& p : a->mesh().parts) tris += p.indices.size() / 3;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "{\"vertices\":%zu,\"triangles\":%zu,\"bones\":%d,\"batches\":%zu,\"maxBones\":%d,"
                "\"skinning\":\"%s\",\"format\":\"%s\",",
                a->mesh().vertices.size(), tris, a->boneCount(), a->skin->batches().size(),
                a->skin->maxBones(), skinningName(a->skin->skinning()),
                !a->format.empty() ? a->format.c_str()
                : a->cal           ? "cal3d"
                                   : "gltf");
  host->return_string(call, (std::string(buf) + "\"animations\":" + jsonList(a->animations()) +
                             ",\"warnings\":" + jsonList(a->warnings) + "}")
                                .c_str());
}

void jsBlendCycle(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "blendCycle");
  std::string name, err;
  double w, delay;
  if (!a || !text(call, 1, "blendCycle", &name) || !number(call, 2, "blendCycle", &w) ||
      !number(call, 3, "blendCycle", &delay))
    return;
  const bool ok =
      a->cal ? a->cal->blendCycle(name, static_cast<float>(w), static_cast<float>(delay), &err)
             : a->gltf->blendCycle(name, static_cast<float>(w), static_cast<float>(delay), &err);
  if (!ok) fail(call, "blendCycle", err);
}

// walk(id, hipL, kneeL, hipR, kneeR [, period, hipDegrees, kneeDegrees [, body]]): adds the
// procedural walk cycle "walk" (avatar/procedural_walk.h) to a Cal3D or assimp character that has
// none of its own; then blendCycle(id, "walk", ...) plays it. Call it before posing (it remakes
// the character's CalModel). body: the optional bones and amounts, space-separated key=value
// items (docs/avatar.md): ankles=L,R toes=L,R pelvis=B spine=B arms=shoulderL,elbowL,shoulderR,
// elbowR and the numbers heel, toeOff, bob, sway, pelvisYaw, pelvisList, spineDeg, arm, elbow,
// elbowSwing, armDown (WalkSpec's, degrees and metres).
bool walkBody(const std::string& body, WalkSpec* s, std::string* error) {
  std::istringstream in(body);
  std::string item;
  auto names = [](const std::string& v, size_t n, std::string** out) {
    std::vector<std::string> parts;
    size_t a = 0;
    for (size_t b; (b = v.find(',', a)) != std::string::npos; a = b + 1)
      parts.push_back(v.substr(a, b - a));
    parts.push_back(v.substr(a));
    if (parts.size() != n) return false;
    for (size_t i = 0; i < n; ++i) *out[i] = parts[i];
    return true;
  };
  while (in >> item) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      v = eq == std::string::npos ? "" : item.substr(eq + 1);
    std::string* two[][2] = {{&s->ankle_left, &s->ankle_right}, {&s->toe_left, &s->toe_right}};
    std::string* four[] = {&s->shoulder_left, &s->elbow_left, &s->shoulder_right, &s->elbow_right};
    const std::pair<const char*, float*> nums[] = {{"heel", &s->heel_degrees},
                                                   {"toeOff", &s->toe_off_degrees},
                                                   {"bob", &s->bob},
                                                   {"sway", &s->sway},
                                                   {"pelvisYaw", &s->pelvis_yaw_degrees},
                                                   {"pelvisList", &s->pelvis_list_degrees},
                                                   {"spineDeg", &s->spine_degrees},
                                                   {"arm", &s->arm_degrees},
                                                   {"elbow", &s->elbow_degrees},
                                                   {"elbowSwing", &s->elbow_swing_degrees},
                                                   {"armDown", &s->arm_down_degrees}};
    bool ok = eq != std::string::npos && !v.empty(), known = true;
    if (key == "ankles")
      ok = ok && names(v, 2, two[0]);
    else if (key == "toes")
      ok = ok && names(v, 2, two[1]);
    else if (key == "arms")
      ok = ok && names(v, 4, four);
    else if (key == "pelvis")
      s->pelvis = v;
    else if (key == "spine")
      s->spine = v;
    else {
      known = false;
      for (const auto& [k, f] : nums)
        if (key == k) {
          known = true;
          char* endp = nullptr;
          const double d = ok ? std::strtod(v.c_str(), &endp) : 0.0;
          ok = ok && endp && *endp == '\0' && std::isfinite(d);
          if (ok) *f = static_cast<float>(d);
        }
    }
    if (!known)
      return *error = "body item '" + item +
                      "': unknown key (ankles toes pelvis spine arms heel toeOff bob sway "
                      "pelvisYaw pelvisList spineDeg arm elbow elbowSwing armDown)",
             false;
    if (!ok)
      return *error = "body item '" + item + "': expected " +
                      (key == "ankles" || key == "toes"    ? "two bone names L,R"
                       : key == "arms"                     ? "four bone names SL,EL,SR,ER"
                       : key == "pelvis" || key == "spine" ? "a bone name"
                                                           : "a number"),
             false;
  }
  return true;
}

void jsWalk(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "walk");
  if (!a) return;
  if (!a->cal) return fail(call, "walk", "a glTF character plays its own animations");
  WalkSpec s;
  if (!text(call, 1, "walk", &s.hip_left) || !text(call, 2, "walk", &s.knee_left) ||
      !text(call, 3, "walk", &s.hip_right) || !text(call, 4, "walk", &s.knee_right))
    return;
  double v[3] = {s.period, s.hip_degrees, s.knee_degrees};
  for (int i = 0; i < 3 && host->arg_count(call) > 5 + i; ++i)
    if (!number(call, 5 + i, "walk", &v[i])) return;
  s.period = static_cast<float>(v[0]);
  s.hip_degrees = static_cast<float>(v[1]);
  s.knee_degrees = static_cast<float>(v[2]);
  std::string body, err;
  if (host->arg_count(call) > 8) {
    if (!text(call, 8, "walk", &body)) return;
    if (!walkBody(body, &s, &err)) return fail(call, "walk", err);
  }
  if (!addProceduralWalk(a->cal.get(), s, &err)) fail(call, "walk", err);
}

void jsClearCycle(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "clearCycle");
  std::string name, err;
  double delay;
  if (!a || !text(call, 1, "clearCycle", &name) || !number(call, 2, "clearCycle", &delay)) return;
  const bool ok = a->cal ? a->cal->clearCycle(name, static_cast<float>(delay), &err)
                         : a->gltf->clearCycle(name, static_cast<float>(delay), &err);
  if (!ok) fail(call, "clearCycle", err);
}

void jsExecuteAction(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "executeAction");
  std::string name, err;
  double in, out, w = 1;
  if (!a || !text(call, 1, "executeAction", &name) || !number(call, 2, "executeAction", &in) ||
      !number(call, 3, "executeAction", &out))
    return;
  if (host->arg_count(call) > 4 && !number(call, 4, "executeAction", &w)) return;
  const float fi = static_cast<float>(in), fo = static_cast<float>(out), fw = static_cast<float>(w);
  const bool ok = a->cal ? a->cal->executeAction(name, fi, fo, fw, &err)
                         : a->gltf->executeAction(name, fi, fo, fw, &err);
  if (!ok) fail(call, "executeAction", err);
}

void jsUpdate(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "update");
  double dt;
  if (!a || !number(call, 1, "update", &dt)) return;
  if (dt < 0 || dt > 10) return fail(call, "update", "dt must be 0..10 seconds");
  a->update(static_cast<float>(dt));
  std::vector<Mat3x4> pal;
  a->palette(&pal);
  a->skin->setPalette(pal);
}

void jsSetSkinning(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setSkinning");
  std::string m;
  if (!a || !text(call, 1, "setSkinning", &m)) return;
  if (m == "lbs")
    a->skin->setSkinning(Skinning::Lbs);
  else if (m == "dqs")
    a->skin->setSkinning(Skinning::Dqs);
  else
    fail(call, "setSkinning", "'" + m + "' is not \"lbs\" or \"dqs\"");
}

void jsSkinning(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "skinning");
  if (a) host->return_string(call, skinningName(a->skin->skinning()));
}

void jsSetShader(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setShader");
  std::string stage, src, err;
  if (!a || !text(call, 1, "setShader", &stage) || !text(call, 2, "setShader", &src)) return;
  if (!a->skin->setShader(stage, src, &err)) fail(call, "setShader", err);
}

void jsSetCamera(glcave_js_call* call, void*) {
  double v[7];
  for (int i = 0; i < 7; ++i)
    if (!number(call, i, "setCamera", &v[i])) return;
  if (!(v[6] > 0 && v[6] < 180)) return fail(call, "setCamera", "fovy must be in (0, 180)");
  state.eye = {v[0], v[1], v[2]};
  state.target = {v[3], v[4], v[5]};
  state.fovy = static_cast<float>(v[6]);
}

void jsDraw(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "draw");
  if (!a) return;
  int vp[4] = {0, 0, 1, 1};
  using GetIv = void (*)(unsigned, int*);
  if (auto get = reinterpret_cast<GetIv>(host->gl_get_proc_address("glGetIntegerv")))
    get(0x0BA2 /* GL_VIEWPORT */, vp);
  const glm::mat4 proj = glm::perspective(
      glm::radians(state.fovy), static_cast<float>(vp[2]) / static_cast<float>(std::max(1, vp[3])),
      0.05f, 1000.0f);
  const glm::mat4 view = glm::lookAt(state.eye, state.target, glm::vec3(0, 1, 0));
  a->skin->draw(proj * view, a->worldFromModel(), state.eye);
}

void jsPaletteBytes(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "paletteBytes");
  if (a) host->return_number(call, static_cast<double>(a->skin->paletteBytesLastDraw()));
}

// capture(id): the GPU-skinned bounds, JSON {"min":[..],"max":[..]} in model space.
void jsCapture(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "capture");
  if (!a) return;
  std::vector<glm::vec3> p;
  std::string err;
  if (!a->skin->capture(&p, nullptr, &err)) return fail(call, "capture", err);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
  char buf[256];
  std::snprintf(buf, sizeof buf, "{\"min\":[%.6g,%.6g,%.6g],\"max\":[%.6g,%.6g,%.6g]}", lo.x, lo.y,
                lo.z, hi.x, hi.y, hi.z);
  host->return_string(call, buf);
}

void jsBoneCount(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "boneCount");
  if (a) host->return_number(call, a->boneCount());
}

void jsBoneName(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "boneName");
  double i;
  if (!a || !number(call, 1, "boneName", &i)) return;
  if (i < 0 || i >= a->boneCount())
    return fail(call, "boneName", "no bone " + std::to_string(static_cast<long>(i)));
  host->return_string(call, a->boneName(static_cast<int>(i)).c_str());
}

// bone(id, name): the bone's world pose, JSON {"translation":[x,y,z],"rotation":[x,y,z,w]}.
void jsBone(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "bone");
  if (!a) return;
  const int b = boneArg(call, a, 1, "bone");
  if (b < 0) return;
  const glm::mat4 w = a->worldFromModel();
  const glm::vec3 t = glm::vec3(w * glm::vec4(a->boneT(b), 1));
  const glm::quat r =
      glm::angleAxis(glm::radians(a->yaw_degrees), glm::vec3(0, 1, 0)) * a->boneR(b);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "{\"translation\":[%.7g,%.7g,%.7g],\"rotation\":[%.7g,%.7g,%.7g,%.7g]}", t.x, t.y,
                t.z, r.x, r.y, r.z, r.w);
  host->return_string(call, buf);
}

bool quatArgs(glcave_js_call* call, int first, const char* fn, glm::quat* q) {
  double v[4];
  for (int i = 0; i < 4; ++i)
    if (!number(call, first + i, fn, &v[i])) return false;
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  if (!(n > 1e-9)) return fail(call, fn, "the quaternion (x, y, z, w) is zero"), false;
  *q = glm::quat(static_cast<float>(v[3] / n), static_cast<float>(v[0] / n),
                 static_cast<float>(v[1] / n), static_cast<float>(v[2] / n));
  return true;
}

void jsSetBoneRotation(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setBoneRotation");
  if (!a) return;
  const int b = boneArg(call, a, 1, "setBoneRotation");
  glm::quat q;
  if (b < 0 || !quatArgs(call, 2, "setBoneRotation", &q)) return;
  a->bone_overrides[b] = q;
}

void jsClearBoneRotation(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "clearBoneRotation");
  if (!a) return;
  const int b = boneArg(call, a, 1, "clearBoneRotation");
  if (b >= 0) a->bone_overrides.erase(b);
}

void jsSetHead(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setHead");
  if (!a) return;
  const int b = boneArg(call, a, 1, "setHead");
  glm::quat q;
  if (b < 0 || !quatArgs(call, 2, "setHead", &q)) return;
  a->head = b;
  a->head_rotation = q;
  a->head_active = true;
}

void jsSetBody(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setBody");
  double v[4];
  if (!a) return;
  for (int i = 0; i < 4; ++i)
    if (!number(call, i + 1, "setBody", &v[i])) return;
  a->position = {v[0], v[1], v[2]};
  a->yaw_degrees = static_cast<float>(v[3]);
}

Arm* armArg(glcave_js_call* call, Avatar* a, const char* fn) {
  std::string side;
  if (!text(call, 1, fn, &side)) return nullptr;
  if (side == "left") return &a->arms[0];
  if (side == "right") return &a->arms[1];
  fail(call, fn, "arm '" + side + "' is not \"left\" or \"right\"");
  return nullptr;
}

void jsSetArm(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setArm");
  if (!a) return;
  Arm* arm = armArg(call, a, "setArm");
  if (!arm) return;
  int b[3];
  for (int i = 0; i < 3; ++i)
    if ((b[i] = boneArg(call, a, 2 + i, "setArm")) < 0) return;
  auto parent = [&](int bone) {
    return a->cal ? a->cal->boneParent(bone) : -2;  // glTF: checked by hierarchy below
  };
  if (a->cal && (parent(b[1]) != b[0] || parent(b[2]) != b[1]))
    return fail(call, "setArm",
                "the elbow must be a child of the shoulder and the hand of the elbow");
  arm->shoulder = b[0], arm->elbow = b[1], arm->hand = b[2];
  arm->ik.reset();
}

void jsSetIkTarget(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setIkTarget");
  if (!a) return;
  Arm* arm = armArg(call, a, "setIkTarget");
  if (!arm) return;
  if (arm->shoulder < 0) return fail(call, "setIkTarget", "call setArm first");
  double v[6];
  for (int i = 0; i < 3; ++i)
    if (!number(call, 2 + i, "setIkTarget", &v[i])) return;
  arm->target = {v[0], v[1], v[2]};
  if (host->arg_count(call) > 5) {
    for (int i = 3; i < 6; ++i)
      if (!number(call, 2 + i, "setIkTarget", &v[i])) return;
    arm->pole = {v[3], v[4], v[5]};
  }
  arm->active = true;
}

void jsClearIkTarget(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "clearIkTarget");
  if (!a) return;
  if (Arm* arm = armArg(call, a, "clearIkTarget")) arm->active = false, arm->path.reset();
}

// setHandPath(id, side, file[, loop]): the arm's IK target follows a recorded hand path, a pose
// log (common/tracking.h loadPoseLog: CSV t,x,y,z,qx,qy,qz,qw or JSON lines) in the character's
// model frame, sampled at the character's clock (the sum of update dt); loops by default.
void jsSetHandPath(glcave_js_call* call, void*) {
  Avatar* a = avatarArg(call, "setHandPath");
  if (!a) return;
  Arm* arm = armArg(call, a, "setHandPath");
  std::string path, err;
  if (!arm || !text(call, 2, "setHandPath", &path)) return;
  if (arm->shoulder < 0) return fail(call, "setHandPath", "call setArm first");
  double loop = 1;
  if (host->arg_count(call) > 3 && !number(call, 3, "setHandPath", &loop)) return;
  auto log = glcave::tracking::loadPoseLog(path, glcave::tracking::QuatOrder::kXyzw, &err);
  if (!log) return fail(call, "setHandPath", err);
  if (log->t_us.empty()) return fail(call, "setHandPath", path + ": no samples");
  arm->path = std::move(*log);
  arm->loop = loop != 0;
  arm->active = true;
  host->return_number(call, static_cast<double>(arm->path->t_us.size()));
}

void jsUnload(glcave_js_call* call, void*) {
  if (avatarArg(call, "unload"))
    state.avatars[static_cast<size_t>(host->arg_number(call, 0))].reset();
}

const glcave_plugin_function functions[] = {{"load", jsLoad},
                                            {"cylinder", jsCylinder},
                                            {"info", jsInfo},
                                            {"unload", jsUnload},
                                            {"blendCycle", jsBlendCycle},
                                            {"walk", jsWalk},
                                            {"clearCycle", jsClearCycle},
                                            {"executeAction", jsExecuteAction},
                                            {"update", jsUpdate},
                                            {"setSkinning", jsSetSkinning},
                                            {"skinning", jsSkinning},
                                            {"setShader", jsSetShader},
                                            {"setCamera", jsSetCamera},
                                            {"draw", jsDraw},
                                            {"paletteBytes", jsPaletteBytes},
                                            {"capture", jsCapture},
                                            {"boneCount", jsBoneCount},
                                            {"boneName", jsBoneName},
                                            {"bone", jsBone},
                                            {"setBoneRotation", jsSetBoneRotation},
                                            {"clearBoneRotation", jsClearBoneRotation},
                                            {"setHead", jsSetHead},
                                            {"setBody", jsSetBody},
                                            {"setArm", jsSetArm},
                                            {"setIkTarget", jsSetIkTarget},
                                            {"clearIkTarget", jsClearIkTarget},
                                            {"setHandPath", jsSetHandPath},
                                            {nullptr, nullptr}};

void shutdown(void*) {
  state.avatars.clear();
}

}  // namespace

// The C interface of avatar_mesh_export.h: the current pose skinned on the CPU as the GPU
// skinner draws it (LBS or DQS).
extern "C" __attribute__((visibility("default"))) int glcave_avatar_skinned_mesh(
    int id, glcave_avatar_mesh* out, char* error, int error_size) {
  auto fail = [&](const std::string& why) {
    std::snprintf(error, static_cast<size_t>(error_size), "avatar mesh: %s", why.c_str());
    return 1;
  };
  if (!out || out->version != GLCAVE_AVATAR_MESH_VERSION)
    return fail("interface version " + std::to_string(out ? out->version : -1) + ", plugin " +
                std::to_string(GLCAVE_AVATAR_MESH_VERSION));
  if (id < 0 || static_cast<size_t>(id) >= state.avatars.size() ||
      !state.avatars[static_cast<size_t>(id)])
    return fail("no character " + std::to_string(id));
  Avatar& a = *state.avatars[static_cast<size_t>(id)];
  const SkinMesh& m = a.mesh();
  std::vector<Mat3x4> pal;
  a.palette(&pal);
  const glm::mat4 w = a.worldFromModel();
  const glm::mat3 wr(w);
  std::vector<glm::vec3> pos, nrm;
  skinOnCpu(m, pal, a.skin->skinning(), &pos, &nrm);
  a.cpu_positions.resize(3 * m.vertices.size());
  a.cpu_normals.resize(3 * m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const glm::vec3 pw = glm::vec3(w * glm::vec4(pos[i], 1.0f));
    glm::vec3 nw = wr * nrm[i];
    const float len = glm::length(nw);
    nw = len > 1e-12f ? nw / len : glm::vec3(0, 1, 0);
    for (int k = 0; k < 3; ++k) {
      a.cpu_positions[3 * i + static_cast<size_t>(k)] = pw[k];
      a.cpu_normals[3 * i + static_cast<size_t>(k)] = nw[k];
    }
  }
  a.cpu_indices.clear();
  for (const auto& part : m.parts)
    a.cpu_indices.insert(a.cpu_indices.end(), part.indices.begin(), part.indices.end());
  out->vertex_count = static_cast<int>(m.vertices.size());
  out->positions = a.cpu_positions.data();
  out->normals = a.cpu_normals.data();
  out->index_count = static_cast<int>(a.cpu_indices.size());
  out->indices = a.cpu_indices.data();
  const glm::vec4 d = m.parts.empty() ? glm::vec4(0.8f) : m.parts[0].diffuse;
  for (int k = 0; k < 4; ++k) out->diffuse[k] = d[k];
  return 0;
}

extern "C" __attribute__((visibility("default"))) int glcave_plugin_entry(
    const glcave_host_services* services, glcave_plugin_info* info, char* error, int error_size) {
  if (services->abi_version != GLCAVE_PLUGIN_ABI_VERSION) {
    std::snprintf(error, static_cast<size_t>(error_size), "host ABI %d, plugin ABI %d",
                  services->abi_version, GLCAVE_PLUGIN_ABI_VERSION);
    return 1;
  }
  if (!services->gl_get_proc_address || !services->gl_get_proc_address("glCreateShader")) {
    std::snprintf(error, static_cast<size_t>(error_size), "the avatar needs the host's GL (3.3)");
    return 1;
  }
  host = services;
  info->abi_version = GLCAVE_PLUGIN_ABI_VERSION;
  info->name = "avatar";
  info->version = "1.0";
  info->functions = functions;
  info->state = &state;
  info->shutdown = shutdown;
  return 0;
}
