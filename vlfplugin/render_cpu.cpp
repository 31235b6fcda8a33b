#include "vlfplugin/render_cpu.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

namespace glcave::vlf {
namespace {

int resolveThreads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::min(threads, 64);
}

template <typename F>
void forRows(int threads, int rows, F&& body) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int y; (y = next.fetch_add(1)) < rows;) body(y);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

// splitmix64-seeded xoshiro-like generator: small, fast, per pixel.
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

void basis(const glm::dvec3& n, glm::dvec3* t, glm::dvec3* b) {
  const glm::dvec3 a = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  *t = glm::normalize(glm::cross(a, n));
  *b = glm::cross(n, *t);
}

double luminance(const Color3f& c) {
  return (double(c.x) + c.y + c.z) / 3.0;
}

}  // namespace

RgbImage renderVlfCpu(const VlfShading& shading, const RayScene& rays, const Camera& cam,
                      int threads) {
  RgbImage im(cam.width, cam.height);
  forRows(resolveThreads(threads), cam.height, [&](int y) {
    for (int x = 0; x < cam.width; ++x) {
      const glm::dvec3 d = cam.ray(x + 0.5, y + 0.5);
      RayHit h;
      if (!rays.intersect(cam.eye, d, 0.0, std::numeric_limits<double>::max(), &h)) continue;
      const Color3f L = shading.radiance(h.tri, h.b1, h.b2, -d);
      for (int c = 0; c < 3; ++c) im.at(x, y)[c] = L[c];
    }
  });
  return im;
}

