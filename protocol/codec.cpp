#include "protocol/codec.h"

#include <lz4.h>
#include <zlib.h>
#include <zstd.h>
#include <zstd_errors.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace glcave::noglp {
namespace {

constexpr std::string_view kAllowedForms =
    "allowed: none, lz4, zlib, zlib:1..zlib:9, zstd, zstd:1..zstd:19";

void setError(std::string* error, std::string text) {
  if (error) *error = std::move(text);
}

// Internal check (tier 1): a broken caller contract, not bad input.
[[noreturn]] void internalError(const char* what) {
  std::fprintf(stderr, "glcave internal error: codec: %s\n", what);
  std::abort();
}

int clampLevel(int level, int lo, int hi, int dflt) {
  if (level <= 0) return dflt;
  return std::clamp(level, lo, hi);
}

// ---- per-thread contexts, created on first use and reused for every batch ----
// The destructors leave the contexts empty: the main thread's thread_locals are destroyed
// before atexit handlers run, and the shim's atexit handler still compresses its last frame,
// so a use after destruction must create a new context, not touch a freed one.

struct ZstdContexts {
  ZSTD_CCtx* cctx = nullptr;
  ZSTD_DCtx* dctx = nullptr;
  ~ZstdContexts() {
    ZSTD_freeCCtx(cctx);
    ZSTD_freeDCtx(dctx);
    cctx = nullptr;
    dctx = nullptr;
  }
};
thread_local ZstdContexts t_zstd;

struct ZlibContexts {
  z_stream def{};
  z_stream inf{};
  bool def_ready = false;
  bool inf_ready = false;
  int def_level = -1;
  ~ZlibContexts() {
    if (def_ready) deflateEnd(&def);
    if (inf_ready) inflateEnd(&inf);
    def_ready = inf_ready = false;
  }
};
thread_local ZlibContexts t_zlib;

struct Lz4State {
  std::unique_ptr<char[]> state;
  ~Lz4State() { state.reset(); }
};
thread_local Lz4State t_lz4;

// zlib counts in uInt; feed it at most this many bytes per call.
constexpr size_t kZlibChunk = size_t{1} << 30;

void compressZlib(int level, std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  ZlibContexts& c = t_zlib;
  if (!c.def_ready) {
    if (deflateInit(&c.def, level) != Z_OK) internalError("deflateInit failed");
    c.def_ready = true;
    c.def_level = level;
  } else {
    deflateReset(&c.def);
    if (c.def_level != level) {
      if (deflateParams(&c.def, level, Z_DEFAULT_STRATEGY) != Z_OK)
        internalError("deflateParams failed");
      c.def_level = level;
    }
  }
  z_stream& z = c.def;
  const size_t base = out.size();
  out.resize(base + deflateBound(&z, static_cast<uLong>(in.size())));
  size_t produced = 0;
  size_t left_in = in.size();
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = 0;
  for (;;) {
    if (z.avail_in == 0 && left_in > 0) {
      const size_t take = std::min(left_in, kZlibChunk);
      z.avail_in = static_cast<uInt>(take);
      left_in -= take;
    }
    size_t cap = out.size() - base - produced;
    if (cap == 0) {
      out.resize(out.size() + out.size() / 2 + 65536);
      cap = out.size() - base - produced;
    }
    const uInt avail = static_cast<uInt>(std::min(cap, kZlibChunk));
    z.next_out = out.data() + base + produced;
    z.avail_out = avail;
    const int rc = deflate(&z, left_in == 0 ? Z_FINISH : Z_NO_FLUSH);
    produced += avail - z.avail_out;
    if (rc == Z_STREAM_END) break;
    if (rc != Z_OK && rc != Z_BUF_ERROR) internalError("deflate failed");
  }
  out.resize(base + produced);
}

void compressLz4(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  if (in.size() > LZ4_MAX_INPUT_SIZE) internalError("lz4 input larger than LZ4_MAX_INPUT_SIZE");
  if (!t_lz4.state) t_lz4.state = std::make_unique<char[]>(static_cast<size_t>(LZ4_sizeofState()));
  const int n = static_cast<int>(in.size());
  const int bound = LZ4_compressBound(n);
  const size_t base = out.size();
  out.resize(base + static_cast<size_t>(bound));
  const int written =
      LZ4_compress_fast_extState(t_lz4.state.get(), reinterpret_cast<const char*>(in.data()),
                                 reinterpret_cast<char*>(out.data() + base), n, bound, 1);
  if (written <= 0) internalError("LZ4_compress_fast_extState failed");
  out.resize(base + static_cast<size_t>(written));
}

void compressZstd(int level, std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  if (!t_zstd.cctx) t_zstd.cctx = ZSTD_createCCtx();
  if (!t_zstd.cctx) internalError("ZSTD_createCCtx failed");
  const size_t bound = ZSTD_compressBound(in.size());
  const size_t base = out.size();
  out.resize(base + bound);
  const size_t written =
      ZSTD_compressCCtx(t_zstd.cctx, out.data() + base, bound, in.data(), in.size(), level);
  if (ZSTD_isError(written)) internalError(ZSTD_getErrorName(written));
  out.resize(base + written);
}

// ---- decompression: each writes exactly raw_len bytes to dst or sets *error ----

bool decompressLz4(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, std::string* error) {
  if (in.size() > static_cast<size_t>(INT_MAX) || raw_len > LZ4_MAX_INPUT_SIZE) {
    setError(error, "lz4: input of " + std::to_string(in.size()) + " bytes or raw length " +
                        std::to_string(raw_len) + " is beyond what lz4 supports");
    return false;
  }
  const int n =
      LZ4_decompress_safe(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(dst),
                          static_cast<int>(in.size()), static_cast<int>(raw_len));
  if (n < 0) {
    setError(error, "lz4: corrupt or truncated data, or it decodes to more than the raw length " +
                        std::to_string(raw_len) + " (stopped near input offset " +
                        std::to_string(-(static_cast<long long>(n) + 1)) + " of " +
                        std::to_string(in.size()) + ")");
    return false;
  }
  if (static_cast<size_t>(n) != raw_len) {
    setError(error, "lz4: data decodes to " + std::to_string(n) + " bytes, raw length says " +
                        std::to_string(raw_len));
    return false;
  }
  return true;
}

bool decompressZlib(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, std::string* error) {
  if (in.size() > UINT_MAX || raw_len > UINT_MAX) {
    setError(error, "zlib: input or raw length beyond 4 GiB");
    return false;
  }
  ZlibContexts& c = t_zlib;
  if (!c.inf_ready) {
    if (inflateInit(&c.inf) != Z_OK) internalError("inflateInit failed");
    c.inf_ready = true;
  } else {
    inflateReset(&c.inf);
  }
  z_stream& z = c.inf;
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = dst;
  z.avail_out = static_cast<uInt>(raw_len);
  // Once dst is full, one scratch byte tells "exactly raw_len" from "more than raw_len".
  uint8_t scratch = 0;
  bool in_scratch = false;
  for (;;) {
    const int rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) break;
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR) {
      setError(error, std::string("zlib: corrupt data (") + (z.msg ? z.msg : "no detail") +
                          ") near input offset " + std::to_string(in.size() - z.avail_in) + " of " +
                          std::to_string(in.size()));
      return false;
    }
    if (z.avail_out == 0) {
      if (in_scratch) {
        setError(error,
                 "zlib: data decodes to more than the raw length " + std::to_string(raw_len));
        return false;
      }
      in_scratch = true;
      z.next_out = &scratch;
      z.avail_out = 1;
      continue;
    }
    if (z.avail_in == 0) {
      const size_t got = in_scratch ? raw_len : raw_len - z.avail_out;
      setError(error, "zlib: truncated data: stream ends after " + std::to_string(in.size()) +
                          " input bytes with " + std::to_string(got) + " of " +
                          std::to_string(raw_len) + " raw bytes decoded");
      return false;
    }
  }
  if (in_scratch && z.avail_out == 0) {
    setError(error, "zlib: data decodes to more than the raw length " + std::to_string(raw_len));
    return false;
  }
  const size_t got = in_scratch ? raw_len : raw_len - z.avail_out;
  if (got != raw_len) {
    setError(error, "zlib: data decodes to " + std::to_string(got) + " bytes, raw length says " +
                        std::to_string(raw_len));
    return false;
  }
  if (z.avail_in != 0) {
    setError(error, "zlib: " + std::to_string(z.avail_in) +
                        " unexpected bytes after the end of the stream at input offset " +
                        std::to_string(in.size() - z.avail_in));
    return false;
  }
  return true;
}

