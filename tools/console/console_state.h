// What the console knows about the CAVE, built only from the nodes' status datagrams
// (protocol/node_status.h): the node table with liveness, the swap spread of frames every
// live node reported, a history of samples for the plots, the latest thumbnail per node.
// No sockets and no clock of its own (times come in as milliseconds), so tests drive it.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "protocol/node_status.h"

namespace glcave::console {

struct NodeEntry {
  std::optional<status::Status> last;  // none until the node first reports
  int64_t last_seen_ms = 0;
  uint32_t boot = 0;
  uint32_t restarts = 0;  // boot id changes seen (the process was started again)
  uint64_t reports = 0;
  status::ThumbAssembler thumbs;
  std::optional<status::ThumbAssembler::Picture> picture;
  // What the host that runs the node says of it (glcave run: "restarting" after it killed
  // or lost the process): shown as the state, the row dead, until a report of a new boot.
  std::string host_state;
  std::string host_note;
  uint32_t host_boot = 0;  // the boot the host's word is about (0: none had reported)
  // Built by the console from the stream itself (the master's row), not a node's report:
  // it takes no part in the swap spread (its times are barrier arrivals, not swaps).
  bool from_stream = false;
  // The master's own report (a Status with sender figures, sent by the shim to
  // GLCAVE_STATUS_TO): while fresh it is the row, its sender figures in place of the ones
  // sniffed from the group. Such a row is the master's too (not a wall's).
  std::optional<status::Status> reported;
  int64_t reported_ms = 0;
  bool master() const { return from_stream || reported.has_value(); }
};

class ConsoleState {
 public:
  // `expected`: node names shown (as not yet reporting) before they report.
  ConsoleState(int liveness_ms, std::vector<std::string> expected, size_t history = 300);

  // A node's report; one with sender figures is the master's own (see NodeEntry::reported).
  void onStatus(const status::Status& s, int64_t now_ms);
  // Shows `node` (as not yet reporting) until it reports.
  void expect(const std::string& node) { nodes_[node]; }
  // True when the part completed a thumbnail (then thumbJson(node) has it).
  bool onThumb(const status::ThumbPart& t, int64_t now_ms);
  void onBadDatagram(const std::string& error);
  // The host's word on a node (see NodeEntry::host_state); an empty state clears it.
  void onHostState(const std::string& node, const std::string& state, const std::string& note);
  // The master's figures, made by the console from the stream (stream_monitor.h).
  void onStreamStatus(const status::Status& s, int64_t now_ms);

  bool alive(const std::string& node, int64_t now_ms) const;
  // The node table: one object per node (see docs/console.md for the fields).
  nlohmann::json nodesJson(int64_t now_ms) const;
  // Takes one sample of fps, bytes/s per node and the swap spread since the last sample,
  // appends it to the history and returns it.
  nlohmann::json sample(int64_t now_ms, double t_s);
  nlohmann::json historyJson() const;
  nlohmann::json thumbJson(const std::string& node) const;  // null when none
  std::vector<std::string> nodeNames() const;
  // Swap spreads (ms) of frames every live node has reported, completed since the last call.
  std::vector<double> takeSpreads();
  uint64_t badDatagrams() const { return bad_; }
  // The head pose of the latest frame a live wall (not the stream's row) reported; none
  // when no live wall reported one yet.
  std::optional<status::Status> latestWallReport(int64_t now_ms) const;
  // The boot id of `node`'s process while it is alive (a restart names it), else none.
  std::optional<uint32_t> liveBoot(const std::string& node, int64_t now_ms) const;
  // Frames each live node is behind the leading one, compared at one instant.
  std::map<std::string, double> frameLags(int64_t now_ms) const;

 private:
  // The status the row shows and when it came: the master's own report while fresh, else
  // the last one (a wall's, or the master's made from the stream).
  const status::Status* shown(const NodeEntry& e, int64_t now_ms, int64_t* seen_ms) const;
  void mergeSwaps(const std::string& node, const std::vector<status::Swap>& swaps, int64_t now_ms);

  int liveness_ms_;
  size_t history_max_;
  std::map<std::string, NodeEntry> nodes_;
  // frame -> node -> wall-clock µs of its swap; frames kept a few seconds.
  std::map<uint64_t, std::map<std::string, int64_t>> swaps_;
  std::map<uint64_t, int64_t> swap_first_seen_ms_;
  std::vector<double> new_spreads_;
  double last_spread_ms_ = -1;
  std::deque<nlohmann::json> history_;
  uint64_t bad_ = 0;
  std::string last_bad_;
};

std::string base64(const std::vector<uint8_t>& bytes);

}  // namespace glcave::console
