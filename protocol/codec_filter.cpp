#include "protocol/codec_filter.h"

#include <cstdlib>
#include <cstring>

namespace glcave::noglp {
namespace {

inline uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<uint8_t>(a);
  return static_cast<uint8_t>(pb <= pc ? b : c);
}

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

void filterRange(const FilterRange& range, const uint8_t* src, uint8_t* dst) {
  const size_t bpp = range.bpp, row = range.row_bytes, rows = range.length / row;
  const size_t npix = range.length / bpp, row_pix = row / bpp;
  const uint8_t* img = src;
  thread_local std::vector<uint8_t> green;
  if (range.kind == FilterKind::kImageGreen) {
    green.assign(src, src + range.length);
    for (size_t i = 0; i + bpp <= green.size(); i += bpp) {
      green[i] = static_cast<uint8_t>(green[i] - green[i + 1]);
      green[i + 2] = static_cast<uint8_t>(green[i + 2] - green[i + 1]);
    }
    img = green.data();
  }
  for (size_t y = 0; y < rows; ++y) {
    const uint8_t* cur = img + y * row;
    const uint8_t* up = y ? cur - row : nullptr;
    const size_t k0 = y * row_pix;
    for (size_t px = 0, x = 0; px < row_pix; ++px) {
      for (size_t ch = 0; ch < bpp; ++ch, ++x) {
        const int a = px ? cur[x - bpp] : 0;
        const int b = up ? up[x] : 0;
        const int c = up && px ? up[x - bpp] : 0;
        dst[ch * npix + k0 + px] = static_cast<uint8_t>(cur[x] - paeth(a, b, c));
      }
    }
  }
}

void unfilterRange(const FilterRange& range, uint8_t* data, std::vector<uint8_t>& scratch) {
  const size_t bpp = range.bpp, row = range.row_bytes, rows = range.length / row;
  const size_t npix = range.length / bpp;
  scratch.resize(range.length);
  uint8_t* s = scratch.data();
  for (size_t c = 0; c < bpp; ++c) {
    const uint8_t* plane = data + c * npix;
    for (size_t k = 0; k < npix; ++k) s[k * bpp + c] = plane[k];
  }
  for (size_t y = 0; y < rows; ++y) {
    uint8_t* cur = s + y * row;
    const uint8_t* up = y ? cur - row : nullptr;
    for (size_t x = 0; x < row; ++x) {
      const int a = x >= bpp ? cur[x - bpp] : 0;
      const int b = up ? up[x] : 0;
      const int c = up && x >= bpp ? up[x - bpp] : 0;
      cur[x] = static_cast<uint8_t>(cur[x] + paeth(a, b, c));
    }
  }
  if (range.kind == FilterKind::kImageGreen) {
    for (size_t i = 0; i + bpp <= range.length; i += bpp) {
      s[i] = static_cast<uint8_t>(s[i] + s[i + 1]);
      s[i + 2] = static_cast<uint8_t>(s[i + 2] + s[i + 1]);
    }
  }
  std::memcpy(data, s, range.length);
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
