#include "protocol/wire.h"

#include <sodium.h>

#include <cstring>

#include "protocol/bytes.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace glcave::fdp {
namespace {

// Byte offsets of the common header (docs/protocol.md, "Datagram header").
constexpr size_t kOffFlags = 6;
constexpr size_t kOffPacket = 16;
constexpr size_t kOffBodyLen = 28;

// ---- CRC32C -------------------------------------------------------------------------

struct CrcTables {
  uint32_t t[8][256];
  CrcTables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0x82F63B78u & (0u - (c & 1u)));
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
};

uint32_t crc32cSoftware(const uint8_t* p, size_t n, uint32_t crc) {
  static const CrcTables tables;
  const auto& t = tables.t;
  while (n >= 8) {  // slicing-by-8
    uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;
    crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
          t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n--) crc = (crc >> 8) ^ t[0][(crc ^ *p++) & 0xFF];
  return crc;
}

#if defined(__x86_64__)
// The crc32 instruction has a latency of 3 cycles and a throughput of 1: one chain over a
// buffer runs at a third of its speed. Blocks of 3 lanes are summed in three independent
// chains and joined with the shift operator below. Long lanes spread the cost of the join
// over more bytes (shorter ones than kCrcLane measured no faster than the single chain).
constexpr size_t kCrcLaneLong = 2048, kCrcLane = 128;

// CRC (raw: no pre/post inversion) of `s` followed by `zeros` zero bytes. It is linear in
// s, so four byte-indexed tables give it in four lookups.
struct CrcShift {
  uint32_t t[4][256];
  explicit CrcShift(size_t zeros) {
    static const CrcTables tables;
    for (int k = 0; k < 4; ++k)
      for (uint32_t b = 0; b < 256; ++b) {
        uint32_t c = b << (8 * k);
        for (size_t i = 0; i < zeros; ++i) c = (c >> 8) ^ tables.t[0][c & 0xFF];
        t[k][b] = c;
      }
  }
  // The shift by `times` x by.zeros bytes, composed from `by` (cheap to build).
  CrcShift(const CrcShift& by, int times) {
    for (int k = 0; k < 4; ++k)
      for (uint32_t b = 0; b < 256; ++b) {
        uint32_t c = b << (8 * k);
        for (int i = 0; i < times; ++i) c = by(c);
        t[k][b] = c;
      }
  }
  uint32_t operator()(uint32_t c) const {
    return t[0][c & 0xFF] ^ t[1][(c >> 8) & 0xFF] ^ t[2][(c >> 16) & 0xFF] ^ t[3][c >> 24];
  }
};

// Consumes whole blocks of 3 x Lane bytes from (p, n).
template <size_t Lane>
__attribute__((target("sse4.2"))) inline uint64_t crcLanes(uint64_t c, const uint8_t*& pos,
                                                           size_t& left, const CrcShift& shift) {
  const uint8_t* p = pos;  // locals: the loop keeps them in registers
  size_t n = left;
  while (n >= 3 * Lane) {
    // raw(c, A B C) = shift(shift(raw(c, A)) ^ raw(0, B)) ^ raw(0, C)
    uint64_t c1 = 0, c2 = 0;
    for (size_t i = 0; i < Lane; i += 8) {
      uint64_t a, b, d;
      std::memcpy(&a, p + i, 8);
      std::memcpy(&b, p + Lane + i, 8);
      std::memcpy(&d, p + 2 * Lane + i, 8);
      c = _mm_crc32_u64(c, a);
      c1 = _mm_crc32_u64(c1, b);
      c2 = _mm_crc32_u64(c2, d);
    }
    c = shift(shift(static_cast<uint32_t>(c)) ^ static_cast<uint32_t>(c1)) ^
        static_cast<uint32_t>(c2);
    p += 3 * Lane;
    n -= 3 * Lane;
  }
  pos = p;
  left = n;
  return c;
}

