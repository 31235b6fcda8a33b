#include "protocol/codec_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "protocol/codec.h"

namespace glcave::noglp {
namespace {

uint32_t le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

// Bytes per pixel of an 8-bit-channel format, 0 for anything else.
uint8_t bytesPerPixel(uint32_t format) {
  switch (format) {
    case 0x1903:  // GL_RED
    case 0x1906:  // GL_ALPHA
    case 0x1909:  // GL_LUMINANCE
      return 1;
    case 0x190A:  // GL_LUMINANCE_ALPHA
    case 0x8227:  // GL_RG
      return 2;
    case 0x1907:  // GL_RGB
    case 0x80E0:  // GL_BGR
      return 3;
    case 0x1908:  // GL_RGBA
    case 0x80E1:  // GL_BGRA
      return 4;
    default:
      return 0;
  }
}

}  // namespace

const char* filterKindName(uint8_t kind) {
  switch (static_cast<FilterKind>(kind)) {
    case FilterKind::kImage:
      return "image";
    case FilterKind::kImageGreen:
      return "image-green";
  }
  return "unknown";
}

bool checkFilterRanges(std::span<const FilterRange> ranges, uint64_t raw_length,
                       std::string* error) {
  auto bad = [&](size_t i, const std::string& what) {
    if (error) *error = "filter range " + std::to_string(i) + ": " + what;
    return false;
  };
  if (ranges.empty() || ranges.size() > kMaxFilterRanges) {
    if (error)
      *error = "filter range count " + std::to_string(ranges.size()) + " is not 1.." +
               std::to_string(kMaxFilterRanges);
    return false;
  }
  uint64_t end_of_last = 0;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const FilterRange& r = ranges[i];
    const auto kind = static_cast<uint8_t>(r.kind);
    if (r.kind != FilterKind::kImage && r.kind != FilterKind::kImageGreen)
      return bad(i, "unknown kind " + std::to_string(kind));
    if (r.kind == FilterKind::kImageGreen ? (r.bpp != 3 && r.bpp != 4) : (r.bpp < 1 || r.bpp > 8))
      return bad(i, std::string("bpp ") + std::to_string(r.bpp) + " is not " +
                        (r.kind == FilterKind::kImageGreen ? "3 or 4" : "1..8") + " for " +
                        filterKindName(kind));
    if (r.row_bytes < r.bpp)
      return bad(i, "row_bytes " + std::to_string(r.row_bytes) + " is less than bpp " +
                        std::to_string(r.bpp));
    if (r.length == 0 || r.length % r.row_bytes != 0)
      return bad(i, "length " + std::to_string(r.length) +
                        " is not a non-zero multiple of row_bytes " + std::to_string(r.row_bytes));
    if (r.offset < end_of_last)
      return bad(i, "offset " + std::to_string(r.offset) +
                        " overlaps or precedes the range before it (ends at " +
                        std::to_string(end_of_last) + ")");
    end_of_last = uint64_t{r.offset} + r.length;
    if (end_of_last > raw_length)
      return bad(i, "bytes " + std::to_string(r.offset) + ".." + std::to_string(end_of_last) +
                        " pass the batch's raw length " + std::to_string(raw_length));
  }
  return true;
}

