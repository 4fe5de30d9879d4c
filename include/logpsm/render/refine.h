#pragma once
// Refining the comparison with truth around mismatching pixels (docs/outputs.md): the eye
// frame's edge distance supersampled in image space, and a probe of true visibility within one
// texel in shadow-map space.
#include "logpsm/render/frame.h"

namespace logpsm {

// Refines the comparison with truth for mismatching pixels (see ShadowSettings):
//  1. image space: a pixel farther than edge_radius from a pixel-level edge gets primary rays on
//     a 1/4-pixel grid within edge_radius; its edge distance drops to the nearest sample whose
//     truth differs (shadows thinner than a pixel fall between pixel centres);
//  2. shadow-map space: shadow rays from points on the pixel's surface plane whose map position
//     is within one texel of the pixel's; if any differs from the pixel's truth, the mismatch is
//     within one texel of a true visibility change (aliasing), even where that change is hidden
//     from the eye (behind the occluder).
// Mismatching pixels are refined in pixel order while their samples and probes fit in
// settings.refine_ray_budget; out.refinement_rays counts them (196 samples and 26 probes per
// pixel at edge_radius 2). Fewer rays are cast, with the same answers: neighbouring pixels'
// samples lie on one 1/4-pixel lattice and each lattice point is traced once, and a pixel's
// probes stop at the first that differs (the texel centre, for most).
// Reads out.lit, out.plan, out.row_p, out.partition and out.edge_distance (the eye frame's);
// writes out.edge_distance, out.within_texel, out.refined_pixels, out.refinement_rays and
// out.refinement_complete.
void refine_mismatches(const EyeFrame& eye, const ShadowSettings& settings, AlgorithmFrame& out);

}  // namespace logpsm
