#include "tools/glcave_trackers.h"

#include <hidapi/hidapi.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/hid_report.h"

namespace glcave::tools {
namespace {

std::string narrow(const wchar_t* w) {
  std::string s;
  for (; w && *w; ++w) s += *w < 128 ? static_cast<char>(*w) : '?';
  return s;
}

const tracking::HidLayout* profileFor(uint16_t vendor, uint16_t product) {
  const tracking::HidLayout& hdk = tracking::osvrHdkLayout();
  if (vendor == hdk.vendor_id && product == hdk.product_id) return &hdk;
  return nullptr;
}

int list() {
  if (hid_init() != 0) return std::fprintf(stderr, "glcave trackers: hid_init failed\n"), 1;
  hid_device_info* devs = hid_enumerate(0, 0);
  int n = 0;
  for (hid_device_info* d = devs; d; d = d->next, ++n) {
    const tracking::HidLayout* p = profileFor(d->vendor_id, d->product_id);
    std::printf("%04x:%04x  %-24s %-28s %s%s\n", d->vendor_id, d->product_id,
                narrow(d->manufacturer_string).c_str(), narrow(d->product_string).c_str(),
                d->path ? d->path : "", p ? ("  [profile: " + p->name + "]").c_str() : "");
  }
  hid_free_enumeration(devs);
  hid_exit();
  std::printf("%d HID device%s (hidraw); known profiles: %s\n", n, n == 1 ? "" : "s",
              tracking::osvrHdkLayout().name.c_str());
  return 0;
}

int decode(const std::string& profile, const std::string& path) {
  if (profile != "osvr-hdk")
    return std::fprintf(stderr, "glcave trackers: unknown profile '%s' (known: osvr-hdk)\n",
                        profile.c_str()),
           2;
  std::ifstream in(path);
  if (!in) return std::fprintf(stderr, "glcave trackers: %s: cannot open\n", path.c_str()), 1;
  std::string line;
  int n = 0, bad = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream hex(line);
    std::vector<uint8_t> report;
    std::string byte;
    bool ok = true;
    while (hex >> byte) {
      char* end = nullptr;
      unsigned long v = std::strtoul(byte.c_str(), &end, 16);
      if (*end || v > 255) ok = false;
      report.push_back(static_cast<uint8_t>(v));
    }
    if (report.empty()) continue;
    std::string err;
    auto pose =
        ok ? tracking::decodeHidReport(tracking::osvrHdkLayout(), report, &err) : std::nullopt;
    if (!pose) {
      ++bad;
      std::printf("%s:%d: %s\n", path.c_str(), n, ok ? err.c_str() : "not hex bytes");
      continue;
    }
    const auto& q = pose->orientation;
    std::printf("%d: orientation x %.4f y %.4f z %.4f w %.4f\n", n, q.x, q.y, q.z, q.w);
  }
  return bad ? 1 : 0;
}

}  // namespace

int cmdTrackers(int argc, char** argv) {
  if (argc == 1 && std::strcmp(argv[0], "--list") == 0) return list();
  if (argc == 3 && std::strcmp(argv[0], "--decode") == 0) return decode(argv[1], argv[2]);
  std::fprintf(stderr, "usage: glcave trackers --list | --decode osvr-hdk REPORTS.hex\n");
  return 2;
}

}  // namespace glcave::tools
