#include "scripts/host/script_host.h"

#include <dlfcn.h>
#include <duktape.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "scripts/host/gl_renderer.h"
#include "scripts/host/plugin_abi.h"
#include "scripts/host/scene_graph.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

// Plugin functions see this; it lives on the trampoline's C stack for one call.
struct glcave_js_call {
  duk_context* ctx;
  int nargs;
  bool has_result;
  bool result_is_string;
  double number;
  std::string* text;  // owned by the trampoline
  char error[512];    // non-empty: throw after the function returns
};

namespace glcave::host {

struct ScriptHost::Plugin {
  std::string name, path;
  void* handle = nullptr;
  glcave_plugin_info info{};
  ~Plugin() {
    if (info.shutdown) info.shutdown(info.state);
    if (handle) dlclose(handle);
  }
};

namespace {

const char* kHostKey =
    "\xFF"
    "glcaveHost";

// Host services for plugins (plugin_abi.h).
void svcLog(const char* plugin, const char* message) {
  std::printf("[%s] %s\n", plugin ? plugin : "plugin", message ? message : "");
  std::fflush(stdout);
}
std::function<void*(const char*)>* g_gl_loader = nullptr;
void* svcGl(const char* name) {
  return g_gl_loader && *g_gl_loader ? (*g_gl_loader)(name) : nullptr;
}
int svcArgCount(glcave_js_call* c) {
  return c->nargs;
}
double svcArgNumber(glcave_js_call* c, int i) {
  if (i < 0 || i >= c->nargs || !duk_is_number(c->ctx, i)) return NAN;
  return duk_get_number(c->ctx, i);
}
const char* svcArgString(glcave_js_call* c, int i) {
  if (i < 0 || i >= c->nargs || !duk_is_string(c->ctx, i)) return nullptr;
  return duk_get_string(c->ctx, i);
}
void svcReturnNumber(glcave_js_call* c, double v) {
  c->has_result = true;
  c->result_is_string = false;
  c->number = v;
}
void svcReturnString(glcave_js_call* c, const char* v) {
  c->has_result = true;
  c->result_is_string = true;
  *c->text = v ? v : "";
}
void svcRaise(glcave_js_call* c, const char* message) {
  std::snprintf(c->error, sizeof c->error, "%s", message && *message ? message : "plugin error");
}

const glcave_host_services kServices = {
    GLCAVE_PLUGIN_ABI_VERSION, svcLog,          svcGl,   svcArgCount, svcArgNumber, svcArgString,
    svcReturnNumber,           svcReturnString, svcRaise};

// Node methods, dispatched by jsNodeMethod on the function's magic (the index here).
struct NodeMethod {
  const char* name;
};
const NodeMethod kNodeMethods[] = {
    {"setPosition"}, {"position"},      {"translate"}, {"setRotation"}, {"rotation"}, {"rotate"},
    {"setScale"},    {"scale"},         {"addChild"},  {"parent"},      {"children"}, {"detach"},
    {"worldMatrix"}, {"worldPosition"}, {"addMesh"},   {"meshes"},      {"setLight"}, {"light"},
    {"setVisible"},  {"visible"},       {"find"},      {nullptr}};

void fatal(void*, const char* msg) {
  std::fprintf(stderr, "glcave-host: JavaScript engine fatal error: %s\n", msg ? msg : "?");
  std::abort();
}

}  // namespace

ScriptHost::ScriptHost(HostOptions options) : opts_(std::move(options)) {
  ctx_ = duk_create_heap(nullptr, nullptr, nullptr, nullptr, fatal);
  g_gl_loader = &opts_.gl_get_proc_address;
  duk_push_global_stash(ctx_);
  duk_push_pointer(ctx_, this);
  duk_put_prop_string(ctx_, -2, kHostKey);
  duk_pop(ctx_);
  struct {
    const char* name;
    duk_c_function fn;
    duk_idx_t nargs;
  } builtins[] = {{"log", jsLog, DUK_VARARGS},
                  {"assert", jsAssert, 2},
                  {"Time", jsTime, 0},
                  {"GetSetting", jsGetSetting, 2},
                  {"SetTimer", jsSetTimer, 1},
                  {"Exit", jsExit, 0},
                  {"Clear", jsClear, 4},
                  {"LoadPlugin", jsLoadPlugin, 1},
                  {"LoadGltf", jsLoadGltf, 1},
                  {"SetCamera", jsSetCamera, 4},
                  {"UseCamera", jsUseCamera, 1},
                  {"SetProjection", jsSetProjection, DUK_VARARGS},
                  {"SetOrthographic", jsSetOrthographic, DUK_VARARGS},
                  {"ReadPixel", jsReadPixel, 2},
                  {"FrameSize", jsFrameSize, 0},
                  {"KeyDown", jsKeyDown, 1},
                  {"MousePosition", jsMousePosition, 0},
                  {"MouseButton", jsMouseButton, 1},
                  {"CreateNode", jsCreateNode, 1},
                  {"SceneRoot", jsSceneRoot, 0},
                  {"SetAmbient", jsSetAmbient, 3},
                  {"SetColorEncoding", jsSetColorEncoding, 1},
                  {"SetShadingModel", jsSetShadingModel, 1}};
  for (auto& b : builtins) {
    duk_push_c_function(ctx_, b.fn, b.nargs);
    duk_put_global_string(ctx_, b.name);
  }
  // Tracker.head(), Tracker.hand(side), Tracker.pose(name), Tracker.names()
  duk_push_object(ctx_);
  duk_push_c_function(ctx_, jsTrackerPose, 0);
  duk_set_magic(ctx_, -1, 1);
  duk_put_prop_string(ctx_, -2, "head");
  duk_push_c_function(ctx_, jsTrackerHand, 1);
  duk_put_prop_string(ctx_, -2, "hand");
  duk_push_c_function(ctx_, jsTrackerPose, 1);
  duk_put_prop_string(ctx_, -2, "pose");
  duk_push_c_function(ctx_, jsTrackerNames, 0);
  duk_put_prop_string(ctx_, -2, "names");
  duk_put_global_string(ctx_, "Tracker");
  // The prototype of scene-graph nodes, and the cache of their wrappers (one per id).
  duk_push_global_stash(ctx_);
  duk_push_object(ctx_);
  for (int m = 0; kNodeMethods[m].name; ++m) {
    duk_push_c_function(ctx_, jsNodeMethod, DUK_VARARGS);
    duk_set_magic(ctx_, -1, m);
    duk_put_prop_string(ctx_, -2, kNodeMethods[m].name);
  }
  duk_put_prop_string(ctx_, -2, "glcaveNodeProto");
  duk_push_array(ctx_);
  duk_put_prop_string(ctx_, -2, "glcaveNodes");
  duk_pop(ctx_);
}

ScriptHost::~ScriptHost() {
  plugins_.clear();
  if (ctx_) duk_destroy_heap(ctx_);
  if (g_gl_loader == &opts_.gl_get_proc_address) g_gl_loader = nullptr;
}

ScriptHost* ScriptHost::self(duk_hthread* ctx) {
  duk_push_global_stash(ctx);
  duk_get_prop_string(ctx, -1, kHostKey);
  auto* h = static_cast<ScriptHost*>(duk_get_pointer(ctx, -1));
  duk_pop_2(ctx);
  return h;
}

std::string ScriptHost::errorText(duk_hthread* ctx) {
  // An Error object: "file:line: Name: message" and its stack; anything else as a string.
  std::string where, stack;
  if (duk_is_error(ctx, -1)) {
    duk_get_prop_string(ctx, -1, "fileName");
    std::string file = duk_is_string(ctx, -1) ? duk_get_string(ctx, -1) : script_path_;
    duk_pop(ctx);
    duk_get_prop_string(ctx, -1, "lineNumber");
    int line = duk_is_number(ctx, -1) ? duk_get_int(ctx, -1) : 0;
    duk_pop(ctx);
    duk_get_prop_string(ctx, -1, "stack");
    if (duk_is_string(ctx, -1)) stack = duk_get_string(ctx, -1);
    duk_pop(ctx);
    // An error raised by a built-in carries the host's C++ source position: blame the
    // innermost script frame of the stack instead ("    at f (scene.js:12)").
    auto isNative = [](const std::string& f) {
      return f.size() > 2 && (f.ends_with(".c") || f.ends_with(".cpp"));
    };
    if (isNative(file)) {
      std::istringstream frames(stack);
      std::string l;
      while (std::getline(frames, l)) {
        size_t open = l.rfind('('), close = l.rfind(')');
        if (open == std::string::npos || close == std::string::npos || close < open) continue;
        std::string pos = l.substr(open + 1, close - open - 1);
        size_t colon = pos.rfind(':');
        if (colon == std::string::npos || isNative(pos.substr(0, colon))) continue;
        file = pos.substr(0, colon);
        line = std::atoi(pos.c_str() + colon + 1);
        break;
      }
    }
    where = file + ":" + std::to_string(line) + ": ";
  }
  std::string msg = duk_safe_to_string(ctx, -1);
  if (!stack.empty()) {
    // The stack's first line repeats the message; keep the frames.
    size_t nl = stack.find('\n');
    stack = nl == std::string::npos ? "" : stack.substr(nl);
  }
  return where + msg + stack;
}

bool ScriptHost::load(const std::string& path, std::string* error) {
  script_path_ = path;
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open the script";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string src = ss.str();
  duk_push_string(ctx_, path.c_str());
  if (duk_pcompile_lstring_filename(ctx_, 0, src.data(), src.size()) != 0) {
    if (error) *error = errorText(ctx_);
    duk_pop(ctx_);
    return false;
  }
  if (duk_pcall(ctx_, 0) != 0) {
    if (error) *error = errorText(ctx_);
    duk_pop(ctx_);
    return false;
  }
  duk_pop(ctx_);
  return true;
}

bool ScriptHost::has(const char* function) const {
  duk_get_global_string(ctx_, function);
  bool is_fn = duk_is_function(ctx_, -1);
  duk_pop(ctx_);
  return is_fn;
}

bool ScriptHost::call(const char* function, const std::vector<double>& args, std::string* error) {
  if (!has(function)) return true;
  duk_get_global_string(ctx_, function);
  for (double a : args) duk_push_number(ctx_, a);
  bool ok = duk_pcall(ctx_, static_cast<duk_idx_t>(args.size())) == 0;
  if (!ok && error) *error = errorText(ctx_);
  duk_pop(ctx_);
  return ok;
}

bool ScriptHost::callEvent(const std::string& type, const std::string& args_json,
                           std::string* error) {
  if (!has("OnEvent")) return true;
  duk_get_global_string(ctx_, "OnEvent");
  duk_push_string(ctx_, type.c_str());
  duk_push_lstring(ctx_, args_json.data(), args_json.size());
  duk_json_decode(ctx_, -1);
  bool ok = duk_pcall(ctx_, 2) == 0;
  if (!ok && error) *error = errorText(ctx_);
  duk_pop(ctx_);
  return ok;
}

std::vector<std::string> ScriptHost::unusedSettings() const {
  std::vector<std::string> out;
  for (auto& [k, v] : opts_.settings)
    if (!settings_read_.count(k)) out.push_back(k);
  return out;
}

std::vector<std::string> ScriptHost::loadedPlugins() const {
  std::vector<std::string> out;
  for (auto& p : plugins_) out.push_back(p->name + " " + p->info.version + " (" + p->path + ")");
  return out;
}

// ---- built-ins ------------------------------------------------------------------------

int ScriptHost::jsLog(duk_hthread* ctx) {
  std::string line;
  int n = duk_get_top(ctx);
  for (int i = 0; i < n; ++i) line += (i ? " " : "") + std::string(duk_safe_to_string(ctx, i));
  std::printf("[script] %s\n", line.c_str());
  std::fflush(stdout);
  return 0;
}

int ScriptHost::jsAssert(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  if (duk_to_boolean(ctx, 0)) {
    ++h->asserts_passed_;
    return 0;
  }
  ++h->asserts_failed_;
  std::string msg = duk_is_undefined(ctx, 1) ? "assertion failed" : duk_safe_to_string(ctx, 1);
  // Where: the caller of assert.
  duk_inspect_callstack_entry(ctx, -2);
  int line = 0;
  if (duk_is_object(ctx, -1)) {
    duk_get_prop_string(ctx, -1, "lineNumber");
    line = duk_get_int(ctx, -1);
    duk_pop(ctx);
  }
  duk_pop(ctx);
  std::printf("%s:%d: assertion failed: %s\n", h->script_path_.c_str(), line, msg.c_str());
  std::fflush(stdout);
  return 0;
}

int ScriptHost::jsTime(duk_hthread* ctx) {
  duk_push_number(ctx, self(ctx)->time_);
  return 1;
}

int ScriptHost::jsGetSetting(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  std::string key = duk_require_string(ctx, 0);
  h->settings_read_.insert(key);
  auto it = h->opts_.settings.find(key);
  if (it == h->opts_.settings.end()) {
    duk_dup(ctx, 1);  // the default, whatever its type
    return 1;
  }
  if (duk_is_number(ctx, 1)) {
    char* end = nullptr;
    double d = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end)
      return duk_error(ctx, DUK_ERR_TYPE_ERROR, "--set %s=%s: expected a number", key.c_str(),
                       it->second.c_str());
    duk_push_number(ctx, d);
    return 1;
  }
  duk_push_string(ctx, it->second.c_str());
  return 1;
}

