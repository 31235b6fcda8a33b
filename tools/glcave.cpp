// glcave: the user's command line for recordings (docs/gl-stream.md).
//   glcave record -o f.glcs [--frames N] -- APP ARGS   run APP under the shim, recording
//   glcave info f.glcs                                 frames, commands, bytes, heavy calls
//   glcave replay f.glcs [--dump DIR] [--frames N]     replay into a headless display
//        [--from F]      ... from frame F: the earlier frames only feed the state journal
//        [--config CAVE.json --wall NAME [--eye E] [--head X,Y,Z]]   ... as one CAVE wall
//   glcave compare DIR_A DIR_B [--max-diff N] ...      frame dumps against each other
#include <limits.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <map>
#include <string>
#include <vector>
#include "tools/console/console_cmd.h"
#include "tools/glcave_run.h"
#include "tools/glcave_trackers.h"

#include "gl_model.h"
#include "netdriver/glcs_file.h"
#include "netdriver/recorder_format.h"
#include "protocol/bytes.h"
#include "protocol/noglp.h"
#include "tools/compare_dirs.h"
#if GLCAVE_HAVE_DISPLAY
#include "slave/replay_file.h"
#endif

namespace {

const char* kUsage =
    "usage: glcave record -o FILE.glcs [--frames N] -- APP [ARGS...]\n"
    "       glcave info FILE.glcs\n"
    "       glcave replay FILE.glcs [--dump DIR] [--frames N] [--from F] [--backend egl|osmesa]\n"
    "                     [--config CAVE.json --wall NAME [--eye left|right|centre]\n"
    "                      [--head X,Y,Z]]\n"
    "       glcave compare DIR_A DIR_B [--max-diff N] [--max-pixels K] [--min-psnr X]\n"
    "                      [--ignore-alpha]\n"
    "       glcave run --config CAVE.json [--frames N] [--dump DIR] [--window] [--pass-times]\n"
    "                  [--console [ADDR:PORT]] -- APP [ARGS...]\n"
    "       glcave console --config CAVE.json [--listen ADDR:PORT]  (the operator's page)\n"
    "       glcave unfold -o OUT.png WALL=IMAGE.png ...\n"
    "       glcave trackers --list | --decode osvr-hdk REPORTS.hex\n"
    "       glcave slave --config CAVE.json --wall NAME [glcave-slave options]  (on a CAVE node)\n";

std::string selfDir() {
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  std::string s(buf);
  return s.substr(0, s.rfind('/'));
}

std::string findShim() {
  if (const char* p = std::getenv("GLCAVE_NETDRIVER")) return p;
  std::string dir = selfDir();
  for (const char* rel : {"/../netdriver/libglcave_netdriver.so", "/../lib/libglcave_netdriver.so",
                          "/libglcave_netdriver.so"}) {
    std::string p = dir + rel;
    if (access(p.c_str(), R_OK) == 0) {
      char real[PATH_MAX];
      return realpath(p.c_str(), real) ? std::string(real) : p;
    }
  }
  return "";
}

int cmdRecord(int argc, char** argv) {
  std::string out, frames;
  int i = 0;
  for (; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") {
      ++i;
      break;
    }
    if ((a == "-o" || a == "--output") && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--frames" && i + 1 < argc) {
      frames = argv[++i];
    } else {
      std::fprintf(stderr, "glcave record: unknown option %s\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (out.empty() || i >= argc) {
    std::fprintf(stderr, "glcave record: needs -o FILE and -- APP\n%s", kUsage);
    return 2;
  }
  std::string shim = findShim();
  if (shim.empty()) {
    std::fprintf(stderr,
                 "glcave record: libglcave_netdriver.so not found (set GLCAVE_NETDRIVER)\n");
    return 1;
  }
  std::string preload = shim;
  if (const char* old = std::getenv("LD_PRELOAD"); old && *old) preload += std::string(":") + old;
  setenv("LD_PRELOAD", preload.c_str(), 1);
  setenv("GLCAVE_RECORD", out.c_str(), 1);
  unsetenv("GLCAVE_STREAM");
  if (!frames.empty()) setenv("GLCAVE_MAX_FRAMES", frames.c_str(), 1);
  execvp(argv[i], argv + i);
  std::fprintf(stderr, "glcave record: cannot run %s: %s\n", argv[i], std::strerror(errno));
  return 127;
}

int cmdInfo(int argc, char** argv) {
  if (argc != 1) {
    std::fprintf(stderr, "glcave info: needs one FILE.glcs\n%s", kUsage);
    return 2;
  }
  using namespace glcave;
  glcs::Reader file;
  std::string err;
  if (!file.open(argv[0], &err)) return std::fprintf(stderr, "glcave info: %s\n", err.c_str()), 1;
  struct PerCommand {
    uint64_t calls = 0, bytes = 0;
  };
  std::map<uint16_t, PerCommand> per;
  uint64_t payload = 0, raw = 0, frames = 0, records = 0, bad = 0, messages = 0;
  uint64_t min_bytes = UINT64_MAX, max_bytes = 0;
  noglp::FrameReader reader([&](noglp::FrameReader::Frame&& f) {
    ++frames;
    min_bytes = std::min<uint64_t>(min_bytes, f.commands.size());
    max_bytes = std::max<uint64_t>(max_bytes, f.commands.size());
    size_t pos = 0;
    while (pos + nd::kRecordHeaderSize <= f.commands.size()) {
      ByteReader h(std::span<const uint8_t>(f.commands).subspan(pos, nd::kRecordHeaderSize));
      uint16_t id = h.u16();
      h.u16();
      uint32_t len = h.u32();
      if (len > f.commands.size() - pos - nd::kRecordHeaderSize) {
        ++bad;
        break;
      }
      auto& pc = per[id];
      ++pc.calls;
      pc.bytes += nd::kRecordHeaderSize + len;
      ++records;
      pos += nd::kRecordHeaderSize + len;
    }
  });
  std::vector<uint8_t> msg;
  for (;;) {
    auto r = file.next(msg, &err);
    if (r == glcs::Reader::Result::kEnd) break;
    if (r == glcs::Reader::Result::kError) {
      std::fprintf(stderr, "glcave info: %s\n", err.c_str());
      return 1;
    }
    ++messages;
    if (auto m = noglp::decode(msg, nullptr)) {
      if (auto* b = std::get_if<noglp::CmdBatch>(&*m)) {
        payload += b->payload.size();
        raw += b->raw_length;
      } else if (auto* s = std::get_if<noglp::SmallFrame>(&*m)) {  // a whole frame
        payload += s->batch.payload.size();
        raw += s->batch.raw_length;
      }
    }
    if (!reader.feed(msg, &err)) std::fprintf(stderr, "glcave info: %s\n", err.c_str());
  }
  std::printf("%s: model %08x%s, %llu messages\n", argv[0], file.header().model_hash,
              file.header().model_hash == gl::kModelHash ? " (this build)" : " (another build!)",
              static_cast<unsigned long long>(messages));
  std::printf("frames: %llu, records: %llu (%.1f per frame)%s\n",
              static_cast<unsigned long long>(frames), static_cast<unsigned long long>(records),
              frames ? static_cast<double>(records) / static_cast<double>(frames) : 0.0,
              bad ? ", MALFORMED frames present" : "");
  if (frames)
    std::printf("raw bytes per frame: %.0f average, %llu min, %llu max\n",
                static_cast<double>(raw) / static_cast<double>(frames),
                static_cast<unsigned long long>(min_bytes),
                static_cast<unsigned long long>(max_bytes));
  std::printf("codec: %llu raw -> %llu payload bytes (ratio %.2f), file %llu bytes\n",
              static_cast<unsigned long long>(raw), static_cast<unsigned long long>(payload),
              payload ? static_cast<double>(raw) / static_cast<double>(payload) : 0.0,
              static_cast<unsigned long long>(file.offset()));
  std::vector<std::pair<uint16_t, PerCommand>> v(per.begin(), per.end());
  std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.second.bytes > b.second.bytes; });
  std::printf("heaviest calls (by bytes):\n");
  for (size_t i = 0; i < v.size() && i < 12; ++i) {
    uint16_t id = v[i].first;
    const char* name = id >= 1 && id <= gl::kCommandCount ? gl::kCommands[id].name
                       : id == nd::kRecDrawableSize       ? "<DrawableSize>"
                       : id == nd::kRecMakeCurrent        ? "<MakeCurrent>"
                       : id == nd::kRecContextCreate      ? "<ContextCreate>"
                       : id == nd::kRecContextDestroy     ? "<ContextDestroy>"
                       : id == nd::kRecClientArray        ? "<ClientArray>"
                       : id == nd::kRecBufferWrite        ? "<BufferWrite>"
                       : id == nd::kRecUniformLocation    ? "<UniformLocation>"
                       : id == nd::kRecCamera             ? "<Camera>"
                                                          : "<unknown>";
    std::printf("  %-28s %10llu calls %12llu bytes\n", name,
                static_cast<unsigned long long>(v[i].second.calls),
                static_cast<unsigned long long>(v[i].second.bytes));
  }
  return bad ? 1 : 0;
}

