#include "common/cave_config.h"

#include <cctype>
#include "common/hid_source.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/config_json.h"

namespace glcave::cave {
namespace {

using json = nlohmann::json;

struct Bad {
  std::string where, what;
};

const std::map<std::string, Stereo> kStereo = {{"mono", Stereo::kMono},
                                               {"quad-buffer", Stereo::kQuadBuffer},
                                               {"side-by-side", Stereo::kSideBySide},
                                               {"top-bottom", Stereo::kTopBottom},
                                               {"anaglyph", Stereo::kAnaglyph},
                                               {"separate", Stereo::kSeparate}};

const std::map<std::string, double> kUnits = {
    {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"ft", 0.3048}, {"in", 0.0254}};

void knownKeys(const json& obj, const std::string& where, std::set<std::string> known) {
  for (auto& [k, v] : obj.items()) {
    if (!known.count(k)) {
      std::string list;
      for (auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw Bad{where.empty() ? k : where + "." + k, "unknown key (known: " + list + ")"};
    }
  }
}

const json& need(const json& obj, const std::string& key, const std::string& where) {
  if (!obj.contains(key)) throw Bad{where, "missing key '" + key + "'"};
  return obj.at(key);
}

double number(const json& v, const std::string& where) {
  if (!v.is_number()) throw Bad{where, "expected a number"};
  double d = v.get<double>();
  if (!std::isfinite(d)) throw Bad{where, "not a finite number"};
  return d;
}

std::string text(const json& v, const std::string& where) {
  if (!v.is_string()) throw Bad{where, "expected a string"};
  return v.get<std::string>();
}

glm::dvec3 vec3(const json& v, const std::string& where, double scale) {
  if (!v.is_array() || v.size() != 3) throw Bad{where, "expected an array of 3 numbers"};
  return glm::dvec3(number(v[0], where + "[0]"), number(v[1], where + "[1]"),
                    number(v[2], where + "[2]")) *
         scale;
}

std::vector<std::string> strings(const json& v, const std::string& where) {
  if (!v.is_array()) throw Bad{where, "expected an array of strings"};
  std::vector<std::string> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.push_back(text(v[i], where + "[" + std::to_string(i) + "]"));
  return out;
}

Wall parseWall(const json& w, const std::string& where, double scale, bool cavelib_order) {
  if (!w.is_object()) throw Bad{where, "expected an object"};
  knownKeys(w, where,
            {"name", "corners", "lower_left", "lower_right", "upper_left", "resolution", "stereo",
             "mount"});
  Wall wall;
  wall.name = text(need(w, "name", where), where + ".name");
  if (wall.name.empty()) throw Bad{where + ".name", "must not be empty"};
  if (w.contains("corners")) {
    // Three corners in the file's corner_order: LL, LR, UL (default) or CAVELib's LL, UL, LR.
    const json& cs = w["corners"];
    if (!cs.is_array() || cs.size() != 3)
      throw Bad{where + ".corners", "expected 3 corners (arrays of 3 numbers)"};
    if (w.contains("lower_left") || w.contains("lower_right") || w.contains("upper_left"))
      throw Bad{where, "give either corners or lower_left/lower_right/upper_left, not both"};
    wall.screen.lower_left = vec3(cs[0], where + ".corners[0]", scale);
    glm::dvec3 second = vec3(cs[1], where + ".corners[1]", scale);
    glm::dvec3 third = vec3(cs[2], where + ".corners[2]", scale);
    wall.screen.lower_right = cavelib_order ? third : second;
    wall.screen.upper_left = cavelib_order ? second : third;
  } else {
    wall.screen.lower_left = vec3(need(w, "lower_left", where), where + ".lower_left", scale);
    wall.screen.lower_right = vec3(need(w, "lower_right", where), where + ".lower_right", scale);
    wall.screen.upper_left = vec3(need(w, "upper_left", where), where + ".upper_left", scale);
  }
  std::string err;
  auto basis = screenBasis(wall.screen, &err);
  if (!basis) throw Bad{where, err + " (wall '" + wall.name + "')"};
  wall.basis = *basis;
  const json& res = need(w, "resolution", where);
  if (!res.is_array() || res.size() != 2 || !res[0].is_number_integer() ||
      !res[1].is_number_integer() || res[0].get<long long>() <= 0 || res[1].get<long long>() <= 0 ||
      res[0].get<long long>() > 65536 || res[1].get<long long>() > 65536)
    throw Bad{where + ".resolution",
              "expected [width, height] in pixels, each 1..65536, got " + res.dump()};
  wall.width = res[0].get<int>();
  wall.height = res[1].get<int>();
  if (w.contains("stereo")) {
    std::string s = text(w["stereo"], where + ".stereo");
    auto it = kStereo.find(s);
    if (it == kStereo.end())
      throw Bad{where + ".stereo", "'" + s +
                                       "' is not one of mono, quad-buffer, side-by-side, "
                                       "top-bottom, anaglyph, separate"};
    wall.stereo = it->second;
  }
  if (w.contains("mount")) {
    std::string m = text(w["mount"], where + ".mount");
    if (m == "tracker")
      wall.mount = Mount::kTracker;
    else if (m == "head")
      wall.mount = Mount::kHead;
    else
      throw Bad{where + ".mount", "'" + m + "' is not tracker or head"};
  }
  return wall;
}

Tracker parseTracker(const json& t, double scale, const std::string& where = "tracker") {
  if (!t.is_object()) throw Bad{where, "expected an object"};
  if (where == "tracker")
    knownKeys(t, where,
              {"source", "position", "orientation", "quaternion_order", "file", "hands", "profile",
               "device"});
  else
    knownKeys(t, where, {"source", "position", "orientation", "quaternion_order", "file"});
  Tracker tr;
  if (t.contains("source")) tr.source = text(t["source"], where + ".source");
  if (tr.source != "fixed" && tr.source != "path" && tr.source != "log" && tr.source != "hid")
    throw Bad{where + ".source", "'" + tr.source + "' is not one of fixed, path, log, hid"};
  if (t.contains("profile")) tr.profile = text(t["profile"], where + ".profile");
  if (t.contains("device")) tr.device = text(t["device"], where + ".device");
  if (tr.source == "hid") {
    std::string err;
    if (!tracking::parseHidSpec(tr.hidSpec(), &err))
      throw Bad{where + (tr.device.empty() ? ".profile" : ".device"), err};
  }
  if (t.contains("quaternion_order"))
    tr.quaternion_order = text(t["quaternion_order"], where + ".quaternion_order");
  if (tr.quaternion_order != "xyzw" && tr.quaternion_order != "wxyz")
    throw Bad{where + ".quaternion_order", "'" + tr.quaternion_order + "' is not xyzw or wxyz"};
  if (t.contains("position")) tr.position = vec3(t["position"], where + ".position", scale);
  if (t.contains("orientation")) {
    const json& q = t["orientation"];
    if (!q.is_array() || q.size() != 4) throw Bad{where + ".orientation", "expected 4 numbers"};
    double v[4];
    for (int i = 0; i < 4; ++i) v[i] = number(q[i], where + ".orientation");
    glm::dquat quat = tr.quaternion_order == "xyzw" ? glm::dquat(v[3], v[0], v[1], v[2])
                                                    : glm::dquat(v[0], v[1], v[2], v[3]);
    double len = glm::length(quat);
    if (std::abs(len - 1) > 1e-3)
      throw Bad{where + ".orientation",
                "not a unit quaternion (length " + std::to_string(len) + ")"};
    tr.orientation = glm::normalize(quat);
  }
  if (t.contains("file")) tr.file = text(t["file"], where + ".file");
  if (tr.source == "log" && tr.file.empty())
    throw Bad{where + ".file", "a log source needs a file"};
  return tr;
}

std::vector<std::string> globs(const json& v, const std::string& where) {
  if (!v.is_array()) throw Bad{where, "expected an array of uniform name patterns"};
  std::vector<std::string> out;
  for (size_t i = 0; i < v.size(); ++i) {
    out.push_back(text(v[i], where + "[" + std::to_string(i) + "]"));
    if (out.back().empty()) throw Bad{where + "[" + std::to_string(i) + "]", "empty pattern"};
  }
  return out;
}

ProgramCamera parseProgram(const json& p) {
  if (!p.is_object()) throw Bad{"program", "expected an object"};
  knownKeys(p, "program", {"projection_uniforms", "mvp_uniforms", "projection"});
  ProgramCamera pc;
  if (p.contains("projection_uniforms"))
    pc.projection_uniforms = globs(p["projection_uniforms"], "program.projection_uniforms");
  if (p.contains("mvp_uniforms"))
    pc.mvp_uniforms = globs(p["mvp_uniforms"], "program.mvp_uniforms");
  if (p.contains("projection")) {
    const json& q = p["projection"];
    const std::string where = "program.projection";
    if (!q.is_object()) throw Bad{where, "expected an object"};
    knownKeys(q, where, {"fov_y", "near", "far"});
    pc.fov_y_deg = number(need(q, "fov_y", where), where + ".fov_y");
    pc.near = number(need(q, "near", where), where + ".near");
    pc.far = number(need(q, "far", where), where + ".far");
    if (!(pc.fov_y_deg > 0 && pc.fov_y_deg < 180))
      throw Bad{where + ".fov_y", "need 0 < fov_y < 180 degrees, got " + q["fov_y"].dump()};
    if (!(pc.near > 0 && pc.far > pc.near))
      throw Bad{where,
                "need 0 < near < far, got near " + q["near"].dump() + ", far " + q["far"].dump()};
    pc.has_projection = true;
  }
  return pc;
}

int integer(const json& v, const std::string& where, int lo, int hi) {
  if (!v.is_number_integer()) throw Bad{where, "expected an integer"};
  auto i = v.get<int64_t>();
  if (i < lo || i > hi)
    throw Bad{where, std::to_string(i) + " out of range " + std::to_string(lo) + ".." +
                         std::to_string(hi)};
  return static_cast<int>(i);
}

// "a.b.c.d:port" (port 0 allowed only where `any_port`).
std::string hostPort(const json& v, const std::string& where, bool any_port) {
  std::string s = text(v, where);
  auto hp = parseHostPort(s);
  if (!hp) throw Bad{where, "'" + s + "' is not a.b.c.d:port"};
  if (!any_port && hp->port == 0) throw Bad{where, "'" + s + "' has port 0, need 1..65535"};
  return s;
}

ConsoleConfig parseConsole(const json& v) {
  if (!v.is_object()) throw Bad{"console", "expected an object"};
  knownKeys(v, "console", {"listen", "status", "key", "liveness_ms", "interval_ms", "thumbnail"});
  ConsoleConfig c;
  if (v.contains("listen")) c.listen = hostPort(v["listen"], "console.listen", true);
  if (v.contains("status")) c.status = hostPort(v["status"], "console.status", false);
  if (v.contains("key")) {
    c.key = text(v["key"], "console.key");
    if (c.key.size() < 8 || c.key.size() > 128)
      throw Bad{"console.key", "need 8..128 characters, got " + std::to_string(c.key.size())};
    for (char ch : c.key)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.')
        throw Bad{"console.key", "use letters, digits, '-', '_' or '.' (it goes in a URL)"};
  }
  if (v.contains("liveness_ms"))
    c.liveness_ms = integer(v["liveness_ms"], "console.liveness_ms", 200, 60000);
  if (v.contains("interval_ms"))
    c.interval_ms = integer(v["interval_ms"], "console.interval_ms", 50, 5000);
  if (v.contains("thumbnail")) {
    c.thumbnail = integer(v["thumbnail"], "console.thumbnail", 0, 128);
    if (c.thumbnail > 0 && c.thumbnail < 16)
      throw Bad{"console.thumbnail", "use 0 (none) or 16..128 pixels"};
  }
  if (c.interval_ms * 2 > c.liveness_ms)
    throw Bad{"console.liveness_ms", "must be at least twice console.interval_ms"};
  return c;
}

CaveConfig parse(const json& doc, double* units_out) {
  if (!doc.is_object()) throw Bad{"(top level)", "expected an object"};
  knownKeys(doc, "",
            {"name", "units", "corner_order", "net", "nodes", "walls", "eye_separation", "near",
             "far", "tracker", "world", "program", "console"});
  CaveConfig c;
  if (doc.contains("name")) c.name = text(doc["name"], "name");
  double scale = 1;
  if (doc.contains("units")) {
    std::string u = text(doc["units"], "units");
    auto it = kUnits.find(u);
    if (it == kUnits.end()) throw Bad{"units", "'" + u + "' is not one of m, cm, mm, ft, in"};
    scale = it->second;
  }
  *units_out = scale;
  bool cavelib = false;
  if (doc.contains("corner_order")) {
    std::string o = text(doc["corner_order"], "corner_order");
    if (o == "ll-ul-lr")
      cavelib = true;
    else if (o != "ll-lr-ul")
      throw Bad{"corner_order",
                "'" + o + "' is not ll-lr-ul (Kooima, Equalizer) or ll-ul-lr (CAVELib)"};
  }
  const json& walls = need(doc, "walls", "(top level)");
  if (!walls.is_array() || walls.empty()) throw Bad{"walls", "expected a non-empty array"};
  std::map<std::string, size_t> wall_index;
  for (size_t i = 0; i < walls.size(); ++i) {
    std::string where = "walls[" + std::to_string(i) + "]";
    Wall w = parseWall(walls[i], where, scale, cavelib);
    if (wall_index.count(w.name)) throw Bad{where + ".name", "'" + w.name + "' is used twice"};
    wall_index[w.name] = i;
    c.walls.push_back(std::move(w));
  }
  const json& nodes = need(doc, "nodes", "(top level)");
  if (!nodes.is_array() || nodes.empty()) throw Bad{"nodes", "expected a non-empty array"};
  std::set<std::string> node_names;
  for (size_t i = 0; i < nodes.size(); ++i) {
    std::string where = "nodes[" + std::to_string(i) + "]";
    const json& n = nodes[i];
    if (!n.is_object()) throw Bad{where, "expected an object"};
    knownKeys(n, where, {"name", "host", "walls"});
    Node node;
    node.name = text(need(n, "name", where), where + ".name");
    if (node.name.empty() || node.name == "master")
      throw Bad{where + ".name", "'" + node.name + "' is reserved or empty"};
    if (!node_names.insert(node.name).second)
      throw Bad{where + ".name", "'" + node.name + "' is used twice"};
    if (n.contains("host")) node.host = text(n["host"], where + ".host");
    node.walls = strings(need(n, "walls", where), where + ".walls");
    for (size_t k = 0; k < node.walls.size(); ++k) {
      std::string wname = node.walls[k];
      std::string wk = where + ".walls[" + std::to_string(k) + "]";
      auto it = wall_index.find(wname);
      if (it == wall_index.end()) throw Bad{wk, "'" + wname + "' is not a wall of this config"};
      Wall& w = c.walls[it->second];
      if (!w.node.empty())
        throw Bad{wk, "wall '" + wname + "' is driven by two nodes: '" + w.node + "' and '" +
                          node.name + "'"};
      w.node = node.name;
    }
    c.nodes.push_back(std::move(node));
  }
  for (size_t i = 0; i < c.walls.size(); ++i)
    if (c.walls[i].node.empty())
      throw Bad{"walls[" + std::to_string(i) + "]",
                "wall '" + c.walls[i].name + "' is driven by no node (list it in a nodes[].walls)"};
  if (doc.contains("eye_separation")) {
    c.eye_separation = number(doc["eye_separation"], "eye_separation") * scale;
    if (c.eye_separation < 0 || c.eye_separation > 0.2)
      throw Bad{"eye_separation",
                "must be 0..0.2 m, got " + std::to_string(c.eye_separation) + " m"};
  }
  if (doc.contains("near")) c.near = number(doc["near"], "near") * scale;
  if (doc.contains("far")) c.far = number(doc["far"], "far") * scale;
  if (!(c.near > 0) || !(c.far > c.near))
    throw Bad{"near", "need 0 < near < far, got near " + std::to_string(c.near) + " m, far " +
                          std::to_string(c.far) + " m"};
  if (doc.contains("tracker")) {
    c.tracker = parseTracker(doc["tracker"], scale);
    // tracker.hands.left / .right: the tracked hands, each a source like the head's.
    if (const json& t = doc["tracker"]; t.contains("hands")) {
      const json& h = t["hands"];
      if (!h.is_object()) throw Bad{"tracker.hands", "expected an object with left and/or right"};
      knownKeys(h, "tracker.hands", {"left", "right"});
      for (const char* side : {"left", "right"}) {
        if (!h.contains(side)) continue;
        std::string where = std::string("tracker.hands.") + side;
        json spec = h[side];  // quaternions in the head's order unless it says its own
        if (spec.is_object() && !spec.contains("quaternion_order"))
          spec["quaternion_order"] = c.tracker.quaternion_order;
        Tracker hand = parseTracker(spec, scale, where);
        if (hand.source == "hid")
          throw Bad{where + ".source", "'hid' is not supported for hands (fixed, path, log)"};
        (std::string(side) == "left" ? c.left_hand : c.right_hand) = hand;
      }
    }
  }
  if (doc.contains("world")) {
    const json& w = doc["world"];
    if (!w.is_object()) throw Bad{"world", "expected an object"};
    knownKeys(w, "world", {"origin", "scale"});
    if (w.contains("origin")) c.world_origin = vec3(w["origin"], "world.origin", 1.0);
    if (w.contains("scale")) {
      c.world_scale = number(w["scale"], "world.scale");
      if (!(c.world_scale > 0)) throw Bad{"world.scale", "must be positive"};
    }
  }
  if (doc.contains("program")) c.program = parseProgram(doc["program"]);
  if (doc.contains("console")) c.console = parseConsole(doc["console"]);
  return c;
}

}  // namespace

bool globMatch(std::string_view pattern, std::string_view name) {
  // Iterative glob with one backtrack point (the last *), case-insensitive.
  auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  size_t p = 0, n = 0, star = std::string_view::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || lower(pattern[p]) == lower(name[n]))) {
      ++p;
      ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::optional<Stereo> parseStereo(std::string_view name) {
  auto it = kStereo.find(std::string(name));
  if (it == kStereo.end()) return std::nullopt;
  return it->second;
}

const char* stereoName(Stereo s) {
  for (auto& [name, v] : kStereo)
    if (v == s) return name.c_str();
  return "?";
}

const Wall* CaveConfig::wall(std::string_view n) const {
  for (auto& w : walls)
    if (w.name == n) return &w;
  return nullptr;
}

std::optional<CaveConfig> parseCaveConfig(std::string_view text_in, std::string_view source,
                                          std::string* error) {
  std::string src(source);
  json doc = json::parse(text_in, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  NetConfig net;
  if (doc.is_discarded() || (doc.is_object() && doc.contains("net"))) {
    // JSON syntax and the net section are reported by the transport's own reader.
    auto parsed = parseNetConfigJson(text_in, source, error);
    if (!parsed) return std::nullopt;
    net = *parsed;
  } else if (std::string e = validateNetConfig(net); !e.empty()) {
    if (error) *error = src + ": " + e;
    return std::nullopt;
  }
  try {
    double units = 1;
    CaveConfig c = parse(doc, &units);
    c.net = net;
    return c;
  } catch (const Bad& b) {
    if (error) *error = src + ": " + b.where + ": " + b.what;
    return std::nullopt;
  }
}

std::optional<CaveConfig> loadCaveConfig(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open the CAVE config file";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseCaveConfig(ss.str(), path, error);
}

}  // namespace glcave::cave
