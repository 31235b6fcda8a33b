// NOGLP batch codecs: how the raw GL command bytes of one CmdBatch are compressed.
// The codec id travels in every CmdBatch (docs/noglp.md); the level is the sender's choice
// and is not needed to decompress.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace glcave::noglp {

// Codec ids on the wire (one byte). Never renumber.
enum class Codec : uint8_t { kNone = 0, kLz4 = 1, kZlib = 2, kZstd = 3 };

// A codec and its compression level. Level 0 means the codec's default (zlib 6, zstd 3);
// none and lz4 have no level and keep 0.
struct CodecSpec {
  Codec codec = Codec::kNone;
  int level = 0;
  friend bool operator==(const CodecSpec&, const CodecSpec&) = default;
};

inline constexpr int kZlibMinLevel = 1, kZlibMaxLevel = 9, kZlibDefaultLevel = 6;
inline constexpr int kZstdMinLevel = 1, kZstdMaxLevel = 19, kZstdDefaultLevel = 3;

// True for the ids of the enum above.
bool isKnownCodec(uint8_t id);

// "none", "lz4", "zlib", "zstd" for a codec id; "unknown" otherwise.
std::string_view codecIdName(Codec codec);

// Parses "none", "lz4", "zlib", "zlib:1".."zlib:9", "zstd", "zstd:1".."zstd:19".
// "zlib" and "zstd" alone give the codec's default level (6 and 3). On failure returns
// nullopt and sets *error (if given) to one line naming the text and the allowed forms.
std::optional<CodecSpec> parseCodecSpec(std::string_view text, std::string* error);

// The text form parseCodecSpec accepts: "none", "lz4", "zlib:6", "zstd:3"; a zlib/zstd
// spec with level 0 prints as "zlib"/"zstd".
std::string codecName(CodecSpec spec);

// Compresses `in` and appends the result to `out` (existing bytes are kept). Levels out of
// range are clamped. Compression contexts are kept per thread and reused.
void compress(CodecSpec spec, std::span<const uint8_t> in, std::vector<uint8_t>& out);

// Decompresses `in` (made by compress with `codec`) and appends exactly raw_len bytes to
// `out`. Fails, leaving `out` as it was and setting *error (if given) to one line, when the
// data is corrupt or truncated, decodes to more or fewer than raw_len bytes, has bytes left
// over, or the codec id is unknown. The caller bounds raw_len (the session's max batch)
// before calling: this function allocates raw_len bytes.
bool decompress(Codec codec, std::span<const uint8_t> in, size_t raw_len, std::vector<uint8_t>& out,
                std::string* error);

}  // namespace glcave::noglp
