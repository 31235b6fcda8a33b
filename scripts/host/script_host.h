// The scripting host's JavaScript side: a Duktape (ES5.1) context with the scene API's
// built-ins, the XVR-style entry points, and plugins bound through plugin_abi.h.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "scripts/host/input.h"

struct duk_hthread;

namespace glcave::host {

// What the host renders, for the scene built-ins (implemented by glcave-host's main).
class SceneGraph;
struct Shading;

struct SceneServices {
  virtual ~SceneServices() = default;
  struct Info {
    size_t meshes = 0, nodes = 0, lights = 0, textures = 0;
    float min[3] = {0, 0, 0}, max[3] = {0, 0, 0};
    int root = -1;              // the scene-graph node holding the file's scene
    std::vector<int> mesh_ids;  // the renderer's ids of the file's meshes (Node.addMesh)
    struct Cam {
      std::string name;
      int node = -1;  // the scene-graph node it sits on
      bool orthographic = false;
      float yfov_degrees = 0, aspect = 0, znear = 0, zfar = 0;
      float xmag = 0, ymag = 0;  // orthographic: half width and height of the view volume
    };
    std::vector<Cam> cameras;  // the glTF cameras placed by the scene's nodes
  };
  // Loads a glTF file into the scene; false with one line in *error.
  virtual bool loadGltf(const std::string& path, Info* info, std::string* error) = 0;
  virtual void setCamera(const float eye[3], const float target[3], const float up[3],
                         float fovy_degrees) = 0;
  // A perspective projection: near and far planes (far 0: infinite) and the aspect ratio (0:
  // the viewport's). setCamera makes the camera perspective too.
  virtual void setProjection(float znear, float zfar, float aspect) = 0;
  // An orthographic projection (glTF's: [-xmag, xmag] x [-ymag, ymag] x [znear, zfar]).
  virtual void setOrthographic(float xmag, float ymag, float znear, float zfar) = 0;
  // The camera's place only, its projection kept.
  virtual void setView(const float eye[3], const float target[3], const float up[3]) = 0;
  // A pixel of the last frame drawn (x to the right, y down from the top), 0..255 each.
  virtual bool readPixel(int x, int y, int rgba[4]) = 0;
  virtual void frameSize(int* width, int* height) = 0;
  virtual SceneGraph& graph() = 0;
  virtual Shading& shading() = 0;
  virtual size_t meshCount() const = 0;
};

struct HostOptions {
  std::vector<std::string> plugin_path;         // folders searched for libglcave_<name>.so
  std::map<std::string, std::string> settings;  // from --set key=value
  bool strict = false;                          // script errors are fatal
  // GL of the host's context, for plugins (nullptr: no GL).
  std::function<void*(const char*)> gl_get_proc_address;
  SceneServices* scene = nullptr;  // nullptr: the scene built-ins raise an error
};

class ScriptHost {
 public:
  explicit ScriptHost(HostOptions options);
  ~ScriptHost();
  ScriptHost(const ScriptHost&) = delete;
  ScriptHost& operator=(const ScriptHost&) = delete;

  // Compiles and runs the script's global code. False with *error: "file:line: message"
  // plus the JavaScript stack on following lines.
  bool load(const std::string& path, std::string* error);

  bool has(const char* function) const;
  // Calls a global function with number arguments (OnInit(), OnFrame(dt), OnTimer()) or a
  // string and a number (OnEvent(type, value)); a missing function is not an error.
  bool call(const char* function, const std::vector<double>& args, std::string* error);
  // OnEvent(type, args) with args an object given as JSON text.
  bool callEvent(const std::string& type, const std::string& args_json, std::string* error);
  // Applies a keyboard/mouse event to the input state (KeyDown, MousePosition, MouseButton)
  // and calls OnEvent(type, args).
  bool deliver(const InputEvent& event, std::string* error);
  // Tracked targets (Tracker.head(), Tracker.hand(side)); sampled by updateTrackers at the
  // scene time, which calls OnEvent("tracker", pose) for each pose that changed.
  void addTracker(Tracked t) { trackers_.push_back({std::move(t), {}, false}); }
  bool updateTrackers(double scene_time, std::string* error);

  // What the script asked for through the built-ins.
  double timerInterval() const { return timer_interval_; }  // seconds, 0 = no timer
  bool exitRequested() const { return exit_requested_; }
  void setTime(double seconds) { time_ = seconds; }
  const float* clearColor() const { return clear_; }

  int assertsPassed() const { return asserts_passed_; }
  int assertsFailed() const { return asserts_failed_; }
  // --set keys the script never read (an unknown setting is an error at the end of OnInit).
  std::vector<std::string> unusedSettings() const;
  std::vector<std::string> loadedPlugins() const;

 private:
  struct Plugin;
  static int jsLog(duk_hthread* ctx);
  static int jsAssert(duk_hthread* ctx);
  static int jsTime(duk_hthread* ctx);
  static int jsGetSetting(duk_hthread* ctx);
  static int jsSetTimer(duk_hthread* ctx);
  static int jsExit(duk_hthread* ctx);
  static int jsClear(duk_hthread* ctx);
  static int jsLoadPlugin(duk_hthread* ctx);
  static int jsLoadGltf(duk_hthread* ctx);
  static int jsSetCamera(duk_hthread* ctx);
  static int jsUseCamera(duk_hthread* ctx);
  static int jsSetOrthographic(duk_hthread* ctx);
  static int jsSetShadingModel(duk_hthread* ctx);
  static int jsSetProjection(duk_hthread* ctx);
  static int jsReadPixel(duk_hthread* ctx);
  static int jsFrameSize(duk_hthread* ctx);
  static int jsPluginCall(duk_hthread* ctx);
  static int jsKeyDown(duk_hthread* ctx);
  static int jsMousePosition(duk_hthread* ctx);
  static int jsMouseButton(duk_hthread* ctx);
  static int jsTrackerPose(duk_hthread* ctx);
  static int jsTrackerHand(duk_hthread* ctx);
  static int jsTrackerNames(duk_hthread* ctx);
  static int jsCreateNode(duk_hthread* ctx);
  static int jsSceneRoot(duk_hthread* ctx);
  static int jsSetAmbient(duk_hthread* ctx);
  static int jsSetColorEncoding(duk_hthread* ctx);
  static int jsNodeMethod(duk_hthread* ctx);
  void pushNode(duk_hthread* ctx, int id);
  bool pushPose(duk_hthread* ctx, const std::string& name);
  static ScriptHost* self(duk_hthread* ctx);
  std::string errorText(duk_hthread* ctx);  // formats the error at the stack top
  bool loadPlugin(const std::string& name, std::string* error);

  HostOptions opts_;
  duk_hthread* ctx_ = nullptr;
  std::string script_path_;
  double timer_interval_ = 0;
  double time_ = 0;
  bool exit_requested_ = false;
  float clear_[4] = {0, 0, 0, 1};
  int asserts_passed_ = 0, asserts_failed_ = 0;
  std::set<std::string> settings_read_;
  std::vector<std::unique_ptr<Plugin>> plugins_;
  std::set<std::string> keys_down_, buttons_down_;
  double mouse_x_ = 0, mouse_y_ = 0;
  struct Target {
    Tracked tracked;
    tracking::Pose pose;
    bool sampled;
  };
  std::vector<Target> trackers_;
  std::map<int, SceneServices::Info::Cam> gltf_cameras_;  // by the scene-graph node they sit on
};

}  // namespace glcave::host
