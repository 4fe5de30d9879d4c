#include "logpsm/truth/ray_caster.h"

#include "logpsm/core/error.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace logpsm {

namespace {

constexpr int kTile = 4;  // 4x4 pixels = one 16-wide packet
constexpr int kPacket = kTile * kTile;
constexpr int kMaxImageSide = 1 << 15;
constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr double kPointLightTfarScale = 1.0 - 0x1p-17;
constexpr double kOffsetScale = 0x1p-18;

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN:
      return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION:
      return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED:
      return "RTC_ERROR_CANCELLED";
  }
  return "unknown Embree error code";
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double max_abs(const Vec3& v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// An orthonormal camera frame and the half-extents of the image plane at depth 1.
struct CameraFrame {
  Vec3 forward, right, up;
  double half_width, half_height;  // tan(fov_y / 2) * aspect, tan(fov_y / 2)
  int width, height;

  explicit CameraFrame(const View& view) : width(view.width), height(view.height) {
    forward = glm::normalize(view.forward);
    right = glm::normalize(glm::cross(forward, view.up));
    up = glm::cross(right, forward);
    half_height = std::tan(0.5 * view.fov_y);
    half_width = half_height * view.aspect();
  }
  Vec3 direction(double x, double y) const {
    const double ndc_x = 2.0 * x / width - 1.0;
    const double ndc_y = 1.0 - 2.0 * y / height;  // row 0 at the top
    return forward + (ndc_x * half_width) * right + (ndc_y * half_height) * up;
  }
};

void validate_view(const View& view) {
  const auto fail = [](const std::string& what) { throw InputError("view: " + what); };
  if (!finite(view.eye)) fail("eye is not finite");
  if (!finite(view.forward) || glm::length(view.forward) == 0) {
    fail("forward must be a finite, non-zero vector");
  }
  if (!finite(view.up) || glm::length(view.up) == 0) fail("up must be a finite, non-zero vector");
  if (glm::length(glm::cross(glm::normalize(view.forward), glm::normalize(view.up))) < 1e-9) {
    fail("forward and up are parallel; choose an up vector not along the view direction");
  }
  if (!(view.fov_y > 0 && view.fov_y < std::numbers::pi)) {
    fail("fov_y = " + std::to_string(view.fov_y) + " rad is outside (0, pi)");
  }
  if (!(view.near > 0 && std::isfinite(view.near))) fail("near must be finite and > 0");
  if (!(view.far > view.near && std::isfinite(view.far))) fail("far must be finite and > near");
  if (view.width < 1 || view.width > kMaxImageSide || view.height < 1 ||
      view.height > kMaxImageSide) {
    fail("image size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
         " is outside 1..32768");
  }
}

void validate_light(const Light& light) {
  if (light.kind == LightKind::directional) {
    if (!finite(light.direction) || glm::length(light.direction) == 0) {
      throw InputError("light: direction must be a finite, non-zero vector");
    }
  } else if (!finite(light.position)) {
    throw InputError("light: position is not finite");
  }
}

// Distances beyond float range become +inf rather than an undefined conversion.
float to_float_distance(double t) {
  return t < double(std::numeric_limits<float>::max()) ? float(t) : kInfinity;
}

void set_ray_defaults(RTCRay16& ray, int lane) {
  ray.time[lane] = 0.0f;
  ray.mask[lane] = 0xFFFFFFFFu;  // Debian's Embree has ray masks on: a zero mask misses all
  ray.id[lane] = unsigned(lane);
  ray.flags[lane] = 0;
}

void set_ray(RTCRay16& ray, int lane, const Vec3& origin, const Vec3& direction, float tnear,
             float tfar) {
  ray.org_x[lane] = float(origin.x);
  ray.org_y[lane] = float(origin.y);
  ray.org_z[lane] = float(origin.z);
  ray.dir_x[lane] = float(direction.x);
  ray.dir_y[lane] = float(direction.y);
  ray.dir_z[lane] = float(direction.z);
  ray.tnear[lane] = tnear;
  ray.tfar[lane] = tfar;
  set_ray_defaults(ray, lane);
}

}  // namespace

