// `glcave console --config cave.json [--listen ADDR:PORT]` (a cluster's console) and what
// `glcave run --console` shares with it: the options a CAVE config gives and the buttons.
#pragma once

#include <string>
#include <vector>

#include "common/cave_config.h"
#include "tools/console/console.h"
#include "tools/console/control_desk.h"

namespace glcave::console {

// Listen address, status address, key, liveness and walls from the config's console section.
ConsoleOptions optionsFromConfig(const cave::CaveConfig& cave, const std::string& config_path);
// The operator's buttons, each unavailable with the reason why; a host that can do one sets
// its `act` and clears `unavailable`.
std::vector<Control> standardControls();
// A cluster's console: every button acts through Control datagrams on the stream's group
// (docs/console.md): `desk` makes pause, resume, recentre and stereo into the run control
// it sends the master; Restart asks the node's live process (by its boot id) to start again.
void installClusterControls(std::vector<Control>& controls, ControlDesk& desk);
// The desk's delivery on a cluster: the run control as a Control datagram to the master.
std::string sendStateToMaster(const runctl::RunControl& c, const ControlRequest& r);
int cmdConsole(int argc, char** argv);

}  // namespace glcave::console
