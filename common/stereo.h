// Mono to stereo on a wall (CAVE issue, "Stereo"): where each eye is, which part of the wall's
// image it gets, and how the program's viewports map onto it.
#pragma once

#include <array>

#include "common/cave_config.h"
#include "common/tracking.h"

namespace glcave::cave {

enum class Eye { kCentre, kLeft, kRight };

// The eyes sit on the head's right axis (+x of the head frame), half the separation each way.
glm::dvec3 eyePosition(const tracking::Pose& head, Eye eye, double separation);

// Which eyes a wall renders for a stereo mode, in order (mono: the centre only).
std::vector<Eye> eyesFor(Stereo mode);

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;  // GL convention: origin at the lower left
  friend bool operator==(const Rect&, const Rect&) = default;
};

// The part of the wall's framebuffer an eye's pass draws into: the whole wall, or its half
// for side-by-side (left eye left) and top-bottom (left eye top).
Rect eyeArea(Stereo mode, Eye eye, int wall_width, int wall_height);

// A viewport or scissor the program set on its default framebuffer, in its window of
// master_width x master_height, mapped proportionally into the eye's area of the wall.
// Edges are rounded so that abutting program rectangles stay abutting on the wall.
Rect mapViewport(const Rect& app, int master_width, int master_height, const Rect& area);

// Anaglyph (red-cyan): the colour channels an eye's pass may write (glColorMask).
std::array<bool, 4> anaglyphMask(Eye eye);

}  // namespace glcave::cave
