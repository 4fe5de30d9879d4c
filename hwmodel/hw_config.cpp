#include "logpsm/hw/hw_config.h"

#include "logpsm/core/error.h"

#include <nlohmann/json.hpp>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <type_traits>

namespace logpsm::hw {
namespace {

struct Field {
  const char* key;
  const char* type;  // integer | real | boolean | choice
  const char* unit;
  const char* range;
  const char* description;
  std::function<void(HwConfig&, const std::string&)> set;
  std::function<std::string(const HwConfig&)> get;
};

const Field* find_field(const std::string& key);

// A value that does not parse: the message adds the key's unit and description (its range).
[[noreturn]] void bad_value(const std::string& key, const std::string& value, const char* what) {
  std::string detail = " = \"" + value + "\": " + what;
  if (const Field* f = find_field(key)) {
    detail += " (";
    detail += *f->unit ? std::string(f->unit) + ": " : std::string();
    detail += f->description;
    detail += ", ";
    detail += f->range;
    detail += ")";
  }
  throw HwConfigError(key, detail);
}

[[noreturn]] void out_of_range(const char* key, const std::string& value, const char* unit,
                               const std::string& rule) {
  throw HwConfigError(key, " = " + value + (*unit ? " " : "") + unit + ": " + rule);
}

// Checked when set (a sweep's points fail before any work) and by validate(), one message.
void check_exp_entries(int64_t entries) {
  if (entries < 1 || entries > (1 << 20))
    out_of_range("exp.entries", std::to_string(entries), "entries", "must be in [1, 2^20]");
}
void check_exp_bits(int64_t bits) {
  if (bits < 4 || bits > 52)
    out_of_range("exp.bits", std::to_string(bits), "bits", "must be in [4, 52]");
}

int64_t parse_int(const std::string& key, const std::string& text) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) bad_value(key, text, "not an integer");
  return value;
}

double parse_double(const std::string& key, const std::string& text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value))
    bad_value(key, text, "not a finite number");
  return value;
}

bool parse_bool(const std::string& key, const std::string& text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  bad_value(key, text, "expected true or false");
}

