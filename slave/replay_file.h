// Replays a .glcs recording (netdriver/glcs_file.h) into a Display: FrameReader reassembles
// the NOGLP frames, the Replayer executes them, contexts and the drawable size follow the
// special records. Frames can be dumped as raw RGBA (the master dump's format,
// docs/gl-stream.md "Frame dumps").
#pragma once

#include <cstdint>
#include <string>

#include "slave/display.h"
#include "slave/replayer.h"

namespace glcave::replay {

struct FileReplayOptions {
  std::string dump_dir;     // empty: no dumps; else DIR/slave_NNNNNN.rgba per frame
  uint64_t max_frames = 0;  // 0: all
};

struct FileReplayReport {
  uint64_t frames = 0;
  uint64_t frames_failed = 0;
  uint64_t commands = 0;
  std::string first_error;
};

// Writes `image` as DIR/PREFIX_NNNNNN.rgba ("RGBA", u32 width, u32 height, rows top first).
bool writeRawRgba(const std::string& path, const slave::Image& image, std::string* error);

// False with a one-line *error when the file cannot be read at all; frames that fail to
// replay are counted in the report (the first error is kept) and replay goes on.
bool replayGlcsFile(const std::string& path, slave::Display& display,
                    const FileReplayOptions& options, FileReplayReport* report, std::string* error);

}  // namespace glcave::replay
