#include "vlfplugin/vlf_file.h"

#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <zlib.h>

#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

VlfData sample() {
  VlfData d;
  const uint32_t m = testing::addMaterial(d.scene, Color3f(0.5f), Color3f(1.0f, 2.0f, 3.0f));
  testing::addBox(d.scene, Point3f(-1.0f), Point3f(1.0f), m, true);
  d.scene.finalize();
  d.layout = TexelLayout::make(d.scene, 0.5f);
  d.irradiance.resize(6 * d.layout.count);
  for (size_t i = 0; i < d.irradiance.size(); ++i) d.irradiance[i] = float(i) * 0.25f;
  d.info.frequency = 4;
  d.info.resolution = 32;
  d.info.iterations = 7;
  d.info.texelEdge = 0.5f;
  return d;
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const std::string& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary).write(b.data(), std::streamsize(b.size()));
}

TEST(VlfFile, RoundTrip) {
  const VlfData d = sample();
  const std::string path = ::testing::TempDir() + "rt.vlf";
  std::string error;
  uint64_t bytes = 0;
  ASSERT_TRUE(writeVlf(path, d, &error, &bytes)) << error;
  auto back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->irradiance, d.irradiance);
  EXPECT_EQ(back->layout.res, d.layout.res);
  EXPECT_EQ(back->scene.triangles.size(), d.scene.triangles.size());
  EXPECT_EQ(back->info.iterations, 7u);
  EXPECT_EQ(back->scene.materials[0].ke.z, 3.0f);
  EXPECT_LT(bytes, 40 + 4 * d.irradiance.size());  // compressed
}

TEST(VlfFile, BadFilesGiveOneClearLine) {
  const std::string path = ::testing::TempDir() + "bad.vlf";
  std::string error;
  ASSERT_TRUE(writeVlf(path, sample(), &error));
  const std::vector<char> good = slurp(path);
  auto expectError = [&](std::vector<char> b, const std::string& want) {
    spit(path, b);
    std::string e;
    EXPECT_FALSE(readVlf(path, &e));
    EXPECT_NE(e.find(want), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  };
  expectError({good.begin(), good.begin() + 20}, "not a .vlf");
  expectError({good.begin(), good.end() - 5}, "truncated");
  auto flipped = good;
  flipped[good.size() / 2] ^= 0x5a;
  expectError(flipped, "corrupt");
  auto version = good;
  version[8] = 3;
  expectError(version, "header checksum");
  // Another version with a valid header checksum: told to bake again.
  const uint32_t c = static_cast<uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(version.data()), 36));
  for (int i = 0; i < 4; ++i) version[36 + i] = static_cast<char>(c >> (8 * i));
  expectError(version, "format version 3, this build reads version 2");
  EXPECT_FALSE(readVlf("/nonexistent.vlf", &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

// The optional emitter-visibility section: round trip, and a file without it is the plain
// version-2 file (no flag), so readers before it still read it.
TEST(VlfFile, EmitterVisibilitySectionRoundTripsAndStaysOptional) {
  VlfData d = sample();
  const std::string plain = ::testing::TempDir() + "plain.vlf",
                    maps = ::testing::TempDir() + "maps.vlf";
  std::string error;
  ASSERT_TRUE(writeVlf(plain, d, &error)) << error;
  EXPECT_EQ(slurp(plain)[12], 0);  // flags 0
  d.emitters.surfaces = {0};       // the box's first face: emissive material
  d.emitters.factor.resize(size_t{2} * d.layout.count);
  for (size_t i = 0; i < d.emitters.factor.size(); ++i) d.emitters.factor[i] = float(i) * 0.5f;
  ASSERT_TRUE(writeVlf(maps, d, &error)) << error;
  EXPECT_EQ(slurp(maps)[12], char(kFlagEmitterVisibility));
  auto back = readVlf(maps, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->emitters.surfaces, d.emitters.surfaces);
  EXPECT_EQ(back->emitters.factor, d.emitters.factor);
  auto none = readVlf(plain, &error);
  ASSERT_TRUE(none) << error;
  EXPECT_TRUE(none->emitters.empty());
  // A group naming a surface that does not emit is refused with one line.
  d.scene.materials[0].ke = Color3f(0.0f);
  ASSERT_TRUE(writeVlf(maps, d, &error)) << error;
  EXPECT_FALSE(readVlf(maps, &error));
  EXPECT_NE(error.find("names no emissive surface"), std::string::npos) << error;
}

// The optional per-texel emission of textured emitters (flag 2): round trip, alone and with the
// emitter-visibility section, and checked on read.
TEST(VlfFile, TexelEmissionSectionRoundTripsAndIsChecked) {
  VlfData d = sample();
  const std::string path = ::testing::TempDir() + "emission.vlf";
  std::string error;
  d.emission.resize(size_t{3} * d.layout.count);
  for (size_t i = 0; i < d.emission.size(); ++i) d.emission[i] = float(i % 7) * 0.25f;
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_EQ(slurp(path)[12], char(kFlagTexelEmission));
  auto back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->emission, d.emission);
  EXPECT_EQ(back->emissionOf(0, 1), Color3f(0.75f, 1.0f, 1.25f));
  d.emitters.surfaces = {0};
  d.emitters.factor.assign(size_t{2} * d.layout.count, 0.5f);
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_EQ(slurp(path)[12], char(kFlagTexelEmission | kFlagEmitterVisibility));
  back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->emission, d.emission);
  EXPECT_EQ(back->emitters.factor, d.emitters.factor);
  // Without the section every texel emits its material's Ke.
  d.emission.clear();
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->emissionOf(0, 0), back->scene.materials[back->scene.triangles[0].material].ke);
  // A negative emission (under a valid checksum) is refused with one line; a section of the
  // wrong size is not written.
  d.emission.assign(size_t{3} * d.layout.count, 1.0f);
  d.emission[4] = -1.0f;
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_FALSE(readVlf(path, &error));
  EXPECT_NE(error.find("texel emission is not >= 0"), std::string::npos) << error;
  d.emission.pop_back();
  EXPECT_FALSE(writeVlf(path, d, &error));
  EXPECT_NE(error.find("not 3 per texel"), std::string::npos) << error;
}

