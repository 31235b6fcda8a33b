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
                      const ControlSink& on_control, BarrierTrace* trace) {
  fdp::Micros start = fdp::monotonicMicros();
  barrier.arrive(frame, start);
  if (trace) *trace = BarrierTrace{.arrived_us = start};
  std::vector<std::vector<uint8_t>> out;
  auto handle = [&](std::vector<fdp::Event> events) {
    for (auto& e : events) {
      if (e.kind == fdp::Event::Kind::kOob) {
        const bool was_open = barrier.open(frame);
        routeOob(e.payload, e.source, &barrier, on_control, log);
        if (trace && !was_open && barrier.open(frame)) {
          trace->opened_us = fdp::monotonicMicros();
          if (auto m = decode(e.payload, nullptr); m && std::holds_alternative<Ready>(*m)) {
            trace->opened_by = std::get<Ready>(*m).node;
            trace->opened_by_frame = std::get<Ready>(*m).frame;
          }
        }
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
    const bool was_open = barrier.open(frame);
    barrier.poll(now, out);
    for (auto& m : out) send_oob(m);
    if (trace && !out.empty()) {
      if (!trace->ready_sent_us) trace->ready_sent_us = fdp::monotonicMicros();
      trace->readys_sent += static_cast<uint32_t>(out.size());
    }
    for (auto& e : barrier.takeEvents()) {
      log(e.text);
      if (e.kind == SwapBarrier::Event::Kind::kDropped) drop(e.node);
    }
    if (barrier.open(frame)) {
      if (trace && !trace->opened_us) {
        trace->opened_us = fdp::monotonicMicros();
        if (!was_open) trace->opened_by = "timeout";
      }
      break;
    }
    fdp::Micros deadline = std::min(barrier.nextDeadline(now), now + 2000);
    int ms = static_cast<int>(std::max<fdp::Micros>(0, (deadline - now + 999) / 1000));
    if (trace) ++trace->waits;
    handle(ep.waitEvents(ms));
  }
  return fdp::monotonicMicros() - start;
}

}  // namespace glcave::noglp
