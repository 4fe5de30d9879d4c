#include "input_check.h"

#include "logpsm/analysis/storage.h"
#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/param/plan.h"
#include "logpsm/render/frame.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace logpsm::app {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxZPartitions = 64;  // lib/param/plan.cpp's limit for zpK

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

std::string with_unit(std::string text, const char* unit) {
  if (*unit) text += std::string(" ") + unit;
  return text;
}

// "zp0", "zp65+logp": the zpK family with K out of range (K = 0 or more than 64, any digits).
std::optional<std::string> z_partition_count(const std::string& name) {
  if (name.size() < 3 || name.compare(0, 2, "zp") != 0) return std::nullopt;
  size_t i = 2;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
  if (i == 2) return std::nullopt;
  const std::string rest = name.substr(i);
  if (!rest.empty() && rest != "+p" && rest != "+logp") return std::nullopt;
  return name.substr(2, i - 2);
}

}  // namespace

std::string NumberRange::text() const {
  const bool low = std::isfinite(lo), high = std::isfinite(hi);
  if (low && high) {
    return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
           (hi_open ? ")" : "]");
  }
  if (low) return (lo_open ? "> " : ">= ") + number_text(lo);
  if (high) return (hi_open ? "< " : "<= ") + number_text(hi);
  return "finite";
}

bool NumberRange::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

void check_number(std::string_view flag, double value, const NumberRange& range) {
  if (range.contains(value)) return;
  std::string message = std::string(flag) + " = " + number_text(value) + ": ";
  if (!std::isfinite(value)) message += "not a finite number; ";
  const bool any = !std::isfinite(range.lo) && !std::isfinite(range.hi);
  message += any ? std::string("must be a finite number") + (*range.unit ? " of " : "") + range.unit
                 : with_unit("must be " + range.text(), range.unit);
  throw InputError(message);
}

void check_integer(std::string_view flag, long long value, long long lo, long long hi,
                   const char* unit) {
  if (value >= lo && value <= hi) return;
  throw InputError(
      std::string(flag) + " = " + std::to_string(value) + ": " +
      with_unit("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", unit));
}

uint64_t parse_unsigned(const std::string& text, std::string_view flag, uint64_t lo, uint64_t hi,
                        const char* unit) {
  uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  const std::string range = with_unit(
      "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", unit);
  if (text.empty() || ec != std::errc() || ptr != end || v < lo || v > hi)
    throw InputError(std::string(flag) + " = " + text + ": " + range);
  return v;
}

double parse_number(const std::string& text, std::string_view flag, const NumberRange& range) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw InputError(std::string(flag) + " = '" + text + "': not a number; " +
                     with_unit("must be " + range.text(), range.unit));
  check_number(flag, v, range);
  return v;
}

hw::HwConfig hw_config_from_flags(const std::vector<RasterFlag>& flags, const hw::HwConfig& base) {
  hw::HwConfig config = base;
  const auto named = [&](const hw::HwConfigError& e) -> InputError {
    for (const RasterFlag& f : flags)
      if (f.value && e.key() == f.key)
        return InputError(std::string(f.flag) + " (sets " + f.key + ")" + e.detail());
    return e;
  };
  try {
    for (const RasterFlag& f : flags)
      if (f.value) hw::set_hw_config(config, f.key, *f.value);
    hw::validate(config);
  } catch (const hw::HwConfigError& e) {
    throw named(e);
  }
  return config;
}

void check_shadow_settings(const ShadowSettings& s) {
  check_number("--alpha", s.alpha,
               NumberRange{0, 1, true, true, "(Eq. 81 resolution bias, no unit)"});
  check_number("--bias-constant", s.bias_constant,
               NumberRange{0, double(1 << 20), false, false, "depth LSBs"});
  check_number(
      "--bias-slope", s.bias_slope,
      NumberRange{0, 64, false, false, "(a factor of the depth change across one texel, no unit)"});
  check_integer("--texels", (long long)s.texels, 1, 1LL << 28, "texels");
  hw::HwConfig config;
  config.raster = s.raster;
  hw::validate(config);
}

