// The master's row of the console (docs/console.md "The master's row") when the master sends
// no status report of its own (GLCAVE_STATUS_TO unset, an older shim) or it went stale: the
// console listens to the stream itself, as one more passive member of
// the multicast group (never joining FDP: it sends nothing and nobody waits for it). From
// the datagrams it hears it makes the master's figures:
//   - frames, fps, last frame: the frame numbers of the master's swap-barrier Readys (FDP
//     out-of-band datagrams of node "master"), so the row needs GLCAVE_BARRIER, which
//     `glcave run` always sets;
//   - bytes/s: the bytes of the sender's DATA datagrams on the group (first sends and
//     repairs), i.e. what the master puts on the wire;
//   - repairs: DATA datagrams whose sequence number was heard before (retransmits);
//   - NACKs: NACK datagrams the walls multicast.
// No sockets and no clock of its own (bytes and times come in), so tests drive it exactly.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "protocol/node_status.h"
#include "protocol/wire.h"

namespace glcave::console {

class StreamMonitor {
 public:
  // `key`: the stream's authentication key, when it has one (datagrams are checked as the
  // walls check them; others are counted as bad and ignored).
  explicit StreamMonitor(std::optional<fdp::Key> key = std::nullopt) : key_(key) {}

  // One datagram heard on the group at `now_us` (monotonic) / `wall_us` (CLOCK_REALTIME).
  void onDatagram(std::span<const uint8_t> bytes, int64_t now_us, int64_t wall_us);

  // The master's status as of `now_us`, or nullopt while nothing of a master was heard since
  // the last call (so the row goes silent when the master stops). Rates are over the time
  // since the previous call.
  std::optional<status::Status> report(int64_t now_us);

  uint64_t bad() const { return bad_; }
  // The session of the master last heard (0: none yet) and its newest frame (its Readys).
  uint32_t session() const { return session_; }
  uint64_t frame() const { return frame_; }
  uint64_t datagrams() const { return datagrams_; }

 private:
  std::optional<fdp::Key> key_;
  uint32_t session_ = 0;    // the sender's session (its status's boot)
  uint32_t sender_id_ = 0;  // node id of the DATA sender
  bool any_seq_ = false;
  uint32_t highest_seq_ = 0;
  uint64_t data_bytes_ = 0, repairs_ = 0, nacks_ = 0, datagrams_ = 0, bad_ = 0;
  uint64_t frame_ = 0, frames_seen_ = 0;
  int64_t frame_wall_us_ = 0;
  bool heard_ = false;  // a master datagram since the last report
  uint32_t seq_ = 0;
  int64_t last_report_us_ = 0;
  uint64_t bytes_at_report_ = 0, frame_at_report_ = 0;
};

}  // namespace glcave::console
