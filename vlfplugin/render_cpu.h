// CPU renderers: the baked VLF seen through pixel-centre rays (the GPU renderer's check), and the
// reference, an unbiased Monte Carlo path tracer of the same scene and material model.
#pragma once

#include <cstdint>

#include "vlfplugin/image.h"
#include "vlfplugin/raytrace.h"
#include "vlfplugin/shading.h"

namespace glcave::vlf {

// The VLF's radiance towards the eye at the first hit of each pixel-centre ray (0 on a miss).
RgbImage renderVlfCpu(const VlfShading& shading, const RayScene& rays, const Camera& camera,
                      int threads);

struct ReferenceOptions {
  int samples = 256;   // paths per pixel, all through the pixel centre
  int maxDepth = 256;  // a safety bound; Russian roulette ends paths first
  int threads = 0;     // 0: all cores
  uint64_t seed = 1;
  // Next-event estimation at diffuse vertices (on by default). Off: emission is found only by
  // hitting it, a bounded estimator where emitters are everywhere (furnace tests).
  bool nextEvent = true;
};

struct ReferenceResult {
  RgbImage mean;
  RgbImage standardError;  // per pixel and channel: standard error of the mean
  double seconds = 0.0;
  uint64_t rays = 0;
  uint64_t rejectedLobeSamples = 0;  // glossy proposals below the horizon (resampled)
};

// Radiance through each pixel centre: emission (front sides), diffuse Kd / pi with next-event
// estimation towards emitters (area sampling by power), mirror and the normalised glossy lobe
// (docs/vlf.md) by sampling; the lobe of a mixed material is picked by the ratio of Kd and Ks.
ReferenceResult renderReference(const Scene& scene, const RayScene& rays, const Camera& camera,
                                const ReferenceOptions& options);

}  // namespace glcave::vlf
