#include "logpsm/scene/view_spec.h"

#include "logpsm/core/error.h"

#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace logpsm {
namespace {

using nlohmann::json;

constexpr int kMaxImageSize = 16384;  // the same limit as View::validate()
constexpr double kDegree = std::numbers::pi / 180.0;
// The valid ranges, as every message gives them.
constexpr const char* kFovRange = "in (0, 180) degrees";
constexpr const char* kNearRange = "> 0 (scene units) and below the far distance";
constexpr const char* kFarRange = "> 0 (scene units)";
constexpr const char* kFnRange = "> 1 (the far/near ratio)";
constexpr const char* kGammaRange = "in [0, 180] degrees";

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", x);
  return text;
}
std::string vector(const Vec3& v) {
  // Appended piece by piece: GCC 12 at -O3 reports a false -Wrestrict for "literal" + string.
  std::string text(1, '[');
  text += number(v.x);
  text += ", ";
  text += number(v.y);
  text += ", ";
  text += number(v.z);
  text += ']';
  return text;
}
std::string prefix(const std::string& origin) {
  return origin.empty() ? "" : origin + ": ";
}

// Follows the parser through nested objects so that a syntax error can say under which key it
// happened, and catches duplicate keys (which nlohmann::json would silently resolve to the last).
struct KeyTracker {
  std::vector<std::string> keys;  // the current key at each open object
  std::vector<std::set<std::string>> seen;
  std::string duplicate;  // the first duplicated key's path

  std::string path() const {
    std::string p;
    for (const std::string& k : keys) {
      if (k.empty()) continue;
      p += (p.empty() ? "" : ".") + k;
    }
    return p;
  }
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        keys.emplace_back();
        seen.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        if (!seen.empty()) seen.pop_back();
        break;
      case json::parse_event_t::key:
        if (!keys.empty()) {
          keys.back() = parsed.get<std::string>();
          if (!seen.back().insert(keys.back()).second && duplicate.empty()) duplicate = path();
        }
        break;
      default:
        break;
    }
    return true;
  }
};

// Converts the parsed document into a spec, checking each value's type where it is read.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(prefix(origin_) + key + ": " + what);
  }

  void check_keys(const json& object, const std::string& key,
                  std::initializer_list<const char*> valid) const {
    if (!object.is_object()) fail(key, std::string("expected an object, got ") + describe(object));
    for (const auto& [name, value] : object.items()) {
      bool known = false;
      std::string list;
      for (const char* v : valid) {
        known = known || name == v;
        list += (list.empty() ? "" : ", ") + std::string(v);
      }
      if (!known) {
        fail(key.empty() ? name : key + "." + name, "unknown key \"" + name + "\"; valid keys" +
                                                        (key.empty() ? "" : " in " + key) + ": " +
                                                        list);
      }
    }
  }

  double number_at(const json& j, const std::string& key) const {
    if (!j.is_number()) fail(key, "expected a number, got " + describe(j));
    const double x = j.get<double>();
    if (!std::isfinite(x)) fail(key, "the number is not finite (out of range of a double)");
    return x;
  }

  Vec3 vec3_at(const json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != 3) {
      fail(key, "expected an array of 3 numbers [x, y, z], got " + describe(j));
    }
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = number_at(j[size_t(i)], key + "[" + std::to_string(i) + "]");
    return v;
  }

  int image_size_at(const json& j, const std::string& key) const {
    if (!j.is_number_integer()) fail(key, "expected an integer, got " + describe(j));
    // Unsigned values beyond int64 would wrap in get<int64_t>; compare them unsigned.
    const bool too_big = j.is_number_unsigned() ? j.get<uint64_t>() > uint64_t(kMaxImageSize)
                                                : j.get<int64_t>() > kMaxImageSize;
    const bool too_small = !j.is_number_unsigned() && j.get<int64_t>() < 1;
    if (too_big || too_small) {
      fail(key, j.dump() + " is outside [1, " + std::to_string(kMaxImageSize) + "]");
    }
    return int(j.get<int64_t>());
  }

  static std::string describe(const json& j) {
    std::string text = j.dump();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return std::string(j.type_name()) + " " + text;
  }

 private:
  std::string origin_;
};