namespace {

// PNG's Paeth predictor (p = a + b - c, the nearest of a, b, c), without branches.
inline int paethPredict(int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  const int ab = pa <= pb ? a : b;
  const int pab = pa <= pb ? pa : pb;
  return pab <= pc ? ab : c;
}

// Row y of the image in the predictor's space (green subtracted when GREEN) into out.
template <size_t BPP, bool GREEN>
inline void toPredictorSpace(const uint8_t* row, size_t n, uint8_t* out) {
  if constexpr (!GREEN) {
    std::memcpy(out, row, n);
  } else {
    for (size_t x = 0; x < n; x += BPP) {
      out[x] = static_cast<uint8_t>(row[x] - row[x + 1]);
      out[x + 1] = row[x + 1];
      out[x + 2] = static_cast<uint8_t>(row[x + 2] - row[x + 1]);
      if constexpr (BPP == 4) out[x + 3] = row[x + 3];
    }
  }
}

// The range's output: the planes (rows x row_pix bytes each), then each row's padding bytes
// (row_bytes % BPP of them) in row order. Without padding this is the transform of the format
// before padded rows were allowed, byte for byte.
template <size_t BPP, bool GREEN>
void forward(const FilterRange& r, const uint8_t* src, uint8_t* dst, std::vector<uint8_t>& buf) {
  const size_t row = r.row_bytes, rows = r.length / row, row_pix = row / BPP;
  const size_t used = row_pix * BPP, pad = row - used;
  const size_t npix = rows * row_pix;
  buf.resize(2 * used);
  uint8_t* prev = buf.data();
  uint8_t* cur = buf.data() + used;
  uint8_t* pads = dst + npix * BPP;
  for (size_t y = 0; y < rows; ++y) {
    toPredictorSpace<BPP, GREEN>(src + y * row, used, cur);
    if (pad) std::memcpy(pads + y * pad, src + y * row + used, pad);
    uint8_t* out = dst + y * row_pix;
    for (size_t ch = 0; ch < BPP; ++ch) {
      uint8_t* plane = out + ch * npix;
      if (y == 0) {
        plane[0] = cur[ch];
        for (size_t px = 1; px < row_pix; ++px)
          plane[px] = static_cast<uint8_t>(cur[px * BPP + ch] - cur[(px - 1) * BPP + ch]);
      } else {
        plane[0] = static_cast<uint8_t>(cur[ch] - prev[ch]);
        for (size_t px = 1; px < row_pix; ++px) {
          const size_t x = px * BPP + ch;
          plane[px] =
              static_cast<uint8_t>(cur[x] - paethPredict(cur[x - BPP], prev[x], prev[x - BPP]));
        }
      }
    }
    std::swap(prev, cur);
  }
}

// Into s (range.length bytes): each row's pixels in the predictor's space, then green added
// back row by row, padding copied.
template <size_t BPP, bool GREEN>
void inverse(const FilterRange& r, const uint8_t* data, uint8_t* s, std::vector<uint8_t>&) {
  const size_t row = r.row_bytes, rows = r.length / row, row_pix = row / BPP;
  const size_t used = row_pix * BPP, pad = row - used;
  const size_t npix = rows * row_pix;
  const uint8_t* pads = data + npix * BPP;
  for (size_t y = 0; y < rows; ++y) {
    uint8_t* cur = s + y * row;
    const uint8_t* prev = cur - row;
    const uint8_t* in = data + y * row_pix;
    for (size_t ch = 0; ch < BPP; ++ch) {
      const uint8_t* plane = in + ch * npix;
      if (y == 0) {
        cur[ch] = plane[0];
        for (size_t px = 1; px < row_pix; ++px)
          cur[px * BPP + ch] = static_cast<uint8_t>(plane[px] + cur[(px - 1) * BPP + ch]);
      } else {
        cur[ch] = static_cast<uint8_t>(plane[0] + prev[ch]);
        for (size_t px = 1; px < row_pix; ++px) {
          const size_t x = px * BPP + ch;
          cur[x] =
              static_cast<uint8_t>(plane[px] + paethPredict(cur[x - BPP], prev[x], prev[x - BPP]));
        }
      }
    }
    if (pad) std::memcpy(cur + used, pads + y * pad, pad);
  }
  if constexpr (GREEN) {
    for (size_t y = 0; y < rows; ++y) {
      uint8_t* p = s + y * row;
      for (size_t i = 0; i < used; i += BPP) {
        p[i] = static_cast<uint8_t>(p[i] + p[i + 1]);
        p[i + 2] = static_cast<uint8_t>(p[i + 2] + p[i + 1]);
      }
    }
  }
}

template <bool Forward>
void dispatch(const FilterRange& r, const uint8_t* in, uint8_t* out, std::vector<uint8_t>& buf) {
  const bool green = r.kind == FilterKind::kImageGreen;
#define GLCAVE_FILTER_CASE(N)                                \
  case N:                                                    \
    if constexpr (Forward) {                                 \
      if constexpr (N == 3 || N == 4) {                      \
        if (green) return forward<N, true>(r, in, out, buf); \
      }                                                      \
      return forward<N, false>(r, in, out, buf);             \
    } else {                                                 \
      if constexpr (N == 3 || N == 4) {                      \
        if (green) return inverse<N, true>(r, in, out, buf); \
      }                                                      \
      return inverse<N, false>(r, in, out, buf);             \
    }
  switch (r.bpp) {
    GLCAVE_FILTER_CASE(1)
    GLCAVE_FILTER_CASE(2)
    GLCAVE_FILTER_CASE(3)
    GLCAVE_FILTER_CASE(4)
    GLCAVE_FILTER_CASE(5)
    GLCAVE_FILTER_CASE(6)
    GLCAVE_FILTER_CASE(7)
    GLCAVE_FILTER_CASE(8)
    default:
      return;  // checkFilterRanges refuses other sizes
  }
#undef GLCAVE_FILTER_CASE
}

}  // namespace

