#pragma once
// The exact span of columns one edge covers in one row (traversal_kernel.inc, row_spans): edge k
// covers column i of row j iff A_k i + e_k >= 0 (e_k = r_k(j), traversal.cpp), a half-line bounded
// at x = -e_k / A_k. In double, x = -e_k (1 / A_k) is within 2^-31 of the true value for
// |x| < 2^20 (one rounding of 1 / A_k, one of the product, e_k exact below 2^53 and relative error
// below 2^-51 above) and far outside any map otherwise; it is clamped to [x_lo, x_hi], two columns
// beyond the rectangle on either side. The rounded bound n is then at most one column from the
// true one, which two exact integer tests settle, because coverage is monotonic along the row.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace logpsm::hw {

// x = clamp(-e (1 / A), x_lo, x_hi) in double.
inline double clamped_bound(int64_t e, double inverse_a, double x_lo, double x_hi) {
  return std::clamp(-double(e) * inverse_a, x_lo, x_hi);
}
// From x = clamped_bound(e, 1 / A, ...): for A > 0 the first column i with A i + e >= 0, for
// A < 0 the last. Columns outside the clamp window [x_lo + 1, x_hi - 1] come back as any value on
// the correct side of it (the caller intersects with its rectangle). The two exact tests run for
// every x, not only for those near an integer: a branch to skip them would depend on the data
// (edges through texel centres, clamped values) and mispredict more than the tests cost.
inline int64_t first_covered_column(int64_t A, int64_t e, double x) {
  const int64_t n = int64_t(std::ceil(x));
  return n - 1 + int64_t(A * (n - 1) + e < 0) + int64_t(A * n + e < 0);
}
inline int64_t last_covered_column(int64_t A, int64_t e, double x) {
  const int64_t n = int64_t(std::floor(x));
  return n + 1 - int64_t(A * (n + 1) + e < 0) - int64_t(A * n + e < 0);
}

}  // namespace logpsm::hw
