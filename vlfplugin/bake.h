// The whole bake as a library call (the `vlf bake` command, the trade-off sweep and the tests):
// directions, texels, PSF rasterisation, propagation, radiance tiles.
#pragma once

#include <functional>
#include <string>

#include "vlfplugin/propagate.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf {

struct BakeOptions {
  int frequency = 8, resolution = 128, iterations = 16, threads = 0;
  double residual = 0.0;
  double texel = 0.0;          // texel edge (metres); 0: 2 x the ray spacing
  double specularTexel = 0.0;  // texel edge of non-diffuse triangles; 0: 4 x the ray spacing
  bool doubleAccumulation = false;
  // Direct light from the emitters computed exactly (shadow rays, directSamples per texel side)
  // and only indirect light carried through the VLF.
  bool exactDirect = false;
  int directSamples = 32;
  // Store each emitter group's static visibility (VlfData::emitters, docs/vlf-dynamic.md) for
  // dynamic shadows: the same Embree estimate as exactDirect (one pass for both when both are on).
  bool emitterVisibility = false;
  std::function<void(const IterationReport&)> progress;
};

struct BakeStats {
  double rasterSeconds = 0.0, propagateSeconds = 0.0, totalSeconds = 0.0, directSeconds = 0.0;
  uint64_t crossings = 0, segments = 0, visibilityBytes = 0, stateBytes = 0;
  double emitted = 0.0, absorbed = 0.0, pending = 0.0;
  std::vector<double> received;
  int iterations = 0;
  double elementIterationsPerSecond() const {
    return propagateSeconds > 0 ? double(crossings) * iterations / propagateSeconds : 0.0;
  }
};

// The result's scene is `scene` without its textures (as readVlf gives it): textured emission,
// albedo and metals' Ks are in VlfData::emission / albedo / specular per texel.
VlfData bakeScene(const Scene& scene, const BakeOptions& options, BakeStats* stats);

// Direct irradiance from the emitters per texel side (6 floats per texel), by `samples` stratified
// points per texel and emitter points chosen by power, visibility by Embree shadow rays. With
// perEmitter, also each emitter group's share of it (EmitterVisibility: per emissive surface,
// irradiance / Ke per texel side), from the same samples: sum over groups of Ke * factor equals
// the returned irradiance.
std::vector<float> directIrradiance(const Scene& scene, const TexelLayout& layout, int samples,
                                    int threads, EmitterVisibility* perEmitter = nullptr);

}  // namespace glcave::vlf
