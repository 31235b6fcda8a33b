// vlf: Virtual Light Field command line (docs/vlf.md): bake, info, render (GPU, or --cpu),
// reference (Monte Carlo path tracer), compare, views (frame times over many viewpoints) and
// tradeoff (the speed/accuracy sweep), irradiance, dynamic-bench and bleed (the colour bleeding
// from a dynamic object that the VLF leaves out, measured with the path tracer).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "vlfplugin/bake.h"
#include "vlfplugin/dynamic_gl.h"
#include "vlfplugin/dynamic_reflection.h"
#include "vlfplugin/dynamic_shadow.h"
#include "vlfplugin/image.h"
#include "vlfplugin/irradiance_volume.h"
#include "vlfplugin/plot.h"
#include "vlfplugin/render_cpu.h"
#include "vlfplugin/render_gl.h"
#include "vlfplugin/scene.h"
#include "vlfplugin/shading.h"
#include "vlfplugin/vlf_file.h"

using namespace glcave::vlf;

namespace {

int usage(const char* why) {
  if (why) std::fprintf(stderr, "vlf: %s\n", why);
  std::fprintf(
      stderr,
      "usage: vlf bake SCENE.obj|.gltf|.glb [--directions F] [--resolution N] [--iterations K]\n"
      "                [--residual R] [--texel METRES] [--specular-texel METRES] [--threads T]\n"
      "                [--double] [--direct [--direct-samples S]] [--emitter-visibility]\n"
      "                -o OUT.vlf\n"
      "       vlf info FILE.vlf\n"
      "       vlf render FILE.vlf [CAMERA] [--cpu] [--diffuse-only] [--separate-passes]\n"
      "                [--no-depth-prepass] [--frames N] -o OUT\n"
      "       vlf reference SCENE.obj|.gltf|.glb [CAMERA] [--spp N] [--threads T] [--seed S] -o "
      "OUT\n"
      "       vlf compare IMAGE.pfm REFERENCE.pfm [--roi X,Y,W,H] [--diff OUT.png [--diff-scale "
      "S]]\n"
      "       vlf views FILE.vlf [CAMERA] --orbit CX,CY,CZ,R [--count N] [--repeat R]\n"
      "                [--noise-view K] [--pass-times] [--separate-passes] [--no-depth-prepass]\n"
      "                [--each]\n"
      "       vlf tradeoff SCENE.obj|.gltf|.glb --reference REF.pfm [CAMERA] [--roi X,Y,W,H]\n"
      "                [--points F:N:K[:d],...] [--threads T] -o OUT_BASENAME\n"
      "       vlf irradiance FILE.vlf [SCENE.obj|.gltf|.glb] [--resolution NX,NY,NZ | --voxel "
      "METRES]\n"
      "                [--gather F] [--window none|hanning|lanczos] [--no-clamp] [--visibility]\n"
      "                [--wall-test]\n"
      "                [--points N] [--reference-points M] [--reference-directions D]\n"
      "                [--threads T] [--seed S] [--sweep N1,N2,...] [--load IN.irv] [-o OUT.irv]\n"
      "       vlf dynamic-bench FILE.vlf [CAMERA] [--frames N] [--map N] [--object X,Y,Z,HALF]\n"
      "                [-o OUT]\n"
      "       vlf bleed SCENE.obj|.gltf|.glb [CAMERA] (--box X,Y,Z,HX,HY,HZ --albedo R,G,B |\n"
      "                --mesh FILE [--yaw DEG] [--at X,Y,Z] [--albedo R,G,B]) [--spp N]\n"
      "                [--points X,Y,Z,NX,NY,NZ;...] [--point-directions D] [--point-repeats R]\n"
      "                [--threads T] [--seed S] [--diff-scale K] -o OUT\n"
      "CAMERA: --eye X,Y,Z --target X,Y,Z --up X,Y,Z --fov DEG --size WxH\n"
      "        (default: eye 0,1,3.9 target 0,1,0 up 0,1,0 fov 40 size 256x256)\n"
      "OUT: writes OUT.pfm (linear radiance) and OUT.png (sRGB)\n");
  return why ? 2 : 0;
}

[[noreturn]] void die(const std::string& cmd, const std::string& why) {
  std::fprintf(stderr, "vlf %s: %s\n", cmd.c_str(), why.c_str());
  std::exit(2);
}

bool parseInt(const std::string& s, long lo, long hi, long* out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool parseDouble(const std::string& s, double* out) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::vector<double> parseList(const std::string& cmd, const std::string& name, const std::string& s,
                              size_t count, char sep = ',') {
  std::vector<double> v;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t e = s.find(sep, start);
    const std::string part =
        s.substr(start, e == std::string::npos ? std::string::npos : e - start);
    double d;
    if (!parseDouble(part, &d)) break;
    v.push_back(d);
    if (e == std::string::npos) break;
    start = e + 1;
  }
  if (v.size() != count)
    die(cmd, name + " '" + s + "': expected " + std::to_string(count) + " numbers separated by '" +
                 std::string(1, sep) + "'");
  return v;
}

// Options shared by the commands: a tiny argv walker.
struct Args {
  std::string cmd;
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  std::map<std::string, bool> flags;
};

Args parseArgs(int argc, char** argv, const std::vector<std::string>& valued,
               const std::vector<std::string>& flagged) {
  Args a;
  a.cmd = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    if (std::find(valued.begin(), valued.end(), s) != valued.end()) {
      if (i + 1 >= argc) die(a.cmd, s + " needs a value");
      a.values[s] = argv[++i];
    } else if (std::find(flagged.begin(), flagged.end(), s) != flagged.end()) {
      a.flags[s] = true;
    } else if (!s.empty() && s[0] == '-') {
      die(a.cmd, "unknown option " + s);
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

const std::vector<std::string> kCameraOptions = {"--eye", "--target", "--up", "--fov", "--size"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Camera parseCamera(const Args& a) {
  Camera c;
  auto vec = [&](const char* name, glm::dvec3* out) {
    auto it = a.values.find(name);
    if (it == a.values.end()) return;
    const auto v = parseList(a.cmd, name, it->second, 3);
    *out = glm::dvec3(v[0], v[1], v[2]);
  };
  vec("--eye", &c.eye);
  vec("--target", &c.target);
  vec("--up", &c.up);
  if (auto it = a.values.find("--fov"); it != a.values.end())
    if (!parseDouble(it->second, &c.fovDegrees) || c.fovDegrees <= 0.0 || c.fovDegrees >= 179.0)
      die(a.cmd, "--fov '" + it->second + "': expected degrees in (0, 179)");
  if (auto it = a.values.find("--size"); it != a.values.end()) {
    const auto v = parseList(a.cmd, "--size", it->second, 2, 'x');
    if (v[0] < 1 || v[1] < 1 || v[0] > 16384 || v[1] > 16384 || v[0] != std::floor(v[0]) ||
        v[1] != std::floor(v[1]))
      die(a.cmd, "--size '" + it->second + "': expected WxH, 1..16384");
    c.width = int(v[0]);
    c.height = int(v[1]);
  }
  const glm::dvec3 f = c.target - c.eye;
  if (glm::length(f) <= 0.0) die(a.cmd, "--eye and --target coincide");
  if (glm::length(glm::cross(f, c.up)) <= 1e-12 * glm::length(f) * glm::length(c.up))
    die(a.cmd, "--up is parallel to the view direction (or zero)");
  return c;
}

long intValue(const Args& a, const std::string& name, long def, long lo, long hi) {
  auto it = a.values.find(name);
  if (it == a.values.end()) return def;
  long v;
  if (!parseInt(it->second, lo, hi, &v))
    die(a.cmd, name + " '" + it->second + "': expected an integer in [" + std::to_string(lo) +
                   ", " + std::to_string(hi) + "]");
  return v;
}

double doubleValue(const Args& a, const std::string& name, double def, double lo) {
  auto it = a.values.find(name);
  if (it == a.values.end()) return def;
  double v;
  if (!parseDouble(it->second, &v) || v < lo)
    die(a.cmd, name + " '" + it->second + "': expected a number >= " + std::to_string(lo));
  return v;
}

std::string outBase(const Args& a) {
  auto it = a.values.find("-o");
  if (it == a.values.end()) die(a.cmd, "needs -o OUT");
  std::string s = it->second;
  for (const char* ext : {".pfm", ".png"})
    if (s.size() > 4 && s.compare(s.size() - 4, 4, ext) == 0) s.resize(s.size() - 4);
  return s;
}

void writeOutputs(const std::string& cmd, const std::string& base, const RgbImage& im) {
  std::string error;
  if (!writePfm(base + ".pfm", im, &error) || !writeSrgbPng(base + ".png", im, &error))
    die(cmd, error);
  std::printf("%s: wrote %s.pfm and %s.png (%dx%d)\n", cmd.c_str(), base.c_str(), base.c_str(),
              im.width, im.height);
}

Scene loadSceneOrDie(const std::string& cmd, const std::string& path) {
  std::string error, warning;
  auto scene = loadScene(path, &error, &warning);
  if (!scene) die(cmd, error);
  if (!warning.empty()) std::fprintf(stderr, "vlf %s: warning: %s\n", cmd.c_str(), warning.c_str());
  if (scene->emissiveTriangleCount() == 0)
    die(cmd, path + ": no emitters (no material with Ke > 0): nothing to light the scene");
  return *scene;
}

VlfData loadVlfOrDie(const std::string& cmd, const std::string& path) {
  std::string error;
  auto d = readVlf(path, &error);
  if (!d) die(cmd, error);
  return std::move(*d);
}

BakeOptions bakeOptions(const Args& a) {
  BakeOptions o;
  o.frequency = int(intValue(a, "--directions", 8, 1, 64));
  o.resolution = int(intValue(a, "--resolution", 128, 2, 4096));
  o.iterations = int(intValue(a, "--iterations", 16, 1, 10000));
  o.threads = int(intValue(a, "--threads", 0, 0, 64));
  o.residual = doubleValue(a, "--residual", 0.0, 0.0);
  o.texel = doubleValue(a, "--texel", 0.0, 0.0);
  o.specularTexel = doubleValue(a, "--specular-texel", 0.0, 0.0);
  o.doubleAccumulation = a.flags.count("--double") > 0;
  o.exactDirect = a.flags.count("--direct") > 0;
  o.directSamples = int(intValue(a, "--direct-samples", 32, 1, 1 << 16));
  o.emitterVisibility = a.flags.count("--emitter-visibility") > 0;
  return o;
}

int bake(int argc, char** argv) {
  const Args a = parseArgs(argc, argv,
                           {"--directions", "--resolution", "--iterations", "--threads",
                            "--residual", "--texel", "--specular-texel", "--direct-samples", "-o"},
                           {"--double", "--direct", "--emitter-visibility"});
  if (a.positional.size() != 1) return usage("bake takes one scene");
  if (!a.values.count("-o")) return usage("bake needs -o OUT.vlf");
  BakeOptions o = bakeOptions(a);  // options first: a bad option says so before any warning
  const Scene scene = loadSceneOrDie("bake", a.positional[0]);
  std::fprintf(stderr, "vlf bake: %zu triangles, %u emitting; %d PSFs x %d^2 rays\n",
               scene.triangles.size(), scene.emissiveTriangleCount(),
               5 * o.frequency * o.frequency + 1, o.resolution);
  double first = 0.0;
  o.progress = [&](const IterationReport& r) {
    if (r.iteration == 1) first = r.received;
    const double eta = r.seconds / r.iteration * double(o.iterations - r.iteration);
    std::fprintf(stderr,
                 "\rvlf bake: iteration %d/%d  residual %.3e W (%.2e of first)  ETA %.1f s ",
                 r.iteration, o.iterations, r.received, first > 0 ? r.received / first : 0.0, eta);
  };
  BakeStats st;
  const VlfData data = bakeScene(scene, o, &st);
  std::fprintf(stderr, "\n");
  std::printf("bake: rasterised %llu crossings, %llu segments in %.2f s (%.1f MiB visibility)\n",
              (unsigned long long)st.crossings, (unsigned long long)st.segments, st.rasterSeconds,
              double(st.visibilityBytes) / 1048576.0);
  std::printf(
      "bake: %d iterations in %.2f s propagation, %.2f s total; %.3g element-iterations/s "
      "(elements = ray crossings)\n",
      st.iterations, st.propagateSeconds, st.totalSeconds, st.elementIterationsPerSecond());
  std::printf("bake: emitted %.4g W, absorbed %.4g W, in flight %.3g W\n", st.emitted, st.absorbed,
              st.pending);
  std::printf("bake: %u texels, radiance tiles %llu rows x %u directions (%.1f MiB)\n",
              data.layout.count, (unsigned long long)data.tiles.rows(), data.tiles.psfs,
              double(data.tiles.data.size()) * 4.0 / 1048576.0);
  std::string error;
  uint64_t bytes = 0;
  if (!writeVlf(a.values.at("-o"), data, &error, &bytes)) die("bake", error);
  std::printf("bake: wrote %s (%.1f KiB)\n", a.values.at("-o").c_str(), double(bytes) / 1024.0);
  return 0;
}

int info(int argc, char** argv) {
  if (argc != 3) return usage("info takes one .vlf file");
  const VlfData d = loadVlfOrDie("info", argv[2]);
  const auto fileBytes = std::filesystem::file_size(argv[2]);
  const auto& i = d.info;
  std::printf("%s: VLF format %u\n", argv[2], kVlfVersion);
  std::printf(
      "  bake: directions f=%u (%u PSFs), %u^2 rays per PSF, %u iterations, %s "
      "accumulation, %.2f s, final residual %.3g W\n",
      i.frequency, 5 * i.frequency * i.frequency + 1, i.resolution, i.iterations,
      i.accumulation ? "float64" : "float32", i.bakeSeconds, i.finalResidual);
  size_t nd = 0;
  for (const auto& t : d.scene.triangles) nd += d.scene.materialOf(t).specular() ? 1 : 0;
  std::printf(
      "  scene: %zu triangles (%zu non-diffuse), %zu surfaces, %zu materials, %u emitting "
      "triangles\n",
      d.scene.triangles.size(), nd, d.scene.surfaces.size(), d.scene.materials.size(),
      d.scene.emissiveTriangleCount());
  std::printf("  light field: %llu ray crossings (not stored)\n", (unsigned long long)i.crossings);
  const double irrBytes = double(d.irradiance.size()) * 4.0;
  std::printf("  irradiance: %u texels x 2 sides x RGB float32 (edge %.4g), %.1f KiB in memory\n",
              d.layout.count, i.texelEdge, irrBytes / 1024.0);
  size_t tilesPresent = 0;
  for (size_t t = 0; t < d.tiles.row.size(); ++t)
    tilesPresent += d.tiles.row[t] != RadianceTiles::kNone ? 1 : 0;
  std::printf(
      "  radiance tiles: %zu triangle sides of %zu non-diffuse x 2, %llu texel rows x %u "
      "directions x RGB float32, %.1f KiB in memory\n",
      tilesPresent, nd, (unsigned long long)d.tiles.rows(), d.tiles.psfs,
      double(d.tiles.data.size()) * 4.0 / 1024.0);
  if (!d.emission.empty())
    std::printf("  emission: per texel (textured emitters), %u texels x RGB float32, %.1f KiB\n",
                d.layout.count, double(d.emission.size()) * 4.0 / 1024.0);
  if (!d.albedo.empty())
    std::printf("  albedo: per texel (albedo textures), %u texels x RGB float32, %.1f KiB\n",
                d.layout.count, double(d.albedo.size()) * 4.0 / 1024.0);
  if (!d.specular.empty())
    std::printf("  specular: per texel (textured metals), %u texels x RGB float32, %.1f KiB\n",
                d.layout.count, double(d.specular.size()) * 4.0 / 1024.0);
  std::printf("  on disk: %.1f KiB (zlib)\n", double(fileBytes) / 1024.0);
  std::string error;
  auto gpu = GlVlfRenderer::create(d, &error);
  if (gpu) {
    const auto& m = gpu->memory();
    std::printf(
        "  on the GPU: %.1f KiB (atlas %.1f, tiles %.1f, direction set %.1f, geometry %.1f; "
        "framebuffers extra, %.0f B per pixel)\n",
        double(m.total()) / 1024.0, double(m.atlas) / 1024.0, double(m.tiles) / 1024.0,
        double(m.directions) / 1024.0, double(m.geometry) / 1024.0, 84.0);
  } else {
    std::printf("  on the GPU: unknown (%s)\n", error.c_str());
  }
  return 0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int render(int argc, char** argv) {
  const Args a = parseArgs(argc, argv, with(kCameraOptions, {"-o", "--frames", "--threads"}),
                           {"--cpu", "--diffuse-only", "--separate-passes", "--no-depth-prepass"});
  if (a.positional.size() != 1) return usage("render takes one .vlf file");
  const Camera cam = parseCamera(a);
  const std::string base = outBase(a);
  const VlfData d = loadVlfOrDie("render", a.positional[0]);
  RgbImage im;
  if (a.flags.count("--cpu")) {
    const auto t0 = std::chrono::steady_clock::now();
    const VlfShading shading(d);
    const RayScene rays(d.scene);
    im = renderVlfCpu(shading, rays, cam, int(intValue(a, "--threads", 0, 0, 64)));
    std::printf("render: CPU, %.3f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } else {
    std::string error;
    auto gpu = GlVlfRenderer::create(d, &error);
    if (!gpu) die("render", error);
    gpu->setSeparatePasses(a.flags.count("--separate-passes") > 0);
    gpu->setDepthPrepass(a.flags.count("--no-depth-prepass") == 0);
    const long frames = intValue(a, "--frames", 1, 1, 10000);
    const bool diffuseOnly = a.flags.count("--diffuse-only") > 0;
    std::vector<double> times;
    for (long f = 0; f < frames + (frames > 1 ? 1 : 0); ++f) {
      GpuTiming t;
      if (!gpu->render(cam, &im, &t, &error, diffuseOnly)) die("render", error);
      if (frames == 1 || f > 0) times.push_back(t.seconds);  // first of several: warm-up
    }
    std::printf("render: GPU (%s), %s, %ld frame(s), median %.3f ms, max %.3f ms\n",
                gpu->rendererName().c_str(), diffuseOnly ? "diffuse only" : "VLF passes", frames,
                1e3 * median(times), 1e3 * *std::max_element(times.begin(), times.end()));
  }
  writeOutputs("render", base, im);
  return 0;
}

int reference(int argc, char** argv) {
  const Args a =
      parseArgs(argc, argv, with(kCameraOptions, {"-o", "--spp", "--threads", "--seed"}), {});
  if (a.positional.size() != 1) return usage("reference takes one scene");
  const Camera cam = parseCamera(a);
  const std::string base = outBase(a);
  const Scene scene = loadSceneOrDie("reference", a.positional[0]);
  ReferenceOptions o;
  o.samples = int(intValue(a, "--spp", 256, 1, 1 << 20));
  o.threads = int(intValue(a, "--threads", 0, 0, 64));
  o.seed = uint64_t(intValue(a, "--seed", 1, 0, 1L << 40));
  const RayScene rays(scene);
  const ReferenceResult r = renderReference(scene, rays, cam, o);
  double se = 0.0, mean = 0.0, seMax = 0.0;
  for (size_t i = 0; i < r.mean.rgb.size(); ++i) {
    se += double(r.standardError.rgb[i]) * r.standardError.rgb[i];
    mean += r.mean.rgb[i];
    seMax = std::max(seMax, double(r.standardError.rgb[i]));
  }
  const double n = double(r.mean.rgb.size());
  std::printf(
      "reference: %d paths per pixel, %.2f s, %.3g rays/s; noise: RMS standard error %.4g "
      "(mean radiance %.4g, %.2f%%), max %.4g\n",
      o.samples, r.seconds, double(r.rays) / r.seconds, std::sqrt(se / n), mean / n,
      100.0 * std::sqrt(se / n) / (mean / n), seMax);
  writeOutputs("reference", base, r.mean);
  std::string error;
  if (!writePfm(base + ".stderr.pfm", r.standardError, &error)) die("reference", error);
  return 0;
}

std::array<int, 4> parseRoi(const Args& a) {
  std::array<int, 4> roi{0, 0, 0, 0};
  if (auto it = a.values.find("--roi"); it != a.values.end()) {
    const auto v = parseList(a.cmd, "--roi", it->second, 4);
    for (int k = 0; k < 4; ++k) roi[k] = int(v[k]);
  }
  return roi;
}

int compare(int argc, char** argv) {
  const Args a = parseArgs(argc, argv, {"--roi", "--diff", "--diff-scale"}, {});
  if (a.positional.size() != 2) return usage("compare takes IMAGE.pfm REFERENCE.pfm");
  std::string error;
  auto im = readPfm(a.positional[0], &error);
  if (!im) die("compare", error);
  auto ref = readPfm(a.positional[1], &error);
  if (!ref) die("compare", error);
  if (im->width != ref->width || im->height != ref->height) die("compare", "sizes differ");
  const auto roi = parseRoi(a);
  const ImageError e = compareImages(*im, *ref);
  const ImageError r = compareImages(*im, *ref, roi[0], roi[1], roi[2], roi[3]);
  std::printf("compare: RMSE %.5g, relative MSE %.5g, max %.5g (mean reference %.5g)", e.rmse,
              e.relativeMse, e.maxError, e.meanReference);
  if (roi[2] > 0) std::printf("; ROI RMSE %.5g, max %.5g", r.rmse, r.maxError);
  std::printf("\n");
  if (auto it = a.values.find("--diff"); it != a.values.end()) {
    // |image - reference| per channel, times --diff-scale (default 4), as an sRGB PNG.
    const double scale = doubleValue(a, "--diff-scale", 4.0, 0.0);
    RgbImage diff(im->width, im->height);
    for (size_t i = 0; i < diff.rgb.size(); ++i)
      diff.rgb[i] = float(scale * std::abs(double(im->rgb[i]) - ref->rgb[i]));
    if (!writeSrgbPng(it->second, diff, &error)) die("compare", error);
  }
  return 0;
}

Camera orbitCamera(const Camera& base, const glm::dvec3& c, double radius, int k, int count) {
  Camera cam = base;
  const double a = 2.0 * std::numbers::pi * (k + 0.5) / count;
  const double h = 0.25 * radius * std::sin(3.0 * a);  // vary the height a little, too
  cam.eye = c + glm::dvec3(radius * std::cos(a), h, radius * std::sin(a));
  return cam;
}

// Least-squares line y = a + b x; r2 its coefficient of determination.
struct Fit {
  double a = 0.0, b = 0.0, r2 = 0.0;
};
Fit fitLine(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  }
  Fit f;
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  f.b = vx > 0.0 ? cxy / vx : 0.0;
  f.a = (sy - f.b * sx) / n;
  f.r2 = vx > 0.0 && vy > 0.0 ? cxy * cxy / (vx * vy) : 0.0;
  return f;
}

double maxOf(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}
double leastOf(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

int views(int argc, char** argv) {
  const Args a = parseArgs(argc, argv,
                           with(kCameraOptions, {"--orbit", "--count", "--repeat", "--noise-view"}),
                           {"--separate-passes", "--no-depth-prepass", "--each", "--pass-times"});
  if (a.positional.size() != 1)
    die("views", "takes one FILE.vlf, got " + std::to_string(a.positional.size()) + " files");
  const Camera base = parseCamera(a);
  if (!a.values.count("--orbit")) die("views", "needs --orbit CX,CY,CZ,R");
  const auto orb = parseList("views", "--orbit", a.values.at("--orbit"), 4);
  const int count = int(intValue(a, "--count", 64, 1, 4096));
  const int repeat = int(intValue(a, "--repeat", 1, 1, 1000));
  const int noiseView =
      a.values.count("--noise-view") ? int(intValue(a, "--noise-view", 0, 0, count - 1)) : -1;
  const bool passTimes = a.flags.count("--pass-times") > 0;
  if (passTimes && a.flags.count("--separate-passes"))
    die("views", "--pass-times times the one-pass render's passes, not --separate-passes");
  const VlfData d = loadVlfOrDie("views", a.positional[0]);
  std::string error;
  auto gpu = GlVlfRenderer::create(d, &error);
  if (!gpu) die("views", error);
  gpu->setSeparatePasses(a.flags.count("--separate-passes") > 0);
  gpu->setDepthPrepass(a.flags.count("--no-depth-prepass") == 0);
  RgbImage im;
  GpuTiming t;
  gpu->render(base, &im, &t, &error);  // warm-up (shader compilation, first upload)
  gpu->render(base, &im, &t, &error, true);
  auto camera = [&](int k) {
    return orbitCamera(base, glm::dvec3(orb[0], orb[1], orb[2]), orb[3], k, count);
  };
  // --repeat rounds; in each, all viewpoints with the VLF passes, then all with the plain diffuse
  // pass (back to back, as a diffuse-only renderer's frames would run, with their data in the
  // caches). Round r starts at viewpoint r * count / repeat and wraps around, so that a slow spell
  // of the machine falls on other viewpoints in each round. With --noise-view K every viewpoint's
  // frame is followed by one of viewpoint K (slot k of the noise view): the same work 64 times
  // beside the orbit's frames, whose spread under the same statistic is the measurement's own
  // noise floor.
  enum { kVlfWall, kDiffuseWall, kVlfCpu, kDiffuseCpu, kNoiseVlfCpu, kNoiseDiffuseCpu, kSeries };
  std::vector<std::vector<double>> each[kSeries];
  for (auto& e : each) e.resize(size_t(count));
  for (int round = 0; round < repeat; ++round)
    for (int pass = 0; pass < 2; ++pass)
      for (int i = 0; i < count; ++i) {
        const int k = (i + int(int64_t(round) * count / repeat)) % count;
        if (!gpu->render(camera(k), nullptr, &t, &error, pass == 1)) die("views", error);
        each[kVlfWall + pass][size_t(k)].push_back(t.seconds);
        each[kVlfCpu + pass][size_t(k)].push_back(t.cpuSeconds);
        if (noiseView >= 0) {
          if (!gpu->render(camera(noiseView), nullptr, &t, &error, pass == 1)) die("views", error);
          each[kNoiseVlfCpu + pass][size_t(k)].push_back(t.cpuSeconds);
        }
      }
  std::vector<double> med[kSeries], least[kSeries];
  for (int s = 0; s < kSeries; ++s)
    for (int k = 0; k < count && !each[s][size_t(k)].empty(); ++k) {
      med[s].push_back(median(each[s][size_t(k)]));
      // The least CPU time over the rounds: other work on the machine (caches, memory
      // bandwidth, llvmpipe's threads waiting on busy cores) only ever adds to a frame's time,
      // so the minimum is the nearest to the frame's own work.
      least[s].push_back(leastOf(each[s][size_t(k)]));
    }
  // The share of the frame's pixels that looked up the tiles, per viewpoint (an occlusion query,
  // in frames of their own: the query is not free on llvmpipe).
  std::vector<double> tiledShare;
  gpu->setCountTiledPixels(true);
  for (int k = 0; k < count; ++k) {
    if (!gpu->render(camera(k), nullptr, &t, &error)) die("views", error);
    tiledShare.push_back(double(t.tiledPixels) / (double(base.width) * double(base.height)));
  }
  gpu->setCountTiledPixels(false);
  // --pass-times: as many more rounds of the VLF frames, each pass ended by a glFinish; per
  // viewpoint and pass the least over the rounds.
  std::vector<std::array<double, 3>> passLeast(size_t(count), {1e30, 1e30, 1e30});
  if (passTimes) {
    gpu->setPassTimes(true);
    for (int round = 0; round < repeat; ++round)
      for (int i = 0; i < count; ++i) {
        const int k = (i + int(int64_t(round) * count / repeat)) % count;
        if (!gpu->render(camera(k), nullptr, &t, &error)) die("views", error);
        for (int p = 0; p < 3; ++p)
          passLeast[size_t(k)][size_t(p)] =
              std::min(passLeast[size_t(k)][size_t(p)], t.passCpuSeconds[p]);
      }
    gpu->setPassTimes(false);
  }
  if (a.flags.count("--each"))
    for (int k = 0; k < count; ++k) {
      std::printf(
          "view %d: tiled pixels %.1f %%, CPU VLF %.3f ms, plain diffuse %.3f ms; least of the "
          "rounds: VLF %.3f ms, plain diffuse %.3f ms",
          k, 100.0 * tiledShare[size_t(k)], 1e3 * med[kVlfCpu][size_t(k)],
          1e3 * med[kDiffuseCpu][size_t(k)], 1e3 * least[kVlfCpu][size_t(k)],
          1e3 * least[kDiffuseCpu][size_t(k)]);
      if (passTimes)
        std::printf("; passes (least): pre-pass %.3f ms, diffuse %.3f ms, tiled %.3f ms",
                    1e3 * passLeast[size_t(k)][0], 1e3 * passLeast[size_t(k)][1],
                    1e3 * passLeast[size_t(k)][2]);
      std::printf("\n");
    }
  const std::vector<double>&vlf = med[kVlfWall], &diffuse = med[kDiffuseWall],
        &vlfCpu = med[kVlfCpu], &diffuseCpu = med[kDiffuseCpu];
  const double mv = median(vlf), md = median(diffuse);
  const double xv = maxOf(vlf);
  const double cv = median(vlfCpu), cd = median(diffuseCpu);
  const double xc = maxOf(vlfCpu), xcd = maxOf(diffuseCpu);
  const auto [shareLo, shareHi] = std::minmax_element(tiledShare.begin(), tiledShare.end());
  auto p90 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(0.9 * double(v.size())))];
  };
  const char* lpThreads = std::getenv("LP_NUM_THREADS");
  std::printf(
      "views: %d viewpoints %dx%d, %d round(s), on %s (LP_NUM_THREADS %s), depth pre-pass %s; "
      "90th percentile: wall %.3f ms, CPU %.3f ms\n",
      count, base.width, base.height, repeat, gpu->rendererName().c_str(),
      lpThreads ? lpThreads : "unset",
      a.flags.count("--no-depth-prepass") || a.flags.count("--separate-passes") ? "off" : "on",
      1e3 * p90(vlf), 1e3 * p90(vlfCpu));
  std::printf(
      "views: wall clock: VLF frame median %.3f ms, max %.3f ms, max/median %.3f; plain diffuse "
      "median %.3f ms; VLF/diffuse %.2f\n",
      1e3 * mv, 1e3 * xv, xv / mv, 1e3 * md, mv / md);
  std::printf(
      "views: CPU time: VLF frame median %.3f ms, max %.3f ms, max/median %.3f; plain diffuse "
      "median %.3f ms (max/median %.3f); VLF/diffuse %.2f\n",
      1e3 * cv, 1e3 * xc, xc / cv, 1e3 * cd, xcd / cd, cv / cd);
  const std::vector<double>&vlfMin = least[kVlfCpu], &diffuseMin = least[kDiffuseCpu];
  const double mm = median(vlfMin), mx = maxOf(vlfMin);
  const double dm = median(diffuseMin), dx = maxOf(diffuseMin);
  std::printf(
      "views: CPU time, least of the %d round(s) per viewpoint: VLF frame median %.3f ms, max "
      "%.3f ms, max/median %.3f; plain diffuse median %.3f ms (max/median %.3f); VLF/diffuse "
      "%.2f\n",
      repeat, 1e3 * mm, 1e3 * mx, mx / mm, 1e3 * dm, dx / dm, mm / dm);
  if (noiseView >= 0) {
    const auto& nm = med[kNoiseVlfCpu];
    const auto& nl = least[kNoiseVlfCpu];
    const auto& ndl = least[kNoiseDiffuseCpu];
    std::printf(
        "views: noise floor, viewpoint %d rendered after each of the %d (tiled pixels %.1f %%): "
        "VLF max/median %.3f (median of rounds), %.3f (least of rounds; median %.3f ms); plain "
        "diffuse %.3f (least of rounds)\n",
        noiseView, count, 100.0 * tiledShare[size_t(noiseView)], maxOf(nm) / median(nm),
        maxOf(nl) / median(nl), 1e3 * median(nl), maxOf(ndl) / median(ndl));
  }
  {
    // What the work alone predicts: the frame's least-of-rounds time against the share of pixels
    // that look up the tiles, a straight line; its max/median over the viewpoints is what the
    // viewpoints' different work gives, the measured one above it the noise on top.
    const Fit f = fitLine(tiledShare, vlfMin);
    std::vector<double> pred;
    double worst = 0.0;
    for (int k = 0; k < count; ++k) {
      pred.push_back(f.a + f.b * tiledShare[size_t(k)]);
      worst = std::max(worst, vlfMin[size_t(k)] / pred.back());
    }
    std::printf(
        "views: fit, least of rounds: VLF frame %.3f ms + %.3f ms x tiled share (R^2 %.3f); the "
        "line's max/median over the viewpoints %.3f; largest frame / line %.3f\n",
        1e3 * f.a, 1e3 * f.b, f.r2, maxOf(pred) / median(pred), worst);
  }
  if (passTimes) {
    // Per pixel: the tiled pass's time per tiled pixel against the diffuse pass's per diffuse
    // pixel, as the slope of each pass's time over its pixels.
    std::vector<double> pre, dif, til, tiledPx, diffusePx;
    const double px = double(base.width) * double(base.height);
    for (int k = 0; k < count; ++k) {
      pre.push_back(passLeast[size_t(k)][0]);
      dif.push_back(passLeast[size_t(k)][1]);
      til.push_back(passLeast[size_t(k)][2]);
      tiledPx.push_back(tiledShare[size_t(k)] * px);
      diffusePx.push_back((1.0 - tiledShare[size_t(k)]) * px);
    }
    const Fit ft = fitLine(tiledPx, til), fd = fitLine(diffusePx, dif);
    std::printf(
        "views: passes, least of rounds, median over the viewpoints: depth pre-pass %.3f ms "
        "(max/median %.3f), diffuse triangles %.3f ms, tiled triangles %.3f ms; per pixel: "
        "tiled %.1f ns (R^2 %.3f), diffuse %.1f ns (R^2 %.3f), ratio %.2f\n",
        1e3 * median(pre), median(pre) > 0.0 ? maxOf(pre) / median(pre) : 0.0, 1e3 * median(dif),
        1e3 * median(til), 1e9 * ft.b, ft.r2, 1e9 * fd.b, fd.r2, fd.b > 0.0 ? ft.b / fd.b : 0.0);
  }
  std::printf(
      "views: pixels that look up the tiles: %.1f %% to %.1f %% of the frame (median %.1f %%)\n",
      100.0 * *shareLo, 100.0 * *shareHi, 100.0 * median(tiledShare));
  return 0;
}

int tradeoff(int argc, char** argv) {
  const Args a =
      parseArgs(argc, argv,
                with(kCameraOptions, {"-o", "--reference", "--roi", "--points", "--threads"}), {});
  if (a.positional.size() != 1) return usage("tradeoff takes one scene");
  const Camera cam = parseCamera(a);
  const std::string base = outBase(a);
  if (!a.values.count("--reference")) die("tradeoff", "needs --reference REF.pfm");
  std::string error;
  auto ref = readPfm(a.values.at("--reference"), &error);
  if (!ref) die("tradeoff", error);
  if (ref->width != cam.width || ref->height != cam.height)
    die("tradeoff", "the reference is " + std::to_string(ref->width) + "x" +
                        std::to_string(ref->height) + ", the camera " + std::to_string(cam.width) +
                        "x" + std::to_string(cam.height));
  const auto roi = parseRoi(a);
  const Scene scene = loadSceneOrDie("tradeoff", a.positional[0]);
  std::string points = a.values.count("--points")
                           ? a.values.at("--points")
                           : "2:32:4,4:48:6,4:64:8,8:96:10,8:128:16,12:192:16,16:256:16";
  struct Row {
    int f, n, k;
    bool direct;
    BakeStats st;
    uint64_t fileBytes, gpuBytes;
    double renderMs;
    ImageError all, roi;
  };
  std::vector<Row> rows;
  size_t start = 0;
  while (start < points.size()) {
    const size_t e = points.find(',', start);
    const std::string p =
        points.substr(start, e == std::string::npos ? std::string::npos : e - start);
    start = e == std::string::npos ? points.size() : e + 1;
    const bool direct = p.size() > 2 && p.compare(p.size() - 2, 2, ":d") == 0;
    const auto v =
        parseList("tradeoff", "--points entry", direct ? p.substr(0, p.size() - 2) : p, 3, ':');
    Row r{int(v[0]), int(v[1]), int(v[2]), direct, {}, 0, 0, 0.0, {}, {}};
    BakeOptions o;
    o.frequency = r.f;
    o.resolution = r.n;
    o.iterations = r.k;
    o.exactDirect = r.direct;
    o.threads = int(intValue(a, "--threads", 0, 0, 64));
    const VlfData d = bakeScene(scene, o, &r.st);
    const std::string tmp = base + ".tmp.vlf";
    if (!writeVlf(tmp, d, &error, &r.fileBytes)) die("tradeoff", error);
    std::filesystem::remove(tmp);
    auto gpu = GlVlfRenderer::create(d, &error);
    if (!gpu) die("tradeoff", error);
    RgbImage im;
    std::vector<double> times;
    for (int f = 0; f < 6; ++f) {
      GpuTiming t;
      if (!gpu->render(cam, &im, &t, &error)) die("tradeoff", error);
      if (f > 0) times.push_back(t.seconds);
    }
    r.gpuBytes = gpu->memory().total();
    r.renderMs = 1e3 * median(times);
    r.all = compareImages(im, *ref);
    r.roi = compareImages(im, *ref, roi[0], roi[1], roi[2], roi[3]);
    std::printf(
        "tradeoff: f=%d N=%d K=%d%s: bake %.2f s (%.3g elem-it/s), RMSE %.4g, rel MSE %.4g, "
        "ROI max %.4g, render %.2f ms\n",
        r.f, r.n, r.k, r.direct ? " direct" : "", r.st.totalSeconds,
        r.st.elementIterationsPerSecond(), r.all.rmse, r.all.relativeMse, r.roi.maxError,
        r.renderMs);
    std::fflush(stdout);
    rows.push_back(r);
  }
  std::ofstream md(base + ".md");
  md << "| directions f (PSFs) | rays N² | iterations | direct light | bake s | bake memory MiB | "
        "file KiB | GPU "
        "KiB | render ms | RMSE | relative MSE | ROI max error |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const Row& r : rows) {
    std::snprintf(
        line, sizeof line,
        "| %d (%d) | %d² | %d | %s | %.2f | %.1f | %.1f | %.1f | %.2f | %.4f | %.4f | %.3f |\n",
        r.f, 5 * r.f * r.f + 1, r.n, r.k, r.direct ? "exact" : "VLF", r.st.totalSeconds,
        double(r.st.visibilityBytes + r.st.stateBytes) / 1048576.0, double(r.fileBytes) / 1024.0,
        double(r.gpuBytes) / 1024.0, r.renderMs, r.all.rmse, r.all.relativeMse, r.roi.maxError);
    md << line;
  }
  std::vector<PlotPoint> bakePts, renderPts;
  for (const Row& r : rows) {
    bakePts.push_back({r.st.totalSeconds, r.all.rmse, r.direct});
    renderPts.push_back({r.renderMs, r.all.rmse, r.direct});
  }
  if (!writeLogLogPlot(
          base + ".png",
          {{"RMSE vs bake time (s)", bakePts}, {"RMSE vs render time (ms)", renderPts}}, &error))
    die("tradeoff", error);
  std::printf("tradeoff: wrote %s.md and %s.png\n", base.c_str(), base.c_str());
  return 0;
}

// vlf irradiance: the SH irradiance volume of a baked VLF for dynamic objects (issue 8,
// docs/vlf.md "Irradiance volume for dynamic objects").
std::array<int, 3> parseResolution(const std::string& cmd, const std::string& s) {
  const auto v = parseList(cmd, "--resolution", s, 3);
  std::array<int, 3> r{};
  for (int a = 0; a < 3; ++a) {
    if (v[a] < 1 || v[a] > 1024 || v[a] != std::floor(v[a]))
      die(cmd, "--resolution '" + s + "': expected NX,NY,NZ, integers 1..1024");
    r[a] = int(v[a]);
  }
  return r;
}

struct IrradianceFigures {
  IrradianceError gather, reference;
  double referenceNoise = 0.0;
};

int irradiance(int argc, char** argv) {
  const std::string cmd = "irradiance";
  const Args a = parseArgs(
      argc, argv,
      {"--resolution", "--voxel", "--gather", "--window", "--points", "--reference-points",
       "--reference-directions", "--threads", "--seed", "--sweep", "--load", "-o"},
      {"--no-clamp", "--visibility", "--wall-test"});
  if (a.positional.empty() || a.positional.size() > 2)
    die(cmd, "takes FILE.vlf [SCENE.obj|.gltf|.glb], got " + std::to_string(a.positional.size()) +
                 " files");
  if (a.values.count("--resolution") && a.values.count("--voxel"))
    die(cmd, "--resolution and --voxel both given: choose one");
  if (a.values.count("--sweep") && (a.values.count("--load") || a.values.count("-o")))
    die(cmd, "--sweep builds several volumes: no --load or -o with it");
  if (a.values.count("--load") && (a.values.count("--resolution") || a.values.count("--voxel")))
    die(cmd, "--load reads a built volume: no --resolution or --voxel with it");
  const VlfData d = loadVlfOrDie(cmd, a.positional[0]);
  // The path tracer's scene: the .vlf's own, or the scene file given (which also holds the
  // emission textures the .vlf does not store).
  std::optional<Scene> given;
  if (a.positional.size() == 2) {
    // The .vlf holds its scene; a scene file given too must be the one baked.
    given = loadSceneOrDie(cmd, a.positional[1]);
    if (given->triangles.size() != d.scene.triangles.size())
      die(cmd, a.positional[1] + " has " + std::to_string(given->triangles.size()) +
                   " triangles, " + a.positional[0] + " " +
                   std::to_string(d.scene.triangles.size()) + ": not the scene that was baked");
  } else if (!d.emission.empty() || !d.albedo.empty() || !d.specular.empty()) {
    std::fprintf(stderr,
                 "vlf %s: warning: %s has textured emitters, albedo or metals; without the scene "
                 "file the path tracer sees them uniform (Ke, Kd, Ks)\n",
                 cmd.c_str(), a.positional[0].c_str());
  }
  const Scene& traced = given ? *given : d.scene;
  IrradianceVolumeOptions o;
  o.threads = int(intValue(a, "--threads", 0, 0, 64));
  o.gatherFrequency = int(intValue(a, "--gather", 16, 0, 64));
  if (auto it = a.values.find("--resolution"); it != a.values.end())
    o.resolution = parseResolution(cmd, it->second);
  if (a.values.count("--voxel")) {
    o.voxelSize = doubleValue(a, "--voxel", 0.0, 0.0);
    if (o.voxelSize <= 0.0)
      die(cmd, "--voxel '" + a.values.at("--voxel") + "': expected metres > 0");
  }
  IrradianceEval how;
  if (auto it = a.values.find("--window"); it != a.values.end()) {
    const auto w = parseShWindow(it->second);
    if (!w) die(cmd, "--window '" + it->second + "': expected none, hanning or lanczos");
    how.window = *w;
  }
  how.clampZero = !a.flags.count("--no-clamp");
  const int points = int(intValue(a, "--points", 1000, 0, 1000000));
  const int refPoints = int(intValue(a, "--reference-points", 20, 0, 10000));
  const int refDirs = int(intValue(a, "--reference-directions", 16384, 4, 1 << 22));
  const uint64_t seed = uint64_t(intValue(a, "--seed", 1, 0, 1L << 40));
  std::vector<int> sweep;
  if (auto it = a.values.find("--sweep"); it != a.values.end()) {
    size_t start = 0;
    while (start <= it->second.size()) {
      const size_t e = it->second.find(',', start);
      long v;
      if (!parseInt(it->second.substr(start, e == std::string::npos ? e : e - start), 1, 1024, &v))
        die(cmd, "--sweep '" + it->second + "': expected resolutions 1..1024 separated by ','");
      sweep.push_back(int(v));
      if (e == std::string::npos) break;
      start = e + 1;
    }
  }

  // A volume to load is read first: a bad file is one line before any work.
  std::optional<IrradianceVolume> loaded;
  if (auto it = a.values.find("--load"); it != a.values.end()) {
    std::string error;
    loaded = readIrradianceVolume(it->second, &error);
    if (!loaded) die(cmd, error);
  }
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  if (a.flags.count("--visibility")) how.visibility = &rays;
  how.wallTest = a.flags.count("--wall-test") > 0;
  // Truth sets: the VLF's own gather at random free-space points (same directions, no
  // interpolation) and the path tracer at the first refPoints of another set.
  const int gf = o.gatherFrequency > 0 ? o.gatherFrequency : int(d.info.frequency);
  const SphereQuadrature q = SphereQuadrature::icosahedral(gf);
  const auto t0 = std::chrono::steady_clock::now();
  const auto gatherPts =
      freeSpacePoints(shading, rays, q, d.scene.bounds, points, seed, o.backFaceLimit, how);
  auto refPts =
      freeSpacePoints(shading, rays, q, d.scene.bounds, refPoints, seed + 1, o.backFaceLimit, how);
  const auto refGather = refPts;  // the VLF's own gather at the reference points
  double refMean = 0.0, refNoise = 0.0;
  std::vector<ReferenceIrradiance> refs;
  for (size_t i = 0; i < refPts.size(); ++i) {
    refs.push_back(referenceIrradiance(traced, rays, refPts[i].p, refPts[i].n, refDirs, 1,
                                       seed * 7919 + i, o.threads));
    refPts[i].truth = refs.back().e;
    refMean += (refs.back().e.x + refs.back().e.y + refs.back().e.z) / 3.0;
  }
  if (!refs.empty()) refMean /= double(refs.size());
  for (const auto& r : refs)
    refNoise = std::max(refNoise, (r.standardError.x + r.standardError.y + r.standardError.z) /
                                      std::max(r.e.x + r.e.y + r.e.z, 0.3 * refMean));
  // The VLF's own gather (no volume) against the path tracer: the part of the volume's error that
  // interpolation does not add (the bake, the gather directions, the SH band limit).
  // And the gather's cosine integral without SH: what the VLF and the directions give, before the
  // band limit.
  double gatherRefMean = 0.0, gatherRefMax = 0.0, cosRefMean = 0.0, cosRefMax = 0.0;
  for (size_t i = 0; i < refPts.size(); ++i) {
    const glm::dvec3 ce = gatherVlfIrradianceCosine(shading, rays, q, refPts[i].p, refPts[i].n);
    const double g = (refGather[i].truth.x + refGather[i].truth.y + refGather[i].truth.z) / 3.0;
    const double c = (ce.x + ce.y + ce.z) / 3.0;
    const double r = (refPts[i].truth.x + refPts[i].truth.y + refPts[i].truth.z) / 3.0;
    const double rel = std::abs(g - r) / std::max(r, 0.1 * refMean);
    const double relc = std::abs(c - r) / std::max(r, 0.1 * refMean);
    gatherRefMean += rel / double(refPts.size());
    gatherRefMax = std::max(gatherRefMax, rel);
    cosRefMean += relc / double(refPts.size());
    cosRefMax = std::max(cosRefMax, relc);
  }
  const double truthSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "irradiance: %s: gather %zu directions (f=%d), window %s, %s; truth: %zu free-space "
      "points (VLF gather), %zu path-traced points (%d directions each, noise <= %.3g "
      "relative), %.1f s\n",
      a.positional[0].c_str(), q.dirs.size(), gf, shWindowName(how.window),
      how.clampZero ? "clamped at 0" : "not clamped", gatherPts.size(), refPts.size(), refDirs,
      refNoise, truthSeconds);
  if (!refPts.empty())
    std::printf(
        "irradiance: the VLF's own gather (no volume) vs the path tracer at %zu points: "
        "mean %.4f, max %.4f relative; its cosine integral without SH: mean %.4f, max %.4f\n",
        refPts.size(), gatherRefMean, gatherRefMax, cosRefMean, cosRefMax);

  auto figures = [&](const IrradianceVolume& v) {
    IrradianceFigures f;
    f.gather = compareIrradiance(v, gatherPts, how);
    f.reference = compareIrradiance(v, refPts, how);
    return f;
  };
  if (!sweep.empty()) {
    std::printf(
        "\n| resolution | voxels | invalid | memory (KiB) | build (s) | vs VLF gather mean | "
        "p95 | max | negative | vs path tracer mean | max |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int n : sweep) {
      o.resolution = {n, n, n};
      o.voxelSize = 0.0;
      IrradianceBuildStats st;
      const IrradianceVolume v = buildIrradianceVolume(shading, rays, o, &st);
      const IrradianceFigures f = figures(v);
      std::printf("| %d^3 | %zu | %zu | %.1f | %.2f | %.4f | %.4f | %.3g | %zu | %.4f | %.4f |\n",
                  n, v.voxels(), st.invalid, double(v.bytes()) / 1024.0, st.seconds, f.gather.mean,
                  f.gather.p95, f.gather.max, f.gather.negative, f.reference.mean, f.reference.max);
      std::fflush(stdout);
    }
    return 0;
  }
  IrradianceVolume v;
  if (loaded) {
    v = std::move(*loaded);
    std::printf("irradiance: loaded %s: %dx%dx%d voxels, %u gather directions\n",
                a.values.at("--load").c_str(), v.n[0], v.n[1], v.n[2], v.gatherDirections);
  } else {
    IrradianceBuildStats st;
    v = buildIrradianceVolume(shading, rays, o, &st);
    std::printf("irradiance: built %dx%dx%d voxels (%zu, %zu invalid) in %.2f s, %.2f M rays\n",
                v.n[0], v.n[1], v.n[2], v.voxels(), st.invalid, st.seconds, double(st.rays) / 1e6);
  }
  std::printf(
      "irradiance: memory %llu bytes (%.1f KiB): %zu voxels x 34 float32 (27 SH "
      "coefficients RGB x 9, validity, 6 free distances); on the GPU %llu bytes in 9 RGBA32F "
      "3D textures\n",
      (unsigned long long)v.bytes(), double(v.bytes()) / 1024.0, v.voxels(),
      (unsigned long long)(v.voxels() * 36 * 4));
  const IrradianceFigures f = figures(v);
  std::printf(
      "irradiance: vs the VLF's own gather at %zu points: mean %.4f, p95 %.4f, max %.4f "
      "relative (%zu evaluations negative before the clamp)\n",
      f.gather.points, f.gather.mean, f.gather.p95, f.gather.max, f.gather.negative);
  if (!refPts.empty())
    std::printf("irradiance: vs the path tracer at %zu points: mean %.4f, max %.4f relative\n",
                f.reference.points, f.reference.mean, f.reference.max);
  if (auto it = a.values.find("-o"); it != a.values.end()) {
    std::string error;
    if (!writeIrradianceVolume(it->second, v, &error)) die(cmd, error);
    std::printf("irradiance: wrote %s\n", it->second.c_str());
  }
  return 0;
}

// vlf dynamic-bench: ms per pass of the dynamic-object passes (docs/vlf-dynamic.md) drawn as
// glcave-host draws, into a caller's framebuffer after the VLF: median over the frames, each pass
// between glFinish calls (wall clock), a box object turning about its vertical axis.
int dynamicBench(int argc, char** argv) {
  const Args a =
      parseArgs(argc, argv, with(kCameraOptions, {"--frames", "--map", "--object", "-o"}), {});
  if (a.positional.size() != 1) return usage("dynamic-bench takes one .vlf file");
  const Camera cam = parseCamera(a);
  const int frames = int(intValue(a, "--frames", 30, 1, 100000));
  const int mapSize = int(intValue(a, "--map", 512, 16, 8192));
  const VlfData d = loadVlfOrDie("dynamic-bench", a.positional[0]);
  glm::vec3 centre = d.scene.bounds.center();
  float half = 0.05f * d.scene.bounds.diagonal();
  if (a.values.count("--object")) {
    const auto o = parseList("dynamic-bench", "--object", a.values.at("--object"), 4);
    centre = glm::vec3(float(o[0]), float(o[1]), float(o[2]));
    half = float(o[3]);
    if (!(half > 0.0f)) die("dynamic-bench", "--object: HALF must be > 0");
  }
  std::string error;
  auto ctx = HeadlessGl::create(&error);
  if (!ctx) die("dynamic-bench", error);
  auto vlf = GlVlfRenderer::createInCurrentContext(d, &HeadlessGl::loader, &error);
  if (!vlf) die("dynamic-bench", error);
  auto dyn = DynamicScene::createInCurrentContext(d, &HeadlessGl::loader, &error);
  if (!dyn) die("dynamic-bench", error);
  DynamicShadowOptions so;
  so.mapSize = mapSize;
  auto shadows = DynamicShadows::create(*dyn, so, &error);
  if (!shadows) die("dynamic-bench", error);
  auto reflections = DynamicReflections::create(*dyn, {}, &error);
  if (!reflections) die("dynamic-bench", error);
  FloatTarget target;
  if (!target.create(dyn->gl(), cam.width, cam.height, &error)) die("dynamic-bench", error);
  DynamicObjectDesc o;
  o.mesh = makeBoxMesh(glm::vec3(-half), glm::vec3(half));
  const int id = dyn->addObject(o);
  DynamicView view;
  view.camera = cam;
  DynGl& g = dyn->gl();
  // Per pass: wall clock and process CPU time (llvmpipe's threads included: the work, whatever
  // else runs on the machine).
  enum { kVlf, kDirect, kMap, kPcss, kRefl, kPasses };
  std::vector<double> wall[kPasses], cpu[kPasses];
  using Clock = std::chrono::steady_clock;
  auto cpuNow = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  for (int f = -2; f < frames; ++f) {  // two warm-up frames (shader variants)
    dyn->object(id).worldFromObject =
        glm::rotate(glm::translate(glm::mat4(1.0f), centre), 0.05f * float(f), glm::vec3(0, 1, 0));
    g.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    g.Viewport(0, 0, cam.width, cam.height);
    const float black[4] = {0, 0, 0, 1};
    g.ClearBufferfv(GL_COLOR, 0, black);
    g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    g.Finish();
    auto t0 = Clock::now();
    double c0 = cpuNow();
    auto lap = [&](int pass) {
      g.Finish();
      const auto t1 = Clock::now();
      const double c1 = cpuNow();
      if (f >= 0) {
        wall[pass].push_back(std::chrono::duration<double>(t1 - t0).count());
        cpu[pass].push_back(c1 - c0);
      }
      t0 = t1, c0 = c1;
    };
    bool ok = vlf->draw(cam, view.nearPlane, view.farPlane, &error);
    lap(kVlf);
    ok = ok && dyn->drawDirect(view, &error);
    lap(kDirect);
    ok = ok && shadows->renderShadowMaps(&error);
    lap(kMap);
    ok = ok && shadows->drawDarkening(view, &error);
    lap(kPcss);
    ok = ok && reflections->draw(view, &error);
    lap(kRefl);
    if (!ok) die("dynamic-bench", error);
  }
  std::printf(
      "dynamic-bench: %dx%d on %s, %d frames, %zu shadow-mapped emitter(s) at %d^2, %zu "
      "planar and %zu curved mirror(s), a box of half-size %.3g at (%.3g, %.3g, %.3g)\n",
      cam.width, cam.height, vlf->rendererName().c_str(), frames, shadows->emitters().size(),
      mapSize, reflections->planes().size(), reflections->curved().size(), double(half),
      double(centre.x), double(centre.y), double(centre.z));
  for (int k = 0; k < 2; ++k) {
    const std::vector<double>* t = k == 0 ? wall : cpu;
    std::printf(
        "dynamic-bench: %s, median ms per pass: VLF draw %.3f, object direct %.3f, shadow "
        "map %.3f, PCSS receivers %.3f, reflections %.3f; dynamic passes %.3f\n",
        k == 0 ? "wall clock" : "CPU time", 1e3 * median(t[kVlf]), 1e3 * median(t[kDirect]),
        1e3 * median(t[kMap]), 1e3 * median(t[kPcss]), 1e3 * median(t[kRefl]),
        1e3 * (median(t[kDirect]) + median(t[kMap]) + median(t[kPcss]) + median(t[kRefl])));
  }
  if (a.values.count("-o")) {  // the last frame, sRGB-coded as drawn: decode, write OUT.png
    RgbImage im = target.read(g);
    for (float& v : im.rgb) {
      v = std::clamp(v, 0.0f, 1.0f);
      v = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
    }
    if (!writeSrgbPng(a.values.at("-o") + ".png", im, &error)) die("dynamic-bench", error);
  }
  target.destroy(g);
  return 0;
}

// vlf bleed: the colour bleeding the VLF does not model (docs/vlf-dynamic.md, "What is not
// modelled"): the light that reaches the static scene after a bounce off a dynamic object,
// measured with the reference path tracer as the difference of two references of the scene with
// the object in it as geometry, once with its albedo and once black (kd = ks = 0: it still
// occludes, so its shadow cancels). Both runs use the same seeds: a path takes the same vertices
// in both until it meets the object, where the black run ends it, so per path the difference is
// exactly what came back from the object (>= 0 up to rounding) and its noise is the term's own.
struct BleedObject {
  std::vector<Triangle> triangles;  // world space; material indices into `materials`
  std::vector<Material> materials;
};

void addBox(BleedObject* o, const glm::dvec3& c, const glm::dvec3& h) {
  const glm::vec3 lo(c - h), hi(c + h);
  auto corner = [&](int i) {
    return glm::vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  };
  // Faces by corner index (bit 0: x, bit 1: y, bit 2: z), wound outwards.
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    const int tris[2][3] = {{f[0], f[1], f[2]}, {f[0], f[2], f[3]}};
    for (const auto& t : tris) {
      Triangle tr;
      for (int k = 0; k < 3; ++k) tr.p[k] = corner(t[k]);
      o->triangles.push_back(tr);
    }
  }
}

