#include "tools/console/console.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>

#include "protocol/fdp_endpoint.h"
#include "protocol/node_status.h"
#include "protocol/noglp.h"
#include "protocol/udp_socket.h"
#include "protocol/wire.h"
#include "tools/console/console_state.h"
#include "tools/console/stream_monitor.h"

namespace glcave::console {
namespace {

using json = nlohmann::json;

int64_t nowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

HttpResponse text(int status, const std::string& why) {
  return {status, "text/plain; charset=utf-8", errorResponseText(status, why), {}, false};
}

HttpResponse jsonResponse(int status, const json& j) {
  return {status, "application/json", j.dump() + "\n", {}, false};
}

json corner(const glm::dvec3& v) {
  return json::array({v.x, v.y, v.z});
}

}  // namespace

bool sameSecret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

struct Console::Impl {
  ConsoleOptions opt;
  std::unique_ptr<HttpServer> server;
  UdpSocket udp;
  std::string status_address;
  ConsoleState state;
  int wake = -1;
  std::atomic<bool> stop{false};
  std::thread thread;
  int64_t t0 = nowMs();
  mutable std::mutex stats_mu;
  ServerStats stats;
  // The master's row: a passive socket on the stream's group.
  std::optional<UdpSocket> stream_sock;
  std::unique_ptr<StreamMonitor> monitor;
  std::string stream_note;  // why there is no master row, when there is none
  // The operator's Controls to the master and walls: FDP out-of-band datagrams on the group.
  std::optional<UdpSocket> control_sock;
  std::string control_note;  // why there is none
  std::optional<fdp::Key> stream_key;
  uint32_t control_source = fdp::randomId();
  uint64_t control_packet = 0;
  uint32_t control_counter = 0;

  // On the console thread (a control's act). Three copies, 5 ms apart (a lost datagram is not
  // repaired); the receivers act on one (protocol/control_gate.h).
  std::string sendControl(noglp::Control c) {
    if (!monitor) return stream_note;
    if (!control_sock) return control_note;
    if (monitor->session() == 0 || monitor->frame() == 0)
      return "no master heard on the stream yet (a control names the master's session and "
             "frame; the master's swap-barrier Readys carry them)";
    c.seen_frame = monitor->frame();
    c.counter = ++control_counter;
    c.from = opt.name;
    const std::vector<uint8_t> payload = noglp::encode(c);
    std::vector<uint8_t> dg;
    for (int copy = 0; copy < 3; ++copy) {
      if (copy) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      fdp::Header h;
      h.type = fdp::Type::kOob;
      h.session = monitor->session();
      h.source = control_source;
      h.packet = ++control_packet;
      dg.clear();
      fdp::encodeOob(h, fdp::OobBody{payload}, stream_key ? &*stream_key : nullptr, dg);
      if (!control_sock->sendTo(control_sock->groupEndpoint(), dg))
        return "cannot send on the stream's group " + control_sock->groupEndpoint().str();
    }
    return "";
  }
  std::atomic<int> master_pid{0};
  struct Note {
    std::string node, state, note;
  };
  std::mutex notes_mu;
  std::vector<Note> notes;

  // True when there were notes (the page is told at once, not at the next update).
  bool applyNotes() {
    std::vector<Note> n;
    {
      std::lock_guard<std::mutex> lock(notes_mu);
      n.swap(notes);
    }
    for (auto& x : n) state.onHostState(x.node, x.state, x.note);
    return !n.empty();
  }

  explicit Impl(ConsoleOptions o) : opt(std::move(o)), state(opt.liveness_ms, opt.expected_nodes) {}

  json controlsJson() const {
    json a = json::array();
    for (auto& c : opt.controls)
      a.push_back({{"id", c.id},
                   {"label", c.label},
                   {"available", static_cast<bool>(c.act)},
                   {"unavailable", c.unavailable},
                   {"per_node", c.per_node},
                   {"choices", c.choices},
                   {"current", c.current ? c.current() : ""}});
    return a;
  }

  json nodesEvent(int64_t now) const {
    json j = state.nodesJson(now);
    j["note"] = opt.paused_note ? opt.paused_note() : "";
    j["uptime_s"] = static_cast<double>(now - t0) / 1000.0;
    return j;
  }

