// Size helpers of the GL model: how many elements or bytes a GL pointer parameter covers.
// semantics.txt names these in its size rules; the generated encoder (shim) and decoder
// (slave) both call them, so both ends compute the same sizes. Plain integers only: this
// header includes no GL header and works beside any of them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace glcave::gl {

inline constexpr uint32_t kArrayBufferBinding = 0x8894;         // GL_ARRAY_BUFFER_BINDING
inline constexpr uint32_t kDrawIndirectBufferBinding = 0x8F43;  // GL_DRAW_INDIRECT_BUFFER_BINDING
inline constexpr uint32_t kElementArrayBufferBinding = 0x8895;  // GL_ELEMENT_ARRAY_BUFFER_BINDING
inline constexpr uint32_t kPixelUnpackBufferBinding = 0x88EF;   // GL_PIXEL_UNPACK_BUFFER_BINDING
inline constexpr uint32_t kUnpackSwapBytes = 0x0CF0, kUnpackLsbFirst = 0x0CF1,
                          kUnpackRowLength = 0x0CF2, kUnpackSkipRows = 0x0CF3,
                          kUnpackSkipPixels = 0x0CF4, kUnpackAlignment = 0x0CF5,
                          kUnpackImageHeight = 0x806E, kUnpackSkipImages = 0x806D;

// A count as size_t; negative counts (a GL error on the master) give 0.
template <class T>
constexpr size_t nonNegative(T v) {
  if constexpr (std::is_signed_v<T>) {
    return v < 0 ? 0 : static_cast<size_t>(v);
  } else {
    return static_cast<size_t>(v);
  }
}

// Bytes of one element of a GL data type enum (GL_UNSIGNED_BYTE ... GL_DOUBLE, GL_2_BYTES ..
// GL_4_BYTES, GL_HALF_FLOAT, GL_FIXED); 0 for others.
constexpr size_t typeBytes(uint32_t type) {
  switch (type) {
    case 0x1400:
    case 0x1401:
      return 1;  // BYTE, UNSIGNED_BYTE
    case 0x1402:
    case 0x1403:
    case 0x140B:
      return 2;  // SHORT, UNSIGNED_SHORT, HALF_FLOAT
    case 0x1404:
    case 0x1405:
    case 0x1406:
    case 0x140C:
      return 4;  // INT, UINT, FLOAT, FIXED
    case 0x1407:
      return 2;  // 2_BYTES
    case 0x1408:
      return 3;  // 3_BYTES
    case 0x1409:
      return 4;  // 4_BYTES
    case 0x140A:
      return 8;  // DOUBLE
    default:
      return 0;
  }
}

constexpr size_t callListsBytes(int64_t n, uint32_t type) {
  return nonNegative(n) * typeBytes(type);
}

// glLight*v: GL_AMBIENT, DIFFUSE, SPECULAR, POSITION 4; SPOT_DIRECTION 3; the rest 1.
constexpr size_t lightParamCount(uint32_t pname) {
  switch (pname) {
    case 0x1200:
    case 0x1201:
    case 0x1202:
    case 0x1203:
      return 4;
    case 0x1204:
      return 3;
    default:
      return 1;
  }
}
// glLightModel*v: GL_LIGHT_MODEL_AMBIENT 4, others 1.
constexpr size_t lightModelParamCount(uint32_t pname) {
  return pname == 0x0B53 ? 4 : 1;
}
// glMaterial*v: AMBIENT, DIFFUSE, SPECULAR, EMISSION, AMBIENT_AND_DIFFUSE 4; COLOR_INDEXES 3;
// SHININESS 1.
constexpr size_t materialParamCount(uint32_t pname) {
  switch (pname) {
    case 0x1200:
    case 0x1201:
    case 0x1202:
    case 0x1600:
    case 0x1602:
      return 4;
    case 0x1603:
      return 3;
    default:
      return 1;
  }
}
// glFog*v: GL_FOG_COLOR 4, others 1.
constexpr size_t fogParamCount(uint32_t pname) {
  return pname == 0x0B66 ? 4 : 1;
}
// glTexParameter*v / glSamplerParameter*v: BORDER_COLOR 4, SWIZZLE_RGBA 4, others 1.
constexpr size_t texParamCount(uint32_t pname) {
  return (pname == 0x1004 || pname == 0x8E46) ? 4 : 1;
}
// glTexEnv*v: GL_TEXTURE_ENV_COLOR 4, others 1.
constexpr size_t texEnvParamCount(uint32_t pname) {
  return pname == 0x2201 ? 4 : 1;
}
// glTexGen*v: OBJECT_PLANE, EYE_PLANE 4, TEXTURE_GEN_MODE 1.
constexpr size_t texGenParamCount(uint32_t pname) {
  return (pname == 0x2501 || pname == 0x2502) ? 4 : 1;
}
// glPointParameter*v: GL_POINT_DISTANCE_ATTENUATION 3, others 1.
constexpr size_t pointParamCount(uint32_t pname) {
  return pname == 0x8129 ? 3 : 1;
}
// glClearBuffer*v: GL_COLOR 4, GL_DEPTH / GL_STENCIL 1.
constexpr size_t clearBufferCount(uint32_t buffer) {
  return buffer == 0x1800 ? 4 : 1;
}

