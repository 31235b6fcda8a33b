#include "vlfplugin/directions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace glcave::vlf {
namespace {

// Icosahedron: the 12 vertices (0, ±1, ±φ) cyclically permuted. Four of them lie on the z = 0
// fold, so the fold rule of psfRepresentative() is exercised by every direction set.
std::vector<glm::dvec3> icosahedronVertices() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v;
  for (double s1 : {-1.0, 1.0})
    for (double s2 : {-1.0, 1.0}) {
      v.emplace_back(0.0, s1, s2 * phi);
      v.emplace_back(s1, s2 * phi, 0.0);
      v.emplace_back(s2 * phi, 0.0, s1);
    }
  for (auto& p : v) p = glm::normalize(p);
  return v;
}

}  // namespace

bool DirectionSet::psfRepresentative(const glm::dvec3& d) {
  // Coordinates within rounding of zero count as on the fold, so d and its computed antipode
  // (not always bit-exact negations) always disagree.
  constexpr double kFold = 1e-12;
  if (std::abs(d.z) > kFold) return d.z > 0.0;
  if (std::abs(d.y) > kFold) return d.y > 0.0;
  return d.x > 0.0;
}

DirectionSet::DirectionSet(int frequency) : f_(frequency) {
  if (f_ < 1 || f_ > 256) throw std::invalid_argument("direction frequency must be in [1, 256]");
  baseVerts_ = icosahedronVertices();
  // Base faces: every triple of mutually adjacent vertices (edge length 2 before normalising).
  double minEdge = std::numeric_limits<double>::max();
  for (size_t i = 0; i < 12; ++i)
    for (size_t j = i + 1; j < 12; ++j)
      minEdge = std::min(minEdge, glm::length(baseVerts_[i] - baseVerts_[j]));
  auto adjacent = [&](size_t i, size_t j) {
    return glm::length(baseVerts_[i] - baseVerts_[j]) < minEdge * 1.01;
  };
  size_t nf = 0;
  for (uint32_t i = 0; i < 12; ++i)
    for (uint32_t j = i + 1; j < 12; ++j)
      for (uint32_t k = j + 1; k < 12; ++k)
        if (adjacent(i, j) && adjacent(j, k) && adjacent(i, k)) {
          std::array<uint32_t, 3> face{i, j, k};
          const auto& a = baseVerts_[i];
          if (glm::dot(glm::cross(baseVerts_[j] - a, baseVerts_[k] - a), a) < 0.0)
            std::swap(face[1], face[2]);
          baseFaces_.at(nf++) = face;
        }
  if (nf != 20) throw std::logic_error("icosahedron construction");
  for (const auto& face : baseFaces_)
    baseInverse_.push_back(
        glm::inverse(glm::dmat3(baseVerts_[face[0]], baseVerts_[face[1]], baseVerts_[face[2]])));

  // Grid point of face F with integer weights (f-i-j, i, j) on its corners; keyed canonically by
  // its (vertex, weight) pairs so points on shared edges and corners are generated once.
  std::map<std::array<uint32_t, 6>, uint32_t> index;
  auto point = [&](const std::array<uint32_t, 3>& face, int i, int j) {
    std::array<std::pair<uint32_t, uint32_t>, 3> w{{{face[0], static_cast<uint32_t>(f_ - i - j)},
                                                    {face[1], static_cast<uint32_t>(i)},
                                                    {face[2], static_cast<uint32_t>(j)}}};
    std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) {
      if ((a.second == 0) != (b.second == 0)) return b.second == 0;  // zero weights last
      return a.first < b.first;
    });
    std::array<uint32_t, 6> key{};
    for (size_t k = 0; k < 3; ++k) {
      key[2 * k] = w[k].second ? w[k].first : 99u;
      key[2 * k + 1] = w[k].second;
    }
    auto [it, fresh] = index.emplace(key, static_cast<uint32_t>(dirs_.size()));
    if (fresh) {
      glm::dvec3 p(0.0);
      for (const auto& [vertex, weight] : w) p += static_cast<double>(weight) * baseVerts_[vertex];
      dirs_.push_back(glm::normalize(p));
    }
    return it->second;
  };
  for (const auto& face : baseFaces_)
    for (int j = 0; j < f_; ++j)
      for (int i = 0; i < f_ - j; ++i) {
        tris_.push_back({point(face, i, j), point(face, i + 1, j), point(face, i, j + 1)});
        if (i + j < f_ - 1)
          tris_.push_back(
              {point(face, i + 1, j), point(face, i + 1, j + 1), point(face, i, j + 1)});
      }
  for (const auto& t : tris_)
    inverse_.push_back(glm::inverse(glm::dmat3(dirs_[t[0]], dirs_[t[1]], dirs_[t[2]])));

  // Antipodal pairs: the subdivision is centrally symmetric; match by nearest -d.
  const size_t n = dirs_.size();
  psfOf_.assign(n, UINT32_MAX);
  reversed_.assign(n, false);
  std::vector<uint32_t> order(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return dirs_[a].z < dirs_[b].z; });
  for (uint32_t i = 0; i < n; ++i) {
    if (psfOf_[i] != UINT32_MAX) continue;
    // The antipode has z = -d.z: search the z-sorted list near it.
    const glm::dvec3 target = -dirs_[i];
    auto lo = std::lower_bound(order.begin(), order.end(), target.z - 1e-9,
                               [&](uint32_t a, double z) { return dirs_[a].z < z; });
    uint32_t anti = UINT32_MAX;
    double bestDist = 1e-9;
    for (auto it = lo; it != order.end() && dirs_[*it].z <= target.z + 1e-9; ++it) {
      const double dist = glm::length(dirs_[*it] - target);
      if (dist < bestDist) bestDist = dist, anti = *it;
    }
    if (anti == UINT32_MAX || psfOf_[anti] != UINT32_MAX)
      throw std::logic_error("direction set has no antipode");
    const bool keepI = psfRepresentative(dirs_[i]);
    const uint32_t rep = keepI ? i : anti, other = keepI ? anti : i;
    const uint32_t psf = static_cast<uint32_t>(psfDirection_.size());
    psfDirection_.push_back(rep);
    psfOf_[rep] = psfOf_[other] = psf;
    reversed_[other] = true;
  }
  if (psfDirection_.size() * 2 != n) throw std::logic_error("direction set antipodal pairing");
}

