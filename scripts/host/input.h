// Input for scripts: keyboard and mouse events (from a GLFW window, or replayed from a
// `--events FILE` JSON-lines file so tests need no display) and tracker poses from the CAVE's
// tracking sources (common/tracking.h). docs/scripting.md "Input" is the reference.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/tracking.h"

namespace glcave::host {

struct InputEvent {
  double t = 0;             // scene time in seconds when it is delivered (events file)
  std::string type;         // keydown, keyup, mousemove, mousedown, mouseup, wheel
  std::string key;          // key events: the key's name (keyNames())
  int mods = 0;             // kShift | kCtrl | kAlt | kSuper
  std::string button;       // mouse buttons: left, right, middle
  double x = NAN, y = NAN;  // mouse: pixels, x right, y down from the top; NaN: unchanged
  double dx = 0, dy = 0;    // wheel
};
enum : int { kShift = 1, kCtrl = 2, kAlt = 4, kSuper = 8 };

// The name glcave gives a GLFW key code (GLFW_KEY_*), or nullptr for keys without one.
const char* keyName(int glfw_key);
bool knownKeyName(const std::string& name);
// A mouse button's name for a GLFW button number (0 left, 1 right, 2 middle), or nullptr.
const char* buttonName(int glfw_button);

// Events file: one JSON object per line, e.g. {"t": 0.1, "type": "keydown", "key": "A"};
// blank lines and lines starting with # are skipped; times must not decrease. Nullopt and
// one line "FILE:LINE: what is wrong" on a malformed file.
std::optional<std::vector<InputEvent>> parseEvents(std::string_view text, std::string_view source,
                                                   std::string* error);
std::optional<std::vector<InputEvent>> loadEvents(const std::string& path, std::string* error);

// The event's argument object for OnEvent, as JSON text.
std::string eventArgsJson(const InputEvent& e, double mouse_x, double mouse_y);

// A tracked target for Tracker: `[NAME=]SOURCE`, NAME head (default), left or right (hands);
// SOURCE fixed:X,Y,Z[,QX,QY,QZ,QW] | circle | log:FILE[:xyzw|wxyz] | config:CAVE.json (the
// config's tracker section). Nullptr and one line in *error.
struct Tracked {
  std::string name;
  std::unique_ptr<tracking::PoseSource> source;
};
std::optional<Tracked> openTracker(const std::string& spec, std::string* error);

}  // namespace glcave::host