bool decompressZstd(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, std::string* error) {
  if (!t_zstd.dctx) t_zstd.dctx = ZSTD_createDCtx();
  if (!t_zstd.dctx) internalError("ZSTD_createDCtx failed");
  const size_t n = ZSTD_decompressDCtx(t_zstd.dctx, dst, raw_len, in.data(), in.size());
  if (ZSTD_isError(n)) {
    if (ZSTD_getErrorCode(n) == ZSTD_error_dstSize_tooSmall) {
      setError(error, "zstd: data decodes to more than the raw length " + std::to_string(raw_len));
    } else {
      setError(error, std::string("zstd: corrupt or truncated data (") + ZSTD_getErrorName(n) +
                          "), " + std::to_string(in.size()) + " input bytes");
    }
    return false;
  }
  if (n != raw_len) {
    setError(error, "zstd: data decodes to " + std::to_string(n) + " bytes, raw length says " +
                        std::to_string(raw_len));
    return false;
  }
  return true;
}

// Rejects raw lengths the compressed bytes cannot produce: LZ4 and deflate expand at most
// about 255 and 1032 times; a single zstd frame states its content size.
bool plausible(Codec codec, std::span<const uint8_t> in, size_t raw_len, std::string* error) {
  const std::string name(codecIdName(codec));
  size_t limit = SIZE_MAX;
  if (codec == Codec::kLz4) limit = in.size() * 255 + 64;
  if (codec == Codec::kZlib) limit = in.size() * 1032 + 64;
  if (raw_len > limit) {
    setError(error, name + ": raw length " + std::to_string(raw_len) + " is impossible for " +
                        std::to_string(in.size()) + " bytes of " + name + " data");
    return false;
  }
  if (codec != Codec::kZstd) return true;
  const size_t frame_size = ZSTD_findFrameCompressedSize(in.data(), in.size());
  if (ZSTD_isError(frame_size)) {
    setError(error, std::string("zstd: corrupt or truncated data (") +
                        ZSTD_getErrorName(frame_size) + "), " + std::to_string(in.size()) +
                        " input bytes");
    return false;
  }
  const unsigned long long content = ZSTD_getFrameContentSize(in.data(), in.size());
  if (content == ZSTD_CONTENTSIZE_UNKNOWN || content == ZSTD_CONTENTSIZE_ERROR) return true;
  if (content > raw_len || (frame_size == in.size() && content != raw_len)) {
    setError(error, "zstd: frame holds " + std::to_string(content) + " bytes, raw length says " +
                        std::to_string(raw_len));
    return false;
  }
  return true;
}

}  // namespace

