// libglcave_vlf.so: the VLF as a glcave-host plugin (scripts/host/plugin_abi.h), LoadPlugin("vlf").
// Scripts bake a scene, load a .vlf, render it to PFM + PNG files (GPU, its own EGL context; the
// host's context is current again when each call returns) or draw it into the host's frame with
// the host's context (in OnDraw: under the shim it streams to the CAVE walls like any GL):
//   var vlf = LoadPlugin("vlf");
//   vlf.bake("scene.obj", "out.vlf", 8, 128, 16);   // (or .gltf/.glb) -> ray crossings
//   vlf.load("out.vlf");                            // -> one-line summary (string)
//   vlf.render("frame", ex, ey, ez, tx, ty, tz, fov, w, h);  // -> frame time in ms
//   vlf.draw(ex, ey, ez, tx, ty, tz, fov[, ux, uy, uz[, near, far]]);  // in OnDraw
// and dynamic objects (boxes, avatar characters) lit by the SH irradiance volume, with soft
// shadows and mirror reflections (vlf_dynamic_plugin.cpp; docs/scripting.md "Dynamic objects in
// the VLF").
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "scripts/host/plugin_abi.h"
#include "vlfplugin/bake.h"
#include "vlfplugin/image.h"
#include "vlfplugin/plugin/vlf_plugin_state.h"
#include "vlfplugin/render_gl.h"
#include "vlfplugin/vlf_file.h"

using namespace glcave::vlf;

namespace glcave::vlf::plugin {
const glcave_host_services* host = nullptr;
// Never destroyed by exit handlers: a process may exit inside a GL call (the shim ends the program
// in eglSwapBuffers when glcave run stops it), and deleting GL objects then crashes; the host
// calls shutdown() on an orderly exit.
State& state = *new State;

void applyHostWallView(Camera* cam) {
  using WallClip = int (*)(float*);
  static const WallClip wallClip =
      host && host->gl_get_proc_address
          ? reinterpret_cast<WallClip>(host->gl_get_proc_address("glcaveHostWallClip"))
          : nullptr;
  float m[16];
  if (!wallClip || !wallClip(m)) return;
  const glm::dmat4 clip =
      glm::dmat4(glm::make_mat4(m)) * glm::lookAt(cam->eye, cam->target, cam->up);
  // The centre of projection: the point clip maps to (0, 0, z, 0).
  const glm::dvec4 e = glm::inverse(clip) * glm::dvec4(0, 0, 1, 0);
  cam->clipOverride = clip;
  cam->eye = glm::dvec3(e) / e.w;
}
}  // namespace glcave::vlf::plugin

