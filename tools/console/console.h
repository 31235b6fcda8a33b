// The operator's console (docs/console.md): receives the nodes' status datagrams and serves
// one static page plus live data (Server-Sent Events) over a small HTTP server, on a thread
// of its own. Used by `glcave run --console` (in the process that started the slaves) and
// `glcave console --config cave.json` (on a cluster).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/cave_config.h"
#include "protocol/net_config.h"
#include "protocol/noglp.h"
#include "tools/console/http_server.h"

namespace glcave::console {

// What a button's press carries to the host: the page's choice and what the console knows.
struct ControlRequest {
  std::string node;   // per-node controls: ?node=NAME
  std::string value;  // controls with choices: ?value=ONE-OF-THEM
  // The head pose of the latest frame a live wall reported (Recentre needs it).
  std::optional<std::array<float, 3>> head_position;
  std::array<float, 4> head_orientation{0, 0, 0, 1};  // x, y, z, w
  // Per-node controls: the boot id of the node's process, while it is alive.
  std::optional<uint32_t> node_boot;
  // Sends an operator Control on the stream's group (the cluster console's way to the master
  // and the walls, docs/console.md); set when the console hears the stream. "" when sent,
  // else why not (no master heard yet, ...).
  std::function<std::string(noglp::Control)> send_to_stream;
};

// One button of the page. `act` is empty when the host cannot do it; `unavailable` then says
// why (shown on the page, and answered 409 to a POST).
struct Control {
  std::string id;     // pause, resume, stereo, recentre, restart
  std::string label;  // button text
  std::string unavailable;
  bool per_node = false;  // needs ?node=NAME
  // Returns "" on success, or one line saying why it failed. Runs on the console thread.
  std::function<std::string(const ControlRequest&)> act;
  // A choice the page offers beside the button (the request's value must be one of them);
  // `current` says which is in force (read on the console thread for every page).
  std::vector<std::string> choices;
  std::function<std::string()> current;
};

struct ConsoleOptions {
  std::string listen = "127.0.0.1:0";      // HTTP
  std::string status = "127.0.0.1:0";      // where nodes report: a local address or a group
  std::string interface_addr = "0.0.0.0";  // to join a status group on
  std::string key;                         // "" = no token
  int liveness_ms = 2000;
  std::vector<std::string> expected_nodes;
  cave::CaveConfig cave;
  std::vector<Control> controls;
  std::function<std::string()>
      paused_note;  // a line shown on the page (e.g. "paused"), may be empty
  ServerLimits limits;
  // The stream to watch for the master's row (stream_monitor.h): the CAVE's group; none
  // (the row is absent) when not set or in unicast mode.
  std::optional<NetConfig> stream;
  // Name the console's Controls carry (the master's and walls' logs show it).
  std::string name = "console";
};

class Console {
 public:
  static std::unique_ptr<Console> start(ConsoleOptions options, std::string* err);
  ~Console();
  std::string url() const;            // http://a.b.c.d:port/
  std::string statusAddress() const;  // "a.b.c.d:port" the nodes send to
  ServerStats serverStats() const;
  // The host's word on a node, from any thread (glcave run: "restarting" when it killed or
  // lost a slave); shown until the node's next process reports. An empty state clears it.
  void noteNode(const std::string& node, const std::string& state, const std::string& note);
  void setMasterPid(int pid);

 private:
  struct Impl;
  explicit Console(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The page's files, embedded at build time (page_assets.cpp, generated from tools/console/page).
struct Asset {
  const char* path;  // "/index.html"
  const char* content_type;
  const unsigned char* data;
  size_t size;
};
const std::vector<Asset>& pageAssets();

// True when `a` and `b` are equal, in time independent of where they differ.
bool sameSecret(const std::string& a, const std::string& b);

}  // namespace glcave::console
