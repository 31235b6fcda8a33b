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

// Why `glcave run --console` offers no pause although it could stop the program (both ways
// were tried with late join in place; docs/console.md "Buttons").
inline constexpr const char* kPauseInRunReason =
    "SIGSTOP of the program trips the 500 ms swap barrier: on resume the master drops every "
    "wall and streams on alone while they stay frozen; starting the walls again brings their "
    "pictures back (state journal), but a barrier that has dropped every wall readmits none "
    "(protocol/barrier_wait.cpp reads Readys only while it waits for a live wall), so swap "
    "lock would not return";

// Why `glcave console` (a cluster's) cannot restart a node: it started no process.
inline constexpr const char* kRestartOnClusterReason =
    "this console did not start the slaves (glcave console only watches): restart the "
    "node's glcave slave where it runs; a slave started again joins the running session "
    "late by itself (docs/gl-stream.md \"Late join\")";

}  // namespace glcave::console