Vec3 primary_ray_direction(const View& view, double x, double y) {
  return CameraFrame(view).direction(x, y);
}

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Vec3> vertices;  // double copies of the float positions, for exact planes
  std::vector<glm::uvec3> triangles;
  double diagonal = 0;
  mutable tbb::task_arena arena;  // execute() is not const, but does not change the arena
  std::mutex error_mutex;
  std::string first_error;  // Embree's text for the first error reported on this device

  explicit Impl(int threads) : arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  static void on_error(void* self, RTCError code, const char* text) {
    auto* impl = static_cast<Impl*>(self);
    std::lock_guard lock(impl->error_mutex);
    if (impl->first_error.empty()) {
      impl->first_error = std::string(error_name(code)) + ": " + (text ? text : "");
    }
  }
  void check(const char* step) {
    const RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE) return;
    std::lock_guard lock(error_mutex);
    throw std::runtime_error(std::string("Embree failed to ") + step + ": " +
                             (first_error.empty() ? error_name(code) : first_error));
  }

  Vec3 vertex(uint32_t triangle, int corner) const { return vertices[triangles[triangle][corner]]; }
  Vec3 geometric_normal(uint32_t triangle) const {
    const Vec3 a = vertex(triangle, 0), b = vertex(triangle, 1), c = vertex(triangle, 2);
    return glm::cross(b - a, c - a);
  }
  double offset(const Vec3& p) const { return kOffsetScale * (max_abs(p) + diagonal); }
  // With the hit triangle known, its own size replaces the scene's: the self-intersection error
  // scales with the triangle the ray leaves (and |p|), and a far-away vertex elsewhere in the
  // scene (1e7) must not push every shadow ray's origin metres off the surface.
  double offset(const Vec3& p, uint32_t triangle) const {
    if (triangle == kNoPrimitive || triangle >= triangles.size()) return offset(p);
    const Vec3 a = vertex(triangle, 0), b = vertex(triangle, 1), c = vertex(triangle, 2);
    const Vec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    return kOffsetScale * (max_abs(p) + glm::length(hi - lo));
  }
};

RayCaster::RayCaster(const Scene& scene, int threads) {
  if (threads < 0) throw InputError("ray caster: thread count must be >= 0 (0 = all cores)");
  const std::string scene_name = scene.name.empty() ? "scene" : "scene '" + scene.name + "'";
  for (size_t i = 0; i < scene.positions.size(); ++i) {
    const glm::vec3& p = scene.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      throw InputError(scene_name + ": position " + std::to_string(i) + " is not finite");
    }
  }
  Bounds3 bounds;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t index = scene.triangles[t][k];
      if (index >= scene.positions.size()) {
        throw InputError(scene_name + ": triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(index) + " but there are only " +
                         std::to_string(scene.positions.size()));
      }
      bounds.extend(Vec3(scene.positions[index]));
    }
  }

  impl_ = std::make_unique<Impl>(threads);
  Impl& m = *impl_;
  m.vertices.assign(scene.positions.begin(), scene.positions.end());
  m.triangles = scene.triangles;
  m.diagonal = bounds.diagonal();

  // No "threads=" in the config: Embree would turn it into a process-wide TBB limit. The arena
  // bounds the BVH build and every query instead.
  m.device = rtcNewDevice(nullptr);
  if (!m.device) {
    throw std::runtime_error(std::string("cannot create an Embree device: ") +
                             error_name(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(m.device, &Impl::on_error, &m);

  m.scene = rtcNewScene(m.device);
  m.check("create a scene");
  // Robust mode keeps shared edges watertight, so shadow rays cannot leak between the triangles
  // of a closed occluder.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  if (!scene.triangles.empty()) {
    RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    m.check("create the triangle geometry");
    // New (Embree-owned) buffers are padded for Embree's 16-byte loads; shared ones would not be.
    auto* positions = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), scene.positions.size()));
    auto* indices = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), scene.triangles.size()));
    if (!positions || !indices) {
      rtcReleaseGeometry(geometry);
      m.check("allocate geometry buffers");
      throw std::runtime_error("Embree failed to allocate geometry buffers");
    }
    for (size_t i = 0; i < scene.positions.size(); ++i) {
      positions[3 * i + 0] = scene.positions[i].x;
      positions[3 * i + 1] = scene.positions[i].y;
      positions[3 * i + 2] = scene.positions[i].z;
    }
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) indices[3 * t + k] = scene.triangles[t][k];
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(m.scene, geometry);  // geometry ID 0: primID is the triangle index
    rtcReleaseGeometry(geometry);
    m.check("set up the triangle geometry");
  }
  m.arena.execute([&] { rtcCommitScene(m.scene); });
  m.check("build the BVH");
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

