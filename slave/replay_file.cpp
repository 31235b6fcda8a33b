#include "slave/replay_file.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "common/image_io.h"
#include "common/run_control.h"
#include "gl_model.h"
#include "netdriver/glcs_file.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"

namespace glcave::replay {

std::string dumpPath(const std::string& dir, uint64_t frame) {
  char name[48];
  std::snprintf(name, sizeof name, "/frame_%06llu.png", static_cast<unsigned long long>(frame));
  return dir + name;
}

StreamReplay::StreamReplay(slave::Display& display, const FileReplayOptions& options)
    : display_(&display),
      options_(options),
      frames_([this](noglp::FrameReader::Frame&& f) { onFrame(std::move(f)); }) {
  build();
  if (!options_.dump_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options_.dump_dir,
                                        ec);  // a failure shows at the first write
  }
  frames_.onBye([this](const noglp::Bye&) { bye_ = true; });
}

void StreamReplay::build() {
  contexts_.clear();
  Replayer::Hooks hooks;
  // The master's first context is the display's own context 0; later ones share as the
  // master's did.
  hooks.create_context = [this](uint32_t ctx, uint32_t share) {
    if (pass_ > 0) return contexts_.count(ctx) > 0;  // created in the first eye's pass
    if (contexts_.empty()) {
      contexts_[ctx] = 0;
      return true;
    }
    auto it = contexts_.find(share);
    int c = display_->createContext(it == contexts_.end() ? 0 : it->second);
    if (c < 0) return false;
    contexts_[ctx] = c;
    return true;
  };
  hooks.make_current = [this](uint32_t ctx) {
    current_ctx_ = ctx;
    if (ctx == 0) return true;  // releasing: the next MakeCurrent says where to go
    auto it = contexts_.find(ctx);
    int c = it == contexts_.end() ? 0 : it->second;
    if (!display_->makeCurrent(c)) return false;
    if (eye_buffers_) eye_buffers_->makeCurrent(c);
    return true;
  };
  hooks.destroy_context = [this](uint32_t ctx) {
    if (pass_names_ && pass_names_->intercepting()) {  // the other eye still replays with it
      if (pass_ == 0) deferred_destroys_.push_back(ctx);
      return;
    }
    auto it = contexts_.find(ctx);
    if (it == contexts_.end()) return;
    if (it->second != 0) display_->destroyContext(it->second);
    contexts_.erase(it);
  };
  hooks.drawable_size = [this](uint32_t w, uint32_t h) {
    if (wall_) {
      // A wall renders at its own resolution; the master's size maps its viewports.
      wall_->masterSize(static_cast<int>(w), static_cast<int>(h));
      w = static_cast<uint32_t>(wall_->config().wall.width);
      h = static_cast<uint32_t>(wall_->config().wall.height);
    }
    if (w && h &&
        (static_cast<int>(w) != display_->width() || static_cast<int>(h) != display_->height()))
      display_->resize(static_cast<int>(w), static_cast<int>(h));
  };
  hooks.camera = [this](const float* view, const float* projection) {
    if (wall_) wall_->onCamera(view, projection);
  };
  Replayer::Resolver resolve = [this](const char* name) { return display_->getProcAddress(name); };
  pass_names_.reset();
  const bool was_quad = quad_;
  eye_buffers_.reset();
  quad_ = false;
  if (options_.wall) {
    // A quad-buffer wall on a display with left and right buffers draws both eyes here, the
    // program's buffer names on framebuffer 0 sent to the eye's (slave/eye_passes.h).
    quad_ = display_->quadBuffer() && options_.wall->wall.stereo == cave::Stereo::kQuadBuffer &&
            options_.wall->eye == cave::Eye::kCentre;
    if (was_quad && !quad_)
      std::fprintf(stderr, "replay: wall %s: quad-buffer stereo lost (%s): drawn mono\n",
                   options_.wall->wall.name.c_str(),
                   display_->stereoRefused().empty() ? "a display without left and right buffers"
                                                     : display_->stereoRefused().c_str());
    if (quad_) {
      eye_buffers_ = std::make_unique<slave::EyeBuffers>(
          resolve, [this] { return display_->defaultFramebuffer(); });
      resolve = [this](const char* name) {
        void* p = eye_buffers_->resolve(name);
        return p ? p : display_->getProcAddress(name);
      };
    }
    wall_ = std::make_unique<slave::WallView>(*options_.wall, resolve);
    resolve = [this](const char* name) { return wall_->resolve(name); };
    // A wall the operator may switch to stereo keeps the pass-name bookkeeping from the
    // start (with one pass it lets every call through).
    if (passEyes().size() > 1 || wall_->switchable()) {
      pass_names_ = std::make_unique<slave::EyePassNames>(resolve);
      resolve = [this](const char* name) {
        void* p = pass_names_->resolve(name);
        return p ? p : wall_->resolve(name);
      };
    }
  }
  replayer_ = std::make_unique<Replayer>(resolve, hooks);
}