ViewLightSpec spec_from_json(const json& root, const std::string& origin) {
  const Reader reader(origin);
  ViewLightSpec spec;
  spec.origin = origin;
  reader.check_keys(root, "", {"description", "camera", "light"});
  if (root.contains("description") && !root["description"].is_string()) {
    reader.fail("description", "expected a string, got " + Reader::describe(root["description"]));
  }
  if (root.contains("camera")) {
    const json& camera = root["camera"];
    reader.check_keys(
        camera, "camera",
        {"position", "target", "direction", "up", "fov", "near", "far", "fn", "image"});
    auto vec3 = [&](const char* key, std::optional<Vec3>& out) {
      if (camera.contains(key)) out = reader.vec3_at(camera[key], std::string("camera.") + key);
    };
    auto scalar = [&](const char* key, std::optional<double>& out) {
      if (camera.contains(key)) out = reader.number_at(camera[key], std::string("camera.") + key);
    };
    vec3("position", spec.camera_position);
    vec3("target", spec.camera_target);
    vec3("direction", spec.camera_direction);
    vec3("up", spec.camera_up);
    scalar("fov", spec.fov_deg);
    scalar("near", spec.near);
    scalar("far", spec.far);
    scalar("fn", spec.fn);
    if (camera.contains("image")) {
      const json& image = camera["image"];
      if (!image.is_array() || image.size() != 2) {
        reader.fail("camera.image",
                    "expected [width, height] (2 integers), got " + Reader::describe(image));
      }
      spec.width = reader.image_size_at(image[0], "camera.image[0] (width)");
      spec.height = reader.image_size_at(image[1], "camera.image[1] (height)");
    }
  }
  if (root.contains("light")) {
    const json& light = root["light"];
    reader.check_keys(light, "light", {"direction", "gamma", "azimuth", "point"});
    if (light.contains("direction")) {
      spec.light_direction = reader.vec3_at(light["direction"], "light.direction");
    }
    if (light.contains("gamma"))
      spec.light_gamma_deg = reader.number_at(light["gamma"], "light.gamma");
    if (light.contains("azimuth")) {
      spec.light_azimuth_deg = reader.number_at(light["azimuth"], "light.azimuth");
    }
    if (light.contains("point")) spec.light_point = reader.vec3_at(light["point"], "light.point");
  }
  validate(spec);
  return spec;
}

[[noreturn]] void fail(const ViewLightSpec& spec, const std::string& key, const std::string& what) {
  const auto named = spec.key_names.find(key);
  if (named != spec.key_names.end()) throw InputError(named->second + " (" + key + "): " + what);
  throw InputError(prefix(spec.origin) + key + ": " + what);
}

void check_finite(const ViewLightSpec& spec, const char* key, const std::optional<Vec3>& v) {
  if (v && !(std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->z))) {
    fail(spec, key, vector(*v) + " is not finite; must be three finite numbers x, y, z");
  }
}
void check_direction(const ViewLightSpec& spec, const char* key, const std::optional<Vec3>& v) {
  check_finite(spec, key, v);
  // The length can overflow for huge components; such a vector has no usable direction either.
  if (v && !(glm::length(*v) > 0 && std::isfinite(glm::length(*v)))) {
    fail(spec, key,
         vector(*v) + " is a zero vector (or too long to normalise): it has no direction");
  }
}
void check_scalar(const ViewLightSpec& spec, const char* key, const std::optional<double>& x,
                  const char* range) {
  if (x && !std::isfinite(*x)) fail(spec, key, number(*x) + " is not finite; must be " + range);
}

Vec3 orthogonal_up(const Vec3& up, const Vec3& forward) {
  return up - glm::dot(up, forward) * forward;
}

}  // namespace

ViewLightSpec parse_view_light_json_text(std::string_view text, const std::string& origin) {
  KeyTracker tracker;
  json root;
  try {
    root = json::parse(text.begin(), text.end(), std::ref(tracker));
  } catch (const json::out_of_range& e) {
    // nlohmann::json refuses numbers beyond a double's range (1e309) while parsing.
    throw InputError(prefix(origin) + tracker.path() +
                     ": a number is out of the range of a double (not finite): " + e.what());
  } catch (const json::exception& e) {
    const std::string where = tracker.path();
    throw InputError(prefix(origin) + "invalid JSON" +
                     (where.empty() ? "" : " under key " + where) + ": " + e.what());
  }
  if (!tracker.duplicate.empty()) {
    throw InputError(prefix(origin) + tracker.duplicate + ": the key appears twice");
  }
  return spec_from_json(root, origin);
}