ReferenceResult renderReference(const Scene& scene, const RayScene& rays, const Camera& cam,
                                const ReferenceOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  ReferenceResult out;
  out.mean = RgbImage(cam.width, cam.height);
  out.standardError = RgbImage(cam.width, cam.height);
  const double eps = 1e-5 * std::max(1e-30, double(scene.bounds.diagonal()));
  // Emitters sampled by power: area x mean Ke (a textured emitter: the luminance of its mean
  // Le), a uniform point on the triangle, Le evaluated there.
  std::vector<uint32_t> lights;
  std::vector<double> cdf, lumOf(scene.triangles.size(), 0.0);
  double total = 0.0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materialOf(scene.triangles[t]);
    if (!m.emissive()) continue;
    lumOf[t] = m.emissionTexture >= 0 ? luminance(Color3f(scene.meanEmission(t))) : luminance(m.ke);
    if (!(lumOf[t] > 0.0)) continue;
    total += double(scene.triangles[t].area()) * lumOf[t];
    lights.push_back(t);
    cdf.push_back(total);
  }
  std::atomic<uint64_t> rayCount{0}, rejected{0};
  const double invPi = 1.0 / std::numbers::pi;
  forRows(resolveThreads(opt.threads), cam.height, [&](int y) {
    uint64_t localRays = 0, localRejected = 0;
    for (int x = 0; x < cam.width; ++x) {
      Rng rng(opt.seed * 0x100000001B3ull + uint64_t(y) * 65537u + uint64_t(x) * 7919u + 1);
      for (int i = 0; i < 8; ++i) rng.next();
      const glm::dvec3 primary = cam.ray(x + 0.5, y + 0.5);
      glm::dvec3 sum(0.0), sumSq(0.0);
      for (int s = 0; s < opt.samples; ++s) {
        glm::dvec3 L(0.0), beta(1.0), org = cam.eye, dir = primary;
        bool countEmission = true;
        for (int depth = 0; depth < opt.maxDepth; ++depth) {
          RayHit h;
          ++localRays;
          // tnear 0: the origin is already eps off the surface on the side the ray leaves to;
          // a positive tnear would skip the neighbouring face where a path meets an edge.
          if (!rays.intersect(org, dir, 0.0, std::numeric_limits<double>::max(), &h)) break;
          const Triangle& tri = scene.triangles[h.tri];
          const Material& m = scene.materialOf(tri);
          const glm::dvec3 n(tri.normal());
          const glm::dvec3 wo = -dir;
          const bool front = glm::dot(n, wo) > 0.0;
          const glm::dvec3 ns = front ? n : -n;  // normal on the eye's side
          const glm::dvec3 p = org + h.t * dir;
          if (countEmission && front && m.emissive())
            L += beta * glm::dvec3(scene.emission(h.tri, h.b1, h.b2));
          const Color3f kd = scene.albedo(h.tri, h.b1, h.b2);  // Kd x the albedo texture
          // Ks, or Ks x the specular texture (a textured metal) at the hit point.
          const Color3f ks = scene.specular(h.tri, h.b1, h.b2);
          const double pd = luminance(kd), ps = luminance(ks);
          if (pd + ps <= 0.0) break;
          const double chooseDiffuse = pd / (pd + ps);
          if (rng.uniform() < chooseDiffuse) {
            beta *= glm::dvec3(kd) / chooseDiffuse;
            // Next-event estimation: one point on an emitter chosen by power.
            if (opt.nextEvent && total > 0.0) {
              const double u = rng.uniform() * total;
              const size_t li = std::min<size_t>(
                  std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), lights.size() - 1);
              const Triangle& lt = scene.triangles[lights[li]];
              double r1 = rng.uniform(), r2 = rng.uniform();
              if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
              const glm::dvec3 q = glm::dvec3(lt.p[0]) + r1 * glm::dvec3(lt.p[1] - lt.p[0]) +
                                   r2 * glm::dvec3(lt.p[2] - lt.p[0]);
              glm::dvec3 toL = q - p;
              const double dist2 = glm::dot(toL, toL), dist = std::sqrt(dist2);
              toL /= dist;
              const double cosP = glm::dot(ns, toL);
              const double cosL = -glm::dot(glm::dvec3(lt.normal()), toL);
              if (cosP > 0.0 && cosL > 0.0) {
                ++localRays;
                if (!rays.occluded(p + eps * ns, toL, 0.0, dist * (1.0 - 1e-5) - eps)) {
                  const double pdfArea = lumOf[lights[li]] / total;
                  L += beta * glm::dvec3(scene.emission(lights[li], r1, r2)) *
                       (invPi * cosP * cosL / (dist2 * pdfArea));
                }
              }
            }
            glm::dvec3 t, b;
            basis(ns, &t, &b);
            const double r = std::sqrt(rng.uniform()), phi = 2.0 * std::numbers::pi * rng.uniform();
            dir = glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b +
                                 std::sqrt(std::max(0.0, 1.0 - r * r)) * ns);
            countEmission = !opt.nextEvent;
          } else {
            beta *= glm::dvec3(ks) / (1.0 - chooseDiffuse);
            const glm::dvec3 refl = 2.0 * glm::dot(ns, wo) * ns - wo;
            if (m.mirror()) {
              dir = refl;
            } else {
              // Density proportional to cos^Ns(angle to refl) x cos(theta) on the hemisphere:
              // propose from the cos^Ns lobe, keep with probability cos(theta).
              glm::dvec3 t, b;
              basis(refl, &t, &b);
              bool ok = false;
              for (int tries = 0; tries < 100000 && !ok; ++tries) {
                const double cosA = std::pow(rng.uniform(), 1.0 / (double(m.ns) + 1.0));
                const double sinA = std::sqrt(std::max(0.0, 1.0 - cosA * cosA));
                const double phi = 2.0 * std::numbers::pi * rng.uniform();
                const glm::dvec3 wi =
                    sinA * std::cos(phi) * t + sinA * std::sin(phi) * b + cosA * refl;
                const double c = glm::dot(wi, ns);
                if (c > 0.0 && rng.uniform() < c) {
                  dir = glm::normalize(wi);
                  ok = true;
                } else {
                  ++localRejected;
                }
              }
              if (!ok) break;
            }
            countEmission = true;
          }
          org = p + eps * (glm::dot(dir, n) > 0.0 ? n : -n);
          if (depth >= 3) {
            const double q = std::min(0.95, std::max({beta.x, beta.y, beta.z}));
            if (rng.uniform() >= q) break;
            beta /= q;
          }
        }
        sum += L;
        sumSq += L * L;
      }
      const double n = opt.samples;
      for (int c = 0; c < 3; ++c) {
        const double mean = sum[c] / n;
        const double var = n > 1 ? std::max(0.0, (sumSq[c] / n - mean * mean) * n / (n - 1)) : 0.0;
        out.mean.at(x, y)[c] = float(mean);
        out.standardError.at(x, y)[c] = float(std::sqrt(var / n));
      }
    }
    rayCount += localRays;
    rejected += localRejected;
  });
  out.rays = rayCount;
  out.rejectedLobeSamples = rejected;
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace glcave::vlf