const RayCaster::Impl& RayCaster::impl() const {
  if (!impl_) throw std::logic_error("RayCaster used after it was moved from");
  return *impl_;
}

double RayCaster::shadow_ray_offset(const Vec3& p) const {
  return impl().offset(p);
}

double RayCaster::shadow_ray_offset(const Vec3& p, uint32_t primitive) const {
  return impl().offset(p, primitive);
}
double RayCaster::scene_diagonal() const {
  return impl().diagonal;
}
int RayCaster::threads() const {
  return impl().arena.max_concurrency();
}

namespace {

EyeHits empty_hits(const View& view, int width, int height) {
  EyeHits hits;
  hits.width = width;
  hits.height = height;
  hits.eye = view.eye;
  const size_t pixels = hits.pixel_count();
  const double inf = std::numeric_limits<double>::infinity();
  hits.hit.assign(pixels, 0);
  hits.position.assign(pixels, Vec3(0));
  hits.normal.assign(pixels, Vec3(0));
  hits.distance.assign(pixels, inf);
  hits.depth.assign(pixels, inf);
  hits.primitive.assign(pixels, kNoPrimitive);
  return hits;
}

}  // namespace

// Traces `packets` packets of 16 primary rays; lane_ray(packet, lane, x, y, index) says whether
// the lane is used and, if so, its image point and output index.
template <class LaneRay>
void RayCaster::trace_packets(const View& view, size_t packets, const LaneRay& lane_ray,
                              EyeHits& hits) const {
  const Impl& m = impl();
  const CameraFrame frame(view);
  const auto trace_packet = [&](size_t packet_index) {
    RTCRayHit16 packet;
    alignas(64) int valid[kPacket];  // Embree requires the 16-wide valid mask 64-byte aligned
    Vec3 directions[kPacket];
    size_t out[kPacket];
    for (int lane = 0; lane < kPacket; ++lane) {
      double x = 0, y = 0;
      valid[lane] = lane_ray(packet_index, lane, x, y, out[lane]) ? -1 : 0;
      directions[lane] = frame.direction(x, y);
      set_ray(packet.ray, lane, view.eye, directions[lane], to_float_distance(view.near),
              to_float_distance(view.far));
      packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, m.scene, &context, &packet);

    for (int lane = 0; lane < kPacket; ++lane) {
      if (!valid[lane] || packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
      const size_t i = out[lane];
      const uint32_t triangle = packet.hit.primID[lane];
      const Vec3& d = directions[lane];
      Vec3 n = m.geometric_normal(triangle);
      const double n_length = glm::length(n);
      n = n_length > 0 ? n / n_length : -glm::normalize(d);
      // Exact point on the triangle's plane along the double-precision pixel ray; Embree only
      // decides which triangle is hit.
      const Vec3 a = m.vertex(triangle, 0);
      const double t_plane = glm::dot(a - view.eye, n) / glm::dot(d, n);
      // A ray grazing a curved mesh can report a triangle whose plane it meets far away: then
      // the plane point is meaningless and Embree's barycentrics are the better estimate.
      const double t_embree = packet.ray.tfar[lane];
      Vec3 p;
      if (std::isfinite(t_plane) && std::abs(t_plane - t_embree) <= 1e-4 * t_embree) {
        p = view.eye + t_plane * d;
      } else {
        const double u = packet.hit.u[lane], v = packet.hit.v[lane];
        p = (1 - u - v) * a + u * m.vertex(triangle, 1) + v * m.vertex(triangle, 2);
      }
      if (glm::dot(n, d) > 0) n = -n;  // face the eye
      hits.hit[i] = 1;
      hits.position[i] = p;
      hits.normal[i] = n;
      hits.distance[i] = glm::length(p - view.eye);
      hits.depth[i] = glm::dot(p - view.eye, frame.forward);
      hits.primitive[i] = triangle;
    }
  };
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, packets), [&](const auto& range) {
      for (size_t packet = range.begin(); packet != range.end(); ++packet) trace_packet(packet);
    });
  });
}