int ScriptHost::jsSetTimer(duk_hthread* ctx) {
  double ms = duk_require_number(ctx, 0);
  if (!(ms >= 0)) return duk_error(ctx, DUK_ERR_RANGE_ERROR, "SetTimer: interval must be >= 0 ms");
  self(ctx)->timer_interval_ = ms / 1000;
  return 0;
}

int ScriptHost::jsExit(duk_hthread* ctx) {
  self(ctx)->exit_requested_ = true;
  return 0;
}

int ScriptHost::jsClear(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  for (int i = 0; i < 4; ++i)
    h->clear_[i] =
        static_cast<float>(duk_is_number(ctx, i) ? duk_get_number(ctx, i) : (i == 3 ? 1 : 0));
  return 0;
}

// ---- scene --------------------------------------------------------------------------

namespace {
bool readVec3(duk_hthread* ctx, int index, float out[3]) {
  if (!duk_is_array(ctx, index) || duk_get_length(ctx, index) != 3) return false;
  for (int k = 0; k < 3; ++k) {
    duk_get_prop_index(ctx, index, static_cast<duk_uarridx_t>(k));
    if (!duk_is_number(ctx, -1)) return duk_pop(ctx), false;
    out[k] = static_cast<float>(duk_get_number(ctx, -1));
    duk_pop(ctx);
  }
  return true;
}
void pushVec3(duk_hthread* ctx, const float v[3]) {
  duk_push_array(ctx);
  for (int k = 0; k < 3; ++k) {
    duk_push_number(ctx, v[k]);
    duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(k));
  }
}
}  // namespace

