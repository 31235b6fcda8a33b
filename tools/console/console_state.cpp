#include "tools/console/console_state.h"

#include <algorithm>
#include <cmath>

namespace glcave::console {

using json = nlohmann::json;

std::string base64(const std::vector<uint8_t>& b) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((b.size() + 2) / 3 * 4);
  for (size_t i = 0; i < b.size(); i += 3) {
    uint32_t v = uint32_t{b[i]} << 16;
    if (i + 1 < b.size()) v |= uint32_t{b[i + 1]} << 8;
    if (i + 2 < b.size()) v |= b[i + 2];
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < b.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < b.size() ? k[v & 63] : '=';
  }
  return out;
}

ConsoleState::ConsoleState(int liveness_ms, std::vector<std::string> expected, size_t history)
    : liveness_ms_(liveness_ms), history_max_(history) {
  for (auto& n : expected) nodes_[n];
}

void ConsoleState::onStatus(const status::Status& s, int64_t now_ms) {
  NodeEntry& e = nodes_[s.origin.node];
  if (s.sender) {  // the master's own report: kept beside the stream's figures
    if (e.reported && e.reported->origin.boot == s.origin.boot &&
        static_cast<int32_t>(s.origin.seq - e.reported->origin.seq) <= 0)
      return;
    if (!e.host_state.empty() && s.origin.boot != e.host_boot) {
      e.host_state.clear();
      e.host_note.clear();
    }
    e.reported = s;
    e.reported_ms = now_ms;
    ++e.reports;
    return;
  }
  if (e.last && e.boot != s.origin.boot) {
    ++e.restarts;
    e.thumbs = {};
  } else if (e.last && e.boot == s.origin.boot &&
             static_cast<int32_t>(s.origin.seq - e.last->origin.seq) <= 0) {
    return;  // an old or duplicated datagram: keep the newer figures
  }
  // The host's word on the old process holds until a new one replays (or ends): a slave
  // started again reports `starting` and `waiting` while it joins, still restarting.
  if (!e.host_state.empty() && s.origin.boot != e.host_boot &&
      s.state != status::State::kStarting && s.state != status::State::kWaiting) {
    e.host_state.clear();
    e.host_note.clear();
  }
  e.boot = s.origin.boot;
  e.last = s;
  e.last_seen_ms = now_ms;
  ++e.reports;
  mergeSwaps(s.origin.node, s.swaps, now_ms);
}

bool ConsoleState::onThumb(const status::ThumbPart& t, int64_t now_ms) {
  auto it = nodes_.find(t.origin.node);
  // Thumbnails count only from nodes that have reported a status (and so have a row).
  if (it == nodes_.end() || !it->second.last || it->second.boot != t.origin.boot) return false;
  (void)now_ms;
  auto pic = it->second.thumbs.add(t);
  if (!pic) return false;
  it->second.picture = std::move(pic);
  return true;
}

void ConsoleState::onHostState(const std::string& node, const std::string& state,
                               const std::string& note) {
  NodeEntry& e = nodes_[node];
  e.host_state = state;
  e.host_note = note;
  e.host_boot = e.last ? e.boot : 0;
}

void ConsoleState::onStreamStatus(const status::Status& s, int64_t now_ms) {
  nodes_[s.origin.node].from_stream = true;
  onStatus(s, now_ms);
}

const status::Status* ConsoleState::shown(const NodeEntry& e, int64_t now_ms,
                                          int64_t* seen_ms) const {
  bool fresh = e.reported && now_ms - e.reported_ms <= liveness_ms_;
  if (fresh || (e.reported && !e.last)) {
    *seen_ms = e.reported_ms;
    return &*e.reported;
  }
  *seen_ms = e.last_seen_ms;
  return e.last ? &*e.last : nullptr;
}

std::optional<status::Status> ConsoleState::latestWallReport(int64_t now_ms) const {
  const status::Status* best = nullptr;
  for (const auto& [name, e] : nodes_) {
    if (e.master() || !e.last || e.last->last_frame == 0 || !alive(name, now_ms)) continue;
    if (!best || e.last->last_frame > best->last_frame) best = &*e.last;
  }
  if (!best) return std::nullopt;
  return *best;
}

std::optional<uint32_t> ConsoleState::liveBoot(const std::string& node, int64_t now_ms) const {
  auto it = nodes_.find(node);
  if (it == nodes_.end() || it->second.master() || !it->second.last || !alive(node, now_ms))
    return std::nullopt;
  return it->second.boot;
}

