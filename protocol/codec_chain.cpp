#include "protocol/codec_chain.h"

#include <lz4.h>
#include <zlib.h>
#include <zstd.h>
#include <zstd_errors.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace glcave::noglp {
namespace {

constexpr size_t kLz4Window = 64 * 1024;
constexpr size_t kLz4Ring = 1024 * 1024 + kLz4Window;
// Every Z_SYNC_FLUSH ends with an empty stored block whose last four bytes are these; they
// are left off the wire and put back by the decoder (as RFC 7692 does).
constexpr uint8_t kSyncTail[4] = {0x00, 0x00, 0xFF, 0xFF};

void setError(std::string* error, std::string text) {
  if (error) *error = std::move(text);
}

[[noreturn]] void internalError(const char* what) {
  std::fprintf(stderr, "glcave internal error: chained codec: %s\n", what);
  std::abort();
}

int levelFor(CodecSpec spec) {
  if (spec.codec == Codec::kZlib)
    return spec.level <= 0 ? kZlibDefaultLevel
                           : std::clamp(spec.level, kZlibMinLevel, kZlibMaxLevel);
  if (spec.codec == Codec::kZstd)
    return spec.level <= 0 ? kZstdDefaultLevel
                           : std::clamp(spec.level, kZstdMinLevel, kZstdMaxLevel);
  return 0;
}

// Keeps the last kLz4Window bytes of `history` followed by `add`.
void keepTail(std::vector<uint8_t>& history, const uint8_t* add, size_t n) {
  if (n >= kLz4Window) {
    history.assign(add + n - kLz4Window, add + n);
    return;
  }
  history.insert(history.end(), add, add + n);
  if (history.size() > kLz4Window)
    history.erase(history.begin(), history.end() - static_cast<long>(kLz4Window));
}

}  // namespace

bool canChain(Codec codec) {
  return codec == Codec::kLz4 || codec == Codec::kZlib || codec == Codec::kZstd;
}

uint32_t payloadCheck(std::span<const uint8_t> bytes) {
  uLong crc = crc32_z(0L, Z_NULL, 0);
  return static_cast<uint32_t>(crc32_z(crc, bytes.data(), bytes.size()));
}

// ---- compression ----

struct ChainCompressor::State {
  CodecSpec spec;
  bool fresh = true;
  LZ4_stream_t* lz4 = nullptr;
  std::vector<uint8_t> lz4_ring;  // the chain's last bytes, contiguous
  size_t lz4_end = 0;             // where they end in lz4_ring
  z_stream def{};
  bool def_ready = false;
  ZSTD_CCtx* zstd = nullptr;

  ~State() {
    if (lz4) LZ4_freeStream(lz4);
    if (def_ready) deflateEnd(&def);
    ZSTD_freeCCtx(zstd);
  }

  // lz4 refers to earlier bytes only where they stay at their address: each batch is copied
  // into lz4_ring right after the chain's bytes before it (lz4's "prefix" mode). When the
  // ring is full, its last 64 KiB move to the front and are indexed again.
  void lz4Batch(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
    if (in.size() > LZ4_MAX_INPUT_SIZE) internalError("lz4 input larger than LZ4_MAX_INPUT_SIZE");
    if (!lz4) {
      lz4 = LZ4_createStream();
      if (!lz4) internalError("LZ4_createStream failed");
    }
    if (fresh) {
      LZ4_initStream(lz4, sizeof(*lz4));
      lz4_end = 0;
    }
    if (lz4_end + in.size() > lz4_ring.size()) {
      const size_t keep = std::min(kLz4Window, lz4_end);
      if (keep > 0) std::memmove(lz4_ring.data(), lz4_ring.data() + lz4_end - keep, keep);
      if (keep + in.size() > lz4_ring.size()) lz4_ring.resize(std::max(keep + in.size(), kLz4Ring));
      lz4_end = keep;
      LZ4_loadDict(lz4, reinterpret_cast<const char*>(lz4_ring.data()), static_cast<int>(keep));
    }
    uint8_t* src = lz4_ring.data() + lz4_end;
    if (!in.empty()) std::memcpy(src, in.data(), in.size());
    const int n = static_cast<int>(in.size());
    const int bound = LZ4_compressBound(n);
    const size_t base = out.size();
    out.resize(base + static_cast<size_t>(bound));
    const int written =
        LZ4_compress_fast_continue(lz4, reinterpret_cast<const char*>(src),
                                   reinterpret_cast<char*>(out.data() + base), n, bound, 1);
    if (written <= 0) internalError("LZ4_compress_fast_continue failed");
    out.resize(base + static_cast<size_t>(written));
    lz4_end += in.size();
  }

