#include "logpsm/config/experiment.h"

#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

namespace logpsm::config {
namespace {

using Json = nlohmann::ordered_json;

// One key of the registry with its setter and getter. Hardware keys delegate to the hardware
// model's own registry (hw_config.h), so that `hw` and the experiment share one definition.
struct Entry {
  ConfigKey key;
  std::function<void(ExperimentConfig&, const std::string&)> set;
  std::function<std::string(const ExperimentConfig&)> get;
};

[[noreturn]] void bad_value(const ConfigKey& k, const std::string& value, const std::string& what) {
  std::string detail = "config: " + k.key + " = \"" + value + "\": " + what + " (";
  if (!k.unit.empty()) detail += k.unit + ", ";
  detail += k.range + ")";
  throw InputError(detail);
}

// The shortest text that reads back to the same double.
std::string format_real(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

double parse_real(const ConfigKey& k, const std::string& text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    bad_value(k, text, "not a finite number");
  return v;
}

uint64_t parse_u64(const ConfigKey& k, const std::string& text) {
  uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) bad_value(k, text, "not an integer");
  return v;
}

int64_t parse_int(const ConfigKey& k, const std::string& text, int64_t lo, int64_t hi) {
  int64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) bad_value(k, text, "not an integer");
  if (v < lo || v > hi) bad_value(k, text, "out of range");
  return v;
}

bool parse_bool(const ConfigKey& k, const std::string& text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  bad_value(k, text, "expected true or false");
}

// "lo < v < hi" style checks for the real keys: open or closed at either end.
struct RealRange {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
};
double parse_real_in(const ConfigKey& k, const std::string& text, RealRange r) {
  const double v = parse_real(k, text);
  const bool ok = (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
  if (!ok) bad_value(k, text, "out of range");
  return v;
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (ch != ' ') {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

// "X,Y,Z" with finite components; kept as text (the apps parse it as their flags do).
std::string checked_vector(const ConfigKey& k, const std::string& text) {
  if (text.empty()) return text;
  const std::vector<std::string> parts = split_commas(text);
  bool ok = parts.size() == 3;
  for (size_t i = 0; ok && i < parts.size(); ++i) {
    double v = 0;
    const char* end = parts[i].data() + parts[i].size();
    const auto [ptr, ec] = std::from_chars(parts[i].data(), end, v);
    ok = ec == std::errc() && ptr == end && std::isfinite(v);
  }
  if (!ok) bad_value(k, text, "not three finite numbers X,Y,Z");
  return text;
}

// "WxH" or "N" (square), each side in [lo, hi].
uint64_t parse_size_product(const ConfigKey& k, const std::string& text, uint64_t lo_total,
                            uint64_t hi_total) {
  const size_t x = text.find('x');
  uint64_t total = 0;
  if (x == std::string::npos) {
    total = parse_u64(k, text);
  } else {
    const uint64_t w = parse_u64(k, text.substr(0, x)), h = parse_u64(k, text.substr(x + 1));
    if (w == 0 || h == 0 || w > (uint64_t{1} << 28) || h > (uint64_t{1} << 28))
      bad_value(k, text, "out of range");
    total = w * h;
  }
  if (total < lo_total || total > hi_total) bad_value(k, text, "out of range");
  return total;
}

std::string optional_text(const std::optional<double>& v) {
  return v ? format_real(*v) : std::string();
}

ConfigKey make_key(const char* key, const char* type, const char* unit, const char* range,
                   const char* description, KeyScope scope) {
  ConfigKey k;
  k.key = key;
  k.type = type;
  k.unit = unit;
  k.range = range;
  k.description = description;
  k.scope = scope;
  return k;
}

// An optional real of the scene spec: empty text unsets it.
Entry optional_real(const char* key, const char* unit, const char* range, const char* description,
                    KeyScope scope, std::optional<double> SceneSpec::*member, RealRange r) {
  Entry e{make_key(key, "real", unit, range, description, scope), {}, {}};
  const ConfigKey k = e.key;
  e.set = [k, member, r](ExperimentConfig& c, const std::string& v) {
    if (v.empty())
      c.scene.*member = std::nullopt;
    else
      c.scene.*member = parse_real_in(k, v, r);
  };
  e.get = [member](const ExperimentConfig& c) { return optional_text(c.scene.*member); };
  return e;
}

Entry vector_text(const char* key, const char* description, KeyScope scope,
                  std::string SceneSpec::*member) {
  Entry e{make_key(key, "vector", "m", "X,Y,Z finite", description, scope), {}, {}};
  const ConfigKey k = e.key;
  e.set = [k, member](ExperimentConfig& c, const std::string& v) {
    c.scene.*member = checked_vector(k, v);
  };
  e.get = [member](const ExperimentConfig& c) { return c.scene.*member; };
  return e;
}

Entry shadow_real(const char* key, const char* unit, const char* range, const char* description,
                  double ShadowSettings::*member, RealRange r) {
  Entry e{make_key(key, "real", unit, range, description, KeyScope::run), {}, {}};
  const ConfigKey k = e.key;
  e.set = [k, member, r](ExperimentConfig& c, const std::string& v) {
    c.shadow.*member = parse_real_in(k, v, r);
  };
  e.get = [member](const ExperimentConfig& c) { return format_real(c.shadow.*member); };
  return e;
}

Entry shadow_bool(const char* key, const char* description, bool ShadowSettings::*member) {
  Entry e{make_key(key, "boolean", "", "true | false", description, KeyScope::run), {}, {}};
  const ConfigKey k = e.key;
  e.set = [k, member](ExperimentConfig& c, const std::string& v) {
    c.shadow.*member = parse_bool(k, v);
  };
  e.get = [member](const ExperimentConfig& c) {
    return std::string(c.shadow.*member ? "true" : "false");
  };
  return e;
}

std::vector<Entry> build_entries() {
  std::vector<Entry> t;
  using S = SceneSpec;
  // Scene and view.
  {
    Entry e{make_key("scene.name", "text", "", "town | plane-poles | street | FILE.gltf/.glb",
                     "the scene: a procedural one or a glTF 2.0 file", KeyScope::scene),
            [](ExperimentConfig& c, const std::string& v) {
              if (v.empty()) throw InputError("config: scene.name = \"\": names no scene");
              c.scene.name = v;
            },
            [](const ExperimentConfig& c) { return c.scene.name; }};
    t.push_back(e);
  }
  {
    Entry e{make_key("scene.seed", "integer", "", "[0, 2^64-1]", "seed of the procedural scenes",
                     KeyScope::scene),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.scene.seed); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) { c.scene.seed = parse_u64(k, v); };
    t.push_back(e);
  }
  t.push_back(Entry{make_key("view.file", "text", "", "a view/light JSON file, empty = none",
                             "camera and light from a view file (data/views/)", KeyScope::scene),
                    [](ExperimentConfig& c, const std::string& v) { c.scene.view_file = v; },
                    [](const ExperimentConfig& c) { return c.scene.view_file; }});
  {
    Entry e{make_key("view.image", "size", "pixels", "WxH, 1..16384 each, empty = the view's",
                     "image size", KeyScope::scene),
            {},
            [](const ExperimentConfig& c) { return c.scene.image; }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      if (!v.empty()) {
        const size_t x = v.find('x');
        if (x == std::string::npos) bad_value(k, v, "expected WxH");
        parse_int(k, v.substr(0, x), 1, 16384);
        parse_int(k, v.substr(x + 1), 1, 16384);
      }
      c.scene.image = v;
    };
    t.push_back(e);
  }
  t.push_back(optional_real("view.fov", "degrees", "(0, 180), empty = the view's",
                            "vertical field of view", KeyScope::scene, &S::fov_deg,
                            {0, 180, true, true}));
  t.push_back(optional_real("view.near", "m", "> 0, empty = the view's", "near plane distance",
                            KeyScope::scene, &S::near, {0, INFINITY, true, false}));
  t.push_back(optional_real("view.far", "m", "> 0, empty = the view's", "far plane distance",
                            KeyScope::scene, &S::far, {0, INFINITY, true, false}));
  t.push_back(optional_real("view.far_over_near", "1", "> 1, empty = the view's",
                            "far/near ratio: keeps far, sets near = far / ratio", KeyScope::scene,
                            &S::far_over_near, {1, INFINITY, true, false}));
  t.push_back(
      vector_text("camera.position", "camera position", KeyScope::scene, &S::camera_position));
  t.push_back(
      vector_text("camera.target", "camera target point", KeyScope::scene, &S::camera_target));
  t.push_back(vector_text("camera.direction", "camera view direction", KeyScope::scene,
                          &S::camera_direction));
  t.push_back(vector_text("camera.up", "camera up vector", KeyScope::scene, &S::camera_up));
  // One light.
  t.push_back(optional_real("light.gamma", "degrees", "[0, 180], empty = the view's",
                            "light: angle between the light's direction and the view direction",
                            KeyScope::light, &S::gamma_deg, {0, 180}));
  t.push_back(optional_real("light.azimuth", "degrees", "finite, empty = the view's (60)",
                            "light: azimuth of the light about the view direction", KeyScope::light,
                            &S::azimuth_deg, {}));
  t.push_back(vector_text("light.direction", "light: the direction a directional light travels",
                          KeyScope::light, &S::light_direction));
  t.push_back(vector_text("light.point", "light: a point light's position", KeyScope::light,
                          &S::point_light));
  // A sweep's light distribution.
  {
    Entry e{make_key("lights.count", "integer", "lights", "[0, 100000], 0 = lights.gammas",
                     "light directions stratified over the hemisphere above the scene",
                     KeyScope::lights),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.lights.count); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      c.lights.count = int(parse_int(k, v, 0, 100000));
    };
    t.push_back(e);
  }
  {
    Entry e{make_key("lights.seed", "integer", "", "[0, 2^64-1]", "seed of the light directions",
                     KeyScope::lights),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.lights.seed); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) { c.lights.seed = parse_u64(k, v); };
    t.push_back(e);
  }
  {
    Entry e{
        make_key("lights.sphere", "boolean", "", "true | false",
                 "sample the whole sphere of directions instead of the upper hemisphere",
                 KeyScope::lights),
        {},
        [](const ExperimentConfig& c) { return std::string(c.lights.sphere ? "true" : "false"); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) { c.lights.sphere = parse_bool(k, v); };
    t.push_back(e);
  }
  {
    Entry e{
        make_key("lights.gammas", "list", "degrees", "each in [0, 180]",
                 "instead of lights.count: one light per gamma at light.azimuth", KeyScope::lights),
        {},
        [](const ExperimentConfig& c) {
          std::vector<std::string> v;
          for (double g : c.lights.gammas_deg) v.push_back(format_real(g));
          return join(v);
        }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      c.lights.gammas_deg.clear();
      for (const std::string& g : split_commas(v))
        c.lights.gammas_deg.push_back(parse_real_in(k, g, {0, 180}));
    };
    t.push_back(e);
  }
  // The run.
  t.push_back(
      Entry{make_key("run.algorithms", "list", "", "names of `logpsm analyze --list`, each once",
                     "the parameterizations rendered", KeyScope::run),
            [](ExperimentConfig& c, const std::string& v) { c.algorithms = split_commas(v); },
            [](const ExperimentConfig& c) { return join(c.algorithms); }});
  {
    Entry e{make_key("shadow.texels", "size", "texels", "N or WxH, 1..2^28 texels",
                     "texel budget per algorithm, over all its partitions", KeyScope::run),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.shadow.texels); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      c.shadow.texels = parse_size_product(k, v, 1, uint64_t{1} << 28);
    };
    t.push_back(e);
  }
  using SS = ShadowSettings;
  t.push_back(shadow_real("shadow.alpha", "1", "(0, 1)", "Eq. 81 resolution bias between s and t",
                          &SS::alpha, {0, 1, true, true}));
  t.push_back(shadow_bool("shadow.clip_to_scene",
                          "fit the plan to the scene's bounds inside the frustum (false: to the "
                          "whole frustum)",
                          &SS::clip_to_scene));
  t.push_back(shadow_bool("shadow.pseudo_near",
                          "fit the plan to the visible depth range (Sec. 7.1)", &SS::pseudo_near));
  {
    Entry e{make_key("shadow.fit", "choice", "", "frustum | visible",
                     "what each partition's map is fitted to: the view frustum clipped to the "
                     "scene, or the visible points it serves (pseudo-near plane included; "
                     "partitions no visible pixel selects get no texels)",
                     KeyScope::run),
            {},
            [](const ExperimentConfig& c) { return std::string(to_string(c.shadow.fit)); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      if (v == "frustum")
        c.shadow.fit = PlanFit::frustum;
      else if (v == "visible")
        c.shadow.fit = PlanFit::visible;
      else
        bad_value(k, v, "unknown fit");
    };
    t.push_back(e);
  }
  t.push_back(shadow_bool("shadow.cos_theta", "include the 1/cos^2(theta) factor in S",
                          &SS::include_cos_theta));
  t.push_back(shadow_real("shadow.bias_constant", "LSB", "[0, 2^20]",
                          "lookup depth bias in LSBs of the stored depth", &SS::bias_constant,
                          {0, double(1 << 20)}));
  t.push_back(shadow_real("shadow.bias_slope", "1", "[0, 64]",
                          "lookup slope-scaled bias: factor of the light-depth change across one "
                          "texel",
                          &SS::bias_slope, {0, 64}));
  t.push_back(shadow_real("shadow.bias_slope_max", "1", "[0, 1]",
                          "cap of the slope-scaled bias, in the depth range", &SS::bias_slope_max,
                          {0, 1}));
  {
    Entry e{make_key("shadow.edge_radius", "integer", "pixels", "[0, 64]",
                     "a mismatch within this many pixels of a true shadow edge is near the edge",
                     KeyScope::run),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.shadow.edge_radius); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      c.shadow.edge_radius = int(parse_int(k, v, 0, 64));
    };
    t.push_back(e);
  }
  {
    Entry e{make_key("shadow.refine_ray_budget", "integer", "rays", "[0, 2^32]",
                     "rays per frame for refining the comparison with truth", KeyScope::run),
            {},
            [](const ExperimentConfig& c) { return std::to_string(c.shadow.refine_ray_budget); }};
    const ConfigKey k = e.key;
    e.set = [k](ExperimentConfig& c, const std::string& v) {
      c.shadow.refine_ray_budget = uint64_t(parse_int(k, v, 0, int64_t{1} << 32));
    };
    t.push_back(e);
  }
  // Every hardware key, through the hardware model's registry.
  for (const hw::HwConfigKey& hk : hw::hw_config_keys()) {
    ConfigKey k;
    k.key = hk.key;
    k.type = hk.type;
    k.unit = hk.unit;
    k.range = hk.range;
    k.description = hk.description;
    k.scope = KeyScope::hardware;
    k.affects_results = hk.key != "raster.threads" && hk.key != "raster.counters";
    k.log_maps_only = hk.key.rfind("exp.", 0) == 0 || hk.key == "setup.p_fraction_bits";
    const std::string name = hk.key;
    t.push_back(
        Entry{k,
              [name](ExperimentConfig& c, const std::string& v) {
                hw::HwConfig h = c.hw();
                try {
                  hw::set_hw_config(h, name, v);
                } catch (const hw::HwConfigError& e) {
                  throw InputError("config: " + e.key() + e.detail());
                }
                c.set_hw(h);
              },
              [name](const ExperimentConfig& c) { return hw::get_hw_config(c.hw(), name); }});
  }
  const ExperimentConfig defaults;
  for (Entry& e : t) e.key.default_value = e.get(defaults);
  return t;
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = build_entries();
  return table;
}

const Entry* find_entry(const std::string& key) {
  for (const Entry& e : entries())
    if (e.key.key == key) return &e;
  return nullptr;
}

// The valid keys sharing the unknown key's first part ("exp." for "exp.entires"), or all.
std::string suggestions(const std::string& key) {
  const std::string section = key.substr(0, key.find('.') + 1);
  std::string same, all;
  for (const Entry& e : entries()) {
    all += (all.empty() ? "" : ", ") + e.key.key;
    if (!section.empty() && e.key.key.rfind(section, 0) == 0)
      same += (same.empty() ? "" : ", ") + e.key.key;
  }
  return same.empty() ? "valid keys: " + all + "; `logpsm config --list` describes them"
                      : "keys of " + section.substr(0, section.size() - 1) + ": " + same;
}

void flatten(const Json& node, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const Json& v = it.value();
    if (v.is_object()) {
      flatten(v, key, out);
    } else if (v.is_string()) {
      out.emplace_back(key, v.get<std::string>());
    } else if (v.is_boolean()) {
      out.emplace_back(key, v.get<bool>() ? "true" : "false");
    } else if (v.is_number_integer() || v.is_number_unsigned()) {
      out.emplace_back(key, v.dump());
    } else if (v.is_number_float()) {
      const double d = v.get<double>();
      out.emplace_back(key, d == std::floor(d) && std::fabs(d) < 1e15 ? std::to_string(int64_t(d))
                                                                      : format_real(d));
    } else if (v.is_array()) {
      std::string text;
      for (const Json& x : v) {
        if (!(x.is_string() || x.is_number()))
          throw InputError("config: " + key + ": a list holds strings or numbers");
        text += (text.empty() ? "" : ",") + (x.is_string() ? x.get<std::string>() : x.dump());
      }
      out.emplace_back(key, text);
    } else {
      throw InputError("config: " + key + ": expected a number, string, boolean, list or object");
    }
  }
}

}  // namespace

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> keys = [] {
    std::vector<ConfigKey> k;
    for (const Entry& e : entries()) k.push_back(e.key);
    return k;
  }();
  return keys;
}

