#include "logpsm/scene/procedural.h"

#include "logpsm/core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

namespace logpsm {
namespace {

// Numbers from raw mt19937_64 words (the standard fixes that sequence), mapped by hand so that
// every standard library gives the same scene.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1): the top 53 bits as a double, exactly.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  // Uniform integer in [0, n) (the bias of the product for n << 2^53 is far below anything a
  // scene could show).
  int below(int n) { return std::min(n - 1, int(uniform() * n)); }
  bool chance(double p) { return uniform() < p; }
  // A horizontal yaw as (cos, sin) without trigonometry: the rational parametrisation
  // ((1 - t^2), 2t) / (1 + t^2) with t = tan(yaw / 2); |t| <= tan(22.5 deg) covers +-45 degrees,
  // all an octahedron with rx = rz can tell apart.
  std::array<double, 2> yaw() {
    const double t = uniform(-0.41421356237309503, 0.41421356237309503);
    const double s = 1.0 + t * t;
    return {(1.0 - t * t) / s, 2.0 * t / s};
  }

 private:
  std::mt19937_64 engine_;
};

// SplitMix64 finaliser (Steele et al. 2014): mixes the scene seed with a block's grid
// coordinates so that each block draws from its own stream and a change to one kind of object
// does not reshuffle the whole town.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
uint64_t block_seed(uint64_t seed, int i, int k) {
  return mix(mix(mix(seed) ^ uint64_t(uint32_t(i))) ^ (uint64_t(uint32_t(k)) << 1));
}

uint32_t add_vertex(Scene& scene, const Vec3& p) {
  scene.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  return uint32_t(scene.positions.size() - 1);
}

// --- town ---------------------------------------------------------------------------------

constexpr double kPitch = 54.0;       // street centre line to street centre line
constexpr double kRoadHalf = 4.5;     // half of the 9 m road, kerb to kerb
constexpr double kSidewalk = 2.5;     // kerb to the building line
constexpr double kKerbHeight = 0.15;  // the sidewalk slab's height
// Blocks i in [-N, N-1] along x (streets at x = i * pitch), k in [-N, N] along z (cross streets
// at z = (k + 1/2) * pitch): the town reaches 594 m along x and 621 m along z from the origin.
constexpr int kHalfBlocks = 11;

// The casters placed by hand next to the default eye (3.2, 1.7, 0), which looks along -z: a
// street light 4 m ahead and 1.8 m to the right, and a tree 10 m ahead; both on the sidewalk.
constexpr Vec3 kHeroPole{5.0, 0.0, -4.0};
constexpr Vec3 kHeroTree{6.0, 0.0, -10.0};
// Generated street furniture closer than this to a hand-placed caster is left out.
constexpr double kHeroClearance = 7.5;

// A 5 m street light: a 0.15 m pole and a 1.4 m arm over the road (outward: unit, axis-aligned).
void append_street_light(Scene& scene, const Vec3& base, const Vec3& outward) {
  constexpr double kHalfWidth = 0.075, kHeight = 5.0, kArm = 1.4, kArmHalf = 0.05;
  append_box(scene, base + Vec3(-kHalfWidth, 0, -kHalfWidth),
             base + Vec3(kHalfWidth, kHeight, kHalfWidth));
  const Vec3 a = base + Vec3(0, kHeight - 0.2, 0);
  const Vec3 b = a + kArm * outward;
  append_box(scene, glm::min(a, b) - Vec3(kArmHalf), glm::max(a, b) + Vec3(kArmHalf));
}

void append_tree(Scene& scene, const Vec3& base, double trunk_height, double trunk_half_width,
                 double canopy_radius, double canopy_half_height, std::array<double, 2> yaw) {
  append_box(scene, base + Vec3(-trunk_half_width, 0, -trunk_half_width),
             base + Vec3(trunk_half_width, trunk_height, trunk_half_width));
  // The canopy's lower tip sinks into the trunk so the tree has no gap.
  const Vec3 centre = base + Vec3(0, trunk_height + 0.8 * canopy_half_height, 0);
  append_octahedron(scene, centre, canopy_radius, canopy_half_height, canopy_radius, yaw[0],
                    yaw[1]);
}

void append_random_tree(Scene& scene, Rng& rng, const Vec3& base) {
  const double trunk = rng.uniform(2.2, 3.5);
  const double radius = rng.uniform(1.6, 3.0);
  append_tree(scene, base, trunk, rng.uniform(0.12, 0.22), radius, radius * rng.uniform(0.7, 1.0),
              rng.yaw());
}

bool near_hero(const Vec3& p) {
  // Squared distances: only correctly rounded operations, so the same objects are left out
  // everywhere (std::hypot is not required to round correctly).
  auto horizontal2 = [](const Vec3& a, const Vec3& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.z - b.z) * (a.z - b.z);
  };
  constexpr double kClearance2 = kHeroClearance * kHeroClearance;
  return horizontal2(p, kHeroPole) < kClearance2 || horizontal2(p, kHeroTree) < kClearance2;
}

