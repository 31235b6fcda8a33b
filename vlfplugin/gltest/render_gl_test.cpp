// The GPU renderer (GL 3.3 core, headless EGL on llvmpipe) against the CPU renderer of the same
// VLF: same pixel centres, same texels, same direction lookup (in float on the GPU).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "vlfplugin/bake.h"
#include "vlfplugin/render_cpu.h"
#include "vlfplugin/render_gl.h"

namespace glcave::vlf {
namespace {

void expectGpuMatchesCpu(const VlfData& d, const Camera& cam, const char* what) {
  std::string error;
  auto gpu = GlVlfRenderer::create(d, &error);
  ASSERT_TRUE(gpu) << error;
  RgbImage g;
  GpuTiming t;
  // Three frames: the state one frame leaves behind must not change the next (it did: the
  // direction pass's depth and stencil write masks kept the next frame's clear from clearing).
  for (int frame = 0; frame < 3; ++frame) ASSERT_TRUE(gpu->render(cam, &g, &t, &error)) << error;
  // The paper's separate direction pass gives the same image as the merged final pass.
  RgbImage sep;
  gpu->setSeparatePasses(true);
  ASSERT_TRUE(gpu->render(cam, &sep, &t, &error)) << error;
  EXPECT_LT(compareImages(sep, g).maxError, 1e-6) << what;
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  const RgbImage c = renderVlfCpu(shading, rays, cam, 2);
  const ImageError e = compareImages(g, c);
  size_t differ = 0;
  for (size_t i = 0; i < g.rgb.size(); i += 3) {
    ASSERT_TRUE(std::isfinite(g.rgb[i]) && g.rgb[i] >= 0.0f) << what << " pixel " << i / 3;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 = std::max(d2, double(std::abs(g.rgb[i + k] - c.rgb[i + k])));
    if (d2 > 0.01 * (c.rgb[i] + c.rgb[i + 1] + c.rgb[i + 2] + 1e-3)) ++differ;
  }
  const size_t pixels = g.rgb.size() / 3;
  EXPECT_GT(e.meanReference, 0.0) << what;
  // Silhouette and texel-boundary pixels may land on the other side on the GPU (float
  // barycentrics); everything else agrees.
  EXPECT_LT(e.rmse, 0.03 * e.meanReference) << what;
  EXPECT_LT(differ, pixels / 100) << what;
  std::printf("%s: GPU (%s) vs CPU: RMSE %.3g (mean %.3g), %zu of %zu pixels differ by > 1%%\n",
              what, gpu->rendererName().c_str(), e.rmse, e.meanReference, differ, pixels);
}

TEST(VlfGpu, CornellBoxMatchesCpu) {
  std::string error;
  auto scene = loadObj(GLCAVE_CORNELL_OBJ, &error);
  if (!scene) GTEST_SKIP() << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 8;
  o.threads = 2;
  const VlfData d = bakeScene(*scene, o, nullptr);
  Camera cam;  // the default camera, 256 x 256
  expectGpuMatchesCpu(d, cam, "cornell");
}

TEST(VlfGpu, MirrorRoomMatchesCpuIncludingGrazingViews) {
  std::string error;
  auto scene = loadObj(GLCAVE_VLF_SCENES "/vlf_mirror_room.obj", &error);
  ASSERT_TRUE(scene) << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 6;
  o.threads = 2;
  const VlfData d = bakeScene(*scene, o, nullptr);
  ASSERT_GT(d.tiles.rows(), 0u);
  Camera cam;
  cam.eye = {0.3, 1.3, 1.8};
  cam.target = {0.0, 1.0, -2.0};
  cam.fovDegrees = 60;
  cam.width = cam.height = 128;
  expectGpuMatchesCpu(d, cam, "mirror room");
  // Grazing: the eye 2 mm above the glossy floor, and 2 mm off the mirror's plane.
  cam.eye = {0.0, 0.002, 1.5};
  cam.target = {0.0, 0.002, -2.0};
  expectGpuMatchesCpu(d, cam, "grazing floor");
  cam.eye = {-1.5, 1.2, -1.988};
  cam.target = {1.5, 1.0, -1.988};
  expectGpuMatchesCpu(d, cam, "grazing mirror");
}

}  // namespace
}  // namespace glcave::vlf
