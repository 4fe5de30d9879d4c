#pragma once
// The logarithmic warp of a frustum with far/near ratio f/n, as the hardware tests build it:
// Eq. 75 with k = f/n - 1 in the normalisation of include/logpsm/hw/raster.h (c0 = -1 / ln(1 + k),
// c1 = -k / (1 + k)).
#include "logpsm/hw/raster.h"

#include <cmath>

namespace logpsm::hw::test_warps {

inline Warp log_warp(double far_over_near) {
  const double k = far_over_near - 1.0;
  return Warp{true, -1.0 / std::log1p(k), -k / (1.0 + k)};
}

}  // namespace logpsm::hw::test_warps
