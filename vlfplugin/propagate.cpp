#include "vlfplugin/propagate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>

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
  uint64_t b = pairCount * 2 * sizeof(uint32_t) + crossingsPerTexel.size() * sizeof(uint32_t);
  for (const auto& p : ndPairs) b += p.size() * sizeof(uint32_t);
  return b + ndCrossings.size() * sizeof(uint32_t);
}

DirectionalLayout DirectionalLayout::make(const Scene& scene, const TexelLayout& layout,
                                          uint32_t psfs) {
  DirectionalLayout d;
  d.psfs = psfs;
  d.base.assign(scene.triangles.size(), kNone);
  uint64_t n = 0;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    if (!scene.materialOf(scene.triangles[t]).specular()) continue;
    d.base[t] = static_cast<uint32_t>(n);
    n += uint64_t{layout.res[t]} * layout.res[t];
  }
  if (n * 2 * psfs * 3 > (uint64_t{1} << 32))
    throw std::invalid_argument("non-diffuse radiance tiles too large (" + std::to_string(n) +
                                " texels x " + std::to_string(psfs) +
                                " directions): use a coarser --specular-texel");
  d.texels = static_cast<uint32_t>(n);
  return d;
}

ReflectionOperator makeReflectionOperator(const DirectionSet& dirs, const glm::dvec3& nIn,
                                          const Material& m) {
  const glm::dvec3 n = glm::normalize(nIn);
  const uint32_t P = static_cast<uint32_t>(dirs.psfCount());
  auto slotDir = [&](uint32_t p) {
    const glm::dvec3 d = dirs.psfDirection(p);
    return glm::dot(d, n) >= 0.0 ? d : -d;
  };
  ReflectionOperator op;
  op.start.push_back(0);
  std::vector<std::pair<uint32_t, double>> lobe;
  for (uint32_t j = 0; j < P; ++j) {
    const glm::dvec3 wo = slotDir(j);
    const glm::dvec3 r = 2.0 * glm::dot(n, wo) * n - wo;  // mirror direction, same hemisphere
    lobe.clear();
    if (m.mirror()) {
      const DirectionLookup l = dirs.lookup(r);
      for (int c = 0; c < 3; ++c) {
        const glm::dvec3 d =
            l.reversed[c] ? -dirs.psfDirection(l.psf[c]) : dirs.psfDirection(l.psf[c]);
        if (glm::dot(d, n) > 0.0 && l.weight[c] > 0.0) lobe.emplace_back(l.psf[c], l.weight[c]);
      }
    } else {
      double best = 0.0;
      for (uint32_t k = 0; k < P; ++k) {
        const glm::dvec3 wi = slotDir(k);
        const double c = glm::dot(wi, r), cosTheta = glm::dot(wi, n);
        if (c <= 0.0 || cosTheta <= 0.0) continue;
        const double w = std::pow(c, double(m.ns)) * cosTheta;
        if (w > 0.0) lobe.emplace_back(k, w), best = std::max(best, w);
      }
      std::erase_if(lobe, [&](const auto& e) { return e.second < 1e-3 * best; });
    }
    double sum = 0.0;
    for (const auto& e : lobe) sum += e.second;
    for (const auto& e : lobe) {
      op.slot.push_back(e.first);
      op.weight.push_back(static_cast<float>(e.second / sum));
    }
    op.start.push_back(static_cast<uint32_t>(op.slot.size()));
  }
  return op;
}