ViewLightSpec parse_view_light_json(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the view/light file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(file.string() + ": cannot read the view/light file");
  return parse_view_light_json_text(text.str(), file.string());
}

void validate(const ViewLightSpec& spec) {
  check_finite(spec, "camera.position", spec.camera_position);
  check_finite(spec, "camera.target", spec.camera_target);
  check_direction(spec, "camera.direction", spec.camera_direction);
  check_direction(spec, "camera.up", spec.camera_up);
  check_direction(spec, "light.direction", spec.light_direction);
  check_finite(spec, "light.point", spec.light_point);
  struct Scalar {
    const char* key;
    const std::optional<double>* value;
    const char* range;
  };
  for (const Scalar& s : std::array<Scalar, 6>{
           {{"camera.fov", &spec.fov_deg, kFovRange},
            {"camera.near", &spec.near, kNearRange},
            {"camera.far", &spec.far, kFarRange},
            {"camera.fn", &spec.fn, kFnRange},
            {"light.gamma", &spec.light_gamma_deg, kGammaRange},
            {"light.azimuth", &spec.light_azimuth_deg, "a finite angle in degrees"}}}) {
    check_scalar(spec, s.key, *s.value, s.range);
  }
  if (spec.camera_target && spec.camera_direction) {
    fail(spec, "camera.target", "give camera.target or camera.direction, not both");
  }
  if (spec.near && spec.fn) fail(spec, "camera.near", "give camera.near or camera.fn, not both");
  if (spec.fov_deg && !(*spec.fov_deg > 0 && *spec.fov_deg < 180)) {
    fail(spec, "camera.fov", number(*spec.fov_deg) + " must be " + kFovRange);
  }
  if (spec.near && !(*spec.near > 0))
    fail(spec, "camera.near", number(*spec.near) + " must be " + kNearRange);
  if (spec.far && !(*spec.far > 0))
    fail(spec, "camera.far", number(*spec.far) + " must be " + kFarRange);
  if (spec.near && spec.far && !(*spec.near < *spec.far)) {
    fail(spec, "camera.near",
         number(*spec.near) + " must be less than camera.far = " + number(*spec.far));
  }
  if (spec.fn && !(*spec.fn > 1)) {
    fail(spec, "camera.fn", number(*spec.fn) + " must be " + kFnRange);
  }
  using Size = std::pair<const char*, const std::optional<int>*>;
  for (const auto& [key, value] :
       std::array<Size, 2>{{{"camera.image[0] (width)", &spec.width},
                            {"camera.image[1] (height)", &spec.height}}}) {
    if (*value && (**value < 1 || **value > kMaxImageSize)) {
      fail(spec, key,
           std::to_string(**value) + " is outside [1, " + std::to_string(kMaxImageSize) + "]");
    }
  }
  const int light_modes = int(spec.light_direction.has_value()) +
                          int(spec.light_gamma_deg.has_value()) + int(spec.light_point.has_value());
  if (light_modes > 1) {
    fail(spec, "light",
         "give one of light.direction, light.gamma (with light.azimuth) or light.point");
  }
  if (spec.light_azimuth_deg && !spec.light_gamma_deg) {
    fail(spec, "light.azimuth", "needs light.gamma (the angle from the view direction)");
  }
  if (spec.light_gamma_deg && !(*spec.light_gamma_deg >= 0 && *spec.light_gamma_deg <= 180)) {
    fail(spec, "light.gamma", number(*spec.light_gamma_deg) + " must be " + kGammaRange);
  }
}

ViewLightSpec merge(const ViewLightSpec& base, const ViewLightSpec& overrides) {
  ViewLightSpec out = base;
  if (!overrides.origin.empty()) {
    out.origin = base.origin.empty() ? overrides.origin : base.origin + " + " + overrides.origin;
  }
  auto take = [](auto& field, const auto& value) {
    if (value) field = value;
  };
  take(out.camera_position, overrides.camera_position);
  if (overrides.camera_target || overrides.camera_direction) {
    out.camera_target = overrides.camera_target;
    out.camera_direction = overrides.camera_direction;
  }
  take(out.camera_up, overrides.camera_up);
  take(out.fov_deg, overrides.fov_deg);
  if (overrides.near || overrides.fn) {
    out.near = overrides.near;
    out.fn = overrides.fn;
  }
  take(out.far, overrides.far);
  take(out.width, overrides.width);
  take(out.height, overrides.height);
  if (overrides.light_direction || overrides.light_point) {
    out.light_direction = overrides.light_direction;
    out.light_point = overrides.light_point;
    out.light_gamma_deg.reset();
    out.light_azimuth_deg.reset();
  } else if (overrides.light_gamma_deg || overrides.light_azimuth_deg) {
    out.light_direction.reset();
    out.light_point.reset();
    take(out.light_gamma_deg, overrides.light_gamma_deg);
    take(out.light_azimuth_deg, overrides.light_azimuth_deg);
  }
  return out;
}