int ScriptHost::jsLoadGltf(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  std::string path = duk_require_string(ctx, 0);
  if (!h->opts_.scene) return duk_generic_error(ctx, "LoadGltf: this host renders no scene");
  // Relative paths are relative to the script.
  if (!path.empty() && path[0] != '/') {
    size_t slash = h->script_path_.rfind('/');
    if (slash != std::string::npos) path = h->script_path_.substr(0, slash + 1) + path;
  }
  SceneServices::Info info;
  std::string err;
  if (!h->opts_.scene->loadGltf(path, &info, &err))
    return duk_generic_error(ctx, "LoadGltf: %s", err.c_str());
  duk_push_object(ctx);
  duk_push_number(ctx, static_cast<double>(info.meshes));
  duk_put_prop_string(ctx, -2, "meshes");
  duk_push_number(ctx, static_cast<double>(info.nodes));
  duk_put_prop_string(ctx, -2, "nodes");
  pushVec3(ctx, info.min);
  duk_put_prop_string(ctx, -2, "min");
  pushVec3(ctx, info.max);
  duk_put_prop_string(ctx, -2, "max");
  duk_push_number(ctx, static_cast<double>(info.lights));
  duk_put_prop_string(ctx, -2, "lights");
  duk_push_number(ctx, static_cast<double>(info.textures));
  duk_put_prop_string(ctx, -2, "textures");
  duk_push_array(ctx);
  for (size_t i = 0; i < info.mesh_ids.size(); ++i) {
    duk_push_int(ctx, info.mesh_ids[i]);
    duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(i));
  }
  duk_put_prop_string(ctx, -2, "meshIds");
  h->pushNode(ctx, info.root);
  duk_put_prop_string(ctx, -2, "root");
  duk_push_array(ctx);
  for (size_t i = 0; i < info.cameras.size(); ++i) {
    const auto& c = info.cameras[i];
    h->gltf_cameras_[c.node] = c;
    duk_push_object(ctx);
    duk_push_string(ctx, c.name.c_str());
    duk_put_prop_string(ctx, -2, "name");
    duk_push_string(ctx, c.orthographic ? "orthographic" : "perspective");
    duk_put_prop_string(ctx, -2, "type");
    h->pushNode(ctx, c.node);
    duk_put_prop_string(ctx, -2, "node");
    duk_push_number(ctx, c.yfov_degrees);
    duk_put_prop_string(ctx, -2, "yfov");
    duk_push_number(ctx, c.aspect);
    duk_put_prop_string(ctx, -2, "aspectRatio");
    duk_push_number(ctx, c.znear);
    duk_put_prop_string(ctx, -2, "znear");
    duk_push_number(ctx, c.zfar);
    duk_put_prop_string(ctx, -2, "zfar");
    duk_push_number(ctx, c.xmag);
    duk_put_prop_string(ctx, -2, "xmag");
    duk_push_number(ctx, c.ymag);
    duk_put_prop_string(ctx, -2, "ymag");
    duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(i));
  }
  duk_put_prop_string(ctx, -2, "cameras");
  return 1;
}

