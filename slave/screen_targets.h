// Screen-sized offscreen images on a wall of another size than the master's frame (issue 8,
// docs/cave-config.md "Offscreen passes at the wall's resolution").
//
// A program that renders a pass offscreen at its window's size (a G-buffer, a copy of the
// frame, a mirror's image) allocates textures and renderbuffers of the master's drawable (or
// viewport) size. On a wall of another resolution the slave allocates such an image at the
// size the wall gives the master's frame instead (the eye's area: the whole wall, or its half
// in side-by-side), and while a framebuffer object whose every attachment is such an image is
// bound, maps the program's viewport, scissor and copy rectangles by the image's scale, so
// the pass runs at the wall's resolution. This class is the bookkeeping (no GL): which images
// were scaled, what framebuffer objects they are attached to, and the scale of a framebuffer.
//
// An image counts as screen-sized when it is allocated without pixel data (render targets
// are), is level 0 of a 2D (or 2D multisample) texture or a renderbuffer, and has exactly the
// master's drawable size or the size of the program's viewport on its window. Mipmap levels of
// a scaled texture at the master's level size follow its scale. A framebuffer object with any
// attachment that is not a scaled image (a shadow map's layer, an image of another size, one
// of another scale) keeps the program's numbers: a depth renderbuffer allocated larger than
// its colour texture only has an unused margin, exactly as when the master draws into it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>

#include "common/stereo.h"

namespace glcave::slave {

class ScreenTargets {
 public:
  enum class Kind : uint8_t { kTexture, kRenderbuffer };
  // The master's size of a scaled image and the size it was allocated at on the wall.
  struct Scale {
    int master_w = 0, master_h = 0, wall_w = 0, wall_h = 0;
    friend bool operator==(const Scale&, const Scale&) = default;
  };
  // What the allocation call said, for putting a texture back at the master's size.
  struct Format {
    uint32_t internal = 0, format = 0, type = 0;
    bool immutable = false;  // glTexStorage*: cannot be re-specified
  };

  // An allocation of level `level` of image (kind, name), w x h, with pixel data or not
  // (`no_data`). `screen_w` x `screen_h` (0: none) is the master's drawable size, `view_w` x
  // `view_h` (0: none) its viewport on the window; `area_w` x `area_h` the size the wall gives
  // the drawable (mapViewport of it). Returns the size to allocate (w x h when it is not
  // screen-sized) and records or forgets the image.
  struct Request {
    Kind kind = Kind::kTexture;
    uint32_t name = 0;
    int level = 0;
    int w = 0, h = 0;
    bool no_data = true;
    Format format;
  };
  struct Sizes {
    int screen_w = 0, screen_h = 0;  // the master's drawable
    int view_w = 0, view_h = 0;      // the program's viewport on its window (0: not set)
    int area_w = 0, area_h = 0;      // the drawable on the wall
  };
  std::pair<int, int> allocate(const Request& r, const Sizes& s);

  void forget(Kind kind, uint32_t name);
  std::optional<Scale> scaleOf(Kind kind, uint32_t name) const;
  std::optional<Format> formatOf(uint32_t texture) const;

  // Framebuffer attachments (name 0: detached), and a framebuffer's deletion.
  void attach(uint32_t fbo, uint32_t attachment, Kind kind, uint32_t name);
  void forgetFramebuffer(uint32_t fbo);
  // The scale of framebuffer object `fbo` (0, the window, has none): its attachments' when
  // every one is a scaled image and they agree, else nullopt (the program's numbers).
  std::optional<Scale> framebufferScale(uint32_t fbo) const;
  bool empty() const { return images_.empty(); }

  // A rectangle in the master's numbers on an image of scale `s`, on the wall's image.
  static cave::Rect map(const cave::Rect& r, const Scale& s);

  // A late join (or a restart) replays the master's state journal, which defines each render
  // target as the program did (without pixels, so a screen-sized one is scaled as on every
  // wall) and then uploads the master's read-back of its pixels into every level at the
  // master's size (docs/gl-stream.md "Render targets"). Between beginRestore and endRestore,
  // restoreUpload says whether an upload is such a read-back, to be resampled onto the wall's
  // image (keeping the image scaled): a whole-level upload (x = y = 0, the master's size of
  // the level) into a scaled 2D texture. A mutable texture's second whole-level upload of one
  // level in the same journal means the first was the program's own data (the read-back is
  // appended after all the program's records): nullopt, and the caller puts the texture back
  // at the master's size as on the walls that saw the upload live. An immutable one cannot be
  // put back and has every such upload resampled. Returns the level's scale (master and wall
  // size of that level) when the upload is to be resampled.
  void beginRestore();
  void endRestore();
  bool restoring() const { return restoring_; }
  std::optional<Scale> restoreUpload(uint32_t texture, int level, int x, int y, int w, int h);

  uint64_t imagesScaled() const { return images_scaled_; }

 private:
  struct Image {
    Scale scale;
    Format format;
  };
  void forgetRestored(uint32_t texture);
  static uint64_t key(Kind kind, uint32_t name) {
    return (uint64_t(kind == Kind::kRenderbuffer) << 32) | name;
  }
  std::unordered_map<uint64_t, Image> images_;
  // fbo -> attachment point -> image key
  std::unordered_map<uint32_t, std::map<uint32_t, uint64_t>> attachments_;
  uint64_t images_scaled_ = 0;
  bool restoring_ = false;
  std::set<std::pair<uint32_t, int>> restored_;  // (texture, level) resampled in this journal
};

}  // namespace glcave::slave
