#include "common/hid_source.h"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

namespace glcave::tracking {

std::optional<HidSpec> parseHidSpec(std::string_view text, std::string* error) {
  HidSpec s;
  const size_t colon = text.find(':');
  s.profile = std::string(text.substr(0, colon));
  if (colon != std::string_view::npos) s.device = std::string(text.substr(colon + 1));
  if (s.profile.empty() || (colon != std::string_view::npos && s.device.empty())) {
    *error =
        "hid '" + std::string(text.substr(0, 60)) + "': expected PROFILE or PROFILE:/dev/hidrawN";
    return std::nullopt;
  }
  if (!hidProfile(s.profile)) {
    *error = "hid: unknown profile '" + s.profile.substr(0, 40) + "' (known: osvr-hdk)";
    return std::nullopt;
  }
  return s;
}

const HidLayout* hidProfile(std::string_view name) {
  return name == "osvr-hdk" ? &osvrHdkLayout() : nullptr;
}

namespace {

class HidReportSource : public PoseSource {
 public:
  HidReportSource(const HidLayout& layout, ReportReader read, glm::dvec3 position, std::string name)
      : layout_(layout), read_(std::move(read)), name_(std::move(name)) {
    pose_.position = position;
    thread_ = std::thread([this] { run(); });
  }
  ~HidReportSource() override {
    stop_ = true;
    thread_.join();
  }
  Pose at(int64_t) override {
    std::lock_guard<std::mutex> lock(mu_);
    return pose_;
  }
  std::string describe() const override {
    std::lock_guard<std::mutex> lock(mu_);
    std::string d = "hid " + name_ + " (" + std::to_string(good_) + " reports, " +
                    std::to_string(bad_) + " refused";
    if (!first_bad_.empty()) d += ", e.g. " + first_bad_;
    if (gone_) d += "; the device is gone, holding the last pose";
    return d + ")";
  }

 private:
  void run() {
    std::vector<uint8_t> buf(256);
    while (!stop_) {
      const int n = read_(buf.data(), buf.size(), 50);
      if (n == 0) continue;
      std::lock_guard<std::mutex> lock(mu_);
      if (n < 0) {
        gone_ = true;
        return;
      }
      std::string err;
      auto p = decodeHidReport(layout_, std::span<const uint8_t>(buf.data(), size_t(n)), &err);
      if (!p) {
        ++bad_;
        if (first_bad_.empty()) first_bad_ = err;
        continue;
      }
      ++good_;
      pose_.orientation = p->orientation;
    }
  }

  const HidLayout& layout_;
  ReportReader read_;
  std::string name_;
  mutable std::mutex mu_;
  Pose pose_;
  uint64_t good_ = 0, bad_ = 0;
  std::string first_bad_;
  bool gone_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// hidapi's entry points, from libhidapi-hidraw (hidapi.h's declarations, by hand: the header
// is not needed to call five functions).
struct HidApi {
  int (*init)();
  void* (*open)(unsigned short, unsigned short, const wchar_t*);
  void* (*open_path)(const char*);
  int (*read_timeout)(void*, unsigned char*, size_t, int);
  void (*close)(void*);
};

const HidApi* hidApi(std::string* error) {
  static HidApi api{};
  static std::string load_error;
  static bool tried = false;
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  if (!tried) {
    tried = true;
    void* h = dlopen("libhidapi-hidraw.so.0", RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      load_error = "hid: libhidapi-hidraw.so.0 cannot be loaded (Debian: libhidapi-hidraw0)";
    } else {
      api.init = reinterpret_cast<int (*)()>(dlsym(h, "hid_init"));
      api.open = reinterpret_cast<void* (*)(unsigned short, unsigned short, const wchar_t*)>(
          dlsym(h, "hid_open"));
      api.open_path = reinterpret_cast<void* (*)(const char*)>(dlsym(h, "hid_open_path"));
      api.read_timeout = reinterpret_cast<int (*)(void*, unsigned char*, size_t, int)>(
          dlsym(h, "hid_read_timeout"));
      api.close = reinterpret_cast<void (*)(void*)>(dlsym(h, "hid_close"));
      if (!api.init || !api.open || !api.open_path || !api.read_timeout || !api.close)
        load_error = "hid: libhidapi-hidraw.so.0 lacks hid_open/hid_read_timeout";
      else if (api.init() != 0)
        load_error = "hid: hid_init failed";
    }
  }
  if (!load_error.empty()) {
    *error = load_error;
    return nullptr;
  }
  return &api;
}

}  // namespace

std::unique_ptr<PoseSource> hidReportSource(const HidLayout& layout, ReportReader read,
                                            glm::dvec3 position, std::string name) {
  return std::make_unique<HidReportSource>(layout, std::move(read), position, std::move(name));
}

std::unique_ptr<PoseSource> openHidSource(const HidSpec& spec, glm::dvec3 position,
                                          std::string* error) {
  const HidLayout* layout = hidProfile(spec.profile);
  if (!layout) {
    *error = "hid: unknown profile '" + spec.profile + "' (known: osvr-hdk)";
    return nullptr;
  }
  if (!spec.device.empty()) {
    // hidapi 0.13's hid_open_path crashes on a node that is not hidraw (its error path frees
    // what it never set): look before handing it over.
    struct stat st {};
    const std::string base = spec.device.substr(spec.device.rfind('/') + 1);
    if (::stat(spec.device.c_str(), &st) != 0 || !S_ISCHR(st.st_mode) ||
        base.rfind("hidraw", 0) != 0 ||
        ::access(("/sys/class/hidraw/" + base).c_str(), F_OK) != 0) {
      *error = "hid " + spec.profile + ": cannot open " + spec.device +
               " (not a hidraw device, or no permission)";
      return nullptr;
    }
  }
  const HidApi* api = hidApi(error);
  if (!api) return nullptr;
  void* dev = spec.device.empty() ? api->open(layout->vendor_id, layout->product_id, nullptr)
                                  : api->open_path(spec.device.c_str());
  if (!dev) {
    char ids[16];
    std::snprintf(ids, sizeof ids, "%04x:%04x", layout->vendor_id, layout->product_id);
    *error = spec.device.empty()
                 ? "hid " + spec.profile + ": no device " + ids + " found (glcave trackers --list)"
                 : "hid " + spec.profile + ": cannot open " + spec.device +
                       " (not a hidraw device, or no permission)";
    return nullptr;
  }
  // The device handle is owned by the reader; the source's thread is its only user.
  auto handle = std::shared_ptr<void>(dev, [api](void* d) { api->close(d); });
  ReportReader read = [api, handle](uint8_t* buf, size_t size, int timeout_ms) {
    return api->read_timeout(handle.get(), buf, size, timeout_ms);
  };
  return hidReportSource(*layout, std::move(read), position,
                         spec.profile + (spec.device.empty() ? "" : " " + spec.device));
}

}  // namespace glcave::tracking