LightField buildLightField(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                           int resolution, int threads) {
  threads = clampThreads(threads);
  LightField lf;
  lf.pairs.resize(dirs.psfCount());
  lf.ndPairs.resize(dirs.psfCount());
  lf.directional = DirectionalLayout::make(scene, layout, static_cast<uint32_t>(dirs.psfCount()));
  const DirectionalLayout& dl = lf.directional;
  const uint32_t P = dl.psfs;
  lf.ndCrossings.assign(size_t{dl.texels} * P, 0);
  std::vector<std::vector<uint32_t>> counts(threads, std::vector<uint32_t>(layout.count, 0));
  std::vector<uint64_t> crossings(threads, 0);
  parallelFor(threads, dirs.psfCount(), [&](int thread, size_t psf) {
    const PsfFrame frame = PsfFrame::make(dirs.psfDirection(psf), scene.bounds, resolution);
    const PsfRays rays = rasterisePsf(scene, frame);
    auto& out = lf.pairs[psf];
    auto& ndOut = lf.ndPairs[psf];
    auto& count = counts[thread];
    crossings[thread] += rays.hits.size();
    out.reserve(2 * rays.hits.size());
    // Non-diffuse element of (texel of triangle tri, side), or kNone.
    auto ndElement = [&](uint32_t tri, uint32_t texel, uint32_t side) {
      const uint32_t b = dl.base[tri];
      return b == DirectionalLayout::kNone ? b : 2 * (b + texel - layout.offset[tri]) + side;
    };
    for (size_t r = 0; r < rays.rayCount(); ++r) {
      uint32_t prevElement = 0, prevNd = DirectionalLayout::kNone;
      for (uint32_t k = rays.start[r]; k < rays.start[r + 1]; ++k) {
        const Crossing& c = rays.hits[k];
        const uint32_t texel = layout.texelOf(c.tri, c.b1, c.b2);
        ++count[texel];
        const uint32_t sideMinus = c.frontForward ? 0u : 1u;
        const uint32_t facingMinus = 2 * texel + sideMinus;
        const uint32_t facingPlus = 2 * texel + (1u - sideMinus);
        const uint32_t ndMinus = ndElement(c.tri, texel, sideMinus);
        const uint32_t ndPlus = ndElement(c.tri, texel, 1u - sideMinus);
        // Each PSF is handled by one thread, so its slot of the per-PSF count is race free.
        if (ndMinus != DirectionalLayout::kNone) ++lf.ndCrossings[size_t{ndMinus / 2} * P + psf];
        if (k > rays.start[r]) {
          if (prevNd == DirectionalLayout::kNone && ndMinus == DirectionalLayout::kNone) {
            out.push_back(prevElement);
            out.push_back(facingMinus);
          } else {
            ndOut.insert(ndOut.end(), {prevElement, facingMinus, prevNd, ndMinus});
          }
        }
        prevElement = facingPlus;
        prevNd = ndPlus;
      }
    }
    out.shrink_to_fit();
    ndOut.shrink_to_fit();
  });
  lf.crossingsPerTexel.assign(layout.count, 0);
  for (int t = 0; t < threads; ++t) {
    for (uint32_t x = 0; x < layout.count; ++x) lf.crossingsPerTexel[x] += counts[t][x];
    lf.crossings += crossings[t];
  }
  for (const auto& p : lf.pairs) lf.pairCount += p.size() / 2;
  for (const auto& p : lf.ndPairs) lf.pairCount += p.size() / 4;
  return lf;
}

