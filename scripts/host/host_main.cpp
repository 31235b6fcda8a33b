// glcave-host: runs a JavaScript scene the XVR way (OnInit, OnFrame(dt), OnTimer, OnEvent,
// OnExit), loads plugins, renders headless through the slave's display back ends.
//   glcave-host SCENE.js [--headless | --window] [--size WxH] [--frames N] [--dump DIR]
//                        [--set KEY=VALUE ...] [--strict] [--plugin-path DIR ...]
//                        [--events FILE] [--tracker SPEC ...] [--stats]
//                        [--wall-view CONFIG:WALL:EYE]
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "common/image_io.h"
#include "common/tracking.h"
#include "scripts/host/gl_renderer.h"
#include "scripts/host/input.h"
#include "scripts/host/scene_graph.h"
#include "scripts/host/script_host.h"
#include "scripts/host/wall_reference.h"
#include "slave/display.h"

#ifdef GLCAVE_HOST_GLFW
#include <GLFW/glfw3.h>

#include "scripts/host/host_window.h"
#endif

using namespace glcave;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: glcave-host SCENE.js [--headless | --window] [--size WxH] [--frames N]\n"
               "                    [--dump DIR] [--set KEY=VALUE ...] [--strict]\n"
               "                    [--plugin-path DIR ...] [--events FILE] [--tracker SPEC ...]\n"
               "                    [--stats] [--wall-view CONFIG:WALL:EYE]\n");
  return 2;
}

std::string exeDir() {
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return std::filesystem::path(buf).parent_path().string();
}