  json hello(int64_t now) const {
    json walls = json::array();
    for (auto& w : opt.cave.walls)
      walls.push_back({{"name", w.name},
                       {"node", w.node},
                       {"stereo", cave::stereoName(w.stereo)},
                       {"resolution", {w.width, w.height}},
                       {"lower_left", corner(w.screen.lower_left)},
                       {"lower_right", corner(w.screen.lower_right)},
                       {"upper_left", corner(w.screen.upper_left)}});
    json thumbs = json::array();
    for (auto& n : state.nodeNames())
      if (json t = state.thumbJson(n); !t.is_null()) thumbs.push_back(t);
    return {{"name", opt.cave.name},
            {"liveness_ms", opt.liveness_ms},
            {"status_address", status_address},
            {"walls", walls},
            {"state", nodesEvent(now)},
            {"history", state.historyJson()},
            {"thumbs", thumbs},
            {"controls", controlsJson()},
            {"master", stream_note.empty() ? json("from the stream") : json(stream_note)},
            {"hands", opt.cave.left_hand || opt.cave.right_hand
                          ? std::string("from the walls' reports (the frame's tracked poses)")
                          : std::string("not tracked: the CAVE config has no tracker.hands "
                                        "(left, right)")}};
  }

  // Token and Host checks; nullopt when the request may go on.
  std::optional<HttpResponse> refuse(const HttpRequest& r) const {
    if (server->loopbackOnly()) {
      // DNS-rebinding guard: a page served to a browser as some other host name must not
      // reach a console bound to loopback.
      std::string host = r.header("host");
      std::string port = ":" + std::to_string(server->port());
      if (!host.empty() && host != "127.0.0.1" + port && host != "localhost" + port &&
          host != "127.0.0.1" && host != "localhost")
        return text(403, "Host '" + host.substr(0, 80) + "' is not this console");
    }
    if (opt.key.empty()) return std::nullopt;
    if (!r.hasParam("token")) return text(401, "this console needs ?token=KEY (console.key)");
    if (!sameSecret(r.param("token"), opt.key)) return text(403, "wrong token");
    return std::nullopt;
  }

  HttpResponse handle(const HttpRequest& r) {
    int64_t now = nowMs();
    if (r.method != "GET" && r.method != "POST")
      return text(405, "method " + r.method + " (use GET, or POST for /api/control)");
    std::string path = r.path == "/" ? "/index.html" : r.path;
    if (r.method == "GET")
      for (auto& a : pageAssets())
        if (path == a.path)
          return {200,
                  a.content_type,
                  std::string(reinterpret_cast<const char*>(a.data), a.size),
                  {},
                  false};
    if (path != "/events" && path != "/api/state" && path != "/api/control")
      return text(404, "no such page: " + r.path.substr(0, 100));
    if (auto no = refuse(r)) return *no;
    if (path == "/events") {
      if (r.method != "GET") return text(405, "/events takes GET");
      HttpResponse res;
      res.event_stream = true;
      res.body = "retry: 1000\n\n" + HttpServer::sseEvent("hello", hello(now).dump());
      return res;
    }
    if (path == "/api/state") {
      if (r.method != "GET") return text(405, "/api/state takes GET");
      return jsonResponse(200, hello(now));
    }
    // /api/control
    if (r.method != "POST") return text(405, "/api/control takes POST");
    // A custom header: a cross-site form cannot send it (CSRF guard when no key is set).
    if (r.header("x-glcave-console") != "1")
      return text(403, "control requests need the header X-Glcave-Console: 1");
    std::string action = r.param("action");
    for (auto& c : opt.controls) {
      if (c.id != action) continue;
      ControlRequest req;
      req.node = r.param("node");
      std::string& node = req.node;
      if (c.per_node && node.empty()) return text(400, action + " needs ?node=NAME");
      if (!c.act) return jsonResponse(409, {{"ok", false}, {"error", c.unavailable}});
      if (!c.choices.empty()) {
        req.value = r.param("value");
        if (std::find(c.choices.begin(), c.choices.end(), req.value) == c.choices.end()) {
          std::string all;
          for (auto& v : c.choices) all += (all.empty() ? "" : ", ") + v;
          return text(400, action + " needs ?value= one of " + all);
        }
      }
      if (auto w = state.latestWallReport(now)) {
        req.head_position = w->head_position;
        req.head_orientation = w->head_orientation;
      }
      if (!node.empty()) req.node_boot = state.liveBoot(node, now);
      if (monitor) req.send_to_stream = [this](noglp::Control m) { return sendControl(m); };
      std::string e = c.act(req);
      applyNotes();
      std::fprintf(stderr, "glcave console: %s%s%s: %s\n", action.c_str(), node.empty() ? "" : " ",
                   node.c_str(), e.empty() ? "done" : e.c_str());
      if (!e.empty()) return jsonResponse(409, {{"ok", false}, {"error", e}});
      server->broadcast("nodes", nodesEvent(now).dump());
      server->broadcast("controls", controlsJson().dump());
      return jsonResponse(
          200, {{"ok", true},
                {"message", c.label + (req.value.empty() ? "" : " " + req.value) + ": done"}});
    }
    return text(404, "no such control: '" + action.substr(0, 40) + "'");
  }