void ConsoleState::onBadDatagram(const std::string& error) {
  ++bad_;
  last_bad_ = error;
}

bool ConsoleState::alive(const std::string& node, int64_t now_ms) const {
  auto it = nodes_.find(node);
  if (it == nodes_.end() || !it->second.host_state.empty()) return false;
  int64_t seen = 0;
  const status::Status* s = shown(it->second, now_ms, &seen);
  if (!s) return false;
  if (s->state == status::State::kEnded || s->state == status::State::kFailed) return false;
  return now_ms - seen <= liveness_ms_;
}

void ConsoleState::mergeSwaps(const std::string& node, const std::vector<status::Swap>& swaps,
                              int64_t now_ms) {
  for (auto& sw : swaps) {
    auto [it, fresh] = swap_first_seen_ms_.emplace(sw.frame, now_ms);
    (void)it;
    (void)fresh;
    swaps_[sw.frame][node] = sw.wall_clock_us;
  }
  // A frame is complete when every live node has reported its swap; frames older than a
  // few seconds are dropped, complete or not.
  std::vector<std::string> live;
  for (auto& [n, e] : nodes_)
    if (alive(n, now_ms) && !e.master()) live.push_back(n);
  for (auto it = swaps_.begin(); it != swaps_.end();) {
    bool complete = live.size() >= 2 && std::all_of(live.begin(), live.end(), [&](auto& n) {
                      return it->second.count(n) > 0;
                    });
    bool old = now_ms - swap_first_seen_ms_[it->first] > 5000;
    if (complete) {
      int64_t lo = INT64_MAX, hi = INT64_MIN;
      for (auto& n : live) {
        lo = std::min(lo, it->second[n]);
        hi = std::max(hi, it->second[n]);
      }
      new_spreads_.push_back(static_cast<double>(hi - lo) / 1000.0);
    }
    if (complete || old) {
      swap_first_seen_ms_.erase(it->first);
      it = swaps_.erase(it);
    } else {
      ++it;
    }
  }
}

std::vector<double> ConsoleState::takeSpreads() {
  std::vector<double> s;
  s.swap(new_spreads_);
  return s;
}

std::vector<std::string> ConsoleState::nodeNames() const {
  std::vector<std::string> v;
  for (auto& [n, e] : nodes_) v.push_back(n);
  return v;
}

std::map<std::string, double> ConsoleState::frameLags(int64_t now_ms) const {
  // Each live node's frame brought to one instant (the latest swap any of them reported)
  // from its last swap and its frame rate; the lag is how far it is behind the leader.
  int64_t ref = 0;
  // The master's row (from the stream) takes no part: its times are when the console read
  // its Readys, not its swaps.
  for (auto& [n, e] : nodes_)
    if (e.last && alive(n, now_ms) && !e.master()) ref = std::max(ref, e.last->last_swap_us);
  std::map<std::string, double> est;
  double lead = 0;
  for (auto& [n, e] : nodes_) {
    if (!e.last || !alive(n, now_ms) || e.last->last_swap_us == 0 || e.master()) continue;
    double f = static_cast<double>(e.last->last_frame) +
               e.last->fps * static_cast<double>(ref - e.last->last_swap_us) / 1e6;
    est[n] = f;
    lead = std::max(lead, f);
  }
  for (auto& [n, f] : est) f = std::max(0.0, std::round(lead - f));
  return est;
}