int cmdReplay(int argc, char** argv) {
#if GLCAVE_HAVE_DISPLAY
  using namespace glcave;
  std::string path, backend = "egl", config, wall, eye = "centre", head;
  replay::FileReplayOptions opt;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else if (a == "--wall" && i + 1 < argc) {
      wall = argv[++i];
    } else if (a == "--eye" && i + 1 < argc) {
      eye = argv[++i];
    } else if (a == "--head" && i + 1 < argc) {
      head = argv[++i];
    } else if (a == "--dump" && i + 1 < argc) {
      opt.dump_dir = argv[++i];
    } else if (a == "--frames" && i + 1 < argc) {
      opt.max_frames = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--from" && i + 1 < argc) {
      char* end = nullptr;
      opt.from_frame = std::strtoull(argv[++i], &end, 10);
      if (!end || *end || opt.from_frame == 0)
        return std::fprintf(stderr, "glcave replay: --from %s: expected a frame number >= 1\n",
                            argv[i]),
               2;
    } else if (a == "--backend" && i + 1 < argc) {
      backend = argv[++i];
    } else if (path.empty() && a[0] != '-') {
      path = a;
    } else {
      std::fprintf(stderr, "glcave replay: unknown option %s\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (path.empty()) return std::fprintf(stderr, "glcave replay: needs FILE.glcs\n%s", kUsage), 2;
  slave::DisplayConfig cfg;
  cfg.backend = backend;
  std::string err;
  if (!wall.empty() || !config.empty()) {
    // One wall of a CAVE: its projection, resolution and stereo mode.
    if (wall.empty() || config.empty())
      return std::fprintf(stderr, "glcave replay: --config and --wall go together\n"), 2;
    auto cave = cave::loadCaveConfig(config, &err);
    if (!cave) return std::fprintf(stderr, "glcave replay: %s\n", err.c_str()), 2;
    auto view = slave::wallViewFromConfig(*cave, wall, eye, &err);
    if (!view) return std::fprintf(stderr, "glcave replay: %s\n", err.c_str()), 2;
    opt.wall = *view;
    cfg.width = view->wall.width;
    cfg.height = view->wall.height;
  }
  if (!head.empty()) {
    double x, y, z;
    char extra;
    if (std::sscanf(head.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &extra) != 3)
      return std::fprintf(stderr, "glcave replay: --head %s: expected X,Y,Z in metres\n",
                          head.c_str()),
             2;
    tracking::Pose pose;
    pose.position = {x, y, z};
    opt.head = pose;
  }
  auto display = slave::Display::create(cfg, &err);
  if (!display) return std::fprintf(stderr, "glcave replay: %s\n", err.c_str()), 1;
  replay::FileReplayReport rep;
  if (!replay::replayGlcsFile(path, *display, opt, &rep, &err)) {
    std::fprintf(stderr, "glcave replay: %s\n", err.c_str());
    return 1;
  }
  std::printf("replayed %llu frames (%llu failed), %llu records, %llu eye passes\n",
              static_cast<unsigned long long>(rep.frames),
              static_cast<unsigned long long>(rep.frames_failed),
              static_cast<unsigned long long>(rep.commands),
              static_cast<unsigned long long>(rep.eye_passes));
  if (rep.eye_passes > rep.frames)
    std::printf(
        "stereo passes: %llu names reused from the first eye, %llu deletions held to "
        "the frame's end, %llu unanswered creations\n",
        static_cast<unsigned long long>(rep.names_reused),
        static_cast<unsigned long long>(rep.deletions_deferred),
        static_cast<unsigned long long>(rep.name_log_misses));
  return rep.frames_failed ? 1 : 0;
#else
  (void)argc;
  (void)argv;
  std::fprintf(stderr,
               "glcave replay: this build has no display back end (slave/display_*.cpp are not "
               "merged yet)\n");
  return 2;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  std::string cmd = argv[1];
  if (cmd == "record") return cmdRecord(argc - 2, argv + 2);
  if (cmd == "info") return cmdInfo(argc - 2, argv + 2);
  if (cmd == "replay") return cmdReplay(argc - 2, argv + 2);
  if (cmd == "compare") return glcave::compareFrameFolders(argc - 1, argv + 1, "glcave compare");
  if (cmd == "run") return glcave::tools::cmdRun(argc - 2, argv + 2, findShim(), selfDir());
  if (cmd == "unfold") return glcave::tools::cmdUnfold(argc - 2, argv + 2);
  if (cmd == "trackers") return glcave::tools::cmdTrackers(argc - 2, argv + 2);
  if (cmd == "console") return glcave::console::cmdConsole(argc - 2, argv + 2);
  if (cmd == "slave") return glcave::tools::cmdSlave(argc - 2, argv + 2, selfDir());
  std::fprintf(stderr, "glcave: unknown command %s\n%s", cmd.c_str(), kUsage);
  return 2;
}
