// The VLF plugin's dynamic objects (issue 8; docs/vlf-dynamic.md, docs/scripting.md "Dynamic
// objects in the VLF"): boxes and avatar characters drawn into the host's frame after vlf.draw,
// lit by the SH irradiance volume of the loaded VLF, casting PCSS soft shadows from its emitters
// and reflected in its mirrors (DynamicScene, DynamicShadows, DynamicReflections):
//   vlf.volume(nx, ny, nz[, gatherFrequency]) or vlf.volume("file.irv")   -> summary
//   vlf.dynamicBox(hx, hy, hz, r, g, b[, mode])                          -> id
//   vlf.dynamicAvatar(avatarId[, mode[, r, g, b]])                       -> id
//   vlf.setPose(id, x, y, z[, qx, qy, qz, qw]);  vlf.setMode(id, mode)
//   vlf.drawDynamic(ex, ey, ez, tx, ty, tz, fov[, ux, uy, uz[, near, far]])  // after vlf.draw
//   vlf.shadowOptions(mapSize, blockerSamples, pcfSamples)   // before the first drawDynamic
//   vlf.timing(1); ... vlf.timings() -> JSON of per-pass medians
// mode: "direct" (drawn, HMD/desktop) or "shadow-reflection-only" (the CAVE participant's body).
// An avatar's skinned mesh comes from the avatar plugin's C interface
// (avatar/plugin/avatar_mesh_export.h), found in the process with dlopen(RTLD_NOLOAD).
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "avatar/plugin/avatar_mesh_export.h"
#include "vlfplugin/dynamic_gl.h"
#include "vlfplugin/dynamic_reflection.h"
#include "vlfplugin/dynamic_shadow.h"
#include "vlfplugin/irradiance_volume.h"
#include "vlfplugin/irradiance_volume_gl.h"
#include "vlfplugin/plugin/vlf_plugin_state.h"