  void receiveStatus(RecvBatch& batch, int64_t now) {
    while (size_t n = udp.receiveBatch(batch)) {
      for (size_t i = 0; i < n; ++i) {
        std::string err;
        auto m = status::decode(batch.data(i), &err);
        if (!m) {
          state.onBadDatagram(batch.source(i).str() + ": " + err);
          continue;
        }
        if (m->status) state.onStatus(*m->status, now);
        if (m->thumb && state.onThumb(*m->thumb, now))
          server->broadcast("thumb", state.thumbJson(m->thumb->origin.node).dump());
      }
      if (n < batch.capacity()) break;
    }
  }

  static constexpr int64_t kStreamDrainMs = 20;
  void receiveStream(RecvBatch& batch) {
    for (int rounds = 0; rounds < 1024; ++rounds) {
      size_t n = stream_sock->receiveBatch(batch);
      int64_t now_us = fdp::monotonicMicros();
      int64_t wall_us = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
      for (size_t i = 0; i < n; ++i)
        if (!batch.truncated(i)) monitor->onDatagram(batch.data(i), now_us, wall_us);
      if (n < batch.capacity()) break;
    }
  }

  void reportMaster(int64_t now) {
    if (!monitor) return;
    if (auto s = monitor->report(fdp::monotonicMicros())) {
      s->pid = static_cast<uint32_t>(master_pid.load());
      s->interval_ms = 250;
      state.onStreamStatus(*s, now);
    }
  }

