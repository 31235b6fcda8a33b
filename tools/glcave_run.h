// `glcave run` (a local CAVE: one slave per wall of a config, the program under the shim),
// `glcave slave` (one wall on a CAVE node) and `glcave unfold` (the unfolded CAVE picture).
#pragma once

#include <string>

namespace glcave::tools {

int cmdRun(int argc, char** argv, const std::string& shim, const std::string& self_dir);
int cmdUnfold(int argc, char** argv);
// `glcave slave ...` on a CAVE node: runs glcave-slave with the wall's name as its node name.
int cmdSlave(int argc, char** argv, const std::string& self_dir);

}  // namespace glcave::tools