namespace glcave::vlf::plugin {
namespace {

struct Object {
  DynamicObjectDesc desc;
  int avatar = -1;  // avatar plugin character, or -1 for a box
  int glId = -1;    // DynamicScene id once made
};

struct Dynamic {
  std::unique_ptr<IrradianceVolume> volume;  // CPU, from vlf.volume
  std::unique_ptr<GlIrradianceVolume> glVolume;
  std::unique_ptr<DynamicScene> scene;
  std::unique_ptr<DynamicShadows> shadows;
  std::unique_ptr<DynamicReflections> mirrors;
  std::vector<Object> objects;
  glcave_avatar_skinned_mesh_fn avatarMesh = nullptr;
  DynamicShadowOptions shadowOptions;
  // timings
  bool timing = false;
  double current[kPassCount] = {};
  std::vector<std::array<double, kPassCount>> frames;
};
Dynamic& dyn = *new Dynamic;  // never destroyed by exit handlers (as State)

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
void finish() {
  using Fn = void (*)();
  static Fn f = host->gl_get_proc_address
                    ? reinterpret_cast<Fn>(host->gl_get_proc_address("glFinish"))
                    : nullptr;
  if (f) f();
}

bool numbers(glcave_js_call* call, const char* fn, int first, int count, double* out) {
  if (host->arg_count(call) < first + count) {
    host->raise_error(call,
                      (std::string("vlf.") + fn + ": expected " + std::to_string(first + count) +
                       " arguments or more (docs/scripting.md)")
                          .c_str());
    return false;
  }
  for (int i = 0; i < count; ++i) {
    out[i] = host->arg_number(call, first + i);
    if (!std::isfinite(out[i])) {
      host->raise_error(call, (std::string("vlf.") + fn + ": argument " +
                               std::to_string(first + i + 1) + " must be a finite number")
                                  .c_str());
      return false;
    }
  }
  return true;
}

// "direct", "shadow-reflection-only" or "hidden" (neither drawn, nor shadowing, nor reflected).
bool modeArg(glcave_js_call* call, const char* fn, int index, DynamicObjectDesc* out) {
  if (host->arg_count(call) <= index) return true;
  const char* m = host->arg_string(call, index);
  const std::string s = m ? m : "";
  if (s == "direct" || s == "shadow-reflection-only" || s == "hidden") {
    out->visibility =
        s == "direct" ? DynamicVisibility::Direct : DynamicVisibility::ShadowsAndReflectionsOnly;
    out->castsShadow = out->reflected = s != "hidden";
    return true;
  }
  host->raise_error(call, (std::string("vlf.") + fn + ": mode '" + s +
                           "' is not \"direct\", \"shadow-reflection-only\" or \"hidden\"")
                              .c_str());
  return false;
}

Object* objectArg(glcave_js_call* call, const char* fn) {
  double id;
  if (!numbers(call, fn, 0, 1, &id)) return nullptr;
  if (id < 0 || id >= double(dyn.objects.size()) || id != std::floor(id)) {
    host->raise_error(
        call,
        (std::string("vlf.") + fn + ": no dynamic object " + std::to_string(long(id))).c_str());
    return nullptr;
  }
  return &dyn.objects[size_t(id)];
}

bool avatarMesh(int avatar, DynamicMesh* mesh, glm::vec3* diffuse, std::string* error) {
  if (!dyn.avatarMesh) {
    void* h = dlopen("libglcave_avatar.so", RTLD_NOW | RTLD_NOLOAD);
    if (h)
      dyn.avatarMesh =
          reinterpret_cast<glcave_avatar_skinned_mesh_fn>(dlsym(h, GLCAVE_AVATAR_SKINNED_MESH));
    if (!dyn.avatarMesh) {
      *error = "the avatar plugin is not loaded (LoadPlugin(\"avatar\") first)";
      return false;
    }
  }
  glcave_avatar_mesh m{};
  m.version = GLCAVE_AVATAR_MESH_VERSION;
  char why[256] = "";
  if (dyn.avatarMesh(avatar, &m, why, int(sizeof why)) != 0) {
    *error = why;
    return false;
  }
  mesh->positions.resize(size_t(m.vertex_count));
  mesh->normals.resize(size_t(m.vertex_count));
  for (size_t i = 0; i < size_t(m.vertex_count); ++i) {
    mesh->positions[i] = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
    mesh->normals[i] = {m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]};
  }
  mesh->indices.assign(m.indices, m.indices + m.index_count);
  if (diffuse) *diffuse = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
  return true;
}

// The GL side, made in the host's context on the first drawDynamic.
bool ensureScene(std::string* error) {
  if (!dyn.scene) {
    dyn.scene = DynamicScene::createInCurrentContext(*state.data, host->gl_get_proc_address, error);
    if (!dyn.scene) return false;
    if (state.data->emitters.empty()) {
      *error =
          "the loaded VLF has no emitter visibility: bake it with --emitter-visibility "
          "(vlf.bake flag \"emitter-visibility\")";
      dyn.scene.reset();
      return false;
    }
    dyn.shadows = DynamicShadows::create(*dyn.scene, dyn.shadowOptions, error);
    if (!dyn.shadows) return false;
    dyn.mirrors = DynamicReflections::create(*dyn.scene, {}, error);
    if (!dyn.mirrors) return false;
  }
  if (dyn.volume && !dyn.glVolume) {
    dyn.glVolume = GlIrradianceVolume::upload(*dyn.volume, host->gl_get_proc_address, error);
    if (!dyn.glVolume) return false;
    dyn.scene->setIrradianceVolume(dyn.glVolume.get(), ShWindow::kNone, true);
  }
  for (Object& o : dyn.objects) {
    o.desc.irradianceLit = dyn.glVolume != nullptr;
    if (o.glId < 0)
      o.glId = dyn.scene->addObject(o.desc);
    else
      dyn.scene->object(o.glId).irradianceLit = o.desc.irradianceLit;
  }
  return true;
}

}  // namespace

