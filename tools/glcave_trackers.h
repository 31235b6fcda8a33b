// `glcave trackers`: HID tracking devices (hidapi, hidraw back end).
#pragma once

namespace glcave::tools {

// --list: every HID device, with the known profile (common/hid_report.h) where one matches.
// --decode PROFILE FILE: decodes recorded reports (one report per line, hex bytes) to poses.
int cmdTrackers(int argc, char** argv);

}  // namespace glcave::tools
