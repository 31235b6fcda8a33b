#include "vlfplugin/bake.h"

#include <chrono>

#include "vlfplugin/shading.h"

namespace glcave::vlf {

VlfData bakeScene(const Scene& scene, const BakeOptions& o, BakeStats* stats) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const DirectionSet dirs(o.frequency);
  const float spacing = scene.bounds.diagonal() / float(o.resolution);
  const float edge = o.texel > 0.0 ? float(o.texel) : 2.0f * spacing;
  const float specEdge = o.specularTexel > 0.0 ? float(o.specularTexel) : 4.0f * spacing;
  const TexelLayout layout = TexelLayout::make(scene, edge, 256, specEdge);
  const LightField lf = buildLightField(scene, dirs, layout, o.resolution, o.threads);
  const auto t1 = Clock::now();
  PropagateOptions opt;
  opt.iterations = o.iterations;
  opt.relativeResidualStop = o.residual;
  opt.accumulation = o.doubleAccumulation ? Accumulation::Float64 : Accumulation::Float32;
  opt.threads = o.threads;
  opt.progress = o.progress;
  const Propagation p = propagate(scene, dirs, layout, lf, opt);
  VlfData d;
  d.info = {uint32_t(o.frequency),
            uint32_t(o.resolution),
            uint32_t(p.iterations),
            edge,
            o.doubleAccumulation ? 1u : 0u,
            lf.crossings,
            0.0,
            p.received.empty() ? 0.0 : p.received.back()};
  d.scene = scene;
  d.layout = layout;
  d.irradiance = p.irradiance;
  d.tiles = makeTiles(scene, layout, lf.directional, p.directional);
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  d.info.bakeSeconds = total;
  if (stats) {
    stats->rasterSeconds = std::chrono::duration<double>(t1 - t0).count();
    stats->propagateSeconds = p.seconds;
    stats->totalSeconds = total;
    stats->crossings = lf.crossings;
    stats->segments = lf.pairCount;
    stats->visibilityBytes = lf.bytes();
    const size_t acc = o.doubleAccumulation ? 8 : 4;
    const size_t threads = size_t(std::max(1, o.threads));
    stats->stateBytes =
        (size_t(2) * layout.count * 3 * acc) * (3 + threads) +
        size_t(2) * lf.directional.texels * lf.directional.psfs * 3 * acc * (2 + threads);
    stats->emitted = p.emitted;
    stats->absorbed = p.absorbed;
    stats->pending = p.pending;
    stats->received = p.received;
    stats->iterations = p.iterations;
  }
  return d;
}

}  // namespace glcave::vlf
