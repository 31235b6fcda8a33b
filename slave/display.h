// Display back ends of the replaying slave, behind one interface (DESIGN principle 6): a
// headless EGL back end (Mesa llvmpipe, the default; needs no display), OSMesa, and later a
// GLFW window. The replayer renders into the display's default framebuffer (what a program
// calls framebuffer 0), sized like the master's drawable, and reads frames back for dumps.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace glcave::slave {

struct DisplayConfig {
  std::string backend = "egl";  // "egl" (headless) or "osmesa"
  int width = 640;              // initial drawable size; resize() follows the master's
  int height = 480;
  // Desktop GL compatibility profile by default (fixed-function programs need it); a GLES
  // context when gles_version > 0 (2 or 3), for EGL/GLES programs such as es2gears.
  int gles_version = 0;
};

// An RGBA8 image, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;
};

class Display {
 public:
  virtual ~Display() = default;
  // Creates a back end and makes its first context current on the calling thread. Returns
  // nullptr with a one-line *error naming the back end and what failed.
  static std::unique_ptr<Display> create(const DisplayConfig& config, std::string* error);

  virtual const char* name() const = 0;
  // The GL entry point `proc` of this display's GL (eglGetProcAddress/OSMesaGetProcAddress),
  // or nullptr.
  virtual void* getProcAddress(const char* proc) = 0;

  // Contexts: 0 is the one created with the display. createContext(share) makes another one
  // sharing objects with context `share` (as the master's program did); returns its id or -1.
  virtual int createContext(int share) = 0;
  virtual bool makeCurrent(int context) = 0;
  virtual void destroyContext(int context) = 0;

  // Sets the drawable size (the master's window size); contents are undefined afterwards.
  virtual bool resize(int width, int height) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Reads the current default framebuffer (what the program drew) as RGBA8, top row first.
  virtual Image readFrame() = 0;
  // Ends the frame (eglSwapBuffers or glFinish).
  virtual void swap() = 0;
};

}  // namespace glcave::slave