  void zlibBatch(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
    if (in.size() > UINT_MAX) internalError("zlib batch beyond 4 GiB");
    if (!def_ready) {
      if (deflateInit(&def, levelFor(spec)) != Z_OK) internalError("deflateInit failed");
      def_ready = true;
    } else if (fresh) {
      deflateReset(&def);
    }
    const size_t base = out.size();
    out.resize(base + deflateBound(&def, static_cast<uLong>(in.size())) + 16);
    def.next_in = const_cast<Bytef*>(in.data());
    def.avail_in = static_cast<uInt>(in.size());
    size_t produced = 0;
    for (;;) {
      const size_t cap = out.size() - base - produced;
      def.next_out = out.data() + base + produced;
      def.avail_out = static_cast<uInt>(std::min<size_t>(cap, UINT_MAX));
      const int rc = deflate(&def, Z_SYNC_FLUSH);
      produced += std::min<size_t>(cap, UINT_MAX) - def.avail_out;
      if (rc != Z_OK && rc != Z_BUF_ERROR) internalError("deflate failed");
      if (def.avail_in == 0 && def.avail_out != 0) break;
      out.resize(out.size() + out.size() / 2 + 4096);
    }
    if (produced < 4 || !std::equal(kSyncTail, kSyncTail + 4, out.data() + base + produced - 4))
      internalError("deflate's sync flush did not end with 00 00 FF FF");
    out.resize(base + produced - 4);
  }

  void zstdBatch(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
    if (!zstd) {
      zstd = ZSTD_createCCtx();
      if (!zstd) internalError("ZSTD_createCCtx failed");
      if (ZSTD_isError(ZSTD_CCtx_setParameter(zstd, ZSTD_c_compressionLevel, levelFor(spec))))
        internalError("ZSTD_c_compressionLevel refused");
    }
    if (fresh && ZSTD_isError(ZSTD_CCtx_reset(zstd, ZSTD_reset_session_only)))
      internalError("ZSTD_CCtx_reset failed");
    const size_t base = out.size();
    out.resize(base + ZSTD_compressBound(in.size()) + 32);
    ZSTD_inBuffer src{in.data(), in.size(), 0};
    ZSTD_outBuffer dst{out.data() + base, out.size() - base, 0};
    for (;;) {
      const size_t left = ZSTD_compressStream2(zstd, &dst, &src, ZSTD_e_flush);
      if (ZSTD_isError(left)) internalError(ZSTD_getErrorName(left));
      if (left == 0) break;
      const size_t pos = dst.pos;
      out.resize(out.size() + left + 4096);
      dst = ZSTD_outBuffer{out.data() + base, out.size() - base, pos};
    }
    out.resize(base + dst.pos);
  }
};

ChainCompressor::ChainCompressor(CodecSpec spec) : s_(std::make_unique<State>()) {
  if (!canChain(spec.codec)) internalError("ChainCompressor: this codec cannot be chained");
  s_->spec = spec;
}

ChainCompressor::~ChainCompressor() = default;
ChainCompressor::ChainCompressor(ChainCompressor&&) noexcept = default;
ChainCompressor& ChainCompressor::operator=(ChainCompressor&&) noexcept = default;

void ChainCompressor::reset() {
  s_->fresh = true;
}

bool ChainCompressor::compress(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  // Nothing to say: an empty payload that needs no context and leaves it as it is.
  if (in.empty()) return false;
  switch (s_->spec.codec) {
    case Codec::kLz4:
      s_->lz4Batch(in, out);
      break;
    case Codec::kZlib:
      s_->zlibBatch(in, out);
      break;
    case Codec::kZstd:
      s_->zstdBatch(in, out);
      break;
    case Codec::kNone:
      internalError("ChainCompressor: none");
  }
  const bool was_fresh = s_->fresh;
  s_->fresh = false;
  return was_fresh;
}

// ---- decompression ----

