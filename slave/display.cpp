// Display::create: the back-end factory.
#include "slave/display.h"

#include "slave/display_gl.h"

namespace glcave::slave {

std::unique_ptr<Display> Display::create(const DisplayConfig& config, std::string* error) {
  if (config.width <= 0 || config.height <= 0) {
    *error = "display: bad initial size " + std::to_string(config.width) + "x" +
             std::to_string(config.height);
    return nullptr;
  }
  if (config.backend == "egl") return detail::createEglDisplay(config, error);
  if (config.backend == "osmesa") return detail::createOsmesaDisplay(config, error);
#if GLCAVE_HAVE_GLFW
  if (config.backend == "glfw") return detail::createGlfwDisplay(config, error);
  *error = "display: unknown back end '" + config.backend + "' (known: egl, osmesa, glfw)";
#else
  if (config.backend == "glfw") {
    *error = "display: this build has no GLFW window back end (libglfw3-dev was missing)";
    return nullptr;
  }
  *error = "display: unknown back end '" + config.backend + "' (known: egl, osmesa)";
#endif
  return nullptr;
}

}  // namespace glcave::slave
