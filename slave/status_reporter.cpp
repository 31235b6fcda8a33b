#include "slave/status_reporter.h"

#include <arpa/inet.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "protocol/fdp_endpoint.h"
#include "protocol/net_config.h"

namespace glcave::slave {

std::unique_ptr<StatusReporter> StatusReporter::open(const StatusReporterConfig& config,
                                                     std::string* err) {
  auto to = Endpoint::parse(config.to);
  if (!to || to->port == 0) {
    *err = "status address '" + config.to + "' is not a.b.c.d:port";
    return nullptr;
  }
  uint32_t host = ntohl(to->addr_be);
  std::optional<UdpSocket> sock;
  SocketBuffers small{size_t{64} << 10, size_t{256} << 10};
  if ((host >> 28) == 0xE) {  // 224.0.0.0/4: a group, sent as the stream's sender does
    NetConfig n;
    n.group = formatIpv4(host);
    n.port = to->port;
    n.interface_addr = config.interface_addr.empty() ? "0.0.0.0" : config.interface_addr;
    n.ttl = config.ttl;
    n.recv_buffer = small.recv;
    n.send_buffer = small.send;
    sock = UdpSocket::openSender(n, err);
  } else {
    auto iface = parseIpv4(config.interface_addr.empty() ? "0.0.0.0" : config.interface_addr);
    // A loopback console takes datagrams from a loopback source only.
    if ((host >> 24) == 127) iface = 0x7F000001;
    sock = UdpSocket::openBound(Endpoint::fromHost(iface.value_or(0), 0), err, small);
  }
  if (!sock) return nullptr;
  return std::unique_ptr<StatusReporter>(new StatusReporter(std::move(*sock), *to, config));
}

StatusReporter::StatusReporter(UdpSocket sock, Endpoint to, StatusReporterConfig cfg)
    : sock_(std::move(sock)), to_(to), cfg_(std::move(cfg)) {
  s_.origin.node = cfg_.node;
  s_.origin.wall = cfg_.wall;
  s_.origin.boot = fdp::randomId();
  s_.eye = cfg_.eye;
  s_.interval_ms = static_cast<uint16_t>(cfg_.interval_ms);
  s_.pid = static_cast<uint32_t>(getpid());
}

void StatusReporter::send(std::span<const uint8_t> bytes) {
  sock_.sendTo(to_, bytes);
}

void StatusReporter::onSwap(uint64_t frame, int64_t barrier_us) {
  int64_t wall_us = std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
  if (frame % stride_ == 0) {
    s_.swaps.push_back({frame, wall_us});
    if (s_.swaps.size() > status::kMaxSwaps) s_.swaps.erase(s_.swaps.begin());
  }
  s_.last_frame = frame;
  s_.last_swap_us = wall_us;
  ++swaps_since_;
  barrier_sum_us_ += barrier_us;
  barrier_max_us_ = std::max(barrier_max_us_, barrier_us);
}

void StatusReporter::setHead(const std::array<float, 3>& p, const std::array<float, 4>& q) {
  s_.head_position = p;
  s_.head_orientation = q;
}

void StatusReporter::tick(fdp::Micros now, status::State state, const StatusCounters& c,
                          const std::string& last_error, bool force) {
  if (!force && now < next_status_) return;
  double secs = last_report_ ? static_cast<double>(now - last_report_) / 1e6 : 0;
  s_.state = state;
  s_.frames = c.frames;
  s_.frames_failed = c.frames_failed;
  s_.decode_errors = c.decode_errors;
  s_.fps = secs > 0 ? static_cast<float>(static_cast<double>(c.frames - frames_at_report_) / secs)
                    : 0.0f;
  s_.bytes_per_s =
      secs > 0 ? static_cast<float>(static_cast<double>(c.datagram_bytes - bytes_at_report_) / secs)
               : 0.0f;
  s_.codec_ratio = c.message_bytes ? static_cast<float>(static_cast<double>(c.raw_bytes) /
                                                        static_cast<double>(c.message_bytes))
                                   : 0.0f;
  s_.nacks_sent = c.nacks_sent;
  s_.repairs = c.repairs;
  s_.lost = c.lost;
  s_.barrier_wait_ms = swaps_since_ ? static_cast<float>(static_cast<double>(barrier_sum_us_) /
                                                         1e3 / static_cast<double>(swaps_since_))
                                    : 0.0f;
  s_.barrier_max_ms = static_cast<float>(static_cast<double>(barrier_max_us_) / 1e3);
  s_.last_error = last_error.substr(0, status::kMaxError);
  ++s_.origin.seq;
  send(status::encode(s_));
  // The next stride: the kMaxSwaps sampled swaps span 1.5 report periods of frames, so every
  // sampled frame is in at least one report (strides are powers of two: the frames of the
  // coarsest stride in use are sampled by every node).
  double per_period = static_cast<double>(s_.fps) * cfg_.interval_ms / 1000.0;
  stride_ = 1;
  while (static_cast<double>(stride_ * status::kMaxSwaps) < 1.5 * per_period && stride_ < 4096)
    stride_ *= 2;
  frames_at_report_ = c.frames;
  bytes_at_report_ = c.datagram_bytes;
  swaps_since_ = 0;
  barrier_sum_us_ = barrier_max_us_ = 0;
  last_report_ = now;
  next_status_ = now + fdp::Micros{cfg_.interval_ms} * 1000;
}

bool StatusReporter::thumbnailDue(fdp::Micros now) const {
  return cfg_.thumbnail > 0 && now >= next_thumb_;
}

void StatusReporter::sendThumbnail(fdp::Micros now, uint64_t frame, const Image& rgba) {
  next_thumb_ = now + fdp::Micros{cfg_.thumb_period_ms} * 1000;
  int w = 0, h = 0;
  auto rgb = downscaleToRgb(rgba, cfg_.thumbnail, &w, &h);
  if (rgb.empty()) return;
  status::Origin o = s_.origin;
  for (auto& part : status::splitThumbnail(o, ++image_, frame, w, h, rgb)) {
    part.origin.seq = ++s_.origin.seq;
    send(status::encode(part));
  }
}

std::vector<uint8_t> downscaleToRgb(const Image& img, int side, int* width, int* height) {
  *width = *height = 0;
  if (img.width <= 0 || img.height <= 0 || side <= 0 ||
      img.rgba.size() != static_cast<size_t>(img.width) * img.height * 4)
    return {};
  int longest = std::max(img.width, img.height);
  int w = img.width, h = img.height;
  if (longest > side) {
    w = std::max(1, static_cast<int>(static_cast<int64_t>(img.width) * side / longest));
    h = std::max(1, static_cast<int>(static_cast<int64_t>(img.height) * side / longest));
  }
  std::vector<uint8_t> out(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    int y0 = y * img.height / h, y1 = std::max(y0 + 1, (y + 1) * img.height / h);
    for (int x = 0; x < w; ++x) {
      int x0 = x * img.width / w, x1 = std::max(x0 + 1, (x + 1) * img.width / w);
      uint64_t sum[3] = {0, 0, 0};
      for (int sy = y0; sy < y1; ++sy)
        for (int sx = x0; sx < x1; ++sx) {
          const uint8_t* p = &img.rgba[(static_cast<size_t>(sy) * img.width + sx) * 4];
          for (int k = 0; k < 3; ++k) sum[k] += p[k];
        }
      uint64_t n = static_cast<uint64_t>(y1 - y0) * static_cast<uint64_t>(x1 - x0);
      for (int k = 0; k < 3; ++k)
        out[(static_cast<size_t>(y) * w + x) * 3 + k] = static_cast<uint8_t>((sum[k] + n / 2) / n);
    }
  }
  *width = w;
  *height = h;
  return out;
}

}  // namespace glcave::slave
