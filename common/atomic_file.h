// Files replaced whole: written beside (PATH.part<pid>) and renamed over PATH, so a reader,
// or a process killed mid-write, never sees a half-written file under its name.
#pragma once

#include <string>
#include <string_view>

namespace glcave {

// False with one line in *error naming the file ("cannot write", "cannot replace").
bool writeFileAtomically(const std::string& path, std::string_view bytes, std::string* error);

}  // namespace glcave