int ScriptHost::jsSetCamera(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  float eye[3], target[3], up[3];
  if (!readVec3(ctx, 0, eye) || !readVec3(ctx, 1, target) || !readVec3(ctx, 2, up))
    return duk_error(ctx, DUK_ERR_TYPE_ERROR,
                     "SetCamera(eye, target, up, fovy): eye, target and up are [x, y, z]");
  double fovy = duk_is_number(ctx, 3) ? duk_get_number(ctx, 3) : 45;
  if (!(fovy > 0 && fovy < 180))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "SetCamera: fovy must be in (0, 180) degrees");
  if (!h->opts_.scene) return duk_generic_error(ctx, "SetCamera: this host renders no scene");
  h->opts_.scene->setCamera(eye, target, up, static_cast<float>(fovy));
  return 0;
}

int ScriptHost::jsReadPixel(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  int x = duk_require_int(ctx, 0), y = duk_require_int(ctx, 1), rgba[4];
  if (!h->opts_.scene) return duk_generic_error(ctx, "ReadPixel: this host renders no scene");
  if (!h->opts_.scene->readPixel(x, y, rgba))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR,
                     "ReadPixel(%d, %d): no frame drawn yet, or outside it", x, y);
  duk_push_array(ctx);
  for (int k = 0; k < 4; ++k) {
    duk_push_int(ctx, rgba[k]);
    duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(k));
  }
  return 1;
}

int ScriptHost::jsFrameSize(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  if (!h->opts_.scene) return duk_generic_error(ctx, "FrameSize: this host renders no scene");
  int w = 0, hgt = 0;
  h->opts_.scene->frameSize(&w, &hgt);
  duk_push_array(ctx);
  duk_push_int(ctx, w);
  duk_put_prop_index(ctx, -2, 0);
  duk_push_int(ctx, hgt);
  duk_put_prop_index(ctx, -2, 1);
  return 1;
}

// ---- plugins --------------------------------------------------------------------------

bool ScriptHost::loadPlugin(const std::string& name, std::string* error) {
  for (auto& p : plugins_)
    if (p->name == name) return true;
  std::string file = "libglcave_" + name + ".so";
  auto plugin = std::make_unique<Plugin>();
  std::string tried;
  for (const auto& dir : opts_.plugin_path) {
    std::string path = dir + "/" + file;
    if (std::ifstream(path).good()) {
      plugin->path = path;
      break;
    }
    tried += (tried.empty() ? "" : ", ") + dir;
  }
  if (plugin->path.empty()) {
    *error = "LoadPlugin(\"" + name + "\"): " + file +
             " not found (searched: " + (tried.empty() ? "no folders" : tried) +
             "; set GLCAVE_PLUGIN_PATH)";
    return false;
  }
  plugin->handle = dlopen(plugin->path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!plugin->handle) {
    *error = "LoadPlugin(\"" + name + "\"): " + dlerror();
    return false;
  }
  auto entry = reinterpret_cast<glcave_plugin_entry_fn>(dlsym(plugin->handle, GLCAVE_PLUGIN_ENTRY));
  if (!entry) {
    *error = "LoadPlugin(\"" + name + "\"): " + plugin->path +
             " has no " GLCAVE_PLUGIN_ENTRY " (not a glcave plugin)";
    return false;
  }
  char why[256] = "";
  if (entry(&kServices, &plugin->info, why, sizeof why) != 0) {
    *error =
        "LoadPlugin(\"" + name + "\"): refused to start: " + (why[0] ? why : "no reason given");
    plugin->info.shutdown = nullptr;
    return false;
  }
  if (plugin->info.abi_version != GLCAVE_PLUGIN_ABI_VERSION) {
    *error = "LoadPlugin(\"" + name + "\"): " + plugin->path + " is built for plugin ABI " +
             std::to_string(plugin->info.abi_version) + ", this host has ABI " +
             std::to_string(GLCAVE_PLUGIN_ABI_VERSION) + " (rebuild the plugin)";
    plugin->info.shutdown = nullptr;  // do not call into a plugin of another ABI
    return false;
  }
  if (!plugin->info.name || name != plugin->info.name) {
    *error = "LoadPlugin(\"" + name + "\"): " + plugin->path + " calls itself '" +
             (plugin->info.name ? plugin->info.name : "") + "'";
    return false;
  }
  plugin->name = name;
  if (!plugin->info.version) plugin->info.version = "?";
  plugins_.push_back(std::move(plugin));
  return true;
}

int ScriptHost::jsLoadPlugin(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  std::string name = duk_require_string(ctx, 0);
  std::string err;
  if (!h->loadPlugin(name, &err)) return duk_generic_error(ctx, "%s", err.c_str());
  Plugin* p = nullptr;
  for (auto& q : h->plugins_)
    if (q->name == name) p = q.get();
  duk_push_object(ctx);
  for (const glcave_plugin_function* f = p->info.functions; f && f->name; ++f) {
    duk_push_c_function(ctx, jsPluginCall, DUK_VARARGS);
    duk_push_pointer(ctx, reinterpret_cast<void*>(f->fn));
    duk_put_prop_string(ctx, -2,
                        "\xFF"
                        "fn");
    duk_push_pointer(ctx, p->info.state);
    duk_put_prop_string(ctx, -2,
                        "\xFF"
                        "state");
    duk_put_prop_string(ctx, -2, f->name);
  }
  duk_push_string(ctx, p->info.version);
  duk_put_prop_string(ctx, -2, "version");
  return 1;
}

