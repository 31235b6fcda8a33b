#include "common/synthetic_gl.h"

#include <algorithm>
#include <cmath>

namespace glcave::synthetic {
namespace {

// Command ids (arbitrary but fixed, as a generated encoder would assign them).
enum : uint32_t {
  kVertex3f = 101,
  kNormal3f = 102,
  kColor4f = 103,
  kTexCoord2f = 104,
  kUniform4fv = 201,
  kUniformMatrix4fv = 202,
  kDrawElements = 301,
  kBindTexture = 302,
  kBufferData = 401,
  kTexImage2D = 402,
};

}  // namespace

// Immediate-mode geometry and per-object state changes with slowly varying values.
void smallCalls(CommandStream& s, std::mt19937& rng, int frame, int count) {
  std::uniform_real_distribution<float> jitter(-0.001f, 0.001f);
  const float t = static_cast<float>(frame) * 0.016f;
  for (int i = 0; i < count; ++i) {
    const float a = static_cast<float>(i) * 0.01f + t;
    switch (i % 8) {
      case 0:
        s.u32(kColor4f);
        s.f32(0.5f + 0.5f * std::sin(a));
        s.f32(0.5f + 0.5f * std::cos(a));
        s.f32(0.25f);
        s.f32(1.0f);
        break;
      case 1:
      case 4:
        s.u32(kNormal3f);
        s.f32(std::cos(a));
        s.f32(std::sin(a));
        s.f32(0.0f);
        break;
      case 2:
        s.u32(kTexCoord2f);
        s.f32(static_cast<float>(i % 64) / 64.0f);
        s.f32(static_cast<float>(i / 64 % 64) / 64.0f);
        break;
      case 3:
      case 5:
      case 6:
        s.u32(kVertex3f);
        s.f32(std::cos(a) * 2.0f + jitter(rng));
        s.f32(std::sin(a) * 2.0f + jitter(rng));
        s.f32(static_cast<float>(i) * 0.001f);
        break;
      default:
        if (i % 64 == 7) {
          s.u32(kUniformMatrix4fv);
          s.i32(3);
          s.i32(1);
          s.u32(0);
          for (int k = 0; k < 16; ++k) s.f32(k % 5 == 0 ? std::cos(t) : (k == 12 ? t : 0.0f));
        } else if (i % 32 == 7) {
          s.u32(kBindTexture);
          s.u32(0x0DE1);
          s.u32(1 + static_cast<uint32_t>(i / 32 % 4));
          s.u32(kDrawElements);
          s.u32(4);
          s.i32(6 * 1024);
          s.u32(0x1405);
          s.u64(static_cast<uint64_t>(i / 32 % 4) * 24576);
        } else {
          s.u32(kUniform4fv);
          s.i32(1 + i % 3);
          s.i32(1);
          s.f32(std::sin(t));
          s.f32(std::cos(t));
          s.f32(0.5f);
          s.f32(1.0f);
        }
    }
  }
}

// A smooth height-field mesh: positions and normals as float32, then its index array.
void meshUpload(CommandStream& s, int n, float phase) {
  s.u32(kBufferData);
  s.u32(0x8892);
  s.u64(static_cast<uint64_t>(n) * n * 24);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const float u = static_cast<float>(x) / static_cast<float>(n - 1);
      const float v = static_cast<float>(y) / static_cast<float>(n - 1);
      const float h = 0.2f * std::sin(6.0f * u + phase) * std::cos(4.0f * v);
      s.f32(u * 10.0f - 5.0f);
      s.f32(h);
      s.f32(v * 10.0f - 5.0f);
      const float dx = 1.2f * std::cos(6.0f * u + phase) * std::cos(4.0f * v);
      const float dz = -0.8f * std::sin(6.0f * u + phase) * std::sin(4.0f * v);
      const float len = std::sqrt(dx * dx + 1.0f + dz * dz);
      s.f32(-dx / len);
      s.f32(1.0f / len);
      s.f32(-dz / len);
    }
  }
  s.u32(kBufferData);
  s.u32(0x8893);
  s.u64(static_cast<uint64_t>(n - 1) * (n - 1) * 24);
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      const uint32_t i = static_cast<uint32_t>(y * n + x);
      const uint32_t q[6] = {i,
                             i + 1,
                             i + static_cast<uint32_t>(n),
                             i + 1,
                             i + 1 + static_cast<uint32_t>(n),
                             i + static_cast<uint32_t>(n)};
      for (uint32_t k : q) s.u32(k);
    }
  }
}

// An RGBA8 texture: a smooth gradient with a little noise, like a photo or a baked map.
void textureUpload(CommandStream& s, std::mt19937& rng, int w, int h) {
  s.u32(kTexImage2D);
  s.u32(0x0DE1);
  s.i32(w);
  s.i32(h);
  std::uniform_int_distribution<int> noise(-6, 6);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int r = 255 * x / w + noise(rng);
      const int g = 255 * y / h + noise(rng);
      const int b = static_cast<int>(128 + 100 * std::sin(0.02 * (x + y))) + noise(rng);
      const uint8_t px[4] = {static_cast<uint8_t>(std::clamp(r, 0, 255)),
                             static_cast<uint8_t>(std::clamp(g, 0, 255)),
                             static_cast<uint8_t>(std::clamp(b, 0, 255)), 255};
      s.put(px, 4);
    }
  }
}

std::vector<uint8_t> syntheticStream(size_t target) {
  std::mt19937 rng(20240611);
  CommandStream s;
  textureUpload(s, rng, 512, 512);
  meshUpload(s, 200, 0.0f);
  for (int frame = 0; s.bytes.size() < target; ++frame) {
    smallCalls(s, rng, frame, 20000);
    if (frame % 4 == 3) meshUpload(s, 64, static_cast<float>(frame) * 0.1f);  // animated
    if (frame % 8 == 7) textureUpload(s, rng, 128, 128);
  }
  s.bytes.resize(target);
  return s.bytes;
}

std::vector<uint8_t> syntheticFrame(uint64_t frame, int small_calls, uint32_t* count) {
  std::mt19937 rng(static_cast<uint32_t>(frame * 2654435761u + 1));
  CommandStream s;
  int f = static_cast<int>(frame % 1000000);
  smallCalls(s, rng, f, small_calls);
  uint32_t n = static_cast<uint32_t>(small_calls);
  if (frame % 4 == 3) {
    meshUpload(s, 64, static_cast<float>(frame) * 0.1f);
    n += 2;
  }
  if (frame % 8 == 7) {
    textureUpload(s, rng, 128, 128);
    n += 1;
  }
  if (count) *count = n;
  return s.bytes;
}

}  // namespace glcave::synthetic
