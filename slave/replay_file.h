// Replays a NOGLP GL stream into a Display: from a .glcs recording (netdriver/glcs_file.h)
// or message by message from the network (glcave-slave). FrameReader reassembles the NOGLP
// frames, the Replayer executes them, contexts and the drawable size follow the special
// records. Frames can be dumped as DIR/frame_NNNNNN.png, numbered as the master's dump
// (GLCAVE_DUMP_MASTER, docs/gl-stream.md "Frame dumps"); a quad-buffer wall drawing both
// eyes dumps DIR/left/frame_NNNNNN.png and DIR/right/frame_NNNNNN.png.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "netdriver/journal.h"
#include "protocol/noglp.h"
#include "slave/display.h"
#include "slave/eye_passes.h"
#include "slave/replayer.h"
#include "slave/wall_view.h"

namespace glcave::replay {

struct FileReplayOptions {
  std::string dump_dir;     // empty: no dumps; else DIR/frame_NNNNNN.png per frame
  uint64_t dump_every = 1;  // only frames whose number is a multiple of this
  uint64_t max_frames = 0;  // 0: all
  // Time every eye pass to glFinish (a pipeline stall per pass: for measurements) into
  // FileReplayReport::pass_ms.
  bool pass_times = false;
  // A CAVE wall's view (projection, viewports) instead of the program's own window.
  std::optional<slave::WallViewConfig> wall;
  // The head pose every frame is drawn for, instead of the one in its FrameBegin.
  std::optional<tracking::Pose> head;
  // Called after a frame is replayed (and dumped), just before the swap: the swap barrier.
  std::function<void(uint64_t frame)> before_swap;
  // Called when the display's swap() has returned (the swap log's last column).
  std::function<void(uint64_t frame)> after_swap;
  // Called after a frame is replayed, before its dump and swap, with its FrameBegin; `read`
  // reads the frame back (a pipeline stall: call it only when the image is needed).
  std::function<void(const noglp::FrameBegin& begin, const std::function<Image()>& read)>
      after_frame;
  // Start replaying at this frame (0: from the first). The frames before it only feed a
  // state journal (netdriver/journal.h), whose snapshot is replayed just before it: what a
  // slave that joins late does with the master's journal.
  uint64_t from_frame = 0;
};

struct FileReplayReport {
  uint64_t frames = 0;
  uint64_t frames_failed = 0;
  uint64_t commands = 0;
  uint64_t raw_bytes = 0;      // command bytes of the replayed frames (after decompression)
  uint64_t frames_hidden = 0;  // wall views: eye passes that saw nothing (in or behind the wall)
  // Wall views: screen-sized offscreen images allocated at the wall's size
  // (slave/screen_targets.h).
  uint64_t offscreen_scaled = 0;
  // Levels of them the master's journal brought pixels for, resampled to the wall's size.
  uint64_t offscreen_restored = 0;
  uint64_t eye_passes = 0;       // replays of a frame's commands (two per frame in stereo)
  uint64_t stereo_switches = 0;  // the operator's stereo switch changed what the wall draws
  // Stereo in one slave (slave/eye_passes.h): later-pass creations answered with the first
  // pass's names, deletions held back to the frame's end, creations the log could not answer.
  uint64_t names_reused = 0, deletions_deferred = 0, name_log_misses = 0;
  // Quad-buffer stereo in one slave (a quad-buffer wall on a display with left and right
  // buffers, slave/eye_passes.h EyeBuffers): whether the wall drew both eyes so, and the
  // program's buffer calls on framebuffer 0 sent to the eye's buffer or dropped.
  bool quad_buffer = false;
  uint64_t eye_buffers_mapped = 0, eye_buffers_dropped = 0;
  // Journal snapshots replayed (from_frame, or a late join) and their bytes.
  uint64_t states_applied = 0, state_bytes = 0;
  // With FileReplayOptions::pass_times: each eye pass's replay to glFinish, milliseconds, in
  // order (at most kMaxPassTimes are kept).
  std::vector<float> pass_ms;
  static constexpr size_t kMaxPassTimes = size_t{1} << 20;
  std::string first_error;
};

// Median and largest of `ms` (0, 0 when empty).
std::pair<double, double> medianAndMax(std::vector<float> ms);

// The path of frame `frame`'s dump in `dir`: DIR/frame_NNNNNN.png (the master's numbering).
std::string dumpPath(const std::string& dir, uint64_t frame);

// Replays NOGLP messages fed one at a time (Hello, FrameBegin, CmdBatch*, FrameEnd, Bye).
// Frames that fail to replay are counted (the first error is kept) and replay goes on.
class StreamReplay {
 public:
  StreamReplay(slave::Display& display, const FileReplayOptions& options);
  StreamReplay(const StreamReplay&) = delete;
  StreamReplay& operator=(const StreamReplay&) = delete;

  // Feeds one message. False with a one-line *error on a NOGLP violation (the frame in
  // progress is discarded; later frames replay).
  bool feed(std::span<const uint8_t> message, std::string* error);
  // max_frames reached, or the master said Bye.
  bool done() const { return stop_ || bye_; }
  bool byeSeen() const { return bye_; }
  // Replays state records once (a journal snapshot taken at the end of frame `frame`): no
  // swap, no dump; the next frame replayed draws on that state. False with *error when a
  // record is malformed (what came before it stays applied). `read_back`: the records end
  // with the master's read-back of its render targets (a late join's journal from the
  // master, docs/gl-stream.md "Render targets"): a wall then resamples those of screen-sized
  // images onto its own (WallView::restoring).
  bool applyState(std::span<const uint8_t> records, uint64_t frame, std::string* error,
                  bool read_back = false);
  FileReplayReport report() const;

 private:
  void onFrame(noglp::FrameReader::Frame&& f);
  // (Re)creates the replayer (and the wall view) on display_.
  void build();
  // Before the first frame: when the stream's first ContextCreate asks for GLES and display_
  // is desktop GL, replaces display_ with a GLES display of the same size (own_display_).
  void matchContextApi(std::span<const uint8_t> commands);

  slave::Display* display_;  // the caller's, or own_display_
  std::unique_ptr<slave::Display> own_display_;
  bool api_checked_ = false;
  FileReplayOptions options_;
  std::map<uint32_t, int> contexts_;  // master context ids -> display contexts
  std::unique_ptr<slave::WallView> wall_;
  std::unique_ptr<slave::EyePassNames> pass_names_;  // stereo walls: one replay per eye
  // A quad-buffer wall on a display with left and right buffers: both eyes in this process.
  std::unique_ptr<slave::EyeBuffers> eye_buffers_;
  bool quad_ = false;
  std::vector<cave::Eye> passEyes() const;   // the eyes a frame is replayed for
  int pass_ = 0;                             // of the frame being replayed
  uint32_t current_ctx_ = 0;                 // the master context now current
  std::vector<uint32_t> deferred_destroys_;  // contexts destroyed in a first pass
  void (*finish_)() = nullptr;               // glFinish, for pass_times
  std::unique_ptr<Replayer> replayer_;
  noglp::FrameReader frames_;
  FileReplayReport rep_;
  bool stop_ = false;
  bool bye_ = false;
  std::unique_ptr<journal::Journal> journal_;  // options_.from_frame: the frames before it
};

// False with a one-line *error when the file cannot be read at all; frames that fail to
// replay are counted in the report (the first error is kept) and replay goes on.
bool replayGlcsFile(const std::string& path, slave::Display& display,
                    const FileReplayOptions& options, FileReplayReport* report, std::string* error);

}  // namespace glcave::replay
