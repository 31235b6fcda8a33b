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

// Waits at `barrier` for `frame`. `send_oob` sends a Ready (the endpoint's sendOob); `drop` is
// told of each node the barrier gives up on; other endpoint events go to `log` (one line each).
// Returns the microseconds waited.
int64_t waitAtBarrier(SwapBarrier& barrier, fdp::EndpointBase& endpoint,
                      const std::function<void(std::span<const uint8_t>)>& send_oob, uint64_t frame,
                      const std::function<void(const std::string&)>& drop,
                      const std::function<void(const std::string&)>& log);

}  // namespace glcave::noglp
