#include "slave/screen_targets.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glcave::slave {

std::pair<int, int> ScreenTargets::allocate(const Request& r, const Sizes& s) {
  const uint64_t k = key(r.kind, r.name);
  if (r.level > 0) {
    // A mipmap level of a scaled texture, at the master's size of that level, follows it.
    auto it = images_.find(k);
    if (r.kind != Kind::kTexture || it == images_.end() || r.level > 30) return {r.w, r.h};
    const Scale& sc = it->second.scale;
    if (r.w != std::max(1, sc.master_w >> r.level) || r.h != std::max(1, sc.master_h >> r.level))
      return {r.w, r.h};
    return {std::max(1, sc.wall_w >> r.level), std::max(1, sc.wall_h >> r.level)};
  }
  if (r.kind == Kind::kTexture) forgetRestored(r.name);  // a new image: none of it came yet
  const bool screen = s.screen_w > 0 && s.screen_h > 0 && r.w == s.screen_w && r.h == s.screen_h;
  const bool view = s.view_w > 0 && s.view_h > 0 && r.w == s.view_w && r.h == s.view_h;
  if (!r.no_data || r.name == 0 || !(screen || view) || s.area_w <= 0 || s.area_h <= 0 ||
      s.screen_w <= 0 || s.screen_h <= 0) {
    images_.erase(k);
    return {r.w, r.h};
  }
  // The drawable's mapping onto the wall (mapViewport's) applied to the image's size.
  auto scale = [](int v, int to, int from) {
    return static_cast<int>(std::clamp<long long>(std::llround(double(v) * to / from), 1, 16384));
  };
  const int aw = scale(r.w, s.area_w, s.screen_w), ah = scale(r.h, s.area_h, s.screen_h);
  if (aw == r.w && ah == r.h) {
    images_.erase(k);
    return {r.w, r.h};
  }
  images_[k] = {{r.w, r.h, aw, ah}, r.format};
  ++images_scaled_;
  return {aw, ah};
}

void ScreenTargets::forget(Kind kind, uint32_t name) {
  images_.erase(key(kind, name));
  if (kind == Kind::kTexture) forgetRestored(name);
}

void ScreenTargets::forgetRestored(uint32_t texture) {
  if (restored_.empty()) return;
  restored_.erase(restored_.lower_bound({texture, 0}),
                  restored_.upper_bound({texture, std::numeric_limits<int>::max()}));
}

std::optional<ScreenTargets::Scale> ScreenTargets::scaleOf(Kind kind, uint32_t name) const {
  auto it = images_.find(key(kind, name));
  if (it == images_.end()) return std::nullopt;
  return it->second.scale;
}

std::optional<ScreenTargets::Format> ScreenTargets::formatOf(uint32_t texture) const {
  auto it = images_.find(key(Kind::kTexture, texture));
  if (it == images_.end()) return std::nullopt;
  return it->second.format;
}

void ScreenTargets::attach(uint32_t fbo, uint32_t attachment, Kind kind, uint32_t name) {
  if (fbo == 0) return;
  if (name == 0) {
    auto it = attachments_.find(fbo);
    if (it != attachments_.end()) it->second.erase(attachment);
    return;
  }
  attachments_[fbo][attachment] = key(kind, name);
}

void ScreenTargets::forgetFramebuffer(uint32_t fbo) {
  attachments_.erase(fbo);
}

std::optional<ScreenTargets::Scale> ScreenTargets::framebufferScale(uint32_t fbo) const {
  if (fbo == 0 || images_.empty()) return std::nullopt;
  auto it = attachments_.find(fbo);
  if (it == attachments_.end() || it->second.empty()) return std::nullopt;
  std::optional<Scale> s;
  for (const auto& [point, k] : it->second) {
    auto im = images_.find(k);
    if (im == images_.end()) return std::nullopt;  // an image the wall keeps at its size
    if (s && !(*s == im->second.scale)) return std::nullopt;
    s = im->second.scale;
  }
  return s;
}

void ScreenTargets::beginRestore() {
  restoring_ = true;
  restored_.clear();
}

void ScreenTargets::endRestore() {
  restoring_ = false;
  restored_.clear();
}

std::optional<ScreenTargets::Scale> ScreenTargets::restoreUpload(uint32_t texture, int level, int x,
                                                                 int y, int w, int h) {
  if (!restoring_ || level < 0 || level > 30 || x != 0 || y != 0) return std::nullopt;
  auto it = images_.find(key(Kind::kTexture, texture));
  if (it == images_.end()) return std::nullopt;
  const Scale& s = it->second.scale;
  const Scale at{std::max(1, s.master_w >> level), std::max(1, s.master_h >> level),
                 std::max(1, s.wall_w >> level), std::max(1, s.wall_h >> level)};
  if (w != at.master_w || h != at.master_h) return std::nullopt;
  if (!restored_.insert({texture, level}).second && !it->second.format.immutable)
    return std::nullopt;
  return at;
}

cave::Rect ScreenTargets::map(const cave::Rect& r, const Scale& s) {
  return cave::mapViewport(r, s.master_w, s.master_h, {0, 0, s.wall_w, s.wall_h});
}

}  // namespace glcave::slave
