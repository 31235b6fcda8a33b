// Skinning cost per frame for 1, 10 and 50 characters (docs/performance.md): the CPU time of
// Cal3D's mixer and the bone palette (CalMixer update + skeleton + palette), the GPU time of
// drawing them skinned (LBS and DQS; headless EGL, Mesa llvmpipe: timed to glFinish), and,
// for comparison, CalPhysique skinning the same vertices on the CPU. Medians of `frames`.
// With --model, the character is a skinned file read through assimp (assimp_character.h; its
// first animation cycling, --options as the plugin's load takes them), and the last column
// adds skinOnCpu (LBS), what the VLF plugin's shadow and reflection passes skin every frame.
//   avatar_skinning_bench [--frames N] [--rings R] [--around A] [--bones B]
//                         [--model FILE [--options up=y|z,scale=S,ground]]
#include <GL/glcorearb.h>

#include <cal3d/cal3d.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <string>
#include <vector>

#include "avatar/assimp_character.h"
#include "avatar/cal3d_character.h"
#include "avatar/gpu_skinner.h"
#include "avatar/synthetic_cal3d.h"
#include "slave/display.h"

using namespace glcave::avatar;
using Clock = std::chrono::steady_clock;

namespace {
double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 60;
  CylinderSpec spec;
  spec.bones = 8;
  spec.around = 32;
  spec.rings = 31;
  std::string model, options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (a == "--model")
      model = argv[i + 1];
    else if (a == "--options")
      options = argv[i + 1];
    else if (a == "--frames")
      frames = v;
    else if (a == "--rings")
      spec.rings = v;
    else if (a == "--around")
      spec.around = v;
    else if (a == "--bones")
      spec.bones = v;
    else
      return std::fprintf(stderr,
                          "usage: %s [--frames N] [--rings R] [--around A] [--bones B] [--model "
                          "FILE [--options TEXT]]\n",
                          argv[0]),
             2;
  }
  spec.blend = std::min(0.2f, spec.length / static_cast<float>(spec.bones) / 2.5f);
  const auto dir =
      std::filesystem::temp_directory_path() / ("glcave_avatar_bench_" + std::to_string(getpid()));
  std::string err;
  if (!writeCylinder(dir.string(), "c", spec, false, &err))
    return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  glcave::slave::DisplayConfig dc;
  auto display = glcave::slave::Display::create(dc, &err);
  if (!display) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  auto proc = [&](const char* n) { return display->getProcAddress(n); };
  auto finish = reinterpret_cast<PFNGLFINISHPROC>(proc("glFinish"));
  auto clear = reinterpret_cast<PFNGLCLEARPROC>(proc("glClear"));
  auto enable = reinterpret_cast<PFNGLENABLEPROC>(proc("glEnable"));
  auto disable = reinterpret_cast<PFNGLDISABLEPROC>(proc("glDisable"));
  const glm::mat4 clip = glm::perspective(glm::radians(45.f), 640.f / 480, 0.05f, 100.f) *
                         glm::lookAt(glm::vec3(0, 0.5f, 6), glm::vec3(0), glm::vec3(0, 1, 0));
  AssimpOptions aopt;
  if (!parseAssimpOptions(options, &aopt, &err))
    return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  std::string cycle = "c";
  auto make = [&]() -> std::unique_ptr<Cal3dCharacter> {
    auto c = model.empty() ? Cal3dCharacter::loadCfg((dir / "c.cfg").string(), &err)
                           : loadAssimp(model, aopt, &err);
    if (c && !model.empty()) cycle = c->animationNames().empty() ? "" : c->animationNames()[0];
    return c;
  };
  {
    auto probe = make();
    if (!probe) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
    if (model.empty())
      std::printf("character: %d vertices, %d bones (cylinder), %d frames, medians per frame\n",
                  (spec.rings + 1) * spec.around, spec.bones, frames);
    else
      std::printf(
          "character: %zu vertices, %d bones (%s, cycle '%s'), %d frames, medians per "
          "frame\n",
          probe->skinMesh().vertices.size(), probe->boneCount(), model.c_str(), cycle.c_str(),
          frames);
  }
  std::printf(
      "| characters | mixer + palette (CPU) | draw LBS | draw DQS | vertex stage only LBS | "
      "vertex stage only DQS | CalPhysique CPU skinning | skinOnCpu LBS |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int n : {1, 10, 50}) {
    std::vector<std::unique_ptr<Cal3dCharacter>> cs;
    std::vector<std::unique_ptr<GpuSkinner>> ss;
    for (int i = 0; i < n; ++i) {
      cs.push_back(make());
      if (!cs.back()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
      if (!cycle.empty()) cs.back()->blendCycle(cycle, 1, 0, &err);
      cs.back()->update(0.01f * static_cast<float>(i));
      ss.push_back(GpuSkinner::create(proc, cs.back()->skinMesh(), 0, &err));
      if (!ss.back()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
    }
    std::vector<double> mix, gpu[4], phys, cpu;
    std::vector<glm::vec3> pos, nrm;
    std::vector<Mat3x4> pal;
    std::vector<float> buf;
    for (int f = 0; f < frames; ++f) {
      auto t0 = Clock::now();
      for (int i = 0; i < n; ++i) {
        cs[static_cast<size_t>(i)]->update(1.f / 60);
        cs[static_cast<size_t>(i)]->palette(&pal);
        ss[static_cast<size_t>(i)]->setPalette(pal);
      }
      mix.push_back(ms(t0, Clock::now()));
      // m 0, 1: LBS, DQS drawn; 2, 3: the same with rasterizer discard (the skinning alone).
      for (int m = 0; m < 4; ++m) {
        clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (m >= 2) enable(GL_RASTERIZER_DISCARD);
        finish();
        auto g0 = Clock::now();
        for (int i = 0; i < n; ++i) {
          ss[static_cast<size_t>(i)]->setSkinning(m % 2 ? Skinning::Dqs : Skinning::Lbs);
          const glm::mat4 world =
              glm::translate(glm::mat4(1), glm::vec3(0.05f * static_cast<float>(i) - 1, 0, 0));
          ss[static_cast<size_t>(i)]->draw(clip, world, glm::vec3(0, 0.5f, 6));
        }
        finish();
        gpu[m].push_back(ms(g0, Clock::now()));
        if (m >= 2) disable(GL_RASTERIZER_DISCARD);
      }
      auto p0 = Clock::now();
      for (int i = 0; i < n; ++i)
        for (auto* mesh : cs[static_cast<size_t>(i)]->model()->getVectorMesh())
          for (auto* sub : mesh->getVectorSubmesh()) {
            buf.resize(static_cast<size_t>(sub->getVertexCount()) * 3);
            cs[static_cast<size_t>(i)]->model()->getPhysique()->calculateVertices(sub, buf.data());
          }
      phys.push_back(ms(p0, Clock::now()));
      auto c0 = Clock::now();
      for (int i = 0; i < n; ++i) {
        cs[static_cast<size_t>(i)]->palette(&pal);
        skinOnCpu(cs[static_cast<size_t>(i)]->skinMesh(), pal, Skinning::Lbs, &pos, &nrm);
      }
      cpu.push_back(ms(c0, Clock::now()));
    }
    std::printf("| %d | %.3f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.3f ms | %.3f ms |\n", n,
                median(mix), median(gpu[0]), median(gpu[1]), median(gpu[2]), median(gpu[3]),
                median(phys), median(cpu));
  }
  std::filesystem::remove_all(dir);
  return 0;
}
