#include "slave/display_gl.h"

#include <cstdio>
#include <cstring>

namespace glcave::slave::detail {

bool GlFunctions::load(const std::function<void*(const char*)>& get, std::string* missing) {
#define GLCAVE_DISPLAY_GL(fn)                       \
  fn = reinterpret_cast<decltype(&::fn)>(get(#fn)); \
  if (!fn) {                                        \
    *missing = #fn;                                 \
    return false;                                   \
  }
#include "slave/display_gl_list.h"
#undef GLCAVE_DISPLAY_GL
  return true;
}

GlVersion currentGlVersion(const GlFunctions& gl) {
  GlVersion v;
  const char* s = reinterpret_cast<const char*>(gl.glGetString(GL_VERSION));
  if (!s) return v;
  const char* es_prefix = "OpenGL ES ";
  if (std::strncmp(s, es_prefix, std::strlen(es_prefix)) == 0) {
    v.es = true;
    s += std::strlen(es_prefix);
  }
  if (std::sscanf(s, "%d.%d", &v.major, &v.minor) != 2) v.major = v.minor = 0;
  return v;
}

namespace {

GLint getInt(const GlFunctions& gl, GLenum name) {
  GLint v = 0;
  gl.glGetIntegerv(name, &v);
  return v;
}

}  // namespace

Image readFramebuffer0(const GlFunctions& gl, const GlVersion& v, unsigned framebuffer, int width,
                       int height, unsigned buffer) {
  Image image;
  if (width <= 0 || height <= 0) return image;
  // Which state this context has, so that no query raises an error the program could see.
  const bool desktop = !v.es;
  const bool split_bindings = v.atLeast(3, 0);            // GL 3.0, ES 3.0: READ/DRAW targets
  const bool has_fbo = desktop ? v.atLeast(3, 0) : true;  // ES 2.0 has framebuffer objects
  const bool has_read_buffer = desktop || v.atLeast(3, 0);
  const bool has_pack_layout = desktop || v.atLeast(3, 0);  // row length, skips
  const bool has_pack_buffer = desktop ? v.atLeast(2, 1) : v.atLeast(3, 0);

  gl.glFinish();
  const GLenum read_target = split_bindings ? GL_READ_FRAMEBUFFER : GL_FRAMEBUFFER;
  GLint saved_read_fb = 0, saved_draw_fb = 0;
  if (split_bindings) {
    saved_read_fb = getInt(gl, GL_READ_FRAMEBUFFER_BINDING);
    saved_draw_fb = getInt(gl, GL_DRAW_FRAMEBUFFER_BINDING);
  } else if (has_fbo) {
    saved_read_fb = saved_draw_fb = getInt(gl, GL_FRAMEBUFFER_BINDING);
  }
  const GLint saved_alignment = getInt(gl, GL_PACK_ALIGNMENT);
  GLint saved_row_length = 0, saved_skip_pixels = 0, saved_skip_rows = 0, saved_pack_buffer = 0;
  if (has_pack_layout) {
    saved_row_length = getInt(gl, GL_PACK_ROW_LENGTH);
    saved_skip_pixels = getInt(gl, GL_PACK_SKIP_PIXELS);
    saved_skip_rows = getInt(gl, GL_PACK_SKIP_ROWS);
  }
  if (has_pack_buffer) saved_pack_buffer = getInt(gl, GL_PIXEL_PACK_BUFFER_BINDING);

  // The buffer to read: colour attachment 0 of the stand-in FBO; on a real framebuffer 0,
  // the buffer the program draws into there (GL_BACK on a double-buffered pbuffer, GL_FRONT
  // on OSMesa's single-buffered one, or whatever glDrawBuffer chose).
  GLenum read_buffer = GL_COLOR_ATTACHMENT0;
  if (buffer != 0) {
    read_buffer = buffer;  // the caller's (an eye of a quad-buffer framebuffer 0)
  } else if (framebuffer == 0 && desktop) {
    if (has_fbo) gl.glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    read_buffer = GLenum(getInt(gl, GL_DRAW_BUFFER));
    if (read_buffer == GL_NONE || read_buffer == GL_FRONT_AND_BACK)
      read_buffer = getInt(gl, GL_DOUBLEBUFFER) ? GL_BACK : GL_FRONT;
    if (has_fbo) gl.glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(saved_draw_fb));
  } else if (framebuffer == 0) {
    read_buffer = GL_BACK;  // an ES window-system framebuffer reads GL_BACK
  }

  if (has_fbo) gl.glBindFramebuffer(read_target, framebuffer);
  GLint saved_read_buffer = 0;
  if (has_read_buffer) {
    saved_read_buffer = getInt(gl, GL_READ_BUFFER);
    gl.glReadBuffer(read_buffer);
  }
  gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
  if (has_pack_layout) {
    gl.glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    gl.glPixelStorei(GL_PACK_SKIP_PIXELS, 0);
    gl.glPixelStorei(GL_PACK_SKIP_ROWS, 0);
  }
  if (has_pack_buffer) gl.glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);

  const size_t row = size_t(width) * 4;
  std::vector<uint8_t> bottom_up(row * size_t(height));
  gl.glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());

  // Restore, innermost first: the read buffer belongs to the framebuffer bound for reading.
  if (has_read_buffer) gl.glReadBuffer(GLenum(saved_read_buffer));
  if (split_bindings) {
    gl.glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(saved_read_fb));
  } else if (has_fbo) {
    gl.glBindFramebuffer(GL_FRAMEBUFFER, GLuint(saved_read_fb));
  }
  gl.glPixelStorei(GL_PACK_ALIGNMENT, saved_alignment);
  if (has_pack_layout) {
    gl.glPixelStorei(GL_PACK_ROW_LENGTH, saved_row_length);
    gl.glPixelStorei(GL_PACK_SKIP_PIXELS, saved_skip_pixels);
    gl.glPixelStorei(GL_PACK_SKIP_ROWS, saved_skip_rows);
  }
  if (has_pack_buffer) gl.glBindBuffer(GL_PIXEL_PACK_BUFFER, GLuint(saved_pack_buffer));

  image.width = width;
  image.height = height;
  image.rgba.resize(bottom_up.size());
  for (int y = 0; y < height; ++y)
    std::memcpy(image.rgba.data() + size_t(y) * row,
                bottom_up.data() + size_t(height - 1 - y) * row, row);
  return image;
}

}  // namespace glcave::slave::detail
