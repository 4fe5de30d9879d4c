#include "logpsm/core/schema.h"

#include "logpsm/core/version.h"

#include <array>
#include <charconv>

namespace logpsm {

namespace {

constexpr std::array kSchemas{kRunsSchema,   kHistogramsSchema, kCdfSchema,     kCurveSchema,
                              kTable4Schema, kFaceSchema,       kExploreSchema, kSweepSchema,
                              kReportSchema, kHwSchema,         kHwSweepSchema, kConfigSchema,
                              kBenchSchema};

constexpr std::string_view kPrefix = "# schema=";

}  // namespace

std::span<const Schema> schemas() {
  return kSchemas;
}

const Schema* find_schema(std::string_view name) {
  for (const Schema& s : kSchemas)
    if (s.name == name) return &s;
  return nullptr;
}

std::string csv_schema_line(const Schema& schema) {
  return std::string(kPrefix) + std::string(schema.name) +
         " version=" + std::to_string(schema.version) + " tool=" + tool_version();
}

std::optional<FoundSchema> parse_csv_schema_line(std::string_view line, const std::string& file) {
  if (!line.starts_with(kPrefix)) return std::nullopt;
  const auto malformed = [&] {
    return InputError(file + ": malformed format line '" + std::string(line.substr(0, 120)) +
                      "' (expected '# schema=NAME version=N tool=logpsm X.Y.Z')");
  };
  std::string_view rest = line.substr(kPrefix.size());
  const size_t space = rest.find(' ');
  if (space == 0 || space == std::string_view::npos) throw malformed();
  FoundSchema found;
  found.name = std::string(rest.substr(0, space));
  rest = rest.substr(space + 1);
  constexpr std::string_view kVersion = "version=";
  if (!rest.starts_with(kVersion)) throw malformed();
  rest = rest.substr(kVersion.size());
  const auto [ptr, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), found.version);
  if (ec != std::errc() || ptr == rest.data()) throw malformed();
  rest = rest.substr(size_t(ptr - rest.data()));
  constexpr std::string_view kTool = " tool=";
  if (rest.starts_with(kTool))
    found.tool = std::string(rest.substr(kTool.size()));
  else if (!rest.empty())
    throw malformed();
  return found;
}

void check_schema(const std::string& file, const FoundSchema& found, const Schema& expected) {
  if (found.name == expected.name && found.version >= 1 && found.version <= expected.version)
    return;
  const std::string writer = found.tool.empty() ? "" : " (written by " + found.tool + ")";
  std::string advice;
  if (found.name != expected.name)
    advice = ": not a file of this kind";
  else if (found.version > expected.version)
    advice = ": a newer format; read it with the logpsm that wrote it or a later one";
  else
    advice = ": not a version logpsm ever wrote";
  throw InputError(file + ": holds " + found.name + " version " + std::to_string(found.version) +
                   writer + "; this " + tool_version() + " reads " + std::string(expected.name) +
                   " versions 1 to " + std::to_string(expected.version) + advice);
}

}  // namespace logpsm