int ScriptHost::jsPluginCall(duk_hthread* ctx) {
  duk_push_current_function(ctx);
  duk_get_prop_string(ctx, -1,
                      "\xFF"
                      "fn");
  auto fn = reinterpret_cast<glcave_plugin_fn>(duk_get_pointer(ctx, -1));
  duk_pop(ctx);
  duk_get_prop_string(ctx, -1,
                      "\xFF"
                      "state");
  void* state = duk_get_pointer(ctx, -1);
  duk_pop_2(ctx);
  char error[512];
  int result_kind = 0;  // 0 none, 1 number, 2 string
  double number = 0;
  {
    std::string text;
    glcave_js_call call{ctx, duk_get_top(ctx), false, false, 0, &text, {0}};
    fn(&call, state);
    std::memcpy(error, call.error, sizeof error);
    if (call.has_result) {
      result_kind = call.result_is_string ? 2 : 1;
      number = call.number;
      if (result_kind == 2) duk_push_lstring(ctx, text.data(), text.size());
    }
  }  // C++ objects are gone before duk_error can unwind the stack
  if (error[0]) return duk_generic_error(ctx, "%s", error);
  if (result_kind == 1) duk_push_number(ctx, number);
  return result_kind ? 1 : 0;
}

// ---- input ----------------------------------------------------------------------------

bool ScriptHost::deliver(const InputEvent& e, std::string* error) {
  if (e.type == "keydown") keys_down_.insert(e.key);
  if (e.type == "keyup") keys_down_.erase(e.key);
  if (!std::isnan(e.x)) mouse_x_ = e.x;
  if (!std::isnan(e.y)) mouse_y_ = e.y;
  if (e.type == "mousedown") buttons_down_.insert(e.button);
  if (e.type == "mouseup") buttons_down_.erase(e.button);
  return callEvent(e.type, eventArgsJson(e, mouse_x_, mouse_y_), error);
}

bool ScriptHost::updateTrackers(double scene_time, std::string* error) {
  for (auto& t : trackers_) {
    tracking::Pose p = t.tracked.source->at(static_cast<int64_t>(std::llround(scene_time * 1e6)));
    bool changed =
        !t.sampled || p.position != t.pose.position || p.orientation != t.pose.orientation;
    t.pose = p;
    t.sampled = true;
    if (!changed || !has("OnEvent")) continue;
    duk_get_global_string(ctx_, "OnEvent");
    duk_push_string(ctx_, "tracker");
    pushPose(ctx_, t.tracked.name);
    if (duk_pcall(ctx_, 2) != 0) {
      if (error) *error = errorText(ctx_);
      duk_pop(ctx_);
      return false;
    }
    duk_pop(ctx_);
  }
  return true;
}

int ScriptHost::jsKeyDown(duk_hthread* ctx) {
  std::string k = duk_require_string(ctx, 0);
  if (k.size() == 1 && k[0] >= 'a' && k[0] <= 'z') k[0] = static_cast<char>(k[0] - 32);
  if (!knownKeyName(k))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "KeyDown(\"%s\"): not a key name", k.c_str());
  duk_push_boolean(ctx, self(ctx)->keys_down_.count(k) > 0);
  return 1;
}

int ScriptHost::jsMousePosition(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  duk_push_array(ctx);
  duk_push_number(ctx, h->mouse_x_);
  duk_put_prop_index(ctx, -2, 0);
  duk_push_number(ctx, h->mouse_y_);
  duk_put_prop_index(ctx, -2, 1);
  return 1;
}

int ScriptHost::jsMouseButton(duk_hthread* ctx) {
  std::string b = duk_require_string(ctx, 0);
  if (b != "left" && b != "right" && b != "middle")
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "MouseButton(\"%s\"): left, right or middle",
                     b.c_str());
  duk_push_boolean(ctx, self(ctx)->buttons_down_.count(b) > 0);
  return 1;
}

bool ScriptHost::pushPose(duk_hthread* ctx, const std::string& name) {
  for (auto& t : trackers_) {
    if (t.tracked.name != name) continue;
    if (!t.sampled) {
      t.pose = t.tracked.source->at(static_cast<int64_t>(std::llround(time_ * 1e6)));
      t.sampled = true;
    }
    const auto& p = t.pose;
    float pos[3] = {float(p.position.x), float(p.position.y), float(p.position.z)};
    glm::dvec3 fwd = p.orientation * glm::dvec3(0, 0, -1);
    float f[3] = {float(fwd.x), float(fwd.y), float(fwd.z)};
    duk_push_object(ctx);
    duk_push_string(ctx, name.c_str());
    duk_put_prop_string(ctx, -2, "name");
    pushVec3(ctx, pos);
    duk_put_prop_string(ctx, -2, "position");
    duk_push_array(ctx);
    const double q[4] = {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w};
    for (int k = 0; k < 4; ++k) {
      duk_push_number(ctx, q[k]);
      duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(k));
    }
    duk_put_prop_string(ctx, -2, "orientation");
    pushVec3(ctx, f);
    duk_put_prop_string(ctx, -2, "forward");
    return true;
  }
  return false;
}

int ScriptHost::jsTrackerPose(duk_hthread* ctx) {
  std::string name = duk_get_current_magic(ctx) == 1 ? "head" : duk_require_string(ctx, 0);
  if (!self(ctx)->pushPose(ctx, name)) duk_push_null(ctx);
  return 1;
}

int ScriptHost::jsTrackerHand(duk_hthread* ctx) {
  std::string side = duk_require_string(ctx, 0);
  if (side != "left" && side != "right")
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Tracker.hand(\"%s\"): left or right", side.c_str());
  if (!self(ctx)->pushPose(ctx, side)) duk_push_null(ctx);
  return 1;
}

