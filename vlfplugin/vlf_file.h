// The .vlf file (version 1): a 40-byte little-endian header, then a zlib-compressed payload.
//   0  8  magic "GLCAVVLF"        8  u32 version (1)        12 u32 flags (0)
//   16 u64 payload bytes (raw)    24 u64 payload bytes (compressed)
//   32 u32 CRC-32 of the raw payload                       36 u32 CRC-32 of bytes 0..35
// Payload: bake parameters, materials, surfaces, triangles (positions, surface, material, texel
// resolution), irradiance (6 float32 per texel: front rgb, back rgb). See docs/vlf.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vlfplugin/scene.h"
#include "vlfplugin/texels.h"

namespace glcave::vlf {

inline constexpr uint32_t kVlfVersion = 1;

struct BakeInfo {
  uint32_t frequency = 0, resolution = 0, iterations = 0;
  float texelEdge = 0.0f;
  uint32_t accumulation = 0;  // 0 float32, 1 float64
  uint64_t crossings = 0;
  double bakeSeconds = 0.0, finalResidual = 0.0;
};

struct VlfData {
  BakeInfo info;
  Scene scene;
  TexelLayout layout;
  std::vector<float> irradiance;
};

bool writeVlf(const std::string& path, const VlfData& data, std::string* error,
              uint64_t* fileBytes = nullptr);
std::optional<VlfData> readVlf(const std::string& path, std::string* error);

}  // namespace glcave::vlf