TEST(VlfFile, TexelAlbedoSectionRoundTripsAndIsChecked) {
  VlfData d = sample();
  const std::string path = ::testing::TempDir() + "albedo.vlf";
  std::string error;
  d.albedo.resize(size_t{3} * d.layout.count);
  for (size_t i = 0; i < d.albedo.size(); ++i) d.albedo[i] = float(i % 5) * 0.25f;
  d.emission.assign(size_t{3} * d.layout.count, 2.0f);
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_EQ(slurp(path)[12], char(kFlagTexelEmission | kFlagTexelAlbedo));
  auto back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->albedo, d.albedo);
  EXPECT_EQ(back->emission, d.emission);
  EXPECT_EQ(back->albedoOf(0, 1), Color3f(0.75f, 1.0f, 0.0f));
  // Without the section every texel has its material's Kd.
  d.albedo.clear();
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->albedoOf(0, 0), back->scene.materials[back->scene.triangles[0].material].kd);
  // An albedo above 1 (under a valid checksum) is refused with one line; a section of the wrong
  // size is not written.
  d.albedo.assign(size_t{3} * d.layout.count, 0.5f);
  d.albedo[2] = 1.5f;
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_FALSE(readVlf(path, &error));
  EXPECT_NE(error.find("texel albedo is not in 0..1"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  d.albedo.pop_back();
  EXPECT_FALSE(writeVlf(path, d, &error));
  EXPECT_NE(error.find("texel albedo has"), std::string::npos) << error;
}

// Per-texel specular reflectance (textured metals): the section round-trips after the albedo
// section (flags 4 | 8); a file written without it (as every file before it) reads with every
// texel's Ks its material's; a value above 1 under a valid checksum, or a truncated section, is
// one line; an array of the wrong size is not written.
TEST(VlfFile, TexelSpecularSectionRoundTripsAndIsChecked) {
  VlfData d = sample();
  const std::string path = ::testing::TempDir() + "specular.vlf";
  std::string error;
  d.albedo.assign(size_t{3} * d.layout.count, 0.25f);
  d.specular.resize(size_t{3} * d.layout.count);
  for (size_t i = 0; i < d.specular.size(); ++i) d.specular[i] = float(i % 3) * 0.5f;
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_EQ(slurp(path)[12], char(kFlagTexelAlbedo | kFlagTexelSpecular));
  auto back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->specular, d.specular);
  EXPECT_EQ(back->albedo, d.albedo);
  EXPECT_EQ(back->specularOf(0, 1), Color3f(0.0f, 0.5f, 1.0f));
  // Without the section (an older file): the material's Ks.
  d.specular.clear();
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_EQ(slurp(path)[12], char(kFlagTexelAlbedo));
  back = readVlf(path, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_TRUE(back->specular.empty());
  EXPECT_EQ(back->specularOf(0, 0), back->scene.materials[back->scene.triangles[0].material].ks);
  // Above 1: one line.
  d.specular.assign(size_t{3} * d.layout.count, 0.5f);
  d.specular[4] = 1.5f;
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  EXPECT_FALSE(readVlf(path, &error));
  EXPECT_NE(error.find("texel specular reflectance is not in 0..1"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  // The wrong size is not written.
  d.specular.pop_back();
  EXPECT_FALSE(writeVlf(path, d, &error));
  EXPECT_NE(error.find("texel specular reflectance has"), std::string::npos) << error;
  // A file cut anywhere is refused with one line, never a crash.
  d.specular.assign(size_t{3} * d.layout.count, 0.5f);
  ASSERT_TRUE(writeVlf(path, d, &error)) << error;
  const std::vector<char> whole = slurp(path);
  for (size_t cut : {whole.size() - 1, whole.size() / 2, size_t{41}}) {
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(whole.data(), std::streamsize(cut));
    EXPECT_FALSE(readVlf(path, &error)) << cut;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace glcave::vlf