EyeHits RayCaster::trace_primary(const View& view) const {
  validate_view(view);
  EyeHits hits = empty_hits(view, view.width, view.height);
  const int tiles_x = (view.width + kTile - 1) / kTile;
  const int tiles_y = (view.height + kTile - 1) / kTile;
  trace_packets(
      view, size_t(tiles_x) * size_t(tiles_y),
      [&](size_t tile, int lane, double& x, double& y, size_t& index) {
        const int px = int(tile % size_t(tiles_x)) * kTile + lane % kTile;
        const int py = int(tile / size_t(tiles_x)) * kTile + lane / kTile;
        x = px + 0.5;
        y = py + 0.5;
        if (px >= view.width || py >= view.height) return false;
        index = hits.index(px, py);
        return true;
      },
      hits);
  return hits;
}

EyeHits RayCaster::trace_image_points(const View& view, std::span<const glm::dvec2> points) const {
  validate_view(view);
  EyeHits hits = empty_hits(view, int(points.size()), 1);
  for (const glm::dvec2& p : points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw InputError("trace_image_points: an image point is not finite");
  trace_packets(
      view, (points.size() + kPacket - 1) / kPacket,
      [&](size_t packet, int lane, double& x, double& y, size_t& index) {
        index = packet * kPacket + size_t(lane);
        if (index >= points.size()) return false;
        x = points[index].x;
        y = points[index].y;
        return true;
      },
      hits);
  return hits;
}

std::vector<uint8_t> RayCaster::lit_by(const EyeHits& hits, const Light& light) const {
  const Impl& m = impl();
  validate_light(light);
  const size_t n = hits.pixel_count();
  if (hits.width < 0 || hits.height < 0 || hits.hit.size() != n || hits.position.size() != n ||
      hits.normal.size() != n) {
    throw InputError("lit_by: eye hits do not hold width x height = " + std::to_string(n) +
                     " entries per array");
  }
  std::vector<uint8_t> result(n, kNoHit);
  const Vec3 to_directional = -glm::normalize(light.direction);

  const int tiles_x = (hits.width + kTile - 1) / kTile;
  const int tiles_y = (hits.height + kTile - 1) / kTile;
  const auto trace_tile = [&](int tile) {
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    RTCRay16 packet;
    alignas(64) int valid[kPacket];  // Embree requires the 16-wide valid mask 64-byte aligned
    size_t pixel[kPacket];
    int casting = 0;
    for (int lane = 0; lane < kPacket; ++lane) {
      const int x = x0 + lane % kTile, y = y0 + lane / kTile;
      valid[lane] = 0;
      set_ray(packet, lane, Vec3(0), Vec3(0, 1, 0), 0.0f, 0.0f);
      if (x >= hits.width || y >= hits.height) continue;
      const size_t i = pixel[lane] = hits.index(x, y);
      if (!hits.hit[i]) continue;
      const Vec3& p = hits.position[i];
      const Vec3& normal = hits.normal[i];
      const Vec3 to_light =
          light.kind == LightKind::directional ? to_directional : light.position - p;
      if (!faces_light(normal, to_light)) {
        result[i] = kShadowed;  // faces away from the light (or the light lies in its plane)
        continue;
      }
      const Vec3 origin = p + m.offset(p, hits.primitive[i]) * normal;
      if (light.kind == LightKind::directional) {
        set_ray(packet, lane, origin, to_directional, 0.0f, kInfinity);
      } else {
        const Vec3 towards = light.position - origin;
        const double distance = glm::length(towards);
        if (!(glm::dot(normal, towards) > 0)) {
          result[i] = kLit;  // the light is closer to the surface than the offset
          continue;
        }
        set_ray(packet, lane, origin, towards / distance, 0.0f,
                to_float_distance(distance * kPointLightTfarScale));
      }
      valid[lane] = -1;
      ++casting;
    }
    if (casting == 0) return;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcOccluded16(valid, m.scene, &context, &packet);
    for (int lane = 0; lane < kPacket; ++lane) {
      if (!valid[lane]) continue;
      // rtcOccluded16 sets tfar to -inf for rays that hit something.
      result[pixel[lane]] = packet.tfar[lane] == -kInfinity ? kShadowed : kLit;
    }
  };
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const auto& range) {
      for (int tile = range.begin(); tile != range.end(); ++tile) trace_tile(tile);
    });
  });
  return result;
}