json ConsoleState::nodesJson(int64_t now_ms) const {
  uint64_t lead = 0;
  for (auto& [n, e] : nodes_) {
    int64_t seen = 0;
    const status::Status* s = shown(e, now_ms, &seen);
    if (s && alive(n, now_ms)) lead = std::max(lead, s->last_frame);
  }
  auto lags = frameLags(now_ms);
  json arr = json::array();
  for (auto& [n, e] : nodes_) {
    json o;
    o["node"] = n;
    o["reports"] = e.reports;
    o["restarts"] = e.restarts;
    int64_t seen_ms = 0;
    const status::Status* shown_s = shown(e, now_ms, &seen_ms);
    if (shown_s) o["boot"] = shown_s->origin.boot;
    o["source"] = e.master() ? "stream" : "status";
    if (e.master())  // whose sender figures the row shows: the master's own, or the group's
      o["figures"] = shown_s && shown_s->sender ? "reported" : "sniffed";
    if (!e.host_state.empty()) o["host_note"] = e.host_note;
    if (!shown_s) {
      o["state"] = e.host_state.empty() ? "not reporting" : e.host_state;
      o["alive"] = false;
      arr.push_back(o);
      continue;
    }
    const status::Status& s = *shown_s;
    bool live = alive(n, now_ms);
    o["alive"] = live;
    o["state"] = !e.host_state.empty() ? e.host_state
                 : live || s.state == status::State::kEnded || s.state == status::State::kFailed
                     ? status::stateName(s.state)
                     : "silent";
    o["silent_ms"] = now_ms - seen_ms;
    o["wall"] = s.origin.wall;
    o["eye"] = s.eye == 1 ? "left" : s.eye == 2 ? "right" : "centre";
    o["pid"] = s.pid;
    o["frames"] = s.frames;
    o["last_frame"] = s.last_frame;
    o["frame_lag"] = lags.count(n) ? json(static_cast<int64_t>(lags[n])) : json(nullptr);
    o["frames_failed"] = s.frames_failed;
    o["decode_errors"] = s.decode_errors;
    o["fps"] = s.fps;
    o["bytes_per_s"] = s.bytes_per_s;
    o["codec_ratio"] = s.codec_ratio;
    o["nacks_sent"] = s.nacks_sent;
    o["repairs"] = s.repairs;
    o["lost"] = s.lost;
    if (s.sender) {
      // The master's NACKs column: those it received; repairs: those it sent (each a
      // retransmitted datagram, to one receiver or the group).
      const status::SenderFigures& f = *s.sender;
      o["nacks_sent"] = f.nacks_received;
      o["repairs"] = f.retransmits;
      o["sender"] = {{"retransmits", f.retransmits},
                     {"unicast_repairs", f.unicast_repairs},
                     {"group_repairs", f.groupRepairs()},
                     {"nacks_received", f.nacks_received},
                     {"nacked_seqs", f.nacked_seqs},
                     {"members_dead", f.members_dead},
                     {"window_stalls", f.window_stalls},
                     {"bytes_sent", f.bytes_sent},
                     {"datagrams_sent", f.datagrams_sent},
                     {"receivers", f.receivers},
                     {"srtt_ms", static_cast<double>(f.srtt_us) / 1000.0}};
    }
    o["barrier_wait_ms"] = s.barrier_wait_ms;
    o["barrier_max_ms"] = s.barrier_max_ms;
    o["head"] = {{"position", s.head_position}, {"orientation", s.head_orientation}};
    json hands = json::array();
    for (const auto& t : s.tracked)
      hands.push_back({{"body", t.body == 1   ? "left"
                                : t.body == 2 ? "right"
                                              : std::to_string(t.body)},
                       {"position", t.position},
                       {"orientation", t.orientation}});
    o["hands"] = hands;
    o["last_error"] = s.last_error;
    o["thumb_frame"] = e.picture ? json(e.picture->frame) : json(nullptr);
    arr.push_back(o);
  }
  json out;
  out["nodes"] = arr;
  out["bad_datagrams"] = bad_;
  out["last_bad_datagram"] = last_bad_;
  out["lead_frame"] = lead;
  return out;
}

json ConsoleState::sample(int64_t now_ms, double t_s) {
  json s;
  s["t"] = t_s;
  json fps = json::object(), bps = json::object();
  for (auto& [n, e] : nodes_) {
    int64_t seen = 0;
    const status::Status* st = shown(e, now_ms, &seen);
    if (!st || !alive(n, now_ms)) continue;
    fps[n] = st->fps;
    bps[n] = st->bytes_per_s;
  }
  s["fps"] = fps;
  s["bytes_per_s"] = bps;
  auto spreads = takeSpreads();
  if (!spreads.empty()) {
    std::sort(spreads.begin(), spreads.end());
    s["spread_ms"] = spreads[spreads.size() / 2];
    s["spread_max_ms"] = spreads.back();
    s["spread_frames"] = spreads.size();
  } else {
    s["spread_ms"] = nullptr;
  }
  history_.push_back(s);
  while (history_.size() > history_max_) history_.pop_front();
  return s;
}

json ConsoleState::historyJson() const {
  json a = json::array();
  for (auto& s : history_) a.push_back(s);
  return a;
}

json ConsoleState::thumbJson(const std::string& node) const {
  auto it = nodes_.find(node);
  if (it == nodes_.end() || !it->second.picture) return nullptr;
  const auto& p = *it->second.picture;
  return {{"node", node},       {"wall", it->second.last ? it->second.last->origin.wall : ""},
          {"frame", p.frame},   {"width", p.width},
          {"height", p.height}, {"rgb", base64(p.rgb)}};
}

}  // namespace glcave::console