bool isKnownCodec(uint8_t id) {
  return id <= static_cast<uint8_t>(Codec::kZstd);
}

std::string_view codecIdName(Codec codec) {
  switch (codec) {
    case Codec::kNone:
      return "none";
    case Codec::kLz4:
      return "lz4";
    case Codec::kZlib:
      return "zlib";
    case Codec::kZstd:
      return "zstd";
  }
  return "unknown";
}

std::optional<CodecSpec> parseCodecSpec(std::string_view text, std::string* error) {
  const size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  auto fail = [&](std::string_view why) -> std::optional<CodecSpec> {
    setError(error, "codec \"" + std::string(text) + "\": " + std::string(why) + "; " +
                        std::string(kAllowedForms));
    return std::nullopt;
  };
  CodecSpec spec;
  int lo = 0, hi = 0;
  if (name == "none") {
    spec.codec = Codec::kNone;
  } else if (name == "lz4") {
    spec.codec = Codec::kLz4;
  } else if (name == "zlib") {
    spec = {Codec::kZlib, kZlibDefaultLevel};
    lo = kZlibMinLevel;
    hi = kZlibMaxLevel;
  } else if (name == "zstd") {
    spec = {Codec::kZstd, kZstdDefaultLevel};
    lo = kZstdMinLevel;
    hi = kZstdMaxLevel;
  } else {
    return fail("unknown codec name");
  }
  if (colon == std::string_view::npos) return spec;
  if (hi == 0) return fail("this codec takes no level");
  const std::string_view digits = text.substr(colon + 1);
  int level = 0;
  const char* first = digits.data();
  const char* last = digits.data() + digits.size();
  if (digits.empty() || digits.size() > 2 || digits[0] < '0' || digits[0] > '9') {
    return fail("level must be a number " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  const auto [ptr, ec] = std::from_chars(first, last, level);
  if (ec != std::errc() || ptr != last || level < lo || level > hi) {
    return fail("level must be a number " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  spec.level = level;
  return spec;
}

std::string codecName(CodecSpec spec) {
  std::string name(codecIdName(spec.codec));
  if ((spec.codec == Codec::kZlib || spec.codec == Codec::kZstd) && spec.level > 0) {
    name += ':' + std::to_string(spec.level);
  }
  return name;
}

void compress(CodecSpec spec, std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  switch (spec.codec) {
    case Codec::kNone:
      out.insert(out.end(), in.begin(), in.end());
      return;
    case Codec::kLz4:
      compressLz4(in, out);
      return;
    case Codec::kZlib:
      compressZlib(clampLevel(spec.level, kZlibMinLevel, kZlibMaxLevel, kZlibDefaultLevel), in,
                   out);
      return;
    case Codec::kZstd:
      compressZstd(clampLevel(spec.level, kZstdMinLevel, kZstdMaxLevel, kZstdDefaultLevel), in,
                   out);
      return;
  }
  internalError("compress: unknown codec id");
}

bool decompress(Codec codec, std::span<const uint8_t> in, size_t raw_len, std::vector<uint8_t>& out,
                std::string* error) {
  if (!isKnownCodec(static_cast<uint8_t>(codec))) {
    setError(error, "unknown codec id " + std::to_string(static_cast<unsigned>(codec)) +
                        " (known: 0 none, 1 lz4, 2 zlib, 3 zstd)");
    return false;
  }
  if (codec == Codec::kNone) {
    if (in.size() != raw_len) {
      setError(error, "none: payload is " + std::to_string(in.size()) + " bytes, raw length says " +
                          std::to_string(raw_len));
      return false;
    }
    out.insert(out.end(), in.begin(), in.end());
    return true;
  }
  if (in.empty()) {
    setError(error, std::string(codecIdName(codec)) + ": empty payload for raw length " +
                        std::to_string(raw_len));
    return false;
  }
  // Cheap checks first, so that a bad raw length costs no allocation.
  if (!plausible(codec, in, raw_len, error)) return false;
  const size_t base = out.size();
  out.resize(base + raw_len);
  // Codecs get a valid pointer even for raw_len 0.
  uint8_t dummy = 0;
  uint8_t* dst = raw_len ? out.data() + base : &dummy;
  bool ok = false;
  switch (codec) {
    case Codec::kLz4:
      ok = decompressLz4(in, dst, raw_len, error);
      break;
    case Codec::kZlib:
      ok = decompressZlib(in, dst, raw_len, error);
      break;
    case Codec::kZstd:
      ok = decompressZstd(in, dst, raw_len, error);
      break;
    case Codec::kNone:
      break;
  }
  if (!ok) out.resize(base);
  return ok;
}

}  // namespace glcave::noglp
