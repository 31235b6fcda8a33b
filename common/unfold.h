// The unfolded CAVE picture: the walls' images laid out as the room unfolds flat, the left
// and right walls beside the front, the floor below it and a ceiling (if any) above:
//
//             [ceiling]
//     [left]  [front]  [right]
//             [floor ]
//
// Each cell is as large as the largest image given; smaller images are centred. Cells with
// no image stay dark grey, so a missing wall is visible rather than silently absent.
#pragma once

#include <map>
#include <string>

#include "common/image_io.h"

namespace glcave::cave {

// `walls` by name (front, left, right, floor, ceiling; other names are ignored and listed in
// *ignored, if given). Returns an empty image when `walls` has none of the known names.
Image unfoldCave(const std::map<std::string, Image>& walls, std::string* ignored = nullptr);

}  // namespace glcave::cave