double distanceToObject(const BleedObject& o, const glm::dvec3& p) {
  double best = std::numeric_limits<double>::max();
  for (const Triangle& t : o.triangles)
    best =
        std::min(best, glm::length(p - closestOnTriangle(p, glm::dvec3(t.p[0]), glm::dvec3(t.p[1]),
                                                         glm::dvec3(t.p[2]))));
  return best;
}

// Mean of independent samples and its standard error.
struct Stat3 {
  glm::dvec3 sum{0.0}, sum2{0.0};
  double n = 0.0;
  void add(const glm::dvec3& x) { sum += x, sum2 += x * x, n += 1.0; }
  glm::dvec3 mean() const { return n > 0.0 ? sum / n : sum; }
  glm::dvec3 standardError() const {
    if (n < 2.0) return glm::dvec3(0.0);
    const glm::dvec3 m = mean();
    return glm::sqrt(glm::max(glm::dvec3(0.0), (sum2 / n - m * m) / (n - 1.0)));
  }
};

int bleed(int argc, char** argv) {
  const std::string cmd = "bleed";
  const Args a =
      parseArgs(argc, argv,
                with(kCameraOptions, {"--box", "--mesh", "--at", "--yaw", "--albedo", "--spp",
                                      "--points", "--point-directions", "--point-repeats",
                                      "--threads", "--seed", "--diff-scale", "-o"}),
                {});
  if (a.positional.size() != 1) return usage("bleed takes one scene");
  const Camera cam = parseCamera(a);
  const std::string base = outBase(a);
  Scene scene = loadSceneOrDie(cmd, a.positional[0]);
  if (a.values.count("--box") == a.values.count("--mesh"))
    die(cmd, "needs the object: --box X,Y,Z,HX,HY,HZ or --mesh FILE.obj|.gltf|.glb");
  BleedObject obj;
  if (auto it = a.values.find("--box"); it != a.values.end()) {
    const auto v = parseList(cmd, "--box", it->second, 6);
    if (!(v[3] > 0.0 && v[4] > 0.0 && v[5] > 0.0))
      die(cmd, "--box '" + it->second + "': half-extents must be > 0");
    if (!a.values.count("--albedo")) die(cmd, "--box needs --albedo R,G,B");
    addBox(&obj, {v[0], v[1], v[2]}, {v[3], v[4], v[5]});
    obj.materials.push_back(Material{});
  } else {
    const std::string& path = a.values.at("--mesh");
    std::string error, warning;
    auto m = loadScene(path, &error, &warning);
    if (!m) die(cmd, error);
    if (!m->textures.empty() && !a.values.count("--albedo"))
      die(cmd, path + ": a textured mesh is not supported here (give --albedo R,G,B)");
    glm::vec3 at(0.0f);
    if (auto atIt = a.values.find("--at"); atIt != a.values.end()) {
      const auto v = parseList(cmd, "--at", atIt->second, 3);
      at = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
    }
    // --yaw: degrees about +y (as glcave-host's avatar setBody), then --at.
    const double yaw = glm::radians(doubleValue(a, "--yaw", 0.0, -1e6));
    const glm::mat3 turn(glm::rotate(glm::mat4(1.0f), float(yaw), glm::vec3(0, 1, 0)));
    obj.materials = m->materials;
    for (Triangle t : m->triangles) {
      for (auto& p : t.p) p = turn * p + at;
      obj.triangles.push_back(t);
    }
  }
  if (auto it = a.values.find("--albedo"); it != a.values.end()) {
    const auto v = parseList(cmd, "--albedo", it->second, 3);
    for (double x : v)
      if (!(x >= 0.0 && x <= 1.0)) die(cmd, "--albedo '" + it->second + "': each in [0, 1]");
    for (Material& m : obj.materials) {
      m = Material{};
      m.name = "bleed-object";
      m.kd = Color3f(float(v[0]), float(v[1]), float(v[2]));
    }
  }
  for (const Material& m : obj.materials)
    if (m.emissive()) die(cmd, "the object must not emit (material '" + m.name + "' has Ke > 0)");
  const int spp = int(intValue(a, "--spp", 256, 1, 1 << 20));
  const int threads = int(intValue(a, "--threads", 0, 0, 64));
  const uint64_t seed = uint64_t(intValue(a, "--seed", 1, 0, 1L << 40));
  const int pointDirections = int(intValue(a, "--point-directions", 1024, 4, 1 << 20));
  const int pointRepeats = int(intValue(a, "--point-repeats", 8, 2, 1 << 16));
  const double scale = doubleValue(a, "--diff-scale", 10.0, 0.0);
  struct Probe {
    glm::dvec3 p, n;
  };
  std::vector<Probe> probes;
  if (auto it = a.values.find("--points"); it != a.values.end()) {
    size_t start = 0;
    while (start <= it->second.size()) {
      const size_t e = it->second.find(';', start);
      const auto v = parseList(cmd, "--points", it->second.substr(start, e - start), 6);
      const glm::dvec3 n(v[3], v[4], v[5]);
      if (!(glm::length(n) > 0.0)) die(cmd, "--points: a normal is zero");
      probes.push_back({{v[0], v[1], v[2]}, glm::normalize(n)});
      if (e == std::string::npos) break;
      start = e + 1;
    }
  }

  // The scene with the object (its materials and one surface after the static ones), and the
  // same with the object black.
  const uint32_t matBase = uint32_t(scene.materials.size());
  const uint32_t objSurface = uint32_t(scene.surfaces.size());
  for (const Material& m : obj.materials) scene.materials.push_back(m);
  scene.surfaces.push_back(Surface{"bleed-object", matBase});
  const size_t staticTriangles = scene.triangles.size();
  for (Triangle t : obj.triangles) {
    t.surface = objSurface;
    t.material += matBase;
    scene.triangles.push_back(t);
  }
  scene.finalize();
  if (scene.triangles.size() != staticTriangles + obj.triangles.size())
    die(cmd, "the object has degenerate triangles or faces that coincide with the scene's");
  Scene black = scene;
  for (size_t k = matBase; k < black.materials.size(); ++k) {
    black.materials[k].kd = black.materials[k].ks = Color3f(0.0f);
    black.materials[k].albedoTexture = black.materials[k].specularTexture = -1;
  }
  const RayScene rays(scene), raysBlack(black);

  // Pixels by their first hit: static diffuse surfaces in bands of distance to the object; the
  // object itself and specular surfaces (which may show the object) are left out.
  const size_t px = size_t(cam.width) * size_t(cam.height);
  const double edges[] = {0.0, 0.1, 0.3, 1.0, std::numeric_limits<double>::infinity()};
  constexpr int kBands = 4;
  std::vector<int> band(px, -1);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      RayHit h;
      if (!rays.intersect(cam.eye, cam.ray(x + 0.5, y + 0.5), 0.0,
                          std::numeric_limits<double>::max(), &h))
        continue;
      const Triangle& t = scene.triangles[h.tri];
      if (t.surface == objSurface || scene.materialOf(t).specular()) continue;
      const glm::dvec3 p = glm::dvec3(t.p[0]) * double(1.0f - h.b1 - h.b2) +
                           glm::dvec3(t.p[1]) * double(h.b1) + glm::dvec3(t.p[2]) * double(h.b2);
      const double dist = distanceToObject(obj, p);
      for (int k = 0; k < kBands; ++k)
        if (dist >= edges[k] && dist < edges[k + 1]) band[size_t(y) * cam.width + x] = k;
    }
  // One path per pixel per call, each call its own seed, the same for both scenes: the path
  // tracer draws a pixel's paths from one generator, so with more paths per call the black
  // run's shorter paths would shift every later path's numbers.
  std::vector<double> sumL(3 * px, 0.0), sumL2(3 * px, 0.0), sumT(3 * px, 0.0), sumT2(3 * px, 0.0),
      sumB(3 * px, 0.0);
  std::vector<Stat3> bandL(kBands), bandT(kBands);  // per-path band means
  std::vector<size_t> bandN(kBands, 0);
  for (size_t i = 0; i < px; ++i)
    if (band[i] >= 0) ++bandN[size_t(band[i])];
  double seconds = 0.0, minTerm = 0.0, maxRadiance = 0.0;
  for (int s = 0; s < spp; ++s) {
    ReferenceOptions o;
    o.samples = 1;
    o.threads = threads;
    o.seed = seed * 1000003ull + uint64_t(s);
    const ReferenceResult r = renderReference(scene, rays, cam, o);
    const ReferenceResult k = renderReference(black, raysBlack, cam, o);
    seconds += r.seconds + k.seconds;
    std::vector<glm::dvec3> bl(kBands, glm::dvec3(0.0)), bt(kBands, glm::dvec3(0.0));
    for (size_t i = 0; i < px; ++i)
      for (int c = 0; c < 3; ++c) {
        const double L = r.mean.rgb[3 * i + c], T = L - double(k.mean.rgb[3 * i + c]);
        sumL[3 * i + c] += L;
        sumL2[3 * i + c] += L * L;
        sumT[3 * i + c] += T;
        sumT2[3 * i + c] += T * T;
        sumB[3 * i + c] += k.mean.rgb[3 * i + c];
        if (band[i] >= 0) {
          bl[size_t(band[i])][c] += L;
          bt[size_t(band[i])][c] += T;
          minTerm = std::min(minTerm, T);
          maxRadiance = std::max(maxRadiance, L);
        }
      }
    for (int b = 0; b < kBands; ++b)
      if (bandN[size_t(b)]) {
        bandL[size_t(b)].add(bl[size_t(b)] / double(bandN[size_t(b)]));
        bandT[size_t(b)].add(bt[size_t(b)] / double(bandN[size_t(b)]));
      }
  }
  RgbImage mean(cam.width, cam.height), meanBlack(cam.width, cam.height),
      term(cam.width, cam.height), termSe(cam.width, cam.height), refSe(cam.width, cam.height);
  auto se = [&](double sum, double sum2) {
    const double n = spp, m = sum / n;
    return n > 1 ? std::sqrt(std::max(0.0, (sum2 / n - m * m) / (n - 1))) : 0.0;
  };
  for (size_t i = 0; i < 3 * px; ++i) {
    mean.rgb[i] = float(sumL[i] / spp);
    meanBlack.rgb[i] = float(sumB[i] / spp);
    term.rgb[i] = float(sumT[i] / spp);
    refSe.rgb[i] = float(se(sumL[i], sumL2[i]));
    termSe.rgb[i] = float(se(sumT[i], sumT2[i]));
  }
  std::printf(
      "bleed: %s with %zu object triangle(s), %dx%d, %d paths per pixel, both references "
      "%.2f s\n",
      a.positional[0].c_str(), obj.triangles.size(), cam.width, cam.height, spp, seconds);
  auto rgb = [](const glm::dvec3& v) {
    char s[96];
    std::snprintf(s, sizeof s, "%.4g %.4g %.4g", v.x, v.y, v.z);
    return std::string(s);
  };
  // Per band: the term's mean (its standard error), its largest pixel, the radiance there (the
  // reference's standard error of that mean), and the term relative to the radiance, per channel.
  for (int k = 0; k < kBands; ++k) {
    if (bandN[size_t(k)] == 0) {
      std::printf("bleed: band %g-%g m: no pixels\n", edges[k], edges[k + 1]);
      continue;
    }
    glm::dvec3 maxT(0.0);
    for (size_t i = 0; i < px; ++i)
      if (band[i] == k)
        for (int c = 0; c < 3; ++c) maxT[c] = std::max(maxT[c], double(term.rgb[3 * i + c]));
    const Stat3 &L = bandL[size_t(k)], &T = bandT[size_t(k)];
    std::printf(
        "bleed: band %g-%g m: %zu pixels; term mean %s (SE %s), max pixel %s; radiance %s (SE "
        "%s); relative %s %%\n",
        edges[k], edges[k + 1], bandN[size_t(k)], rgb(T.mean()).c_str(),
        rgb(T.standardError()).c_str(), rgb(maxT).c_str(), rgb(L.mean()).c_str(),
        rgb(L.standardError()).c_str(),
        rgb(100.0 * T.mean() / glm::max(L.mean(), glm::dvec3(1e-30))).c_str());
  }
  std::printf(
      "bleed: smallest per-path term on those pixels %.3g (largest radiance %.4g; 0: the "
      "two references share their paths)\n",
      minTerm, maxRadiance);
  // Irradiance at the given points: referenceIrradiance with one path per direction (shared
  // the same way), --point-repeats times with different seeds for the standard errors.
  const double lift = 1e-4 * std::max(1e-30, double(scene.bounds.diagonal()));
  for (size_t q = 0; q < probes.size(); ++q) {
    const glm::dvec3 p = probes[q].p + lift * probes[q].n;
    Stat3 e, t;
    for (int b = 0; b < pointRepeats; ++b) {
      const uint64_t s = seed * 1000003ull + 7777ull * (q + 1) + uint64_t(b);
      const ReferenceIrradiance r =
          referenceIrradiance(scene, rays, p, probes[q].n, pointDirections, 1, s, threads);
      const ReferenceIrradiance k =
          referenceIrradiance(black, raysBlack, p, probes[q].n, pointDirections, 1, s, threads);
      e.add(r.e);
      t.add(r.e - k.e);
    }
    const glm::dvec3 E = e.mean(), T = t.mean();
    if (E == glm::dvec3(0.0))
      std::fprintf(stderr,
                   "vlf bleed: warning: point %zu receives no light: behind a surface, or the "
                   "normal facing away?\n",
                   q + 1);
    std::printf(
        "bleed: point %zu (%.4g, %.4g, %.4g) normal (%.3g, %.3g, %.3g), %.3f m from the object: "
        "E %s (SE %s); term %s (SE %s); relative %s %%\n",
        q + 1, probes[q].p.x, probes[q].p.y, probes[q].p.z, probes[q].n.x, probes[q].n.y,
        probes[q].n.z, distanceToObject(obj, probes[q].p), rgb(E).c_str(),
        rgb(e.standardError()).c_str(), rgb(T).c_str(), rgb(t.standardError()).c_str(),
        rgb(100.0 * T / glm::max(E, glm::dvec3(1e-30))).c_str());
  }
  std::string error;
  RgbImage scaled = term;
  for (float& v : scaled.rgb) v = float(std::max(0.0, scale * v));
  if (!writePfm(base + ".pfm", mean, &error) || !writeSrgbPng(base + ".png", mean, &error) ||
      !writePfm(base + ".black.pfm", meanBlack, &error) ||
      !writePfm(base + ".bleed.pfm", term, &error) ||
      !writePfm(base + ".bleed.stderr.pfm", termSe, &error) ||
      !writePfm(base + ".stderr.pfm", refSe, &error) ||
      !writeSrgbPng(base + ".bleed.png", scaled, &error))
    die(cmd, error);
  std::printf(
      "bleed: wrote %s.{pfm,png} (with the object), .black.pfm, .bleed.pfm, .bleed.stderr.pfm, "
      ".stderr.pfm, .bleed.png (term x %g)\n",
      base.c_str(), scale);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("no command");
  const std::string cmd = argv[1];
  try {
    if (cmd == "bake") return bake(argc, argv);
    if (cmd == "info") return info(argc, argv);
    if (cmd == "render") return render(argc, argv);
    if (cmd == "reference") return reference(argc, argv);
    if (cmd == "compare") return compare(argc, argv);
    if (cmd == "views") return views(argc, argv);
    if (cmd == "tradeoff") return tradeoff(argc, argv);
    if (cmd == "irradiance") return irradiance(argc, argv);
    if (cmd == "dynamic-bench") return dynamicBench(argc, argv);
    if (cmd == "bleed") return bleed(argc, argv);
    if (cmd == "--help" || cmd == "-h") return usage(nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlf %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  return usage(("unknown command " + cmd).c_str());
}