void filterRange(const FilterRange& range, const uint8_t* src, uint8_t* dst,
                 std::vector<uint8_t>& scratch) {
  dispatch<true>(range, src, dst, scratch);
}

void unfilterRange(const FilterRange& range, uint8_t* data, std::vector<uint8_t>& scratch) {
  scratch.resize(range.length);
  std::vector<uint8_t> unused;
  dispatch<false>(range, data, scratch.data(), unused);
  std::memcpy(data, scratch.data(), range.length);
}

namespace {

constexpr uint32_t kUnpackRowLength = 0x0CF2, kUnpackSkipRows = 0x0CF3, kUnpackSkipPixels = 0x0CF4,
                   kUnpackAlignment = 0x0CF5, kUnpackSkipImages = 0x806D,
                   kUnpackImageHeight = 0x806E;
constexpr uint32_t kUnsignedByte = 0x1401;
constexpr size_t kRecordHeader = 8;
constexpr size_t kMaxHead = kRecordHeader + 44;  // glTexSubImage3D: 10 parameters and the tag

uint16_t le16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | p[1] << 8);
}

// Where an upload record keeps its fields (body offsets); tag_at 0: not an upload.
struct UploadLayout {
  size_t width_at = 0, format_at = 0, tag_at = 0;
  bool three_d = false;
};

UploadLayout layoutOf(const ImageUploadIds& ids, uint16_t id) {
  if (id == 0) return {};
  if (id == ids.tex_image_2d) return {12, 24, 32, false};
  if (id == ids.tex_sub_image_2d || id == ids.texture_sub_image_2d) return {16, 24, 32, false};
  if (id == ids.tex_image_3d) return {12, 28, 36, true};
  if (id == ids.tex_sub_image_3d || id == ids.texture_sub_image_3d) return {20, 32, 40, true};
  return {};
}

// a * b + c, false on overflow past 2^64.
bool mulAdd(uint64_t a, uint64_t b, uint64_t c, uint64_t& out) {
  uint64_t m = 0;
  return !__builtin_mul_overflow(a, b, &m) && !__builtin_add_overflow(m, c, &out);
}

// The bytes GL reads from the pointer for w x h x d pixels of bpp bytes under `s` (the GL
// spec's unpacking, as netdriver/gl_sizes.h unpackedBytes for 8-bit elements), and the row
// pitch. False when a value overflows.
bool unpackedSize(const ImageFilterPlanner::Unpack& s, uint64_t w, uint64_t h, uint64_t d,
                  bool three_d, uint64_t bpp, uint64_t& bytes, uint64_t& pitch) {
  auto nn = [](int64_t v) { return v > 0 ? static_cast<uint64_t>(v) : uint64_t{0}; };
  const uint64_t align = s.alignment > 0 ? static_cast<uint64_t>(s.alignment) : 1;
  uint64_t row = 0, rows = s.image_height > 0 ? nn(s.image_height) : h, image = 0, a = 0, b = 0;
  if (!mulAdd(s.row_length > 0 ? nn(s.row_length) : w, bpp, 0, row)) return false;
  if (align > 1) {
    if (row > UINT64_MAX - align) return false;
    row = (row + align - 1) / align * align;
  }
  if (!mulAdd(row, rows, 0, image)) return false;
  const uint64_t skip_images = three_d ? nn(s.skip_images) : 0;
  if (!mulAdd(skip_images + d - 1, image, 0, a) || !mulAdd(nn(s.skip_rows) + h - 1, row, a, b) ||
      !mulAdd(nn(s.skip_pixels) + w, bpp, b, bytes))
    return false;
  pitch = row;
  return true;
}

}  // namespace

