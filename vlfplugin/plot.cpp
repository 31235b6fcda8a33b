#include "vlfplugin/plot.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/image_io.h"

namespace glcave::vlf {
namespace {

// 3x5 glyphs, rows top to bottom, 3 bits each (MSB left).
const std::map<char, std::array<int, 5>>& font() {
  static const std::map<char, std::array<int, 5>> f = {
      {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}},
      {'3', {7, 1, 7, 1, 7}}, {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}},
      {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}}, {'8', {7, 5, 7, 5, 7}},
      {'9', {7, 5, 7, 1, 7}}, {'-', {0, 0, 7, 0, 0}}, {'.', {0, 0, 0, 0, 2}},
      {'(', {1, 2, 2, 2, 1}}, {')', {4, 2, 2, 2, 4}}, {' ', {0, 0, 0, 0, 0}},
      {'A', {2, 5, 7, 5, 5}}, {'B', {6, 5, 6, 5, 6}}, {'C', {7, 4, 4, 4, 7}},
      {'D', {6, 5, 5, 5, 6}}, {'E', {7, 4, 6, 4, 7}}, {'F', {7, 4, 6, 4, 4}},
      {'G', {7, 4, 5, 5, 7}}, {'H', {5, 5, 7, 5, 5}}, {'I', {7, 2, 2, 2, 7}},
      {'K', {5, 5, 6, 5, 5}}, {'L', {4, 4, 4, 4, 7}}, {'M', {5, 7, 7, 5, 5}},
      {'N', {6, 5, 5, 5, 5}}, {'O', {7, 5, 5, 5, 7}}, {'P', {7, 5, 7, 4, 4}},
      {'R', {6, 5, 6, 5, 5}}, {'S', {7, 4, 7, 1, 7}}, {'T', {7, 2, 2, 2, 2}},
      {'U', {5, 5, 5, 5, 7}}, {'V', {5, 5, 5, 5, 2}}, {'W', {5, 5, 7, 7, 5}},
      {'X', {5, 5, 2, 5, 5}}, {'Y', {5, 5, 2, 2, 2}}, {'Z', {7, 1, 2, 4, 7}},
      {'E', {7, 4, 6, 4, 7}}};
  return f;
}

struct Canvas {
  Image im;
  Canvas(int w, int h) {
    im.width = w;
    im.height = h;
    im.rgba.assign(size_t(w) * size_t(h) * 4, 255);
  }
  void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
    uint8_t* p = im.rgba.data() + (size_t(y) * size_t(im.width) + size_t(x)) * 4;
    p[0] = r, p[1] = g, p[2] = b, p[3] = 255;
  }
  void text(int x, int y, const std::string& s, int scale = 2) {
    for (char ch : s) {
      auto it = font().find(char(std::toupper(static_cast<unsigned char>(ch))));
      if (it != font().end())
        for (int r = 0; r < 5; ++r)
          for (int c = 0; c < 3; ++c)
            if (it->second[r] & (4 >> c))
              for (int dy = 0; dy < scale; ++dy)
                for (int dx = 0; dx < scale; ++dx)
                  set(x + c * scale + dx, y + r * scale + dy, 0, 0, 0);
      x += 4 * scale;
    }
  }
  void line(int x0, int y0, int x1, int y1, uint8_t v) {
    const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0)) + 1;
    for (int i = 0; i <= n; ++i) set(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, v, v, v);
  }
};

}  // namespace

bool writeLogLogPlot(const std::string& path, const std::vector<PlotSeries>& panels,
                     std::string* error) {
  const int pw = 420, ph = 340, margin = 60;
  Canvas cv(pw * int(std::max<size_t>(1, panels.size())), ph);
  for (size_t k = 0; k < panels.size(); ++k) {
    const auto& pts = panels[k].points;
    const int ox = int(k) * pw;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& p : pts) {
      if (!(p.x > 0 && p.y > 0)) continue;
      x0 = std::min(x0, std::log10(p.x)), x1 = std::max(x1, std::log10(p.x));
      y0 = std::min(y0, std::log10(p.y)), y1 = std::max(y1, std::log10(p.y));
    }
    if (x0 > x1) x0 = -1, x1 = 1, y0 = -1, y1 = 1;
    x0 = std::floor(x0), x1 = std::max(std::ceil(x1), x0 + 1);
    y0 = std::floor(y0), y1 = std::max(std::ceil(y1), y0 + 1);
    const int left = ox + margin, right = ox + pw - 20, top = 40, bottom = ph - margin;
    auto X = [&](double lx) { return left + int((lx - x0) / (x1 - x0) * (right - left)); };
    auto Y = [&](double ly) { return bottom - int((ly - y0) / (y1 - y0) * (bottom - top)); };
    for (double d = x0; d <= x1 + 1e-9; d += 1) {
      cv.line(X(d), top, X(d), bottom, 200);
      char s[16];
      std::snprintf(s, sizeof s, "1E%d", int(d));
      cv.text(X(d) - 12, bottom + 8, s);
    }
    for (double d = y0; d <= y1 + 1e-9; d += 1) {
      cv.line(left, Y(d), right, Y(d), 200);
      char s[16];
      std::snprintf(s, sizeof s, "1E%d", int(d));
      cv.text(ox + 8, Y(d) - 5, s);
    }
    cv.line(left, bottom, right, bottom, 0);
    cv.line(left, top, left, bottom, 0);
    cv.text(left, 12, panels[k].title);
    for (const auto& p : pts) {
      if (!(p.x > 0 && p.y > 0)) continue;
      const int x = X(std::log10(p.x)), y = Y(std::log10(p.y));
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx)
          p.alternate ? cv.set(x + dx, y + dy, 30, 60, 220) : cv.set(x + dx, y + dy, 200, 30, 30);
    }
  }
  return writePng(path, cv.im, error);
}

}  // namespace glcave::vlf
