#pragma once
// HwConfig: the typed configuration of the whole hardware model (ramulator2/gem5 style). Every
// field has a default, a unit and a range; keys are dotted ("exp.entries"); unknown keys and
// out-of-range values are InputErrors naming the key and its unit. Loadable from a JSON file
// (nested objects or dotted keys) and settable by "key=value" overrides (the CLI's --set).
#include "logpsm/core/error.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/timing.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace logpsm::hw {

// The depth write-back compressor of the memory model (depth_compression.h). A combination
// picks, per tile, the smallest encoding among its modes that reproduces the tile exactly.
enum class DepthCompressorKind {
  raw,         // no compression
  plane_st,    // one/two planes in (s, t) only
  plane_sy,    // one/two planes in (s, Y[row]) only
  ddpcm,       // residual coder only
  linear_gpu,  // plane_st + ddpcm: what a linear GPU would do
  warp_aware,  // plane_sy + ddpcm: the warp-aware variant
};

struct CompressionConfig {
  DepthCompressorKind compressor = DepthCompressorKind::warp_aware;
  int tile_size = 8;  // depth tile of the memory model, texels per side (4, 8, 16)
};

// The order in which the memory model replays the trace's (triangle, depth tile) accesses
// (memory_model.h): bin by bin as the tiled rasterizer runs (binned), or triangle by triangle in
// submission order, each triangle's tiles in raster order, as an immediate-mode one would.
enum class ReplayOrder { binned, immediate };

// The Hi-Z unit of the memory model: per Hi-Z tile the minimum and maximum stored depth, on
// chip; an access whose depths over its covered texels of a Hi-Z tile are all >= that tile's
// maximum fails every LESS test there and is culled before the tile cache.
struct HiZConfig {
  bool enabled = false;
  int tile_size = 8;  // texels per side, power of two in [4, 64]
};

struct MemoryConfig {
  ReplayOrder replay = ReplayOrder::binned;
  HiZConfig hiz;
  uint64_t tile_cache_bytes = 64 * 1024;     // on-chip depth tile cache (uncompressed tiles)
  int burst_bytes = 32;                      // DRAM transfers are whole bursts
  bool fast_clear = true;                    // clear = per-tile metadata, no DRAM writes
  uint64_t texture_cache_bytes = 16 * 1024;  // shadow-map lookups
  int texture_cache_ways = 4;
  int texture_line_bytes = 64;  // one line holds a square block of 4-byte texels
};

struct HwConfig {
  RasterConfig raster;  // raster.*, setup.*, clipper.*, exp.*, depth.bits
  CompressionConfig compression;
  MemoryConfig memory;
  TimingConfig timing;  // timing.*: the timing model's throughputs (timing.h)
};

// The InputError for one key's value (a parse or range error): what() is
// "hw config: KEY = VALUE UNIT: RULE". key() and detail() (" = VALUE UNIT: RULE") let a caller
// that set the key from a flag of its own name the flag instead (`render --exp-entries`).
class HwConfigError : public InputError {
 public:
  HwConfigError(std::string key, std::string detail)
      : InputError("hw config: " + key + detail),
        key_(std::move(key)),
        detail_(std::move(detail)) {}
  const std::string& key() const { return key_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string key_, detail_;
};

// One configuration key: its name, type (integer | real | boolean | choice), unit, default (as
// text), range and description.
struct HwConfigKey {
  std::string key, type, unit, default_value, range, description;
};
std::vector<HwConfigKey> hw_config_keys();

// Sets one field from text ("64", "table_lerp", "true"). InputError for an unknown key (the
// message lists the valid keys) or a value that does not parse; ranges are checked by
// validate().
void set_hw_config(HwConfig& config, const std::string& key, const std::string& value);
// "key=value" (the CLI's --set).
void apply_hw_override(HwConfig& config, const std::string& assignment);
// The current value of a key as text (the inverse of set_hw_config).
std::string get_hw_config(const HwConfig& config, const std::string& key);

// Every range and cross-field constraint; InputError naming the key and unit.
void validate(const HwConfig& config);

// Reads a JSON object: nested objects ({"exp": {"entries": 32}}) or dotted keys
// ({"exp.entries": 32}); numbers, strings and booleans. Validates. InputError naming the file.
HwConfig load_hw_config(const std::filesystem::path& file, const HwConfig& base = HwConfig{});
HwConfig parse_hw_config_json(const std::string& text, const HwConfig& base = HwConfig{});
// Every key with its current value, as a JSON object text with dotted keys.
std::string hw_config_json(const HwConfig& config);

const char* to_string(DepthCompressorKind kind);
const char* to_string(ExpMode mode);
const char* to_string(ReplayOrder order);

}  // namespace logpsm::hw
