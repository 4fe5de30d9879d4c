#pragma once
// The logarithmic warp of a frustum with far/near ratio f/n, as the hardware tests build it:
// Eq. 75 with k = f/n - 1 (Warp::from_k: c0 = -1 / ln(1 + k), c1 = -k / (1 + k)).
#include "logpsm/hw/raster.h"

#include <cmath>

namespace logpsm::hw::test_warps {

inline Warp log_warp(double far_over_near) {
  return Warp::from_k(far_over_near - 1.0);
}

}  // namespace logpsm::hw::test_warps