// Bytes of one pixel for (format, type): packed types are one whole pixel.
constexpr size_t pixelSize(uint32_t format, uint32_t type) {
  switch (type) {
    case 0x8032:
    case 0x8362:
      return 1;  // 3_3_2, 2_3_3_REV
    case 0x8363:
    case 0x8364:
    case 0x8033:
    case 0x8365:
    case 0x8034:
    case 0x8366:
      return 2;  // 5_6_5(_REV), 4_4_4_4(_REV), 5_5_5_1, 1_5_5_5_REV
    case 0x8035:
    case 0x8367:
    case 0x8036:
    case 0x8368:
    case 0x84FA:
    case 0x8C3B:
    case 0x8C3E:
      return 4;  // 8_8_8_8(_REV), 10_10_10_2, 2_10_10_10_REV, 24_8, 10F_11F_11F_REV, 5_9_9_9_REV
    case 0x8DAD:
      return 8;  // FLOAT_32_UNSIGNED_INT_24_8_REV
    default:
      break;
  }
  // RGB_INTEGER 0x8D98, RGBA_INTEGER 0x8D99, BGR_INTEGER 0x8D9A, BGRA_INTEGER 0x8D9B,
  // RED_INTEGER 0x8D94 .. BLUE_INTEGER 0x8D96, ALPHA_INTEGER 0x8D97
  size_t comps = 0;
  switch (format) {
    case 0x1901:
    case 0x1902:
    case 0x1903:
    case 0x1904:
    case 0x1905:
    case 0x1906:
    case 0x1909:
    case 0x1900:
    case 0x8D94:
    case 0x8D95:
    case 0x8D96:
    case 0x8D97:
      comps = 1;
      break;
    case 0x8227:
    case 0x8228:
    case 0x190A:
    case 0x84F9:
      comps = 2;
      break;
    case 0x1907:
    case 0x80E0:
    case 0x8D98:
    case 0x8D9A:
      comps = 3;
      break;
    case 0x1908:
    case 0x80E1:
    case 0x8D99:
    case 0x8D9B:
      comps = 4;
      break;
    default:
      comps = 0;
  }
  return comps * typeBytes(type);
}

// Element size that decides row padding: the component size, or the packed pixel size.
constexpr size_t elementSize(uint32_t format, uint32_t type) {
  size_t t = typeBytes(type);
  return t ? t : pixelSize(format, type);
}

struct UnpackState {
  int64_t alignment = 4, row_length = 0, image_height = 0;
  int64_t skip_pixels = 0, skip_rows = 0, skip_images = 0;
};

// Bytes from the pointer to one past the last byte GL reads for a width x height x depth
// image under `s` (glTexImage*, glTexSubImage*, glDrawPixels), per the GL spec's unpacking
// rules (§8.4.4): rows padded to the alignment unless the element size is at least the
// alignment; skip_images only for 3D images (three_d). 0 when any extent is 0 or the format/type is
// unknown (GL_BITMAP is not handled).
constexpr size_t unpackedBytes(const UnpackState& s, uint32_t format, uint32_t type, int64_t w,
                               int64_t h, int64_t d, bool three_d) {
  if (w <= 0 || h <= 0 || d <= 0) return 0;
  const size_t px = pixelSize(format, type);
  if (px == 0) return 0;
  const size_t elem = elementSize(format, type);
  const size_t align = s.alignment > 0 ? static_cast<size_t>(s.alignment) : 1;
  const size_t row_px = nonNegative(s.row_length > 0 ? s.row_length : w);
  size_t stride = row_px * px;
  if (elem < align) stride = (stride + align - 1) / align * align;
  const size_t rows = nonNegative(s.image_height > 0 ? s.image_height : h);
  const size_t image = stride * rows;
  const size_t skip_images = three_d ? nonNegative(s.skip_images) : 0;
  return (skip_images + nonNegative(d) - 1) * image +
         (nonNegative(s.skip_rows) + nonNegative(h) - 1) * stride +
         (nonNegative(s.skip_pixels) + nonNegative(w)) * px;
}

}  // namespace glcave::gl