// CPU time of the calling thread (ms): what the script and the graph walk cost even when the
// machine is loaded (wall-clock times then include waiting for a core).
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// The scene glcave-host draws: glTF meshes through the GL 3.3 renderer, and the last frame
// read back for ReadPixel and --dump.
class HostScene : public host::SceneServices {
 public:
  HostScene(slave::Display& d, std::unique_ptr<host::GlRenderer> r)
      : display_(d), r_(std::move(r)) {}
  bool loadGltf(const std::string& path, Info* info, std::string* error) override {
    auto scene = host::loadGltf(path, error);
    if (!scene) return false;
    // Each image uploaded once per colour space and sampler its materials read it with.
    std::map<std::array<int, 6>, int> uploaded;
    for (const auto& m : scene->meshes) {
      int tex[host::kTexSlots];
      for (int k = 0; k < host::kTexSlots; ++k) {
        const host::TextureRef& ref = m.maps[k];
        tex[k] = -1;
        if (ref.image < 0) continue;
        const bool srgb = host::slotIsSrgb(k);
        std::array<int, 6> key = {ref.image,  srgb ? 1 : 0,   ref.wrap_s,
                                  ref.wrap_t, ref.min_filter, ref.mag_filter};
        auto it = uploaded.find(key);
        if (it == uploaded.end()) {
          host::TextureData t = scene->textures[static_cast<size_t>(ref.image)];
          t.srgb = srgb;
          t.wrap_s = ref.wrap_s;
          t.wrap_t = ref.wrap_t;
          t.min_filter = ref.min_filter;
          t.mag_filter = ref.mag_filter;
          it = uploaded.emplace(key, r_->addTexture(t)).first;
        }
        tex[k] = it->second;
      }
      info->mesh_ids.push_back(r_->add(m, tex));
    }
    // The file's hierarchy under one node named after the file, a child of the root.
    std::string stem = std::filesystem::path(path).stem().string();
    info->root = graph_.create(stem);
    graph_.setParent(info->root, host::SceneGraph::kRoot, nullptr);
    std::function<void(int, int)> build = [&](int gi, int parent) {
      const auto& n = scene->nodes[static_cast<size_t>(gi)];
      int id = graph_.create(n.name);
      graph_.setParent(id, parent, nullptr);
      graph_.setTranslation(id, n.translation);
      graph_.setRotation(id, n.rotation);
      graph_.setScale(id, n.scale);
      for (int m : n.meshes) graph_.addMesh(id, info->mesh_ids[static_cast<size_t>(m)]);
      if (n.light >= 0) graph_.setLight(id, scene->lights[static_cast<size_t>(n.light)]);
      if (n.camera >= 0) {
        const auto& c = scene->cameras[static_cast<size_t>(n.camera)];
        info->cameras.push_back({c.name.empty() ? n.name : c.name, id, c.orthographic,
                                 glm::degrees(c.yfov), c.aspect, c.znear, c.zfar, c.xmag, c.ymag});
      }
      for (int c : n.children) build(c, id);
    };
    for (int r : scene->roots) build(r, info->root);
    info->meshes = scene->meshes.size();
    info->nodes = scene->nodes_visited;
    info->lights = scene->lights.size();
    info->textures = scene->textures.size();
    for (int k = 0; k < 3; ++k) info->min[k] = scene->min[k], info->max[k] = scene->max[k];
    return true;
  }
  void readEveryFrame() { wants_pixels_ = true; }
  host::SceneGraph& graph() override { return graph_; }
  host::Shading& shading() override { return shading_; }
  size_t meshCount() const override { return r_->meshes(); }
  void setCamera(const float eye[3], const float target[3], const float up[3],
                 float fovy) override {
    cam_.eye = {eye[0], eye[1], eye[2]};
    cam_.target = {target[0], target[1], target[2]};
    cam_.up = {up[0], up[1], up[2]};
    cam_.fovy_degrees = fovy;
    cam_.orthographic = false;
  }
  void setProjection(float znear, float zfar, float aspect) override {
    cam_.znear = znear;
    cam_.zfar = zfar;
    cam_.aspect = aspect;
    cam_.orthographic = false;
  }
  void setOrthographic(float xmag, float ymag, float znear, float zfar) override {
    cam_.orthographic = true;
    cam_.xmag = xmag;
    cam_.ymag = ymag;
    cam_.znear = znear;
    cam_.zfar = zfar;
  }
  void setView(const float eye[3], const float target[3], const float up[3]) override {
    cam_.eye = {eye[0], eye[1], eye[2]};
    cam_.target = {target[0], target[1], target[2]};
    cam_.up = {up[0], up[1], up[2]};
  }
  bool readPixel(int x, int y, int rgba[4]) override {
    wants_pixels_ = true;
    // Not read back yet: the last frame drawn is still in the framebuffer (nothing has been
    // drawn since).
    if (drawn_ > captured_) {
      last_ = display_.readFrame();
      captured_ = drawn_;
    }
    if (x < 0 || y < 0 || x >= last_.width || y >= last_.height) return false;
    const uint8_t* p = &last_.rgba[(static_cast<size_t>(y) * last_.width + x) * 4];
    for (int k = 0; k < 4; ++k) rgba[k] = p[k];
    return true;
  }
  void frameSize(int* w, int* h) override {
    *w = display_.width();
    *h = display_.height();
  }
  // Draws a frame; reads it back when a dump or ReadPixel needs it.
  const Image* draw(const float clear[4], bool read, const std::function<void()>& on_draw) {
    const double t0 = threadCpuMs();
    draws_.clear();
    lights_.clear();
    graph_.collect(&draws_, &lights_);
    graph_ms_.push_back(threadCpuMs() - t0);
    if (lights_.size() > host::GlRenderer::kMaxLights && !warned_lights_) {
      warned_lights_ = true;
      std::fprintf(stderr, "glcave-host: %zu lights in the scene; the renderer uses the first %d\n",
                   lights_.size(), host::GlRenderer::kMaxLights);
    }
    r_->render(cam_, display_.width(), display_.height(), clear, draws_, lights_, shading_);
    on_draw();  // the script's OnDraw: plugins (the avatar) draw over the host's meshes
    ++drawn_;
    if (!read && !wants_pixels_) return nullptr;
    last_ = display_.readFrame();
    captured_ = drawn_;
    return &last_;
  }

 private:
  slave::Display& display_;
  std::unique_ptr<host::GlRenderer> r_;
  host::Camera cam_;
  Image last_;
  bool wants_pixels_ = false;
  uint64_t drawn_ = 0, captured_ = 0;
  host::SceneGraph graph_;
  host::Shading shading_;
  std::vector<host::SceneGraph::Draw> draws_;
  std::vector<host::SceneGraph::Lit> lights_;
  bool warned_lights_ = false;

 public:
  std::vector<double> graph_ms_;  // per frame: walking the scene graph, thread CPU (--stats)
};

