#include "scene/procedural.h"

#include "core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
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
constexpr std::array<ProceduralEntry, 2> kProcedural{
    {{"town", &make_town}, {"plane-poles", &make_plane_poles}}};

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