namespace {
using namespace glcave::vlf::plugin;

bool numberArgs(glcave_js_call* call, int first, int count, double* out, const char* usage) {
  if (host->arg_count(call) < first + count) {
    host->raise_error(call, usage);
    return false;
  }
  for (int i = 0; i < count; ++i) {
    out[i] = host->arg_number(call, first + i);
    if (std::isnan(out[i])) {
      host->raise_error(call, usage);
      return false;
    }
  }
  return true;
}

void bake(glcave_js_call* call, void*) {
  const char* usage =
      "vlf.bake(scene.obj|.gltf|.glb, out.vlf[, directions, resolution, iterations[, flags]])";
  const char* scene = host->arg_string(call, 0);
  const char* out = host->arg_string(call, 1);
  if (!scene || !out) return host->raise_error(call, usage);
  BakeOptions o;
  if (host->arg_count(call) >= 6) {
    // Flags, comma-separated: "emitter-visibility" (the dynamic shadows need it), "direct".
    const char* f = host->arg_string(call, 5);
    if (!f) return host->raise_error(call, usage);
    std::string flags = std::string(f) + ",";
    for (size_t a = 0, b; (b = flags.find(',', a)) != std::string::npos; a = b + 1) {
      const std::string flag = flags.substr(a, b - a);
      if (flag == "emitter-visibility")
        o.emitterVisibility = true;
      else if (flag == "direct")
        o.exactDirect = true;
      else if (!flag.empty())
        return host->raise_error(
            call, ("vlf.bake: flag '" + flag + "' is not emitter-visibility or direct").c_str());
    }
  }
  if (host->arg_count(call) >= 5) {
    double v[3];
    if (!numberArgs(call, 2, 3, v, usage)) return;
    if (v[0] < 1 || v[0] > 64 || v[1] < 2 || v[1] > 4096 || v[2] < 1 || v[2] > 10000)
      return host->raise_error(call,
                               "vlf.bake: directions 1..64, resolution 2..4096, "
                               "iterations 1..10000");
    o.frequency = int(v[0]), o.resolution = int(v[1]), o.iterations = int(v[2]);
  }
  std::string error, warning;
  auto s = loadScene(scene, &error, &warning);
  if (!s) return host->raise_error(call, ("vlf.bake: " + error).c_str());
  if (!warning.empty()) host->log("vlf", warning.c_str());
  if (s->emissiveTriangleCount() == 0)
    return host->raise_error(call, ("vlf.bake: " + std::string(scene) + ": no emitters").c_str());
  try {
    BakeStats st;
    const VlfData d = bakeScene(*s, o, &st);
    if (!writeVlf(out, d, &error)) return host->raise_error(call, ("vlf.bake: " + error).c_str());
    char line[160];
    std::snprintf(line, sizeof line, "baked %s: %llu crossings, %d iterations, %.2f s", out,
                  (unsigned long long)st.crossings, st.iterations, st.totalSeconds);
    host->log("vlf", line);
    host->return_number(call, double(st.crossings));
  } catch (const std::exception& e) {
    host->raise_error(call, (std::string("vlf.bake: ") + e.what()).c_str());
  }
}

void load(glcave_js_call* call, void*) {
  const char* path = host->arg_string(call, 0);
  if (!path) return host->raise_error(call, "vlf.load(file.vlf)");
  std::string error;
  auto d = readVlf(path, &error);
  if (!d) return host->raise_error(call, ("vlf.load: " + error).c_str());
  state.gpu.reset();
  resetDynamic();
  state.hostGpu.reset();
  state.data = std::make_unique<VlfData>(std::move(*d));
  // The GPU renderers come with their first vlf.render (own EGL context) or vlf.draw (the
  // host's context): a scene that only draws opens no second context (under the shim too).
  char line[200];
  std::snprintf(line, sizeof line, "%zu triangles, %u texels, %llu tile rows",
                state.data->scene.triangles.size(), state.data->layout.count,
                (unsigned long long)state.data->tiles.rows());
  host->return_string(call, line);
}

void render(glcave_js_call* call, void*) {
  const char* usage = "vlf.render(outBase, ex, ey, ez, tx, ty, tz, fovDegrees, width, height)";
  const char* base = host->arg_string(call, 0);
  double v[9];
  if (!base) return host->raise_error(call, usage);
  if (!numberArgs(call, 1, 9, v, usage)) return;
  if (!state.data) return host->raise_error(call, "vlf.render: nothing loaded (vlf.load first)");
  Camera cam;
  cam.eye = {v[0], v[1], v[2]};
  cam.target = {v[3], v[4], v[5]};
  cam.fovDegrees = v[6];
  if (!(v[6] > 0 && v[6] < 179) || v[7] < 1 || v[8] < 1 || v[7] > 8192 || v[8] > 8192 ||
      glm::length(cam.target - cam.eye) <= 0.0)
    return host->raise_error(call,
                             "vlf.render: bad camera (fov 0..179, size 1..8192, eye != "
                             "target)");
  cam.width = int(v[7]);
  cam.height = int(v[8]);
  RgbImage im;
  GpuTiming t;
  std::string error;
  if (!state.gpu) {
    state.gpu = GlVlfRenderer::create(*state.data, &error);
    if (!state.gpu) return host->raise_error(call, ("vlf.render: " + error).c_str());
  }
  if (!state.gpu->render(cam, &im, &t, &error))
    return host->raise_error(call, ("vlf.render: " + error).c_str());
  if (!writePfm(std::string(base) + ".pfm", im, &error) ||
      !writeSrgbPng(std::string(base) + ".png", im, &error))
    return host->raise_error(call, ("vlf.render: " + error).c_str());
  host->return_number(call, 1e3 * t.seconds);
}

void draw(glcave_js_call* call, void*) {
  const char* usage = "vlf.draw(ex, ey, ez, tx, ty, tz, fovDegrees[, ux, uy, uz[, near, far]])";
  const int n = host->arg_count(call);
  double v[12] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0.05, 1000};  // up +y; the host's near, far
  if (!numberArgs(call, 0, n >= 12 ? 12 : n >= 10 ? 10 : 7, v, usage)) return;
  if (!state.data) return host->raise_error(call, "vlf.draw: nothing loaded (vlf.load first)");
  Camera cam;
  cam.eye = {v[0], v[1], v[2]};
  cam.target = {v[3], v[4], v[5]};
  cam.up = {v[7], v[8], v[9]};
  cam.fovDegrees = v[6];
  const glm::dvec3 dir = cam.target - cam.eye;
  if (!(v[6] > 0 && v[6] < 179) || glm::length(dir) <= 0.0 ||
      glm::length(glm::cross(dir, cam.up)) <= 1e-9 * glm::length(dir) * glm::length(cam.up) ||
      !(v[10] > 0 && v[11] > v[10] && std::isfinite(v[11])))
    return host->raise_error(call,
                             "vlf.draw: bad camera (fov 0..179, eye != target, up not along the "
                             "view, 0 < near < far)");
  std::string error;
  if (!state.hostGpu) {
    state.hostGpu =
        GlVlfRenderer::createInCurrentContext(*state.data, host->gl_get_proc_address, &error);
    if (!state.hostGpu) return host->raise_error(call, ("vlf.draw: " + error).c_str());
  }
  applyHostWallView(&cam);
  const double t0 = timingStart();
  if (!state.hostGpu->draw(cam, v[10], v[11], &error))
    return host->raise_error(call, ("vlf.draw: " + error).c_str());
  timingEnd(kPassVlf, t0);
}

