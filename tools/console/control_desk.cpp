#include "tools/console/control_desk.h"

#include <cstdio>

namespace glcave::console {

glm::dvec3 ControlDesk::caveCentre(const cave::CaveConfig& cave) {
  if (cave.walls.empty()) return glm::dvec3(0);
  glm::dvec3 lo(1e30), hi(-1e30);
  for (const auto& w : cave.walls)
    for (const auto& p : {w.screen.lower_left, w.screen.lower_right, w.screen.upper_left}) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  return (lo + hi) * 0.5;
}

runctl::RunControl ControlDesk::control() const {
  std::lock_guard<std::mutex> lock(mu_);
  return control_;
}

std::string ControlDesk::apply(const runctl::RunControl& c, const ControlRequest& r) {
  if (std::string e = deliver_(c, r); !e.empty()) return e;
  control_ = c;
  return "";
}

std::string ControlDesk::pause(bool on, const ControlRequest& r) {
  std::lock_guard<std::mutex> lock(mu_);
  if (control_.paused == on) return on ? "paused already" : "not paused";
  runctl::RunControl c = control_;
  c.paused = on;
  return apply(c, r);
}

std::string ControlDesk::recentre(const ControlRequest& r) {
  std::lock_guard<std::mutex> lock(mu_);
  runctl::RunControl c = control_;
  if (r.value == "reset") {
    c.head = {};
  } else {
    if (!r.head_position) return "no wall has reported a head pose yet";
    tracking::Pose seen;  // already moved by the offset in force
    seen.position = {(*r.head_position)[0], (*r.head_position)[1], (*r.head_position)[2]};
    const auto& q = r.head_orientation;
    seen.orientation = glm::normalize(glm::dquat(q[3], q[0], q[1], q[2]));
    c.head = control_.head.followedBy(runctl::recentreOffset(seen, centre_));
  }
  return apply(c, r);
}

std::string ControlDesk::stereo(const ControlRequest& r) {
  std::lock_guard<std::mutex> lock(mu_);
  runctl::RunControl c = control_;
  if (r.value == "configured") {
    c.stereo.reset();
  } else {
    auto mode = cave::parseStereo(r.value);
    if (!mode || !runctl::switchableStereo(*mode))
      return "'" + r.value.substr(0, 40) + "' is not mono, side-by-side, top-bottom or anaglyph";
    c.stereo = mode;
  }
  if (c.stereo == control_.stereo)
    return c.stereo ? std::string("the walls are in ") + cave::stereoName(*c.stereo) + " already"
                    : "the walls are in their configured modes already";
  return apply(c, r);
}

void ControlDesk::install(std::vector<Control>& controls) {
  for (auto& c : controls) {
    if (c.id == "pause" || c.id == "resume") {
      const bool on = c.id == "pause";
      c.unavailable.clear();
      c.act = [this, on](const ControlRequest& r) { return pause(on, r); };
    } else if (c.id == "recentre") {
      c.unavailable.clear();
      c.choices = {"head", "reset"};
      c.act = [this](const ControlRequest& r) { return recentre(r); };
      c.current = [this] {
        const auto h = control().head;
        if (h.identity()) return std::string("reset");
        char b[96];
        std::snprintf(b, sizeof b, "offset %.2f %.2f %.2f m, %.0f deg", h.translation.x,
                      h.translation.y, h.translation.z, h.yaw_deg);
        return std::string(b);
      };
    } else if (c.id == "stereo") {
      c.unavailable.clear();
      c.choices = {"mono", "side-by-side", "top-bottom", "anaglyph", "configured"};
      c.act = [this](const ControlRequest& r) { return stereo(r); };
      c.current = [this] {
        auto s = control().stereo;
        return s ? std::string(cave::stereoName(*s)) : std::string("as configured");
      };
    }
  }
}

}  // namespace glcave::console