// The serial end of every hardware path: 8 bytes per crc32 instruction, then single bytes.
__attribute__((target("sse4.2"))) inline uint32_t crcSerialTail(uint64_t c, const uint8_t* p,
                                                                size_t n) {
  while (n >= 8) {
    uint64_t v;
    std::memcpy(&v, p, 8);
    c = _mm_crc32_u64(c, v);
    p += 8;
    n -= 8;
  }
  uint32_t c32 = static_cast<uint32_t>(c);
  while (n--) c32 = _mm_crc32_u8(c32, *p++);
  return c32;
}

__attribute__((target("sse4.2"))) uint32_t crc32cHardware(const uint8_t* p, size_t n,
                                                          uint32_t crc) {
  static const CrcShift shift(kCrcLane);
  static const CrcShift shift_long(shift, kCrcLaneLong / kCrcLane);
  uint64_t c = crc;
  c = crcLanes<kCrcLaneLong>(c, p, n, shift_long);
  c = crcLanes<kCrcLane>(c, p, n, shift);
  return crcSerialTail(c, p, n);
}
bool haveSse42() {
  static const bool have = __builtin_cpu_supports("sse4.2");
  return have;
}

// With a carry-less multiply the lanes can have any length: a 1 400-byte datagram is cut
// into three lanes of ~456 bytes (instead of three 128-byte blocks and a serial tail of
// ~250 bytes), and joining costs two independent multiplies instead of chained lookups.
//
// In the bit-reflected representation the crc32 instruction applied to a 64-bit v with a
// zero state gives v(x) * x^32 mod P, and the carry-less product of two 32-bit values a, b
// read as a 64-bit value is a(x) * b(x) * x. So crc32(0, clmul(c, K)) = c * K * x^33 mod P,
// which is c shifted over L bytes (c * x^(8L) mod P) when K = x^(8L - 33) mod P.
constexpr size_t kClmulLongLane = 2048;  // lanes while at least 3 x this remain
constexpr size_t kClmulMaxWords = 2 * kClmulLongLane / 8;

struct ClmulConstants {
  uint32_t k[kClmulMaxWords + 1];  // k[i] = x^(64 i - 33) mod P, i >= 1
  ClmulConstants() {
    auto timesX = [](uint32_t a) { return (a >> 1) ^ (0x82F63B78u & (0u - (a & 1u))); };
    uint32_t a = 0x80000000u;  // x^0
    for (int e = 0; e < 31; ++e) a = timesX(a);
    k[0] = 0;
    k[1] = a;
    for (size_t i = 2; i <= kClmulMaxWords; ++i) {
      for (int e = 0; e < 64; ++e) a = timesX(a);
      k[i] = a;
    }
  }
};

__attribute__((target("sse4.2,pclmul"))) inline uint64_t clmulShift(uint64_t c, uint32_t k) {
  __m128i prod = _mm_clmulepi64_si128(_mm_cvtsi64_si128(static_cast<int64_t>(c & 0xFFFFFFFFu)),
                                      _mm_cvtsi32_si128(static_cast<int>(k)), 0);
  return _mm_crc32_u64(0, static_cast<uint64_t>(_mm_cvtsi128_si64(prod)));
}

// Three chains over lanes of `words` 8-byte words at p, p + lane, p + 2 lane, joined.
__attribute__((target("sse4.2,pclmul"))) inline uint64_t clmulBlock(uint64_t c, const uint8_t* p,
                                                                    size_t words,
                                                                    const ClmulConstants& k) {
  const size_t lane = 8 * words;
  uint64_t c1 = 0, c2 = 0;
  for (size_t i = 0; i < lane; i += 8) {
    uint64_t a, b, d;
    std::memcpy(&a, p + i, 8);
    std::memcpy(&b, p + lane + i, 8);
    std::memcpy(&d, p + 2 * lane + i, 8);
    c = _mm_crc32_u64(c, a);
    c1 = _mm_crc32_u64(c1, b);
    c2 = _mm_crc32_u64(c2, d);
  }
  // raw(c, A B C) = c_A * x^(16 words) + c_B * x^(8 words) + c_C
  return clmulShift(c, k.k[2 * words]) ^ clmulShift(c1, k.k[words]) ^ c2;
}

