// The journal channel: how a slave that joins a running session gets the master's state
// journal (netdriver/journal.h). A small TCP exchange beside the multicast stream, because
// the journal is sent to one node, once, and may be large (docs/protocol.md "Journal
// channel"):
//
//   request  (slave -> master, 32 bytes): magic "GLCJ", u16 version, u16 0, u32 session the
//            slave follows, 16 random bytes (the nonce the reply's tag covers), u32 0
//   reply    (master -> slave): magic, u16 version, u16 flags (1: tagged), u32 session,
//            u32 status (0 ok; else the payload is a one-line reason), u64 frame (the
//            snapshot is the state at that frame's end), u64 raw bytes, u8 codec, 3 x u8 0,
//            u64 payload bytes, u32 CRC-32C of the payload, payload (the records,
//            compressed), and with a key a 32-byte BLAKE2b tag keyed with the stream's key
//            over the header, the payload and the request's nonce (a replayed or forged
//            reply fails it).
//
// Everything is checked on arrival (sizes against limits, CRC, tag, the session); a bad
// reply is refused with one line saying what was wrong.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace glcave::fdp {

inline constexpr uint32_t kJournalMagic = 0x4A434C47;  // "GLCJ" little-endian
inline constexpr uint16_t kJournalVersion = 1;
inline constexpr uint64_t kMaxJournalBytes = uint64_t{1} << 30;

struct JournalReply {
  uint64_t frame = 0;
  std::vector<uint8_t> records;
  uint64_t wire_bytes = 0;  // bytes of the reply on the socket
};

// The master's side: a listening socket and a thread answering one request at a time.
class JournalServer {
 public:
  // Produces the snapshot for a request of `session`: the records and the frame they end;
  // false with *error (sent back as the reason) when there is none (wrong session, the
  // program did not reach a frame end in time).
  using Provider = std::function<bool(uint32_t session, JournalReply* reply, std::string* error)>;
  // Listens on bind_addr:port ("a.b.c.d"). `key`: empty or the 32-byte stream key.
  static std::unique_ptr<JournalServer> open(const std::string& bind_addr, uint16_t port,
                                             std::vector<uint8_t> key, Provider provider,
                                             std::string* error);
  ~JournalServer();
  uint16_t port() const { return port_; }
  // Requests answered with a journal, and refused (a bad request, a wrong session, no frame
  // end in time); counted before the reply is sent.
  uint64_t served() const { return served_.load(); }
  uint64_t refused() const { return refused_.load(); }

 private:
  JournalServer() = default;
  void run();
  void serve(int fd);
  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};
  uint16_t port_ = 0;
  std::vector<uint8_t> key_;
  Provider provider_;
  std::thread thread_;
  std::atomic<uint64_t> served_{0}, refused_{0};
};

// The slave's side: asks host:port for the journal of `session`. False with one line in
// *error (connection refused, timed out, a refusal's reason, a malformed or forged reply).
bool fetchJournal(const std::string& host, uint16_t port, uint32_t session,
                  const std::vector<uint8_t>& key, int timeout_ms, JournalReply* reply,
                  std::string* error);

// Checks a reply's bytes (everything after the socket): used by fetchJournal and the tests.
bool parseJournalReply(const std::vector<uint8_t>& bytes, uint32_t session, const uint8_t nonce[16],
                       const std::vector<uint8_t>& key, JournalReply* reply, std::string* error);
// Builds a reply (the server's side, and the tests').
std::vector<uint8_t> buildJournalReply(uint32_t session, const uint8_t nonce[16],
                                       const std::vector<uint8_t>& key, bool ok,
                                       const JournalReply& reply, const std::string& reason);

}  // namespace glcave::fdp
