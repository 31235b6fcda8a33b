// Decoding HID tracker reports by a documented layout: report id, length, where the
// quaternion (and optional position) sits, its fixed-point format, and how the device's axes
// map onto tracker space. Byte 0 of a report read with hidapi is the report id when the
// device numbers its reports; layouts give offsets within the bytes as read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "common/tracking.h"

namespace glcave::tracking {

struct HidLayout {
  std::string name;
  uint16_t vendor_id = 0, product_id = 0;
  size_t min_length = 0, max_length = 0;  // accepted report lengths
  int version_byte = -1;                  // offset of a version nibble to check, or -1
  uint8_t version_min = 0, version_max = 0xF;
  size_t quat_offset = 0;       // four little-endian int16 components
  int quat_fraction_bits = 14;  // Q1.14 fixed point
  // Tracker-space quaternion component k = sign[k] * raw[source[k]], k in x, y, z, w order.
  int source[4] = {0, 1, 2, 3};
  int sign[4] = {1, 1, 1, 1};
};

// The OSVR HDK head tracker (vendor 0x1532, product 0x0b00): 16- or 32-byte reports, byte 0
// version (low nibble, 1..3) and status, byte 1 sequence, bytes 2..9 the orientation as four
// int16 Q1.14 (device i, j, k, w), then (v2+) angular velocity; mapped into a y-up tracker
// space as (x, -z, y, w) of the raw components, as public drivers do.
const HidLayout& osvrHdkLayout();

// Decodes one report; nullopt with *error saying why (length, version, not a unit quaternion).
std::optional<Pose> decodeHidReport(const HidLayout& layout, std::span<const uint8_t> report,
                                    std::string* error);

}  // namespace glcave::tracking