// Buildings of 4-40 m on 1-3 x 1-3 lots of the 40 m x 40 m area inside the sidewalks.
void append_buildings(Scene& scene, Rng& rng, double x0, double z0, double size) {
  auto splits = [&](int n) {
    std::vector<double> edges(size_t(n) + 1);
    for (int j = 0; j <= n; ++j) {
      const double jitter = (j == 0 || j == n) ? 0.0 : rng.uniform(-0.15, 0.15) / n;
      edges[size_t(j)] = size * (double(j) / n + jitter);
    }
    return edges;
  };
  const std::vector<double> xs = splits(1 + rng.below(3));
  const std::vector<double> zs = splits(1 + rng.below(3));
  for (size_t a = 0; a + 1 < xs.size(); ++a) {
    for (size_t b = 0; b + 1 < zs.size(); ++b) {
      const double gap = rng.uniform(0.3, 1.5);
      Vec3 lo(x0 + xs[a] + gap, 0.0, z0 + zs[b] + gap);
      Vec3 hi(x0 + xs[a + 1] - gap, 0.0, z0 + zs[b + 1] - gap);
      const double u = rng.uniform();
      const double height = 4.0 + 36.0 * u * u;  // mostly low, a few towers
      if (height > 16.0 && rng.chance(0.35)) {
        // A setback tower on a podium.
        const double podium = height * rng.uniform(0.45, 0.75);
        const double inset = rng.uniform(1.5, 4.0);
        append_box(scene, lo, Vec3(hi.x, podium, hi.z));
        if (hi.x - lo.x > 2 * inset + 3.0 && hi.z - lo.z > 2 * inset + 3.0) {
          lo += Vec3(inset, 0, inset);
          hi -= Vec3(inset, 0, inset);
        }
        append_box(scene, Vec3(lo.x, podium, lo.z), Vec3(hi.x, height, hi.z));
      } else {
        append_box(scene, lo, Vec3(hi.x, height, hi.z));
      }
      if (rng.chance(0.3)) {
        // A stair or machine housing on the roof.
        const double w = std::min(rng.uniform(2.0, 4.0), 0.5 * std::min(hi.x - lo.x, hi.z - lo.z));
        const double px = rng.uniform(lo.x, hi.x - w), pz = rng.uniform(lo.z, hi.z - w);
        append_box(scene, Vec3(px, height, pz),
                   Vec3(px + w, height + rng.uniform(1.5, 3.0), pz + w));
      }
    }
  }
}

void append_park(Scene& scene, Rng& rng, double x0, double z0, double size) {
  const int trees = 14 + rng.below(11);
  for (int t = 0; t < trees; ++t) {
    append_random_tree(
        scene, rng,
        Vec3(rng.uniform(x0 + 3, x0 + size - 3), 0, rng.uniform(z0 + 3, z0 + size - 3)));
  }
}