#ifdef GLCAVE_HOST_GLFW
// Keyboard and mouse of the GLFW window, queued by the callbacks (they run inside the
// display's swap, which polls events) and delivered before the next OnFrame.
std::vector<host::InputEvent>* g_window_events = nullptr;
int modsOf(int m) {
  return (m & GLFW_MOD_SHIFT ? host::kShift : 0) | (m & GLFW_MOD_CONTROL ? host::kCtrl : 0) |
         (m & GLFW_MOD_ALT ? host::kAlt : 0) | (m & GLFW_MOD_SUPER ? host::kSuper : 0);
}
void onKey(GLFWwindow*, int key, int, int action, int mods) {
  const char* name = host::keyName(key);
  if (!name || !g_window_events || action == GLFW_REPEAT) return;
  host::InputEvent e;
  e.type = action == GLFW_PRESS ? "keydown" : "keyup";
  e.key = name;
  e.mods = modsOf(mods);
  g_window_events->push_back(e);
}
void onCursor(GLFWwindow*, double x, double y) {
  if (!g_window_events) return;
  host::InputEvent e;
  e.type = "mousemove";
  e.x = x;
  e.y = y;
  g_window_events->push_back(e);
}
void onButton(GLFWwindow*, int button, int action, int mods) {
  const char* name = host::buttonName(button);
  if (!name || !g_window_events) return;
  host::InputEvent e;
  e.type = action == GLFW_PRESS ? "mousedown" : "mouseup";
  e.button = name;
  e.mods = modsOf(mods);
  g_window_events->push_back(e);
}
void onScroll(GLFWwindow*, double dx, double dy) {
  if (!g_window_events) return;
  host::InputEvent e;
  e.type = "wheel";
  e.dx = dx;
  e.dy = dy;
  g_window_events->push_back(e);
}
#endif

}  // namespace

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int main(int argc, char** argv) {
  const auto launched = std::chrono::steady_clock::now();
  if (argc < 2) return usage();
  std::string scene;
  host::HostOptions opts;
  int width = 640, height = 480;
  long frames = -1;  // until the script calls Exit()
  std::string dump;
  bool stats = false, window = false;
  std::string events_file;
  std::vector<std::string> tracker_specs;
  bool wall_view = false;
  std::string err_wall;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](const char* opt) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "glcave-host: %s needs a value\n", opt);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") return usage(), 0;
    if (a == "--headless") {
      window = false;
      continue;
    }
    if (a == "--window") {
      window = true;
      continue;
    }
    if (a == "--events") {
      events_file = value("--events");
      continue;
    }
    if (a == "--tracker") {
      tracker_specs.push_back(value("--tracker"));
      continue;
    }
    if (a == "--wall-view") {
      auto clip = host::wallClipFromSpec(value("--wall-view"), &err_wall);
      if (!clip) {
        std::fprintf(stderr, "glcave-host: %s\n", err_wall.c_str());
        return 2;
      }
      host::setHostWallClip(*clip);
      wall_view = true;
      continue;
    }
    if (a == "--stats") {
      stats = true;
      continue;
    }
    if (a == "--strict") {
      opts.strict = true;
    } else if (a == "--size") {
      if (std::sscanf(value("--size"), "%dx%d", &width, &height) != 2 || width <= 0 ||
          height <= 0 || width > 16384 || height > 16384) {
        std::fprintf(stderr, "glcave-host: --size: expected WxH, e.g. 640x480\n");
        return 2;
      }
    } else if (a == "--frames") {
      char* end = nullptr;
      const char* v = value("--frames");
      frames = std::strtol(v, &end, 10);
      if (*end || frames < 0) {
        std::fprintf(stderr, "glcave-host: --frames: '%s' is not a frame count\n", v);
        return 2;
      }
    } else if (a == "--dump") {
      dump = value("--dump");
    } else if (a == "--plugin-path") {
      opts.plugin_path.push_back(value("--plugin-path"));
    } else if (a == "--set") {
      std::string kv = value("--set");
      size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "glcave-host: --set '%s': expected KEY=VALUE\n", kv.c_str());
        return 2;
      }
      opts.settings[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "glcave-host: unknown option %s (try --help)\n", a.c_str());
      return 2;
    } else if (scene.empty()) {
      scene = a;
    } else {
      std::fprintf(stderr, "glcave-host: more than one scene given ('%s')\n", a.c_str());
      return 2;
    }
  }
  if (scene.empty()) return usage();
  if (const char* env = std::getenv("GLCAVE_PLUGIN_PATH")) {
    std::string p = env;
    for (size_t s = 0; s <= p.size();) {
      size_t c = p.find(':', s);
      if (c == std::string::npos) c = p.size();
      if (c > s) opts.plugin_path.push_back(p.substr(s, c - s));
      s = c + 1;
    }
  }
  opts.plugin_path.push_back(exeDir());

  std::string err;
  std::vector<host::InputEvent> script_events;  // --events, in time order
  if (!events_file.empty()) {
    auto ev = host::loadEvents(events_file, &err);
    if (!ev) {
      std::fprintf(stderr, "glcave-host: --events %s\n", err.c_str());
      return 2;
    }
    script_events = std::move(*ev);
  }
  std::vector<host::Tracked> trackers;
  for (const auto& spec : tracker_specs) {
    auto t = host::openTracker(spec, &err);
    if (!t) {
      std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
      return 2;
    }
    for (const auto& o : trackers)
      if (o.name == t->name) {
        std::fprintf(stderr, "glcave-host: --tracker %s: '%s' is tracked twice\n", spec.c_str(),
                     t->name.c_str());
        return 2;
      }
    trackers.push_back(std::move(*t));
  }
  // Under glcave run the shim's environment names the head and hands the walls are sent
  // (GLCAVE_HEAD*, GLCAVE_HAND_*): Tracker sees the same ones, unless --tracker gave them.
  {
    auto env = tracking::sourcesFromEnvironment();
    for (const auto& e : env.errors) std::fprintf(stderr, "glcave-host: %s\n", e.c_str());
    std::pair<const char*, std::unique_ptr<tracking::PoseSource>*> from_env[] = {
        {"head", &env.head}, {"left", &env.left}, {"right", &env.right}};
    for (auto& [name, src] : from_env) {
      if (!*src) continue;
      const std::string body = name;  // (clang 14 cannot capture a structured binding)
      bool given = std::any_of(trackers.begin(), trackers.end(),
                               [&](const host::Tracked& t) { return t.name == body; });
      if (given) continue;
      std::fprintf(stderr, "glcave-host: Tracker '%s' from the shim's environment (%s)\n", name,
                   (*src)->describe().c_str());
      trackers.push_back({name, std::move(*src)});
    }
  }
  slave::DisplayConfig dc;
  dc.width = width;
  dc.height = height;
  std::unique_ptr<slave::Display> display;
  void* glfw_window = nullptr;
  if (window) {
#ifdef GLCAVE_HOST_GLFW
    GLFWwindow* w = nullptr;
    display = host::createHostWindow(width, height, "glcave-host: " + scene, &w, &err);
    glfw_window = w;
#else
    std::fprintf(stderr, "glcave-host: --window: built without GLFW (libglfw3-dev)\n");
    return 2;
#endif
  } else {
    display = slave::Display::create(dc, &err);
  }
  if (!display) {
    std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
    return 1;
  }
  opts.gl_get_proc_address = [&](const char* name) -> void* {
    // --wall-view: the wall's clip matrix for the plugins that draw with their own camera
    // (none without it: never the GL's own loader, whose stub for an unknown gl* name is no
    // function of this signature).
    if (std::strcmp(name, "glcaveHostWallClip") == 0)
      return wall_view ? reinterpret_cast<void*>(&host::glcaveHostWallClip) : nullptr;
    return display->getProcAddress(name);
  };
  auto renderer = host::GlRenderer::create(opts.gl_get_proc_address, &err);
  if (!renderer) {
    std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
    return 1;
  }
  HostScene stage(*display, std::move(renderer));
  opts.scene = &stage;
  std::vector<host::InputEvent> window_events;
