#include "protocol/codec_filter.h"

#include <gtest/gtest.h>

#include <random>

#include "protocol/codec.h"

namespace glcave::noglp {
namespace {

using Bytes = std::vector<uint8_t>;

// A smooth image with noise, as photographs are.
Bytes image(size_t w, size_t h, size_t bpp, uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(w * h * bpp);
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x)
      for (size_t c = 0; c < bpp; ++c)
        b[(y * w + x) * bpp + c] = static_cast<uint8_t>(x * 2 + y + c * 50 + rng() % 5);
  return b;
}

TEST(CodecFilter, EveryKindAndPixelSizeRoundTrips) {
  Bytes scratch;
  for (auto kind : {FilterKind::kImage, FilterKind::kImageGreen}) {
    for (uint8_t bpp = 1; bpp <= 8; ++bpp) {
      if (kind == FilterKind::kImageGreen && bpp != 3 && bpp != 4) continue;
      for (size_t w : {1, 2, 37}) {
        SCOPED_TRACE(std::string(filterKindName(static_cast<uint8_t>(kind))) + " bpp " +
                     std::to_string(bpp) + " w " + std::to_string(w));
        const Bytes src = image(w, 5, bpp, bpp);
        const FilterRange r{0, static_cast<uint32_t>(src.size()), kind, bpp,
                            static_cast<uint32_t>(w * bpp)};
        ASSERT_TRUE(checkFilterRanges(std::span(&r, 1), src.size(), nullptr));
        Bytes out(src.size());
        filterRange(r, src.data(), out.data(), scratch);
        EXPECT_NE(out, src);
        unfilterRange(r, out.data(), scratch);
        EXPECT_EQ(out, src);
      }
    }
  }
}

TEST(CodecFilter, FilteredImagesCompressSmaller) {
  const Bytes src = image(256, 128, 3, 1);
  const FilterRange r{0, static_cast<uint32_t>(src.size()), FilterKind::kImageGreen, 3, 256 * 3};
  Bytes filtered(src.size()), scratch;
  filterRange(r, src.data(), filtered.data(), scratch);
  for (const char* name : {"lz4", "zlib:6", "zstd:3"}) {
    Bytes a, b;
    compress(*parseCodecSpec(name, nullptr), src, a);
    compress(*parseCodecSpec(name, nullptr), filtered, b);
    // lz4 has no entropy coder: the residuals' small values gain it least.
    const size_t num = std::string(name) == "lz4" ? 1 : 4, den = std::string(name) == "lz4" ? 1 : 5;
    EXPECT_LT(b.size() * den, a.size() * num) << name << ": " << b.size() << " vs " << a.size();
  }
}

void put(Bytes& b, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// A record: id, flags 0, length, body.
void record(Bytes& out, uint16_t id, const Bytes& body) {
  put(out, id, 2);
  put(out, 0, 2);
  put(out, body.size(), 4);
  out.insert(out.end(), body.begin(), body.end());
}

// glTexImage2D-like body: 8 u32 params (width/height at width_at), the tag, the pixels.
Bytes upload(size_t width_at, uint32_t w, uint32_t h, uint32_t format, uint32_t type, uint32_t n) {
  Bytes body;
  for (size_t k = 0; k < 8; ++k) {
    uint32_t v = k == 6 ? format : k == 7 ? type : 0;
    if (k * 4 == width_at) v = w;
    if (k * 4 == width_at + 4) v = h;
    put(body, v, 4);
  }
  put(body, n, 4);
  body.resize(body.size() + n, 0x55);
  return body;
}

TEST(CodecFilter, PlannerFindsTheImageUploads) {
  const ImageUploadIds ids{811, 827, 844};
  Bytes raw;
  record(raw, 5, Bytes(12, 1));
  const size_t rgb_at = raw.size() + 8 + 36;
  record(raw, 811, upload(12, 64, 32, 0x1907, 0x1401, 64 * 32 * 3));   // RGB
  record(raw, 811, upload(12, 64, 32, 0x1907, 0x1406, 64 * 32 * 12));  // GL_FLOAT: no
  record(raw, 811, upload(12, 2, 2, 0x1908, 0x1401, 16));              // too small: no
  const size_t la_at = raw.size() + 8 + 36;
  record(raw, 827, upload(16, 100, 50, 0x190A, 0x1401, 100 * 50 * 2));    // LUMINANCE_ALPHA
  record(raw, 844, upload(16, 101, 50, 0x1907, 0x1401, 304 * 49 + 303));  // padded rows: no
  record(raw, 844, upload(16, 50, 50, 0x8D94, 0x1401, 50 * 50 * 4));      // RGBA_INTEGER: no
  const size_t bgra_at = raw.size() + 8 + 36;
  record(raw, 844, upload(16, 40, 40, 0x80E1, 0x1401, 40 * 40 * 4));  // BGRA
  std::vector<FilterRange> out;
  planImageFilters(raw, ids, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], (FilterRange{static_cast<uint32_t>(rgb_at), 64 * 32 * 3,
                                 FilterKind::kImageGreen, 3, 64 * 3}));
  EXPECT_EQ(out[1],
            (FilterRange{static_cast<uint32_t>(la_at), 100 * 50 * 2, FilterKind::kImage, 2, 200}));
  EXPECT_EQ(out[2], (FilterRange{static_cast<uint32_t>(bgra_at), 40 * 40 * 4,
                                 FilterKind::kImageGreen, 4, 160}));
  EXPECT_TRUE(checkFilterRanges(out, raw.size(), nullptr));
  // A batch cut inside a record: the walk stops there.
  out.clear();
  planImageFilters(std::span(raw).first(rgb_at + 100), ids, out);
  EXPECT_TRUE(out.empty());
  // Garbage: whatever it picks is valid for the bytes (any range is reversible).
  std::mt19937 rng(3);
  for (int t = 0; t < 200; ++t) {
    Bytes g(rng() % 20000);
    for (auto& x : g) x = static_cast<uint8_t>(rng());
    out.clear();
    planImageFilters(g, ids, out);
    if (!out.empty()) {
      EXPECT_TRUE(checkFilterRanges(out, g.size(), nullptr));
    }
  }
}

TEST(CodecFilter, BadRangesAreNamed) {
  std::string e;
  EXPECT_FALSE(checkFilterRanges({}, 10, &e));
  EXPECT_EQ(e, "filter range count 0 is not 1..64");
  std::vector<FilterRange> many(65, FilterRange{0, 1, FilterKind::kImage, 1, 1});
  EXPECT_FALSE(checkFilterRanges(many, 1000, &e));
  EXPECT_EQ(e, "filter range count 65 is not 1..64");
  const FilterRange zero{0, 0, FilterKind::kImage, 1, 1};
  EXPECT_FALSE(checkFilterRanges(std::span(&zero, 1), 10, &e));
  EXPECT_EQ(e, "filter range 0: length 0 is not a non-zero multiple of row_bytes 1");
  const FilterRange bpp0{0, 1, FilterKind::kImage, 0, 1};
  EXPECT_FALSE(checkFilterRanges(std::span(&bpp0, 1), 10, &e));
  EXPECT_EQ(e, "filter range 0: bpp 0 is not 1..8 for image");
}

}  // namespace
}  // namespace glcave::noglp