  void run() {
    RecvBatch batch(32);
    RecvBatch stream_batch(64);
    int64_t next_master = nowMs() + 250;
    int64_t next_drain = nowMs();
    std::vector<pollfd> fds;
    int64_t next_nodes = nowMs(), next_sample = nowMs() + 1000;
    while (!stop.load()) {
      int64_t now = nowMs();
      fds.clear();
      fds.push_back({wake, POLLIN, 0});
      fds.push_back({udp.fd(), POLLIN, 0});
      // The stream's socket is not polled: it is drained every kStreamDrainMs (the kernel
      // buffers 4 MiB meanwhile), so that the console thread wakes 50 times a second, not
      // once per datagram of the stream.
      fds.push_back({-1, POLLIN, 0});
      server->addPollFds(fds);
      int64_t next_wake = std::min({next_nodes, next_sample, next_master});
      if (stream_sock) next_wake = std::min(next_wake, next_drain);
      int timeout = static_cast<int>(std::max<int64_t>(0, next_wake - now));
      int st = server->timeoutMs(now);
      if (st >= 0) timeout = std::min(timeout, st);
      if (poll(fds.data(), fds.size(), timeout) < 0 && errno != EINTR) break;
      now = nowMs();
      if (fds[0].revents & POLLIN) {
        uint64_t v;
        (void)!read(wake, &v, sizeof v);
      }
      if (fds[1].revents & POLLIN) receiveStatus(batch, now);
      if (stream_sock && now >= next_drain) {
        receiveStream(stream_batch);
        next_drain = now + kStreamDrainMs;
      }
      if (applyNotes()) next_nodes = now;
      if (now >= next_master) {
        reportMaster(now);
        next_master = now + 250;
      }
      server->handle(fds, 3, now);
      if (now >= next_nodes) {
        server->broadcast("nodes", nodesEvent(now).dump());
        next_nodes = now + 500;
      }
      if (now >= next_sample) {
        server->broadcast("sample", state.sample(now, static_cast<double>(now - t0) / 1000).dump());
        next_sample += 1000;
        if (next_sample < now) next_sample = now + 1000;
      }
      std::lock_guard<std::mutex> lock(stats_mu);
      stats = server->stats();
    }
  }
};

Console::Console(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<Console> Console::start(ConsoleOptions options, std::string* err) {
  auto impl = std::make_unique<Impl>(std::move(options));
  Impl* p = impl.get();
  // The status socket: a group is joined as the stream's receivers do; otherwise bound.
  auto to = Endpoint::parse(p->opt.status);
  if (!to) {
    *err = "console status address '" + p->opt.status + "' is not a.b.c.d:port";
    return nullptr;
  }
  uint32_t host = ntohl(to->addr_be);
  std::optional<UdpSocket> sock;
  if ((host >> 28) == 0xE) {
    NetConfig n;
    n.group = formatIpv4(host);
    n.port = to->port;
    n.interface_addr = p->opt.interface_addr;
    n.recv_buffer = size_t{4} << 20;
    sock = UdpSocket::openGroupReceiver(n, err);
  } else {
    sock = UdpSocket::openBound(*to, err, {size_t{4} << 20, size_t{64} << 10});
  }
  if (!sock) return nullptr;
  p->udp = std::move(*sock);
  p->status_address = (host >> 28) == 0xE ? p->opt.status : p->udp.localEndpoint().str();
  // The stream's group, heard passively for the master's row.
  if (p->opt.stream && p->opt.stream->mode != NetConfig::Mode::kUnicast) {
    NetConfig n = *p->opt.stream;
    n.recv_buffer = size_t{4} << 20;
    std::string serr;
    auto ss = UdpSocket::openGroupReceiver(n, &serr);
    if (ss) {
      p->stream_sock = std::move(*ss);
      p->monitor = std::make_unique<StreamMonitor>(fdp::keyOf(n));
      p->stream_key = fdp::keyOf(n);
      p->state.expect("master");
      std::string cerr;
      auto cs = UdpSocket::openSender(n, &cerr);
      if (cs)
        p->control_sock = std::move(*cs);
      else
        p->control_note = "cannot send on the stream's group: " + cerr;
    } else {
      p->stream_note = "no master row: cannot listen to the stream's group: " + serr;
    }
  } else if (p->opt.stream) {
    p->stream_note = "no master row: a unicast stream cannot be heard by a third party";
  } else {
    p->stream_note = "no master row: this console does not know the stream";
  }
  p->server = HttpServer::open(
      p->opt.listen, p->opt.limits, [p](const HttpRequest& r) { return p->handle(r); }, err);
  if (!p->server) return nullptr;
  p->wake = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  p->thread = std::thread([p] { p->run(); });
  return std::unique_ptr<Console>(new Console(std::move(impl)));
}

Console::~Console() {
  impl_->stop = true;
  uint64_t one = 1;
  (void)!write(impl_->wake, &one, sizeof one);
  if (impl_->thread.joinable()) impl_->thread.join();
  ::close(impl_->wake);
}

std::string Console::url() const {
  return "http://" + impl_->server->address() + "/";
}
std::string Console::statusAddress() const {
  return impl_->status_address;
}
void Console::noteNode(const std::string& node, const std::string& state, const std::string& note) {
  {
    std::lock_guard<std::mutex> lock(impl_->notes_mu);
    impl_->notes.push_back({node, state, note});
  }
  uint64_t one = 1;
  (void)!write(impl_->wake, &one, sizeof one);
}

void Console::setMasterPid(int pid) {
  impl_->master_pid = pid;
}

ServerStats Console::serverStats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mu);
  return impl_->stats;
}

}  // namespace glcave::console