#ifdef GLCAVE_HOST_GLFW
  if (glfw_window) {
    auto* w = static_cast<GLFWwindow*>(glfw_window);
    stage.readEveryFrame();  // a window's back buffer is undefined after the swap
    g_window_events = &window_events;
    glfwSetKeyCallback(w, onKey);
    glfwSetCursorPosCallback(w, onCursor);
    glfwSetMouseButtonCallback(w, onButton);
    glfwSetScrollCallback(w, onScroll);
  }
#endif

  host::ScriptHost js(opts);
  for (auto& t : trackers) js.addTracker(std::move(t));
  int errors = 0;
  auto report = [&](const std::string& e) {
    ++errors;
    std::fprintf(stderr, "%s\n", e.c_str());
    if (opts.strict) {
      std::fprintf(stderr, "glcave-host: stopping (--strict)\n");
      std::exit(1);
    }
  };
  if (!js.load(scene, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  if (!js.call("OnInit", {}, &err)) report(err);
  if (auto unused = js.unusedSettings(); !unused.empty()) {
    std::fprintf(stderr, "glcave-host: --set %s: %s does not read this setting\n",
                 unused.front().c_str(), scene.c_str());
    return 2;
  }
  if (!dump.empty()) std::filesystem::create_directories(dump);

  // Fixed steps: headless runs are deterministic; a window runs at the measured frame time.
  double dt = 1.0 / 60;
  auto last_frame = std::chrono::steady_clock::now();
  size_t next_event = 0;
  double t = 0, timer_acc = 0;
  long frame = 0;
  double first_frame_s = 0;
  std::vector<double> script_ms, frame_ms, script_cpu_ms;
  while ((frames < 0 || frame < frames) && !js.exitRequested()) {
    const auto frame_start = std::chrono::steady_clock::now();
    ++frame;
    if (window && frame > 1) dt = std::min(0.1, std::max(1e-4, secondsSince(last_frame)));
    last_frame = frame_start;
    t += dt;
    js.setTime(t);
    const double cpu_start = threadCpuMs();
    // Input before OnFrame: the window's events since the last frame, the --events lines
    // due by now (scene time), then the trackers sampled at the scene time.
    for (const auto& e : window_events)
      if (!js.deliver(e, &err)) report(err);
    window_events.clear();
    for (; next_event < script_events.size() && script_events[next_event].t <= t + 1e-9;
         ++next_event)
      if (!js.deliver(script_events[next_event], &err)) report(err);
    if (!js.updateTrackers(t, &err)) report(err);
    if (!js.call("OnFrame", {dt}, &err)) report(err);
    script_ms.push_back(secondsSince(frame_start) * 1e3);
    script_cpu_ms.push_back(threadCpuMs() - cpu_start);
    if (js.timerInterval() > 0) {
      timer_acc += dt;
      while (timer_acc >= js.timerInterval()) {
        timer_acc -= js.timerInterval();
        if (!js.call("OnTimer", {}, &err)) report(err);
      }
    }
    const Image* img = stage.draw(js.clearColor(), !dump.empty(), [&] {
      if (!js.call("OnDraw", {}, &err)) report(err);
    });
    if (!dump.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%06ld.png", frame);
      if (!writePng(dump + name, *img, &err)) {
        std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
        return 1;
      }
    }
    display->swap();
#ifdef GLCAVE_HOST_GLFW
    if (glfw_window && glfwWindowShouldClose(static_cast<GLFWwindow*>(glfw_window))) break;
#else
    (void)glfw_window;
#endif
    frame_ms.push_back(secondsSince(frame_start) * 1e3);
    if (frame == 1) first_frame_s = secondsSince(launched);
  }
  if (!js.call("OnExit", {}, &err)) report(err);
  if (stats) {
    double s_ms = medianOf(script_ms), f_ms = medianOf(frame_ms), g_ms = medianOf(stage.graph_ms_);
    std::printf(
        "glcave-host stats: launch to first frame %.1f ms; per frame (median of %zu): script "
        "%.3f ms of %.3f ms (%.1f %%); script CPU %.3f ms; scene graph walk CPU %.3f ms (%zu "
        "nodes)\n",
        first_frame_s * 1e3, frame_ms.size(), s_ms, f_ms, f_ms > 0 ? 100 * s_ms / f_ms : 0.0,
        medianOf(script_cpu_ms), g_ms, stage.graph().size());
  }
  std::printf("glcave-host: %s: %ld frames, %d asserts passed, %d failed, %d script errors\n",
              scene.c_str(), frame, js.assertsPassed(), js.assertsFailed(), errors);
  return js.assertsFailed() > 0 ? 1 : 0;
}
