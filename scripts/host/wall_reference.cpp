#include "scripts/host/wall_reference.h"

#include <cstring>
#include <glm/gtc/type_ptr.hpp>

#include "common/cave_config.h"
#include "common/kooima.h"
#include "common/stereo.h"
#include "slave/matrix_tracker.h"

namespace glcave::host {

namespace {
bool g_set = false;
std::array<float, 16> g_clip{};
}  // namespace

std::optional<std::array<float, 16>> wallClipFromSpec(const std::string& spec, std::string* error) {
  const std::string what = "--wall-view " + spec + ": ";
  // CONFIG may hold ':' itself: WALL and EYE are the last two fields.
  const size_t b = spec.rfind(':');
  const size_t a = b == std::string::npos || b == 0 ? std::string::npos : spec.rfind(':', b - 1);
  if (a == std::string::npos || a == 0 || b == a + 1 || b + 1 == spec.size()) {
    *error = what + "expected CONFIG:WALL:EYE (EYE left, right or centre)";
    return std::nullopt;
  }
  const std::string path = spec.substr(0, a), wall_name = spec.substr(a + 1, b - a - 1),
                    eye_name = spec.substr(b + 1);
  cave::Eye eye;
  if (eye_name == "left") {
    eye = cave::Eye::kLeft;
  } else if (eye_name == "right") {
    eye = cave::Eye::kRight;
  } else if (eye_name == "centre") {
    eye = cave::Eye::kCentre;
  } else {
    *error = what + "eye '" + eye_name + "' is not left, right or centre";
    return std::nullopt;
  }
  std::string why;
  auto cfg = cave::loadCaveConfig(path, &why);
  if (!cfg) {
    *error = what + why;
    return std::nullopt;
  }
  const cave::Wall* wall = cfg->wall(wall_name);
  if (!wall) {
    *error = what + path + " has no wall '" + wall_name + "'";
    return std::nullopt;
  }
  if (wall->mount != cave::Mount::kTracker) {
    *error = what + "wall '" + wall_name + "' moves with the head (an HMD's): not supported";
    return std::nullopt;
  }
  if (cfg->tracker.source != "fixed") {
    *error = what + "the tracker source is '" + cfg->tracker.source +
             "': a reference needs one head pose (tracker.source fixed)";
    return std::nullopt;
  }
  tracking::Pose head;
  head.position = cfg->tracker.position;
  head.orientation = cfg->tracker.orientation;
  // As slave/wall_view.cpp's beginPass: the eye, Kooima's projection, the program's eye space.
  const glm::dvec3 eye_pos = cave::eyePosition(head, eye, cfg->eye_separation);
  const auto p = cave::projectionFor(wall->screen, wall->basis, eye_pos, cfg->near, cfg->far);
  if (p.status != cave::EyeStatus::kOk) {
    *error = what + "wall '" + wall_name + "', " + eye_name +
             " eye: " + cave::eyeStatusName(p.status) + " (the wall shows nothing)";
    return std::nullopt;
  }
  const glm::mat4 clip(p.clipFromTracker *
                       slave::trackerFromAppEye(cfg->world_origin, cfg->world_scale));
  std::array<float, 16> out;
  std::memcpy(out.data(), glm::value_ptr(clip), sizeof(out));
  return out;
}

void setHostWallClip(const std::array<float, 16>& clip) {
  g_clip = clip;
  g_set = true;
}

extern "C" int glcaveHostWallClip(float* clipFromAppEye) {
  if (!g_set) return 0;
  std::memcpy(clipFromAppEye, g_clip.data(), sizeof(g_clip));
  return 1;
}

}  // namespace glcave::host