// Street lights and trees along the four kerbs of a block's slab [lo, hi] (y ignored).
void append_street_furniture(Scene& scene, Rng& rng, const Vec3& lo, const Vec3& hi) {
  struct Side {
    Vec3 start, along, inward;
  };
  const double length = hi.x - lo.x;  // slabs are square
  const std::array<Side, 4> sides{{{Vec3(lo.x, 0, lo.z), Vec3(0, 0, 1), Vec3(1, 0, 0)},
                                   {Vec3(hi.x, 0, lo.z), Vec3(0, 0, 1), Vec3(-1, 0, 0)},
                                   {Vec3(lo.x, 0, lo.z), Vec3(1, 0, 0), Vec3(0, 0, 1)},
                                   {Vec3(lo.x, 0, hi.z), Vec3(1, 0, 0), Vec3(0, 0, -1)}}};
  for (const Side& side : sides) {
    const Vec3 light = side.start + 0.5 * length * side.along + 0.5 * side.inward;
    if (!near_hero(light)) append_street_light(scene, light, -side.inward);
    for (double t : {8.0, length - 8.0}) {
      const bool planted = rng.chance(0.6);  // drawn always, so the stream does not depend on it
      const Vec3 tree = side.start + t * side.along + 1.3 * side.inward;
      if (planted && !near_hero(tree)) append_random_tree(scene, rng, tree);
    }
  }
}

// --- street ------------------------------------------------------------------------------------

// The street runs along -z: the road between x = -kStreetRoadHalf and +kStreetRoadHalf, a raised
// sidewalk of kStreetSidewalk on each side, the building line at |x| = kStreetBuildingLine, from
// z = kStreetStart (20 m behind the default eye) to z = kStreetEnd, where a cross building closes
// the canyon.
constexpr double kStreetRoadHalf = 7.0;  // 14 m road, kerb to kerb
constexpr double kStreetSidewalk = 4.0;
constexpr double kStreetBuildingLine = kStreetRoadHalf + kStreetSidewalk;  // 11 m
constexpr double kStreetStart = 20.0;
constexpr double kStreetEnd = -1980.0;
constexpr double kStreetEndDepth = 15.0;    // the closing building, z in [end - 15, end]
constexpr double kStreetGroundHalf = 40.0;  // the ground, |x| <= 40 m, beyond every building
constexpr double kStreetSegment = 40.0;     // ground quads and sidewalk slabs, along z
constexpr double kStreetPoleX = kStreetRoadHalf + 0.6;  // pole centres, 0.6 m behind the kerb
constexpr double kStreetPoleFirst = -8.0;               // the first pole pair, 8 m ahead
constexpr double kStreetPolePitch = 32.0;
constexpr double kStreetAlongWireY = 4.75;  // wires along the street, below the lowest pole top
constexpr double kStreetWire = 0.05;        // wire cross-section, 0.05 m x 0.05 m

// An arcade: columns along the kerb side of a sidewalk under a roof slab that reaches into the
// buildings' fronts (which the generator keeps on the building line along its length).
struct Arcade {
  double side;    // -1: left (x < 0), +1: right
  double z_near;  // the end nearer the eye (larger z)
  double z_far;
};
constexpr std::array<Arcade, 2> kStreetArcades{{{1.0, -24.0, -224.0}, {-1.0, -700.0, -900.0}}};
constexpr double kArcadePitch = 4.0, kArcadeColumnHalf = 0.2,
                 kArcadeColumnX = kStreetRoadHalf + 0.6;
constexpr double kArcadeRoofLow = 4.5, kArcadeRoofHigh = 4.8, kArcadeBay = 20.0;

// Whether the stretch [z_lo, z_hi] of side `side` lies within an arcade (with `margin`).
bool in_arcade(double side, double z_lo, double z_hi, double margin) {
  return std::any_of(kStreetArcades.begin(), kStreetArcades.end(), [&](const Arcade& a) {
    return a.side == side && z_lo < a.z_near + margin && z_hi > a.z_far - margin;
  });
}

// A box from two corners in any order.
void append_box_between(Scene& scene, const Vec3& a, const Vec3& b) {
  append_box(scene, glm::min(a, b), glm::max(a, b));
}

// One building on the street: its lot along z, its front's distance from the centre line and the
// front's height.
struct StreetLot {
  double z_lo, z_hi, front, height;
};