int ScriptHost::jsTrackerNames(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  duk_push_array(ctx);
  for (size_t i = 0; i < h->trackers_.size(); ++i) {
    duk_push_string(ctx, h->trackers_[i].tracked.name.c_str());
    duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(i));
  }
  return 1;
}

// ---- scene graph ----------------------------------------------------------------------

void ScriptHost::pushNode(duk_hthread* ctx, int id) {
  duk_push_global_stash(ctx);
  duk_get_prop_string(ctx, -1, "glcaveNodes");
  if (duk_get_prop_index(ctx, -1, static_cast<duk_uarridx_t>(id))) {
    duk_replace(ctx, -3);
    duk_pop(ctx);
    return;
  }
  duk_pop(ctx);
  duk_push_object(ctx);
  duk_get_prop_string(ctx, -3, "glcaveNodeProto");
  duk_set_prototype(ctx, -2);
  duk_push_int(ctx, id);
  duk_put_prop_string(ctx, -2, "id");
  duk_push_string(ctx, opts_.scene->graph().name(id).c_str());
  duk_put_prop_string(ctx, -2, "name");
  duk_dup_top(ctx);
  duk_put_prop_index(ctx, -3, static_cast<duk_uarridx_t>(id));
  duk_replace(ctx, -3);
  duk_pop(ctx);
}

namespace {
SceneGraph* graphOf(duk_hthread* ctx, ScriptHost* h, SceneServices* s, const char* fn) {
  (void)h;
  if (!s) {
    duk_generic_error(ctx, "%s: this host renders no scene", fn);
    return nullptr;
  }
  return &s->graph();
}
// The node id of the object at `index` (a Node), or -1.
int nodeId(duk_hthread* ctx, int index, const SceneGraph& g) {
  if (!duk_is_object(ctx, index)) return -1;
  duk_get_prop_string(ctx, index, "id");
  int id = duk_is_number(ctx, -1) ? duk_get_int(ctx, -1) : -1;
  duk_pop(ctx);
  return g.valid(id) ? id : -1;
}
bool numbers(duk_hthread* ctx, int first, int count, float* out) {
  for (int i = 0; i < count; ++i) {
    if (!duk_is_number(ctx, first + i)) return false;
    out[i] = static_cast<float>(duk_get_number(ctx, first + i));
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}
double numberProp(duk_hthread* ctx, int obj, const char* key, double def, bool* ok) {
  duk_get_prop_string(ctx, obj, key);
  double v = def;
  if (!duk_is_undefined(ctx, -1)) {
    if (duk_is_number(ctx, -1) && std::isfinite(duk_get_number(ctx, -1)))
      v = duk_get_number(ctx, -1);
    else
      *ok = false;
  }
  duk_pop(ctx);
  return v;
}
}  // namespace

int ScriptHost::jsCreateNode(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  SceneGraph* g = graphOf(ctx, h, h->opts_.scene, "CreateNode");
  std::string name = duk_is_undefined(ctx, 0) ? "" : duk_safe_to_string(ctx, 0);
  int id = g->create(name.empty() ? "node" + std::to_string(g->size()) : name);
  g->setParent(id, SceneGraph::kRoot, nullptr);
  h->pushNode(ctx, id);
  return 1;
}

int ScriptHost::jsSceneRoot(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  graphOf(ctx, h, h->opts_.scene, "SceneRoot");
  h->pushNode(ctx, SceneGraph::kRoot);
  return 1;
}

int ScriptHost::jsSetAmbient(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  float c[3];
  if (!numbers(ctx, 0, 3, c) || c[0] < 0 || c[1] < 0 || c[2] < 0)
    return duk_error(ctx, DUK_ERR_TYPE_ERROR, "SetAmbient(r, g, b): three numbers >= 0");
  graphOf(ctx, h, h->opts_.scene, "SetAmbient");
  h->opts_.scene->shading().ambient = glm::vec3(c[0], c[1], c[2]);
  return 0;
}

int ScriptHost::jsSetColorEncoding(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  std::string e = duk_require_string(ctx, 0);
  if (e != "srgb" && e != "linear")
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "SetColorEncoding(\"%s\"): \"srgb\" or \"linear\"",
                     e.c_str());
  graphOf(ctx, h, h->opts_.scene, "SetColorEncoding");
  h->opts_.scene->shading().srgb_output = e == "srgb";
  return 0;
}

int ScriptHost::jsSetShadingModel(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  std::string m = duk_require_string(ctx, 0);
  if (m != "lambert" && m != "pbr")
    return duk_error(ctx, DUK_ERR_RANGE_ERROR, "SetShadingModel(\"%s\"): \"lambert\" or \"pbr\"",
                     m.c_str());
  graphOf(ctx, h, h->opts_.scene, "SetShadingModel");
  h->opts_.scene->shading().pbr = m == "pbr";
  return 0;
}