ImageFilterPlanner::Unpack& ImageFilterPlanner::unpack() {
  for (auto& [ctx, u] : unpack_)
    if (ctx == context_) return u;
  unpack_.emplace_back(context_, Unpack{});
  return unpack_.back().second;
}

bool ImageFilterPlanner::gains(const FilterRange& r, std::span<const uint8_t> raw) {
  const uint32_t rows = r.length / r.row_bytes;
  const uint32_t take = std::clamp<uint32_t>(65536 / r.row_bytes, 2, rows);
  FilterRange s = r;
  s.offset = r.offset + (rows - take) / 2 * r.row_bytes;
  s.length = take * r.row_bytes;
  const auto src = raw.subspan(s.offset, s.length);
  sample_.resize(s.length);
  filterRange(s, src.data(), sample_.data(), scratch_);
  plain_.clear();
  packed_.clear();
  compress(CodecSpec{Codec::kLz4, 0}, src, plain_);
  compress(CodecSpec{Codec::kLz4, 0}, sample_, packed_);
  return packed_.size() <= plain_.size();
}

void ImageFilterPlanner::emit(const Block& b, std::span<const uint8_t> raw, uint64_t base,
                              std::vector<FilterRange>& out) {
  if (out.size() >= kMaxFilterRanges) return;
  const uint64_t end = base + raw.size();
  const uint64_t lo = std::max(b.start, base), hi = std::min(b.rows_end, end);
  if (hi <= lo) return;
  // The first row that starts in this batch, and the whole rows from it.
  const uint64_t first = b.start + (lo - b.start + b.pitch - 1) / b.pitch * b.pitch;
  if (first >= hi) return;
  uint64_t rows = (hi - first) / b.pitch;
  rows = std::min<uint64_t>(rows, 0xFFFFFFFFu / b.pitch);
  const uint64_t length = rows * b.pitch;
  if (length < kMinFilterBytes) return;
  FilterRange r;
  r.offset = static_cast<uint32_t>(first - base);
  r.length = static_cast<uint32_t>(length);
  r.kind = b.bpp >= 3 ? FilterKind::kImageGreen : FilterKind::kImage;
  r.bpp = b.bpp;
  r.row_bytes = b.pitch;
  if (check_gain_ && !gains(r, raw)) {
    ++rejected_;
    return;
  }
  out.push_back(r);
}