__attribute__((target("sse4.2,pclmul"))) uint32_t crc32cClmul(const uint8_t* p, size_t n,
                                                              uint32_t crc) {
  static const ClmulConstants k;
  uint64_t c = crc;
  while (n >= 3 * kClmulLongLane) {
    c = clmulBlock(c, p, kClmulLongLane / 8, k);
    p += 3 * kClmulLongLane;
    n -= 3 * kClmulLongLane;
  }
  // What is left (< 6 KiB) in one block of three equal lanes; below 3 x 32 bytes the join
  // costs more than the serial chain.
  if (n >= 96) {
    size_t words = n / 24;
    c = clmulBlock(c, p, words, k);
    p += 24 * words;
    n -= 24 * words;
  }
  return crcSerialTail(c, p, n);
}
bool haveClmul() {
  static const bool have = __builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("pclmul");
  return have;
}

// Folding with 512-bit carry-less multiplies (VPCLMULQDQ): the buffer is read as 128-bit
// chunks; a chunk X = X0 x^64 + X1 (X0 its first 8 bytes) that lies d bytes before another
// is replaced by X x^(8d) mod P, XORed into that one, which leaves the CRC unchanged. In the
// reflected representation with 32-bit constants in the low half of a 64-bit lane,
// clmul(X0, K) = X0 K x^33, so the two constants for a distance d are x^(8d+31) mod P (for
// X0) and x^(8d-33) mod P (for X1). Four 512-bit accumulators take 256 bytes per step; they
// are folded into one 128-bit chunk, whose CRC (two crc32 instructions) is the CRC of all
// that was folded, and the last bytes go through the crc32 chain.
uint32_t xPowMod(size_t n) {  // x^n mod P, reflected
  uint32_t a = 0x80000000u;
  while (n--) a = (a >> 1) ^ (0x82F63B78u & (0u - (a & 1u)));
  return a;
}

struct FoldConstants {
  // For distances of 16, 32, 48, 64, 128, 192 and 256 bytes: {x^(8d+31), x^(8d-33)} mod P.
  __m128i d16, d32, d48, d64, d128, d192, d256;
  FoldConstants()
      : d16(make(16)),
        d32(make(32)),
        d48(make(48)),
        d64(make(64)),
        d128(make(128)),
        d192(make(192)),
        d256(make(256)) {}
  static __m128i make(size_t d) {
    return _mm_set_epi64x(static_cast<int64_t>(xPowMod(8 * d - 33)),
                          static_cast<int64_t>(xPowMod(8 * d + 31)));
  }
};

#define GLCAVE_FOLD_TARGET __attribute__((target("avx512f,avx512vl,vpclmulqdq,pclmul,sse4.2")))

// (The masked forms: the plain broadcast and extract leave GCC 12 warning about its own
// headers' undefined vectors.)
GLCAVE_FOLD_TARGET inline __m512i wide(__m128i k) {
  return _mm512_maskz_broadcast_i32x4(0xFFFF, k);
}
GLCAVE_FOLD_TARGET inline __m512i fold512(__m512i x, __m512i k, __m512i next) {
  return _mm512_ternarylogic_epi64(_mm512_clmulepi64_epi128(x, k, 0x00),
                                   _mm512_clmulepi64_epi128(x, k, 0x11), next, 0x96);
}
GLCAVE_FOLD_TARGET inline __m128i fold128(__m128i x, __m128i k, __m128i next) {
  return _mm_ternarylogic_epi64(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11),
                                next, 0x96);
}

