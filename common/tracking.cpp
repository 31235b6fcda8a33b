#include "common/tracking.h"

#include "common/hid_source.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace glcave::tracking {

std::optional<QuatOrder> parseQuatOrder(std::string_view s) {
  if (s == "xyzw") return QuatOrder::kXyzw;
  if (s == "wxyz") return QuatOrder::kWxyz;
  return std::nullopt;
}

glm::dquat quatFrom(const double v[4], QuatOrder order) {
  return order == QuatOrder::kXyzw ? glm::dquat(v[3], v[0], v[1], v[2])
                                   : glm::dquat(v[0], v[1], v[2], v[3]);
}

namespace {

class Fixed : public PoseSource {
 public:
  explicit Fixed(Pose p) : p_(p) {}
  Pose at(int64_t) override { return p_; }
  std::string describe() const override { return "fixed pose"; }

 private:
  Pose p_;
};

class Circle : public PoseSource {
 public:
  Circle(glm::dvec3 c, double r, double period) : c_(c), r_(r), period_(period) {}
  Pose at(int64_t t_us) override {
    double a = 2 * M_PI * (double(t_us) / 1e6) / period_;
    Pose p;
    p.position = c_ + glm::dvec3(r_ * std::sin(a), 0.03 * std::sin(4 * a), r_ * std::cos(a));
    // Look at the centre: yaw about y so that -z points from the head to the centre.
    glm::dvec3 to = c_ - p.position;
    double yaw = std::atan2(-to.x, -to.z);
    p.orientation = glm::angleAxis(yaw, glm::dvec3(0, 1, 0));
    return p;
  }
  std::string describe() const override { return "circle path"; }

 private:
  glm::dvec3 c_;
  double r_, period_;
};

class Log : public PoseSource {
 public:
  Log(PoseLog log, bool loop) : log_(std::move(log)), loop_(loop) {}
  Pose at(int64_t t_us) override { return samplePoseLog(log_, t_us, loop_); }
  std::string describe() const override {
    return "recorded log of " + std::to_string(log_.poses.size()) + " samples";
  }

 private:
  PoseLog log_;
  bool loop_;
};

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

std::unique_ptr<PoseSource> fixedSource(Pose p) {
  return std::make_unique<Fixed>(p);
}
std::unique_ptr<PoseSource> circlePath(glm::dvec3 c, double r, double period_s) {
  return std::make_unique<Circle>(c, r, period_s);
}
namespace {
class HandBeside : public PoseSource {
 public:
  HandBeside(std::unique_ptr<PoseSource> head, bool right)
      : head_(std::move(head)), right_(right) {}
  Pose at(int64_t t_us) override {
    Pose h = head_->at(t_us);
    double phase = 2 * M_PI * (double(t_us) / 1e6) / 2.0 + (right_ ? M_PI : 0);
    glm::dvec3 local((right_ ? 1 : -1) * 0.22, -0.4 + 0.1 * std::sin(phase), -0.25);
    Pose p;
    p.position = h.position + h.orientation * local;
    p.orientation = h.orientation;
    return p;
  }
  std::string describe() const override {
    return std::string(right_ ? "right" : "left") + " hand beside the " + head_->describe();
  }

