// Running the swap barrier over an FDP endpoint: a node arrives at a frame and waits until
// every live node has, exchanging Ready messages as FDP out-of-band datagrams. Used by the
// walls and the master of glcave-stream, by glcave-slave and by the shim.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "protocol/fdp_endpoint.h"
#include "protocol/swap_barrier.h"

namespace glcave::noglp {

// The operator's Control messages heard on the way (noglp.h), with the FDP source they came
// from (protocol/control_gate.h decides whether to act).
using ControlSink = std::function<void(const Control&, uint32_t source)>;

// One out-of-band payload: a Ready goes to `barrier` (when there is one), a Control to
// `on_control` (when set); anything else, or a malformed one, is one line to `log`.
void routeOob(std::span<const uint8_t> payload, uint32_t source, SwapBarrier* barrier,
              const ControlSink& on_control, const std::function<void(const std::string&)>& log);

// What one wait at the barrier did, for the swap log (--swap-log / GLCAVE_SWAP_LOG) and the
// spread's worst frames (docs/performance.md "Swap barrier"). Times are monotonicMicros().
struct BarrierTrace {
  int64_t arrived_us = 0;     // waitAtBarrier was called: the node has the frame rendered
  int64_t ready_sent_us = 0;  // its first Ready for the frame went to the socket
  int64_t opened_us = 0;      // the barrier opened for the frame (the release)
  // Whose Ready opened it; "-" when it was open on arrival (this node came last, every
  // other Ready was read already), "timeout" when a drop opened it.
  std::string opened_by = "-";
  uint64_t opened_by_frame = 0;  // the frame that Ready named (> frame: that node was ahead)
  uint32_t readys_sent = 0;      // Readys sent during this wait (first, repeats, answers)
  uint32_t waits = 0;            // times the wait slept on the endpoint
};

// Waits at `barrier` for `frame`. `send_oob` sends a Ready (the endpoint's sendOob); `drop` is
// told of each node the barrier gives up on; Controls go to `on_control`; other endpoint
// events go to `log` (one line each). Returns the microseconds waited; `trace` (if given)
// gets what the wait did.
int64_t waitAtBarrier(SwapBarrier& barrier, fdp::EndpointBase& endpoint,
                      const std::function<void(std::span<const uint8_t>)>& send_oob, uint64_t frame,
                      const std::function<void(const std::string&)>& drop,
                      const std::function<void(const std::string&)>& log,
                      const ControlSink& on_control = {}, BarrierTrace* trace = nullptr);

}  // namespace glcave::noglp
