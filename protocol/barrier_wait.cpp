#include "protocol/barrier_wait.h"

#include <algorithm>

namespace glcave::noglp {

void routeOob(std::span<const uint8_t> payload, uint32_t source, SwapBarrier* barrier,
              const ControlSink& on_control, const std::function<void(const std::string&)>& log) {
  if (payload.size() > 5 && payload[5] == static_cast<uint8_t>(MessageType::kControl)) {
    std::string err;
    auto m = decode(payload, &err);
    if (!m) return log("control: " + err);
    if (on_control) on_control(std::get<Control>(*m), source);
    return;
  }
  if (!barrier) return;
  std::string err;
  if (!barrier->onReady(payload, fdp::monotonicMicros(), &err)) log("barrier: " + err);
}

int64_t waitAtBarrier(SwapBarrier& barrier, fdp::EndpointBase& ep,
                      const std::function<void(std::span<const uint8_t>)>& send_oob, uint64_t frame,
                      const std::function<void(const std::string&)>& drop,
                      const std::function<void(const std::string&)>& log,
                      const ControlSink& on_control) {
  fdp::Micros start = fdp::monotonicMicros();
  barrier.arrive(frame, start);
  std::vector<std::vector<uint8_t>> out;
  auto handle = [&](std::vector<fdp::Event> events) {
    for (auto& e : events) {
      if (e.kind == fdp::Event::Kind::kOob) {
        routeOob(e.payload, e.source, &barrier, on_control, log);
      } else {
        log(e.text);
      }
    }
  };
  while (true) {
    // What arrived since the last frame first: with every other node dropped the barrier is
    // open at once, and a dropped node's new Readys (it came back, or joined late) would
    // otherwise never be read, so it could never rejoin.
    handle(ep.takeEvents());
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
    handle(ep.waitEvents(ms));
  }
  return fdp::monotonicMicros() - start;
}

}  // namespace glcave::noglp
