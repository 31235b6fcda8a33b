#include "vlfplugin/directions.h"

#include <cmath>

#include <gtest/gtest.h>

namespace glcave::vlf {
namespace {

void expectGoodWeights(const DirectionLookup& l) {
  double sum = 0.0;
  for (double w : l.weight) {
    EXPECT_TRUE(std::isfinite(w));
    EXPECT_GE(w, 0.0);
    sum += w;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

// The weights reproduce v: sum w_k d_k is parallel to v.
void expectReproduces(const DirectionSet& ds, const DirectionLookup& l, glm::dvec3 v) {
  glm::dvec3 r(0.0);
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 d = ds.psfDirection(l.psf[k]) * (l.reversed[k] ? -1.0 : 1.0);
    r += l.weight[k] * d;
  }
  EXPECT_GT(glm::dot(glm::normalize(r), glm::normalize(v)), 1.0 - 1e-12);
}

TEST(VlfDirections, Counts) {
  for (int f : {1, 2, 4, 8, 16}) {
    DirectionSet ds(f);
    EXPECT_EQ(ds.directions().size(), size_t(10 * f * f + 2)) << f;
    EXPECT_EQ(ds.psfCount(), size_t(5 * f * f + 1)) << f;
    EXPECT_EQ(ds.triangles().size(), size_t(20 * f * f)) << f;
    for (size_t p = 0; p < ds.psfCount(); ++p)
      EXPECT_TRUE(DirectionSet::psfRepresentative(ds.psfDirection(p)));
    for (const auto& d : ds.directions()) EXPECT_NEAR(glm::length(d), 1.0, 1e-14);
  }
}

TEST(VlfDirections, LookupRandomDirectionsReproduces) {
  DirectionSet ds(8);
  uint64_t s = 12345;
  auto rnd = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  };
  for (int k = 0; k < 2000; ++k) {
    glm::dvec3 v(rnd(), rnd(), rnd());
    if (glm::length(v) < 1e-3) continue;
    const auto l = ds.lookup(v);
    expectGoodWeights(l);
    expectReproduces(ds, l, v);
  }
}

TEST(VlfDirections, ExactlyOnAVertex) {
  DirectionSet ds(4);
  for (uint32_t i = 0; i < ds.directions().size(); ++i) {
    const auto l = ds.lookup(ds.directions()[i]);
    expectGoodWeights(l);
    double best = 0.0;
    int at = -1;
    for (int k = 0; k < 3; ++k)
      if (l.weight[k] > best) best = l.weight[k], at = k;
    ASSERT_GE(at, 0);
    EXPECT_NEAR(best, 1.0, 1e-12) << i;
    EXPECT_EQ(l.psf[at], ds.psfOf(i));
    EXPECT_EQ(l.reversed[at], ds.isReversed(i));
  }
}

TEST(VlfDirections, ExactlyOnAnEdge) {
  DirectionSet ds(4);
  for (const auto& t : ds.triangles()) {
    const glm::dvec3 v = ds.directions()[t[0]] + ds.directions()[t[1]];  // great-circle midpoint
    const auto l = ds.lookup(v);
    expectGoodWeights(l);
    expectReproduces(ds, l, v);
    double smallest = 1.0;
    for (double w : l.weight) smallest = std::min(smallest, w);
    EXPECT_LT(smallest, 1e-12);  // on the edge: the third weight is zero
  }
}

TEST(VlfDirections, AtTheHemisphereFold) {
  DirectionSet ds(4);
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    const glm::dvec3 v(std::cos(a), std::sin(a), 0.0);  // z == 0 exactly
    const auto l = ds.lookup(v);
    expectGoodWeights(l);
    expectReproduces(ds, l, v);
    const auto back = ds.lookup(-v);  // the antipode uses the same PSFs, reversed
    expectGoodWeights(back);
    expectReproduces(ds, back, -v);
  }
  // Fold directions of the set itself (icosahedron vertices at z = 0) pair up consistently.
  int onFold = 0;
  for (uint32_t i = 0; i < ds.directions().size(); ++i)
    if (ds.directions()[i].z == 0.0) {
      ++onFold;
      const glm::dvec3 p = ds.psfDirection(ds.psfOf(i));
      EXPECT_NEAR(glm::dot(p, ds.directions()[i]), ds.isReversed(i) ? -1.0 : 1.0, 1e-12);
    }
  EXPECT_GT(onFold, 0);
}

}  // namespace
}  // namespace glcave::vlf