View resolve_view(const ViewLightSpec& spec, const View& fallback) {
  View view = fallback;
  if (spec.camera_position) view.eye = *spec.camera_position;
  if (spec.camera_target) {
    const Vec3 d = *spec.camera_target - view.eye;
    if (!(glm::length(d) > 0)) {
      fail(spec, "camera.target", vector(*spec.camera_target) + " equals the camera position");
    }
    view.forward = glm::normalize(d);
  } else if (spec.camera_direction) {
    view.forward = glm::normalize(*spec.camera_direction);
  } else {
    view.forward = glm::normalize(view.forward);
  }
  const Vec3 up = spec.camera_up.value_or(fallback.up);
  const Vec3 up_perp = orthogonal_up(up, view.forward);
  // Relative threshold: up within about 0.06 degrees of the view direction has no usable part
  // orthogonal to it.
  if (!(glm::length(up_perp) > 1e-3 * glm::length(up))) {
    fail(spec, "camera.up",
         vector(up) + " is parallel to the view direction " + vector(view.forward) +
             "; give a camera.up that is not");
  }
  view.up = glm::normalize(up_perp);
  if (spec.fov_deg) view.fov_y = *spec.fov_deg * kDegree;
  if (spec.far) view.far = *spec.far;
  if (spec.near) {
    view.near = *spec.near;
  } else if (spec.fn) {
    view.near = view.far / *spec.fn;
  }
  if (spec.width) view.width = *spec.width;
  if (spec.height) view.height = *spec.height;
  try {
    view.validate();
  } catch (const InputError& e) {
    throw InputError(prefix(spec.origin) + "camera: " + e.what());
  }
  return view;
}

Vec3 to_light_from_angles(const View& view, double gamma_rad, double azimuth_rad) {
  const Vec3 f = glm::normalize(view.forward);
  const Vec3 u = glm::normalize(orthogonal_up(view.up, f));
  const Vec3 r = glm::cross(f, u);
  return glm::normalize(std::cos(gamma_rad) * f +
                        std::sin(gamma_rad) *
                            (std::cos(azimuth_rad) * u + std::sin(azimuth_rad) * r));
}

Light resolve_light(const ViewLightSpec& spec, const View& view, const Light& fallback) {
  Light light = fallback;
  if (spec.light_direction) {
    light.kind = LightKind::directional;
    light.direction = glm::normalize(*spec.light_direction);
  } else if (spec.light_gamma_deg) {
    light.kind = LightKind::directional;
    light.direction = -to_light_from_angles(view, *spec.light_gamma_deg * kDegree,
                                            spec.light_azimuth_deg.value_or(0.0) * kDegree);
  } else if (spec.light_point) {
    light.kind = LightKind::point;
    light.position = *spec.light_point;
  }
  try {
    light.validate();
  } catch (const InputError& e) {
    throw InputError(prefix(spec.origin) + e.what());
  }
  return light;
}

Vec3 parse_vec3(std::string_view text, const std::string& what) {
  Vec3 v;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t comma = i < 2 ? text.find(',', start) : text.size();
    if (comma == std::string_view::npos) break;
    std::string_view part = text.substr(start, comma - start);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
    double x = 0;
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), x);
    if (part.empty() || error != std::errc() || end != part.data() + part.size() ||
        !std::isfinite(x)) {
      throw InputError(what + ": \"" + std::string(text) + "\" is not three finite numbers x,y,z");
    }
    v[i] = x;
    start = comma + 1;
    if (i == 2) return v;
  }
  throw InputError(what + ": \"" + std::string(text) + "\" is not three finite numbers x,y,z");
}

}  // namespace logpsm