int ScriptHost::jsNodeMethod(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  const int m = duk_get_current_magic(ctx);
  const char* fn = kNodeMethods[m].name;
  SceneGraph* gp = graphOf(ctx, h, h->opts_.scene, fn);
  SceneGraph& g = *gp;
  duk_push_this(ctx);
  int id = nodeId(ctx, -1, g);
  duk_pop(ctx);
  if (id < 0) return duk_error(ctx, DUK_ERR_TYPE_ERROR, "Node.%s: not called on a Node", fn);
  const std::string method = fn;
  const int nargs = duk_get_top(ctx);
  float v[4];
  auto bad = [&](const char* usage) {
    return duk_error(ctx, DUK_ERR_TYPE_ERROR, "Node.%s: expected %s", fn, usage);
  };
  auto vec = [&](glm::vec3 x) {
    float a[3] = {x.x, x.y, x.z};
    pushVec3(ctx, a);
    return 1;
  };
  if (method == "setPosition" || method == "translate") {
    if (nargs != 3 || !numbers(ctx, 0, 3, v)) return bad("(x, y, z)");
    glm::vec3 t(v[0], v[1], v[2]);
    g.setTranslation(id, method == "translate" ? g.translation(id) + t : t);
    return 0;
  }
  if (method == "position") return vec(g.translation(id));
  if (method == "setRotation") {
    if (nargs != 4 || !numbers(ctx, 0, 4, v)) return bad("a quaternion (x, y, z, w)");
    if (v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0)
      return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Node.setRotation: a zero quaternion");
    g.setRotation(id, glm::vec4(v[0], v[1], v[2], v[3]));
    return 0;
  }
  if (method == "rotation") {
    glm::vec4 q = g.rotation(id);
    duk_push_array(ctx);
    for (int k = 0; k < 4; ++k) {
      duk_push_number(ctx, q[k]);
      duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(k));
    }
    return 1;
  }
  if (method == "rotate") {  // (ax, ay, az, degrees) about a local axis
    if (nargs != 4 || !numbers(ctx, 0, 4, v)) return bad("(axisX, axisY, axisZ, degrees)");
    glm::vec3 axis(v[0], v[1], v[2]);
    if (glm::length(axis) == 0)
      return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Node.rotate: a zero axis");
    glm::vec4 r = g.rotation(id);
    glm::quat q =
        glm::quat(r.w, r.x, r.y, r.z) * glm::angleAxis(glm::radians(v[3]), glm::normalize(axis));
    g.setRotation(id, glm::vec4(q.x, q.y, q.z, q.w));
    return 0;
  }
  if (method == "setScale") {
    if (nargs == 1 && numbers(ctx, 0, 1, v))
      v[1] = v[2] = v[0];
    else if (nargs != 3 || !numbers(ctx, 0, 3, v))
      return bad("(s) or (sx, sy, sz)");
    g.setScale(id, glm::vec3(v[0], v[1], v[2]));
    return 0;
  }
  if (method == "scale") return vec(g.scale(id));
  if (method == "addChild") {
    int c = nargs == 1 ? nodeId(ctx, 0, g) : -1;
    if (c < 0) return bad("a Node");
    std::string err;
    if (!g.setParent(c, id, &err))
      return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Node.addChild: %s", err.c_str());
    return 0;
  }
  if (method == "parent") {
    if (g.parent(id) < 0)
      duk_push_null(ctx);
    else
      h->pushNode(ctx, g.parent(id));
    return 1;
  }
  if (method == "children") {
    duk_push_array(ctx);
    const auto& ch = g.children(id);
    for (size_t i = 0; i < ch.size(); ++i) {
      h->pushNode(ctx, ch[i]);
      duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(i));
    }
    return 1;
  }
  if (method == "detach") {
    std::string err;
    if (!g.setParent(id, -1, &err))
      return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Node.detach: %s", err.c_str());
    return 0;
  }
  if (method == "worldMatrix") {
    glm::mat4 w = g.world(id);
    duk_push_array(ctx);
    for (int k = 0; k < 16; ++k) {
      duk_push_number(ctx, glm::value_ptr(w)[k]);
      duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(k));
    }
    return 1;
  }
  if (method == "worldPosition") return vec(glm::vec3(g.world(id)[3]));
  if (method == "addMesh") {
    if (nargs != 1 || !duk_is_number(ctx, 0)) return bad("a mesh id (LoadGltf(...).meshIds)");
    int mesh = duk_get_int(ctx, 0);
    if (mesh < 0 || static_cast<size_t>(mesh) >= h->opts_.scene->meshCount())
      return duk_error(ctx, DUK_ERR_RANGE_ERROR, "Node.addMesh(%d): no such mesh", mesh);
    g.addMesh(id, mesh);
    return 0;
  }
  if (method == "meshes") {
    duk_push_array(ctx);
    const auto& ms = g.meshes(id);
    for (size_t i = 0; i < ms.size(); ++i) {
      duk_push_int(ctx, ms[i]);
      duk_put_prop_index(ctx, -2, static_cast<duk_uarridx_t>(i));
    }
    return 1;
  }
  if (method == "setLight") {
    if (nargs == 1 && duk_is_null(ctx, 0)) {
      g.setLight(id, std::nullopt);
      return 0;
    }
    if (nargs != 1 || !duk_is_object(ctx, 0) || duk_is_array(ctx, 0))
      return bad("{type, color, intensity, range, innerConeAngle, outerConeAngle} or null");
    LightData l;
    duk_get_prop_string(ctx, 0, "type");
    std::string type = duk_is_string(ctx, -1) ? duk_get_string(ctx, -1) : "";
    duk_pop(ctx);
    auto t = parseLightType(type);
    if (!t)
      return duk_error(ctx, DUK_ERR_TYPE_ERROR,
                       "Node.setLight: unknown light type '%s' (directional, point or spot)",
                       type.c_str());
    l.type = *t;
    duk_get_prop_string(ctx, 0, "color");
    bool has_color = !duk_is_undefined(ctx, -1);
    float c[3] = {1, 1, 1};
    bool ok = !has_color || readVec3(ctx, -1, c);
    duk_pop(ctx);
    l.color = glm::vec3(c[0], c[1], c[2]);
    l.intensity = static_cast<float>(numberProp(ctx, 0, "intensity", 1, &ok));
    l.range = static_cast<float>(numberProp(ctx, 0, "range", 0, &ok));
    l.inner_cone = static_cast<float>(numberProp(ctx, 0, "innerConeAngle", 0, &ok));
    l.outer_cone = static_cast<float>(numberProp(ctx, 0, "outerConeAngle", 0.7853982, &ok));
    if (!ok) return bad("color [r, g, b] and numbers for intensity, range and the cone angles");
    if (l.intensity < 0 || l.range < 0 || l.inner_cone < 0 || !(l.outer_cone > l.inner_cone) ||
        l.outer_cone > 1.5707964f)
      return duk_error(ctx, DUK_ERR_RANGE_ERROR,
                       "Node.setLight: intensity and range >= 0, 0 <= innerConeAngle < "
                       "outerConeAngle <= pi/2 (radians)");
    g.setLight(id, l);
    return 0;
  }
  if (method == "light") {
    const auto& l = g.light(id);
    if (!l) {
      duk_push_null(ctx);
      return 1;
    }
    duk_push_object(ctx);
    duk_push_string(ctx, lightTypeName(l->type));
    duk_put_prop_string(ctx, -2, "type");
    float c[3] = {l->color.x, l->color.y, l->color.z};
    pushVec3(ctx, c);
    duk_put_prop_string(ctx, -2, "color");
    duk_push_number(ctx, l->intensity);
    duk_put_prop_string(ctx, -2, "intensity");
    duk_push_number(ctx, l->range);
    duk_put_prop_string(ctx, -2, "range");
    duk_push_number(ctx, l->inner_cone);
    duk_put_prop_string(ctx, -2, "innerConeAngle");
    duk_push_number(ctx, l->outer_cone);
    duk_put_prop_string(ctx, -2, "outerConeAngle");
    return 1;
  }
  if (method == "setVisible") {
    g.setVisible(id, duk_to_boolean(ctx, 0));
    return 0;
  }
  if (method == "visible") {
    duk_push_boolean(ctx, g.visible(id));
    return 1;
  }
  if (method == "find") {
    std::string name = duk_require_string(ctx, 0);
    int f = g.find(id, name);
    if (f < 0)
      duk_push_null(ctx);
    else
      h->pushNode(ctx, f);
    return 1;
  }
  return duk_error(ctx, DUK_ERR_ERROR, "Node.%s: not implemented", fn);
}

