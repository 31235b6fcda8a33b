#include "scripts/host/input.h"

#include "common/hid_source.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/cave_config.h"

namespace glcave::host {

namespace {

struct KeyEntry {
  int code;
  const char* name;
};
// GLFW 3 key codes (GLFW_KEY_*); printable keys are their ASCII codes.
const KeyEntry kNamed[] = {
    {32, "Space"},      {39, "'"},        {44, ","},        {45, "-"},         {46, "."},
    {47, "/"},          {59, ";"},        {61, "="},        {91, "["},         {92, "\\"},
    {93, "]"},          {96, "`"},        {256, "Escape"},  {257, "Enter"},    {258, "Tab"},
    {259, "Backspace"}, {260, "Insert"},  {261, "Delete"},  {262, "Right"},    {263, "Left"},
    {264, "Down"},      {265, "Up"},      {266, "PageUp"},  {267, "PageDown"}, {268, "Home"},
    {269, "End"},       {340, "Shift"},   {341, "Control"}, {342, "Alt"},      {343, "Super"},
    {344, "Shift"},     {345, "Control"}, {346, "Alt"},     {347, "Super"}};
const char* kF[] = {"F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8", "F9", "F10", "F11", "F12"};
const char* kLetters[] = {"A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L", "M",
                          "N", "O", "P", "Q", "R", "S", "T", "U", "V", "W", "X", "Y", "Z"};
const char* kDigits[] = {"0", "1", "2", "3", "4", "5", "6", "7", "8", "9"};

const char* kTypes[] = {"keydown", "keyup", "mousemove", "mousedown", "mouseup", "wheel"};

}  // namespace

const char* keyName(int k) {
  if (k >= 'A' && k <= 'Z') return kLetters[k - 'A'];
  if (k >= '0' && k <= '9') return kDigits[k - '0'];
  if (k >= 290 && k <= 301) return kF[k - 290];
  for (const auto& e : kNamed)
    if (e.code == k) return e.name;
  return nullptr;
}

bool knownKeyName(const std::string& name) {
  for (int k = 0; k < 400; ++k)
    if (const char* n = keyName(k); n && name == n) return true;
  return false;
}

const char* buttonName(int b) {
  switch (b) {
    case 0:
      return "left";
    case 1:
      return "right";
    case 2:
      return "middle";
  }
  return nullptr;
}

std::optional<std::vector<InputEvent>> parseEvents(std::string_view text, std::string_view source,
                                                   std::string* error) {
  using json = nlohmann::json;
  std::vector<InputEvent> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  double last_t = 0;
  auto bad = [&](const std::string& why) {
    if (error) *error = std::string(source) + ":" + std::to_string(n) + ": " + why;
    return std::nullopt;
  };
  while (std::getline(in, line)) {
    ++n;
    size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
    InputEvent e;
    auto num = [&](const char* key, double* v, bool required) -> bool {
      if (!j.contains(key)) return !required;
      if (!j[key].is_number()) return false;
      *v = j[key].get<double>();
      return std::isfinite(*v);
    };
    for (auto it = j.begin(); it != j.end(); ++it) {
      static const char* known[] = {"t", "type", "key", "mods", "button", "x", "y", "dx", "dy"};
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok)
        return bad("unknown key '" + it.key() +
                   "' (known: t, type, key, mods, button, x, y, dx, dy)");
    }
    if (!num("t", &e.t, true) || e.t < 0) return bad("\"t\" must be a number of seconds >= 0");
    if (e.t < last_t) return bad("\"t\" goes back in time (events must be in time order)");
    last_t = e.t;
    if (!j.contains("type") || !j["type"].is_string()) return bad("\"type\" is missing");
    e.type = j["type"].get<std::string>();
    bool known_type = false;
    for (const char* t : kTypes) known_type = known_type || e.type == t;
    if (!known_type)
      return bad("unknown event type '" + e.type +
                 "' (keydown, keyup, mousemove, mousedown, mouseup, wheel)");
    if (e.type == "keydown" || e.type == "keyup") {
      if (!j.contains("key") || !j["key"].is_string()) return bad(e.type + " needs \"key\"");
      e.key = j["key"].get<std::string>();
      if (e.key.size() == 1 && e.key[0] >= 'a' && e.key[0] <= 'z') e.key[0] = char(e.key[0] - 32);
      if (!knownKeyName(e.key)) return bad("'" + e.key + "' is not a key name (docs/scripting.md)");
    }
    if (j.contains("mods")) {
      if (!j["mods"].is_array()) return bad("\"mods\" must be an array of shift, ctrl, alt, super");
      for (const auto& m : j["mods"]) {
        std::string s = m.is_string() ? m.get<std::string>() : "";
        if (s == "shift")
          e.mods |= kShift;
        else if (s == "ctrl")
          e.mods |= kCtrl;
        else if (s == "alt")
          e.mods |= kAlt;
        else if (s == "super")
          e.mods |= kSuper;
        else
          return bad("\"mods\": '" + m.dump() + "' is not shift, ctrl, alt or super");
      }
    }
    if (e.type == "mousedown" || e.type == "mouseup") {
      e.button =
          j.contains("button") && j["button"].is_string() ? j["button"].get<std::string>() : "";
      if (e.button != "left" && e.button != "right" && e.button != "middle")
        return bad(e.type + ": \"button\" must be left, right or middle");
    }
    if (!num("x", &e.x, e.type == "mousemove") || !num("y", &e.y, e.type == "mousemove"))
      return bad("\"x\" and \"y\" must be numbers (pixels)");
    if (!num("dx", &e.dx, false) || !num("dy", &e.dy, false))
      return bad("\"dx\" and \"dy\" must be numbers");
    out.push_back(e);
  }
  return out;
}