void resetDynamic() {
  dyn.mirrors.reset();
  dyn.shadows.reset();
  dyn.scene.reset();
  dyn.glVolume.reset();
  dyn.volume.reset();
  dyn.objects.clear();
}

double timingStart() {
  if (!dyn.timing) return 0.0;
  finish();
  return now();
}

void timingEnd(Pass pass, double start) {
  if (!dyn.timing) return;
  finish();
  dyn.current[pass] += 1e3 * (now() - start);
}

void jsVolume(glcave_js_call* call, void*) {
  if (!state.data) return host->raise_error(call, "vlf.volume: nothing loaded (vlf.load first)");
  std::string error;
  IrradianceVolume v;
  char line[200];
  if (const char* path = host->arg_string(call, 0)) {
    auto r = readIrradianceVolume(path, &error);
    if (!r) return host->raise_error(call, ("vlf.volume: " + error).c_str());
    v = std::move(*r);
    std::snprintf(line, sizeof line, "read %s: %d x %d x %d voxels", path, v.n[0], v.n[1], v.n[2]);
  } else {
    double a[4] = {0, 0, 0, 16};
    if (!numbers(call, "volume", 0, 3, a)) return;
    if (host->arg_count(call) > 3 && !numbers(call, "volume", 3, 1, a + 3)) return;
    for (int k = 0; k < 3; ++k)
      if (a[k] < 1 || a[k] > 256 || a[k] != std::floor(a[k]))
        return host->raise_error(call, "vlf.volume: voxels per axis 1..256");
    if (a[3] < 0 || a[3] > 64 || a[3] != std::floor(a[3]))
      return host->raise_error(call, "vlf.volume: gather frequency 0..64");
    IrradianceVolumeOptions o;
    o.resolution = {int(a[0]), int(a[1]), int(a[2])};
    o.gatherFrequency = int(a[3]);
    const VlfShading shading(*state.data);
    const RayScene rays(state.data->scene);
    IrradianceBuildStats st;
    v = buildIrradianceVolume(shading, rays, o, &st);
    std::snprintf(line, sizeof line, "irradiance volume %d x %d x %d: %zu invalid voxels, %.2f s",
                  v.n[0], v.n[1], v.n[2], st.invalid, st.seconds);
  }
  dyn.glVolume.reset();  // uploaded again by the next drawDynamic
  dyn.volume = std::make_unique<IrradianceVolume>(std::move(v));
  host->log("vlf", line);
  host->return_string(call, line);
}

void jsDynamicBox(glcave_js_call* call, void*) {
  double v[6];
  if (!numbers(call, "dynamicBox", 0, 6, v)) return;
  if (!(v[0] > 0 && v[1] > 0 && v[2] > 0))
    return host->raise_error(call, "vlf.dynamicBox: half extents must be > 0");
  Object o;
  if (!modeArg(call, "dynamicBox", 6, &o.desc)) return;
  o.desc.mesh = makeLitBoxMesh(-glm::vec3(v[0], v[1], v[2]), glm::vec3(v[0], v[1], v[2]));
  o.desc.albedo = glm::clamp(glm::vec3(v[3], v[4], v[5]), 0.0f, 1.0f);
  o.desc.radiance = o.desc.albedo;  // without a volume
  if (dyn.scene) return host->raise_error(call, "vlf.dynamicBox: add objects before drawDynamic");
  dyn.objects.push_back(std::move(o));
  host->return_number(call, double(dyn.objects.size() - 1));
}

void jsDynamicAvatar(glcave_js_call* call, void*) {
  double id;
  if (!numbers(call, "dynamicAvatar", 0, 1, &id)) return;
  Object o;
  o.avatar = int(id);
  if (!modeArg(call, "dynamicAvatar", 1, &o.desc)) return;
  std::string error;
  glm::vec3 diffuse;
  if (!avatarMesh(o.avatar, &o.desc.mesh, &diffuse, &error))
    return host->raise_error(call, ("vlf.dynamicAvatar: " + error).c_str());
  o.desc.albedo = diffuse;
  if (host->arg_count(call) > 2) {
    double c[3];
    if (!numbers(call, "dynamicAvatar", 2, 3, c)) return;
    o.desc.albedo = glm::clamp(glm::vec3(c[0], c[1], c[2]), 0.0f, 1.0f);
  }
  o.desc.radiance = o.desc.albedo;
  if (dyn.scene)
    return host->raise_error(call, "vlf.dynamicAvatar: add objects before drawDynamic");
  dyn.objects.push_back(std::move(o));
  host->return_number(call, double(dyn.objects.size() - 1));
}