// UseCamera(node): the camera at the node's origin, looking down its -z axis with its +y up
// (as a glTF camera sits), at the node's world transform now; with the projection of the
// glTF camera on that node, if it has one.
int ScriptHost::jsUseCamera(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  if (!h->opts_.scene) return duk_generic_error(ctx, "UseCamera: this host renders no scene");
  const SceneGraph& g = h->opts_.scene->graph();
  int id = nodeId(ctx, 0, g);
  if (id < 0) return duk_error(ctx, DUK_ERR_TYPE_ERROR, "UseCamera(node): expected a Node");
  glm::mat4 w = g.world(id);
  glm::vec3 eye(w * glm::vec4(0, 0, 0, 1));
  glm::vec3 fwd(w * glm::vec4(0, 0, -1, 0)), up(w * glm::vec4(0, 1, 0, 0));
  if (!(glm::length(fwd) > 1e-6f) || !(glm::length(up) > 1e-6f) ||
      !(glm::length(glm::cross(fwd, up)) > 1e-6f * glm::length(fwd) * glm::length(up)))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR,
                     "UseCamera: node '%s' has a degenerate world matrix (zero scale?)",
                     g.name(id).c_str());
  glm::vec3 target = eye + glm::normalize(fwd);
  float fovy = 45;
  float e[3] = {eye.x, eye.y, eye.z}, t[3] = {target.x, target.y, target.z};
  glm::vec3 u = glm::normalize(up);
  float uu[3] = {u.x, u.y, u.z};
  if (auto it = h->gltf_cameras_.find(id); it != h->gltf_cameras_.end()) {
    const auto& c = it->second;
    if (c.orthographic) {
      h->opts_.scene->setView(e, t, uu);
      h->opts_.scene->setOrthographic(c.xmag, c.ymag, c.znear, c.zfar);
      return 0;
    }
    fovy = c.yfov_degrees;
    h->opts_.scene->setProjection(c.znear, c.zfar, c.aspect);
  } else {
    h->opts_.scene->setProjection(0.05f, 1000, 0);
  }
  h->opts_.scene->setCamera(e, t, uu, fovy);
  return 0;
}

// SetOrthographic(xmag, ymag, near, far): the camera's projection becomes glTF's orthographic
// one (half width xmag, half height ymag, in scene units); its place is kept.
int ScriptHost::jsSetOrthographic(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  float v[4] = {0, 0, 0, 0};
  if (duk_get_top(ctx) != 4 || !numbers(ctx, 0, 4, v))
    return duk_error(ctx, DUK_ERR_TYPE_ERROR,
                     "SetOrthographic(xmag, ymag, near, far): four finite numbers");
  if (!(v[0] > 0) || !(v[1] > 0) || !(v[2] >= 0) || !(v[3] > v[2]))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR,
                     "SetOrthographic: need xmag > 0, ymag > 0 and far > near >= 0");
  if (!h->opts_.scene) return duk_generic_error(ctx, "SetOrthographic: this host renders no scene");
  h->opts_.scene->setOrthographic(v[0], v[1], v[2], v[3]);
  return 0;
}

// SetProjection(near, far[, aspect]): far 0 is infinite; aspect 0 (or none) the viewport's.
int ScriptHost::jsSetProjection(duk_hthread* ctx) {
  ScriptHost* h = self(ctx);
  int n = duk_get_top(ctx);
  float v[3] = {0, 0, 0};
  if ((n != 2 && n != 3) || !numbers(ctx, 0, n, v))
    return duk_error(ctx, DUK_ERR_TYPE_ERROR, "SetProjection(near, far[, aspect]): numbers");
  if (!(v[0] > 0) || !(v[1] == 0 || v[1] > v[0]) || !(v[2] >= 0))
    return duk_error(ctx, DUK_ERR_RANGE_ERROR,
                     "SetProjection: need near > 0, far > near (or 0: infinite), aspect >= 0");
  if (!h->opts_.scene) return duk_generic_error(ctx, "SetProjection: this host renders no scene");
  h->opts_.scene->setProjection(v[0], v[1], v[2]);
  return 0;
}

}  // namespace glcave::host