namespace {

template <typename Acc>
Propagation run(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                const LightField& field, const PropagateOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int threads = clampThreads(opt.threads);
  const size_t elements = size_t{2} * layout.count;
  const double pi = std::numbers::pi;
  std::vector<Acc> dL(elements * 3, Acc(0)), E(elements * 3, Acc(0));
  std::vector<float> rho(elements * 3), refl(elements * 3), area(layout.count);
  Propagation out;
  // Emission per texel (front side): Ke, or a textured emitter's mean over the texel.
  const std::vector<float> le = texelEmission(scene, layout);
  // Diffuse albedo per texel (both sides): Kd, or Kd x the albedo texture's mean over the texel.
  std::vector<float> ownAlbedo;
  if (!opt.texelAlbedo) ownAlbedo = texelAlbedo(scene, layout);
  const std::vector<float>& kd = opt.texelAlbedo ? *opt.texelAlbedo : ownAlbedo;
  // Specular reflectance per texel (both sides), only with specular textures: Ks x the texture's
  // mean over the texel; empty: the material's Ks.
  std::vector<float> ownSpecular;
  if (!opt.texelSpecular && scene.hasTexturedSpecular()) ownSpecular = texelSpecular(scene, layout);
  const std::vector<float>* ksTexel = opt.texelSpecular ? opt.texelSpecular : &ownSpecular;
  if (ksTexel->empty()) ksTexel = nullptr;
  const auto ksAt = [&](const Material& m, uint32_t texel) {
    return ksTexel ? Color3f((*ksTexel)[3 * size_t{texel}], (*ksTexel)[3 * size_t{texel} + 1],
                             (*ksTexel)[3 * size_t{texel} + 2])
                   : m.ks;
  };
  for (uint32_t tri = 0; tri < scene.triangles.size(); ++tri) {
    const Material& m = scene.materialOf(scene.triangles[tri]);
    const uint32_t T2 = layout.res[tri] * layout.res[tri];
    for (uint32_t x = layout.offset[tri]; x < layout.offset[tri] + T2; ++x) {
      area[x] = layout.texelArea[tri];
      const Color3f ks = ksAt(m, x);
      for (int c = 0; c < 3; ++c) {
        rho[6 * x + c] = rho[6 * x + 3 + c] = kd[3 * x + c];
        refl[6 * x + c] = refl[6 * x + 3 + c] = kd[3 * x + c] + ks[c];  // for the power balance
        dL[6 * x + c] = static_cast<Acc>(le[3 * x + c]);                // front side emits
        out.emitted += pi * le[3 * x + c] * area[x] / 3.0;
      }
    }
  }
  std::vector<std::vector<Acc>> partial(threads, std::vector<Acc>(elements * 3));

  // Directional (non-diffuse) state: per nd element P slots of RGB.
  const DirectionalLayout& dl = field.directional;
  const uint32_t P = dl.psfs;
  const size_t ndElements = size_t{2} * dl.texels;
  std::vector<Acc> dLdir(ndElements * P * 3, Acc(0)), Ldir(ndElements * P * 3, Acc(0));
  std::vector<std::vector<Acc>> partialDir(dl.any() ? threads : 0,
                                           std::vector<Acc>(ndElements * P * 3));
  // Operators per (triangle, side), shared between triangles of one material and plane normal.
  std::vector<const ReflectionOperator*> opOf(ndElements, nullptr);
  std::vector<Color3f> ksOf(ndElements);
  std::map<std::tuple<uint32_t, int, int, int>, ReflectionOperator> ops;
  for (uint32_t tri = 0; tri < scene.triangles.size() && dl.any(); ++tri) {
    if (dl.base[tri] == DirectionalLayout::kNone) continue;
    const Triangle& t = scene.triangles[tri];
    for (int side = 0; side < 2; ++side) {
      const glm::dvec3 n = glm::dvec3(t.normal()) * (side ? -1.0 : 1.0);
      const auto key = std::make_tuple(t.material, int(std::lround(n.x * 1e6)),
                                       int(std::lround(n.y * 1e6)), int(std::lround(n.z * 1e6)));
      auto it = ops.find(key);
      if (it == ops.end())
        it = ops.emplace(key, makeReflectionOperator(dirs, n, scene.materialOf(t))).first;
      const uint32_t T2 = layout.res[tri] * layout.res[tri];
      for (uint32_t x = 0; x < T2; ++x) {
        const size_t e = 2 * (size_t{dl.base[tri]} + x) + side;
        opOf[e] = &it->second;
        ksOf[e] = ksAt(scene.materialOf(t), layout.offset[tri] + x);
      }
    }
  }
  double first = 0.0;
  for (int k = 1; k <= opt.iterations; ++k) {
    for (auto& p : partial) std::fill(p.begin(), p.end(), Acc(0));
    for (auto& p : partialDir) std::fill(p.begin(), p.end(), Acc(0));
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
      // Segments with a non-diffuse end: what leaves a non-diffuse element along this PSF is its
      // diffuse part plus its directional radiance in this PSF's slot; what arrives there is
      // also gathered per slot.
      const auto& nd = field.ndPairs[psf];
      Acc* Sd = dl.any() ? partialDir[thread].data() : nullptr;
      for (size_t q = 0; q + 3 < nd.size(); q += 4) {
        const size_t a = size_t{3} * nd[q], b = size_t{3} * nd[q + 1];
        const uint32_t na = nd[q + 2], nb = nd[q + 3];
        Acc outA[3] = {L[a], L[a + 1], L[a + 2]}, outB[3] = {L[b], L[b + 1], L[b + 2]};
        if (na != DirectionalLayout::kNone) {
          const Acc* D = dLdir.data() + (size_t{na} * P + psf) * 3;
          for (int c = 0; c < 3; ++c) outA[c] += D[c];
        }
        if (nb != DirectionalLayout::kNone) {
          const Acc* D = dLdir.data() + (size_t{nb} * P + psf) * 3;
          for (int c = 0; c < 3; ++c) outB[c] += D[c];
        }
        for (int c = 0; c < 3; ++c) {
          S[a + c] += outB[c];
          S[b + c] += outA[c];
        }
        if (na != DirectionalLayout::kNone)
          for (int c = 0; c < 3; ++c) Sd[(size_t{na} * P + psf) * 3 + c] += outB[c];
        if (nb != DirectionalLayout::kNone)
          for (int c = 0; c < 3; ++c) Sd[(size_t{nb} * P + psf) * 3 + c] += outA[c];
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
        Acc dE = w ? static_cast<Acc>(pi) * s / static_cast<Acc>(w) : Acc(0);
        if (k == 1 && opt.directIrradiance) dE = static_cast<Acc>((*opt.directIrradiance)[i]);
        E[i] += dE;
        dL[i] = static_cast<Acc>(rho[i]) * dE / static_cast<Acc>(pi);
        const double p = static_cast<double>(dE) * area[texel] / 3.0;
        received += p;
        absorbed += (1.0 - refl[i]) * p;
        reflected += refl[i] * p;
      }
    }
    // Non-diffuse elements: incoming radiance per slot (mean over the texel's crossings in that
    // PSF; slots without crossings are invalid and left out of the operator's weights), then
    // the reflection operator gives the outgoing directional radiance.
    if (dl.any()) {
      // Mean incoming radiance per slot, in place in the first thread's buffer.
      parallelFor(threads, ndElements, [&](int, size_t e) {
        const uint32_t* cnt = field.ndCrossings.data() + (e / 2) * P;
        Acc* lin = partialDir[0].data() + e * P * 3;
        for (uint32_t q = 0; q < P; ++q)
          for (int c = 0; c < 3; ++c) {
            Acc v = lin[3 * q + c];
            for (int t = 1; t < threads; ++t) v += partialDir[t][(e * P + q) * 3 + c];
            lin[3 * q + c] = cnt[q] ? v / static_cast<Acc>(cnt[q]) : Acc(0);
          }
      });
      parallelFor(threads, ndElements, [&](int, size_t e) {
        const uint32_t* cnt = field.ndCrossings.data() + (e / 2) * P;
        const ReflectionOperator& op = *opOf[e];
        const Acc* lin = partialDir[0].data() + e * P * 3;
        Acc* dst = dLdir.data() + e * P * 3;
        Acc* tot = Ldir.data() + e * P * 3;
        for (uint32_t j = 0; j < P; ++j) {
          Acc acc[3] = {0, 0, 0}, wsum = 0;
          for (uint32_t q = op.start[j]; q < op.start[j + 1]; ++q) {
            const uint32_t slot = op.slot[q];
            if (cnt[slot] == 0) continue;
            const Acc w = static_cast<Acc>(op.weight[q]);
            acc[0] += w * lin[3 * slot];
            acc[1] += w * lin[3 * slot + 1];
            acc[2] += w * lin[3 * slot + 2];
            wsum += w;
          }
          for (int c = 0; c < 3; ++c) {
            const Acc v = wsum > 0 ? static_cast<Acc>(ksOf[e][c]) * acc[c] / wsum : Acc(0);
            dst[3 * j + c] = v;
            tot[3 * j + c] += v;
          }
        }
      });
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
  out.directional.resize(Ldir.size());
  for (size_t i = 0; i < Ldir.size(); ++i) out.directional[i] = static_cast<float>(Ldir[i]);
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace

Propagation propagate(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                      const LightField& field, const PropagateOptions& options) {
  return options.accumulation == Accumulation::Float64
             ? run<double>(scene, dirs, layout, field, options)
             : run<float>(scene, dirs, layout, field, options);
}

}  // namespace glcave::vlf
