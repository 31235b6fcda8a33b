// The console's Pause, Resume, Recentre and stereo switch, whoever carries them out: the
// desk holds the run control in force (common/run_control.h), makes the new one a button
// asks for, and hands it to `deliver` — glcave run writes the program's run-control file,
// a cluster's `glcave console` sends it to the master as a Control datagram on the group.
// docs/console.md "Buttons".
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "common/cave_config.h"
#include "common/run_control.h"
#include "tools/console/console.h"

namespace glcave::console {

class ControlDesk {
 public:
  // "" when the control was delivered, else one line saying why not.
  using Deliver = std::function<std::string(const runctl::RunControl&, const ControlRequest&)>;

  // `centre`: where Recentre brings the head (its x and z).
  ControlDesk(glm::dvec3 centre, Deliver deliver) : centre_(centre), deliver_(std::move(deliver)) {}

  // The middle of every wall corner's x and z (the floor's centre of a cube).
  static glm::dvec3 caveCentre(const cave::CaveConfig& cave);

  // Gives the pause, resume, recentre and stereo controls of `controls` their acts, choices
  // and what is in force. The desk must outlive the console using them.
  void install(std::vector<Control>& controls);

  runctl::RunControl control() const;

  // The buttons (each "" when done, else why not).
  std::string pause(bool on, const ControlRequest& r = {});
  // value "head": the head the walls last reported to the centre, looking at the front wall
  // (-z), its height kept, composed with the offset in force; "reset": no offset.
  std::string recentre(const ControlRequest& r);
  // value: mono, side-by-side, top-bottom, anaglyph, or "configured" (each wall's own mode).
  std::string stereo(const ControlRequest& r);

 private:
  std::string apply(const runctl::RunControl& c, const ControlRequest& r);

  mutable std::mutex mu_;
  glm::dvec3 centre_;
  Deliver deliver_;
  runctl::RunControl control_;
};

}  // namespace glcave::console
