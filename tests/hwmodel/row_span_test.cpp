// The row-span bounds of the functional traversal (hwmodel/row_span.h) against a brute-force
// scan of the exact integer edge test A i + e >= 0 over a rectangle's columns.
#include "hwmodel/row_span.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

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

// A random span problem for the tests below: sb, a rectangle's columns [c0, c1], row positions up
// to 2^37 (log maps' P exceed 2^31) and one or two edges on each side with |A| up to 2^36 (within
// the int64 edge budget: A c 2^sb < 2^60 for c < 2^13) and |B| < 2^24. Offsets reach 2^40, or with
// `far` half of them 2^60 (r_k far beyond covered_columns4's 2^50, often beyond 2^53); for half
// the edges the offset puts x = -e / A of the first row exactly on a column near the rectangle
// (the case a rounded bound alone gets wrong), with and without the top-left bias.
struct SpanProblem {
  int sb = 0;
  int64_t c0 = 0, c1 = 0;
  std::vector<int64_t> P;
  RowSpanEdges edges;
};
SpanProblem random_span_problem(std::mt19937_64& rng, int rows, bool far) {
  const auto uniform = [&](int64_t lo, int64_t hi) {
    return lo + int64_t(rng() % uint64_t(hi - lo + 1));
  };
  SpanProblem q;
  q.sb = int(uniform(1, 16));
  q.c0 = uniform(0, 8000);
  q.c1 = q.c0 + uniform(0, 63);
  q.P.resize(size_t(rows));
  for (int64_t& p : q.P) p = uniform(0, (int64_t{1} << (rng() & 1 ? 30 : 37)) - 1);
  q.edges.n_left = int(uniform(0, 2));
  q.edges.n_right = int(uniform(q.edges.n_left == 0 ? 1 : 0, 2));
  const auto make = [&](bool left) {
    int64_t A = uniform(1, (int64_t{1} << uniform(1, std::min(36, 60 - 13 - q.sb))) - 1);
    if (!left) A = -A;
    const int64_t B = uniform(-(int64_t{1} << 24) + 1, (int64_t{1} << 24) - 1);
    const int64_t reach = int64_t{1} << (far && (rng() & 1) ? 60 : 40);
    int64_t offset = uniform(-reach, reach);
    if (rng() & 1) {  // x of row P[0] exactly on column m (or one unit off it: the bias)
      const int64_t m = uniform(q.c0 - 3, q.c1 + 3), e = -A * m + uniform(-1, 0);
      offset = e * (int64_t{1} << q.sb) - B * q.P[0] + uniform(0, (int64_t{1} << q.sb) - 1);
    }
    return RowSpanEdge{A, B, offset, 1.0 / double(A)};
  };
  for (int a = 0; a < q.edges.n_left; ++a) q.edges.left[a] = make(true);
  for (int a = 0; a < q.edges.n_right; ++a) q.edges.right[a] = make(false);
  return q;
}

