// `glcave run` (a local CAVE: one slave per wall of a config, the program under the shim) and
// `glcave unfold` (the unfolded CAVE picture from wall images).
#pragma once

#include <string>

namespace glcave::tools {

int cmdRun(int argc, char** argv, const std::string& shim, const std::string& self_dir);
int cmdUnfold(int argc, char** argv);

}  // namespace glcave::tools
