// Chained NOGLP batches (docs/noglp.md "Chained batches"): one compression context kept from
// batch to batch and frame to frame, so a frame that repeats the last one compresses to a few
// bytes. The writer starts a fresh context now and then; a batch that starts one decodes with
// no batch before it, a batch that continues one decodes only right after the batch before it
// in the same chain. lz4 keeps the last 64 KiB as its dictionary, zlib one deflate stream cut
// by Z_SYNC_FLUSH (the 00 00 FF FF of each flush is left off the wire), zstd one frame flushed
// per batch (ZSTD_e_flush). The codec `none` is never chained.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "protocol/codec.h"

namespace glcave::noglp {

// zstd windows above this are refused by ChainDecompressor (16 MiB: zstd:19 uses 8 MiB).
inline constexpr int kChainZstdMaxWindowLog = 24;

// True for the codecs that can be chained (lz4, zlib, zstd).
bool canChain(Codec codec);

// CRC-32 (zlib's) of `bytes`: the check of a chained batch's payload.
uint32_t payloadCheck(std::span<const uint8_t> bytes);

class ChainCompressor {
 public:
  // spec.codec must be chainable (canChain); the level is clamped as compress() does.
  explicit ChainCompressor(CodecSpec spec);
  ~ChainCompressor();
  ChainCompressor(ChainCompressor&&) noexcept;
  ChainCompressor& operator=(ChainCompressor&&) noexcept;

  // The next compress() starts a fresh context.
  void reset();
  // Compresses `in` as the next batch of the chain and appends it to `out`. Returns true when
  // this batch started a fresh context (the first one after construction or reset()).
  bool compress(std::span<const uint8_t> in, std::vector<uint8_t>& out);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

class ChainDecompressor {
 public:
  ChainDecompressor();
  ~ChainDecompressor();
  ChainDecompressor(ChainDecompressor&&) noexcept;
  ChainDecompressor& operator=(ChainDecompressor&&) noexcept;

  // Decompresses a batch that starts a fresh context (`fresh`) or continues the one of the
  // last batch given here, appending exactly raw_len bytes to `out`. A continuing batch needs
  // the batch before it to have decoded here, with the same codec; after any failure only a
  // fresh batch decodes again. On failure `out` is as it was and *error (if given) says why in
  // one line. The caller bounds raw_len (this allocates it).
  bool decompress(Codec codec, bool fresh, std::span<const uint8_t> in, size_t raw_len,
                  std::vector<uint8_t>& out, std::string* error);
  // True when a continuing batch can be decoded now.
  bool inSync() const;
  // Forget the context (a lost or skipped batch): only a fresh batch decodes next.
  void lose();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace glcave::noglp
