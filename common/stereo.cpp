#include "common/stereo.h"

#include <cmath>

namespace glcave::cave {

glm::dvec3 eyePosition(const tracking::Pose& head, Eye eye, double separation) {
  if (eye == Eye::kCentre) return head.position;
  glm::dvec3 right = head.orientation * glm::dvec3(1, 0, 0);
  double half = separation / 2;
  return head.position + right * (eye == Eye::kLeft ? -half : half);
}

std::vector<Eye> eyesFor(Stereo mode) {
  if (mode == Stereo::kMono) return {Eye::kCentre};
  return {Eye::kLeft, Eye::kRight};
}

Rect eyeArea(Stereo mode, Eye eye, int w, int h) {
  switch (mode) {
    case Stereo::kSideBySide: {
      int half = w / 2;
      return eye == Eye::kRight ? Rect{half, 0, w - half, h} : Rect{0, 0, half, h};
    }
    case Stereo::kTopBottom: {
      int half = h / 2;  // GL's y is up: the top half starts at h - half
      return eye == Eye::kRight ? Rect{0, 0, w, h - half} : Rect{0, h - half, w, half};
    }
    default:
      return Rect{0, 0, w, h};
  }
}

Rect mapViewport(const Rect& app, int mw, int mh, const Rect& area) {
  if (mw <= 0 || mh <= 0) return area;
  auto mapX = [&](long long x) {
    return area.x + static_cast<int>(std::llround(double(x) * area.width / mw));
  };
  auto mapY = [&](long long y) {
    return area.y + static_cast<int>(std::llround(double(y) * area.height / mh));
  };
  // Map both edges, then take the difference: neighbours share their mapped edge.
  int x0 = mapX(app.x), x1 = mapX(static_cast<long long>(app.x) + app.width);
  int y0 = mapY(app.y), y1 = mapY(static_cast<long long>(app.y) + app.height);
  return Rect{x0, y0, x1 - x0, y1 - y0};
}

std::array<bool, 4> anaglyphMask(Eye eye) {
  if (eye == Eye::kLeft) return {true, false, false, true};  // red
  if (eye == Eye::kRight) return {false, true, true, true};  // cyan
  return {true, true, true, true};
}

}  // namespace glcave::cave
