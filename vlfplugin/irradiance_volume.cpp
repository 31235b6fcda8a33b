#include "vlfplugin/irradiance_volume.h"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <thread>

#include "vlfplugin/directions.h"
#include "vlfplugin/render_cpu.h"

namespace glcave::vlf {
namespace {

constexpr double kPi = std::numbers::pi;

int resolveThreads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::min(threads, 64);
}

template <typename F>
void parallelFor(int threads, size_t count, F&& body) {
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < count;) body(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads && size_t(t) < count; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

struct Rng {  // splitmix64
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
  glm::dvec3 unitVector() {
    const double z = 2.0 * uniform() - 1.0, phi = 2.0 * kPi * uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

double lum(const glm::dvec3& c) {
  return (c.x + c.y + c.z) / 3.0;
}

// Solid angle of the spherical triangle (a, b, c) (Van Oosterom and Strackee).
double sphericalArea(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const double num = std::abs(glm::dot(a, glm::cross(b, c)));
  const double den = 1.0 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a);
  return 2.0 * std::atan2(num, den);
}

}  // namespace

std::array<double, kShCount> shBasis(const glm::dvec3& w) {
  const double x = w.x, y = w.y, z = w.z;
  return {0.28209479177387814,
          0.4886025119029199 * y,
          0.4886025119029199 * z,
          0.4886025119029199 * x,
          1.0925484305920792 * x * y,
          1.0925484305920792 * y * z,
          0.31539156525252005 * (3.0 * z * z - 1.0),
          1.0925484305920792 * x * z,
          0.5462742152960396 * (x * x - y * y)};
}

double shBandFactor(int l) {
  return l == 0 ? kPi : (l == 1 ? 2.0 * kPi / 3.0 : kPi / 4.0);
}

SphereQuadrature SphereQuadrature::icosahedral(int frequency) {
  const DirectionSet ds(frequency);
  SphereQuadrature q;
  q.dirs = ds.directions();
  q.weight.assign(q.dirs.size(), 0.0);
  for (const auto& t : ds.triangles()) {
    const double a = sphericalArea(q.dirs[t[0]], q.dirs[t[1]], q.dirs[t[2]]) / 3.0;
    for (uint32_t v : t) q.weight[v] += a;
  }
  return q;
}

ShRgb projectRadiance(const SphereQuadrature& q, const std::vector<glm::dvec3>& radiance) {
  ShRgb s;
  for (size_t i = 0; i < q.dirs.size(); ++i) {
    const auto y = shBasis(q.dirs[i]);
    for (int k = 0; k < kShCount; ++k) s.c[k] += (q.weight[i] * y[k]) * radiance[i];
  }
  return s;
}

void addDirectionalSource(ShRgb* s, const glm::dvec3& w, const glm::dvec3& power) {
  const auto y = shBasis(glm::normalize(w));
  for (int k = 0; k < kShCount; ++k) s->c[k] += y[k] * power;
}

ShRgb irradianceFromRadiance(const ShRgb& l) {
  ShRgb e;
  for (int k = 0; k < kShCount; ++k) e.c[k] = shBandFactor(shBand(k)) * l.c[k];
  return e;
}

std::array<double, 3> shWindowFactors(ShWindow w) {
  switch (w) {
    case ShWindow::kHanning:
      return {1.0, 0.5 * (1.0 + std::cos(kPi / 3.0)), 0.5 * (1.0 + std::cos(2.0 * kPi / 3.0))};
    case ShWindow::kLanczos:
      return {1.0, std::sin(kPi / 3.0) / (kPi / 3.0),
              std::sin(2.0 * kPi / 3.0) / (2.0 * kPi / 3.0)};
    case ShWindow::kNone:
      break;
  }
  return {1.0, 1.0, 1.0};
}

const char* shWindowName(ShWindow w) {
  return w == ShWindow::kHanning ? "hanning" : (w == ShWindow::kLanczos ? "lanczos" : "none");
}

std::optional<ShWindow> parseShWindow(const std::string& name) {
  if (name == "none") return ShWindow::kNone;
  if (name == "hanning") return ShWindow::kHanning;
  if (name == "lanczos") return ShWindow::kLanczos;
  return std::nullopt;
}

glm::dvec3 evalIrradianceSh(const ShRgb& e, const glm::dvec3& n, const IrradianceEval& how) {
  const auto y = shBasis(glm::normalize(n));
  const auto w = shWindowFactors(how.window);
  glm::dvec3 r(0.0);
  for (int k = 0; k < kShCount; ++k) r += (w[shBand(k)] * y[k]) * e.c[k];
  if (how.clampZero) r = glm::max(r, glm::dvec3(0.0));
  return r;
}

IrradianceSample gatherVlfIrradiance(const VlfShading& shading, const RayScene& rays,
                                     const SphereQuadrature& q, const glm::dvec3& p) {
  std::vector<glm::dvec3> L(q.dirs.size(), glm::dvec3(0.0));
  size_t back = 0;
  const Scene& scene = shading.data().scene;
  for (size_t i = 0; i < q.dirs.size(); ++i) {
    RayHit h;
    if (!rays.intersect(p, q.dirs[i], 0.0, std::numeric_limits<double>::max(), &h)) continue;
    const glm::dvec3 toP = -q.dirs[i];
    if (glm::dot(glm::dvec3(scene.triangles[h.tri].normal()), toP) < 0.0) ++back;
    L[i] = glm::dvec3(shading.radiance(h.tri, h.b1, h.b2, toP));
  }
  IrradianceSample s;
  s.e = irradianceFromRadiance(projectRadiance(q, L));
  s.backFraction = q.dirs.empty() ? 0.0 : double(back) / double(q.dirs.size());
  return s;
}

glm::dvec3 gatherVlfIrradianceCosine(const VlfShading& shading, const RayScene& rays,
                                     const SphereQuadrature& q, const glm::dvec3& p,
                                     const glm::dvec3& n) {
  const glm::dvec3 nn = glm::normalize(n);
  glm::dvec3 e(0.0);
  for (size_t i = 0; i < q.dirs.size(); ++i) {
    const double c = glm::dot(q.dirs[i], nn);
    RayHit h;
    if (c <= 0.0 || !rays.intersect(p, q.dirs[i], 0.0, std::numeric_limits<double>::max(), &h))
      continue;
    e += (q.weight[i] * c) * glm::dvec3(shading.radiance(h.tri, h.b1, h.b2, -q.dirs[i]));
  }
  return e;
}

size_t IrradianceVolume::validCount() const {
  size_t c = 0;
  for (size_t v = 0; v < voxels(); ++v) c += validity(v) > 0.0f;
  return c;
}

std::array<int, 3> resolutionForVoxelSize(const Bounds3f& b, double size) {
  std::array<int, 3> r{1, 1, 1};
  for (int a = 0; a < 3; ++a)
    r[a] = int(std::clamp(std::ceil(double(b.hi[a] - b.lo[a]) / size), 1.0, 1024.0));
  return r;
}

IrradianceVolume buildIrradianceVolume(const VlfShading& shading, const RayScene& rays,
                                       const IrradianceVolumeOptions& o,
                                       IrradianceBuildStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const Bounds3f& b = shading.data().scene.bounds;
  IrradianceVolume v;
  v.n = o.voxelSize > 0.0 ? resolutionForVoxelSize(b, o.voxelSize) : o.resolution;
  const double grow = 1e-4 * std::max(1e-30, double(b.diagonal()));
  v.lo = glm::dvec3(b.lo) - grow;
  v.hi = glm::dvec3(b.hi) + grow;
  const int f = o.gatherFrequency > 0 ? o.gatherFrequency : int(shading.data().info.frequency);
  const SphereQuadrature q = SphereQuadrature::icosahedral(std::max(1, f));
  v.gatherDirections = uint32_t(q.dirs.size());
  v.data.assign(v.voxels() * IrradianceVolume::kFloatsPerVoxel, 0.0f);
  v.freeDistance.assign(v.voxels() * 6, 1.0f);
  const glm::dvec3 spacing = v.voxelSize();
  std::atomic<size_t> invalid{0};
  parallelFor(resolveThreads(o.threads), v.voxels(), [&](size_t idx) {
    const int i = int(idx % size_t(v.n[0]));
    const int j = int((idx / size_t(v.n[0])) % size_t(v.n[1]));
    const int k = int(idx / (size_t(v.n[0]) * size_t(v.n[1])));
    const IrradianceSample s = gatherVlfIrradiance(shading, rays, q, v.centre(i, j, k));
    const float valid = s.backFraction <= o.backFaceLimit ? 1.0f : 0.0f;
    if (valid == 0.0f) ++invalid;
    float* out = v.data.data() + idx * IrradianceVolume::kFloatsPerVoxel;
    for (int c = 0; c < kShCount; ++c)
      for (int ch = 0; ch < 3; ++ch) out[3 * c + ch] = valid * float(s.e.c[c][ch]);
    out[27] = valid;
    for (int d = 0; d < 6; ++d) {
      glm::dvec3 dir(0.0);
      dir[d / 2] = (d & 1) ? -1.0 : 1.0;
      RayHit h;
      if (rays.intersect(v.centre(i, j, k), dir, 0.0, spacing[d / 2], &h))
        v.freeDistance[6 * idx + size_t(d)] = float(std::min(1.0, h.t / spacing[d / 2]));
    }
  });
  if (stats) {
    stats->rays = uint64_t(v.voxels()) * (q.dirs.size() + 6);
    stats->invalid = invalid;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return v;
}

bool interpolateIrradianceVolume(const IrradianceVolume& vol, const glm::dvec3& p, ShRgb* out,
                                 const IrradianceEval& how) {
  const RayScene* visibility = how.visibility;
  const glm::dvec3 spacing = vol.voxelSize();
  // GL's linear filtering: u = (p - lo) / extent in texels minus one half, CLAMP_TO_EDGE.
  int i0[3], i1[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double x = (p[a] - vol.lo[a]) / (vol.hi[a] - vol.lo[a]) * vol.n[a] - 0.5;
    const double fl = std::floor(x);
    t[a] = x - fl;
    i0[a] = std::clamp(int(fl), 0, vol.n[a] - 1);
    i1[a] = std::clamp(int(fl) + 1, 0, vol.n[a] - 1);
  }
  double wsum = 0.0;
  ShRgb acc;
  for (int c = 0; c < 8; ++c) {
    const int ii = (c & 1) ? i1[0] : i0[0], jj = (c & 2) ? i1[1] : i0[1],
              kk = (c & 4) ? i1[2] : i0[2];
    const double w = ((c & 1) ? t[0] : 1.0 - t[0]) * ((c & 2) ? t[1] : 1.0 - t[1]) *
                     ((c & 4) ? t[2] : 1.0 - t[2]);
    if (w <= 0.0) continue;
    const size_t idx = vol.index(ii, jj, kk);
    const float* d = vol.data.data() + idx * IrradianceVolume::kFloatsPerVoxel;
    if (d[27] <= 0.0f) continue;
    if (how.wallTest && !vol.freeDistance.empty()) {
      const glm::dvec3 o = glm::clamp((p - vol.centre(ii, jj, kk)) / spacing, -1.0, 1.0);
      const float* f = vol.freeDistance.data() + 6 * idx;
      bool blocked = false;
      for (int a = 0; a < 3; ++a)
        if (double(o[a] >= 0.0 ? f[2 * a] : f[2 * a + 1]) < std::abs(o[a])) blocked = true;
      if (blocked) continue;
    }
    double vis = 1.0;
    if (visibility) {
      const glm::dvec3 to = vol.centre(ii, jj, kk) - p;
      const double dist = glm::length(to);
      if (dist > 0.0 && visibility->occluded(p, to / dist, 0.0, dist)) vis = 0.0;
    }
    const double ww = w * vis;
    if (ww <= 0.0) continue;
    wsum += ww * d[27];
    for (int k = 0; k < kShCount; ++k)
      acc.c[k] += ww * glm::dvec3(d[3 * k], d[3 * k + 1], d[3 * k + 2]);
  }
  if (wsum <= 1e-6) {  // as the GLSL snippet
    *out = ShRgb{};
    return false;
  }
  for (int k = 0; k < kShCount; ++k) acc.c[k] /= wsum;
  *out = acc;
  return true;
}

glm::dvec3 evalIrradianceVolume(const IrradianceVolume& vol, const glm::dvec3& p,
                                const glm::dvec3& n, const IrradianceEval& how) {
  ShRgb s;
  if (!interpolateIrradianceVolume(vol, p, &s, how)) return glm::dvec3(0.0);
  return evalIrradianceSh(s, n, how);
}

// ---------------------------------------------------------------------------------------------
// File.

namespace {

constexpr char kMagic[8] = {'G', 'L', 'C', 'A', 'V', 'I', 'R', 'V'};
constexpr size_t kHeader = 88;
constexpr uint32_t kFileFloatsPerVoxel = IrradianceVolume::kFloatsPerVoxel + 6;

uint32_t crc(const uint8_t* p, size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt chunk = uInt(std::min<size_t>(n, 1u << 30));
    c = crc32(c, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return uint32_t(c);
}

template <typename T>
void put(std::vector<uint8_t>* b, T v) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));  // little-endian host (x86-64, aarch64), as the .vlf file
  b->insert(b->end(), raw, raw + sizeof(T));
}

template <typename T>
T get(const std::vector<uint8_t>& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

}  // namespace

bool writeIrradianceVolume(const std::string& path, const IrradianceVolume& vol,
                           std::string* error) {
  if (vol.data.size() != vol.voxels() * IrradianceVolume::kFloatsPerVoxel ||
      vol.freeDistance.size() != vol.voxels() * 6) {
    *error = path + ": volume data does not match its sizes";
    return false;
  }
  std::vector<uint8_t> b(kMagic, kMagic + 8);
  put<uint32_t>(&b, kIrvVersion);
  for (int a = 0; a < 3; ++a) put<uint32_t>(&b, uint32_t(vol.n[a]));
  for (int a = 0; a < 3; ++a) put<double>(&b, vol.lo[a]);
  for (int a = 0; a < 3; ++a) put<double>(&b, vol.hi[a]);
  put<uint32_t>(&b, vol.gatherDirections);
  put<uint32_t>(&b, uint32_t(kFileFloatsPerVoxel));
  put<uint64_t>(&b, uint64_t((vol.data.size() + vol.freeDistance.size()) * sizeof(float)));
  const size_t at = b.size();
  b.resize(at + (vol.data.size() + vol.freeDistance.size()) * sizeof(float));
  std::memcpy(b.data() + at, vol.data.data(), vol.data.size() * sizeof(float));
  std::memcpy(b.data() + at + vol.data.size() * sizeof(float), vol.freeDistance.data(),
              vol.freeDistance.size() * sizeof(float));
  put<uint32_t>(&b, crc(b.data(), b.size()));
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    *error = path + ": cannot open for writing";
    return false;
  }
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
  if (!f.good()) {
    *error = path + ": write failed";
    return false;
  }
  return true;
}

std::optional<IrradianceVolume> readIrradianceVolume(const std::string& path, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<IrradianceVolume> {
    *error = path + ": " + why;
    return std::nullopt;
  };
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail("cannot open");
  std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (b.size() >= 8 && std::memcmp(b.data(), kMagic, 8) != 0)
    return fail("not an irradiance volume (bad magic)");
  if (b.size() < 12)
    return fail("truncated (" + std::to_string(b.size()) + " bytes, header needs " +
                std::to_string(kHeader + 4) + ")");
  const uint32_t version = get<uint32_t>(b, 8);
  if (version != kIrvVersion)
    return fail("irradiance volume version " + std::to_string(version) + ", this build reads " +
                std::to_string(kIrvVersion) + " (build it again with vlf irradiance)");
  if (b.size() < kHeader + 4)
    return fail("truncated (" + std::to_string(b.size()) + " bytes, header needs " +
                std::to_string(kHeader + 4) + ")");
  IrradianceVolume v;
  for (int a = 0; a < 3; ++a) {
    const uint32_t n = get<uint32_t>(b, 12 + 4 * a);
    if (n < 1 || n > 1024)
      return fail("bad resolution " + std::to_string(n) + " on axis " + "xyz"[a] + " (1..1024)");
    v.n[a] = int(n);
  }
  for (int a = 0; a < 3; ++a) {
    v.lo[a] = get<double>(b, 24 + 8 * a);
    v.hi[a] = get<double>(b, 48 + 8 * a);
    if (!std::isfinite(v.lo[a]) || !std::isfinite(v.hi[a]) || !(v.hi[a] > v.lo[a]))
      return fail(std::string("bad bounds on axis ") + "xyz"[a]);
  }
  v.gatherDirections = get<uint32_t>(b, 72);
  const uint32_t perVoxel = get<uint32_t>(b, 76);
  if (perVoxel != kFileFloatsPerVoxel)
    return fail(std::to_string(perVoxel) + " floats per voxel, expected " +
                std::to_string(kFileFloatsPerVoxel));
  const uint64_t payload = get<uint64_t>(b, 80);
  const uint64_t expect = uint64_t(v.voxels()) * perVoxel * sizeof(float);
  if (payload != expect)
    return fail("payload of " + std::to_string(payload) + " bytes, the sizes need " +
                std::to_string(expect));
  if (b.size() < kHeader + payload + 4)
    return fail("truncated (" + std::to_string(b.size()) + " bytes, header says " +
                std::to_string(kHeader + payload + 4) + ")");
  if (b.size() > kHeader + payload + 4)
    return fail(std::to_string(b.size() - (kHeader + payload + 4)) +
                " trailing bytes after the checksum");
  if (get<uint32_t>(b, kHeader + payload) != crc(b.data(), kHeader + payload))
    return fail("checksum mismatch (corrupt file)");
  v.data.resize(v.voxels() * IrradianceVolume::kFloatsPerVoxel);
  v.freeDistance.resize(v.voxels() * 6);
  std::memcpy(v.data.data(), b.data() + kHeader, v.data.size() * sizeof(float));
  std::memcpy(v.freeDistance.data(), b.data() + kHeader + v.data.size() * sizeof(float),
              v.freeDistance.size() * sizeof(float));
  for (size_t i = 0; i < v.data.size(); ++i)
    if (!std::isfinite(v.data[i]))
      return fail("non-finite coefficient in voxel " +
                  std::to_string(i / IrradianceVolume::kFloatsPerVoxel));
  for (size_t i = 0; i < v.freeDistance.size(); ++i)
    if (!(v.freeDistance[i] >= 0.0f && v.freeDistance[i] <= 1.0f))
      return fail("free distance out of [0, 1] in voxel " + std::to_string(i / 6));
  return v;
}

// ---------------------------------------------------------------------------------------------
// Reference and error figures.

ReferenceIrradiance referenceIrradiance(const Scene& scene, const RayScene& rays,
                                        const glm::dvec3& p, const glm::dvec3& n, int directions,
                                        int samplesPerDirection, uint64_t seed, int threads) {
  const glm::dvec3 nn = glm::normalize(n);
  const glm::dvec3 a = std::abs(nn.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 tx = glm::normalize(glm::cross(a, nn)), ty = glm::cross(nn, tx);
  const int g = 2 * std::max(1, int(std::lround(std::sqrt(double(directions)) / 2.0)));
  const size_t count = size_t(g) * size_t(g);
  std::vector<glm::dvec3> mean(count);
  parallelFor(resolveThreads(threads), count, [&](size_t idx) {
    Rng rng(seed * 0x9E3779B97F4A7C15ull + idx + 1);
    // Stratified cosine-weighted direction: cell (u, v) of the unit square, jittered.
    const double u = (double(idx % size_t(g)) + rng.uniform()) / g;
    const double w = (double(idx / size_t(g)) + rng.uniform()) / g;
    const double r = std::sqrt(u), phi = 2.0 * kPi * w;
    const glm::dvec3 d = glm::normalize(r * std::cos(phi) * tx + r * std::sin(phi) * ty +
                                        std::sqrt(std::max(0.0, 1.0 - u)) * nn);
    Camera cam;
    cam.eye = p;
    cam.target = p + d;
    cam.up = std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    cam.width = cam.height = 1;
    cam.fovDegrees = 1.0;
    ReferenceOptions o;
    o.samples = samplesPerDirection;
    o.threads = 1;
    o.seed = seed * 1000003ull + idx;
    const ReferenceResult res = renderReference(scene, rays, cam, o);
    const float* m = res.mean.at(0, 0);
    mean[idx] = glm::dvec3(m[0], m[1], m[2]);
  });
  // Mean over the strata; its variance by collapsed strata (neighbouring cells paired:
  // Var = sum over pairs (x_a - x_b)^2 / K^2, slightly conservative).
  ReferenceIrradiance out;
  glm::dvec3 sum(0.0), var(0.0);
  for (const auto& m : mean) sum += m;
  for (size_t i = 0; i + 1 < count; i += 2) {
    const glm::dvec3 d = mean[i] - mean[i + 1];
    var += d * d;
  }
  const double k = double(count);
  out.e = kPi * sum / k;
  out.standardError = kPi * glm::sqrt(var) / k;
  return out;
}

std::vector<IrradianceErrorPoint> freeSpacePoints(const VlfShading& shading, const RayScene& rays,
                                                  const SphereQuadrature& q, const Bounds3f& b,
                                                  int count, uint64_t seed, double backFaceLimit,
                                                  const IrradianceEval& how,
                                                  std::vector<ShRgb>* gathered) {
  std::vector<IrradianceErrorPoint> pts;
  Rng rng(seed);
  const glm::dvec3 lo(b.lo), ext = glm::dvec3(b.hi) - glm::dvec3(b.lo);
  for (int tries = 0; int(pts.size()) < count && tries < 100 * count; ++tries) {
    const glm::dvec3 p = lo + glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform()) * ext;
    const glm::dvec3 n = rng.unitVector();
    const IrradianceSample s = gatherVlfIrradiance(shading, rays, q, p);
    if (s.backFraction > backFaceLimit) continue;
    IrradianceEval plain = how;
    plain.visibility = nullptr;
    pts.push_back({p, n, evalIrradianceSh(s.e, n, plain)});
    if (gathered) gathered->push_back(s.e);
  }
  return pts;
}

IrradianceError compareIrradiance(const IrradianceVolume& vol,
                                  const std::vector<IrradianceErrorPoint>& pts,
                                  const IrradianceEval& how) {
  IrradianceError e;
  if (pts.empty()) return e;
  double meanTruth = 0.0;
  for (const auto& p : pts) meanTruth += lum(p.truth);
  meanTruth /= double(pts.size());
  IrradianceEval raw = how;
  raw.clampZero = false;
  double sum = 0.0;
  std::vector<double> all;
  for (const auto& p : pts) {
    ShRgb s;
    const bool any = interpolateIrradianceVolume(vol, p.p, &s, how);
    const glm::dvec3 unclamped = any ? evalIrradianceSh(s, p.n, raw) : glm::dvec3(0.0);
    if (unclamped.x < 0.0 || unclamped.y < 0.0 || unclamped.z < 0.0) ++e.negative;
    const glm::dvec3 E = how.clampZero ? glm::max(unclamped, glm::dvec3(0.0)) : unclamped;
    const double rel = std::abs(lum(E) - lum(p.truth)) / std::max(lum(p.truth), 0.1 * meanTruth);
    sum += rel;
    all.push_back(rel);
    e.max = std::max(e.max, rel);
  }
  std::sort(all.begin(), all.end());
  e.p95 = all[std::min(all.size() - 1, size_t(0.95 * double(all.size())))];
  e.points = pts.size();
  e.mean = sum / double(pts.size());
  return e;
}

}  // namespace glcave::vlf