// The buildings of one side (side = -1 left, +1 right), lot after lot from the start of the
// street to the closing building: lots 8-30 m long with a 1-4 m alley after about a third of
// them, 10-20 m deep, 6-40 m high (mostly low), a few set back 1-3 m from the building line
// (never along an arcade), some with a setback tower or a roof box.
std::vector<StreetLot> append_street_buildings(Scene& scene, Rng& rng, double side) {
  std::vector<StreetLot> lots;
  double z = kStreetStart;
  while (z > kStreetEnd + 8.0) {
    const double length = std::min(rng.uniform(8.0, 30.0), z - kStreetEnd);
    const double gap = rng.chance(0.35) ? rng.uniform(1.0, 4.0) : 0.0;
    const double depth = rng.uniform(10.0, 20.0);
    const double u = rng.uniform();
    const double height = 6.0 + 34.0 * u * u;
    const bool set_back = rng.chance(0.2);
    const double setback = rng.uniform(1.0, 3.0);  // drawn always: the stream stays aligned
    const double tower = rng.uniform(), podium = rng.uniform(0.45, 0.75),
                 inset = rng.uniform(1.5, 4.0);
    const double roof_box = rng.uniform(), roof_w = rng.uniform(2.0, 4.0), roof_u = rng.uniform(),
                 roof_v = rng.uniform(), roof_h = rng.uniform(1.5, 3.0);

    const double z_hi = z, z_lo = z - length;
    z = z_lo - gap;
    const double front =
        kStreetBuildingLine + (set_back && !in_arcade(side, z_lo, z_hi, 1.0) ? setback : 0.0);
    const double x_front = side * front, x_back = side * (front + depth);
    const Vec3 lo(std::min(x_front, x_back), 0.0, z_lo), hi(std::max(x_front, x_back), 0.0, z_hi);
    if (height > 16.0 && tower < 0.35 && hi.x - lo.x > 2 * inset + 3.0 &&
        hi.z - lo.z > 2 * inset + 3.0) {
      // A setback tower on a podium: the front stands as high as the podium.
      const double podium_height = height * podium;
      append_box(scene, lo, Vec3(hi.x, podium_height, hi.z));
      append_box(scene, Vec3(lo.x + inset, podium_height, lo.z + inset),
                 Vec3(hi.x - inset, height, hi.z - inset));
      lots.push_back({z_lo, z_hi, front, podium_height});
      continue;
    }
    append_box(scene, lo, Vec3(hi.x, height, hi.z));
    lots.push_back({z_lo, z_hi, front, height});
    if (roof_box < 0.3) {
      // A stair or machine housing on the roof.
      const double w = std::min(roof_w, 0.5 * std::min(hi.x - lo.x, hi.z - lo.z));
      const double px = lo.x + roof_u * (hi.x - lo.x - w), pz = lo.z + roof_v * (hi.z - lo.z - w);
      append_box(scene, Vec3(px, height, pz), Vec3(px + w, height + roof_h, pz + w));
    }
  }
  return lots;
}

// A street light: a 0.15 m pole of `height` and a 1.5 m arm over the road (outward: unit,
// axis-aligned), 0.1 m thick, 0.2 m below the top.
void append_street_pole(Scene& scene, const Vec3& base, double height, const Vec3& outward) {
  constexpr double kHalfWidth = 0.075, kArm = 1.5, kArmHalf = 0.05;
  append_box(scene, base + Vec3(-kHalfWidth, 0, -kHalfWidth),
             base + Vec3(kHalfWidth, height, kHalfWidth));
  const Vec3 a = base + Vec3(0, height - 0.2, 0);
  append_box_between(scene, a - Vec3(kArmHalf), a + kArm * outward + Vec3(kArmHalf));
}

// The lot of `lots` whose length contains [z - margin, z + margin], if any.
const StreetLot* lot_at(const std::vector<StreetLot>& lots, double z, double margin) {
  for (const StreetLot& lot : lots) {
    if (lot.z_lo <= z - margin && lot.z_hi >= z + margin) return &lot;
  }
  return nullptr;
}

// --- plane-poles -------------------------------------------------------------------------------

