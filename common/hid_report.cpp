#include "common/hid_report.h"

#include <cmath>

namespace glcave::tracking {

const HidLayout& osvrHdkLayout() {
  static const HidLayout layout = [] {
    HidLayout l;
    l.name = "OSVR HDK";
    l.vendor_id = 0x1532;
    l.product_id = 0x0b00;
    l.min_length = 16;
    l.max_length = 32;
    l.version_byte = 0;
    l.version_min = 1;
    l.version_max = 3;
    l.quat_offset = 2;
    l.quat_fraction_bits = 14;
    // The four raw values are read as (x, -z, y, w) of a y-up tracker space:
    // x = raw[0], y = raw[2], z = -raw[1], w = raw[3].
    l.source[0] = 0, l.sign[0] = 1;
    l.source[1] = 2, l.sign[1] = 1;
    l.source[2] = 1, l.sign[2] = -1;
    l.source[3] = 3, l.sign[3] = 1;
    return l;
  }();
  return layout;
}

std::optional<Pose> decodeHidReport(const HidLayout& l, std::span<const uint8_t> r,
                                    std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<Pose> {
    if (error) *error = l.name + " report: " + what;
    return std::nullopt;
  };
  if (r.size() < l.min_length || r.size() > l.max_length)
    return fail(std::to_string(r.size()) + " bytes, expected " + std::to_string(l.min_length) +
                ".." + std::to_string(l.max_length));
  if (l.version_byte >= 0) {
    uint8_t v = r[static_cast<size_t>(l.version_byte)] & 0x0F;
    if (v < l.version_min || v > l.version_max)
      return fail("version " + std::to_string(v) + " not in " + std::to_string(l.version_min) +
                  ".." + std::to_string(l.version_max));
  }
  if (l.quat_offset + 8 > r.size()) return fail("quaternion past the end of the report");
  double raw[4];
  for (int k = 0; k < 4; ++k) {
    size_t at = l.quat_offset + 2 * static_cast<size_t>(k);
    auto v = static_cast<int16_t>(static_cast<uint16_t>(r[at] | (r[at + 1] << 8)));
    raw[k] = std::ldexp(double(v), -l.quat_fraction_bits);
  }
  double q[4];
  for (int k = 0; k < 4; ++k) q[k] = l.sign[k] * raw[l.source[k]];
  glm::dquat quat(q[3], q[0], q[1], q[2]);
  double len = glm::length(quat);
  if (std::abs(len - 1) > 0.01) return fail("quaternion length " + std::to_string(len));
  Pose p;
  p.orientation = glm::normalize(quat);
  return p;
}

}  // namespace glcave::tracking
