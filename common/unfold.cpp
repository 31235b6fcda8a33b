#include "common/unfold.h"

#include <algorithm>
#include <cstring>

namespace glcave::cave {

Image unfoldCave(const std::map<std::string, Image>& walls, std::string* ignored) {
  // Grid position of each wall: column, row (row 0 at the top).
  static const std::map<std::string, std::pair<int, int>> kCells = {{"ceiling", {1, 0}},
                                                                    {"left", {0, 1}},
                                                                    {"front", {1, 1}},
                                                                    {"right", {2, 1}},
                                                                    {"floor", {1, 2}}};
  int cw = 0, ch = 0;
  bool any = false, top = false;
  for (const auto& [name, img] : walls) {
    auto it = kCells.find(name);
    if (it == kCells.end()) {
      if (ignored) *ignored += (ignored->empty() ? "" : ", ") + name;
      continue;
    }
    any = true;
    top = top || name == "ceiling";
    cw = std::max(cw, img.width);
    ch = std::max(ch, img.height);
  }
  if (!any || cw == 0 || ch == 0) return {};
  int row0 = top ? 0 : 1;  // without a ceiling the empty top row is left out
  Image out;
  out.width = 3 * cw;
  out.height = (3 - row0) * ch;
  out.rgba.assign(static_cast<size_t>(out.width) * out.height * 4, 0);
  for (size_t i = 0; i < out.rgba.size(); i += 4) {
    out.rgba[i] = out.rgba[i + 1] = out.rgba[i + 2] = 40;
    out.rgba[i + 3] = 255;
  }
  for (const auto& [name, img] : walls) {
    auto it = kCells.find(name);
    if (it == kCells.end() || img.width == 0) continue;
    int x0 = it->second.first * cw + (cw - img.width) / 2;
    int y0 = (it->second.second - row0) * ch + (ch - img.height) / 2;
    for (int y = 0; y < img.height; ++y) {
      uint8_t* row = &out.rgba[(static_cast<size_t>(y0 + y) * out.width + x0) * 4];
      std::memcpy(row, &img.rgba[static_cast<size_t>(y) * img.width * 4],
                  static_cast<size_t>(img.width) * 4);
      // Opaque: walls show colour, and a frame read from a window without alpha has 0 there.
      for (int x = 0; x < img.width; ++x) row[4 * x + 3] = 255;
    }
  }
  return out;
}

}  // namespace glcave::cave
