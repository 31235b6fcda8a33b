#include "tools/console/console_cmd.h"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "protocol/net_config.h"

namespace glcave::console {
namespace {

volatile sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

}  // namespace

ConsoleOptions optionsFromConfig(const cave::CaveConfig& cave, const std::string&) {
  ConsoleOptions o;
  o.listen = cave.console.listen;
  o.status = cave.console.status;
  o.interface_addr = cave.net.interface_addr;
  o.key = cave.console.key;
  o.liveness_ms = cave.console.liveness_ms;
  o.cave = cave;
  o.stream = cave.net;
  validateNetConfig(*o.stream);  // fills the key from key_hex (loadCaveConfig checked it)
  for (const auto& w : cave.walls) {
    if (w.stereo == cave::Stereo::kSeparate) {
      o.expected_nodes.push_back(w.name + "-left");
      o.expected_nodes.push_back(w.name + "-right");
    } else {
      o.expected_nodes.push_back(w.name);
    }
  }
  return o;
}

std::vector<Control> standardControls() {
  const std::string not_ours =
      "this console did not start the program (glcave console only watches); pause it where "
      "it runs, or run it with glcave run --console";
  return {
      {"pause", "Pause stream", not_ours, false, nullptr, {}, nullptr},
      {"resume", "Resume stream", not_ours, false, nullptr, {}, nullptr},
      {"stereo",
       "Switch stereo mode",
       "this console did not start the slaves (glcave console only watches): a wall's mode is "
       "its slave's (glcave-slave --stereo), set where it runs",
       false,
       nullptr,
       {},
       nullptr},
      {"recentre",
       "Recentre tracker",
       "this console did not start the program (glcave console only watches): the head "
       "offset is the shim's GLCAVE_CONTROL file (docs/console.md), written where it runs",
       false,
       nullptr,
       {},
       nullptr},
      {"restart", "Restart", "this console did not start the slaves", true, nullptr, {}, nullptr},
  };
}

std::string sendStateToMaster(const runctl::RunControl& c, const ControlRequest& r) {
  if (!r.send_to_stream)
    return "this console does not hear the stream (not multicast, or not configured), so it "
           "cannot reach the master";
  return r.send_to_stream(runctl::toControlMessage(c));
}

void installClusterControls(std::vector<Control>& controls, ControlDesk& desk) {
  desk.install(controls);
  for (auto& c : controls) {
    if (c.id != "restart") continue;
    c.unavailable.clear();
    c.act = [](const ControlRequest& r) -> std::string {
      if (!r.node_boot)
        return "'" + r.node.substr(0, 64) +
               "' is not reporting: start its glcave slave again where it runs (a slave "
               "started again joins the running session late by itself)";
      if (r.node == "master") return "the master is the program: restart it where it runs";
      if (!r.send_to_stream)
        return "this console does not hear the stream, so it cannot reach the node";
      noglp::Control m;
      m.kind = noglp::Control::Kind::kRestart;
      m.node = r.node;
      m.boot = *r.node_boot;
      return r.send_to_stream(m);
    };
  }
}

int cmdConsole(int argc, char** argv) {
  std::string config_path, listen;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--config" && i + 1 < argc)
      config_path = argv[++i];
    else if (a == "--listen" && i + 1 < argc)
      listen = argv[++i];
    else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: glcave console --config CAVE.json [--listen ADDR:PORT]\n"
          "  serves the operator's page of a running CAVE; the nodes report to the config's\n"
          "  console.status address (docs/console.md)\n");
      return 0;
    } else {
      std::fprintf(stderr, "glcave console: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (config_path.empty())
    return std::fprintf(stderr,
                        "glcave console: usage: glcave console --config CAVE.json "
                        "[--listen ADDR:PORT]\n"),
           2;
  std::string err;
  auto cave = cave::loadCaveConfig(config_path, &err);
  if (!cave) return std::fprintf(stderr, "glcave console: %s\n", err.c_str()), 2;
  if (!listen.empty() && !parseHostPort(listen))
    return std::fprintf(stderr, "glcave console: --listen %s: expected a.b.c.d:port\n",
                        listen.c_str()),
           2;
  if (cave->console.status.empty())
    return std::fprintf(stderr,
                        "glcave console: %s: console.status is not set, so the nodes have "
                        "nowhere to report (e.g. \"console\": { \"status\": "
                        "\"239.255.42.100:43000\" })\n",
                        config_path.c_str()),
           2;
  ConsoleOptions o = optionsFromConfig(*cave, config_path);
  if (!listen.empty()) o.listen = listen;
  o.controls = standardControls();
  ControlDesk desk(ControlDesk::caveCentre(*cave), sendStateToMaster);
  installClusterControls(o.controls, desk);
  o.paused_note = [&desk] {
    return desk.control().paused ? std::string("paused by the operator (this console)")
                                 : std::string();
  };
  auto con = Console::start(std::move(o), &err);
  if (!con) return std::fprintf(stderr, "glcave console: %s\n", err.c_str()), 1;
  std::fprintf(stderr, "glcave console: %s%s (nodes report to %s); Ctrl-C ends\n",
               con->url().c_str(), cave->console.key.empty() ? "" : "?token=... (console.key)",
               con->statusAddress().c_str());
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  while (!g_stop) pause();
  std::fprintf(stderr, "glcave console: stopped\n");
  return 0;
}

}  // namespace glcave::console