// The shortest text that reads back to the same double ("1e-06", not "9.9999999999999995e-07").
std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// An int field narrowed after range checking in validate(); a value beyond int is refused here.
template <class T>
Field int_field(const char* key, const char* unit, const char* range, const char* description,
                T HwConfig::*section, auto member) {
  return Field{key,
               "integer",
               unit,
               range,
               description,
               [=](HwConfig& c, const std::string& v) {
                 const int64_t x = parse_int(key, v);
                 using M = std::remove_reference_t<decltype((c.*section).*member)>;
                 if (x < int64_t(std::numeric_limits<M>::min()) ||
                     (x > 0 && uint64_t(x) > uint64_t(std::numeric_limits<M>::max()))) {
                   bad_value(key, v, "out of range");
                 }
                 (c.*section).*member = M(x);
               },
               [=](const HwConfig& c) { return std::to_string((c.*section).*member); }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = [] {
    std::vector<Field> f;
    using R = RasterConfig;
    using M = MemoryConfig;
    f.push_back(int_field("raster.bin_size", "texels", "power of two in [8, 128]",
                          "bin (tile-list) size", &HwConfig::raster, &R::tile_size));
    f.push_back(int_field("raster.block_size", "texels", "power of two in [2, 128]",
                          "first traversal level inside a bin; min(block_size, bin_size) is used",
                          &HwConfig::raster, &R::block_size));
    f.push_back(int_field("raster.sub_block_size", "texels", "power of two in [2, 128]",
                          "second traversal level; min(sub_block_size, block) is used",
                          &HwConfig::raster, &R::sub_block_size));
    f.push_back(int_field("raster.page_size", "texels",
                          "0 = dense, else a power of two in [8, 16384], at least bin_size",
                          "sparse maps: pages the lookups mark, the rest is not rasterized",
                          &HwConfig::raster, &R::page_size));
    f.push_back(int_field("raster.threads", "threads", "[0, 1024]",
                          "worker threads, 0 = all cores (results do not depend on it)",
                          &HwConfig::raster, &R::threads));
    f.push_back(Field{
        "raster.counters", "boolean", "", "true | false",
        "keep the traversal and depth counters (false measures their cost)",
        [](HwConfig& c, const std::string& v) {
          c.raster.count_events = parse_bool("raster.counters", v);
        },
        [](const HwConfig& c) { return std::string(c.raster.count_events ? "true" : "false"); }});
    f.push_back(int_field("setup.subtexel_bits", "bits", "[1, 16]",
                          "fraction bits of S (and of linear P)", &HwConfig::raster,
                          &R::subtexel_bits));
    f.push_back(int_field(
        "setup.p_fraction_bits", "bits", "[0, 58]",
        "fraction bits of log-map P, 0 = derive from f/n and r_t (docs/hardware-model.md)",
        &HwConfig::raster, &R::p_fraction_bits));
    f.push_back(Field{"clipper.w_epsilon", "real", "w", "> 0", "near clip plane w >= w_epsilon",
                      [](HwConfig& c, const std::string& v) {
                        c.raster.clip_w_epsilon = parse_double("clipper.w_epsilon", v);
                      },
                      [](const HwConfig& c) { return format_double(c.raster.clip_w_epsilon); }});
    f.push_back(Field{"exp.mode", "choice", "", "exact | table | table_lerp", "exp unit model",
                      [](HwConfig& c, const std::string& v) {
                        if (v == "exact") {
                          c.raster.exp.mode = ExpMode::exact;
                        } else if (v == "table") {
                          c.raster.exp.mode = ExpMode::table;
                        } else if (v == "table_lerp") {
                          c.raster.exp.mode = ExpMode::table_lerp;
                        } else {
                          bad_value("exp.mode", v, "expected exact, table or table_lerp");
                        }
                      },
                      [](const HwConfig& c) { return std::string(to_string(c.raster.exp.mode)); }});
    f.push_back(Field{"exp.entries", "integer", "entries", "[1, 2^20]",
                      "N, table entries of g(f) = (2^f - 1) / f",
                      [](HwConfig& c, const std::string& v) {
                        const int64_t x = parse_int("exp.entries", v);
                        check_exp_entries(x);
                        c.raster.exp.entries = int(x);
                      },
                      [](const HwConfig& c) { return std::to_string(c.raster.exp.entries); }});
    f.push_back(Field{"exp.bits", "integer", "bits", "[4, 52]",
                      "F, fraction bits of the table entries and output",
                      [](HwConfig& c, const std::string& v) {
                        const int64_t x = parse_int("exp.bits", v);
                        check_exp_bits(x);
                        c.raster.exp.output_bits = int(x);
                      },
                      [](const HwConfig& c) { return std::to_string(c.raster.exp.output_bits); }});
    f.push_back(
        Field{"exp.linear_fallback_c1", "real", "1", "[0, 1)",
              "below this |c1| a log map is rasterized linearly",
              [](HwConfig& c, const std::string& v) {
                c.raster.linear_fallback_c1 = parse_double("exp.linear_fallback_c1", v);
              },
              [](const HwConfig& c) { return format_double(c.raster.linear_fallback_c1); }});
    f.push_back(int_field("depth.bits", "bits", "24 | 32", "stored depth bits", &HwConfig::raster,
                          &R::depth_bits));
    f.push_back(Field{"depth.slope_bias", "real", "1", "[0, 64] in 1/256 steps",
                      "slope-scaled polygon offset in log space: factor of the per-row depth "
                      "change across a texel",
                      [](HwConfig& c, const std::string& v) {
                        c.raster.slope_bias = parse_double("depth.slope_bias", v);
                      },
                      [](const HwConfig& c) { return format_double(c.raster.slope_bias); }});
    f.push_back(int_field("depth.constant_bias", "LSB", "[0, 2^20]", "constant polygon offset",
                          &HwConfig::raster, &R::constant_bias));
    f.push_back(Field{
        "depth.compressor", "choice", "",
        "raw | plane_st | plane_sy | ddpcm | linear_gpu | warp_aware", "write-back compressor",
        [](HwConfig& c, const std::string& v) {
          for (DepthCompressorKind k :
               {DepthCompressorKind::raw, DepthCompressorKind::plane_st,
                DepthCompressorKind::plane_sy, DepthCompressorKind::ddpcm,
                DepthCompressorKind::linear_gpu, DepthCompressorKind::warp_aware}) {
            if (v == to_string(k)) {
              c.compression.compressor = k;
              return;
            }
          }
          bad_value("depth.compressor", v,
                    "expected raw, plane_st, plane_sy, ddpcm, linear_gpu or warp_aware");
        },
        [](const HwConfig& c) { return std::string(to_string(c.compression.compressor)); }});
    f.push_back(int_field("depth.tile", "texels", "4 | 8 | 16",
                          "depth tile of compression and the tile cache", &HwConfig::compression,
                          &CompressionConfig::tile_size));
    f.push_back(int_field("memory.tile_cache_bytes", "bytes", ">= one tile, <= 2^30",
                          "depth tile cache (holds uncompressed tiles)", &HwConfig::memory,
                          &M::tile_cache_bytes));
    f.push_back(Field{"memory.replay", "choice", "", "binned | immediate",
                      "order of the depth tile accesses through the tile cache: bin by bin, or "
                      "triangle by triangle in submission order (immediate mode)",
                      [](HwConfig& c, const std::string& v) {
                        if (v == "binned") {
                          c.memory.replay = ReplayOrder::binned;
                        } else if (v == "immediate") {
                          c.memory.replay = ReplayOrder::immediate;
                        } else {
                          bad_value("memory.replay", v, "expected binned or immediate");
                        }
                      },
                      [](const HwConfig& c) { return std::string(to_string(c.memory.replay)); }});
    f.push_back(Field{
        "hiz.enabled", "boolean", "", "true | false",
        "Hi-Z unit: cull accesses whose depth is >= the Hi-Z tile's maximum stored depth",
        [](HwConfig& c, const std::string& v) {
          c.memory.hiz.enabled = parse_bool("hiz.enabled", v);
        },
        [](const HwConfig& c) { return std::string(c.memory.hiz.enabled ? "true" : "false"); }});
    f.push_back(Field{"hiz.tile_size", "integer", "texels", "power of two in [4, 64]",
                      "Hi-Z tile (minimum and maximum stored depth per tile)",
                      [](HwConfig& c, const std::string& v) {
                        const int64_t x = parse_int("hiz.tile_size", v);
                        if (x < 0 || x > 1 << 20) bad_value("hiz.tile_size", v, "out of range");
                        c.memory.hiz.tile_size = int(x);
                      },
                      [](const HwConfig& c) { return std::to_string(c.memory.hiz.tile_size); }});
    f.push_back(int_field("memory.burst_bytes", "bytes", "power of two in [8, 256]", "DRAM burst",
                          &HwConfig::memory, &M::burst_bytes));
    f.push_back(Field{
        "memory.fast_clear", "boolean", "", "true | false",
        "clear by per-tile metadata (true) or by writing every texel",
        [](HwConfig& c, const std::string& v) {
          c.memory.fast_clear = parse_bool("memory.fast_clear", v);
        },
        [](const HwConfig& c) { return std::string(c.memory.fast_clear ? "true" : "false"); }});
    f.push_back(int_field("memory.texture_cache_bytes", "bytes", "multiple of ways * line, <= 2^30",
                          "shadow-map texture cache", &HwConfig::memory, &M::texture_cache_bytes));
    f.push_back(int_field("memory.texture_cache_ways", "ways", "[1, 64]", "associativity",
                          &HwConfig::memory, &M::texture_cache_ways));
    f.push_back(int_field("memory.texture_line_bytes", "bytes", "16 | 64 | 256",
                          "texture cache line (2x2, 4x4, 8x8 texels of 4 bytes)", &HwConfig::memory,
                          &M::texture_line_bytes));
    // The timing model (timing.h): throughputs per clock; defaults and their sources in
    // docs/hardware-model.md, "Timing model". They never change a map, only cycles.
    using T = TimingConfig;
    f.push_back(Field{"timing.clock_mhz", "real", "MHz", "(0, 10^5]",
                      "clock of every unit, for maps per second",
                      [](HwConfig& c, const std::string& v) {
                        c.timing.clock_mhz = parse_double("timing.clock_mhz", v);
                      },
                      [](const HwConfig& c) { return format_double(c.timing.clock_mhz); }});
    f.push_back(int_field("timing.raster_engines", "engines", "[1, 256]",
                          "traversal engines; the bins are shared evenly among them",
                          &HwConfig::timing, &T::raster_engines));
    f.push_back(int_field("timing.texels_per_clock", "texels/clock", "[1, 2^16]",
                          "texels each engine edge-tests (partial leaves) or emits (covered) "
                          "per clock",
                          &HwConfig::timing, &T::texels_per_clock));
    f.push_back(int_field("timing.clip_triangles_per_clock", "triangles/clock", "[1, 2^16]",
                          "clipper throughput", &HwConfig::timing, &T::clip_triangles_per_clock));
    f.push_back(int_field("timing.setup_triangles_per_clock", "triangles/clock", "[1, 2^16]",
                          "setup throughput (edges, depth plane, texel box)", &HwConfig::timing,
                          &T::setup_triangles_per_clock));
    f.push_back(int_field("timing.log_evaluations_per_clock", "evaluations/clock", "[1, 2^16]",
                          "forward logarithms of setup's texel boxes (log maps, two per triangle)",
                          &HwConfig::timing, &T::log_evaluations_per_clock));
    f.push_back(int_field("timing.bin_entries_per_clock", "entries/clock", "[1, 2^16]",
                          "binner throughput: (triangle, bin) list entries written",
                          &HwConfig::timing, &T::bin_entries_per_clock));
    f.push_back(int_field("timing.exp_evaluations_per_clock", "evaluations/clock", "[1, 2^16]",
                          "exp unit throughput (row positions p_j)", &HwConfig::timing,
                          &T::exp_evaluations_per_clock));
    f.push_back(int_field("timing.exp_latency", "cycles", "[0, 2^16]",
                          "exp unit latency from t_j to p_j", &HwConfig::timing, &T::exp_latency));
    f.push_back(Field{
        "timing.exp_schedule", "choice", "", "per_map | per_bin",
        "exp unit rows once per map at clear (per_map) or per non-empty bin on the fly (per_bin)",
        [](HwConfig& c, const std::string& v) {
          if (v == "per_map") {
            c.timing.exp_schedule = ExpSchedule::per_map;
          } else if (v == "per_bin") {
            c.timing.exp_schedule = ExpSchedule::per_bin;
          } else {
            bad_value("timing.exp_schedule", v, "expected per_map or per_bin");
          }
        },
        [](const HwConfig& c) { return std::string(to_string(c.timing.exp_schedule)); }});
    f.push_back(int_field("timing.depth_tests_per_clock", "depth_tests/clock", "[1, 2^16]",
                          "depth unit throughput", &HwConfig::timing, &T::depth_tests_per_clock));
    f.push_back(int_field("timing.tile_cache_accesses_per_clock", "accesses/clock", "[1, 2^16]",
                          "depth tile cache: (triangle, tile) accesses per clock",
                          &HwConfig::timing, &T::tile_cache_accesses_per_clock));
    f.push_back(int_field("timing.dram_bytes_per_clock", "bytes/clock", "[1, 2^20]",
                          "DRAM bandwidth at timing.clock_mhz", &HwConfig::timing,
                          &T::dram_bytes_per_clock));
    return f;
  }();
  return table;
}

const Field* find_field(const std::string& key) {
  for (const Field& f : fields()) {
    if (key == f.key) return &f;
  }
  return nullptr;
}

std::string valid_keys() {
  std::string list;
  for (const Field& f : fields()) list += (list.empty() ? "" : ", ") + std::string(f.key);
  return list;
}

bool power_of_two_in(int64_t v, int64_t lo, int64_t hi) {
  return v >= lo && v <= hi && std::has_single_bit(uint64_t(v));
}

void flatten(const nlohmann::json& node, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const nlohmann::json& v = it.value();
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
      // 64.0 written as a float still names an integer field's value.
      out.emplace_back(key, d == std::floor(d) && std::fabs(d) < 1e15 ? std::to_string(int64_t(d))
                                                                      : format_double(d));
    } else {
      throw InputError("hw config: " + key + ": expected a number, string, boolean or object");
    }
  }
}

}  // namespace