struct ChainDecompressor::State {
  Codec codec = Codec::kNone;
  bool in_sync = false;
  std::vector<uint8_t> lz4_history;
  z_stream inf{};
  bool inf_ready = false;
  ZSTD_DCtx* zstd = nullptr;

  ~State() {
    if (inf_ready) inflateEnd(&inf);
    ZSTD_freeDCtx(zstd);
  }

  bool lz4Batch(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, std::string* error) {
    if (in.size() > static_cast<size_t>(INT_MAX) || raw_len > LZ4_MAX_INPUT_SIZE) {
      setError(error, "lz4: batch beyond what lz4 supports");
      return false;
    }
    const int n = LZ4_decompress_safe_usingDict(
        reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(dst),
        static_cast<int>(in.size()), static_cast<int>(raw_len),
        reinterpret_cast<const char*>(lz4_history.data()), static_cast<int>(lz4_history.size()));
    if (n < 0) {
      setError(error, "lz4: corrupt chained batch, or it decodes to more than the raw length " +
                          std::to_string(raw_len));
      return false;
    }
    if (static_cast<size_t>(n) != raw_len) {
      setError(error, "lz4: chained batch decodes to " + std::to_string(n) +
                          " bytes, raw length says " + std::to_string(raw_len));
      return false;
    }
    keepTail(lz4_history, dst, raw_len);
    return true;
  }

  bool zlibBatch(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, bool fresh,
                 std::string* error) {
    if (in.size() > UINT_MAX - 4 || raw_len > UINT_MAX) {
      setError(error, "zlib: chained batch beyond 4 GiB");
      return false;
    }
    if (!inf_ready) {
      if (inflateInit(&inf) != Z_OK) internalError("inflateInit failed");
      inf_ready = true;
    } else if (fresh) {
      inflateReset(&inf);
    }
    inf.next_out = dst;
    inf.avail_out = static_cast<uInt>(raw_len);
    uint8_t scratch = 0;
    bool in_scratch = false;
    const std::span<const uint8_t> pieces[2] = {in, std::span<const uint8_t>(kSyncTail, 4)};
    for (const auto& piece : pieces) {
      inf.next_in = const_cast<Bytef*>(piece.data());
      inf.avail_in = static_cast<uInt>(piece.size());
      while (inf.avail_in > 0) {
        const int rc = inflate(&inf, Z_SYNC_FLUSH);
        if (rc == Z_STREAM_END) {
          setError(error, "zlib: the deflate stream ends inside a chain of batches");
          return false;
        }
        if (rc != Z_OK && rc != Z_BUF_ERROR) {
          setError(error, std::string("zlib: corrupt chained batch (") +
                              (inf.msg ? inf.msg : "no detail") + ")");
          return false;
        }
        if (inf.avail_out == 0 && inf.avail_in > 0) {
          if (in_scratch) {
            setError(error, "zlib: chained batch decodes to more than the raw length " +
                                std::to_string(raw_len));
            return false;
          }
          in_scratch = true;
          inf.next_out = &scratch;
          inf.avail_out = 1;
        } else if (rc == Z_BUF_ERROR) {
          setError(error, "zlib: chained batch makes no progress");
          return false;
        }
      }
    }
    if (in_scratch && inf.avail_out == 0) {
      setError(error, "zlib: chained batch decodes to more than the raw length " +
                          std::to_string(raw_len));
      return false;
    }
    const size_t got = in_scratch ? raw_len : raw_len - inf.avail_out;
    if (got != raw_len) {
      setError(error, "zlib: chained batch decodes to " + std::to_string(got) +
                          " bytes, raw length says " + std::to_string(raw_len));
      return false;
    }
    return true;
  }