GLCAVE_FOLD_TARGET uint32_t crc32cFold(const uint8_t* p, size_t n, uint32_t crc) {
  if (n < 256) return crc32cClmul(p, n, crc);
  static const FoldConstants k;
  // The start value enters as the first 4 bytes XORed with it.
  __m512i x0 = _mm512_xor_si512(_mm512_loadu_si512(p),
                                _mm512_zextsi128_si512(_mm_cvtsi32_si128(static_cast<int>(crc))));
  __m512i x1 = _mm512_loadu_si512(p + 64);
  __m512i x2 = _mm512_loadu_si512(p + 128);
  __m512i x3 = _mm512_loadu_si512(p + 192);
  p += 256;
  n -= 256;
  const __m512i k256 = wide(k.d256);
  while (n >= 256) {
    x0 = fold512(x0, k256, _mm512_loadu_si512(p));
    x1 = fold512(x1, k256, _mm512_loadu_si512(p + 64));
    x2 = fold512(x2, k256, _mm512_loadu_si512(p + 128));
    x3 = fold512(x3, k256, _mm512_loadu_si512(p + 192));
    p += 256;
    n -= 256;
  }
  // Four accumulators into the last one (x0 lies 192 bytes before x3, x1 128, x2 64).
  x3 = fold512(x0, wide(k.d192), x3);
  x3 = fold512(x1, wide(k.d128), x3);
  x3 = fold512(x2, wide(k.d64), x3);
  const __m512i k64 = wide(k.d64);
  while (n >= 64) {
    x3 = fold512(x3, k64, _mm512_loadu_si512(p));
    p += 64;
    n -= 64;
  }
  // The four 128-bit lanes into the last (48, 32 and 16 bytes before it).
  __m128i r = _mm512_maskz_extracti32x4_epi32(0xF, x3, 3);
  r = fold128(_mm512_maskz_extracti32x4_epi32(0xF, x3, 0), k.d48, r);
  r = fold128(_mm512_maskz_extracti32x4_epi32(0xF, x3, 1), k.d32, r);
  r = fold128(_mm512_maskz_extracti32x4_epi32(0xF, x3, 2), k.d16, r);
  while (n >= 16) {
    r = fold128(r, k.d16, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    p += 16;
    n -= 16;
  }
  uint64_t c = _mm_crc32_u64(0, static_cast<uint64_t>(_mm_cvtsi128_si64(r)));
  c = _mm_crc32_u64(c, static_cast<uint64_t>(_mm_extract_epi64(r, 1)));
  return crcSerialTail(c, p, n);  // fewer than 16 bytes
}
#undef GLCAVE_FOLD_TARGET

bool haveFold() {
  static const bool have = haveClmul() && __builtin_cpu_supports("avx512f") &&
                           __builtin_cpu_supports("avx512vl") &&
                           __builtin_cpu_supports("vpclmulqdq");
  return have;
}
#endif

// ---- sealing ------------------------------------------------------------------------

void mac(std::span<const uint8_t> covered, const Key& key, uint8_t* out) {
  [[maybe_unused]] static const int sodium_ready = sodium_init();
  crypto_generichash(out, kMacSize, covered.data(), covered.size(), key.data(), key.size());
}

size_t beginDatagram(const Header& h, const Key* key, std::vector<uint8_t>& out) {
  size_t start = out.size();
  ByteWriter w(out);
  w.u32(kMagic);
  w.u8(kVersion);
  w.u8(static_cast<uint8_t>(h.type));
  w.u16(static_cast<uint16_t>((h.flags & ~kFlagAuth) | (key ? kFlagAuth : 0)));
  w.u32(h.session);
  w.u32(h.source);
  w.u64(h.packet);
  w.u32(h.dest);
  w.u16(0);  // body length, patched by seal()
  w.u16(0);  // reserved
  return start;
}

// Patches the body length and appends the trailer over [start, end).
void seal(size_t start, const Key* key, std::vector<uint8_t>& out, bool compute = true) {
  size_t body = out.size() - start - kHeaderSize;
  ByteWriter(out).patchU16(start + kOffBodyLen, static_cast<uint16_t>(body));
  if (!compute) {
    out.resize(out.size() + trailerSize(key), 0);
    return;
  }
  std::span<const uint8_t> covered(out.data() + start, out.size() - start);
  if (key) {
    uint8_t tag[kMacSize];
    mac(covered, *key, tag);
    out.insert(out.end(), tag, tag + kMacSize);
  } else {
    uint32_t c = crc32c(covered);
    ByteWriter(out).u32(c);
  }
}

bool parseBody(Datagram& d, ByteReader& r) {
  switch (d.header.type) {
    case Type::kData:
      d.data.seq = r.u32();
      d.data.msg_id = r.u32();
      d.data.frag_index = r.u32();
      d.data.frag_count = r.u32();
      d.data.payload = r.rest();
      return r.ok() && d.data.frag_count > 0 && d.data.frag_index < d.data.frag_count;
    case Type::kAck:
      d.ack.next_expected = r.u32();
      d.ack.limit = r.u32();
      return r.ok() && seqLessEq(d.ack.next_expected, d.ack.limit);
    case Type::kNack: {
      uint16_t n = r.u16();
      if (!r.ok() || n == 0 || n > kMaxNackRanges) return false;
      d.nack.ranges.resize(n);
      for (auto& range : d.nack.ranges) {
        range.first = r.u32();
        range.count = r.u16();
        if (r.ok() && range.count == 0) return false;
      }
      return r.ok();
    }
    case Type::kHeartbeat:
      d.heartbeat.next_seq = r.u32();
      d.heartbeat.oldest = r.u32();
      return r.ok() && seqLessEq(d.heartbeat.oldest, d.heartbeat.next_seq);
    case Type::kJoin:
      d.join.window_bytes = r.u32();
      d.join.name = r.str16();
      return r.ok();
    case Type::kWelcome:
      d.welcome.start_seq = r.u32();
      d.welcome.datagram_size = r.u32();
      d.welcome.max_message = r.u32();
      d.welcome.name = r.str16();
      return r.ok() && d.welcome.datagram_size >= kMinDatagramSize &&
             d.welcome.datagram_size <= kMaxDatagramSize;
    case Type::kLeave:
      d.leave.reason = r.str16();
      return r.ok();
    case Type::kOob:
      d.oob.payload = r.rest();
      return r.ok();
  }
  return false;
}

}  // namespace