void jsSetPose(glcave_js_call* call, void*) {
  Object* o = objectArg(call, "setPose");
  if (!o) return;
  if (o->avatar >= 0)
    return host->raise_error(call, "vlf.setPose: a character is placed by avatar.setBody");
  double v[7] = {0, 0, 0, 0, 0, 0, 1};
  if (!numbers(call, "setPose", 1, host->arg_count(call) >= 8 ? 7 : 3, v)) return;
  const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (!(n > 1e-9)) return host->raise_error(call, "vlf.setPose: the quaternion is zero");
  const glm::quat q(float(v[6] / n), float(v[3] / n), float(v[4] / n), float(v[5] / n));
  const glm::mat4 m =
      glm::translate(glm::mat4(1.0f), glm::vec3(v[0], v[1], v[2])) * glm::mat4_cast(q);
  o->desc.worldFromObject = m;
  if (o->glId >= 0) dyn.scene->object(o->glId).worldFromObject = m;
}

void jsSetMode(glcave_js_call* call, void*) {
  Object* o = objectArg(call, "setMode");
  if (!o) return;
  if (host->arg_count(call) < 2)
    return host->raise_error(
        call, "vlf.setMode(id, \"direct\" | \"shadow-reflection-only\" | \"hidden\")");
  if (!modeArg(call, "setMode", 1, &o->desc)) return;
  if (o->glId >= 0) {
    DynamicObjectDesc& d = dyn.scene->object(o->glId);
    d.visibility = o->desc.visibility;
    d.castsShadow = o->desc.castsShadow;
    d.reflected = o->desc.reflected;
  }
}

void jsDrawDynamic(glcave_js_call* call, void*) {
  const char* fn = "drawDynamic";
  const int n = host->arg_count(call);
  double v[12] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0.05, 1000};
  if (!numbers(call, fn, 0, n >= 12 ? 12 : n >= 10 ? 10 : 7, v)) return;
  if (!state.data)
    return host->raise_error(call, "vlf.drawDynamic: nothing loaded (vlf.load first)");
  DynamicView view;
  view.camera.eye = {v[0], v[1], v[2]};
  view.camera.target = {v[3], v[4], v[5]};
  view.camera.up = {v[7], v[8], v[9]};
  view.camera.fovDegrees = v[6];
  view.nearPlane = v[10];
  view.farPlane = v[11];
  const glm::dvec3 dir = view.camera.target - view.camera.eye;
  if (!(v[6] > 0 && v[6] < 179) || glm::length(dir) <= 0.0 ||
      glm::length(glm::cross(dir, view.camera.up)) <= 1e-9 * glm::length(dir) ||
      !(v[10] > 0 && v[11] > v[10]))
    return host->raise_error(call,
                             "vlf.drawDynamic: bad camera (fov 0..179, eye != target, up not along "
                             "the view, 0 < near < far)");
  applyHostWallView(&view.camera);
  std::string error;
  if (!ensureScene(&error)) return host->raise_error(call, ("vlf.drawDynamic: " + error).c_str());
  double t = timingStart();
  for (Object& o : dyn.objects) {
    if (o.avatar < 0) continue;
    DynamicMesh mesh;
    if (!avatarMesh(o.avatar, &mesh, nullptr, &error))
      return host->raise_error(call, ("vlf.drawDynamic: " + error).c_str());
    dyn.scene->updateMesh(o.glId, std::move(mesh));
  }
  timingEnd(kPassUpdate, t);
  t = timingStart();
  if (!dyn.scene->drawDirect(view, &error))
    return host->raise_error(call, ("vlf.drawDynamic: " + error).c_str());
  timingEnd(kPassIrradiance, t);
  t = timingStart();
  if (!dyn.shadows->renderShadowMaps(&error) || !dyn.shadows->drawDarkening(view, &error))
    return host->raise_error(call, ("vlf.drawDynamic: " + error).c_str());
  timingEnd(kPassShadow, t);
  t = timingStart();
  if (!dyn.mirrors->draw(view, &error))
    return host->raise_error(call, ("vlf.drawDynamic: " + error).c_str());
  timingEnd(kPassReflection, t);
  if (dyn.timing) {
    std::array<double, kPassCount> f;
    std::copy(dyn.current, dyn.current + kPassCount, f.begin());
    dyn.frames.push_back(f);
  }
  std::fill(dyn.current, dyn.current + kPassCount, 0.0);
}

