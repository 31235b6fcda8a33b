// Tracking sources: where the head (and other tracked) poses come from. The master reads one
// and sends the pose in every FrameBegin, so all walls use the same pose for the same frame.
// Sources: a fixed pose, a scripted path (demos), a recorded log replayed at its own timing,
// and HID trackers decoded by a documented report layout (hid_report.h for the parser).
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace glcave::tracking {

struct Pose {
  glm::dvec3 position{0, 0, 0};        // metres, tracker space
  glm::dquat orientation{1, 0, 0, 0};  // glm stores w, x, y, z
};

// Quaternion component order in files and reports.
enum class QuatOrder { kXyzw, kWxyz };
std::optional<QuatOrder> parseQuatOrder(std::string_view s);
glm::dquat quatFrom(const double v[4], QuatOrder order);

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // The pose at time t (microseconds since the source started).
  virtual Pose at(int64_t t_us) = 0;
  virtual std::string describe() const = 0;
};

std::unique_ptr<PoseSource> fixedSource(Pose p);

// A head walking a horizontal circle of `radius` around `centre` once every `period_s`,
// bobbing a little and always looking at the circle's centre.
std::unique_ptr<PoseSource> circlePath(glm::dvec3 centre, double radius, double period_s);

// A hand beside `head` (any source): 0.22 m to the head's right (or left), 0.4 m below and
// 0.25 m in front of it, in the head's frame, swinging up and down by 0.1 m once every
// 2 s (the right hand half a period after the left). For demos and tests of tracked hands.
std::unique_ptr<PoseSource> handBeside(std::unique_ptr<PoseSource> head, bool right);

// The poses the shim sends, from its environment (what glcave run sets from the CAVE
// config): the head from GLCAVE_HEAD_HID=PROFILE[:DEVICE] (a live HID tracker, hid_source.h,
// at GLCAVE_HEAD's position), GLCAVE_HEAD_LOG (+ GLCAVE_HEAD_ORDER), GLCAVE_HEAD=x,y,z or
// GLCAVE_HEAD_PATH=circle; the hands from GLCAVE_HAND_LEFT / GLCAVE_HAND_RIGHT (x,y,z, path:
// beside the head's source, log:FILE). A source that is unset is null; one that is set but
// wrong is null with one line in `errors` naming the variable.
struct EnvironmentSources {
  std::unique_ptr<PoseSource> head, left, right;
  std::vector<std::string> errors;
};
EnvironmentSources sourcesFromEnvironment();

// A recorded log: one sample per line, either CSV "t,x,y,z,q0,q1,q2,q3" (t in seconds; a
// header line is allowed) or JSON lines {"t": s, "p": [x, y, z], "q": [q0, q1, q2, q3]}, the
// quaternion in `order`. Replayed at its own timing with linear/slerp interpolation between
// samples, holding the last pose after the end (or looping when `loop`).
struct PoseLog {
  std::vector<int64_t> t_us;
  std::vector<Pose> poses;
};
// Nullopt and one line in *error naming the file, the line and the problem.
std::optional<PoseLog> loadPoseLog(const std::string& path, QuatOrder order, std::string* error);
std::optional<PoseLog> parsePoseLog(std::string_view text, std::string_view source, QuatOrder order,
                                    std::string* error);
std::unique_ptr<PoseSource> logSource(PoseLog log, bool loop);
Pose samplePoseLog(const PoseLog& log, int64_t t_us, bool loop);

}  // namespace glcave::tracking
