// Synthetic GL command data with the shape of a real stream (small state and immediate-mode
// calls with slowly varying values, mesh and texture uploads), for the codec benchmark and
// the protocol demo until the netdriver records real streams. Deterministic: fixed seeds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace glcave::synthetic {

// Appends little-endian-in-memory values (the host is little-endian, as the wire).
class CommandStream {
 public:
  void u32(uint32_t v) { put(&v, 4); }
  void i32(int32_t v) { put(&v, 4); }
  void u64(uint64_t v) { put(&v, 8); }
  void f32(float v) { put(&v, 4); }
  void put(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  std::vector<uint8_t> bytes;
};

// `count` small calls of frame `frame` (colour, normal, texcoord, vertex, uniforms, binds,
// draws), as a fixed-function or uniform-heavy program issues them.
void smallCalls(CommandStream& s, std::mt19937& rng, int frame, int count);
// A smooth n x n height-field mesh (positions + normals, float32) and its index array.
void meshUpload(CommandStream& s, int n, float phase);
// An RGBA8 w x h texture: a gradient with a little noise.
void textureUpload(CommandStream& s, std::mt19937& rng, int w, int h);

// A stream of `target` bytes: initial uploads, then frames of small calls with periodic
// animated mesh and texture uploads.
std::vector<uint8_t> syntheticStream(size_t target);
// The commands of one frame: `small_calls` calls, a 64x64 mesh every 4th frame, a 128x128
// texture every 8th. `count` (if given) receives the number of commands.
std::vector<uint8_t> syntheticFrame(uint64_t frame, int small_calls, uint32_t* count = nullptr);

}  // namespace glcave::synthetic
