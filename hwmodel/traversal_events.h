#pragma once
// The classified hierarchy's events without its texels. The counters of the hierarchical
// traversal (traversal.h, TraversalCounts: per-level classes, the direct paths, the 64-bit
// stepping, the texels tested in partial leaves) depend only on corner tests of the edge
// functions, never on a texel's depth. This file computes them for one triangle in one bin of the
// model's tile size from those corner tests alone, in plain scalar code that reads like the
// hierarchy's specification (docs/hardware-model.md, "Binning and hierarchical traversal").
//
// The rasterizer's counted draws use it beside the functional traversal, which gives the map and
// the texels covered and passed: the counters are then those of the hierarchical walk, exactly
// (tests/hwmodel/raster_test.cpp, CornerTestEventsEqualTheHierarchysWalk, compares them), at close
// to the functional speed.
#include "hwmodel/setup.h"
#include "hwmodel/traversal.h"

#include <cstdint>

namespace logpsm::hw {

// A texel rectangle [col0, col1] x [row0, row1], inclusive.
struct TexelRect {
  int col0 = 0, col1 = -1, row0 = 0, row1 = -1;
};

// Adds the hierarchy's counters of triangle `tri` over its texel box `box` (non-empty), in every
// bin of the model's tile size the box meets, as the counted walk of traversal_kernel.inc counts
// them: triangles_step64, direct_sub_block, direct_block, the bins', blocks' and sub-blocks'
// classes, step64_rects and texels_tested. texels_covered and depth_passed are the traversal's
// and are not touched. `rows` is the row table (P_j per row).
void count_hierarchy_events(const MapLayout& layout, const int64_t* rows, const SetupTriangle& tri,
                            const TexelRect& box, TraversalCounts& counts);

}  // namespace logpsm::hw
