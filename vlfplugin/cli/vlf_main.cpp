// vlf: Virtual Light Field command line. `vlf bake` and `vlf info` (see docs/vlf.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "vlfplugin/directions.h"
#include "vlfplugin/propagate.h"
#include "vlfplugin/scene.h"
#include "vlfplugin/vlf_file.h"

using namespace glcave::vlf;

namespace {

int usage(const char* why) {
  if (why) std::fprintf(stderr, "vlf: %s\n", why);
  std::fprintf(
      stderr,
      "usage: vlf bake SCENE.obj [--directions F] [--resolution N] [--iterations K]\n"
      "                [--residual R] [--texel METRES] [--threads T] [--double] -o OUT.vlf\n"
      "       vlf info FILE.vlf\n");
  return why ? 2 : 0;
}

bool parseInt(const std::string& s, long lo, long hi, long* out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || v < lo || v > hi) return false;
  *out = v;
  return true;
}

int bake(int argc, char** argv) {
  std::string scenePath, outPath;
  long f = 8, n = 128, k = 16, threads = 0;
  double residual = 0.0, texel = 0.0;
  bool dbl = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "vlf bake: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    auto intOpt = [&](const char* name, long lo, long hi, long* out) {
      const std::string v = value(name);
      if (!parseInt(v, lo, hi, out)) {
        std::fprintf(stderr, "vlf bake: %s '%s': expected an integer in [%ld, %ld]\n", name,
                     v.c_str(), lo, hi);
        std::exit(2);
      }
    };
    if (a == "--directions")
      intOpt("--directions", 1, 64, &f);
    else if (a == "--resolution")
      intOpt("--resolution", 2, 4096, &n);
    else if (a == "--iterations")
      intOpt("--iterations", 1, 10000, &k);
    else if (a == "--threads")
      intOpt("--threads", 0, 64, &threads);
    else if (a == "--residual")
      residual = std::atof(value("--residual").c_str());
    else if (a == "--texel")
      texel = std::atof(value("--texel").c_str());
    else if (a == "--double")
      dbl = true;
    else if (a == "-o")
      outPath = value("-o");
    else if (a == "--help" || a == "-h")
      return usage(nullptr);
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "vlf bake: unknown option %s\n", a.c_str());
      return 2;
    } else if (scenePath.empty())
      scenePath = a;
    else
      return usage("bake takes one scene");
  }
  if (scenePath.empty()) return usage("bake needs a scene");
  if (outPath.empty()) return usage("bake needs -o OUT.vlf");
  std::string error, warning;
  auto scene = loadObj(scenePath, &error, &warning);
  if (!scene) {
    std::fprintf(stderr, "vlf bake: %s\n", error.c_str());
    return 1;
  }
  if (!warning.empty()) std::fprintf(stderr, "vlf bake: warning: %s\n", warning.c_str());
  if (scene->emissiveTriangleCount() == 0) {
    std::fprintf(stderr, "vlf bake: %s: no emitters (no material with Ke > 0): nothing to bake\n",
                 scenePath.c_str());
    return 1;
  }
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const DirectionSet dirs(static_cast<int>(f));
  const float spacing = scene->bounds.diagonal() / float(n);
  const float edge = texel > 0.0 ? float(texel) : 2.0f * spacing;
  const TexelLayout layout = TexelLayout::make(*scene, edge);
  std::fprintf(stderr,
               "vlf bake: %zu triangles, %u emitting; %zu PSFs x %ld^2 rays (spacing %.4g); %u "
               "texels (edge %.4g)\n",
               scene->triangles.size(), scene->emissiveTriangleCount(), dirs.psfCount(), n, spacing,
               layout.count, edge);
  const LightField lf =
      buildLightField(*scene, dirs, layout, static_cast<int>(n), static_cast<int>(threads));
  const double rasterSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::fprintf(stderr, "vlf bake: rasterised %llu crossings, %llu segments in %.2f s (%.1f MiB)\n",
               (unsigned long long)lf.crossings, (unsigned long long)lf.pairCount, rasterSeconds,
               double(lf.bytes()) / 1048576.0);
  PropagateOptions opt;
  opt.iterations = static_cast<int>(k);
  opt.relativeResidualStop = residual;
  opt.accumulation = dbl ? Accumulation::Float64 : Accumulation::Float32;
  opt.threads = static_cast<int>(threads);
  double first = 0.0;
  opt.progress = [&](const IterationReport& r) {
    if (r.iteration == 1) first = r.received;
    const double eta = r.seconds / r.iteration * double(opt.iterations - r.iteration);
    std::fprintf(stderr, "\rvlf bake: iteration %d/%d  residual %.3e (%.2e of first)  ETA %.1f s ",
                 r.iteration, opt.iterations, r.received, first > 0 ? r.received / first : 0.0,
                 eta);
  };
  const Propagation p = propagate(*scene, layout, lf, opt);
  std::fprintf(stderr, "\n");
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  const double throughput = double(lf.crossings) * p.iterations / p.seconds;
  std::printf(
      "bake: %d iterations in %.2f s propagation, %.2f s total; %.3g element-iterations/s "
      "(elements = ray crossings)\n",
      p.iterations, p.seconds, total, throughput);
  std::printf("bake: emitted %.4g W, absorbed %.4g W, in flight %.3g W\n", p.emitted, p.absorbed,
              p.pending);
  VlfData data;
  data.info = {uint32_t(f),
               uint32_t(n),
               uint32_t(p.iterations),
               edge,
               dbl ? 1u : 0u,
               lf.crossings,
               total,
               p.received.empty() ? 0.0 : p.received.back()};
  data.scene = *scene;
  data.layout = layout;
  data.irradiance = p.irradiance;
  uint64_t bytes = 0;
  if (!writeVlf(outPath, data, &error, &bytes)) {
    std::fprintf(stderr, "vlf bake: %s\n", error.c_str());
    return 1;
  }
  std::printf("bake: wrote %s (%.1f KiB; visibility held in memory while baking: %.1f MiB)\n",
              outPath.c_str(), double(bytes) / 1024.0, double(lf.bytes()) / 1048576.0);
  return 0;
}

