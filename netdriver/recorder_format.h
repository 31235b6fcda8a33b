// Constants of the GL command stream shared by the shim (encoder) and the slave (decoder).
// The format: docs/gl-stream.md. A record is u16 id | u16 flags | u32 body length | body.
#pragma once

#include <cstddef>
#include <cstdint>

namespace glcave::nd {

inline constexpr size_t kRecordHeaderSize = 8;
// Special records (ids above every GL command id): docs/gl-stream.md.
inline constexpr uint16_t kRecContextCreate = 0xFF01;   // u32 ctx, u32 share ctx (0: none)
inline constexpr uint16_t kRecMakeCurrent = 0xFF02;     // u32 ctx (0: none)
inline constexpr uint16_t kRecContextDestroy = 0xFF03;  // u32 ctx
inline constexpr uint16_t kRecDrawableSize = 0xFF04;    // u32 width, u32 height
// u32 array, u32 size, u32 type, u8 normalized, u8 integer, u16 0, u32 stride, u64 offset,
// pointer (the bytes the draw reads, from `offset` on): a client-memory vertex array.
inline constexpr uint16_t kRecClientArray = 0xFF05;
// u32 buffer (master name), u64 offset, pointer (bytes): what a program wrote into a mapping.
inline constexpr uint16_t kRecBufferWrite = 0xFF06;
// u32 program (master name), u32 location (the master's), pointer (the NUL-terminated name).
inline constexpr uint16_t kRecUniformLocation = 0xFF07;
// 16 f32 view (world -> the program's eye), 16 f32 projection (eye -> clip), column-major:
// the program's camera, told by glcaveCameraMatrices (docs/gl-stream.md).
inline constexpr uint16_t kRecCamera = 0xFF08;
inline constexpr uint16_t kRecLast = kRecCamera;
// ClientArray `array`: a generic attribute index below kArrayFixed, or kArrayFixed | kind << 8
// | texture unit for a fixed-function array (kind: kFixed*).
inline constexpr uint32_t kArrayFixed = 0x10000;
inline constexpr uint32_t kFixedVertex = 0, kFixedNormal = 1, kFixedColor = 2, kFixedTexCoord = 3,
                          kFixedSecondaryColor = 4, kFixedFogCoord = 5;
inline constexpr uint32_t kPtrNull = 0xFFFFFFFFu;      // pointer tag: null
inline constexpr uint32_t kPtrOffset = 0xFFFFFFFEu;    // pointer tag: u64 buffer offset follows
inline constexpr uint32_t kPtrMaxBytes = 0xFFFFFFF0u;  // larger byte counts are not encodable
// glMultiDrawElements' index pointers: pointer bytes starting with a u32 form, then
// drawcount u64 offsets into the bound element buffer, or each draw's client indices.
inline constexpr uint32_t kMultiIndicesOffsets = 0, kMultiIndicesClient = 1;

// ContextCreate header flags: bits 0-3 the GLES major version of the context (0: desktop
// GL, as every GLX context; 1-3: an EGL context of EGL_OPENGL_ES_API). docs/gl-stream.md.
inline constexpr uint16_t kCtxFlagGlesMask = 0x000F;

}  // namespace glcave::nd
