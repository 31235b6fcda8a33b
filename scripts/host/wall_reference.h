// glcave-host --wall-view CONFIG:WALL:EYE: the host draws what one eye of one CAVE wall sees,
// directly, with no shim and no slave: the reference a streamed wall is compared with
// (tests/e2e/library_walls_ref.sh). The wall's clip matrix comes from the slave's own
// functions (common/kooima's projectionFor, common/stereo's eyePosition, slave/matrix_tracker's
// trackerFromAppEye), for the config's fixed head; the program's camera view then maps the
// world into the program's eye space, where world.origin places it in the CAVE
// (docs/cave-config.md), so a draw's clip-from-world is wallClip · view.
#pragma once

#include <array>
#include <optional>
#include <string>

namespace glcave::host {

// Clip from the program's eye space for `spec` = "CONFIG:WALL:EYE" (EYE left, right or
// centre), column-major. nullopt with one line in *error: a bad spec, an unreadable or invalid
// config, no such wall, a head-mounted wall, a tracker that is not "fixed" (the reference
// needs one head pose), an eye in the wall's plane or behind it.
std::optional<std::array<float, 16>> wallClipFromSpec(const std::string& spec, std::string* error);

// The entry point plugins get from the host's gl_get_proc_address("glcaveHostWallClip"):
// fills clipFromAppEye[16] and returns 1 while --wall-view is set, else returns 0.
extern "C" int glcaveHostWallClip(float* clipFromAppEye);
void setHostWallClip(const std::array<float, 16>& clip);

}  // namespace glcave::host
