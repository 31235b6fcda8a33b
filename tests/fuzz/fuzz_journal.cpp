// libFuzzer target: the state journal's untrusted inputs. First byte even: the bytes are a
// journal channel reply (protocol/journal_channel.h), checked with and without a key; odd:
// they are command records (a corrupt .glcs replayed with --from), fed to a Journal whose
// snapshot is then fed to a second one. Neither may crash, hang or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "netdriver/journal.h"
#include "protocol/journal_channel.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  std::vector<uint8_t> bytes(data + 1, data + size);
  if ((data[0] & 1) == 0) {
    static const uint8_t nonce[16] = {};
    glcave::fdp::JournalReply reply;
    std::string err;
    glcave::fdp::parseJournalReply(bytes, 5, nonce, {}, &reply, &err);
    glcave::fdp::parseJournalReply(bytes, 5, nonce, std::vector<uint8_t>(32, 7), &reply, &err);
    return 0;
  }
  glcave::journal::Journal j;
  std::string err;
  j.add(bytes, &err);
  j.endFrame(1);
  auto snap = j.snapshot();
  glcave::journal::Journal again;
  again.add(snap, &err);
  again.snapshot();
  return 0;
}
