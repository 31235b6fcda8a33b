// The installation file: nodes, walls, stereo, eyes, tracker and how the program's camera
// relates to the CAVE. Reference: docs/cave-config.md; examples: configs/*.json.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/kooima.h"
#include "protocol/net_config.h"

namespace glcave::cave {

enum class Stereo { kMono, kQuadBuffer, kSideBySide, kTopBottom, kAnaglyph, kSeparate };
const char* stereoName(Stereo s);
// The mode a config (or glcave-slave --stereo) names: mono, quad-buffer, side-by-side,
// top-bottom, anaglyph, separate; nullopt for anything else.
std::optional<Stereo> parseStereo(std::string_view name);

// Walls fixed in tracker space (CAVE, power wall) or fixed to the head (an HMD's eye screens,
// corners in head space).
enum class Mount { kTracker, kHead };

struct Wall {
  std::string name;
  Screen screen;  // metres, tracker (or head) space, corners LL, LR, UL
  ScreenBasis basis;
  int width = 0, height = 0;  // pixels
  Stereo stereo = Stereo::kMono;
  Mount mount = Mount::kTracker;
  std::string node;  // the node that drives it
};

struct Node {
  std::string name;
  std::string host;
  std::vector<std::string> walls;
};

struct Tracker {
  std::string source = "fixed";  // fixed | path | log | hid
  glm::dvec3 position{0, 1.7, 0};
  glm::dquat orientation{1, 0, 0, 0};  // glm order w, x, y, z (the file says its own order)
  std::string quaternion_order = "xyzw";
  std::string file;  // log: recorded poses
  // hid: the device's report profile and, optionally, its hidraw path (common/hid_source.h);
  // `position` is where the head is (the profiles report orientation only).
  std::string profile = "osvr-hdk";
  std::string device;
  // "PROFILE" or "PROFILE:DEVICE", as common/hid_source.h's parseHidSpec takes it.
  std::string hidSpec() const { return device.empty() ? profile : profile + ":" + device; }
};

// How the slaves find a shader program's camera (docs/cave-config.md "Shader programs").
struct ProgramCamera {
  // mat4 uniform names (case-insensitive globs, * and ?) holding a projection matrix, and a
  // combined model-view-projection matrix. Combined ones are tried first.
  std::vector<std::string> projection_uniforms{"*projection*", "*proj", "*projmat*"};
  std::vector<std::string> mvp_uniforms{"*modelviewprojection*", "*mvp*", "*viewproj*",
                                        "*clipfrom*"};
  // The program's own perspective (vertical field of view in degrees, near, far; the aspect
  // is its window's), needed to reproject a combined matrix when the stream does not say.
  bool has_projection = false;
  double fov_y_deg = 0, near = 0, far = 0;
};

// Whether `name` matches the case-insensitive glob `pattern` (* any run, ? one character).
bool globMatch(std::string_view pattern, std::string_view name);

// The operator's console (docs/console.md): where it serves its page, where the nodes send
// their status datagrams (protocol/node_status.h) and the page's token.
struct ConsoleConfig {
  std::string listen = "127.0.0.1:0";  // HTTP address of `glcave console` (port 0: a free one)
  std::string status;                  // "a.b.c.d:port" the nodes report to; "" = no reports
  std::string key;                     // "" = no token; else the page needs ?token=KEY
  int liveness_ms = 2000;              // a node silent this long is shown dead (200..60000)
  int interval_ms = 250;               // the nodes' report period (50..5000)
  int thumbnail = 96;                  // longest side of a wall's thumbnail, 0 = none (16..128)
};

struct CaveConfig {
  std::string name;
  NetConfig net;
  std::vector<Node> nodes;
  std::vector<Wall> walls;
  double eye_separation = 0.065;  // metres
  double near = 0.05, far = 1000;
  Tracker tracker;
  // The tracked hands (tracker.hands.left / .right): a `path` source is a hand beside the
  // head (tracking::handBeside); sent in every FrameBegin with the head.
  std::optional<Tracker> left_hand, right_hand;
  // The program's camera in the CAVE: a point of the virtual world placed at the tracker
  // origin, and virtual units per metre.
  glm::dvec3 world_origin{0, 0, 0};
  double world_scale = 1;
  ProgramCamera program;
  ConsoleConfig console;

  const Wall* wall(std::string_view name) const;
};

// Parses and validates a config. On failure: nullopt and one line in *error naming the source,
// the key and what is wrong, e.g. "cave.json: walls[1].stereo: 'wobble' is not one of mono,
// quad-buffer, side-by-side, top-bottom, anaglyph, separate".
std::optional<CaveConfig> parseCaveConfig(std::string_view text, std::string_view source,
                                          std::string* error);
std::optional<CaveConfig> loadCaveConfig(const std::string& path, std::string* error);

}  // namespace glcave::cave