const char* to_string(DepthCompressorKind kind) {
  switch (kind) {
    case DepthCompressorKind::raw:
      return "raw";
    case DepthCompressorKind::plane_st:
      return "plane_st";
    case DepthCompressorKind::plane_sy:
      return "plane_sy";
    case DepthCompressorKind::ddpcm:
      return "ddpcm";
    case DepthCompressorKind::linear_gpu:
      return "linear_gpu";
    case DepthCompressorKind::warp_aware:
      return "warp_aware";
  }
  return "?";
}

const char* to_string(ExpMode mode) {
  switch (mode) {
    case ExpMode::exact:
      return "exact";
    case ExpMode::table:
      return "table";
    case ExpMode::table_lerp:
      return "table_lerp";
  }
  return "?";
}

const char* to_string(ReplayOrder order) {
  switch (order) {
    case ReplayOrder::binned:
      return "binned";
    case ReplayOrder::immediate:
      return "immediate";
  }
  return "?";
}

std::vector<HwConfigKey> hw_config_keys() {
  std::vector<HwConfigKey> keys;
  const HwConfig defaults;
  for (const Field& f : fields())
    keys.push_back({f.key, f.type, f.unit, f.get(defaults), f.range, f.description});
  return keys;
}

void set_hw_config(HwConfig& config, const std::string& key, const std::string& value) {
  const Field* field = find_field(key);
  if (field == nullptr) {
    throw InputError("hw config: unknown key \"" + key + "\" (valid keys: " + valid_keys() + ")");
  }
  field->set(config, value);
}

