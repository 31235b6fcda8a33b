#include "tools/glcave_run.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "common/cave_config.h"
#include "common/image_io.h"
#include "common/run_control.h"
#include "common/swap_spread.h"
#include "common/unfold.h"
#include "protocol/net_config.h"
#include "tools/console/console.h"
#include "tools/console/console_cmd.h"

namespace glcave::tools {
namespace {

// The environment glcave run had before it set the program's (the shim, GLCAVE_*): a slave
// started again while the program runs must not inherit the shim.
std::string g_preload_before;
bool g_had_preload = false;
const char* const kProgramEnv[] = {
    "GLCAVE_STREAM",     "GLCAVE_GROUP",    "GLCAVE_PORT",          "GLCAVE_INTERFACE",
    "GLCAVE_EXPECT",     "GLCAVE_WAIT_MS",  "GLCAVE_BARRIER",       "GLCAVE_SWAP_LOG",
    "GLCAVE_MAX_FRAMES", "GLCAVE_HEAD_LOG", "GLCAVE_HEAD_ORDER",    "GLCAVE_HEAD_PATH",
    "GLCAVE_HEAD",       "GLCAVE_CONTROL",  "GLCAVE_HAND_LEFT",     "GLCAVE_HAND_RIGHT",
    "GLCAVE_KEY",        "GLCAVE_HEAD_HID", "GLCAVE_SWAP_PRIORITY", "GLCAVE_STATUS_TO"};

pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err,
            bool slave_env = false) {
  pid_t pid = fork();
  if (pid != 0) return pid;
  if (slave_env) {
    for (const char* v : kProgramEnv) unsetenv(v);
    if (g_had_preload)
      setenv("LD_PRELOAD", g_preload_before.c_str(), 1);
    else
      unsetenv("LD_PRELOAD");
  }
  if (!out.empty()) freopen(out.c_str(), "w", stdout);
  if (!err.empty()) freopen(err.c_str(), "w", stderr);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "glcave run: cannot run %s: %s\n", argv[0], std::strerror(errno));
  _exit(127);
}