// Whether the view sees p within the half-angle whose tangent is tan_half_fov (vertically; times
// the aspect horizontally) at a depth within [near, far]. Written out with the view's basis so
// that it does not depend on the matrices under test; the caller passes the tangent so that no
// libm result (which may differ in the last bit between platforms) decides what is placed.
bool sees(const View& view, const Vec3& p, double tan_half_fov) {
  const Vec3 f = glm::normalize(view.forward);
  const Vec3 r = glm::normalize(glm::cross(f, view.up));
  const Vec3 u = glm::cross(r, f);
  const Vec3 d = p - view.eye;
  const double depth = glm::dot(d, f);
  const double ty = tan_half_fov;
  return depth >= view.near && depth <= view.far && std::abs(glm::dot(d, u)) <= depth * ty &&
         std::abs(glm::dot(d, r)) <= depth * ty * view.aspect();
}

View make_view(const Vec3& eye, const Vec3& forward, double near, double far) {
  View view;
  view.eye = eye;
  view.forward = glm::normalize(forward);
  view.up = glm::normalize(Vec3(0, 1, 0) - view.forward.y * view.forward);
  view.fov_y = 60.0 * (std::numbers::pi / 180.0);
  view.near = near;
  view.far = far;
  view.width = 512;
  view.height = 512;
  return view;
}

struct ProceduralEntry {
  const char* name;
  Scene (*make)(uint64_t seed);
};
constexpr std::array<ProceduralEntry, 3> kProcedural{
    {{"town", &make_town}, {"plane-poles", &make_plane_poles}, {"street", &make_street}}};

std::string valid_names() {
  std::string names;
  for (const ProceduralEntry& entry : kProcedural) {
    names += std::string(names.empty() ? "" : ", ") + "\"" + entry.name + "\"";
  }
  return names;
}

}  // namespace

void append_quad(Scene& scene, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const uint32_t ia = add_vertex(scene, a), ib = add_vertex(scene, b), ic = add_vertex(scene, c),
                 id = add_vertex(scene, d);
  scene.triangles.emplace_back(ia, ib, ic);
  scene.triangles.emplace_back(ia, ic, id);
}