const ConfigKey* find_config_key(const std::string& key) {
  const Entry* e = find_entry(key);
  return e ? &e->key : nullptr;
}

std::vector<std::string> run_config_keys() {
  std::vector<std::string> keys;
  for (const ConfigKey& k : config_keys())
    if ((k.scope == KeyScope::run || k.scope == KeyScope::hardware) && k.affects_results &&
        k.key != "run.algorithms" && k.key != "shadow.texels")
      keys.push_back(k.key);
  return keys;
}

void set_config(ExperimentConfig& config, const std::string& key, const std::string& value) {
  const Entry* e = find_entry(key);
  if (!e) throw InputError("config: unknown key \"" + key + "\" (" + suggestions(key) + ")");
  e->set(config, value);
}

void apply_config_override(ExperimentConfig& config, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set \"" + assignment + "\": expected key=value, e.g. exp.entries=64");
  set_config(config, assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string get_config(const ExperimentConfig& config, const std::string& key) {
  const Entry* e = find_entry(key);
  if (!e) throw InputError("config: unknown key \"" + key + "\" (" + suggestions(key) + ")");
  return e->get(config);
}

void validate_config(const ExperimentConfig& c) {
  if (c.algorithms.empty()) throw InputError("config: run.algorithms names no algorithm");
  for (size_t i = 0; i < c.algorithms.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.algorithms[i] == c.algorithms[j])
        throw InputError("config: run.algorithms names " + c.algorithms[i] + " twice");
  if (c.scene.near && c.scene.far && !(*c.scene.near < *c.scene.far))
    throw InputError("config: view.near = " + format_real(*c.scene.near) +
                     " m must be below view.far = " + format_real(*c.scene.far) + " m");
  if (c.lights.count > 0 && !c.lights.gammas_deg.empty())
    throw InputError(
        "config: give one of lights.count (stratified directions) and lights.gammas, not both");
  try {
    hw::validate(c.hw());
  } catch (const hw::HwConfigError& e) {
    throw InputError("config: " + e.key() + e.detail());
  }
}

ExperimentConfig parse_config_json(const std::string& text, const ExperimentConfig& base) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(std::string("config: not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError("config: expected a JSON object");
  // The format record config_json writes (core/schema.h) is not a setting.
  check_json_schema("config", doc, kConfigSchema);
  doc.erase("format");
  std::vector<std::pair<std::string, std::string>> assignments;
  flatten(doc, "", assignments);
  ExperimentConfig c = base;
  for (size_t i = 0; i < assignments.size(); ++i) {
    for (size_t j = 0; j < i; ++j)
      if (assignments[j].first == assignments[i].first)
        throw InputError("config: " + assignments[i].first + " is given twice");
    set_config(c, assignments[i].first, assignments[i].second);
  }
  validate_config(c);
  return c;
}

ExperimentConfig load_config(const std::filesystem::path& file, const ExperimentConfig& base) {
  std::ifstream in(file);
  if (!in) throw file_error(file.string(), "cannot open the configuration");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_config_json(text.str(), base);
  } catch (const InputError& e) {
    throw file_error(file.filename().string(), e.what());
  }
}

std::string config_json(const ExperimentConfig& config) {
  Json doc = Json::object();
  doc["format"] = format_json<Json>(kConfigSchema);
  for (const Entry& e : entries()) doc[e.key.key] = e.get(config);
  return doc.dump(2);
}

std::string config_table() {
  std::string out;
  for (const ConfigKey& k : config_keys()) {
    out += k.key + "\n";
    out += "    " + k.description + "\n";
    out += "    type " + k.type + ", default " +
           (k.default_value.empty() ? std::string("(none)") : "\"" + k.default_value + "\"") +
           (k.unit.empty() || k.unit == "1" ? std::string() : ", unit " + k.unit) + ", range " +
           k.range + "\n";
  }
  return out;
}

}  // namespace logpsm::config