int waitFor(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string findSlave(const std::string& self_dir) {
  for (const char* rel : {"/../slave/glcave-slave", "/glcave-slave"}) {
    std::string p = self_dir + rel;
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return "glcave-slave";  // from PATH
}

std::string field(const std::string& line, const std::string& key) {
  size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return "?";
  at += key.size() + 2;
  return line.substr(at, line.find(' ', at) - at);
}

// The last frame number all walls dumped.
std::string lastFrameName(const std::string& dir) {
  std::string last;
  std::error_code ec;
  for (auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string n = e.path().filename().string();
    if (n.rfind("frame_", 0) == 0 && n > last) last = n;
  }
  return last;
}

// Children to stop when glcave run itself is asked to stop (SIGINT, SIGTERM): the program
// and the slaves, so none outlives it. Written before the handler can run; read by it only.
constexpr int kMaxChildren = 256;
volatile sig_atomic_t g_children_n = 0;
pid_t g_children[kMaxChildren];
volatile sig_atomic_t g_stopping = 0;

void addChild(pid_t pid) {
  if (pid > 0 && g_children_n < kMaxChildren) {
    g_children[g_children_n] = pid;
    g_children_n = g_children_n + 1;
  }
}

void onStopSignal(int) {
  g_stopping = 1;
  for (int k = 0; k < g_children_n; ++k) {
    kill(g_children[k], SIGCONT);  // a paused program must be able to die
    kill(g_children[k], SIGTERM);
  }
}

int64_t steadyMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Whether the window back end gives a quad-buffer wall its stereo window on this display,
// asked of glcave-slave itself (`--probe-stereo`: the slave's own window, hints and GL_STEREO
// check, then exit 0 granted or 3 refused, before any network). 0: granted; 3: refused, the
// slave's reason in *why; anything else: the probe failed or did not answer within 20 s, why.
int probeStereo(const std::string& slave, const std::string& config, const std::string& wall,
                bool emulate, const std::string& logs, std::string* why) {
  std::vector<std::string> args = {slave,  "--name",        "stereo-probe", "--config",
                                   config, "--wall",        wall,           "--backend",
                                   "glfw", "--probe-stereo"};
  if (emulate) args.push_back("--emulate-quad-buffer");
  const std::string out = logs + "/stereo-probe.txt", err = logs + "/stereo-probe.log";
  pid_t pid = spawn(args, out, err);
  if (pid < 0) return *why = "cannot start glcave-slave for the stereo probe", -1;
  int status = 0, rc = -1;
  for (int64_t until = steadyMs() + 20000; rc < 0;) {
    pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    } else if (done < 0 && errno != EINTR) {
      return *why = "the stereo probe was lost", -1;
    } else if (steadyMs() > until || g_stopping) {
      kill(pid, SIGKILL);
      waitFor(pid);
      return *why = "the stereo probe did not answer within 20 s (see " + err + ")", -1;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::ifstream in(out);
  std::string line, answer;
  while (std::getline(in, line))
    if (line.rfind("probe-stereo ", 0) == 0) answer = line.substr(13);
  if (rc == 0 && answer == "granted") return 0;
  if (rc == 3 && answer.rfind("refused: ", 0) == 0) return *why = answer.substr(9), 3;
  *why = "the stereo probe failed (exit " + std::to_string(rc) + ", see " + err + ")";
  return -1;
}

// The slaves glcave run supervises, shared between its supervision loop (main thread) and
// the console's Restart button (console thread). A restart asked by the operator sends
// SIGTERM, then SIGKILL after kRestartGraceMs; the loop starts the slave again and does not
// count it against the crash limit.
constexpr int64_t kRestartGraceMs = 2000;
struct Supervisor {
  std::mutex mu;
  std::vector<std::string> nodes;
  std::vector<pid_t> pids;                     // > 0 while running; else -(exit code) - 1
  std::vector<int64_t> operator_since;         // > 0: the operator asked for a restart at this time
  bool stopping = false;                       // the program ended: nothing is started again
  std::vector<int64_t> started_at;             // when each slave was (re)started
  std::vector<std::vector<std::string>> args;  // each slave's command line

  // The program's run-control file (GLCAVE_CONTROL, common/run_control.h): the console's
  // Pause, Resume, Recentre and stereo switch (console/control_desk.h) are written to it.
  std::string control_path;
  std::string writeControl(const runctl::RunControl& c) {
    std::lock_guard<std::mutex> lock(mu);
    if (stopping) return "the program has ended";
    std::string err;
    if (!runctl::writeRunControl(control_path, c, &err)) return err;
    std::string text = runctl::formatRunControl(c);  // its first line is a comment
    std::fprintf(stderr, "glcave run: by the operator: %s",
                 text.substr(text.find('\n') + 1).c_str());
    return "";
  }

  // The console's Restart (per node). "" on success, else why not.
  std::string restart(const std::string& node) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = std::find(nodes.begin(), nodes.end(), node);
    if (it == nodes.end())
      return "'" + node.substr(0, 64) + "' is not a slave this glcave run started";
    size_t k = static_cast<size_t>(it - nodes.begin());
    if (stopping) return "the program has ended: nothing is restarted";
    if (operator_since[k]) return node + " is restarting already";
    if (pids[k] <= 0)
      return node + " has ended (exit " + std::to_string(-pids[k] - 1) + ") and is not restarted";
    operator_since[k] = steadyMs();
    std::fprintf(stderr, "glcave run: wall %s: restart asked by the operator (SIGTERM to %d)\n",
                 node.c_str(), static_cast<int>(pids[k]));
    kill(pids[k], SIGTERM);
    return "";
  }
  // With mu held: SIGKILL to those that outlived their grace.
  void escalate(int64_t now) {
    for (size_t k = 0; k < pids.size(); ++k)
      if (operator_since[k] && pids[k] > 0 && now - operator_since[k] > kRestartGraceMs &&
          now - operator_since[k] < kRestartGraceMs + 1'000'000) {
        std::fprintf(stderr, "glcave run: wall %s did not end on SIGTERM within %lld ms: SIGKILL\n",
                     nodes[k].c_str(), static_cast<long long>(kRestartGraceMs));
        kill(pids[k], SIGKILL);
        operator_since[k] -= 1'000'000;  // once (still nonzero: the restart is the operator's)
      }
  }
};

}  // namespace

int cmdSlave(int argc, char** argv, const std::string& self_dir) {
  std::vector<std::string> args = {findSlave(self_dir)};
  bool named = false;
  std::string wall;
  for (int k = 0; k < argc; ++k) {
    args.push_back(argv[k]);
    if (!std::strcmp(argv[k], "--name")) named = true;
    if (!std::strcmp(argv[k], "--wall") && k + 1 < argc) wall = argv[k + 1];
  }
  if (!named && !wall.empty()) args.insert(args.begin() + 1, {"--name", wall});
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  execvp(av[0], av.data());
  std::fprintf(stderr, "glcave slave: cannot run %s: %s\n", av[0], std::strerror(errno));
  return 127;
}

int cmdUnfold(int argc, char** argv) {
  std::string out;
  std::map<std::string, Image> walls;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) {
      out = argv[++i];
      continue;
    }
    size_t eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "glcave unfold: expected WALL=IMAGE.png, got '%s'\n", a.c_str());
      return 2;
    }
    std::string err;
    if (!readPng(a.substr(eq + 1), &walls[a.substr(0, eq)], &err)) {
      std::fprintf(stderr, "glcave unfold: %s\n", err.c_str());
      return 1;
    }
  }
  if (out.empty()) return std::fprintf(stderr, "glcave unfold: needs -o OUT.png\n"), 2;
  std::string ignored, err;
  Image img = cave::unfoldCave(walls, &ignored);
  if (!ignored.empty())
    std::fprintf(stderr, "glcave unfold: not a CAVE wall name: %s\n", ignored.c_str());
  if (img.rgba.empty())
    return std::fprintf(stderr, "glcave unfold: no front/left/right/floor/ceiling image\n"), 1;
  if (!writePng(out, img, &err)) return std::fprintf(stderr, "glcave unfold: %s\n", err.c_str()), 1;
  return 0;
}