const char* parseErrorName(ParseError e) {
  switch (e) {
    case ParseError::kNone:
      return "none";
    case ParseError::kTooShort:
      return "too short";
    case ParseError::kBadMagic:
      return "bad magic";
    case ParseError::kBadVersion:
      return "unsupported version";
    case ParseError::kBadType:
      return "unknown type";
    case ParseError::kBadLength:
      return "length mismatch";
    case ParseError::kBadCrc:
      return "CRC mismatch";
    case ParseError::kBadMac:
      return "MAC mismatch";
    case ParseError::kAuthMissing:
      return "unauthenticated datagram while a key is set";
    case ParseError::kAuthUnexpected:
      return "authenticated datagram while no key is set";
    case ParseError::kBadBody:
      return "malformed body";
  }
  return "?";
}

uint32_t crc32c(std::span<const uint8_t> bytes, uint32_t crc) {
  crc = ~crc;
#if defined(__x86_64__)
  if (haveFold()) return ~crc32cFold(bytes.data(), bytes.size(), crc);
  if (haveClmul()) return ~crc32cClmul(bytes.data(), bytes.size(), crc);
  if (haveSse42()) return ~crc32cHardware(bytes.data(), bytes.size(), crc);
#endif
  return ~crc32cSoftware(bytes.data(), bytes.size(), crc);
}

