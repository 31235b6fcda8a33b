#include "tools/console/stream_monitor.h"

#include <unistd.h>

#include "protocol/noglp.h"

namespace glcave::console {

void StreamMonitor::onDatagram(std::span<const uint8_t> bytes, int64_t now_us, int64_t wall_us) {
  (void)now_us;
  ++datagrams_;
  fdp::ParseError err;
  auto d = fdp::parse(bytes, key_ ? &*key_ : nullptr, &err);
  if (!d) {
    ++bad_;
    return;
  }
  const auto& h = d->header;
  switch (h.type) {
    case fdp::Type::kData: {
      if (h.session != session_) {  // a new master (or the first one heard)
        session_ = h.session;
        sender_id_ = h.source;
        any_seq_ = false;
        frame_ = frames_seen_ = 0;
      }
      heard_ = true;
      data_bytes_ += bytes.size();
      uint32_t seq = d->data.seq;
      if (any_seq_ && static_cast<int32_t>(seq - highest_seq_) <= 0) {
        ++repairs_;
      } else {
        highest_seq_ = seq;
        any_seq_ = true;
      }
      return;
    }
    case fdp::Type::kHeartbeat:
      if (h.session == session_) heard_ = true;
      return;
    case fdp::Type::kNack:
      if (h.session == session_) ++nacks_;
      return;
    case fdp::Type::kOob: {
      std::string e;
      auto m = noglp::decode(d->oob.payload, &e);
      if (!m) return;  // not a NOGLP message: not ours to judge
      auto* r = std::get_if<noglp::Ready>(&*m);
      if (!r || r->node != "master" || h.session != session_) return;
      if (r->frame > frame_) {
        frame_ = r->frame;
        frame_wall_us_ = wall_us;
        ++frames_seen_;
      }
      heard_ = true;
      return;
    }
    default:
      return;
  }
}

std::optional<status::Status> StreamMonitor::report(int64_t now_us) {
  bool heard = heard_;
  heard_ = false;
  double secs = last_report_us_ ? static_cast<double>(now_us - last_report_us_) / 1e6 : 0;
  status::Status s;
  s.origin = {"master", "", session_, ++seq_};
  s.state = status::State::kRunning;
  s.frames = frame_;
  s.last_frame = frame_;
  s.last_swap_us = frame_wall_us_;
  s.fps = secs > 0 && frame_ >= frame_at_report_
              ? static_cast<float>(static_cast<double>(frame_ - frame_at_report_) / secs)
              : 0.0f;
  s.bytes_per_s =
      secs > 0 ? static_cast<float>(static_cast<double>(data_bytes_ - bytes_at_report_) / secs)
               : 0.0f;
  s.repairs = repairs_;
  s.nacks_sent = nacks_;  // shown in the NACKs column: those the walls sent to this master
  last_report_us_ = now_us;
  bytes_at_report_ = data_bytes_;
  frame_at_report_ = frame_;
  if (!heard || session_ == 0) return std::nullopt;
  return s;
}

}  // namespace glcave::console