int cmdRun(int argc, char** argv, const std::string& shim, const std::string& self_dir) {
  std::string config_path, dump, frames;
  bool console = false;
  std::string console_listen;
  bool window = false;
  bool pass_times = false;
  bool emulate_quad = false;
  int i = 0;
  for (; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") {
      ++i;
      break;
    }
    if (a == "--config" && i + 1 < argc)
      config_path = argv[++i];
    else if (a == "--dump" && i + 1 < argc)
      dump = argv[++i];
    else if (a == "--frames" && i + 1 < argc)
      frames = argv[++i];
    else if (a == "--console") {
      console = true;
      // An optional ADDR:PORT follows.
      if (i + 1 < argc && parseHostPort(argv[i + 1])) console_listen = argv[++i];
    } else if (a == "--window") {
      window = true;  // each slave in a window (GLFW on this X display) instead of headless
    } else if (a == "--pass-times") {
      pass_times = true;  // each slave times its eye passes (glcave-slave --pass-times)
    } else if (a == "--emulate-quad-buffer") {
      // Tests only (not in the usage): the stereo probe and every quad-buffer slave use
      // glcave-slave --emulate-quad-buffer, a stereo window's stand-in on a display without.
      emulate_quad = true;
    } else {
      std::fprintf(stderr, "glcave run: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (config_path.empty() || i >= argc) {
    std::fprintf(stderr,
                 "glcave run: usage: glcave run --config CAVE.json [--frames N] [--dump DIR] "
                 "[--window] [--pass-times] [--console [ADDR:PORT]] -- APP [ARGS...]\n");
    return 2;
  }
  if (emulate_quad && !window)
    return std::fprintf(stderr, "glcave run: --emulate-quad-buffer needs --window\n"), 2;
  std::string err;
  auto cave = cave::loadCaveConfig(config_path, &err);
  if (!cave) return std::fprintf(stderr, "glcave run: %s\n", err.c_str()), 2;
  if (shim.empty())
    return std::fprintf(stderr,
                        "glcave run: libglcave_netdriver.so not found (set GLCAVE_NETDRIVER)\n"),
           1;
  std::string logs = dump.empty() ? std::filesystem::temp_directory_path().string() +
                                        "/glcave-run-" + std::to_string(getpid())
                                  : dump;
  std::filesystem::create_directories(logs);

  // One slave per wall and eye, all on this host; each waits for the program's stream. A
  // wall in "separate" stereo gets a slave per eye (NAME-left, NAME-right); side-by-side,
  // top-bottom and anaglyph walls replay each frame once per eye inside one slave. A
  // quad-buffer wall gets one slave drawing both eyes into its stereo window (quad) with
  // --window where the display has a stereo visual (asked once, of glcave-slave
  // --probe-stereo on the first such wall), else a slave per eye as "separate" (the headless
  // back ends have no stereo buffers).
  struct View {
    std::string node, wall, eye;
    bool quad = false;  // one slave, both eyes: its dump has DIR/NODE/left and /right
  };
  std::string slave = findSlave(self_dir);
  std::string no_stereo;  // why quad-buffer walls get a slave per eye
  const auto first_quad =
      std::find_if(cave->walls.begin(), cave->walls.end(),
                   [](const cave::Wall& w) { return w.stereo == cave::Stereo::kQuadBuffer; });
  if (first_quad != cave->walls.end()) {
    if (!window) {
      no_stereo = "on headless slaves (no stereo buffers): one slave per eye";
    } else {
      std::string why;
      int probe = probeStereo(slave, config_path, first_quad->name, emulate_quad, logs, &why);
      if (probe == 3) {
        std::fprintf(stderr, "glcave run: --window: this display has no stereo visual (%s)\n",
                     why.c_str());
        no_stereo = ", but the window has no stereo visual: one window slave per eye";
      } else if (probe != 0) {
        std::fprintf(stderr, "glcave run: --window: %s\n", why.c_str());
        no_stereo = ", but the stereo probe failed: one window slave per eye";
      }
    }
  }
  std::vector<View> views;
  for (const auto& w : cave->walls) {
    if (w.stereo == cave::Stereo::kQuadBuffer && no_stereo.empty()) {
      std::fprintf(
          stderr, "glcave run: wall %s: quad-buffer stereo in one window slave (%s)\n",
          w.name.c_str(),
          emulate_quad ? "emulated: --emulate-quad-buffer" : "GL_BACK_LEFT, GL_BACK_RIGHT");
      views.push_back({w.name, w.name, "centre", true});
    } else if (w.stereo == cave::Stereo::kSeparate || w.stereo == cave::Stereo::kQuadBuffer) {
      if (w.stereo == cave::Stereo::kQuadBuffer)
        std::fprintf(stderr, "glcave run: wall %s: quad-buffer stereo%s%s (%s-left, %s-right)\n",
                     w.name.c_str(), no_stereo[0] == ',' ? "" : " ", no_stereo.c_str(),
                     w.name.c_str(), w.name.c_str());
      views.push_back({w.name + "-left", w.name, "left"});
      views.push_back({w.name + "-right", w.name, "right"});
    } else {
      views.push_back({w.name, w.name, "centre"});
    }
  }
  Supervisor sup;
  std::vector<pid_t>& pids = sup.pids;
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  // The console's Pause, Resume and Recentre reach the program through this file.
  sup.control_path = logs + "/run-control";
  if (!runctl::writeRunControl(sup.control_path, {}, &err))
    return std::fprintf(stderr, "glcave run: %s\n", err.c_str()), 1;
  setenv("GLCAVE_CONTROL", sup.control_path.c_str(), 1);
  console::ControlDesk desk(console::ControlDesk::caveCentre(*cave),
                            [&sup](const runctl::RunControl& c, const console::ControlRequest&) {
                              return sup.writeControl(c);
                            });
  // The operator's console (docs/console.md): slaves report to it on a loopback port.
  std::unique_ptr<console::Console> con;
  if (console) {
    console::ConsoleOptions co = console::optionsFromConfig(*cave, config_path);
    co.listen = console_listen.empty() ? cave->console.listen : console_listen;
    co.status = "127.0.0.1:0";
    co.expected_nodes.clear();
    for (const auto& v : views) co.expected_nodes.push_back(v.node);
    co.controls = console::standardControls();
    desk.install(co.controls);
    for (auto& c : co.controls) {
      if (c.id != "restart") continue;
      c.unavailable.clear();
      c.act = [&sup](const console::ControlRequest& r) { return sup.restart(r.node); };
    }
    co.paused_note = [&desk] {
      return desk.control().paused ? std::string("paused by the operator") : std::string();
    };
    std::string cerr;
    con = console::Console::start(std::move(co), &cerr);
    if (!con) return std::fprintf(stderr, "glcave run: --console: %s\n", cerr.c_str()), 2;
    std::fprintf(stderr, "glcave run: console at %s%s (nodes report to %s)\n", con->url().c_str(),
                 cave->console.key.empty() ? "" : "?token=... (console.key)",
                 con->statusAddress().c_str());
  }
  std::string names;
  std::string nodes = "master";
  for (const auto& v : views) nodes += "," + v.node;
  std::vector<std::vector<std::string>>& slave_args = sup.args;
  for (const auto& v : views) {
    std::vector<std::string> args = {
        slave,    "--name",    v.node,  "--config",   config_path,
        "--wall", v.wall,      "--eye", v.eye,        "--timeout-ms",
        "60000",  "--barrier", nodes,   "--swap-log", logs + "/swap-" + v.node + ".log"};
    if (!dump.empty()) args.insert(args.end(), {"--dump", dump + "/" + v.node});
    if (window) args.insert(args.end(), {"--backend", "glfw"});
    if (v.quad && emulate_quad) args.push_back("--emulate-quad-buffer");
    if (pass_times) args.push_back("--pass-times");
    // GLCAVE_SWAP_FINISH=0 (for comparisons): no glFinish before the Ready, in the walls as
    // in the shim, which reads it from the environment.
    if (const char* f = std::getenv("GLCAVE_SWAP_FINISH"); f && std::string(f) == "0")
      args.push_back("--no-swap-finish");
    if (con)
      args.insert(args.end(), {"--status-to", con->statusAddress(), "--status-interval-ms",
                               std::to_string(cave->console.interval_ms), "--thumbnail",
                               std::to_string(cave->console.thumbnail)});
    {
      std::lock_guard<std::mutex> lock(sup.mu);
      pids.push_back(spawn(args, logs + "/" + v.node + ".txt", logs + "/" + v.node + ".log"));
      sup.nodes.push_back(v.node);
      sup.operator_since.push_back(0);
      sup.started_at.push_back(steadyMs());
      addChild(pids.back());
      slave_args.push_back(args);
    }
    names += (names.empty() ? "" : ",") + v.node;
  }
  std::fprintf(stderr, "glcave run: %zu walls of %s, program %s\n", cave->walls.size(),
               config_path.c_str(), argv[i]);

  // The program under the shim, streaming to them.
  std::string preload = shim;
  if (const char* old = std::getenv("LD_PRELOAD")) {
    g_had_preload = true;
    g_preload_before = old;
    if (*old) preload += std::string(":") + old;
  }
  setenv("LD_PRELOAD", preload.c_str(), 1);
  setenv("GLCAVE_STREAM", "1", 1);
  setenv("GLCAVE_GROUP", cave->net.group.c_str(), 1);
  setenv("GLCAVE_PORT", std::to_string(cave->net.port).c_str(), 1);
  setenv("GLCAVE_INTERFACE", cave->net.interface_addr.c_str(), 1);
  if (!cave->net.key_hex.empty()) setenv("GLCAVE_KEY", cave->net.key_hex.c_str(), 1);
  setenv("GLCAVE_EXPECT", names.c_str(), 1);
  setenv("GLCAVE_WAIT_MS", "20000", 1);
  setenv("GLCAVE_BARRIER", "1", 1);  // every wall and the program swap together
  setenv("GLCAVE_SWAP_LOG", (logs + "/swap-master.log").c_str(), 1);
  if (cave->net.swap_priority)
    setenv("GLCAVE_SWAP_PRIORITY", std::to_string(cave->net.swap_priority).c_str(), 1);
  if (!frames.empty()) setenv("GLCAVE_MAX_FRAMES", frames.c_str(), 1);
  // The master's own status reports (its FDP sender's counters) go to the console as the
  // slaves' do (docs/console.md "The master's row").
  if (con) setenv("GLCAVE_STATUS_TO", con->statusAddress().c_str(), 1);
  // The head and hands the master sends with every frame, from the config's tracker.
  auto logPath = [&](const std::string& file) {  // relative to the config
    std::filesystem::path f = file;
    if (f.is_relative()) f = std::filesystem::path(config_path).parent_path() / f;
    return f.string();
  };
  // A fixed pose with its orientation (w, x, y, z: common/tracking.h), so a turned head turns
  // every wall's eyes; a HID source reads only the position from it.
  auto fixedSpec = [](const cave::Tracker& t) {
    char pose[192];
    const glm::dquat& q = t.orientation;
    std::snprintf(pose, sizeof pose, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", t.position.x,
                  t.position.y, t.position.z, q.w, q.x, q.y, q.z);
    return std::string(pose);
  };
  const auto& tr = cave->tracker;
  if (tr.source == "log") {
    setenv("GLCAVE_HEAD_LOG", logPath(tr.file).c_str(), 1);
    setenv("GLCAVE_HEAD_ORDER", tr.quaternion_order.c_str(), 1);
  } else if (tr.source == "path") {
    setenv("GLCAVE_HEAD_PATH", "circle", 1);
  } else if (tr.source == "hid") {  // the device's orientation at the configured position
    setenv("GLCAVE_HEAD_HID", tr.hidSpec().c_str(), 1);
    setenv("GLCAVE_HEAD", fixedSpec(tr).c_str(), 1);
  } else {
    setenv("GLCAVE_HEAD", fixedSpec(tr).c_str(), 1);
  }
  for (const auto& [var, hand] : {std::pair{"GLCAVE_HAND_LEFT", &cave->left_hand},
                                  std::pair{"GLCAVE_HAND_RIGHT", &cave->right_hand}}) {
    if (!*hand) continue;
    const auto& h = **hand;
    std::string spec = h.source == "path"  ? std::string("path")
                       : h.source == "log" ? "log:" + logPath(h.file)
                                           : fixedSpec(h);
    setenv(var, spec.c_str(), 1);
  }
  std::vector<std::string> app_args(argv + i, argv + argc);
  pid_t app = g_stopping ? -1 : spawn(app_args, "", "");
  addChild(app);
  if (con && app > 0) con->setMasterPid(app);

  if (g_stopping && app > 0) kill(app, SIGTERM);
  // While the program runs, a slave that dies (a crash, a kill) is started again: it joins
  // the running session late, through the master's state journal (docs/gl-stream.md "Late
  // join"). At most kMaxRestarts times per wall; each old log is kept as NODE.runK.log.
  constexpr int kMaxRestarts = 5;
  std::vector<int> restarts(views.size(), 0), operator_restarts(views.size(), 0),
      runs(views.size(), 0);
  int app_rc = 130;
  // Polled (not a blocking wait) so that an operator's restart can be escalated to SIGKILL;
  // the lock covers reaping and the pid table, so the console never signals a reaped pid.
  std::unique_lock<std::mutex> lock(sup.mu);
  while (app > 0) {
    int status = 0;
    pid_t done = waitpid(-1, &status, WNOHANG);
    if (done == 0) {
      sup.escalate(steadyMs());
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      lock.lock();
      continue;
    }
    if (done < 0) {
      if (errno == EINTR) continue;
      break;
    }
    int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (done == app) {
      app_rc = rc;
      break;
    }
    auto it = std::find(pids.begin(), pids.end(), done);
    if (it == pids.end()) continue;
    size_t k = static_cast<size_t>(it - pids.begin());
    bool by_operator = sup.operator_since[k] != 0;
    sup.operator_since[k] = 0;
    std::string how = std::string(WIFEXITED(status) ? "exit " : "signal ") +
                      std::to_string(WIFEXITED(status) ? rc : WTERMSIG(status));
    if (g_stopping || (!by_operator && (rc == 0 || restarts[k] >= kMaxRestarts))) {
      *it = -rc - 1;  // ended: its code for the summary below
      if (rc != 0 && !g_stopping)
        std::fprintf(stderr, "glcave run: wall %s ended (%s), not restarted again\n",
                     views[k].node.c_str(), how.c_str());
      continue;
    }
    std::string base = logs + "/" + views[k].node;
    // Each old log is kept as NODE.runK (K counts every start again, the operator's too).
    ++runs[k];
    std::string keep = base + ".run" + std::to_string(runs[k]);
    std::rename((base + ".txt").c_str(), (keep + ".txt").c_str());
    std::rename((base + ".log").c_str(), (keep + ".log").c_str());
    if (by_operator) {
      ++operator_restarts[k];
      const char* why = "restarted by the operator";
      std::fprintf(stderr, "glcave run: wall %s (%s): %s\n", views[k].node.c_str(), how.c_str(),
                   why);
      if (con) con->noteNode(views[k].node, "restarting", why);
    } else {
      ++restarts[k];
      std::fprintf(stderr, "glcave run: wall %s died (%s): started again (%d of %d)\n",
                   views[k].node.c_str(), how.c_str(), restarts[k], kMaxRestarts);
      if (con)
        con->noteNode(views[k].node, "restarting",
                      "died (" + how + "): started again (" + std::to_string(restarts[k]) + " of " +
                          std::to_string(kMaxRestarts) + ")");
    }
    *it = spawn(slave_args[k], base + ".txt", base + ".log", true);
    sup.started_at[k] = steadyMs();
    addChild(*it);
  }
  sup.stopping = true;
  lock.unlock();
  unsetenv("LD_PRELOAD");

  int worst = 0;
  for (size_t k = 0; k < pids.size(); ++k) {
    int rc = pids[k] > 0 ? waitFor(pids[k]) : -pids[k] - 1;
    std::ifstream in(logs + "/" + views[k].node + ".txt");
    std::string line, summary;
    while (std::getline(in, line))
      if (line.rfind("slave ", 0) == 0) summary = line;
    std::string passes;
    if (views[k].quad)  // both eyes in one stereo window, or mono if the slave was refused it
      passes = field(summary, "quad_buffer") == "1"
                   ? ", quad-buffer: " + field(summary, "eye_passes") + " eye passes"
                   : ", quad-buffer wall drawn mono (the slave had no stereo window: see " + logs +
                         "/" + views[k].node + ".log)";
    if (pass_times && field(summary, "passes_timed") != "?")
      passes += ", eye pass " + field(summary, "pass_ms_median") + " ms median, " +
                field(summary, "pass_ms_max") + " max (" + field(summary, "passes_timed") + ")";
    std::fprintf(
        stderr, "  wall %-8s frames %s, %s fps, %s bytes/frame, frames hidden %s%s%s\n",
        views[k].node.c_str(), field(summary, "frames").c_str(), field(summary, "fps").c_str(),
        field(summary, "bytes_per_frame").c_str(), field(summary, "frames_hidden").c_str(),
        passes.c_str(),
        rc ? (" (exit " + std::to_string(rc) + ", see " + logs + "/" + views[k].node + ".log)")
                 .c_str()
           : "");
    if (restarts[k] || operator_restarts[k])
      std::fprintf(stderr, "  wall %-8s restarted %d times%s; joined late at frame %s\n",
                   views[k].node.c_str(), restarts[k] + operator_restarts[k],
                   operator_restarts[k]
                       ? (" (" + std::to_string(operator_restarts[k]) + " by the operator)").c_str()
                       : "",
                   field(summary, "joined_at_frame").c_str());
    worst = std::max(worst, rc);
  }
  std::vector<std::string> swap_logs = {logs + "/swap-master.log"};
  for (const auto& v : views) swap_logs.push_back(logs + "/swap-" + v.node + ".log");
  // The release from the barrier (the second field of every line), and when the swap call
  // returned (the sixth): the frame on screen, llvmpipe's rendering included unless the
  // nodes finished it before their Ready (docs/performance.md "Swap barrier").
  if (auto s = swapSpread(swap_logs, &err)) {
    std::fprintf(
        stderr,
        "glcave run: swap lock over %zu frames, %zu nodes: spread median %.3f ms, p99 %.3f "
        "ms, max %.3f ms\n",
        s->frames, s->nodes, s->median_ms, s->p99_ms, s->max_ms);
    if (auto d = swapSpread(swap_logs, &err, 5)) {
      // The walls alone too: the master's own window is not one of them, and its swap into
      // the X server is the longest (docs/performance.md "Swap barrier").
      std::string walls;
      if (swap_logs.size() > 2) {
        auto w = swapSpread({swap_logs.begin() + 1, swap_logs.end()}, &err, 5);
        if (w) {
          char b[128];
          std::snprintf(b, sizeof b, " (the walls alone: median %.3f ms, p99 %.3f ms, max %.3f ms)",
                        w->median_ms, w->p99_ms, w->max_ms);
          walls = b;
        }
      }
      std::fprintf(stderr,
                   "glcave run: swap calls returned over %zu frames: spread median %.3f ms, p99 "
                   "%.3f ms, max %.3f ms%s\n",
                   d->frames, d->median_ms, d->p99_ms, d->max_ms, walls.c_str());
    }
  } else
    std::fprintf(stderr, "glcave run: no swap-lock figures: %s\n", err.c_str());
  if (!dump.empty()) {
    // The unfolded picture of the last frame (per eye for stereo walls: cave-left/right.png;
    // a mono wall is in both). A quad-buffer slave's eyes are in DIR/NODE/left and /right
    // (its mono image in DIR/NODE if its window was refused stereo).
    const bool stereo = std::any_of(views.begin(), views.end(),
                                    [](const View& v) { return v.eye != "centre" || v.quad; });
    for (const char* eye : {"centre", "left", "right"}) {
      if (stereo == (std::string(eye) == "centre")) continue;
      std::map<std::string, Image> images;
      std::string last;
      for (const auto& v : views) {
        if (v.eye != eye && v.eye != "centre") continue;
        std::string dir = dump + "/" + v.node;
        if (v.quad && std::filesystem::is_directory(dir + "/" + eye)) dir += std::string("/") + eye;
        if (last.empty()) last = lastFrameName(dir);
        Image img;
        if (!last.empty() && readPng(dir + "/" + last, &img, &err)) images[v.wall] = img;
      }
      Image u = cave::unfoldCave(images);
      std::string file = dump + (stereo ? std::string("/cave-") + eye + ".png" : "/cave.png");
      if (!u.rgba.empty() && writePng(file, u, &err))
        std::fprintf(stderr, "glcave run: unfolded CAVE picture of %s in %s\n", last.c_str(),
                     file.c_str());
    }
  }
  return app_rc ? app_rc : worst;
}

}  // namespace glcave::tools