bool crc32cAvailable(CrcImpl impl) {
  switch (impl) {
    case CrcImpl::kPortable:
      return true;
#if defined(__x86_64__)
    case CrcImpl::kSse42:
      return haveSse42();
    case CrcImpl::kSse42Clmul:
      return haveClmul();
    case CrcImpl::kAvx512Fold:
      return haveFold();
#endif
    default:
      return false;
  }
}

uint32_t crc32cWith(CrcImpl impl, std::span<const uint8_t> bytes, uint32_t crc) {
  crc = ~crc;
#if defined(__x86_64__)
  if (impl == CrcImpl::kAvx512Fold && haveFold())
    return ~crc32cFold(bytes.data(), bytes.size(), crc);
  if (impl == CrcImpl::kSse42Clmul && haveClmul())
    return ~crc32cClmul(bytes.data(), bytes.size(), crc);
  if (impl == CrcImpl::kSse42 && haveSse42())
    return ~crc32cHardware(bytes.data(), bytes.size(), crc);
#endif
  return ~crc32cSoftware(bytes.data(), bytes.size(), crc);
}

std::optional<Datagram> parse(std::span<const uint8_t> bytes, const Key* key, ParseError* error,
                              size_t* offset) {
  Datagram d;
  if (!parseInto(bytes, key, d, error, offset)) return std::nullopt;
  return d;
}

bool parseInto(std::span<const uint8_t> bytes, const Key* key, Datagram& d, ParseError* error,
               size_t* offset) {
  auto fail = [&](ParseError e, size_t at) {
    if (error) *error = e;
    if (offset) *offset = at;
    return false;
  };
  if (bytes.size() < kHeaderSize + kCrcSize) return fail(ParseError::kTooShort, bytes.size());
  ByteReader r(bytes);
  if (r.u32() != kMagic) return fail(ParseError::kBadMagic, 0);
  if (r.u8() != kVersion) return fail(ParseError::kBadVersion, 4);
  uint8_t type = r.u8();
  if (type < static_cast<uint8_t>(Type::kData) || type > static_cast<uint8_t>(Type::kOob))
    return fail(ParseError::kBadType, 5);
  d.header = Header{};
  d.header.type = static_cast<Type>(type);
  d.header.flags = r.u16();
  d.header.session = r.u32();
  d.header.source = r.u32();
  d.header.packet = r.u64();
  d.header.dest = r.u32();
  uint16_t body_len = r.u16();
  r.u16();  // reserved

  bool authed = d.header.flags & kFlagAuth;
  if (key && !authed) return fail(ParseError::kAuthMissing, kOffFlags);
  if (!key && authed) return fail(ParseError::kAuthUnexpected, kOffFlags);
  size_t trailer = trailerSize(key);
  if (bytes.size() != kHeaderSize + body_len + trailer) return fail(ParseError::kBadLength, 28);

  std::span<const uint8_t> covered = bytes.first(kHeaderSize + body_len);
  const uint8_t* tag = bytes.data() + covered.size();
  if (key) {
    uint8_t want[kMacSize];
    mac(covered, *key, want);
    if (sodium_memcmp(want, tag, kMacSize) != 0) return fail(ParseError::kBadMac, covered.size());
  } else {
    uint32_t got = static_cast<uint32_t>(tag[0]) | static_cast<uint32_t>(tag[1]) << 8 |
                   static_cast<uint32_t>(tag[2]) << 16 | static_cast<uint32_t>(tag[3]) << 24;
    if (crc32c(covered) != got) return fail(ParseError::kBadCrc, covered.size());
  }

  ByteReader body(bytes.subspan(kHeaderSize, body_len));
  if (!parseBody(d, body) || body.remaining() != 0)
    return fail(ParseError::kBadBody, kHeaderSize + (body.ok() ? body.pos() : body.failedAt()));
  return true;
}

