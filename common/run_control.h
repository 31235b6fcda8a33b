// The run-control file: how `glcave run` (its console's Pause, Resume and Recentre buttons)
// steers the program's shim without a socket in the program. glcave run names the file in
// GLCAVE_CONTROL and replaces it whole (write beside, rename over); the shim looks at it once
// per frame (one stat) and reads it again when it changed. docs/console.md has the format:
//
//   # glcave run-control file
//   paused 1
//   head_offset 0.10 0 -0.25 30
//   stereo side-by-side
//
// `paused 1` holds the program in its next buffer swap (after the frame is sent and the swap
// barrier passed) until the file says `paused 0`; `head_offset DX DY DZ YAW` moves every head
// pose the shim sends: rotated by YAW degrees about the vertical (+y) axis, then translated
// by (DX, DY, DZ) metres, both in tracker (CAVE) space; `stereo MODE` (mono, side-by-side,
// top-bottom, anaglyph) switches every wall a single slave draws, from the next frame on (the
// shim sends it in FrameBegin). Absent keys keep their defaults (running, no offset, each
// wall's configured mode).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/cave_config.h"
#include "common/tracking.h"
#include "protocol/noglp.h"

namespace glcave::runctl {

struct HeadOffset {
  glm::dvec3 translation{0, 0, 0};  // metres
  double yaw_deg = 0;               // about +y, counter-clockwise seen from above

  bool identity() const { return translation == glm::dvec3(0) && yaw_deg == 0; }
  // The pose moved by this offset: rotated about the origin, then translated.
  tracking::Pose apply(const tracking::Pose& p) const;
  // The offset that does `this` first, then `then`.
  HeadOffset followedBy(const HeadOffset& then) const;
};

struct RunControl {
  bool paused = false;
  HeadOffset head;
  // The operator's stereo switch; nullopt: each wall's configured mode. Only the modes one
  // slave draws both eyes in (or mono) are allowed.
  std::optional<cave::Stereo> stereo;
  friend bool operator==(const RunControl& a, const RunControl& b) {
    return a.paused == b.paused && a.head.translation == b.head.translation &&
           a.head.yaw_deg == b.head.yaw_deg && a.stereo == b.stereo;
  }
};

// Whether `mode` is one the stereo switch may ask for (mono, side-by-side, top-bottom,
// anaglyph).
bool switchableStereo(cave::Stereo mode);
// The switch as NOGLP carries it (FrameBegin, Control) and back; a mode that is not
// switchable, or none, is kConfigured.
noglp::StereoOverride stereoToWire(std::optional<cave::Stereo> mode);
std::optional<cave::Stereo> stereoFromWire(noglp::StereoOverride o);
// The whole run control as a cluster console's Control message (kind kState; the sender's
// frame, counter and name are left to it), and back.
noglp::Control toControlMessage(const RunControl& c);
RunControl fromControlMessage(const noglp::Control& m);

// Parses the file's text; nullopt and one line in *error naming `source`, the line and what
// is wrong (an unknown key, a missing or non-numeric value, a yaw outside -360..360, a
// translation beyond 100 m).
std::optional<RunControl> parseRunControl(std::string_view text, std::string_view source,
                                          std::string* error);
std::string formatRunControl(const RunControl& c);
// Replaces `path` with `c` atomically. False and one line in *error on failure.
bool writeRunControl(const std::string& path, const RunControl& c, std::string* error);

// The offset that brings a head at `head` (looking along its orientation) to `target` (its
// x and z; the height is kept) looking along -z (at the front wall).
HeadOffset recentreOffset(const tracking::Pose& head, glm::dvec3 target);

// Watches the file: `poll` stats it and, when it changed since the last look (modification
// time, size or inode), reads and parses it again. A file that does not parse keeps the last
// good control and reports its error once (per change).
class RunControlWatcher {
 public:
  explicit RunControlWatcher(std::string path) : path_(std::move(path)) {}
  // True when the control changed; *error is set (and false returned) for a bad new file.
  bool poll(std::string* error);
  const RunControl& control() const { return control_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  RunControl control_;
  bool seen_ = false;
  int64_t mtime_ns_ = 0;
  int64_t size_ = -1;
  ino_t inode_ = 0;
};

}  // namespace glcave::runctl
