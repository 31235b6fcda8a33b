#include "protocol/barrier_wait.h"

#include <algorithm>

namespace glcave::noglp {

int64_t waitAtBarrier(SwapBarrier& barrier, fdp::EndpointBase& ep,
                      const std::function<void(std::span<const uint8_t>)>& send_oob, uint64_t frame,
                      const std::function<void(const std::string&)>& drop,
                      const std::function<void(const std::string&)>& log) {
  fdp::Micros start = fdp::monotonicMicros();
  barrier.arrive(frame, start);
  std::vector<std::vector<uint8_t>> out;
  while (true) {
    fdp::Micros now = fdp::monotonicMicros();
    out.clear();
    barrier.poll(now, out);
    for (auto& m : out) send_oob(m);
    for (auto& e : barrier.takeEvents()) {
      log(e.text);
      if (e.kind == SwapBarrier::Event::Kind::kDropped) drop(e.node);
    }
    if (barrier.open(frame)) break;
    fdp::Micros deadline = std::min(barrier.nextDeadline(now), now + 2000);
    int ms = static_cast<int>(std::max<fdp::Micros>(0, (deadline - now + 999) / 1000));
    for (auto& e : ep.waitEvents(ms)) {
      if (e.kind == fdp::Event::Kind::kOob) {
        std::string err;
        if (!barrier.onReady(e.payload, fdp::monotonicMicros(), &err)) log("barrier: " + err);
      } else {
        log(e.text);
      }
    }
  }
  return fdp::monotonicMicros() - start;
}

}  // namespace glcave::noglp
