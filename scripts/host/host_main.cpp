// glcave-host: runs a JavaScript scene the XVR way (OnInit, OnFrame(dt), OnTimer, OnEvent,
// OnExit), loads plugins, renders headless through the slave's display back ends.
//   glcave-host SCENE.js [--headless] [--size WxH] [--frames N] [--dump DIR]
//                        [--set KEY=VALUE ...] [--strict] [--plugin-path DIR ...]
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "common/image_io.h"
#include "scripts/host/script_host.h"
#include "slave/display.h"

using namespace glcave;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: glcave-host SCENE.js [--headless] [--size WxH] [--frames N] [--dump DIR]\n"
               "                    [--set KEY=VALUE ...] [--strict] [--plugin-path DIR ...]\n");
  return 2;
}

std::string exeDir() {
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return std::filesystem::path(buf).parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string scene;
  host::HostOptions opts;
  int width = 640, height = 480;
  long frames = -1;  // until the script calls Exit()
  std::string dump;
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
    if (a == "--headless") continue;  // the only mode built so far (a window comes with GLFW)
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
  slave::DisplayConfig dc;
  dc.width = width;
  dc.height = height;
  auto display = slave::Display::create(dc, &err);
  if (!display) {
    std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
    return 1;
  }
  opts.gl_get_proc_address = [&](const char* name) { return display->getProcAddress(name); };
  using ClearColorFn = void (*)(float, float, float, float);
  using ClearFn = void (*)(unsigned);
  auto glClearColor = reinterpret_cast<ClearColorFn>(display->getProcAddress("glClearColor"));
  auto glClear = reinterpret_cast<ClearFn>(display->getProcAddress("glClear"));

  host::ScriptHost js(opts);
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

  const double dt = 1.0 / 60;  // fixed steps: headless runs are deterministic
  double t = 0, timer_acc = 0;
  long frame = 0;
  while ((frames < 0 || frame < frames) && !js.exitRequested()) {
    ++frame;
    t += dt;
    js.setTime(t);
    if (!js.call("OnFrame", {dt}, &err)) report(err);
    if (js.timerInterval() > 0) {
      timer_acc += dt;
      while (timer_acc >= js.timerInterval()) {
        timer_acc -= js.timerInterval();
        if (!js.call("OnTimer", {}, &err)) report(err);
      }
    }
    const float* c = js.clearColor();
    glClearColor(c[0], c[1], c[2], c[3]);
    glClear(0x00004000 | 0x00000100);  // colour and depth
    if (!dump.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%06ld.png", frame);
      if (!writePng(dump + name, display->readFrame(), &err)) {
        std::fprintf(stderr, "glcave-host: %s\n", err.c_str());
        return 1;
      }
    }
    display->swap();
  }
  if (!js.call("OnExit", {}, &err)) report(err);
  std::printf("glcave-host: %s: %ld frames, %d asserts passed, %d failed, %d script errors\n",
              scene.c_str(), frame, js.assertsPassed(), js.assertsFailed(), errors);
  return js.assertsFailed() > 0 ? 1 : 0;
}