std::vector<cave::Eye> StreamReplay::passEyes() const {
  if (quad_) return {cave::Eye::kLeft, cave::Eye::kRight};  // a quad-buffer window keeps its mode
  return wall_ ? wall_->passEyes() : std::vector<cave::Eye>{};
}

std::pair<double, double> medianAndMax(std::vector<float> ms) {
  if (ms.empty()) return {0, 0};
  auto mid = ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2);
  std::nth_element(ms.begin(), mid, ms.end());
  return {*mid, *std::max_element(ms.begin(), ms.end())};
}

namespace {

// The header flags of the first ContextCreate record in a frame's commands, or -1.
int firstContextFlags(std::span<const uint8_t> commands) {
  size_t pos = 0;
  while (pos + nd::kRecordHeaderSize <= commands.size()) {
    ByteReader r(std::span<const uint8_t>(commands.data() + pos, nd::kRecordHeaderSize));
    uint16_t id = r.u16(), flags = r.u16();
    uint32_t len = r.u32();
    if (id == nd::kRecContextCreate) return flags;
    if (len > commands.size() - pos - nd::kRecordHeaderSize) break;
    pos += nd::kRecordHeaderSize + len;
  }
  return -1;
}

// The GLES major version of the display's current context, 0 for desktop GL.
int glesMajor(slave::Display& display) {
  auto getStr =
      reinterpret_cast<const unsigned char* (*)(unsigned)>(display.getProcAddress("glGetString"));
  const char* v = getStr ? reinterpret_cast<const char*>(getStr(0x1F02)) : nullptr;  // VERSION
  if (!v || std::strncmp(v, "OpenGL ES ", 10) != 0) return 0;
  return std::atoi(v + 10);
}

}  // namespace

void StreamReplay::matchContextApi(std::span<const uint8_t> commands) {
  int flags = firstContextFlags(commands);
  if (flags < 0) return;  // no context in this frame: look again in the next
  api_checked_ = true;
  int want = flags & nd::kCtxFlagGlesMask;
  int have = glesMajor(*display_);
  if ((want > 0) == (have > 0)) return;
  if (want == 0) {
    std::fprintf(stderr,
                 "replay: the master's context is desktop GL but the display's is %s "
                 "GLES %d; replaying into it\n",
                 display_->name(), have);
    return;
  }
  if (display_->reopenAsGles(want < 2 ? 2 : want)) {
    std::fprintf(stderr,
                 "replay: the master's context is GLES %d: the %s display reopened as GLES\n", want,
                 display_->name());
    build();
    return;
  }
  slave::DisplayConfig cfg;
  cfg.backend = "egl";  // the other back end with GLES contexts
  cfg.gles_version = want < 2 ? 2 : want;
  cfg.width = display_->width();
  cfg.height = display_->height();
  std::string err;
  auto d = slave::Display::create(cfg, &err);
  if (!d) {
    std::fprintf(stderr, "replay: the master's context is GLES %d, but %s; replaying into %s\n",
                 want, err.c_str(), display_->name());
    return;
  }
  if (want < 2)
    std::fprintf(stderr, "replay: the master's context is GLES 1; replaying into GLES 2\n");
  std::fprintf(stderr,
               "replay: the master's context is GLES %d: replaying into a GLES %d %s "
               "display\n",
               want, cfg.gles_version, d->name());
  own_display_ = std::move(d);
  display_ = own_display_.get();
  build();
}