 private:
  std::unique_ptr<PoseSource> head_;
  bool right_;
};
}  // namespace

std::unique_ptr<PoseSource> handBeside(std::unique_ptr<PoseSource> head, bool right) {
  return std::make_unique<HandBeside>(std::move(head), right);
}
namespace {
// "x,y,z" in metres.
bool parseXyz(const char* text, glm::dvec3* out) {
  return std::sscanf(text, "%lf,%lf,%lf", &out->x, &out->y, &out->z) == 3;
}

// A fixed pose: "x,y,z" (metres, looking down -z) or "x,y,z,w,qx,qy,qz" (then the orientation,
// a quaternion in the order w, x, y, z, normalised here). Anything else, a non-finite number or
// a zero quaternion is refused.
bool parseFixedPose(const char* text, Pose* out) {
  double v[7];
  int n = 0;
  char tail = 0;
  int got = std::sscanf(text, "%lf,%lf,%lf,%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &v[4],
                        &v[5], &v[6], &tail);
  if (got == 3 || got == 7) n = got;
  if (n == 0 || !finite(v, n)) return false;
  out->position = {v[0], v[1], v[2]};
  out->orientation = glm::dquat(1, 0, 0, 0);
  if (n == 7) {
    glm::dquat q(v[3], v[4], v[5], v[6]);
    double len = glm::length(q);
    if (!(len > 1e-9)) return false;
    out->orientation = q / len;
  }
  return true;
}

std::unique_ptr<PoseSource> headFromEnvironment(std::vector<std::string>* errors) {
  auto env = [](const char* n) -> const char* {
    const char* v = std::getenv(n);
    return v && *v ? v : nullptr;
  };
  std::string err;
  if (const char* hid = env("GLCAVE_HEAD_HID")) {
    // A live HID tracker: its orientation at GLCAVE_HEAD's position (or the CAVE default).
    glm::dvec3 at{0, 1.7, 0};
    if (const char* fixed = env("GLCAVE_HEAD")) parseXyz(fixed, &at);
    auto spec = parseHidSpec(hid, &err);
    auto src = spec ? openHidSource(*spec, at, &err) : nullptr;
    if (src) return src;
    if (errors) errors->push_back("GLCAVE_HEAD_HID=" + std::string(hid) + ": " + err);
  } else if (const char* log = env("GLCAVE_HEAD_LOG")) {
    auto order = parseQuatOrder(env("GLCAVE_HEAD_ORDER") ? env("GLCAVE_HEAD_ORDER") : "xyzw");
    auto poses = loadPoseLog(log, order ? *order : QuatOrder::kXyzw, &err);
    if (poses) return logSource(std::move(*poses), false);
    if (errors) errors->push_back("GLCAVE_HEAD_LOG: " + err);
  } else if (const char* fixed = env("GLCAVE_HEAD")) {
    Pose p;
    if (parseFixedPose(fixed, &p)) return fixedSource(p);
    if (errors)
      errors->push_back(std::string("GLCAVE_HEAD=") + fixed +
                        ": expected x,y,z in metres, or x,y,z,w,qx,qy,qz with a non-zero "
                        "quaternion");
  } else if (const char* path = env("GLCAVE_HEAD_PATH")) {
    if (std::strcmp(path, "circle") == 0) return circlePath({0, 1.7, 0}, 0.4, 8.0);
    if (errors)
      errors->push_back(std::string("GLCAVE_HEAD_PATH=") + path + ": only 'circle' is known");
  }
  return nullptr;
}
}  // namespace

EnvironmentSources sourcesFromEnvironment() {
  EnvironmentSources out;
  out.head = headFromEnvironment(&out.errors);
  for (bool right : {false, true}) {
    const char* var = right ? "GLCAVE_HAND_RIGHT" : "GLCAVE_HAND_LEFT";
    const char* spec = std::getenv(var);
    if (!spec || !*spec) continue;
    std::unique_ptr<PoseSource> src;
    std::string err;
    Pose p;
    if (std::strcmp(spec, "path") == 0) {
      auto head = headFromEnvironment(nullptr);  // a second head source of its own
      if (!head) head = fixedSource(Pose{{0, 1.7, 0}, {1, 0, 0, 0}});
      src = handBeside(std::move(head), right);
    } else if (std::strncmp(spec, "log:", 4) == 0) {
      const char* o = std::getenv("GLCAVE_HEAD_ORDER");
      auto order = parseQuatOrder(o && *o ? o : "xyzw");
      auto poses = loadPoseLog(spec + 4, order ? *order : QuatOrder::kXyzw, &err);
      if (poses) src = logSource(std::move(*poses), false);
    } else if (parseFixedPose(spec, &p)) {
      src = fixedSource(p);
    } else {
      err = "expected x,y,z in metres (or x,y,z,w,qx,qy,qz), path or log:FILE";
    }
    if (!src) out.errors.push_back(std::string(var) + "=" + spec + ": " + err);
    (right ? out.right : out.left) = std::move(src);
  }
  return out;
}

std::unique_ptr<PoseSource> logSource(PoseLog log, bool loop) {
  return std::make_unique<Log>(std::move(log), loop);
}

std::optional<PoseLog> parsePoseLog(std::string_view text, std::string_view source, QuatOrder order,
                                    std::string* error) {
  PoseLog log;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) -> std::optional<PoseLog> {
    if (error) *error = std::string(source) + ":" + std::to_string(n) + ": " + what;
    return std::nullopt;
  };
  while (std::getline(in, line)) {
    ++n;
    size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    double v[8];
    if (line[first] == '{') {
      auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) return fail("not a JSON object");
      if (!j.contains("t") || !j["t"].is_number()) return fail("missing number \"t\"");
      if (!j.contains("p") || !j["p"].is_array() || j["p"].size() != 3)
        return fail("\"p\" must be [x, y, z]");
      if (!j.contains("q") || !j["q"].is_array() || j["q"].size() != 4)
        return fail("\"q\" must be 4 numbers");
      v[0] = j["t"].get<double>();
      for (int k = 0; k < 3; ++k) {
        if (!j["p"][k].is_number()) return fail("\"p\" must be [x, y, z]");
        v[1 + k] = j["p"][k].get<double>();
      }
      for (int k = 0; k < 4; ++k) {
        if (!j["q"][k].is_number()) return fail("\"q\" must be 4 numbers");
        v[4 + k] = j["q"][k].get<double>();
      }
    } else {
      std::istringstream f(line);
      std::string cell;
      int k = 0;
      bool numeric = true;
      while (std::getline(f, cell, ',')) {
        if (k == 8) return fail("more than 8 fields (t,x,y,z,q0,q1,q2,q3)");
        char* end = nullptr;
        v[k] = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str()) numeric = false;
        ++k;
      }
      if (!numeric && log.poses.empty() && n == 1) continue;  // a header line
      if (!numeric) return fail("not a number in a CSV field");
      if (k != 8) return fail("expected 8 fields (t,x,y,z,q0,q1,q2,q3), got " + std::to_string(k));
    }
    if (!finite(v, 8)) return fail("not a finite number");
    int64_t t = static_cast<int64_t>(std::llround(v[0] * 1e6));
    if (!log.t_us.empty() && t <= log.t_us.back()) return fail("time does not increase");
    glm::dquat q = quatFrom(v + 4, order);
    double len = glm::length(q);
    if (std::abs(len - 1) > 1e-3)
      return fail("quaternion is not unit length (" + std::to_string(len) + ")");
    log.t_us.push_back(t);
    log.poses.push_back(Pose{glm::dvec3(v[1], v[2], v[3]), glm::normalize(q)});
  }
  if (log.poses.empty()) {
    if (error) *error = std::string(source) + ": no samples";
    return std::nullopt;
  }
  return log;
}

std::optional<PoseLog> loadPoseLog(const std::string& path, QuatOrder order, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open the pose log";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parsePoseLog(ss.str(), path, order, error);
}

Pose samplePoseLog(const PoseLog& log, int64_t t_us, bool loop) {
  const auto& ts = log.t_us;
  int64_t t = ts.front() + t_us;  // the log's own timing, from its first sample
  if (loop && ts.size() > 1) {
    int64_t span = ts.back() - ts.front();
    t = ts.front() + (t_us % span + span) % span;
  }
  if (t <= ts.front()) return log.poses.front();
  if (t >= ts.back()) return log.poses.back();
  size_t i = static_cast<size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
  double u = double(t - ts[i - 1]) / double(ts[i] - ts[i - 1]);
  Pose p;
  p.position = glm::mix(log.poses[i - 1].position, log.poses[i].position, u);
  p.orientation = glm::slerp(log.poses[i - 1].orientation, log.poses[i].orientation, u);
  return p;
}

}  // namespace glcave::tracking
