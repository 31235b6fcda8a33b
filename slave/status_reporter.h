// A slave's reports to the operator's console (docs/console.md): a node status datagram
// (protocol/node_status.h) every interval, and a small thumbnail of the wall about once a
// second, sent over plain UDP to the console's address. Off unless the slave is given one
// (--status-to, or the CAVE config's console.status). Sending never blocks the replay: the
// socket is non-blocking and a datagram that does not fit the send buffer is dropped.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/image_io.h"
#include "protocol/fdp_types.h"
#include "protocol/node_status.h"
#include "protocol/udp_socket.h"

namespace glcave::slave {

struct StatusReporterConfig {
  std::string to;              // "a.b.c.d:port" (unicast or a multicast group)
  std::string interface_addr;  // the interface to send on ("127.0.0.1", "0.0.0.0")
  int ttl = 1;                 // multicast hops
  std::string node, wall;
  uint8_t eye = 0;        // 0 centre, 1 left, 2 right
  int interval_ms = 250;  // status period
  int thumbnail = 96;     // longest side in pixels, 0 = no thumbnails
  int thumb_period_ms = 1000;
};

// What the slave's loop counts, read at every report.
struct StatusCounters {
  uint64_t frames = 0, frames_failed = 0, decode_errors = 0;
  uint64_t raw_bytes = 0, message_bytes = 0, datagram_bytes = 0;
  uint64_t nacks_sent = 0, repairs = 0, lost = 0;
};

class StatusReporter {
 public:
  static std::unique_ptr<StatusReporter> open(const StatusReporterConfig& config, std::string* err);

  int intervalMs() const { return cfg_.interval_ms; }
  bool due(fdp::Micros now) const { return now >= next_status_; }
  // A frame was swapped after waiting `barrier_us` at the barrier.
  void onSwap(uint64_t frame, int64_t barrier_us);
  void setHead(const std::array<float, 3>& position, const std::array<float, 4>& orientation);
  // The hands of the last frame (its FrameBegin's tracked poses).
  void setTracked(std::vector<status::TrackedBody> tracked) { s_.tracked = std::move(tracked); }
  // Sends a status when one is due (or at once with `force`).
  void tick(fdp::Micros now, status::State state, const StatusCounters& c,
            const std::string& last_error, bool force = false);
  bool thumbnailDue(fdp::Micros now) const;
  void sendThumbnail(fdp::Micros now, uint64_t frame, const Image& rgba);
  uint64_t datagramsSent() const { return sock_.stats().datagrams_sent; }
  // This process's boot id, as the console sees it (a restart asked of the console names it).
  uint32_t boot() const { return s_.origin.boot; }

 private:
  StatusReporter(UdpSocket sock, Endpoint to, StatusReporterConfig cfg);
  void send(std::span<const uint8_t> bytes);

  UdpSocket sock_;
  Endpoint to_;
  StatusReporterConfig cfg_;
  status::Status s_;
  uint32_t image_ = 0;
  fdp::Micros next_status_ = 0, next_thumb_ = 0, last_report_ = 0;
  uint64_t frames_at_report_ = 0, bytes_at_report_ = 0;
  uint64_t swaps_since_ = 0;
  uint64_t stride_ = 1;  // swaps reported: frames that are multiples of this
  int64_t barrier_sum_us_ = 0, barrier_max_us_ = 0;
};

// Box-filters an RGBA8 image to RGB with its longest side at most `side` pixels (never
// enlarges): each output pixel is the mean of the source pixels its rectangle covers.
std::vector<uint8_t> downscaleToRgb(const Image& rgba, int side, int* width, int* height);

}  // namespace glcave::slave
