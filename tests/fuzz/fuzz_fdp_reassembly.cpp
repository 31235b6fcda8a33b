// libFuzzer target: FDP receiver reassembly. The input is a script of DATA datagrams with
// fuzzer-chosen sequence numbers, message ids, fragment indices and counts and payload
// sizes, all with valid CRCs, plus heartbeats and NACKs, fed to a welcomed receiver. It must
// never crash, never hold more than its window, and deliver only complete messages.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "protocol/bytes.h"
#include "protocol/fdp_receiver.h"

using namespace glcave;
using namespace glcave::fdp;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ReceiverConfig rc;
  rc.name = "fuzz";
  rc.node_id = 2;
  rc.window_bytes = 64 * 1024;
  Receiver rx(rc);
  Emit sink = [](Route, std::span<const uint8_t>) {};
  Micros now = 0;
  rx.poll(now, sink);

  ByteReader in(std::span<const uint8_t>(data, size));
  const uint32_t session = 0x1234, sender = 1;
  uint64_t packet = 1;
  {
    std::vector<uint8_t> w;
    Header h;
    h.session = session;
    h.source = sender;
    h.packet = packet++;
    h.dest = 2;
    uint32_t start = in.u32();
    encodeWelcome(h, WelcomeBody{start, 512, 1u << 20, "fuzz"}, nullptr, w);
    rx.onDatagram(w, now);
  }
  std::vector<uint8_t> payload;
  while (in.remaining() >= 8) {
    uint8_t op = in.u8();
    Header h;
    h.session = session;
    h.source = sender;
    h.packet = packet++;
    std::vector<uint8_t> dg;
    if (op % 8 < 6) {
      DataBody b;
      b.seq = in.u32();
      if (op & 0x80) b.seq = rx.stats().datagrams + (b.seq & 63);  // mostly near the front
      b.msg_id = in.u8();
      b.frag_count = 1 + in.u8() % 16;
      b.frag_index = in.u8() % b.frag_count;
      payload.assign(in.u8() * 2u % 500, static_cast<uint8_t>(op));
      b.payload = payload;
      encodeData(h, b, nullptr, dg);
    } else if (op % 8 == 6) {
      encodeHeartbeat(h, HeartbeatBody{in.u32(), 0}, nullptr, dg);
    } else {
      h.source = 99;  // another receiver's NACK
      encodeNack(h, NackBody{{{in.u32(), static_cast<uint16_t>(1 + in.u8())}}}, nullptr, dg);
    }
    now += 100 + in.u8() * 10;
    rx.onDatagram(dg, now);
    rx.poll(now, sink);
    if (rx.stats().max_held > rx.windowDatagrams()) __builtin_trap();
    while (auto m = rx.pop())
      if (m->size() > (1u << 20)) __builtin_trap();
    rx.takeEvents();
  }
  return 0;
}
