#include "vlfplugin/vlf_file.h"

#include <cstring>
#include <fstream>
#include <iterator>

#include <zlib.h>

namespace glcave::vlf {
namespace {

constexpr char kMagic[8] = {'G', 'L', 'C', 'A', 'V', 'V', 'L', 'F'};
constexpr size_t kHeaderBytes = 40;

class Writer {
 public:
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void f64(double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    u64(u);
  }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  std::vector<uint8_t> b;
};

class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  uint32_t u32() {
    uint32_t v = 0;
    if (take(4))
      for (int i = 0; i < 4; ++i) v |= uint32_t{p_[at_ - 4 + i]} << (8 * i);
    return v;
  }
  uint64_t u64() {
    uint64_t v = 0;
    if (take(8))
      for (int i = 0; i < 8; ++i) v |= uint64_t{p_[at_ - 8 + i]} << (8 * i);
    return v;
  }
  float f32() {
    const uint32_t u = u32();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  double f64() {
    const uint64_t u = u64();
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  std::string str() {
    const uint32_t n = u32();
    if (!take(n)) return {};
    return std::string(reinterpret_cast<const char*>(p_ + at_ - n), n);
  }
  // A count of items of at least `itemBytes` each must fit in what is left.
  uint32_t count(size_t itemBytes) {
    const uint32_t n = u32();
    if (uint64_t{n} * itemBytes > n_ - at_) ok_ = false;
    return ok_ ? n : 0;
  }
  bool atEnd() const { return at_ == n_; }

 private:
  bool take(size_t k) {
    if (!ok_ || k > n_ - at_) return ok_ = false;
    at_ += k;
    return true;
  }
  const uint8_t* p_;
  size_t n_, at_ = 0;
  bool ok_ = true;
};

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
  Writer w;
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
    w.str(m.name);
    for (const Color3f* c : {&m.kd, &m.ke, &m.ks})
      for (int k = 0; k < 3; ++k) w.f32((*c)[k]);
    w.f32(m.ns);
  }
  w.u32(static_cast<uint32_t>(d.scene.surfaces.size()));
  for (const Surface& s : d.scene.surfaces) {
    w.str(s.name);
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

  uLongf compBytes = compressBound(static_cast<uLong>(w.b.size()));
  std::vector<uint8_t> comp(compBytes);
  if (compress2(comp.data(), &compBytes, w.b.data(), static_cast<uLong>(w.b.size()), 6) != Z_OK) {
    if (error) *error = path + ": zlib compression failed";
    return false;
  }
  comp.resize(compBytes);
  Writer h;
  h.b.insert(h.b.end(), kMagic, kMagic + 8);
  h.u32(kVlfVersion);
  h.u32(0);
  h.u64(w.b.size());
  h.u64(comp.size());
  h.u32(crc(w.b.data(), w.b.size()));
  h.u32(crc(h.b.data(), h.b.size()));
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(h.b.data()), static_cast<std::streamsize>(h.b.size()));
  out.write(reinterpret_cast<const char*>(comp.data()), static_cast<std::streamsize>(comp.size()));
  if (!out) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  if (fileBytes) *fileBytes = h.b.size() + comp.size();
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
  Reader h(file.data() + 8, kHeaderBytes - 8);
  const uint32_t version = h.u32();
  const uint32_t flags = h.u32();
  const uint64_t rawBytes = h.u64(), compBytes = h.u64();
  const uint32_t rawCrc = h.u32(), headerCrc = h.u32();
  if (headerCrc != crc(file.data(), 36)) return fail("header checksum mismatch (corrupt file)");
  if (version != kVlfVersion)
    return fail("format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kVlfVersion) + ": bake it again");
  if (flags != 0) return fail("unknown flags");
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

  Reader r(raw.data(), raw.size());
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
    m.name = r.str();
    for (Color3f* c : {&m.kd, &m.ke, &m.ks})
      for (int k = 0; k < 3; ++k) (*c)[k] = r.f32();
    m.ns = r.f32();
    d.scene.materials.push_back(m);
  }
  const uint32_t ns = r.count(8);
  for (uint32_t i = 0; i < ns && r.ok(); ++i) {
    Surface s;
    s.name = r.str();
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
  if (!r.atEnd()) return fail("payload has trailing bytes (corrupt)");
  d.scene.finalize();
  return d;
}

}  // namespace glcave::vlf