// A record whose head (header, parameters and tag, as far as the record has them) is at
// `head`: follows the unpack state and the context; true when it starts a block (an upload).
bool ImageFilterPlanner::record(const uint8_t* head, uint64_t at, uint32_t len) {
  const uint16_t id = le16(head);
  const uint8_t* body = head + kRecordHeader;
  if (id != 0 && (id == ids_.pixel_store_i || id == ids_.pixel_store_f) && len >= 8) {
    const uint32_t pname = le32(body), bits = le32(body + 4);
    int64_t v = static_cast<int32_t>(bits);
    if (id == ids_.pixel_store_f) {
      float f = 0;
      std::memcpy(&f, &bits, 4);
      if (!(f > -2147483648.0f && f < 2147483648.0f)) return false;  // not a number GL takes
      v = static_cast<int64_t>(std::lround(f));
    }
    Unpack& u = unpack();
    switch (pname) {
      case kUnpackAlignment:
        if (v == 1 || v == 2 || v == 4 || v == 8) u.alignment = v;
        break;
      case kUnpackRowLength:
        if (v >= 0) u.row_length = v;
        break;
      case kUnpackImageHeight:
        if (v >= 0) u.image_height = v;
        break;
      case kUnpackSkipPixels:
        if (v >= 0) u.skip_pixels = v;
        break;
      case kUnpackSkipRows:
        if (v >= 0) u.skip_rows = v;
        break;
      case kUnpackSkipImages:
        if (v >= 0) u.skip_images = v;
        break;
      default:
        break;
    }
    return false;
  }
  if (id != 0 && id == ids_.make_current && len >= 4) {
    context_ = le32(body);
    return false;
  }
  const UploadLayout l = layoutOf(ids_, id);
  if (!l.tag_at || len < l.tag_at + 4) return false;
  const uint64_t n = le32(body + l.tag_at);  // > 0xFFFFFFF0: null or a buffer offset
  if (n != len - l.tag_at - 4 || n < kMinFilterBytes) return false;
  const uint32_t format = le32(body + l.format_at), type = le32(body + l.format_at + 4);
  const uint8_t bpp = type == kUnsignedByte ? bytesPerPixel(format) : 0;
  const uint64_t w = le32(body + l.width_at), h = le32(body + l.width_at + 4),
                 d = l.three_d ? le32(body + l.width_at + 8) : 1;
  if (!bpp || w == 0 || h == 0 || d == 0 || w * bpp > n) return false;
  // The pitch of the stream's unpack state if the byte count agrees with it, else the one
  // the byte count gives with no skips and images height rows apart.
  uint64_t bytes = 0, pitch = 0;
  if (!unpackedSize(unpack(), w, h, d, l.three_d, bpp, bytes, pitch) || bytes != n) {
    uint64_t rows = 0;
    if (!mulAdd(h, d, 0, rows)) return false;
    if (rows == 1) {
      pitch = n;
    } else {
      const uint64_t rest = n - w * bpp;
      pitch = rest % (rows - 1) == 0 ? rest / (rows - 1) : 0;
      if (pitch < w * bpp) return false;
    }
  }
  if (pitch < bpp || pitch > 0xFFFFFFFFu) return false;
  block_.start = at + kRecordHeader + l.tag_at + 4;
  block_.rows_end = block_.start + n / pitch * pitch;
  block_.pitch = static_cast<uint32_t>(pitch);
  block_.bpp = bpp;
  have_block_ = true;
  return true;
}

void ImageFilterPlanner::plan(std::span<const uint8_t> raw, std::vector<FilterRange>& out) {
  const uint64_t base = pos_, end = pos_ + raw.size();
  pos_ = end;
  // The pixels of an upload that began in an earlier batch.
  if (have_block_) {
    emit(block_, raw, base, out);
    if (block_.rows_end <= end) have_block_ = false;
  }
  uint8_t head[kMaxHead];
  while (next_record_ < end) {
    const uint64_t at = next_record_;
    // The head: what an earlier batch left of it (at < base), then this batch's bytes.
    const size_t prefix = at < base ? head_.size() : 0;
    const size_t from = static_cast<size_t>(at < base ? 0 : at - base);
    if (prefix) std::memcpy(head, head_.data(), prefix);
    size_t have = prefix;
    auto fill = [&](size_t need) {
      const size_t upto = std::min(need, prefix + (raw.size() - from));
      if (upto > have) {
        std::memcpy(head + have, raw.data() + from + (have - prefix), upto - have);
        have = upto;
      }
      return have >= need;
    };
    bool whole = fill(kRecordHeader);
    uint32_t len = 0;
    if (whole) {
      len = le32(head + 4);
      const UploadLayout l = layoutOf(ids_, le16(head));
      size_t need = kRecordHeader;
      if (l.tag_at && len >= l.tag_at + 4) need += l.tag_at + 4;
      const uint16_t id = le16(head);
      if (id != 0 && (id == ids_.pixel_store_i || id == ids_.pixel_store_f) && len >= 8) need += 8;
      if (id != 0 && id == ids_.make_current && len >= 4) need += 4;
      whole = fill(need);
    }
    if (!whole) {  // the batch ends inside the head: keep it for the next batch
      head_.assign(head, head + have);
      return;
    }
    head_.clear();
    const bool upload = record(head, at, len);
    next_record_ = at + kRecordHeader + len;
    if (upload) {
      emit(block_, raw, base, out);
      if (block_.rows_end <= end) have_block_ = false;
    }
  }
}

void planImageFilters(std::span<const uint8_t> raw, const ImageUploadIds& ids,
                      std::vector<FilterRange>& out) {
  ImageFilterPlanner(ids).plan(raw, out);
}

}  // namespace glcave::noglp
