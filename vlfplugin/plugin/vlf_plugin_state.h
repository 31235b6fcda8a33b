// What the VLF plugin's two files share (vlf_plugin.cpp: bake, load, render, draw;
// vlf_dynamic_plugin.cpp: the dynamic objects, irradiance volume and pass timings).
#pragma once

#include <memory>

#include "scripts/host/plugin_abi.h"
#include "vlfplugin/render_gl.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf::plugin {

struct State {
  std::unique_ptr<VlfData> data;
  std::unique_ptr<GlVlfRenderer> gpu;
  std::unique_ptr<GlVlfRenderer> hostGpu;  // in the host's context, made by the first draw
};
extern const glcave_host_services* host;
extern State& state;

// glcave-host --wall-view (scripts/host/wall_reference.h): when the host draws one CAVE wall's
// eye, `cam` (its eye, target, up: the program's camera) gets that wall's clip matrix times
// its view, and its eye becomes the wall eye's place in the world (the centre of projection),
// so every pass draws what the slave of that wall draws. Otherwise `cam` is left as it is.
void applyHostWallView(Camera* cam);

// Drops the dynamic objects, volume and their GL objects (host context current), e.g. on load.
void resetDynamic();

// Per-pass timings (vlf.timing(1)): glFinish, then the steady clock, around each pass.
enum Pass { kPassVlf, kPassUpdate, kPassIrradiance, kPassShadow, kPassReflection, kPassCount };
double timingStart();  // 0 when timing is off
void timingEnd(Pass pass, double start);

void jsVolume(glcave_js_call* call, void*);
void jsDynamicBox(glcave_js_call* call, void*);
void jsDynamicAvatar(glcave_js_call* call, void*);
void jsSetPose(glcave_js_call* call, void*);
void jsSetMode(glcave_js_call* call, void*);
void jsDrawDynamic(glcave_js_call* call, void*);
void jsShadowOptions(glcave_js_call* call, void*);
void jsTiming(glcave_js_call* call, void*);
void jsTimings(glcave_js_call* call, void*);

}  // namespace glcave::vlf::plugin
