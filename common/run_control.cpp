#include "common/run_control.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "common/atomic_file.h"

namespace glcave::runctl {

namespace {

glm::dquat yawQuat(double deg) {
  return glm::angleAxis(glm::radians(deg), glm::dvec3(0, 1, 0));
}

bool number(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(*v);
}

}  // namespace

tracking::Pose HeadOffset::apply(const tracking::Pose& p) const {
  if (identity()) return p;
  glm::dquat r = yawQuat(yaw_deg);
  tracking::Pose out;
  out.position = r * p.position + translation;
  out.orientation = glm::normalize(r * p.orientation);
  return out;
}

HeadOffset HeadOffset::followedBy(const HeadOffset& then) const {
  // then(this(p)) = Rt (Rs p + ts) + tt = (Rt Rs) p + (Rt ts + tt); yaws about one axis add.
  HeadOffset o;
  o.translation = yawQuat(then.yaw_deg) * translation + then.translation;
  o.yaw_deg = std::remainder(yaw_deg + then.yaw_deg, 360.0);
  return o;
}

std::optional<RunControl> parseRunControl(std::string_view text, std::string_view source,
                                          std::string* error) {
  RunControl c;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  auto bad = [&](const std::string& what) {
    *error = std::string(source) + ":" + std::to_string(n) + ": " + what;
    return std::nullopt;
  };
  while (std::getline(in, line)) {
    ++n;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    std::vector<std::string> v;
    for (std::string w; words >> w;) v.push_back(w);
    if (key == "paused") {
      if (v.size() != 1 || (v[0] != "0" && v[0] != "1"))
        return bad("paused: expected 0 or 1, got '" + line.substr(0, 60) + "'");
      c.paused = v[0] == "1";
    } else if (key == "head_offset") {
      double d[4];
      if (v.size() != 4) return bad("head_offset: expected DX DY DZ YAW (metres, degrees)");
      for (int i = 0; i < 4; ++i)
        if (!number(v[size_t(i)], &d[i]))
          return bad("head_offset: '" + v[size_t(i)].substr(0, 30) + "' is not a number");
      for (int i = 0; i < 3; ++i)
        if (std::fabs(d[i]) > 100) return bad("head_offset: a translation beyond 100 m");
      if (std::fabs(d[3]) > 360) return bad("head_offset: yaw outside -360..360 degrees");
      c.head.translation = {d[0], d[1], d[2]};
      c.head.yaw_deg = d[3];
    } else if (key == "stereo") {
      auto mode = v.size() == 1 ? cave::parseStereo(v[0]) : std::nullopt;
      if (!mode || !switchableStereo(*mode))
        return bad("stereo: expected mono, side-by-side, top-bottom or anaglyph, got '" +
                   line.substr(0, 60) + "'");
      c.stereo = mode;
    } else {
      return bad("unknown key '" + key.substr(0, 40) + "' (paused, head_offset, stereo)");
    }
  }
  return c;
}

std::string formatRunControl(const RunControl& c) {
  char line[160];
  std::snprintf(line, sizeof line, "head_offset %.6f %.6f %.6f %.6f\n", c.head.translation.x,
                c.head.translation.y, c.head.translation.z, c.head.yaw_deg);
  return std::string("# glcave run-control file (docs/console.md)\npaused ") +
         (c.paused ? "1" : "0") + "\n" + line +
         (c.stereo ? std::string("stereo ") + cave::stereoName(*c.stereo) + "\n" : "");
}

noglp::StereoOverride stereoToWire(std::optional<cave::Stereo> mode) {
  if (!mode) return noglp::StereoOverride::kConfigured;
  switch (*mode) {
    case cave::Stereo::kMono:
      return noglp::StereoOverride::kMono;
    case cave::Stereo::kSideBySide:
      return noglp::StereoOverride::kSideBySide;
    case cave::Stereo::kTopBottom:
      return noglp::StereoOverride::kTopBottom;
    case cave::Stereo::kAnaglyph:
      return noglp::StereoOverride::kAnaglyph;
    default:
      return noglp::StereoOverride::kConfigured;
  }
}

std::optional<cave::Stereo> stereoFromWire(noglp::StereoOverride o) {
  switch (o) {
    case noglp::StereoOverride::kMono:
      return cave::Stereo::kMono;
    case noglp::StereoOverride::kSideBySide:
      return cave::Stereo::kSideBySide;
    case noglp::StereoOverride::kTopBottom:
      return cave::Stereo::kTopBottom;
    case noglp::StereoOverride::kAnaglyph:
      return cave::Stereo::kAnaglyph;
    case noglp::StereoOverride::kConfigured:
      break;
  }
  return std::nullopt;
}

noglp::Control toControlMessage(const RunControl& c) {
  noglp::Control m;
  m.kind = noglp::Control::Kind::kState;
  m.paused = c.paused;
  m.head_offset = {static_cast<float>(c.head.translation.x),
                   static_cast<float>(c.head.translation.y),
                   static_cast<float>(c.head.translation.z), static_cast<float>(c.head.yaw_deg)};
  m.stereo = stereoToWire(c.stereo);
  return m;
}

RunControl fromControlMessage(const noglp::Control& m) {
  RunControl c;
  c.paused = m.paused;
  c.head.translation = {m.head_offset[0], m.head_offset[1], m.head_offset[2]};
  c.head.yaw_deg = m.head_offset[3];
  c.stereo = stereoFromWire(m.stereo);
  return c;
}

bool switchableStereo(cave::Stereo mode) {
  return mode == cave::Stereo::kMono || mode == cave::Stereo::kSideBySide ||
         mode == cave::Stereo::kTopBottom || mode == cave::Stereo::kAnaglyph;
}

bool writeRunControl(const std::string& path, const RunControl& c, std::string* error) {
  return writeFileAtomically(path, formatRunControl(c), error);
}

HeadOffset recentreOffset(const tracking::Pose& head, glm::dvec3 target) {
  // The head's forward (-z in its frame) on the floor plane; the yaw that turns it to -z.
  glm::dvec3 f = head.orientation * glm::dvec3(0, 0, -1);
  HeadOffset o;
  if (std::hypot(f.x, f.z) > 1e-6) o.yaw_deg = glm::degrees(std::atan2(f.x, -f.z));
  // A head turned by yaw a looks along f = (-sin a, ., -cos a): atan2(f.x, -f.z) = -a, the
  // turn that brings it back to -z.
  glm::dvec3 moved = yawQuat(o.yaw_deg) * head.position;
  o.translation = {target.x - moved.x, 0, target.z - moved.z};
  return o;
}

bool RunControlWatcher::poll(std::string* error) {
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0) return false;  // not there (yet): nothing changes
  int64_t mtime = int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  if (seen_ && mtime == mtime_ns_ && st.st_size == size_ && st.st_ino == inode_) return false;
  seen_ = true;
  mtime_ns_ = mtime;
  size_ = st.st_size;
  inode_ = st.st_ino;
  std::ifstream f(path_);
  std::stringstream text;
  text << f.rdbuf();
  if (!f) {
    *error = path_ + ": cannot read (" + std::strerror(errno) + ")";
    return false;
  }
  auto c = parseRunControl(text.str(), path_, error);
  if (!c) return false;
  bool changed = !(*c == control_);
  control_ = *c;
  return changed;
}

}  // namespace glcave::runctl
