#pragma once
// The CLI's input contract (docs/robustness.md, "The input contract"): every flag value is
// checked here, or by the library's own validation (hw::validate for raster settings,
// validate(ViewLightSpec) for view and light values), before a scene is loaded. A bad value is
// an InputError (exit status 2) whose message names the flag, the value, the unit and the valid
// range: "--alpha = 1.5: must be in (0, 1) (Eq. 81 resolution bias, no unit)".
#include "logpsm/hw/hw_config.h"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace logpsm {
struct ShadowSettings;
}

namespace logpsm::app {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// An interval of valid values, with the unit for the message ("degrees"; "" for none).
struct NumberRange {
  double lo = -kUnbounded, hi = kUnbounded;
  bool lo_open = false, hi_open = false;
  const char* unit = "";
  std::string text() const;  // "in (0, 1)", ">= 0", "any finite value"
  bool contains(double v) const;
};

// InputError "FLAG = VALUE: must be RANGE UNIT" unless `value` is finite and in range.
void check_number(std::string_view flag, double value, const NumberRange& range);
// Integers: "FLAG = VALUE: must be in [LO, HI] UNIT".
void check_integer(std::string_view flag, long long value, long long lo, long long hi,
                   const char* unit);
// A whole number in [lo, hi] from text (no sign, no fraction, no exponent): a seed or count.
uint64_t parse_unsigned(const std::string& text, std::string_view flag, uint64_t lo, uint64_t hi,
                        const char* unit);
// A finite number from text (lists such as sweep's --gamma 30,60), then check_number.
double parse_number(const std::string& text, std::string_view flag, const NumberRange& range);

// Raster settings given as flags of their own (render's --exp-entries, sweep's --threads):
// each sets one HwConfig key, parsed by set_hw_config and range-checked by hw::validate, so a
// flag and the key it sets (`hw --set`) have one rule and one message, which names the flag and
// the key: "--exp-entries (sets exp.entries) = 0 entries: must be in [1, 2^20]".
struct RasterFlag {
  const char* flag;
  const char* key;
  std::optional<std::string> value;  // not given: the key keeps its value
};
hw::HwConfig hw_config_from_flags(const std::vector<RasterFlag>& flags,
                                  const hw::HwConfig& base = hw::HwConfig{});

// render's and sweep's shadow settings: --alpha in (0, 1), --bias-constant in [0, 2^20] LSB,
// --bias-slope in [0, 64], the budget in 1..2^28 texels, the raster settings (hw::validate,
// naming the keys; the flags that set them were checked by hw_config_from_flags).
void check_shadow_settings(const ShadowSettings& settings);

// Algorithm names of a --algo list: each implemented (or `bound` when allowed), none twice.
// zpK with K outside 1..64 says so; an unknown name lists the valid ones.
void check_algorithm_names(const std::vector<std::string>& names, std::string_view flag,
                           bool allow_bound = false);

// An output folder that does not exist yet is created later, by the run: checked here, before
// any heavy work, without creating anything: the folder (or its nearest existing ancestor) must
// be a folder in which this process can create a file (probed with a temporary file of the
// atomic-output pattern, removed at once). InputError naming the flag otherwise.
void check_output_folder(const std::filesystem::path& dir, std::string_view flag);
// An output file: its folder must exist and be writable, the path must not be a folder.
void check_output_file(const std::filesystem::path& file, std::string_view flag);
// create_directories, with an InputError naming the flag instead of a filesystem_error.
void create_output_folder(const std::filesystem::path& dir, std::string_view flag);

}  // namespace logpsm::app