std::vector<uint8_t> RayCaster::occluded(std::span<const Vec3> origins,
                                         std::span<const Vec3> directions,
                                         std::span<const double> tfar) const {
  const Impl& m = impl();
  if (origins.size() != directions.size() || origins.size() != tfar.size()) {
    throw InputError("occluded: " + std::to_string(origins.size()) + " origins, " +
                     std::to_string(directions.size()) + " directions and " +
                     std::to_string(tfar.size()) + " tfar values; they must be equally many");
  }
  for (size_t i = 0; i < origins.size(); ++i) {
    if (!finite(origins[i]) || !finite(directions[i]) || glm::length(directions[i]) == 0 ||
        !(tfar[i] >= 0)) {
      throw InputError("occluded: ray " + std::to_string(i) +
                       " needs a finite origin, a finite non-zero direction and tfar >= 0");
    }
  }
  std::vector<uint8_t> result(origins.size(), 0);
  const size_t packets = (origins.size() + kPacket - 1) / kPacket;
  const auto trace_packet = [&](size_t packet_index) {
    const size_t first = packet_index * kPacket;
    RTCRay16 packet;
    alignas(64) int valid[kPacket];  // Embree requires the 16-wide valid mask 64-byte aligned
    for (int lane = 0; lane < kPacket; ++lane) {
      const size_t i = first + size_t(lane);
      if (i < origins.size()) {
        set_ray(packet, lane, origins[i], directions[i], 0.0f, to_float_distance(tfar[i]));
        valid[lane] = -1;
      } else {
        set_ray(packet, lane, Vec3(0), Vec3(0, 1, 0), 0.0f, 0.0f);
        valid[lane] = 0;
      }
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded16(valid, m.scene, &context, &packet);
    for (int lane = 0; lane < kPacket; ++lane) {
      if (valid[lane]) result[first + size_t(lane)] = packet.tfar[lane] == -kInfinity ? 1 : 0;
    }
  };
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, packets), [&](const auto& range) {
      for (size_t p = range.begin(); p != range.end(); ++p) trace_packet(p);
    });
  });
  return result;
}

}  // namespace logpsm