void encodeData(Header h, const DataBody& b, const Key* key, std::vector<uint8_t>& out,
                bool compute_trailer) {
  h.type = Type::kData;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u32(b.seq);
  w.u32(b.msg_id);
  w.u32(b.frag_index);
  w.u32(b.frag_count);
  w.bytes(b.payload);
  seal(s, key, out, compute_trailer);
}

void encodeAck(Header h, const AckBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kAck;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u32(b.next_expected);
  w.u32(b.limit);
  seal(s, key, out);
}

void encodeNack(Header h, const NackBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kNack;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u16(static_cast<uint16_t>(b.ranges.size()));
  for (const auto& r : b.ranges) {
    w.u32(r.first);
    w.u16(r.count);
  }
  seal(s, key, out);
}

void encodeHeartbeat(Header h, const HeartbeatBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kHeartbeat;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u32(b.next_seq);
  w.u32(b.oldest);
  seal(s, key, out);
}

void encodeJoin(Header h, const JoinBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kJoin;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u32(b.window_bytes);
  w.str16(b.name);
  seal(s, key, out);
}

void encodeWelcome(Header h, const WelcomeBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kWelcome;
  size_t s = beginDatagram(h, key, out);
  ByteWriter w(out);
  w.u32(b.start_seq);
  w.u32(b.datagram_size);
  w.u32(b.max_message);
  w.str16(b.name);
  seal(s, key, out);
}

void encodeLeave(Header h, const LeaveBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kLeave;
  size_t s = beginDatagram(h, key, out);
  ByteWriter(out).str16(b.reason);
  seal(s, key, out);
}

void encodeOob(Header h, const OobBody& b, const Key* key, std::vector<uint8_t>& out) {
  h.type = Type::kOob;
  size_t s = beginDatagram(h, key, out);
  ByteWriter(out).bytes(b.payload);
  seal(s, key, out);
}

void restamp(std::span<uint8_t> dg, uint64_t packet, uint16_t add_flags, const Key* key) {
  for (int i = 0; i < 8; ++i) dg[kOffPacket + i] = static_cast<uint8_t>(packet >> (8 * i));
  uint16_t flags = static_cast<uint16_t>(dg[kOffFlags] | dg[kOffFlags + 1] << 8);
  flags = static_cast<uint16_t>(flags | add_flags);
  dg[kOffFlags] = static_cast<uint8_t>(flags);
  dg[kOffFlags + 1] = static_cast<uint8_t>(flags >> 8);
  size_t trailer = trailerSize(key);
  auto covered = dg.first(dg.size() - trailer);
  uint8_t* tag = dg.data() + covered.size();
  if (key) {
    mac(covered, *key, tag);
  } else {
    uint32_t c = crc32c(covered);
    for (int i = 0; i < 4; ++i) tag[i] = static_cast<uint8_t>(c >> (8 * i));
  }
}

void ReplayWindow::startAt(uint64_t packet) {
  highest_ = packet;
  any_ = true;
  seen_.fill(~0ull);
}

bool ReplayWindow::accept(uint64_t packet) {
  if (!any_ || packet > highest_) {
    uint64_t shift = any_ ? packet - highest_ : kBits;
    if (shift >= kBits) {
      seen_.fill(0);
    } else {
      // Clear the bits of the numbers the window slides over.
      for (uint64_t p = highest_ + 1; p <= packet; ++p)
        seen_[(p % kBits) / 64] &= ~(1ull << (p % 64));
    }
    highest_ = packet;
    any_ = true;
    seen_[(packet % kBits) / 64] |= 1ull << (packet % 64);
    return true;
  }
  if (highest_ - packet >= kBits) return false;  // too old to tell: treat as a replay
  uint64_t& word = seen_[(packet % kBits) / 64];
  uint64_t bit = 1ull << (packet % 64);
  if (word & bit) return false;
  word |= bit;
  return true;
}

}  // namespace glcave::fdp