bool StreamReplay::applyState(std::span<const uint8_t> records, uint64_t frame, std::string* error,
                              bool read_back) {
  if (!api_checked_) matchContextApi(records);
  std::vector<cave::Eye> eyes = passEyes();
  if (pass_names_) {
    pass_names_->beginFrame(1);
    pass_names_->beginPass(0);
  }
  pass_ = 0;
  if (eye_buffers_) eye_buffers_->beginPass(0, 0);
  if (wall_) wall_->beginPass(options_.head.value_or(tracking::Pose{}), eyes[0], 0);
  if (wall_ && read_back) wall_->restoring(true);
  bool ok = replayer_->replayFrame(frame, records, error);
  if (wall_ && read_back) wall_->restoring(false);
  if (pass_names_) pass_names_->endFrame();
  ++rep_.states_applied;
  rep_.state_bytes += records.size();
  return ok;
}

void StreamReplay::onFrame(noglp::FrameReader::Frame&& f) {
  if (stop_) return;
  std::string err;
  if (options_.from_frame > 1 && f.begin.frame < options_.from_frame) {
    if (!journal_) journal_ = std::make_unique<journal::Journal>();
    if (!journal_->add(f.commands, &err)) std::fprintf(stderr, "replay: %s\n", err.c_str());
    journal_->endFrame(f.begin.frame);
    return;
  }
  if (journal_) {
    auto state = journal_->snapshot();
    auto js = journal_->stats();
    std::fprintf(stderr,
                 "replay: state at frame %llu from the journal: %zu records, %zu bytes (of %llu "
                 "bytes of state records seen), %zu live objects%s%s\n",
                 static_cast<unsigned long long>(js.frame), js.records, js.bytes,
                 static_cast<unsigned long long>(js.bytes_added), js.live_objects,
                 js.unclassified ? ", kept unanalysed: e.g. " : "",
                 js.unclassified ? js.unclassified_example.c_str() : "");
    if (std::getenv("GLCAVE_JOURNAL_VERBOSE"))
      std::fprintf(stderr, "replay: journal: %s\n", journal::summarize(state).c_str());
    if (!applyState(state, js.frame, &err))
      std::fprintf(stderr, "replay: journal: %s\n", err.c_str());
    journal_.reset();
  }
  tracking::Pose head;
  head.position =
      glm::dvec3(f.begin.head.position[0], f.begin.head.position[1], f.begin.head.position[2]);
  const auto& q = f.begin.head.orientation;  // x, y, z, w on the wire
  head.orientation = glm::normalize(glm::dquat(q[3], q[0], q[1], q[2]));
  if (options_.head) head = *options_.head;
  if (!api_checked_) matchContextApi(f.commands);
  // The operator's stereo switch arrives with the frame, so every wall changes at this one.
  if (wall_ && wall_->setStereo(runctl::stereoFromWire(f.begin.stereo))) {
    ++rep_.stereo_switches;
    std::fprintf(stderr, "replay: wall %s: %s%s from frame %llu\n",
                 wall_->config().wall.name.c_str(), cave::stereoName(wall_->config().wall.stereo),
                 wall_->config().eye == cave::Eye::kCentre
                     ? ""
                     : (wall_->config().eye == cave::Eye::kLeft ? " (left eye)" : " (right eye)"),
                 static_cast<unsigned long long>(f.begin.frame));
  }
  // A stereo wall replays the frame once per eye (docs/cave-config.md "Stereo"); anything
  // else once.
  std::vector<cave::Eye> eyes = passEyes();
  int passes = eyes.empty() ? 1 : static_cast<int>(eyes.size());
  if (pass_names_) pass_names_->beginFrame(passes);
  uint32_t ctx_at_start = current_ctx_;
  bool failed = false;
  for (pass_ = 0; pass_ < passes; ++pass_) {
    if (pass_ > 0 && ctx_at_start != current_ctx_ && ctx_at_start != 0 &&
        contexts_.count(ctx_at_start)) {
      display_->makeCurrent(contexts_[ctx_at_start]);
      if (eye_buffers_) eye_buffers_->makeCurrent(contexts_[ctx_at_start]);
      current_ctx_ = ctx_at_start;
    }
    if (pass_names_) pass_names_->beginPass(pass_);
    if (eye_buffers_)
      eye_buffers_->beginPass(pass_, eyes[static_cast<size_t>(pass_)] == cave::Eye::kRight);
    if (wall_) wall_->beginPass(head, eyes[static_cast<size_t>(pass_)], pass_);
    ++rep_.eye_passes;
    const auto t0 = std::chrono::steady_clock::now();
    if (!replayer_->replayFrame(f.begin.frame, f.commands, &err)) {
      failed = true;
      break;  // a malformed frame: the other eye would fail the same way
    }
    if (options_.pass_times && rep_.pass_ms.size() < FileReplayReport::kMaxPassTimes) {
      if (!finish_) finish_ = reinterpret_cast<void (*)()>(display_->getProcAddress("glFinish"));
      if (finish_) finish_();
      rep_.pass_ms.push_back(
          std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  pass_ = 0;
  if (pass_names_) pass_names_->endFrame();
  for (uint32_t ctx : deferred_destroys_) {
    auto it = contexts_.find(ctx);
    if (it == contexts_.end()) continue;
    if (it->second != 0) display_->destroyContext(it->second);
    contexts_.erase(it);
  }
  deferred_destroys_.clear();
  if (failed) {
    ++rep_.frames_failed;
    if (rep_.first_error.empty()) rep_.first_error = err;
    std::fprintf(stderr, "%s\n", err.c_str());
  }
  ++rep_.frames;
  rep_.raw_bytes += f.commands.size();
  if (options_.after_frame) options_.after_frame(f.begin, [this] { return display_->readFrame(); });
  if (!options_.dump_dir.empty() &&
      f.begin.frame % std::max<uint64_t>(options_.dump_every, 1) == 0) {
    // read back before the swap, as the master's dump
    std::string e;
    if (quad_) {  // both eyes: DIR/left, DIR/right
      for (int eye : {0, 1}) {
        std::string dir = options_.dump_dir + (eye ? "/right" : "/left");
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (!writePng(dumpPath(dir, f.begin.frame), display_->readEye(eye), &e))
          std::fprintf(stderr, "replay: %s\n", e.c_str());
      }
    } else if (!writePng(dumpPath(options_.dump_dir, f.begin.frame), display_->readFrame(), &e)) {
      std::fprintf(stderr, "replay: %s\n", e.c_str());
    }
  }
  if (options_.before_swap) options_.before_swap(f.begin.frame);
  display_->swap();
  if (options_.after_swap) options_.after_swap(f.begin.frame);
  if (options_.max_frames && rep_.frames >= options_.max_frames) stop_ = true;
}

bool StreamReplay::feed(std::span<const uint8_t> message, std::string* error) {
  if (done()) return true;
  return frames_.feed(message, error);
}

FileReplayReport StreamReplay::report() const {
  FileReplayReport r = rep_;
  r.commands = replayer_->stats().commands;
  if (wall_) r.frames_hidden = wall_->framesHidden();
  if (wall_) r.offscreen_scaled = wall_->offscreenScaled();
  if (wall_) r.offscreen_restored = wall_->offscreenRestored();
  r.quad_buffer = quad_;
  if (eye_buffers_) {
    r.eye_buffers_mapped = eye_buffers_->stats().mapped;
    r.eye_buffers_dropped = eye_buffers_->stats().dropped;
  }
  if (pass_names_) {
    r.names_reused = pass_names_->stats().creations_replayed;
    r.deletions_deferred = pass_names_->stats().deletions_deferred;
    r.name_log_misses = pass_names_->stats().log_misses;
  }
  return r;
}

bool replayGlcsFile(const std::string& path, slave::Display& display,
                    const FileReplayOptions& options, FileReplayReport* report,
                    std::string* error) {
  glcs::Reader file;
  if (!file.open(path, error)) return false;
  if (file.header().model_hash != gl::kModelHash) {
    std::fprintf(stderr,
                 "replay: %s was recorded with another GL model (hash %08x, this build %08x); "
                 "command ids may differ\n",
                 path.c_str(), file.header().model_hash, gl::kModelHash);
  }
  StreamReplay replay(display, options);
  std::vector<uint8_t> msg;
  while (!replay.done()) {
    std::string err;
    auto r = file.next(msg, &err);
    if (r == glcs::Reader::Result::kEnd) break;
    if (r == glcs::Reader::Result::kError) {
      if (error) *error = err;
      if (report) *report = replay.report();
      return false;
    }
    if (!replay.feed(msg, &err))
      std::fprintf(stderr, "replay: %s: %s\n", path.c_str(), err.c_str());
  }
  if (report) *report = replay.report();
  return true;
}

}  // namespace glcave::replay