void apply_hw_override(HwConfig& config, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set \"" + assignment + "\": expected key=value, e.g. exp.entries=32");
  }
  set_hw_config(config, assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string get_hw_config(const HwConfig& config, const std::string& key) {
  const Field* field = find_field(key);
  if (field == nullptr) throw InputError("hw config: unknown key \"" + key + "\"");
  return field->get(config);
}

void validate(const HwConfig& c) {
  const RasterConfig& r = c.raster;
  const auto check = [](bool ok, const char* key, const std::string& value, const char* unit,
                        const std::string& rule) {
    if (!ok) out_of_range(key, value, unit, rule);
  };
  const auto s = [](auto v) { return std::to_string(v); };
  check(power_of_two_in(r.tile_size, 8, 128), "raster.bin_size", s(r.tile_size), "texels",
        "must be a power of two in [8, 128]");
  check(power_of_two_in(r.block_size, 2, 128), "raster.block_size", s(r.block_size), "texels",
        "must be a power of two in [2, 128] (above bin_size it is bin_size)");
  check(power_of_two_in(r.sub_block_size, 2, 128), "raster.sub_block_size", s(r.sub_block_size),
        "texels", "must be a power of two in [2, 128] (above block_size it is block_size)");
  check(r.page_size == 0 || (power_of_two_in(r.page_size, 8, 16384) && r.page_size >= r.tile_size),
        "raster.page_size", s(r.page_size), "texels",
        "must be 0 (dense) or a power of two in [8, 16384] and at least raster.bin_size");
  check(r.threads >= 0 && r.threads <= 1024, "raster.threads", s(r.threads), "threads",
        "must be in [0, 1024]");
  check(r.subtexel_bits >= 1 && r.subtexel_bits <= 16, "setup.subtexel_bits", s(r.subtexel_bits),
        "bits", "must be in [1, 16]");
  check(r.p_fraction_bits >= 0 && r.p_fraction_bits <= 58, "setup.p_fraction_bits",
        s(r.p_fraction_bits), "bits", "must be in [0, 58] (0 = derive)");
  check(r.clip_w_epsilon > 0 && std::isfinite(r.clip_w_epsilon), "clipper.w_epsilon",
        format_double(r.clip_w_epsilon), "w", "must be finite and > 0");
  check_exp_entries(r.exp.entries);
  check_exp_bits(r.exp.output_bits);
  check(r.linear_fallback_c1 >= 0 && r.linear_fallback_c1 < 1, "exp.linear_fallback_c1",
        format_double(r.linear_fallback_c1), "", "must be in [0, 1)");
  check(r.depth_bits == 24 || r.depth_bits == 32, "depth.bits", s(r.depth_bits), "bits",
        "must be 24 or 32");
  check(r.slope_bias >= 0 && r.slope_bias <= 64, "depth.slope_bias", format_double(r.slope_bias),
        "", "must be in [0, 64]");
  check(r.constant_bias >= 0 && r.constant_bias <= (1 << 20), "depth.constant_bias",
        s(r.constant_bias), "LSB", "must be in [0, 2^20]");
  const int t = c.compression.tile_size;
  check(t == 4 || t == 8 || t == 16, "depth.tile", s(t), "texels", "must be 4, 8 or 16");
  const MemoryConfig& m = c.memory;
  const uint64_t tile_bytes = uint64_t(t) * uint64_t(t) * 4;
  check(m.tile_cache_bytes >= tile_bytes && m.tile_cache_bytes <= (uint64_t{1} << 30),
        "memory.tile_cache_bytes", s(m.tile_cache_bytes), "bytes",
        "must hold at least one depth tile (" + s(tile_bytes) + " bytes) and be <= 2^30");
  check(power_of_two_in(m.hiz.tile_size, 4, 64), "hiz.tile_size", s(m.hiz.tile_size), "texels",
        "must be a power of two in [4, 64]");
  check(power_of_two_in(m.burst_bytes, 8, 256), "memory.burst_bytes", s(m.burst_bytes), "bytes",
        "must be a power of two in [8, 256]");
  check(m.texture_line_bytes == 16 || m.texture_line_bytes == 64 || m.texture_line_bytes == 256,
        "memory.texture_line_bytes", s(m.texture_line_bytes), "bytes", "must be 16, 64 or 256");
  check(m.texture_cache_ways >= 1 && m.texture_cache_ways <= 64, "memory.texture_cache_ways",
        s(m.texture_cache_ways), "ways", "must be in [1, 64]");
  const uint64_t set_bytes = uint64_t(m.texture_cache_ways) * uint64_t(m.texture_line_bytes);
  check(m.texture_cache_bytes >= set_bytes && m.texture_cache_bytes <= (uint64_t{1} << 30) &&
            m.texture_cache_bytes % set_bytes == 0,
        "memory.texture_cache_bytes", s(m.texture_cache_bytes), "bytes",
        "must be a multiple of ways * line bytes (" + s(set_bytes) + ") and <= 2^30");
  const TimingConfig& tm = c.timing;
  check(tm.clock_mhz > 0 && tm.clock_mhz <= 1e5, "timing.clock_mhz", format_double(tm.clock_mhz),
        "MHz", "must be in (0, 10^5]");
  check(tm.raster_engines >= 1 && tm.raster_engines <= 256, "timing.raster_engines",
        s(tm.raster_engines), "engines", "must be in [1, 256]");
  const auto rate = [&](int v, const char* key, const char* unit, int most, const char* rule) {
    check(v >= 1 && v <= most, key, s(v), unit, rule);
  };
  rate(tm.texels_per_clock, "timing.texels_per_clock", "texels/clock", 1 << 16,
       "must be in [1, 2^16]");
  rate(tm.clip_triangles_per_clock, "timing.clip_triangles_per_clock", "triangles/clock", 1 << 16,
       "must be in [1, 2^16]");
  rate(tm.setup_triangles_per_clock, "timing.setup_triangles_per_clock", "triangles/clock", 1 << 16,
       "must be in [1, 2^16]");
  rate(tm.log_evaluations_per_clock, "timing.log_evaluations_per_clock", "evaluations/clock",
       1 << 16, "must be in [1, 2^16]");
  rate(tm.bin_entries_per_clock, "timing.bin_entries_per_clock", "entries/clock", 1 << 16,
       "must be in [1, 2^16]");
  rate(tm.exp_evaluations_per_clock, "timing.exp_evaluations_per_clock", "evaluations/clock",
       1 << 16, "must be in [1, 2^16]");
  check(tm.exp_latency >= 0 && tm.exp_latency <= (1 << 16), "timing.exp_latency", s(tm.exp_latency),
        "cycles", "must be in [0, 2^16]");
  rate(tm.depth_tests_per_clock, "timing.depth_tests_per_clock", "depth_tests/clock", 1 << 16,
       "must be in [1, 2^16]");
  rate(tm.tile_cache_accesses_per_clock, "timing.tile_cache_accesses_per_clock", "accesses/clock",
       1 << 16, "must be in [1, 2^16]");
  rate(tm.dram_bytes_per_clock, "timing.dram_bytes_per_clock", "bytes/clock", 1 << 20,
       "must be in [1, 2^20]");
}

HwConfig parse_hw_config_json(const std::string& text, const HwConfig& base) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("hw config: not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError("hw config: expected a JSON object");
  std::vector<std::pair<std::string, std::string>> assignments;
  flatten(doc, "", assignments);
  HwConfig config = base;
  for (const auto& [key, value] : assignments) set_hw_config(config, key, value);
  validate(config);
  return config;
}

HwConfig load_hw_config(const std::filesystem::path& file, const HwConfig& base) {
  std::ifstream in(file);
  if (!in) throw file_error(file.string(), "cannot open the hw config");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_hw_config_json(text.str(), base);
  } catch (const InputError& e) {
    throw file_error(file.filename().string(), e.what());
  }
}

std::string hw_config_json(const HwConfig& config) {
  nlohmann::ordered_json doc = nlohmann::ordered_json::object();
  for (const Field& f : fields()) doc[f.key] = f.get(config);
  return doc.dump(2);
}

}  // namespace logpsm::hw