glm::dvec3 DirectionSet::solve(uint32_t tri, const glm::dvec3& v) const {
  return inverse_[tri] * v;
}

DirectionLookup DirectionSet::lookup(const glm::dvec3& vIn) const {
  const glm::dvec3 v = glm::normalize(vIn);
  auto minOf = [](const glm::dvec3& w) { return std::min(w.x, std::min(w.y, w.z)); };
  // Base face: the one whose weights are most inside (ties on base edges take the first).
  size_t face = 0;
  double bestMin = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < 20; ++k) {
    const double m = minOf(baseInverse_[k] * v);
    if (m > bestMin) bestMin = m, face = k;
  }
  // Gnomonic projection onto the flat base face: great-circle arcs become straight lines, so the
  // flat barycentrics times f name the grid cell directly.
  glm::dvec3 wb = baseInverse_[face] * v;
  wb /= (wb.x + wb.y + wb.z);
  const int ci = std::clamp(static_cast<int>(std::floor(wb.y * f_)), 0, f_ - 1);
  const int cj = std::clamp(static_cast<int>(std::floor(wb.z * f_)), 0, f_ - 1);
  // Candidates: the cell and its neighbours (rounding may put v one cell off); keep the triangle
  // whose smallest weight is largest.
  uint32_t bestTri = 0;
  glm::dvec3 bestW(0.0);
  bestMin = -std::numeric_limits<double>::infinity();
  const uint32_t faceBase = static_cast<uint32_t>(face) * static_cast<uint32_t>(f_ * f_);
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const int i = ci + di, j = cj + dj;
      if (i < 0 || j < 0 || i + j > f_ - 1) continue;
      // Triangles in row j come after rows 0..j-1, which hold sum (2(f-r)-1) = j(2f - j) of them.
      const uint32_t lower = faceBase + static_cast<uint32_t>(j * (2 * f_ - j) + 2 * i);
      for (uint32_t t : {lower, lower + 1}) {
        if (t == lower + 1 && i + j >= f_ - 1) continue;
        const glm::dvec3 w = solve(t, v);
        const double m = minOf(w);
        if (m > bestMin) bestMin = m, bestTri = t, bestW = w;
      }
    }
  DirectionLookup out{};
  out.triangle = bestTri;
  glm::dvec3 w = glm::max(bestW, glm::dvec3(0.0));
  const double sum = w.x + w.y + w.z;
  w = sum > 0.0 ? w / sum : glm::dvec3(1.0, 0.0, 0.0);
  for (int k = 0; k < 3; ++k) {
    const uint32_t d = tris_[bestTri][k];
    out.psf[k] = psfOf_[d];
    out.reversed[k] = reversed_[d];
    out.weight[k] = w[k];
  }
  return out;
}

}  // namespace glcave::vlf
