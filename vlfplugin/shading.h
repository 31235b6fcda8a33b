// Evaluation of a baked VLF at a surface point, shared by the CPU renderer, the GPU renderer's
// atlases and the tests: diffuse radiance Le + Kd E / pi from the texel's irradiance, plus for
// non-diffuse triangles the view-dependent radiance of the three PSF slots around the direction
// to the eye, blended with the spherical triangle's barycentric weights.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "vlfplugin/directions.h"
#include "vlfplugin/propagate.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf {

// Turns the bake's directional radiance into tiles: only non-diffuse triangles, only sides with
// any light ("nothing for empty tiles").
RadianceTiles makeTiles(const Scene& scene, const TexelLayout& layout, const DirectionalLayout& dl,
                        const std::vector<float>& directional);

// The three slots a view direction blends, with weights renormalised over the corners on the
// side's hemisphere (a corner below it has no slot there). Weights finite, >= 0, sum 1 (or all 0).
struct SlotBlend {
  std::array<uint32_t, 3> psf{};
  std::array<float, 3> weight{};
};
SlotBlend blendSlots(const DirectionSet& dirs, const glm::dvec3& toEye,
                     const glm::dvec3& sideNormal);

class VlfShading {
 public:
  explicit VlfShading(const VlfData& data);
  const VlfData& data() const { return d_; }
  const DirectionSet& dirs() const { return *dirs_; }
  // Le (front side) + Kd E / pi.
  Color3f diffuse(uint32_t tri, uint32_t texel, uint32_t side) const;
  // Directional radiance of (tri, texel, side) towards the eye (0 without a tile).
  Color3f directional(uint32_t tri, uint32_t texel, uint32_t side, const glm::dvec3& toEye) const;
  // Total radiance leaving the point with barycentrics (b1, b2) of tri towards the eye; side from
  // which side of the triangle the eye is on.
  Color3f radiance(uint32_t tri, float b1, float b2, const glm::dvec3& toEye) const;

 private:
  const VlfData& d_;
  std::unique_ptr<DirectionSet> dirs_;
};

}  // namespace glcave::vlf
