// glcave-host --window: a GLFW window of the host's own, with its GL context current through
// GLFW (glfwMakeContextCurrent), so the host can take the window's keyboard and mouse
// callbacks. It implements the slave's Display interface (one context), the way the host's
// headless frames come from the slave's EGL back end.
#pragma once

#include <memory>
#include <string>

#include "slave/display.h"

struct GLFWwindow;

namespace glcave::host {

// Nullptr with one line in *error ("glfw: ...") when GLFW or the window cannot start.
std::unique_ptr<slave::Display> createHostWindow(int width, int height, const std::string& title,
                                                 GLFWwindow** window, std::string* error);

}  // namespace glcave::host
