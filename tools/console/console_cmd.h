// `glcave console --config cave.json [--listen ADDR:PORT]` (a cluster's console) and what
// `glcave run --console` shares with it: the options a CAVE config gives and the buttons.
#pragma once

#include <string>
#include <vector>

#include "common/cave_config.h"
#include "tools/console/console.h"

namespace glcave::console {

// Listen address, status address, key, liveness and walls from the config's console section.
ConsoleOptions optionsFromConfig(const cave::CaveConfig& cave, const std::string& config_path);
// The operator's buttons, each unavailable with the reason why; a host that can do one sets
// its `act` and clears `unavailable`.
std::vector<Control> standardControls();
int cmdConsole(int argc, char** argv);

// Why `glcave run --console` offers no pause although it could stop the program.
inline constexpr const char* kPauseInRunReason =
    "stopping the program (SIGSTOP) trips the swap barrier's 500 ms timeout: on resume the "
    "master drops walls from the barrier and the stream and, with no late join (issue 9), "
    "they do not come back; a pause needs a message in the stream that the barrier honours";

}  // namespace glcave::console