int info(int argc, char** argv) {
  if (argc != 3) return usage("info takes one .vlf file");
  std::string error;
  auto d = readVlf(argv[2], &error);
  if (!d) {
    std::fprintf(stderr, "vlf info: %s\n", error.c_str());
    return 1;
  }
  std::FILE* fp = std::fopen(argv[2], "rb");
  std::fseek(fp, 0, SEEK_END);
  const long fileBytes = std::ftell(fp);
  std::fclose(fp);
  const auto& i = d->info;
  std::printf("%s: VLF format %u\n", argv[2], kVlfVersion);
  std::printf(
      "  bake: directions f=%u (%u PSFs), %u^2 rays per PSF, %u iterations, %s "
      "accumulation, %.2f s, final residual %.3g W\n",
      i.frequency, 5 * i.frequency * i.frequency + 1, i.resolution, i.iterations,
      i.accumulation ? "float64" : "float32", i.bakeSeconds, i.finalResidual);
  std::printf("  scene: %zu triangles, %zu surfaces, %zu materials, %u emitting triangles\n",
              d->scene.triangles.size(), d->scene.surfaces.size(), d->scene.materials.size(),
              d->scene.emissiveTriangleCount());
  std::printf("  light field: %llu ray crossings (not stored)\n", (unsigned long long)i.crossings);
  const double irrBytes = double(d->irradiance.size()) * 4.0;
  std::printf("  irradiance: %u texels x 2 sides x RGB float32 (edge %.4g), %.1f KiB in memory\n",
              d->layout.count, i.texelEdge, irrBytes / 1024.0);
  std::printf("  radiance tiles (non-diffuse): none (not implemented yet)\n");
  std::printf("  on disk: %.1f KiB (zlib)\n", double(fileBytes) / 1024.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("no command");
  const std::string cmd = argv[1];
  try {
    if (cmd == "bake") return bake(argc, argv);
    if (cmd == "info") return info(argc, argv);
    if (cmd == "--help" || cmd == "-h") return usage(nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlf %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  return usage(("unknown command " + cmd).c_str());
}
