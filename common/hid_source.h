// A live HID head tracker (CAVE issue, "Tracking"): a thread reads the device's reports,
// decodes each by its layout (hid_report.h), and the source's pose is the latest good
// orientation at a fixed position (the layouts here report orientation only; the position
// is the config's tracker.position). Devices are read through hidapi's hidraw back end,
// loaded with dlopen when a source is opened, so nothing links it.
//
// Specs (GLCAVE_HEAD_HID, glcave-host --tracker hid:SPEC, the config's tracker.source "hid"
// with "profile" and "device"): PROFILE, the first device with the profile's vendor and
// product ids, or PROFILE:/dev/hidrawN. Profiles: osvr-hdk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "common/hid_report.h"
#include "common/tracking.h"

namespace glcave::tracking {

struct HidSpec {
  std::string profile;  // osvr-hdk
  std::string device;   // a hidraw path, or "" for the first device of the profile
};
// Nullopt with one line in *error for an unknown profile or an empty spec.
std::optional<HidSpec> parseHidSpec(std::string_view text, std::string* error);
// The layout of a known profile, or nullptr.
const HidLayout* hidProfile(std::string_view name);

// Reads one report into buf: its length (> 0), 0 when none came within timeout_ms, < 0 when
// the device is gone.
using ReportReader = std::function<int(uint8_t* buf, size_t size, int timeout_ms)>;

// The pose source over any report reader (the device, or recorded reports in tests): a
// thread reads and decodes; `at` returns the latest good orientation at `position` (the rest
// orientation until one came). describe() counts good and bad reports and says when the
// device went away (the last pose is held).
std::unique_ptr<PoseSource> hidReportSource(const HidLayout& layout, ReportReader read,
                                            glm::dvec3 position, std::string name);

// Opens the device of `spec` with hidapi. Nullptr with one line in *error: hidapi not
// installed, no device of the profile, a path that cannot be opened.
std::unique_ptr<PoseSource> openHidSource(const HidSpec& spec, glm::dvec3 position,
                                          std::string* error);

}  // namespace glcave::tracking
