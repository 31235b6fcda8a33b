#include "vlfplugin/vlf_file.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include <zlib.h>

#include "protocol/bytes.h"

namespace glcave::vlf {
namespace {

constexpr char kMagic[8] = {'G', 'L', 'C', 'A', 'V', 'V', 'L', 'F'};
constexpr size_t kHeaderBytes = 40;

uint32_t crc(const uint8_t* p, size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    c = crc32(c, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<uint32_t>(c);
}

}  // namespace

bool writeVlf(const std::string& path, const VlfData& d, std::string* error, uint64_t* fileBytes) {
  if (!d.emission.empty() && d.emission.size() != size_t{3} * d.layout.count) {
    if (error)
      *error = path + ": texel emission has " + std::to_string(d.emission.size()) +
               " floats, not 3 per texel (" + std::to_string(d.layout.count) + " texels)";
    return false;
  }
  if (!d.albedo.empty() && d.albedo.size() != size_t{3} * d.layout.count) {
    if (error)
      *error = path + ": texel albedo has " + std::to_string(d.albedo.size()) +
               " floats, not 3 per texel (" + std::to_string(d.layout.count) + " texels)";
    return false;
  }
  if (!d.specular.empty() && d.specular.size() != size_t{3} * d.layout.count) {
    if (error)
      *error = path + ": texel specular reflectance has " + std::to_string(d.specular.size()) +
               " floats, not 3 per texel (" + std::to_string(d.layout.count) + " texels)";
    return false;
  }
  std::vector<uint8_t> body;
  ByteWriter w(body);
  w.u32(d.info.frequency);
  w.u32(d.info.resolution);
  w.u32(d.info.iterations);
  w.f32(d.info.texelEdge);
  w.u32(d.info.accumulation);
  w.u64(d.info.crossings);
  w.f64(d.info.bakeSeconds);
  w.f64(d.info.finalResidual);
  w.u32(static_cast<uint32_t>(d.scene.materials.size()));
  for (const Material& m : d.scene.materials) {
    w.str32(m.name);
    for (const Color3f* c : {&m.kd, &m.ke, &m.ks})
      for (int k = 0; k < 3; ++k) w.f32((*c)[k]);
    w.f32(m.ns);
  }
  w.u32(static_cast<uint32_t>(d.scene.surfaces.size()));
  for (const Surface& s : d.scene.surfaces) {
    w.str32(s.name);
    w.u32(s.material);
  }
  w.u32(static_cast<uint32_t>(d.scene.triangles.size()));
  for (size_t t = 0; t < d.scene.triangles.size(); ++t) {
    const Triangle& tri = d.scene.triangles[t];
    for (const Point3f& p : tri.p)
      for (int k = 0; k < 3; ++k) w.f32(p[k]);
    w.u32(tri.surface);
    w.u32(tri.material);
    w.u32(d.layout.res[t]);
  }
  w.u32(d.layout.count);
  for (float e : d.irradiance) w.f32(e);
  w.u32(d.tiles.psfs);
  w.u64(d.tiles.rows());
  const bool anyTile = !d.tiles.row.empty();
  for (size_t t = 0; t < 2 * d.scene.triangles.size(); ++t)
    w.u32(anyTile ? d.tiles.row[t] : RadianceTiles::kNone);
  for (float e : d.tiles.data) w.f32(e);
  const bool maps = !d.emitters.empty();
  if (maps) {
    w.u32(static_cast<uint32_t>(d.emitters.surfaces.size()));
    for (uint32_t s : d.emitters.surfaces) w.u32(s);
    for (float f : d.emitters.factor) w.f32(f);
  }
  const bool emission = !d.emission.empty();
  if (emission) {
    w.u32(d.layout.count);
    for (float f : d.emission) w.f32(f);
  }
  const bool albedo = !d.albedo.empty();
  if (albedo) {
    w.u32(d.layout.count);
    for (float f : d.albedo) w.f32(f);
  }
  const bool specular = !d.specular.empty();
  if (specular) {
    w.u32(d.layout.count);
    for (float f : d.specular) w.f32(f);
  }

  uLongf compBytes = compressBound(static_cast<uLong>(body.size()));
  std::vector<uint8_t> comp(compBytes);
  if (compress2(comp.data(), &compBytes, body.data(), static_cast<uLong>(body.size()), 6) != Z_OK) {
    if (error) *error = path + ": zlib compression failed";
    return false;
  }
  comp.resize(compBytes);
  std::vector<uint8_t> head;
  ByteWriter h(head);
  h.bytes({reinterpret_cast<const uint8_t*>(kMagic), 8});
  h.u32(kVlfVersion);
  h.u32((maps ? kFlagEmitterVisibility : 0u) | (emission ? kFlagTexelEmission : 0u) |
        (albedo ? kFlagTexelAlbedo : 0u) | (specular ? kFlagTexelSpecular : 0u));
  h.u64(body.size());
  h.u64(comp.size());
  h.u32(crc(body.data(), body.size()));
  h.u32(crc(head.data(), head.size()));
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(head.size()));
  out.write(reinterpret_cast<const char*>(comp.data()), static_cast<std::streamsize>(comp.size()));
  if (!out) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  if (fileBytes) *fileBytes = head.size() + comp.size();
  return true;
}

std::optional<VlfData> readVlf(const std::string& path, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<VlfData> {
    if (error) *error = path + ": " + why;
    return std::nullopt;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open");
  std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < kHeaderBytes || std::memcmp(file.data(), kMagic, 8) != 0)
    return fail("not a .vlf file (bad magic or shorter than its header)");
  ByteReader h(std::span<const uint8_t>(file).subspan(8, kHeaderBytes - 8));
  const uint32_t version = h.u32();
  const uint32_t flags = h.u32();
  const uint64_t rawBytes = h.u64(), compBytes = h.u64();
  const uint32_t rawCrc = h.u32(), headerCrc = h.u32();
  if (headerCrc != crc(file.data(), 36)) return fail("header checksum mismatch (corrupt file)");
  if (version != kVlfVersion)
    return fail("format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kVlfVersion) + ": bake it again");
  if ((flags &
       ~(kFlagEmitterVisibility | kFlagTexelEmission | kFlagTexelAlbedo | kFlagTexelSpecular)) != 0)
    return fail("unknown flags");
  if (compBytes != file.size() - kHeaderBytes)
    return fail("truncated or padded: header says " + std::to_string(compBytes) +
                " compressed bytes, file has " + std::to_string(file.size() - kHeaderBytes));
  if (rawBytes > (uint64_t{1} << 36)) return fail("implausible payload size");
  std::vector<uint8_t> raw(rawBytes);
  uLongf outBytes = static_cast<uLongf>(rawBytes);
  if (uncompress(raw.data(), &outBytes, file.data() + kHeaderBytes,
                 static_cast<uLong>(compBytes)) != Z_OK ||
      outBytes != rawBytes)
    return fail("corrupt compressed payload");
  if (crc(raw.data(), raw.size()) != rawCrc) return fail("payload checksum mismatch (corrupt)");

  ByteReader r(raw);
  VlfData d;
  d.info.frequency = r.u32();
  d.info.resolution = r.u32();
  d.info.iterations = r.u32();
  d.info.texelEdge = r.f32();
  d.info.accumulation = r.u32();
  d.info.crossings = r.u64();
  d.info.bakeSeconds = r.f64();
  d.info.finalResidual = r.f64();
  const uint32_t nm = r.count(44);
  for (uint32_t i = 0; i < nm && r.ok(); ++i) {
    Material m;
    m.name = r.str32();
    for (Color3f* c : {&m.kd, &m.ke, &m.ks})
      for (int k = 0; k < 3; ++k) (*c)[k] = r.f32();
    m.ns = r.f32();
    d.scene.materials.push_back(m);
  }
  const uint32_t ns = r.count(8);
  for (uint32_t i = 0; i < ns && r.ok(); ++i) {
    Surface s;
    s.name = r.str32();
    s.material = r.u32();
    if (s.material >= nm) return fail("surface names a missing material");
    d.scene.surfaces.push_back(s);
  }
  const uint32_t nt = r.count(48);
  uint64_t texels = 0;
  for (uint32_t i = 0; i < nt && r.ok(); ++i) {
    Triangle t;
    for (Point3f& p : t.p)
      for (int k = 0; k < 3; ++k) p[k] = r.f32();
    t.surface = r.u32();
    t.material = r.u32();
    const uint32_t res = r.u32();
    if (t.surface >= ns || t.material >= nm || res == 0 || res > 4096)
      return fail("triangle " + std::to_string(i) + " has a bad surface, material or resolution");
    d.scene.triangles.push_back(t);
    d.layout.res.push_back(res);
    d.layout.offset.push_back(static_cast<uint32_t>(texels));
    d.layout.texelArea.push_back(t.area() / float(res * res));
    texels += uint64_t{res} * res;
    if (texels >= (uint64_t{1} << 31)) return fail("too many texels");
  }
  d.layout.count = r.count(24);
  d.layout.edge = d.info.texelEdge;
  if (r.ok() && d.layout.count != texels) return fail("texel count does not match the triangles");
  d.irradiance.resize(size_t{6} * d.layout.count);
  for (float& e : d.irradiance) e = r.f32();
  if (!r.ok()) return fail("payload ends early (corrupt)");
  d.tiles.psfs = r.u32();
  const uint64_t rows = r.u64();
  if (d.tiles.psfs != 0 && d.tiles.psfs != 5 * d.info.frequency * d.info.frequency + 1)
    return fail("radiance tiles have " + std::to_string(d.tiles.psfs) +
                " directions, the bake used " +
                std::to_string(5 * d.info.frequency * d.info.frequency + 1));
  if (!r.ok() || rows * 12 * uint64_t{d.tiles.psfs} > r.remaining())
    return fail("radiance tiles larger than the payload (corrupt)");
  d.tiles.row.resize(2 * d.scene.triangles.size());
  bool any = false;
  for (size_t t = 0; t < d.tiles.row.size(); ++t) {
    const uint32_t row = d.tiles.row[t] = r.u32();
    if (row == RadianceTiles::kNone) continue;
    any = true;
    const uint64_t T = d.layout.res[t / 2];
    if (d.tiles.psfs == 0 || row + T * T > rows)
      return fail("radiance tile of triangle " + std::to_string(t / 2) + " is out of range");
  }
  if (!any) d.tiles.row.clear();
  d.tiles.data.resize(rows * 3 * d.tiles.psfs);
  for (float& e : d.tiles.data) e = r.f32();
  if (!r.ok()) return fail("payload ends early (corrupt)");
  if (flags & kFlagEmitterVisibility) {
    const uint32_t groups = r.count(4);
    if (!r.ok() || groups == 0 || groups > ns)
      return fail("emitter visibility section has a bad group count (corrupt)");
    for (uint32_t g = 0; g < groups; ++g) {
      const uint32_t s = r.u32();
      if (!r.ok() || s >= ns || !d.scene.materials[d.scene.surfaces[s].material].emissive())
        return fail("emitter visibility group " + std::to_string(g) +
                    " names no emissive surface (corrupt)");
      d.emitters.surfaces.push_back(s);
    }
    const uint64_t n = uint64_t{groups} * d.layout.count * 2;
    if (n * 4 > r.remaining())
      return fail("emitter visibility section larger than the payload (corrupt)");
    d.emitters.factor.resize(n);
    for (float& f : d.emitters.factor) f = r.f32();
    if (!r.ok()) return fail("payload ends early (corrupt)");
  }
  if (flags & kFlagTexelEmission) {
    const uint32_t n = r.u32();
    if (!r.ok() || n != d.layout.count || uint64_t{n} * 12 > r.remaining())
      return fail("texel emission section does not match the texels (corrupt)");
    d.emission.resize(size_t{3} * n);
    for (float& f : d.emission) {
      f = r.f32();
      if (!(f >= 0.0f) || !std::isfinite(f)) return fail("texel emission is not >= 0 (corrupt)");
    }
    if (!r.ok()) return fail("payload ends early (corrupt)");
  }
  if (flags & kFlagTexelAlbedo) {
    const uint32_t n = r.u32();
    if (!r.ok() || n != d.layout.count || uint64_t{n} * 12 > r.remaining())
      return fail("texel albedo section does not match the texels (corrupt)");
    d.albedo.resize(size_t{3} * n);
    for (float& f : d.albedo) {
      f = r.f32();
      if (!(f >= 0.0f && f <= 1.0f)) return fail("texel albedo is not in 0..1 (corrupt)");
    }
    if (!r.ok()) return fail("payload ends early (corrupt)");
  }
  if (flags & kFlagTexelSpecular) {
    const uint32_t n = r.u32();
    if (!r.ok() || n != d.layout.count || uint64_t{n} * 12 > r.remaining())
      return fail("texel specular section does not match the texels (corrupt)");
    d.specular.resize(size_t{3} * n);
    for (float& f : d.specular) {
      f = r.f32();
      if (!(f >= 0.0f && f <= 1.0f))
        return fail("texel specular reflectance is not in 0..1 (corrupt)");
    }
    if (!r.ok()) return fail("payload ends early (corrupt)");
  }
  if (r.remaining() != 0) return fail("payload has trailing bytes (corrupt)");
  d.scene.finalize();
  return d;
}

}  // namespace glcave::vlf
