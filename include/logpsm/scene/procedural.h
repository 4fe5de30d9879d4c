#pragma once
// Procedural scenes, created by name from a small registry (Mitsuba-style: an unknown name is an
// error that lists the valid ones), their default views, and the default view for a glTF file
// that carries no camera.
//
// Every generator is a pure function of its seed: the same seed gives bit-identical triangles on
// every platform. That is why the generators draw raw 64-bit words from std::mt19937_64 (whose
// output sequence the C++ standard fixes) and map them to numbers themselves, never through
// std::uniform_*_distribution (whose results differ between standard libraries), and why they
// use no trigonometry (libm results may differ in the last bit).
#include "logpsm/scene/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace logpsm {

// The project's default scene, after the paper's town (Sec. 7, Fig. 12: "the viewer is positioned
// below a tree in a town scene", f/n = 1000, theta = 30 degrees). A ground plane at y = 0 with a
// grid of streets (9 m roads, 54 m pitch) and blocks raised 0.15 m as sidewalk slabs (their edges
// are the kerbs); most blocks carry box buildings of 4-40 m on 1-9 lots, some rooftop boxes and
// setback towers; the rest are parks with trees. Street lights (0.15 m poles, 5 m tall, with an
// arm over the road) and street trees (trunk box plus an octahedral canopy) line the sidewalks.
// The town extends about 600 m from the default eye in every direction, beyond the far plane of
// default_view("town"); next to that eye stand a street light, a tree and a kerb, and the block
// to its right is always a park, so shadows fall on the street from the near plane on.
// About 155k triangles (154,460 for seed 0; procedural_test.cpp checks 50k-200k).
Scene make_town(uint64_t seed);

// The small scene for tests: a 100 m x 100 m ground plane (8 triangles, y = 0, centred on the
// origin) and 5-9 poles (boxes 0.3 m wide, 3-6 m tall) placed where default_view("plane-poles")
// sees each of them whole, at least 12 m from its eye.
Scene make_plane_poles(uint64_t seed);

// A deep street canyon for shadows on architecture: grazing light, walls edge-on to the light,
// thin casters far from and close to the eye. Everything is an axis-aligned box (every face
// perpendicular to x, y or z) but the ground (upward 80 m x 40 m quads at y = 0, |x| <= 40 m).
// A straight 14 m road (|x| <= 7 m) runs 2 km along -z, from z = 20 m to z = -1980 m, between
// 0.15 m sidewalk slabs 4 m wide (their road-side edges are the kerbs) and two rows of box
// buildings fronting the building line |x| = 11 m (a fifth of them set back 1-3 m): lots 8-30 m
// long, 10-20 m deep, 6-40 m high (mostly low), a 1-4 m alley after about a third of them, some
// setback towers and roof boxes. A 20-35 m building across the street closes it at
// z = -1980 m (1980 m ahead of the default eye, inside its 2000 m far plane). Street lights in
// pairs every 32 m from z = -8 m (0.15 m poles 5-8 m tall, 0.6 m behind the kerb, a 1.5 m arm
// over the road), 0.05 m wires across the street between the poles of a pair, along each side
// from pole to pole (4.75 m high) and between the buildings' fronts every 48 m (8-12 m high,
// where both fronts stand higher). Two arcades: 0.4 m columns every 4 m on the kerb side of the
// sidewalk under a 0.3 m roof slab at 4.5 m that reaches into the fronts, on the right for
// z in [-224, -24] m (just ahead of the default eye) and on the left for z in [-900, -700] m;
// no street lights stand there. About 10k triangles (procedural_test.cpp checks 5k-20k);
// generating takes a few milliseconds.
Scene make_street(uint64_t seed);

// Creates a procedural scene by name ("town", "plane-poles", "street"); throws InputError listing
// the valid names for any other name.
Scene make_procedural(const std::string& name, uint64_t seed);
bool is_procedural_name(const std::string& name);
std::vector<std::string> procedural_names();

// The default camera of a procedural scene (throws InputError for other names). All have a
// 60 degree vertical field of view and a 512 x 512 image; town and plane-poles f/n = 1000, as in
// the paper's Fig. 12, street f/n = 40000.
//   town:        eye (3.2, 1.7, 0) on the road 1.3 m left of the kerb, looking down the street
//                along direction (0, -0.1, -1) (normalised; 5.7 degrees below the horizon),
//                up (0, 1, 0) made orthogonal to it, near 0.5 m, far 500 m.
//   plane-poles: eye (-40, 2, 40) near a corner of the plane, looking at (0, 0.5, 0),
//                up (0, 1, 0) made orthogonal, near 0.15 m, far 150 m.
//   street:      eye (4.5, 1.7, 0) on the road 2.5 m left of the right kerb, 20 m from the street's
//                start (the first street light stands 8 m ahead, 3.1 m to the right), looking down
//                the street along exactly (0, 0, -1) with up (0, 1, 0): level, so the building
//                fronts (planes x = const) are parallel to the view's vertical plane; near 0.05 m,
//                far 2000 m.
// data/views/town-default.json, plane-poles-*.json and street-*.json hold the same cameras.
View default_view(const std::string& scene_name);

// The default view of a model without a camera (a glTF file): the whole model in view, seen from
// a ground-level-ish eye across the model. Exactly: with c = bounds.centre(), e = bounds.extent()
// and r = |e| / 2 (the radius of the bounding sphere about c), and the View defaults for the field
// of view (60 degrees) and image (512 x 512), let alpha be the smaller of the vertical and
// horizontal half-angles and d = r / sin(alpha). The eye is at height lo.y + e.y / 4 (a quarter of
// the way up the bounds), above c in x, and on the +z side at distance d from c:
//   eye = (c.x, lo.y + e.y/4, c.z + sqrt(d^2 - (e.y/4)^2)),
// which is outside the bounds (d >= r). forward = normalize(c - eye), so the bounding sphere just
// fits the view cone; up = (0, 1, 0) made orthogonal to forward. far = 1.01 times the largest depth
// (distance along forward) of the eight bounds corners; near = far / 1000.
// Throws InputError when the bounds are empty, non-finite or a single point.
View fit_view_to_bounds(const Bounds3& bounds);

// Builders the generators use, public so that tests elsewhere can build small scenes the same
// way. They append to positions and triangles and leave bounds alone (call compute_bounds()).
// A closed axis-aligned box: 8 vertices, 12 triangles, counter-clockwise seen from outside.
void append_box(Scene& scene, const Vec3& lo, const Vec3& hi);
// A closed octahedron with vertices centre +- (rx * axis_x), +- (ry * y), +- (rz * axis_z), where
// axis_x is the unit horizontal vector (cos_yaw, 0, sin_yaw) and axis_z = (-sin_yaw, 0, cos_yaw):
// 6 vertices, 8 triangles, counter-clockwise seen from outside.
void append_octahedron(Scene& scene, const Vec3& centre, double rx, double ry, double rz,
                       double cos_yaw, double sin_yaw);
// The planar quad a, b, c, d (counter-clockwise seen from the side its normal points to): 2
// triangles (a, b, c) and (a, c, d).
void append_quad(Scene& scene, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace logpsm
