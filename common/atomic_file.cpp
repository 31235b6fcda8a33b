#include "common/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace glcave {

bool writeFileAtomically(const std::string& path, std::string_view bytes, std::string* error) {
  std::string tmp = path + ".part" + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    *error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int write_errno = errno;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    *error = path + ": cannot write (" + std::strerror(write_errno ? write_errno : errno) + ")";
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot replace (" + std::strerror(errno) + ")";
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace glcave
