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
#include <utility>
#include <vector>

namespace glcave::noglp {

// What a range's bytes are.
enum class FilterKind : uint8_t {
  // Rows of row_bytes bytes, each row_bytes / bpp pixels of bpp bytes (8-bit channels) and
  // row_bytes % bpp bytes of padding: PNG's Paeth predictor on each channel, then the channels
  // stored as planes (all first bytes, all second bytes, ...), then every row's padding.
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
  uint32_t row_bytes = 0;  // >= bpp: the row pitch (a row's pixels and its padding)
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
// each of a known kind, with valid bpp, row_bytes >= bpp, length a multiple of row_bytes,
// ascending, not overlapping and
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
// them), as recorded (docs/gl-stream.md): u32 parameters, then the pointer's u32 tag (the byte
// count) and the pixels. 0: not looked for.
struct ImageUploadIds {
  uint16_t tex_image_2d = 0;          // width at body offset 12, format at 24, tag at 32
  uint16_t tex_sub_image_2d = 0;      // width at 16, format at 24, tag at 32
  uint16_t texture_sub_image_2d = 0;  // as glTexSubImage2D
  uint16_t tex_image_3d = 0;      // width at 12 (height, depth after it), format at 28, tag at 36
  uint16_t tex_sub_image_3d = 0;  // width at 20, format at 32, tag at 40
  uint16_t texture_sub_image_3d = 0;  // as glTexSubImage3D
  uint16_t pixel_store_i = 0;         // glPixelStorei: u32 pname, i32 param
  uint16_t pixel_store_f = 0;         // glPixelStoref: u32 pname, f32 param
  uint16_t make_current = 0;          // u32 context id: the unpack state is per context
};

// Picks the image uploads of a stream's batches, given in stream order (all of them, also
// those that are not filtered, so it follows records across batch cuts and the unpack state).
// For each upload of 8-bit channels (GL_UNSIGNED_BYTE; RED, ALPHA, LUMINANCE,
// LUMINANCE_ALPHA, RG, RGB, BGR, RGBA, BGRA) from client memory it finds the row pitch: that
// of the unpack state the stream set (glPixelStore: alignment, row length, image height, skip
// pixels/rows/images) when the byte count agrees with it, else the one pitch the byte count
// gives without skips. It adds one range for the whole rows of the pixels (the bytes from the
// pointer: skipped rows and pixels included, the last, shorter row not) that lie in the batch,
// at least kMinFilterBytes; 3D and array images are rows too (image after image, image height
// apart). What it adds is only ever a choice of what to filter: any range is reversible.
//
// check_gain: before it adds a range, the planner filters a sample of its rows (about 64 KiB
// from its middle) and compresses the sample plain and filtered with lz4; it drops the range
// when the filtered sample is larger (flat images with sparse detail, where the residuals
// break up runs that LZ finds). rejected() counts the dropped ranges.
class ImageFilterPlanner {
 public:
  explicit ImageFilterPlanner(const ImageUploadIds& ids, bool check_gain = false)
      : ids_(ids), check_gain_(check_gain) {}
  void plan(std::span<const uint8_t> raw, std::vector<FilterRange>& out);
  uint64_t rejected() const { return rejected_; }

  struct Unpack {
    int64_t alignment = 4, row_length = 0, image_height = 0;
    int64_t skip_pixels = 0, skip_rows = 0, skip_images = 0;
  };

 private:
  struct Block {  // the pixels of an upload, in stream positions
    uint64_t start = 0, rows_end = 0;
    uint32_t pitch = 0;
    uint8_t bpp = 0;
  };
  bool record(const uint8_t* head, uint64_t at, uint32_t len);
  void emit(const Block& b, std::span<const uint8_t> raw, uint64_t base,
            std::vector<FilterRange>& out);
  bool gains(const FilterRange& r, std::span<const uint8_t> raw);
  Unpack& unpack();

  ImageUploadIds ids_;
  bool check_gain_ = false;
  uint64_t rejected_ = 0;
  std::vector<uint8_t> sample_, plain_, packed_, scratch_;
  uint64_t pos_ = 0;           // stream bytes before this batch
  uint64_t next_record_ = 0;   // stream position of the next record's header
  std::vector<uint8_t> head_;  // the start of that record, when a batch ended inside its head
  bool have_block_ = false;
  Block block_;
  uint32_t context_ = 0;
  std::vector<std::pair<uint32_t, Unpack>> unpack_;  // per context
};

// One batch on its own (it starts at a record; the default unpack state).
void planImageFilters(std::span<const uint8_t> raw, const ImageUploadIds& ids,
                      std::vector<FilterRange>& out);

}  // namespace glcave::noglp
