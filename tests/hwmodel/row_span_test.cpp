// The row-span bounds of the functional traversal (hwmodel/row_span.h) against a brute-force
// scan of the exact integer edge test A i + e >= 0 over a rectangle's columns.
#include "hwmodel/row_span.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace {

using namespace logpsm::hw;

struct Span {
  int64_t lo, hi;  // empty when lo > hi
};

// The covered columns of [c0, c1] by brute force.
Span brute_force(int64_t A, int64_t e, int64_t c0, int64_t c1) {
  int64_t lo = c1 + 1, hi = c0 - 1;
  for (int64_t i = c0; i <= c1; ++i) {
    if (A * i + e >= 0) {
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
  }
  return lo <= hi ? Span{lo, hi} : Span{1, 0};
}

Span from_bounds(int64_t A, int64_t e, int64_t c0, int64_t c1) {
  const double x_lo = double(c0) - 2.0, x_hi = double(c1) + 2.0;
  int64_t lo = c0, hi = c1;
  const double x = clamped_bound(e, 1.0 / double(A), x_lo, x_hi);
  if (A > 0) lo = std::max(lo, first_covered_column(A, e, x));
  if (A < 0) hi = std::min(hi, last_covered_column(A, e, x));
  return lo <= hi ? Span{lo, hi} : Span{1, 0};
}

void expect_same(int64_t A, int64_t e, int64_t c0, int64_t c1, int& checked) {
  const Span truth = brute_force(A, e, c0, c1), bounds = from_bounds(A, e, c0, c1);
  ASSERT_EQ(truth.lo, bounds.lo) << "A " << A << " e " << e << " [" << c0 << ", " << c1 << "]";
  ASSERT_EQ(truth.hi, bounds.hi) << "A " << A << " e " << e << " [" << c0 << ", " << c1 << "]";
  ++checked;
}

// Edges through texel centres: e = -A m, so x = m exactly; in double -e (1 / A) lands above or
// below m for some (A, m) (for A = 3, 1/3 rounds down; for 0.6% of A = 256 k, k <= 80, m < 300 the
// product exceeds m), the case a rounded bound alone gets one column wrong. Every A in
// [-700, 700], with and without the top-left bias (e - 1), every m in a 64-column bin and beyond.
TEST(RowSpan, EdgesThroughTexelCentresMatchTheIntegerTest) {
  int checked = 0;
  for (int64_t A = -700; A <= 700; ++A) {
    if (A == 0) continue;
    for (const int64_t c0 : {int64_t{0}, int64_t{1984}}) {
      const int64_t c1 = c0 + 63;
      for (int64_t m = c0 - 4; m <= c1 + 4; ++m) {
        for (const int64_t bias : {0, -1, 1}) expect_same(A, -A * m + bias, c0, c1, checked);
      }
    }
  }
  EXPECT_GT(checked, 1400 * 2 * 72 * 3 - 1);
}

// The fixed-point grid's A = 256 k (texel-centre vertices, 8 subtexel bits) at absolute columns
// up to 8191, and random values over the int64 edge budget (|A| up to 2^40, |e| up to 2^61,
// x far outside the rectangle in both directions).
TEST(RowSpan, GridMultiplesAndRandomValuesMatchTheIntegerTest) {
  int checked = 0;
  for (int64_t k = -200; k <= 200; ++k) {
    if (k == 0) continue;
    const int64_t A = 256 * k;
    for (int64_t m = 0; m < 8192; m += 7) {
      const int64_t c0 = (m / 64) * 64;
      for (const int64_t bias : {0, -1}) expect_same(A, -A * m + bias, c0, c0 + 63, checked);
    }
  }
  std::mt19937_64 rng(5u);
  for (int n = 0; n < 200000; ++n) {
    const int a_bits = int(rng() % 41), e_bits = int(rng() % 62);
    int64_t A = int64_t(rng() >> (64 - a_bits - 1)) + 1;
    if (rng() & 1) A = -A;
    int64_t e = a_bits + 13 >= e_bits && (rng() & 1)
                    ? -A * int64_t(rng() % 8192) + int64_t(rng() % 3) - 1  // near an integer x
                    : int64_t(rng() >> (64 - e_bits - 1));
    if (rng() & 1) e = -e;
    const int64_t c0 = int64_t(rng() % 8192), c1 = c0 + int64_t(rng() % 64);
    expect_same(A, e, c0, c1, checked);
  }
  EXPECT_GT(checked, 400 * 1171 * 2 + 199999);
}

}  // namespace
