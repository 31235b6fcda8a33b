#include "protocol/codec_filter.h"

#include <cstdlib>
#include <cstring>
#include <utility>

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
    if (r.row_bytes == 0 || r.row_bytes % r.bpp != 0)
      return bad(i, "row_bytes " + std::to_string(r.row_bytes) +
                        " is not a non-zero multiple of bpp " + std::to_string(r.bpp));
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

template <size_t BPP, bool GREEN>
void forward(const FilterRange& r, const uint8_t* src, uint8_t* dst, std::vector<uint8_t>& buf) {
  const size_t row = r.row_bytes, rows = r.length / row, row_pix = row / BPP;
  const size_t npix = r.length / BPP;
  buf.resize(2 * row);
  uint8_t* prev = buf.data();
  uint8_t* cur = buf.data() + row;
  for (size_t y = 0; y < rows; ++y) {
    toPredictorSpace<BPP, GREEN>(src + y * row, row, cur);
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

template <size_t BPP, bool GREEN>
void inverse(const FilterRange& r, const uint8_t* data, uint8_t* s, std::vector<uint8_t>&) {
  const size_t row = r.row_bytes, rows = r.length / row, row_pix = row / BPP;
  const size_t npix = r.length / BPP;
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
  }
  if constexpr (GREEN) {
    for (size_t i = 0; i < r.length; i += BPP) {
      s[i] = static_cast<uint8_t>(s[i] + s[i + 1]);
      s[i + 2] = static_cast<uint8_t>(s[i + 2] + s[i + 1]);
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

void planImageFilters(std::span<const uint8_t> raw, const ImageUploadIds& ids,
                      std::vector<FilterRange>& out) {
  constexpr size_t kRecordHeader = 8, kPixelsAt = 36;
  size_t pos = 0;
  while (pos + kRecordHeader <= raw.size() && out.size() < kMaxFilterRanges) {
    const uint8_t* h = raw.data() + pos;
    const uint16_t id = static_cast<uint16_t>(h[0] | h[1] << 8);
    const uint32_t len = le32(h + 4);
    if (len > raw.size() - pos - kRecordHeader) return;  // runs past the batch
    const uint8_t* body = h + kRecordHeader;
    size_t width_at = 0;
    if (id != 0 && id == ids.tex_image_2d) width_at = 12;
    if (id != 0 && (id == ids.tex_sub_image_2d || id == ids.texture_sub_image_2d)) width_at = 16;
    if (width_at && len >= kPixelsAt + kMinFilterBytes) {
      const uint64_t w = le32(body + width_at), rows = le32(body + width_at + 4);
      const uint32_t format = le32(body + 24), type = le32(body + 28), n = le32(body + 32);
      const uint8_t bpp = type == 0x1401 ? bytesPerPixel(format) : 0;  // GL_UNSIGNED_BYTE
      if (bpp && n == len - kPixelsAt && w > 0 && w * bpp <= 0xFFFFFFFFu && w * bpp * rows == n &&
          pos + kRecordHeader + kPixelsAt <= 0xFFFFFFFFu - n) {
        FilterRange r;
        r.offset = static_cast<uint32_t>(pos + kRecordHeader + kPixelsAt);
        r.length = n;
        r.kind = bpp >= 3 ? FilterKind::kImageGreen : FilterKind::kImage;
        r.bpp = bpp;
        r.row_bytes = static_cast<uint32_t>(w * bpp);
        out.push_back(r);
      }
    }
    pos += kRecordHeader + len;
  }
}

}  // namespace glcave::noglp
