#include "vlfplugin/raytrace.h"

#include <limits>
#include <stdexcept>

#include <embree3/rtcore.h>

namespace glcave::vlf {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

RayScene::RayScene(const Scene& s) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=1");  // callers parallelise; Embree builds serially
  if (!impl_->device) throw std::runtime_error("embree: rtcNewDevice failed");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const size_t n = s.triangles.size();
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  if (!v || !idx) throw std::runtime_error("embree: buffer allocation failed");
  for (size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) v[9 * t + 3 * k + c] = s.triangles[t].p[k][c];
      idx[3 * t + k] = static_cast<unsigned>(3 * t + k);
    }
  rtcCommitGeometry(g);
  rtcAttachGeometry(impl_->scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw std::runtime_error("embree: scene build failed");
}

RayScene::~RayScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

bool RayScene::intersect(const glm::dvec3& org, const glm::dvec3& dir, double tnear, double tfar,
                         RayHit* hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = float(org.x);
  rh.ray.org_y = float(org.y);
  rh.ray.org_z = float(org.z);
  rh.ray.dir_x = float(dir.x);
  rh.ray.dir_y = float(dir.y);
  rh.ray.dir_z = float(dir.z);
  rh.ray.tnear = float(tnear);
  rh.ray.tfar = tfar >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity()
                                                          : float(tfar);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit->tri = rh.hit.primID;
  hit->b1 = rh.hit.u;
  hit->b2 = rh.hit.v;
  hit->t = rh.ray.tfar;
  return true;
}

bool RayScene::occluded(const glm::dvec3& org, const glm::dvec3& dir, double tnear,
                        double tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = float(org.x);
  r.org_y = float(org.y);
  r.org_z = float(org.z);
  r.dir_x = float(dir.x);
  r.dir_y = float(dir.y);
  r.dir_z = float(dir.z);
  r.tnear = float(tnear);
  r.tfar = float(tfar);
  r.mask = 0xFFFFFFFFu;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0.0f;
}

}  // namespace glcave::vlf
