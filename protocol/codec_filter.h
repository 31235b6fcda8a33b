// Pre-filters for bulk payloads inside a CmdBatch (docs/noglp.md "Filtered batches"): a
// reversible, length-preserving transform of byte ranges of the raw command bytes, applied
// by the writer before compression and undone by the reader after decompression, so what the
// replayer sees is the recorded bytes exactly. The ranges travel in the CmdBatch (bit 6 of the
// codec byte); batches without them are the older messages byte for byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace glcave::noglp {

// What a range's bytes are.
enum class FilterKind : uint8_t {
  // Rows of row_bytes bytes of bpp-byte pixels (8-bit channels): PNG's Paeth predictor on
  // each channel, then the channels stored as planes (all first bytes, all second bytes, ...).
  kImage = 1,
  // kImage after subtracting the middle channel (green of RGB/BGR(A)) from the first and the
  // third of each pixel, as WebP lossless does. bpp 3 or 4.
  kImageGreen = 2,
};

struct FilterRange {
  uint32_t offset = 0;  // into the batch's raw bytes
  uint32_t length = 0;  // a multiple of row_bytes, > 0
  FilterKind kind = FilterKind::kImage;
  uint8_t bpp = 0;         // bytes per pixel, 1..8 (kImageGreen: 3 or 4)
  uint32_t row_bytes = 0;  // a multiple of bpp, > 0
  friend bool operator==(const FilterRange&, const FilterRange&) = default;
};

// A filtered CmdBatch carries 1..kMaxFilterRanges ranges of kFilterRangeBytes each.
inline constexpr size_t kMaxFilterRanges = 64;
inline constexpr size_t kFilterRangeBytes = 14;
// The writer filters no range shorter than this (not worth the table entry).
inline constexpr size_t kMinFilterBytes = 4096;

// "image", "image-green", or "unknown".
const char* filterKindName(uint8_t kind);

// True if `ranges` are valid for a batch of raw_length bytes: 1..kMaxFilterRanges of them,
// each of a known kind, with valid bpp / row_bytes / length, ascending, not overlapping and
// inside raw_length. Otherwise false and *error (if given) names the range and the field.
bool checkFilterRanges(std::span<const FilterRange> ranges, uint64_t raw_length,
                       std::string* error);

// Forward transform of one (checked) range: src and dst are range.length bytes, distinct;
// `scratch` is reused between calls (two rows).
void filterRange(const FilterRange& range, const uint8_t* src, uint8_t* dst,
                 std::vector<uint8_t>& scratch);
// Inverse, in place on `data` (range.length bytes); `scratch` is reused between calls.
void unfilterRange(const FilterRange& range, uint8_t* data, std::vector<uint8_t>& scratch);

// GL command ids the planner looks for (from the generated model; protocol/ does not know
// them). Each is a 2D image upload whose body is 8 u32 parameters (width at body offset
// `width_at`, height at width_at + 4, format at 24, type at 28), then the pointer tag and the
// pixels at 36 (docs/gl-stream.md): glTexImage2D, glTexSubImage2D, glTextureSubImage2D.
struct ImageUploadIds {
  uint16_t tex_image_2d = 0;          // width at body offset 12
  uint16_t tex_sub_image_2d = 0;      // width at 16
  uint16_t texture_sub_image_2d = 0;  // width at 16
};

// Walks the records (u16 id, u16 flags, u32 length, body) of `raw` from its start and adds a
// range for each image upload of 8-bit channels (GL_UNSIGNED_BYTE; RED, ALPHA, LUMINANCE,
// LUMINANCE_ALPHA, RG, RGB, BGR, RGBA, BGRA) of at least kMinFilterBytes whose pixels are
// exactly height rows of width x bpp bytes. Stops at the first record that does not fit (a
// batch may start or end inside a record): what it adds is only ever a choice of what to
// filter, any range of the bytes is reversible.
void planImageFilters(std::span<const uint8_t> raw, const ImageUploadIds& ids,
                      std::vector<FilterRange>& out);

}  // namespace glcave::noglp
