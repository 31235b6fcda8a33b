#include "vlfplugin/bake.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "vlfplugin/raytrace.h"
#include "vlfplugin/shading.h"

namespace glcave::vlf {

std::vector<float> directIrradiance(const Scene& scene, const TexelLayout& layout, int samples,
                                    int threads, EmitterVisibility* perEmitter) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<float> out(size_t{6} * layout.count, 0.0f);
  std::vector<uint32_t> lights;
  std::vector<double> cdf;
  // Emitter group (index into perEmitter->surfaces) of each triangle, UINT32_MAX if none.
  std::vector<uint32_t> groupOf(scene.triangles.size(), UINT32_MAX);
  std::vector<uint32_t> groupSurfaces;
  // Per emitting triangle the sum over channels of its mean Le: emitter points are chosen with
  // probability per area weightOf / total (uniform on the triangle), Le evaluated at the point.
  std::vector<double> weightOf(scene.triangles.size(), 0.0);
  double total = 0.0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materialOf(scene.triangles[t]);
    if (!m.emissive()) continue;
    const glm::dvec3 mean = scene.meanEmission(t);  // Ke, or Ke x the texture's mean
    const double power = mean.x + mean.y + mean.z;
    if (!(power > 0.0)) continue;
    weightOf[t] = power;
    total += double(scene.triangles[t].area()) * power;
    lights.push_back(t);
    cdf.push_back(total);
    const uint32_t s = scene.triangles[t].surface;
    auto it = std::find(groupSurfaces.begin(), groupSurfaces.end(), s);
    groupOf[t] = uint32_t(it - groupSurfaces.begin());
    if (it == groupSurfaces.end()) groupSurfaces.push_back(s);
  }
  const size_t groups = groupSurfaces.size();
  // A group's factor is irradiance / Ke: a textured emitter's point counts Le / Ke (channel sums).
  auto textureScale = [&](const Triangle& lt, const glm::dvec3& le) {
    const Color3f ke = scene.materialOf(lt).ke;
    return (le.x + le.y + le.z) / (double(ke.x) + ke.y + ke.z);
  };
  if (perEmitter) {
    perEmitter->surfaces = groupSurfaces;
    perEmitter->factor.assign(groups * layout.count * 2, 0.0f);
  }
  if (lights.empty()) return out;
  const RayScene rays(scene);
  const double eps = 1e-5 * double(scene.bounds.diagonal());
  const double pi = 3.14159265358979323846;
  std::atomic<uint32_t> next{0};
  auto worker = [&] {
    for (uint32_t tri; (tri = next.fetch_add(1)) < scene.triangles.size();) {
      const Triangle& t = scene.triangles[tri];
      const glm::dvec3 p0(t.p[0]), e1 = glm::dvec3(t.p[1]) - p0, e2 = glm::dvec3(t.p[2]) - p0;
      const glm::dvec3 n(t.normal());
      const uint32_t T = layout.res[tri];
      uint64_t seed = 0x9E3779B97F4A7C15ull * (tri + 1);
      auto uniform = [&] {
        uint64_t z = (seed += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return double((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
      };
      for (uint32_t j = 0; j < T; ++j)
        for (uint32_t i = 0; i + j < T; ++i)
          for (int up = 0; up < 2; ++up) {
            if (up && i + j >= T - 1) continue;
            const uint32_t texel = layout.offset[tri] + subTriangleIndex(T, i, j, up != 0);
            // Corners of the sub-triangle in (b1, b2).
            const double I = i, J = j, inv = 1.0 / T;
            glm::dvec2 c[3];
            if (up)
              c[0] = {(I + 1) * inv, J * inv}, c[1] = {(I + 1) * inv, (J + 1) * inv},
              c[2] = {I * inv, (J + 1) * inv};
            else
              c[0] = {I * inv, J * inv}, c[1] = {(I + 1) * inv, J * inv},
              c[2] = {I * inv, (J + 1) * inv};
            glm::dvec3 acc[2] = {glm::dvec3(0.0), glm::dvec3(0.0)};
            // Per emitter group and side: the same contributions divided by the group's Ke.
            std::vector<double> accGroup(perEmitter ? 2 * groups : 0, 0.0);
            // Multiple importance sampling (balance heuristic) of an emitter point chosen by
            // power and a cosine-distributed direction, per side: bounded near edges, where
            // area sampling alone has a 1/d^2 tail.
            auto lightPdf = [&](uint32_t lt, double dist2, double cosL) {
              return weightOf[lt] / total * dist2 / cosL;
            };
            for (int s = 0; s < samples; ++s) {
              double r1 = uniform(), r2 = uniform();
              if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
              const glm::dvec2 b = c[0] + r1 * (c[1] - c[0]) + r2 * (c[2] - c[0]);
              const glm::dvec3 p = p0 + b.x * e1 + b.y * e2;
              // Emitter sample.
              const double u = uniform() * total;
              const size_t li = std::min<size_t>(
                  size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                  lights.size() - 1);
              const Triangle& lt = scene.triangles[lights[li]];
              double q1 = uniform(), q2 = uniform();
              if (q1 + q2 > 1.0) q1 = 1.0 - q1, q2 = 1.0 - q2;
              const glm::dvec3 q = glm::dvec3(lt.p[0]) + q1 * glm::dvec3(lt.p[1] - lt.p[0]) +
                                   q2 * glm::dvec3(lt.p[2] - lt.p[0]);
              glm::dvec3 d = q - p;
              const double dist2 = glm::dot(d, d), dist = std::sqrt(dist2);
              if (dist > 0.0) {
                d /= dist;
                const double cosL = -glm::dot(glm::dvec3(lt.normal()), d);
                const double cosN = glm::dot(n, d);
                if (cosL > 0.0 && cosN != 0.0) {
                  const int side = cosN > 0.0 ? 0 : 1;
                  const glm::dvec3 ns = side ? -n : n;
                  if (!rays.occluded(p + eps * ns, d, 0.0, dist * (1.0 - 1e-5) - eps)) {
                    const double pl = lightPdf(lights[li], dist2, cosL), pc = std::abs(cosN) / pi;
                    const double wgt = std::abs(cosN) / (pl + pc);
                    const glm::dvec3 le(scene.emission(lights[li], q1, q2));
                    acc[side] += le * wgt;
                    if (perEmitter)
                      accGroup[2 * groupOf[lights[li]] + side] += wgt * textureScale(lt, le);
                  }
                }
              }
              // Cosine sample, on each side.
              glm::dvec3 tu, tv;
              const glm::dvec3 a = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
              tu = glm::normalize(glm::cross(a, n));
              tv = glm::cross(n, tu);
              for (int side = 0; side < 2; ++side) {
                const glm::dvec3 ns = side ? -n : n;
                const double rr = std::sqrt(uniform()), phi = 2.0 * pi * uniform();
                const double cz = std::sqrt(std::max(0.0, 1.0 - rr * rr));
                const glm::dvec3 w = rr * std::cos(phi) * tu + rr * std::sin(phi) * tv + cz * ns;
                RayHit h;
                if (cz <= 0.0 || !rays.intersect(p + eps * ns, w, 0.0, 1e30, &h)) continue;
                const Triangle& ht = scene.triangles[h.tri];
                const Material& hm = scene.materialOf(ht);
                const double cosL = -glm::dot(glm::dvec3(ht.normal()), w);
                if (!hm.emissive() || cosL <= 0.0 || weightOf[h.tri] <= 0.0) continue;
                const double pc = cz / pi, pl = lightPdf(h.tri, h.t * h.t, cosL);
                const glm::dvec3 le(scene.emission(h.tri, h.b1, h.b2));
                acc[side] += le * (cz / (pl + pc));
                if (perEmitter)
                  accGroup[2 * groupOf[h.tri] + side] += cz / (pl + pc) * textureScale(ht, le);
              }
            }
            if (perEmitter)
              for (size_t g = 0; g < groups; ++g)
                for (int side = 0; side < 2; ++side)
                  perEmitter->factor[(g * layout.count + texel) * 2 + side] =
                      float(accGroup[2 * g + side] / samples);
            for (int side = 0; side < 2; ++side)
              for (int ch = 0; ch < 3; ++ch)
                out[6 * size_t(texel) + 3 * side + ch] = float(acc[side][ch] / samples);
          }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  return out;
}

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
  std::vector<float> direct;
  double directSeconds = 0.0;
  EmitterVisibility emitters;
  if (o.exactDirect || o.emitterVisibility) {
    const auto d0 = Clock::now();
    direct = directIrradiance(scene, layout, o.directSamples, o.threads,
                              o.emitterVisibility ? &emitters : nullptr);
    if (o.exactDirect) opt.directIrradiance = &direct;
    directSeconds = std::chrono::duration<double>(Clock::now() - d0).count();
  }
  std::vector<float> albedo;  // per texel, only with albedo textures (else Kd per material)
  if (scene.hasTexturedAlbedo()) {
    albedo = texelAlbedo(scene, layout);
    opt.texelAlbedo = &albedo;
  }
  std::vector<float> specular;  // per texel, only with specular textures (else Ks per material)
  if (scene.hasTexturedSpecular()) {
    specular = texelSpecular(scene, layout);
    opt.texelSpecular = &specular;
  }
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
  // What the .vlf holds: the scene without its images (the per-texel emission and albedo below
  // carry what the bake took from them).
  d.scene = scene.withoutTextures();
  d.layout = layout;
  d.irradiance = p.irradiance;
  d.tiles = makeTiles(scene, layout, lf.directional, p.directional);
  d.emitters = std::move(emitters);
  if (scene.hasTexturedEmitters()) d.emission = texelEmission(scene, layout);
  d.albedo = std::move(albedo);
  d.specular = std::move(specular);
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  d.info.bakeSeconds = total;
  if (stats) {
    stats->rasterSeconds = std::chrono::duration<double>(t1 - t0).count();
    stats->propagateSeconds = p.seconds;
    stats->directSeconds = directSeconds;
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
