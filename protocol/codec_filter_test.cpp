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
  record(raw, 827, upload(16, 100, 50, 0x190A, 0x1401, 100 * 50 * 2));  // LUMINANCE_ALPHA
  const size_t pad_at = raw.size() + 8 + 36;
  record(raw, 844, upload(16, 101, 50, 0x1907, 0x1401, 304 * 49 + 303));  // rows of 304 bytes
  record(raw, 844, upload(16, 50, 50, 0x8D94, 0x1401, 50 * 50 * 4));      // RGBA_INTEGER: no
  const size_t bgra_at = raw.size() + 8 + 36;
  record(raw, 844, upload(16, 40, 40, 0x80E1, 0x1401, 40 * 40 * 4));  // BGRA
  std::vector<FilterRange> out;
  planImageFilters(raw, ids, out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0], (FilterRange{static_cast<uint32_t>(rgb_at), 64 * 32 * 3,
                                 FilterKind::kImageGreen, 3, 64 * 3}));
  EXPECT_EQ(out[1],
            (FilterRange{static_cast<uint32_t>(la_at), 100 * 50 * 2, FilterKind::kImage, 2, 200}));
  // The default alignment (4) pads a row of 101 RGB pixels to 304 bytes; the last row is not.
  EXPECT_EQ(out[2], (FilterRange{static_cast<uint32_t>(pad_at), 304 * 49, FilterKind::kImageGreen,
                                 3, 304}));
  EXPECT_EQ(out[3], (FilterRange{static_cast<uint32_t>(bgra_at), 40 * 40 * 4,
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

TEST(CodecFilter, PaddedRowsKeepTheirPaddingAfterThePlanes) {
  // 2 rows of 2 two-byte pixels and 1 byte of padding: the planes, then the padding.
  const Bytes src{10, 20, 11, 22, 99, 12, 23, 14, 25, 77};
  const FilterRange r{0, 10, FilterKind::kImage, 2, 5};
  ASSERT_TRUE(checkFilterRanges(std::span(&r, 1), src.size(), nullptr));
  Bytes out(src.size()), scratch;
  filterRange(r, src.data(), out.data(), scratch);
  // ch 0: 10, 11-10, 12-10, 14-paeth(12,11,10)=14-12; ch 1: 20, 22-20, 23-20, 25-paeth(23,22,20)
  EXPECT_EQ(out, (Bytes{10, 1, 2, 2, 20, 2, 3, 2, 99, 77}));
  unfilterRange(r, out.data(), scratch);
  EXPECT_EQ(out, src);
}

TEST(CodecFilter, EveryPaddingRoundTrips) {
  Bytes scratch;
  for (auto kind : {FilterKind::kImage, FilterKind::kImageGreen}) {
    for (uint8_t bpp = 1; bpp <= 8; ++bpp) {
      if (kind == FilterKind::kImageGreen && bpp != 3 && bpp != 4) continue;
      for (size_t w : {1, 2, 37}) {
        for (size_t pad = 1; pad <= 9; ++pad) {
          SCOPED_TRACE(std::string(filterKindName(static_cast<uint8_t>(kind))) + " bpp " +
                       std::to_string(bpp) + " w " + std::to_string(w) + " pad " +
                       std::to_string(pad));
          const size_t pitch = w * bpp + pad;
          const Bytes src = image(pitch, 6, 1, static_cast<uint32_t>(bpp * 100 + pad));
          const FilterRange r{0, static_cast<uint32_t>(src.size()), kind, bpp,
                              static_cast<uint32_t>(pitch)};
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
}

// ---- the stream planner (ImageFilterPlanner) ----

constexpr ImageUploadIds kAll{811, 827, 844, 813, 828, 845, 590, 589, 0xFF02};
constexpr uint32_t kRowLength = 0x0CF2, kSkipRows = 0x0CF3, kSkipPixels = 0x0CF4,
                   kAlignment = 0x0CF5, kSkipImages = 0x806D, kImageHeight = 0x806E;

void pixelStore(Bytes& raw, uint32_t pname, int32_t v) {
  Bytes body;
  put(body, pname, 4);
  put(body, static_cast<uint32_t>(v), 4);
  record(raw, 590, body);
}

void makeCurrent(Bytes& raw, uint32_t ctx) {
  Bytes body;
  put(body, ctx, 4);
  record(raw, 0xFF02, body);
}

struct Unpack {
  uint32_t alignment = 4, row_length = 0, image_height = 0, skip_pixels = 0, skip_rows = 0,
           skip_images = 0;
};

// The GL spec's unpacking (8-bit channels): bytes from the pointer, and the row pitch.
std::pair<uint32_t, uint32_t> glBytes(const Unpack& u, uint32_t w, uint32_t h, uint32_t d,
                                      bool three_d, uint32_t bpp) {
  uint32_t pitch = (u.row_length ? u.row_length : w) * bpp;
  pitch = (pitch + u.alignment - 1) / u.alignment * u.alignment;
  const uint32_t image = pitch * (u.image_height ? u.image_height : h);
  const uint32_t n = ((three_d ? u.skip_images : 0) + d - 1) * image +
                     (u.skip_rows + h - 1) * pitch + (u.skip_pixels + w) * bpp;
  return {n, pitch};
}

// An upload record of one of kAll's ids with n bytes of a smooth image `pitch` bytes wide.
// Returns the offset of its pixels in raw.
size_t uploadRecord(Bytes& raw, uint16_t id, uint32_t w, uint32_t h, uint32_t d, uint32_t format,
                    uint32_t n, uint32_t pitch) {
  size_t width_at = 12, format_at = 24, tag_at = 32;
  if (id == 827 || id == 844) width_at = 16;
  if (id == 813) format_at = 28, tag_at = 36;
  if (id == 828 || id == 845) width_at = 20, format_at = 32, tag_at = 40;
  Bytes body(tag_at, 0);
  auto set = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) body[at + i] = static_cast<uint8_t>(v >> (8 * i));
  };
  set(width_at, w);
  set(width_at + 4, h);
  if (tag_at > 32) set(width_at + 8, d);
  set(format_at, format);
  set(format_at + 4, 0x1401);
  put(body, n, 4);
  const Bytes px = image(pitch, n / pitch + 1, 1, n);
  body.insert(body.end(), px.begin(), px.begin() + n);
  record(raw, id, body);
  return raw.size() - n;
}

// Filters and unfilters `raw` by `ranges`: the bytes come back exactly.
void expectRoundTrip(const Bytes& raw, const std::vector<FilterRange>& ranges) {
  ASSERT_TRUE(checkFilterRanges(ranges, raw.size(), nullptr));
  Bytes work = raw, scratch;
  for (const auto& r : ranges) {
    filterRange(r, raw.data() + r.offset, work.data() + r.offset, scratch);
    EXPECT_FALSE(std::equal(work.begin() + r.offset, work.begin() + r.offset + r.length,
                            raw.begin() + r.offset));
  }
  for (const auto& r : ranges) unfilterRange(r, work.data() + r.offset, scratch);
  EXPECT_EQ(work, raw);
}

TEST(CodecFilter, PlannerFollowsTheUnpackStateForEveryLayout) {
  struct Case {
    const char* name;
    Unpack u;
    uint16_t id;
    uint32_t w, h, d, format, bpp;
  };
  const Case cases[] = {
      {"alignment 4, RGB rows padded", {}, 811, 101, 50, 1, 0x1907, 3},
      {"alignment 8, RG", {.alignment = 8}, 827, 45, 60, 1, 0x8227, 2},
      {"alignment 2, LUMINANCE_ALPHA", {.alignment = 2}, 827, 45, 70, 1, 0x190A, 2},
      {"row length", {.row_length = 160}, 844, 100, 40, 1, 0x1908, 4},
      {"row length, skip pixels and rows, alignment 1",
       {.alignment = 1, .row_length = 128, .skip_pixels = 7, .skip_rows = 3},
       811,
       100,
       30,
       1,
       0x1907,
       3},
      {"skip rows alone", {.skip_rows = 9}, 844, 64, 40, 1, 0x80E1, 4},
      {"glTexImage3D", {}, 813, 32, 32, 6, 0x1908, 4},
      {"glTexImage3D, image height, BGR padded", {.image_height = 40}, 813, 30, 32, 4, 0x80E0, 3},
      {"glTexSubImage3D, skip images",
       {.image_height = 20, .skip_images = 2},
       828,
       16,
       16,
       5,
       0x1908,
       4},
      {"glTextureSubImage3D (an array layer range), alignment 1",
       {.alignment = 1},
       845,
       63,
       64,
       3,
       0x1909,
       1},
      {"glTextureSubImage3D, every unpack setting",
       {.alignment = 8,
        .row_length = 70,
        .image_height = 50,
        .skip_pixels = 2,
        .skip_rows = 1,
        .skip_images = 1},
       845,
       60,
       40,
       3,
       0x1907,
       3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Bytes raw;
    const Unpack def;
    if (c.u.alignment != def.alignment) pixelStore(raw, kAlignment, c.u.alignment);
    if (c.u.row_length) pixelStore(raw, kRowLength, c.u.row_length);
    if (c.u.image_height) pixelStore(raw, kImageHeight, c.u.image_height);
    if (c.u.skip_pixels) pixelStore(raw, kSkipPixels, c.u.skip_pixels);
    if (c.u.skip_rows) pixelStore(raw, kSkipRows, c.u.skip_rows);
    if (c.u.skip_images) pixelStore(raw, kSkipImages, c.u.skip_images);
    const bool three_d = c.id == 813 || c.id == 828 || c.id == 845;
    const auto [n, pitch] = glBytes(c.u, c.w, c.h, c.d, three_d, c.bpp);
    const size_t at = uploadRecord(raw, c.id, c.w, c.h, c.d, c.format, n, pitch);
    record(raw, 5, Bytes(12, 1));
    ImageFilterPlanner planner(kAll);
    std::vector<FilterRange> out;
    planner.plan(raw, out);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0], (FilterRange{static_cast<uint32_t>(at), n / pitch * pitch,
                                   c.bpp >= 3 ? FilterKind::kImageGreen : FilterKind::kImage,
                                   static_cast<uint8_t>(c.bpp), pitch}));
    expectRoundTrip(raw, out);
  }
}

TEST(CodecFilter, PlannerKeepsTheUnpackStatePerContext) {
  Bytes raw;
  makeCurrent(raw, 1);
  pixelStore(raw, kSkipRows, 5);
  makeCurrent(raw, 2);
  pixelStore(raw, kSkipPixels, 3);
  // Neither byte count gives its pitch without its own context's skips.
  const auto [n2, p2] = glBytes({.skip_pixels = 3}, 100, 30, 1, false, 4);
  const size_t at2 = uploadRecord(raw, 844, 100, 30, 1, 0x1908, n2, p2);
  makeCurrent(raw, 1);
  const auto [n1, p1] = glBytes({.skip_rows = 5}, 100, 30, 1, false, 4);
  const size_t at1 = uploadRecord(raw, 844, 100, 30, 1, 0x1908, n1, p1);
  ImageFilterPlanner planner(kAll);
  std::vector<FilterRange> out;
  planner.plan(raw, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], (FilterRange{static_cast<uint32_t>(at2), n2 / p2 * p2, FilterKind::kImageGreen,
                                 4, 400}));
  EXPECT_EQ(out[1], (FilterRange{static_cast<uint32_t>(at1), n1 / p1 * p1, FilterKind::kImageGreen,
                                 4, 400}));
  expectRoundTrip(raw, out);
  // Without the glPixelStore records (the default state) the planner finds neither.
  out.clear();
  planImageFilters(std::span(raw).subspan(at2 - 8 - 36), kAll, out);
  EXPECT_TRUE(out.empty());
}

TEST(CodecFilter, PlannerFollowsUploadsAcrossBatchCuts) {
  Bytes raw;
  pixelStore(raw, kRowLength, 300);
  const auto [n, pitch] = glBytes({.row_length = 300}, 256, 200, 1, false, 3);
  const size_t at = uploadRecord(raw, 811, 256, 200, 1, 0x1907, n, pitch);
  record(raw, 5, Bytes(12, 1));
  const auto [n3, pitch3] = glBytes({.row_length = 300}, 64, 32, 4, true, 4);
  const size_t at3 = uploadRecord(raw, 813, 64, 32, 4, 0x1908, n3, pitch3);
  // Cuts: inside the first upload's header, its parameters, its pixels (twice), the second's
  // tag, and none.
  for (const std::vector<size_t>& cuts :
       std::vector<std::vector<size_t>>{{},
                                        {at - 40},
                                        {at - 10, at + 70001, at + 150000},
                                        {at + 5000, at3 - 2},
                                        {3, at - 43, at + 1}}) {
    std::string where = "cuts at";
    for (size_t c : cuts) where += " " + std::to_string(c);
    SCOPED_TRACE(where);
    ImageFilterPlanner planner(kAll);
    size_t from = 0, filtered = 0, found3 = 0;
    std::vector<size_t> bounds = cuts;
    bounds.push_back(raw.size());
    for (size_t to : bounds) {
      const Bytes batch(raw.begin() + static_cast<long>(from), raw.begin() + static_cast<long>(to));
      std::vector<FilterRange> out;
      planner.plan(batch, out);
      for (const auto& r : out) {
        const size_t abs = from + r.offset;
        if (abs >= at3) {
          EXPECT_EQ(r, (FilterRange{static_cast<uint32_t>(at3 - from), n3 / pitch3 * pitch3,
                                    FilterKind::kImageGreen, 4, pitch3}));
          ++found3;
          continue;
        }
        EXPECT_EQ(r.row_bytes, pitch);
        EXPECT_EQ((abs - at) % pitch, 0u) << abs;  // each range starts at a row
        filtered += r.length;
      }
      if (!out.empty()) expectRoundTrip(batch, out);
      from = to;
    }
    // Every whole row but those a cut passes through.
    EXPECT_GE(filtered, (n / pitch - cuts.size()) * pitch);
    EXPECT_LE(filtered, n / pitch * pitch);
    EXPECT_EQ(found3, 1u);  // the records after the cut upload are still found
  }
}

TEST(CodecFilter, PlannerInfersThePitchWhenTheStateDisagrees) {
  // A stream whose glPixelStore the planner did not see (alignment 1 set before): the byte
  // count gives the pitch (no skips).
  Bytes raw;
  const auto [n, pitch] = glBytes({.alignment = 1}, 99, 50, 1, false, 3);
  const size_t at = uploadRecord(raw, 811, 99, 50, 1, 0x1907, n, pitch);
  std::vector<FilterRange> out;
  planImageFilters(raw, kAll, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], (FilterRange{static_cast<uint32_t>(at), n, FilterKind::kImageGreen, 3, 297}));
  expectRoundTrip(raw, out);
  // A pixel-unpack buffer offset (tag 0xFFFFFFFE) or null pointer is not filtered.
  Bytes pbo;
  Bytes body(32, 0);
  body[12] = 64, body[16] = 64, body[24] = 0x08, body[25] = 0x19, body[28] = 0x01, body[29] = 0x14;
  put(body, 0xFFFFFFFEu, 4);
  put(body, 0, 8);
  record(pbo, 811, body);
  out.clear();
  planImageFilters(pbo, kAll, out);
  EXPECT_TRUE(out.empty());
}

TEST(CodecFilter, PlannerDropsImagesThatCompressWorseFiltered) {
  // Sparse random dots on a flat background: LZ keeps the runs; the residuals of each dot
  // (itself, right and below) break them up. A smooth image gains.
  constexpr uint32_t w = 256, h = 128, pitch = w * 3;
  std::mt19937 rng(1);
  Bytes dots(pitch * h, 200);
  for (uint32_t i = 0; i < w * h; ++i)
    if (rng() % 100 == 0)
      for (uint32_t c = 0; c < 3; ++c) dots[i * 3 + c] = static_cast<uint8_t>(rng());
  const Bytes smooth = image(w, h, 3, 2);
  for (const Bytes* px : std::vector<const Bytes*>{&dots, &smooth}) {
    Bytes body;
    for (uint32_t k = 0; k < 8; ++k)
      put(body, k == 3 ? w : k == 4 ? h : k == 6 ? 0x1907 : k == 7 ? 0x1401 : 0, 4);
    put(body, px->size(), 4);
    body.insert(body.end(), px->begin(), px->end());
    Bytes raw;
    record(raw, 811, body);
    std::vector<FilterRange> plain, checked;
    ImageFilterPlanner(kAll).plan(raw, plain);
    ImageFilterPlanner planner(kAll, true);
    planner.plan(raw, checked);
    ASSERT_EQ(plain.size(), 1u);
    Bytes filtered(px->size()), scratch, a, b;
    filterRange(plain[0], px->data(), filtered.data(), scratch);
    compress(*parseCodecSpec("lz4", nullptr), *px, a);
    compress(*parseCodecSpec("lz4", nullptr), filtered, b);
    if (px == &dots) {
      EXPECT_GT(b.size(), a.size());  // what the check is for
      EXPECT_TRUE(checked.empty());
      EXPECT_EQ(planner.rejected(), 1u);
    } else {
      EXPECT_LT(b.size(), a.size());
      EXPECT_EQ(checked, plain);
      EXPECT_EQ(planner.rejected(), 0u);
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