void check_algorithm_names(const std::vector<std::string>& names, std::string_view flag,
                           bool allow_bound) {
  if (names.empty()) throw InputError(std::string(flag) + " names no algorithm");
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& a = names[i];
    for (size_t j = 0; j < i; ++j)
      if (names[j] == a)
        throw InputError(std::string(flag) + " names " + a +
                         " twice (each algorithm once: its outputs have one folder and one entry)");
    if (is_algorithm_name(a) || (allow_bound && a == analysis::kBoundName)) continue;
    if (const auto k = z_partition_count(a)) {
      throw InputError(std::string(flag) + ": '" + a + "': K = " + *k +
                       " z-partitions, must be in 1.." + std::to_string(kMaxZPartitions) +
                       " (zpK, zpK+p, zpK+logp)");
    }
    std::string list;
    for (const auto& k : implemented_algorithms()) list += (list.empty() ? "" : ", ") + k;
    if (allow_bound) list += std::string(", ") + analysis::kBoundName;
    throw InputError(std::string(flag) + ": unknown algorithm '" + a + "' (implemented: " + list +
                     "; K in 1.." + std::to_string(kMaxZPartitions) + ")");
  }
}

namespace {

// Creates and removes one temporary file in an existing folder: the only test of "can this
// process create files here" that also holds for root (access(2) says yes to root on most
// read-only places such as /proc) and on read-only mounts.
void probe_writable(const fs::path& folder, const fs::path& target, std::string_view flag) {
  try {
    AtomicOutput probe(folder / "logpsm-write-check");
  } catch (const InputError&) {
    throw InputError(std::string(flag) + " " + target.string() + ": cannot create files in " +
                     folder.string() + " (is it writable?)");
  }
}

}  // namespace

void check_output_folder(const fs::path& dir, std::string_view flag) {
  if (dir.empty()) throw InputError(std::string(flag) + " needs a folder");
  std::error_code ec;
  fs::path existing = fs::absolute(dir, ec);
  if (ec) existing = dir;
  // The folder itself, else its nearest existing ancestor (where create_directories would
  // start); every component on the way must be a folder.
  while (true) {
    const fs::file_status st = fs::status(existing, ec);
    if (!ec && fs::exists(st)) {
      if (!fs::is_directory(st)) {
        throw InputError(std::string(flag) + " " + dir.string() + ": " + existing.string() +
                         (existing == fs::absolute(dir) ? " exists and is not a folder"
                                                        : " is a file, not a folder"));
      }
      break;
    }
    if (ec && ec != std::errc::no_such_file_or_directory) {
      throw InputError(std::string(flag) + " " + dir.string() + ": cannot use " +
                       existing.string() + ": " + ec.message());
    }
    if (!existing.has_parent_path() || existing.parent_path() == existing) break;
    existing = existing.parent_path();
  }
  probe_writable(existing, dir, flag);
}

void check_output_file(const fs::path& file, std::string_view flag) {
  if (file.empty()) throw InputError(std::string(flag) + " needs a file name");
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw InputError(std::string(flag) + " " + file.string() + ": is a folder, not a file");
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const fs::file_status st = fs::status(folder, ec);
  if (ec || !fs::exists(st))
    throw InputError(std::string(flag) + " " + file.string() + ": the folder " + folder.string() +
                     " does not exist");
  if (!fs::is_directory(st))
    throw InputError(std::string(flag) + " " + file.string() + ": " + folder.string() +
                     " is not a folder");
  probe_writable(folder, file, flag);
}

void create_output_folder(const fs::path& dir, std::string_view flag) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(std::string(flag) + " " + dir.string() + ": cannot create the folder" +
                     (ec ? ": " + ec.message() : std::string()));
}

}  // namespace logpsm::app