// The covered columns of row P by a scan of every column of [c0, c1] with every edge's exact
// integer test ({1, 0} when none); `far` is set when some r_k of the row is beyond 2^53.
Span scan_row(const SpanProblem& q, int64_t P, bool* far = nullptr) {
  int64_t lo = q.c1 + 1, hi = q.c0 - 1;
  for (int64_t i = q.c0; i <= q.c1; ++i) {
    bool in = true;
    for (const RowSpanEdge* e : {q.edges.left, q.edges.right}) {
      const int n = e == q.edges.left ? q.edges.n_left : q.edges.n_right;
      for (int a = 0; a < n; ++a) {
        const int64_t r = (e[a].B * P + e[a].offset) >> q.sb;
        if (far != nullptr) *far |= r >= (int64_t{1} << 53) || r <= -(int64_t{1} << 53);
        in &= e[a].A * i + r >= 0;
      }
    }
    if (in) {
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
  }
  return lo <= hi ? Span{lo, hi} : Span{1, 0};
}

// [lo, hi] from covered_columns (empty when lo > hi) against the scan's span.
testing::AssertionResult same_span(int64_t lo, int64_t hi, const Span& truth) {
  const bool empty = truth.lo > truth.hi;
  if ((lo > hi) != empty || (!empty && (lo != truth.lo || hi != truth.hi))) {
    return testing::AssertionFailure() << "[" << lo << ", " << hi << "] against the scan's ["
                                       << truth.lo << ", " << truth.hi << "]";
  }
  return testing::AssertionSuccess();
}

// A triangle's span in a row: covered_columns (scalar) and covered_columns4 (four rows in AVX2
// lanes) against the scan.
TEST(RowSpan, CoveredColumnsOfOneAndFourRowsMatchTheIntegerTest) {
#ifdef LOGPSM_HW_ROW_SPAN4
  const bool avx2 = __builtin_cpu_supports("avx2");
#else
  const bool avx2 = false;
#endif
  std::mt19937_64 rng(11u);
  int rows_checked = 0, vector_rows = 0, nonempty = 0, narrow_trials = 0, wide_trials = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const SpanProblem q = random_span_problem(rng, 4, false);
    const int64_t* P = q.P.data();
    int64_t lo4[4] = {}, hi4[4] = {};
    bool lanes = false;
#ifdef LOGPSM_HW_ROW_SPAN4
    const RowSpanLanes fit = covered_columns4_fits(q.edges, *std::min_element(P, P + 4),
                                                   *std::max_element(P, P + 4), q.sb, q.c0, q.c1);
    lanes = avx2 && fit != RowSpanLanes::none;
    if (lanes && fit == RowSpanLanes::narrow)
      covered_columns4<false>(q.edges, P, q.sb, q.c0, q.c1, lo4, hi4);
    if (lanes && fit == RowSpanLanes::wide)
      covered_columns4<true>(q.edges, P, q.sb, q.c0, q.c1, lo4, hi4);
    if (lanes) {  // the wide lanes hold wherever the narrow ones do
      int64_t wide_lo[4] = {}, wide_hi[4] = {};
      covered_columns4<true>(q.edges, P, q.sb, q.c0, q.c1, wide_lo, wide_hi);
      for (int k = 0; k < 4; ++k) {
        ASSERT_EQ(wide_lo[k], lo4[k]) << "trial " << trial << " row " << k;
        ASSERT_EQ(wide_hi[k], hi4[k]) << "trial " << trial << " row " << k;
      }
    }
    narrow_trials += avx2 && fit == RowSpanLanes::narrow;
    wide_trials += avx2 && fit == RowSpanLanes::wide;
#endif
    for (int k = 0; k < 4; ++k) {
      const Span truth = scan_row(q, P[k]);
      int64_t lo = 0, hi = 0;
      covered_columns(q.edges, P[k], q.sb, q.c0, q.c1, lo, hi);
      ASSERT_TRUE(same_span(lo, hi, truth)) << "trial " << trial << " row " << k;
      nonempty += truth.lo <= truth.hi;
      if (lanes) {
        ++vector_rows;
        ASSERT_EQ(lo4[k], lo) << "trial " << trial << " row " << k;
        ASSERT_EQ(hi4[k], hi) << "trial " << trial << " row " << k;
      }
      ++rows_checked;
    }
  }
  EXPECT_EQ(rows_checked, 80000);
  EXPECT_GT(nonempty, 8000);  // not all empty: the exact-integer offsets aim inside
  if (avx2) {
    EXPECT_GT(vector_rows, 30000);  // about half the trials fit the lanes' ranges (|r_k| < 2^50)
    EXPECT_GT(narrow_trials, 500);  // both lane variants ran (993 and most of the rest here)
    EXPECT_GT(wide_trials, 1000);
  }
}

// covered_columns8 (eight rows in AVX-512 lanes) against the scalar covered_columns and the scan,
// over wider ranges than covered_columns4 takes (`far` problems: r_k up to 2^59; beyond 2^53
// int64 -> double rounds, in the lanes as in the scalar cast).
TEST(RowSpan, CoveredColumnsOfEightRowsMatchTheScalarSpans) {
#ifdef LOGPSM_HW_ROW_SPAN4
  if (!(__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")))
    GTEST_SKIP() << "this machine does not run AVX-512 F and DQ";
  std::mt19937_64 rng(13u);
  int rows_checked = 0, nonempty = 0, beyond_four = 0, beyond_2_53 = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const SpanProblem q = random_span_problem(rng, 8, true);
    const int64_t* P = q.P.data();
    beyond_four +=
        covered_columns4_fits(q.edges, *std::min_element(P, P + 8), *std::max_element(P, P + 8),
                              q.sb, q.c0, q.c1) == RowSpanLanes::none;
    alignas(64) int64_t lo8[8], hi8[8];
    covered_columns8(q.edges, P, q.sb, q.c0, q.c1, lo8, hi8);
    for (int k = 0; k < 8; ++k) {
      bool far = false;
      const Span truth = scan_row(q, P[k], &far);
      beyond_2_53 += far;
      int64_t lo = 0, hi = 0;
      covered_columns(q.edges, P[k], q.sb, q.c0, q.c1, lo, hi);
      ASSERT_EQ(lo8[k], lo) << "trial " << trial << " row " << k;
      ASSERT_EQ(hi8[k], hi) << "trial " << trial << " row " << k;
      ASSERT_TRUE(same_span(lo, hi, truth)) << "trial " << trial << " row " << k;
      nonempty += truth.lo <= truth.hi;
      ++rows_checked;
    }
  }
  EXPECT_EQ(rows_checked, 160000);
  EXPECT_GT(nonempty, 16000);
  EXPECT_GT(beyond_four, 5000);   // trials covered_columns4 does not take
  EXPECT_GT(beyond_2_53, 10000);  // rows whose r_k rounds in double
#else
  GTEST_SKIP() << "no AVX-512 copy in this build";
#endif
}

}  // namespace