std::optional<std::vector<InputEvent>> loadEvents(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open the events file";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseEvents(ss.str(), path, error);
}

std::string eventArgsJson(const InputEvent& e, double mx, double my) {
  nlohmann::json j;
  if (!e.key.empty()) j["key"] = e.key;
  if (e.type.rfind("key", 0) == 0) {
    j["shift"] = (e.mods & kShift) != 0;
    j["ctrl"] = (e.mods & kCtrl) != 0;
    j["alt"] = (e.mods & kAlt) != 0;
    j["super"] = (e.mods & kSuper) != 0;
  } else {
    j["x"] = mx;
    j["y"] = my;
    if (!e.button.empty()) j["button"] = e.button;
    if (e.type == "wheel") {
      j["dx"] = e.dx;
      j["dy"] = e.dy;
    }
  }
  return j.dump();
}

std::optional<Tracked> openTracker(const std::string& spec_in, std::string* error) {
  Tracked t;
  t.name = "head";
  std::string spec = spec_in;
  auto bad = [&](const std::string& why) {
    if (error) *error = "--tracker " + spec_in + ": " + why;
    return std::nullopt;
  };
  if (size_t eq = spec.find('='); eq != std::string::npos && eq < spec.find(':')) {
    t.name = spec.substr(0, eq);
    spec = spec.substr(eq + 1);
    if (t.name != "head" && t.name != "left" && t.name != "right")
      return bad("'" + t.name + "' is not head, left or right");
  }
  std::string kind = spec.substr(0, spec.find(':'));
  std::string arg = spec.find(':') == std::string::npos ? "" : spec.substr(spec.find(':') + 1);
  std::string err;
  if (kind == "fixed") {
    double v[7] = {0, 0, 0, 0, 0, 0, 1};
    char tail = 0;
    int got = std::sscanf(arg.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3],
                          &v[4], &v[5], &v[6], &tail);
    if (got != 3 && got != 7)
      return bad("expected fixed:X,Y,Z or fixed:X,Y,Z,QX,QY,QZ,QW (metres; quaternion x y z w)");
    tracking::Pose p;
    p.position = {v[0], v[1], v[2]};
    glm::dquat q(v[6], v[3], v[4], v[5]);
    if (std::abs(glm::length(q) - 1) > 1e-3) return bad("not a unit quaternion");
    p.orientation = glm::normalize(q);
    t.source = tracking::fixedSource(p);
  } else if (kind == "circle" && arg.empty()) {
    t.source = tracking::circlePath({0, 1.7, 0}, 0.4, 8.0);  // the CAVE's demo path
  } else if (kind == "log") {
    auto order = tracking::QuatOrder::kXyzw;
    if (arg.size() > 5 && (arg.ends_with(":wxyz") || arg.ends_with(":xyzw"))) {
      order = *tracking::parseQuatOrder(arg.substr(arg.size() - 4));
      arg.resize(arg.size() - 5);
    }
    auto log = tracking::loadPoseLog(arg, order, &err);
    if (!log) return bad(err);
    t.source = tracking::logSource(std::move(*log), false);
  } else if (kind == "hid") {
    // hid:PROFILE[:DEVICE][@X,Y,Z]: a live HID tracker's orientation at a position (the
    // CAVE's default head height when none is given).
    glm::dvec3 at(0, 1.7, 0);
    if (size_t a = arg.find('@'); a != std::string::npos) {
      char tail = 0;
      if (std::sscanf(arg.c_str() + a + 1, "%lf,%lf,%lf%c", &at.x, &at.y, &at.z, &tail) != 3)
        return bad("expected hid:PROFILE[:/dev/hidrawN][@X,Y,Z]");
      arg.resize(a);
    }
    auto hs = tracking::parseHidSpec(arg, &err);
    if (!hs) return bad(err);
    t.source = tracking::openHidSource(*hs, at, &err);
    if (!t.source) return bad(err);
  } else if (kind == "config") {
    auto cfg = cave::loadCaveConfig(arg, &err);
    if (!cfg) return bad(err);
    const auto& tr = cfg->tracker;
    if (tr.source == "fixed") {
      tracking::Pose p;
      p.position = tr.position;
      p.orientation = tr.orientation;
      t.source = tracking::fixedSource(p);
    } else if (tr.source == "path") {
      t.source = tracking::circlePath({0, 1.7, 0}, 0.4, 8.0);
    } else if (tr.source == "log") {
      auto order = tracking::parseQuatOrder(tr.quaternion_order);
      std::string file = tr.file;
      if (!file.empty() && file[0] != '/' && arg.find('/') != std::string::npos)
        file = arg.substr(0, arg.rfind('/') + 1) + file;  // relative to the config
      auto log = tracking::loadPoseLog(file, order ? *order : tracking::QuatOrder::kXyzw, &err);
      if (!log) return bad(err);
      t.source = tracking::logSource(std::move(*log), false);
    } else {  // hid (the config checked its profile)
      auto hs = tracking::parseHidSpec(tr.hidSpec(), &err);
      t.source = hs ? tracking::openHidSource(*hs, tr.position, &err) : nullptr;
      if (!t.source) return bad(err);
    }
  } else {
    return bad(
        "expected [head=|left=|right=]fixed:X,Y,Z | circle | log:FILE[:wxyz] | "
        "hid:PROFILE[:DEVICE][@X,Y,Z] | config:CAVE.json");
  }
  return t;
}

}  // namespace glcave::host