  bool zstdBatch(std::span<const uint8_t> in, uint8_t* dst, size_t raw_len, bool fresh,
                 std::string* error) {
    if (!zstd) {
      zstd = ZSTD_createDCtx();
      if (!zstd) internalError("ZSTD_createDCtx failed");
      if (ZSTD_isError(ZSTD_DCtx_setParameter(zstd, ZSTD_d_windowLogMax, kChainZstdMaxWindowLog)))
        internalError("ZSTD_d_windowLogMax refused");
    }
    if (fresh) ZSTD_DCtx_reset(zstd, ZSTD_reset_session_only);
    uint8_t scratch = 0;
    bool in_scratch = false;
    ZSTD_inBuffer src{in.data(), in.size(), 0};
    ZSTD_outBuffer out{dst, raw_len, 0};
    for (;;) {
      const size_t in_before = src.pos, out_before = out.pos;
      const size_t r = ZSTD_decompressStream(zstd, &out, &src);
      if (ZSTD_isError(r)) {
        setError(error, std::string("zstd: corrupt chained batch (") + ZSTD_getErrorName(r) + ")");
        return false;
      }
      if (r == 0) {
        setError(error, "zstd: the zstd frame ends inside a chain of batches");
        return false;
      }
      if (out.pos == out.size) {
        // Full: anything more (input left, or output still held back) is too much.
        if (in_scratch) {
          setError(error, "zstd: chained batch decodes to more than the raw length " +
                              std::to_string(raw_len));
          return false;
        }
        in_scratch = true;
        out = ZSTD_outBuffer{&scratch, 1, 0};
        continue;
      }
      if (src.pos == src.size) break;
      if (src.pos == in_before && out.pos == out_before) {
        setError(error, "zstd: chained batch makes no progress");
        return false;
      }
    }
    const size_t got = in_scratch ? raw_len : out.pos;
    if (got != raw_len) {
      setError(error, "zstd: chained batch decodes to " + std::to_string(got) +
                          " bytes, raw length says " + std::to_string(raw_len));
      return false;
    }
    return true;
  }
};

ChainDecompressor::ChainDecompressor() : s_(std::make_unique<State>()) {}
ChainDecompressor::~ChainDecompressor() = default;
ChainDecompressor::ChainDecompressor(ChainDecompressor&&) noexcept = default;
ChainDecompressor& ChainDecompressor::operator=(ChainDecompressor&&) noexcept = default;

bool ChainDecompressor::inSync() const {
  return s_->in_sync;
}

void ChainDecompressor::lose() {
  s_->in_sync = false;
}

bool ChainDecompressor::decompress(Codec codec, bool fresh, std::span<const uint8_t> in,
                                   size_t raw_len, std::vector<uint8_t>& out, std::string* error) {
  const std::string name(codecIdName(codec));
  if (!canChain(codec)) {
    setError(error, "codec " + name + " cannot be chained");
    s_->in_sync = false;
    return false;
  }
  if (!fresh && !s_->in_sync) {
    setError(error, name + ": the batch continues a compression context this reader does not have");
    return false;
  }
  if (!fresh && codec != s_->codec) {
    setError(error,
             name + ": the batch continues a " + std::string(codecIdName(s_->codec)) + " context");
    s_->in_sync = false;
    return false;
  }
  if (in.empty()) {  // an empty continuing batch: nothing to decode (ChainCompressor)
    if (raw_len == 0 && !fresh) return true;
    setError(error, name + ": empty payload for raw length " + std::to_string(raw_len));
    s_->in_sync = false;
    return false;
  }
  // What the payload can produce at most (zstd: bounded by the caller's max batch).
  const size_t limit = codec == Codec::kLz4    ? in.size() * 255 + 64
                       : codec == Codec::kZlib ? (in.size() + 4) * 1032 + 64
                                               : SIZE_MAX;
  if (raw_len > limit) {
    setError(error, name + ": raw length " + std::to_string(raw_len) + " is impossible for " +
                        std::to_string(in.size()) + " bytes of " + name + " data");
    s_->in_sync = false;
    return false;
  }
  if (fresh) {
    s_->codec = codec;
    s_->lz4_history.clear();
  }
  const size_t base = out.size();
  out.resize(base + raw_len);
  uint8_t dummy = 0;
  uint8_t* dst = raw_len ? out.data() + base : &dummy;
  bool ok = false;
  switch (codec) {
    case Codec::kLz4:
      ok = s_->lz4Batch(in, dst, raw_len, error);
      break;
    case Codec::kZlib:
      ok = s_->zlibBatch(in, dst, raw_len, fresh, error);
      break;
    case Codec::kZstd:
      ok = s_->zstdBatch(in, dst, raw_len, fresh, error);
      break;
    case Codec::kNone:
      break;
  }
  s_->in_sync = ok;
  if (!ok) out.resize(base);
  return ok;
}

}  // namespace glcave::noglp
