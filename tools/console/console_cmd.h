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

// Why `glcave console` (a cluster's) cannot restart a node: it started no process.
inline constexpr const char* kRestartOnClusterReason =
    "this console did not start the slaves (glcave console only watches): restart the "
    "node's glcave slave where it runs; a slave started again joins the running session "
    "late by itself (docs/gl-stream.md \"Late join\")";

}  // namespace glcave::console
