#include "slave/replay_file.h"

#include <cstdio>
#include <map>

#include "gl_model.h"
#include "netdriver/glcs_file.h"
#include "protocol/noglp.h"

namespace glcave::replay {

bool writeRawRgba(const std::string& path, const slave::Image& image, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  uint8_t hdr[12] = {'R', 'G', 'B', 'A'};
  for (int i = 0; i < 4; ++i) {
    hdr[4 + i] = static_cast<uint8_t>(static_cast<uint32_t>(image.width) >> (8 * i));
    hdr[8 + i] = static_cast<uint8_t>(static_cast<uint32_t>(image.height) >> (8 * i));
  }
  bool ok = std::fwrite(hdr, 1, 12, f) == 12 &&
            std::fwrite(image.rgba.data(), 1, image.rgba.size(), f) == image.rgba.size();
  ok = std::fclose(f) == 0 && ok;
  if (!ok && error) *error = "cannot write " + path;
  return ok;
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
  // Master context ids -> display contexts; the first one is the display's own context 0.
  std::map<uint32_t, int> contexts;
  Replayer::Hooks hooks;
  hooks.create_context = [&](uint32_t ctx, uint32_t share) {
    if (contexts.empty()) {
      contexts[ctx] = 0;
      return true;
    }
    auto it = contexts.find(share);
    int c = display.createContext(it == contexts.end() ? 0 : it->second);
    if (c < 0) return false;
    contexts[ctx] = c;
    return true;
  };
  hooks.make_current = [&](uint32_t ctx) {
    if (ctx == 0) return true;  // releasing: the next MakeCurrent says where to go
    auto it = contexts.find(ctx);
    return display.makeCurrent(it == contexts.end() ? 0 : it->second);
  };
  hooks.destroy_context = [&](uint32_t ctx) {
    auto it = contexts.find(ctx);
    if (it == contexts.end()) return;
    if (it->second != 0) display.destroyContext(it->second);
    contexts.erase(it);
  };
  hooks.drawable_size = [&](uint32_t w, uint32_t h) {
    if (w && h &&
        (static_cast<int>(w) != display.width() || static_cast<int>(h) != display.height()))
      display.resize(static_cast<int>(w), static_cast<int>(h));
  };
  Replayer replayer([&](const char* name) { return display.getProcAddress(name); }, hooks);

  FileReplayReport rep;
  bool stop = false;
  noglp::FrameReader frames([&](noglp::FrameReader::Frame&& f) {
    if (stop) return;
    std::string err;
    if (!replayer.replayFrame(f.begin.frame, f.commands, &err)) {
      ++rep.frames_failed;
      if (rep.first_error.empty()) rep.first_error = err;
      std::fprintf(stderr, "%s\n", err.c_str());
    }
    ++rep.frames;
    if (!options.dump_dir.empty()) {  // read back before the swap, as the master's dump
      char name[64];
      std::snprintf(name, sizeof name, "/slave_%06llu.rgba",
                    static_cast<unsigned long long>(f.begin.frame));
      std::string e;
      if (!writeRawRgba(options.dump_dir + name, display.readFrame(), &e))
        std::fprintf(stderr, "replay: %s\n", e.c_str());
    }
    display.swap();
    if (options.max_frames && rep.frames >= options.max_frames) stop = true;
  });
  std::vector<uint8_t> msg;
  while (!stop) {
    std::string err;
    auto r = file.next(msg, &err);
    if (r == glcs::Reader::Result::kEnd) break;
    if (r == glcs::Reader::Result::kError) {
      if (error) *error = err;
      rep.commands = replayer.stats().commands;
      if (report) *report = rep;
      return false;
    }
    if (!frames.feed(msg, &err))
      std::fprintf(stderr, "replay: %s: %s\n", path.c_str(), err.c_str());
  }
  rep.commands = replayer.stats().commands;
  if (report) *report = rep;
  return true;
}

}  // namespace glcave::replay