void shutdown(void*) {
  resetDynamic();
  state.hostGpu.reset();
  state.gpu.reset();
  state.data.reset();
}

const glcave_plugin_function functions[] = {{"bake", bake},
                                            {"load", load},
                                            {"render", render},
                                            {"draw", draw},
                                            {"volume", jsVolume},
                                            {"dynamicBox", jsDynamicBox},
                                            {"dynamicAvatar", jsDynamicAvatar},
                                            {"setPose", jsSetPose},
                                            {"setMode", jsSetMode},
                                            {"drawDynamic", jsDrawDynamic},
                                            {"shadowOptions", jsShadowOptions},
                                            {"timing", jsTiming},
                                            {"timings", jsTimings},
                                            {nullptr, nullptr}};

}  // namespace

extern "C" __attribute__((visibility("default"))) int glcave_plugin_entry(
    const glcave_host_services* services, glcave_plugin_info* info, char* error, int error_size) {
  if (services->abi_version != GLCAVE_PLUGIN_ABI_VERSION) {
    std::snprintf(error, size_t(error_size), "host ABI %d, plugin ABI %d", services->abi_version,
                  GLCAVE_PLUGIN_ABI_VERSION);
    return 1;
  }
  host = services;
  info->abi_version = GLCAVE_PLUGIN_ABI_VERSION;
  info->name = "vlf";
  info->version = "0.1";
  info->functions = functions;
  info->state = nullptr;
  info->shutdown = shutdown;
  return 0;
}