void append_box(Scene& scene, const Vec3& lo, const Vec3& hi) {
  // Corner v has x from bit 0, y from bit 1, z from bit 2 (0: lo, 1: hi).
  const uint32_t base = uint32_t(scene.positions.size());
  for (int v = 0; v < 8; ++v) {
    add_vertex(scene, Vec3(v & 1 ? hi.x : lo.x, v & 2 ? hi.y : lo.y, v & 4 ? hi.z : lo.z));
  }
  // Each face counter-clockwise seen from outside (its outward normal towards the viewer).
  constexpr std::array<std::array<uint32_t, 4>, 6> faces{{
      {0, 4, 6, 2},  // -x
      {1, 3, 7, 5},  // +x
      {0, 1, 5, 4},  // -y
      {2, 6, 7, 3},  // +y
      {0, 2, 3, 1},  // -z
      {4, 5, 7, 6},  // +z
  }};
  for (const auto& f : faces) {
    scene.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    scene.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

void append_octahedron(Scene& scene, const Vec3& centre, double rx, double ry, double rz,
                       double cos_yaw, double sin_yaw) {
  const Vec3 ax(cos_yaw, 0, sin_yaw), az(-sin_yaw, 0, cos_yaw);
  const uint32_t base = uint32_t(scene.positions.size());
  add_vertex(scene, centre + rx * ax);         // 0: +x
  add_vertex(scene, centre - rx * ax);         // 1: -x
  add_vertex(scene, centre + Vec3(0, ry, 0));  // 2: +y
  add_vertex(scene, centre - Vec3(0, ry, 0));  // 3: -y
  add_vertex(scene, centre + rz * az);         // 4: +z
  add_vertex(scene, centre - rz * az);         // 5: -z
  // (ax, y, az) is right-handed (ax x y = az), so (+x, +y, +z) is counter-clockwise from outside;
  // each octant's triangle follows by flipping an even or odd number of axes.
  constexpr std::array<std::array<uint32_t, 3>, 8> faces{{
      {0, 2, 4},
      {4, 2, 1},
      {1, 2, 5},
      {5, 2, 0},  // upper half
      {0, 4, 3},
      {4, 1, 3},
      {1, 5, 3},
      {5, 0, 3},  // lower half
  }};
  for (const auto& f : faces) scene.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
}

Scene make_town(uint64_t seed) {
  Scene scene;
  scene.name = "town";
  const int n = kHalfBlocks;

  // Ground: one quad per street cell, so no triangle spans the whole town, one cell of margin.
  for (int i = -n - 1; i <= n; ++i) {
    for (int k = -n - 1; k <= n + 1; ++k) {
      const double x0 = i * kPitch, x1 = x0 + kPitch;
      const double z0 = (k - 0.5) * kPitch, z1 = z0 + kPitch;
      append_quad(scene, Vec3(x0, 0, z0), Vec3(x0, 0, z1), Vec3(x1, 0, z1), Vec3(x1, 0, z0));
    }
  }

  for (int i = -n; i < n; ++i) {
    for (int k = -n; k <= n; ++k) {
      Rng rng(block_seed(seed, i, k));
      const Vec3 lo(i * kPitch + kRoadHalf, 0, (k - 0.5) * kPitch + kRoadHalf);
      const Vec3 hi(lo.x + kPitch - 2 * kRoadHalf, kKerbHeight, lo.z + kPitch - 2 * kRoadHalf);
      append_box(scene, lo, hi);  // sidewalk slab: its edges are the kerbs
      const double inner = hi.x - lo.x - 2 * kSidewalk;
      const double x0 = lo.x + kSidewalk, z0 = lo.z + kSidewalk;
      // The block to the right of the default eye is always a park, so that the shadows of the
      // hand-placed light and tree fall on a lit street rather than inside a building's shadow.
      const bool park = rng.chance(0.08) || (i == 0 && k == 0);
      if (park) {
        append_park(scene, rng, x0, z0, inner);
      } else {
        append_buildings(scene, rng, x0, z0, inner);
      }
      append_street_furniture(scene, rng, lo, hi);
    }
  }

  append_street_light(scene, kHeroPole, Vec3(-1, 0, 0));
  append_tree(scene, kHeroTree, 3.2, 0.2, 2.6, 2.2, {1.0, 0.0});
  scene.compute_bounds();
  return scene;
}

Scene make_street(uint64_t seed) {
  Scene scene;
  scene.name = "street";
  // Ground: one 80 m x 40 m quad per segment, from 20 m behind the street's start to beyond the
  // closing building.
  for (double z1 = kStreetStart + kStreetSegment; z1 > kStreetEnd - kStreetEndDepth;
       z1 -= kStreetSegment) {
    const double z0 = z1 - kStreetSegment, x0 = -kStreetGroundHalf, x1 = kStreetGroundHalf;
    append_quad(scene, Vec3(x0, 0, z0), Vec3(x0, 0, z1), Vec3(x1, 0, z1), Vec3(x1, 0, z0));
  }
  // Sidewalk slabs, kerb to building line, one per segment: their road-side edges are the kerbs.
  for (double side : {-1.0, 1.0}) {
    for (double z1 = kStreetStart; z1 > kStreetEnd; z1 -= kStreetSegment) {
      const double z0 = std::max(z1 - kStreetSegment, kStreetEnd);
      append_box_between(scene, Vec3(side * kStreetRoadHalf, 0, z0),
                         Vec3(side * kStreetBuildingLine, kKerbHeight, z1));
    }
  }
  // The buildings, each side from its own stream.
  Rng left_rng(block_seed(seed, 1, -1)), right_rng(block_seed(seed, 1, 1));
  const std::vector<StreetLot> left = append_street_buildings(scene, left_rng, -1.0);
  const std::vector<StreetLot> right = append_street_buildings(scene, right_rng, 1.0);
  // The closing building across the street's far end.
  Rng end_rng(block_seed(seed, 2, 0));
  append_box(scene, Vec3(-kStreetGroundHalf, 0, kStreetEnd - kStreetEndDepth),
             Vec3(kStreetGroundHalf, end_rng.uniform(20.0, 35.0), kStreetEnd));

  // Street lights in pairs every 32 m (none where an arcade's columns stand), 5-8 m tall, arms
  // over the road; a wire across the street between the two poles of a pair, and wires along
  // each side from pole to pole.
  Rng pole_rng(block_seed(seed, 3, 0));
  std::array<std::optional<double>, 2> previous_z;  // the last pole on each side
  for (double z = kStreetPoleFirst; z > kStreetEnd + 10.0; z -= kStreetPolePitch) {
    std::array<double, 2> heights{};
    std::array<bool, 2> standing{};
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? -1.0 : 1.0;
      heights[size_t(s)] = pole_rng.uniform(5.0, 8.0);
      standing[size_t(s)] = !in_arcade(side, z, z, 1.0);
      if (!standing[size_t(s)]) {
        previous_z[size_t(s)].reset();
        continue;
      }
      append_street_pole(scene, Vec3(side * kStreetPoleX, 0, z), heights[size_t(s)],
                         Vec3(-side, 0, 0));
      if (previous_z[size_t(s)]) {
        // Along the street at kStreetAlongWireY, through both poles.
        append_box(scene, Vec3(side * kStreetPoleX - 0.5 * kStreetWire, kStreetAlongWireY, z),
                   Vec3(side * kStreetPoleX + 0.5 * kStreetWire, kStreetAlongWireY + kStreetWire,
                        *previous_z[size_t(s)]));
      }
      previous_z[size_t(s)] = z;
    }
    if (standing[0] && standing[1]) {
      // Across the street, 0.4 m below the lower pole's top, from pole centre to pole centre.
      const double y = std::min(heights[0], heights[1]) - 0.4;
      append_box(scene, Vec3(-kStreetPoleX, y, z - 0.5 * kStreetWire),
                 Vec3(kStreetPoleX, y + kStreetWire, z + 0.5 * kStreetWire));
    }
  }

  // Wires between the buildings' fronts every 48 m where both fronts stand at least 1 m above
  // them, 8-12 m high, 0.2 m into each front.
  Rng wire_rng(block_seed(seed, 4, 0));
  for (double z = -30.0; z > kStreetEnd + 10.0; z -= 48.0) {
    const double y = wire_rng.uniform(8.0, 12.0);
    const StreetLot* l = lot_at(left, z, 0.5 * kStreetWire);
    const StreetLot* r = lot_at(right, z, 0.5 * kStreetWire);
    if (!l || !r || l->height < y + 1.0 || r->height < y + 1.0) continue;
    append_box(scene, Vec3(-l->front - 0.2, y, z - 0.5 * kStreetWire),
               Vec3(r->front + 0.2, y + kStreetWire, z + 0.5 * kStreetWire));
  }

  // The arcades: 0.4 m columns every 4 m on the kerb side of the sidewalk, a 0.3 m roof slab
  // from 0.1 m outside the columns 0.2 m into the fronts, in 20 m bays.
  for (const Arcade& a : kStreetArcades) {
    for (double z = a.z_near; z >= a.z_far; z -= kArcadePitch) {
      append_box_between(
          scene, Vec3(a.side * (kArcadeColumnX - kArcadeColumnHalf), 0, z - kArcadeColumnHalf),
          Vec3(a.side * (kArcadeColumnX + kArcadeColumnHalf), kArcadeRoofLow + 0.1,
               z + kArcadeColumnHalf));
    }
    // 0.5 m beyond the end columns, in bays of about 20 m.
    const double z_top = a.z_near + 0.5, length = a.z_near - a.z_far + 1.0;
    const int bays = std::max(1, int(length / kArcadeBay));
    for (int b = 0; b < bays; ++b) {
      const double z1 = z_top - length * b / bays, z0 = z_top - length * (b + 1) / bays;
      append_box_between(
          scene, Vec3(a.side * (kArcadeColumnX - kArcadeColumnHalf - 0.1), kArcadeRoofLow, z0),
          Vec3(a.side * (kStreetBuildingLine + 0.2), kArcadeRoofHigh, z1));
    }
  }
  scene.compute_bounds();
  return scene;
}

Scene make_plane_poles(uint64_t seed) {
  Scene scene;
  scene.name = "plane-poles";
  for (double x0 : {-50.0, 0.0}) {
    for (double z0 : {-50.0, 0.0}) {
      append_quad(scene, Vec3(x0, 0, z0), Vec3(x0, 0, z0 + 50), Vec3(x0 + 50, 0, z0 + 50),
                  Vec3(x0 + 50, 0, z0));
    }
  }
  const View view = default_view("plane-poles");
  // tan(30 degrees) = 1 / sqrt(3) for the default view's 60 degree field of view, narrowed by 5%
  // so that every pole stands clear of the image border.
  const double kTanHalfFov = 0.95 / std::sqrt(3.0);
  Rng rng(mix(seed));
  const int count = 5 + rng.below(5);
  std::vector<Vec3> placed;
  for (int attempt = 0; int(placed.size()) < count; ++attempt) {
    if (attempt > 100000) throw std::logic_error("make_plane_poles: no room for the poles");
    const Vec3 base(rng.uniform(-45, 45), 0, rng.uniform(-45, 45));
    const double height = rng.uniform(3, 6);
    constexpr double kHalf = 0.15;
    const Vec3 lo = base - Vec3(kHalf, 0, kHalf), hi = base + Vec3(kHalf, height, kHalf);
    const double dx = base.x - view.eye.x, dz = base.z - view.eye.z;
    bool fits = dx * dx + dz * dz >= 12.0 * 12.0;
    for (int v = 0; v < 8 && fits; ++v) {
      fits = sees(view, Vec3(v & 1 ? hi.x : lo.x, v & 2 ? hi.y : lo.y, v & 4 ? hi.z : lo.z),
                  kTanHalfFov);
    }
    for (const Vec3& other : placed) fits = fits && glm::length(other - base) >= 4.0;
    if (!fits) continue;
    placed.push_back(base);
    append_box(scene, lo, hi);
  }
  scene.compute_bounds();
  return scene;
}

std::vector<std::string> procedural_names() {
  std::vector<std::string> names;
  for (const ProceduralEntry& entry : kProcedural) names.emplace_back(entry.name);
  return names;
}

bool is_procedural_name(const std::string& name) {
  return std::any_of(kProcedural.begin(), kProcedural.end(),
                     [&](const ProceduralEntry& entry) { return name == entry.name; });
}

Scene make_procedural(const std::string& name, uint64_t seed) {
  for (const ProceduralEntry& entry : kProcedural) {
    if (name == entry.name) return entry.make(seed);
  }
  throw InputError("unknown procedural scene \"" + name + "\"; valid names: " + valid_names());
}

View default_view(const std::string& scene_name) {
  if (scene_name == "town") return make_view(Vec3(3.2, 1.7, 0.0), Vec3(0, -0.1, -1), 0.5, 500.0);
  if (scene_name == "street") return make_view(Vec3(4.5, 1.7, 0.0), Vec3(0, 0, -1), 0.05, 2000.0);
  if (scene_name == "plane-poles") {
    const Vec3 eye(-40, 2, 40);
    return make_view(eye, Vec3(0, 0.5, 0) - eye, 0.15, 150.0);
  }
  throw InputError("no default view for scene \"" + scene_name +
                   "\"; valid names: " + valid_names());
}

View fit_view_to_bounds(const Bounds3& bounds) {
  const Vec3 e = bounds.extent();
  const double r = 0.5 * glm::length(e);
  if (bounds.empty() || !std::isfinite(r) || !(r > 0)) {
    throw InputError("cannot fit a view: the scene bounds are empty, non-finite or a single point");
  }
  View view;  // its defaults give the field of view and the image size
  const double tan_y = std::tan(0.5 * view.fov_y);
  const double alpha = std::min(std::atan(tan_y), std::atan(tan_y * view.aspect()));
  const double d = r / std::sin(alpha);
  const Vec3 c = bounds.centre();
  const double drop = 0.25 * e.y;  // from the centre down to a quarter of the height
  view.eye = Vec3(c.x, bounds.lo.y + drop, c.z + std::sqrt(d * d - drop * drop));
  view.forward = glm::normalize(c - view.eye);
  view.up = glm::normalize(Vec3(0, 1, 0) - view.forward.y * view.forward);
  double depth = 0;
  for (int v = 0; v < 8; ++v) {
    const Vec3 corner(v & 1 ? bounds.hi.x : bounds.lo.x, v & 2 ? bounds.hi.y : bounds.lo.y,
                      v & 4 ? bounds.hi.z : bounds.lo.z);
    depth = std::max(depth, glm::dot(corner - view.eye, view.forward));
  }
  view.far = 1.01 * depth;
  view.near = view.far / 1000.0;
  return view;
}

}  // namespace logpsm
