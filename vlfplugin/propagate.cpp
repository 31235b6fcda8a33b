#include "vlfplugin/propagate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "vlfplugin/psf_raster.h"

namespace glcave::vlf {
namespace {

template <typename F>
void parallelFor(int threads, size_t count, F&& body) {
  std::atomic<size_t> next{0};
  auto worker = [&](int thread) {
    for (size_t k; (k = next.fetch_add(1)) < count;) body(thread, k);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
}

int clampThreads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::min(threads, 64);
}

}  // namespace

uint64_t LightField::bytes() const {
  return pairCount * 2 * sizeof(uint32_t) + crossingsPerTexel.size() * sizeof(uint32_t);
}

LightField buildLightField(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                           int resolution, int threads) {
  threads = clampThreads(threads);
  LightField lf;
  lf.pairs.resize(dirs.psfCount());
  std::vector<std::vector<uint32_t>> counts(threads, std::vector<uint32_t>(layout.count, 0));
  std::vector<uint64_t> crossings(threads, 0);
  parallelFor(threads, dirs.psfCount(), [&](int thread, size_t psf) {
    const PsfFrame frame = PsfFrame::make(dirs.psfDirection(psf), scene.bounds, resolution);
    const PsfRays rays = rasterisePsf(scene, frame);
    auto& out = lf.pairs[psf];
    auto& count = counts[thread];
    crossings[thread] += rays.hits.size();
    out.reserve(2 * rays.hits.size());
    for (size_t r = 0; r < rays.rayCount(); ++r) {
      uint32_t prevElement = 0;
      for (uint32_t k = rays.start[r]; k < rays.start[r + 1]; ++k) {
        const Crossing& c = rays.hits[k];
        const uint32_t texel = layout.texelOf(c.tri, c.b1, c.b2);
        ++count[texel];
        const uint32_t facingMinus = 2 * texel + (c.frontForward ? 0u : 1u);
        const uint32_t facingPlus = 2 * texel + (c.frontForward ? 1u : 0u);
        if (k > rays.start[r]) {
          out.push_back(prevElement);
          out.push_back(facingMinus);
        }
        prevElement = facingPlus;
      }
    }
    out.shrink_to_fit();
  });
  lf.crossingsPerTexel.assign(layout.count, 0);
  for (int t = 0; t < threads; ++t) {
    for (uint32_t x = 0; x < layout.count; ++x) lf.crossingsPerTexel[x] += counts[t][x];
    lf.crossings += crossings[t];
  }
  for (const auto& p : lf.pairs) lf.pairCount += p.size() / 2;
  return lf;
}

namespace {

template <typename Acc>
Propagation run(const Scene& scene, const TexelLayout& layout, const LightField& field,
                const PropagateOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int threads = clampThreads(opt.threads);
  const size_t elements = size_t{2} * layout.count;
  const double pi = std::numbers::pi;
  std::vector<Acc> dL(elements * 3, Acc(0)), E(elements * 3, Acc(0));
  std::vector<float> rho(elements * 3), area(layout.count);
  Propagation out;
  for (uint32_t tri = 0; tri < scene.triangles.size(); ++tri) {
    const Material& m = scene.materialOf(scene.triangles[tri]);
    const uint32_t T2 = layout.res[tri] * layout.res[tri];
    for (uint32_t x = layout.offset[tri]; x < layout.offset[tri] + T2; ++x) {
      area[x] = layout.texelArea[tri];
      for (int c = 0; c < 3; ++c) {
        rho[6 * x + c] = rho[6 * x + 3 + c] = m.kd[c];
        dL[6 * x + c] = static_cast<Acc>(m.ke[c]);  // front side emits
        out.emitted += pi * m.ke[c] * area[x] / 3.0;
      }
    }
  }
  std::vector<std::vector<Acc>> partial(threads, std::vector<Acc>(elements * 3));
  double first = 0.0;
  for (int k = 1; k <= opt.iterations; ++k) {
    for (auto& p : partial) std::fill(p.begin(), p.end(), Acc(0));
    parallelFor(threads, field.pairs.size(), [&](int thread, size_t psf) {
      Acc* S = partial[thread].data();
      const Acc* L = dL.data();
      const auto& pairs = field.pairs[psf];
      for (size_t q = 0; q + 1 < pairs.size(); q += 2) {
        const size_t a = size_t{3} * pairs[q], b = size_t{3} * pairs[q + 1];
        S[a] += L[b];
        S[a + 1] += L[b + 1];
        S[a + 2] += L[b + 2];
        S[b] += L[a];
        S[b + 1] += L[a + 1];
        S[b + 2] += L[a + 2];
      }
    });
    double received = 0.0, absorbed = 0.0, reflected = 0.0;
    for (size_t e = 0; e < elements; ++e) {
      const uint32_t texel = static_cast<uint32_t>(e / 2);
      const uint32_t w = field.crossingsPerTexel[texel];
      for (int c = 0; c < 3; ++c) {
        const size_t i = 3 * e + c;
        Acc s = partial[0][i];
        for (int t = 1; t < threads; ++t) s += partial[t][i];
        const Acc dE = w ? static_cast<Acc>(pi) * s / static_cast<Acc>(w) : Acc(0);
        E[i] += dE;
        dL[i] = static_cast<Acc>(rho[i]) * s / static_cast<Acc>(w ? w : 1);  // (rho/pi) dE
        const double p = static_cast<double>(dE) * area[texel] / 3.0;
        received += p;
        absorbed += (1.0 - rho[i]) * p;
        reflected += rho[i] * p;
      }
    }
    out.received.push_back(received);
    out.absorbed += absorbed;
    out.pending = reflected;
    out.iterations = k;
    if (k == 1) first = received;
    if (opt.progress)
      opt.progress({k, received, std::chrono::duration<double>(Clock::now() - t0).count()});
    if (opt.relativeResidualStop > 0.0 && first > 0.0 &&
        received < opt.relativeResidualStop * first)
      break;
  }
  out.irradiance.resize(elements * 3);
  for (size_t i = 0; i < E.size(); ++i) out.irradiance[i] = static_cast<float>(E[i]);
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace

Propagation propagate(const Scene& scene, const TexelLayout& layout, const LightField& field,
                      const PropagateOptions& options) {
  return options.accumulation == Accumulation::Float64 ? run<double>(scene, layout, field, options)
                                                       : run<float>(scene, layout, field, options);
}

}  // namespace glcave::vlf
