#include "logpsm/core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace logpsm {
namespace {

std::array<Vec3, 8> frustum_corners(double n, double f, double half) {
  // A symmetric frustum looking down -z with tan(half angle) = half.
  std::array<Vec3, 8> c;
  const double d[2] = {n, f};
  for (int k = 0; k < 2; ++k) {
    const double h = d[k] * half;
    c[size_t(4 * k + 0)] = {-h, -h, -d[k]};
    c[size_t(4 * k + 1)] = {h, -h, -d[k]};
    c[size_t(4 * k + 2)] = {h, h, -d[k]};
    c[size_t(4 * k + 3)] = {-h, h, -d[k]};
  }
  return c;
}

// Volume of a frustum of a square pyramid: (f^3 - n^3) (2 half)^2 / 3.
TEST(ConvexPolyhedron, FrustumVolumeAndBoxClip) {
  const ConvexPolyhedron f = ConvexPolyhedron::frustum(frustum_corners(1, 10, 0.5));
  EXPECT_NEAR(f.volume(), (1000.0 - 1.0) * 1.0 / 3.0, 1e-9);
  Bounds3 b;
  b.extend({-1, -1, -5});
  b.extend({1, 1, -2});
  // The box [-1,1]^2 x [-5,-2] lies inside the frustum beyond depth 2 (half-width >= 1 there).
  const ConvexPolyhedron clipped = f.intersected(ConvexPolyhedron::box(b));
  EXPECT_NEAR(clipped.volume(), 2 * 2 * 3, 1e-9);
  EXPECT_EQ(clipped.vertices().size(), 8u);
  EXPECT_EQ(clipped.edges().size(), 12u);
}

// A frustum with f/n = 2e7 (near 0.05, far 1e6, as the engine model's glTF camera) clipped to a
// box of size 1000: the far-away intersections of nearly parallel planes must not inflate the
// clipping tolerance (they once emptied the body).
TEST(ConvexPolyhedron, ClipsHugeFrustumToSmallBox) {
  const ConvexPolyhedron f = ConvexPolyhedron::frustum(frustum_corners(0.05, 1e6, 0.6));
  Bounds3 b;
  b.extend({-300, -200, -1500});
  b.extend({300, 100, -900});
  const ConvexPolyhedron body = f.intersected(ConvexPolyhedron::box(b));
  ASSERT_FALSE(body.empty());
  EXPECT_NEAR(body.volume(), 600.0 * 300.0 * 600.0, 1e-6 * 600.0 * 300.0 * 600.0);
  for (const Vec3& v : body.vertices()) {
    EXPECT_GE(v.x, -300 - 1e-6);
    EXPECT_LE(v.z, -900 + 1e-6);
  }
}

TEST(ConvexPolyhedron, ClippingAwayEverythingIsEmpty) {
  const ConvexPolyhedron f = ConvexPolyhedron::frustum(frustum_corners(1, 10, 0.5));
  EXPECT_TRUE(f.clipped(Plane::through({0, 0, -20}, {0, 0, 1})).empty());
  EXPECT_EQ(f.clipped(Plane::through({0, 0, -20}, {0, 0, -1})).vertices().size(), 8u);
}

}  // namespace
}  // namespace logpsm