// shadowOptions(mapSize, blockerSamples, pcfSamples): before the first drawDynamic.
void jsShadowOptions(glcave_js_call* call, void*) {
  double v[3];
  if (!numbers(call, "shadowOptions", 0, 3, v)) return;
  if (v[0] < 16 || v[0] > 4096 || v[1] < 1 || v[1] > 16 || v[2] < 1 || v[2] > 16 ||
      v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[2] != std::floor(v[2]))
    return host->raise_error(call,
                             "vlf.shadowOptions: map size 16..4096, blocker and PCF grid 1..16");
  if (dyn.shadows)
    return host->raise_error(call, "vlf.shadowOptions: set before the first drawDynamic");
  dyn.shadowOptions.mapSize = int(v[0]);
  dyn.shadowOptions.blockerSamples = int(v[1]);
  dyn.shadowOptions.pcfSamples = int(v[2]);
}

void jsTiming(glcave_js_call* call, void*) {
  const double on = host->arg_number(call, 0);
  if (std::isnan(on)) return host->raise_error(call, "vlf.timing(1 | 0)");
  dyn.timing = on != 0;
  dyn.frames.clear();
  std::fill(dyn.current, dyn.current + kPassCount, 0.0);
}

// {"frames":N,"vlf":{"median":ms,"max":ms,"maxOverMedian":r},"update":..,"irradiance":..,
//  "shadow":..,"reflection":..,"total":..}; the first `skip` frames (default 2) left out.
void jsTimings(glcave_js_call* call, void*) {
  size_t skip = 2;
  if (host->arg_count(call) > 0) {
    double s;
    if (!numbers(call, "timings", 0, 1, &s)) return;
    skip = size_t(std::max(0.0, s));
  }
  const char* names[kPassCount + 1] = {"vlf",    "update",     "irradiance",
                                       "shadow", "reflection", "total"};
  const size_t nf = dyn.frames.size() > skip ? dyn.frames.size() - skip : 0;
  std::string out = "{\"frames\":" + std::to_string(nf);
  for (int p = 0; p <= kPassCount; ++p) {
    std::vector<double> x;
    for (size_t f = skip; f < dyn.frames.size(); ++f) {
      double s = 0;
      if (p == kPassCount)
        for (double d : dyn.frames[f]) s += d;
      else
        s = dyn.frames[f][size_t(p)];
      x.push_back(s);
    }
    double med = 0, mx = 0;
    if (!x.empty()) {
      std::sort(x.begin(), x.end());
      med = x.size() % 2 ? x[x.size() / 2] : 0.5 * (x[x.size() / 2 - 1] + x[x.size() / 2]);
      mx = x.back();
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, ",\"%s\":{\"median\":%.3f,\"max\":%.3f,\"maxOverMedian\":%.3f}",
                  names[p], med, mx, med > 0 ? mx / med : 0.0);
    out += buf;
  }
  host->return_string(call, (out + "}").c_str());
}

}  // namespace glcave::vlf::plugin
