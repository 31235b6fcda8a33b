// libFuzzer target: FDP datagram parsing. Any bytes, with and without a key, must parse or
// be rejected with a reason; a datagram that parses must re-encode to the same bytes.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "protocol/wire.h"

using namespace glcave::fdp;

namespace {

void reencode(const Datagram& d, const Key* key, std::vector<uint8_t>& out) {
  Header h = d.header;
  h.flags = static_cast<uint16_t>(h.flags & ~kFlagAuth);
  switch (h.type) {
    case Type::kData:
      encodeData(h, d.data, key, out);
      break;
    case Type::kAck:
      encodeAck(h, d.ack, key, out);
      break;
    case Type::kNack:
      encodeNack(h, d.nack, key, out);
      break;
    case Type::kHeartbeat:
      encodeHeartbeat(h, d.heartbeat, key, out);
      break;
    case Type::kJoin:
      encodeJoin(h, d.join, key, out);
      break;
    case Type::kWelcome:
      encodeWelcome(h, d.welcome, key, out);
      break;
    case Type::kLeave:
      encodeLeave(h, d.leave, key, out);
      break;
    case Type::kOob:
      encodeOob(h, d.oob, key, out);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::span<const uint8_t> in(data, size);
  Key key{};
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(i);
  for (const Key* k : {static_cast<const Key*>(nullptr), static_cast<const Key*>(&key)}) {
    ParseError err = ParseError::kNone;
    size_t offset = 0;
    auto d = parse(in, k, &err, &offset);
    if (!d) {
      if (err == ParseError::kNone) __builtin_trap();  // a rejection must say why
      if (offset > size) __builtin_trap();
      continue;
    }
    // Reserved header bytes are not carried, so compare everything else.
    std::vector<uint8_t> again;
    reencode(*d, k, again);
    if (again.size() != size) __builtin_trap();
    for (size_t i = 0; i < size; ++i)
      if (i != 30 && i != 31 && again[i] != data[i] && i < size - trailerSize(k)) __builtin_trap();
  }
  // Also the other direction: whatever parses from a CRC-fixed copy must not crash.
  if (size >= kHeaderSize + kCrcSize) {
    std::vector<uint8_t> fixed(data, data + size);
    uint32_t c = crc32c(std::span<const uint8_t>(fixed).first(size - kCrcSize));
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<uint8_t>(c >> (8 * i));
    fixed[6] &= static_cast<uint8_t>(~kFlagAuth);
    (void)parse(fixed, nullptr, nullptr);
  }
  return 0;
}
