#pragma once
// Versioned output formats (docs/outputs.md, "Format versions"). Every JSON and CSV file logpsm
// writes names its format (a schema name), the format's version and the tool that wrote it:
// a CSV in a first comment line, "# schema=logpsm.runs version=1 tool=logpsm 0.1.0", a JSON
// document in a top-level "format" object {"schema", "version", "tool"}. Readers refuse a file
// of another format or of a version they do not know (a newer one) with an InputError naming
// the file, what it holds and what they read; a file without the record (written before
// formats were versioned) is read as version 1.
#include "logpsm/core/error.h"
#include "logpsm/core/version.h"

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace logpsm {

struct Schema {
  std::string_view name;
  int version = 1;
};

// Every format and its current version. A version changes when a reader of the previous one
// would misread the file: a column or key renamed or removed, or given another meaning or unit.
// Adding a column or key does not change it (readers find columns and keys by name).
inline constexpr Schema kRunsSchema{"logpsm.runs", 1};              // a sweep's runs.csv
inline constexpr Schema kHistogramsSchema{"logpsm.histograms", 1};  // its histograms.csv
inline constexpr Schema kCdfSchema{"logpsm.cdf", 1};                // its cdf.csv
inline constexpr Schema kCurveSchema{"logpsm.curve", 1};            // curve.csv, analyze curve
inline constexpr Schema kTable4Schema{"logpsm.table4", 1};          // analyze table4 --format csv
inline constexpr Schema kFaceSchema{"logpsm.face", 1};              // analyze face
inline constexpr Schema kExploreSchema{"logpsm.explore", 1};        // explore.csv
inline constexpr Schema kSweepSchema{"logpsm.sweep", 1};            // a sweep's sweep.json
inline constexpr Schema kReportSchema{"logpsm.report", 1};          // a render's report.json
inline constexpr Schema kHwSchema{"logpsm.hw", 1};                  // logpsm hw --json
inline constexpr Schema kHwSweepSchema{"logpsm.hw_sweep", 1};       // logpsm hw sweep
inline constexpr Schema kConfigSchema{"logpsm.config", 1};          // configuration JSON
inline constexpr Schema kBenchSchema{"logpsm.bench", 1};            // logpsm bench --json

std::span<const Schema> schemas();
const Schema* find_schema(std::string_view name);  // nullptr for a name logpsm never writes

// What a file says it holds.
struct FoundSchema {
  std::string name;
  int version = 0;
  std::string tool;  // "logpsm X.Y.Z" of the writer; may be empty
};

// "# schema=NAME version=V tool=logpsm X.Y.Z" (this build's version).
std::string csv_schema_line(const Schema& schema);
// The record in a CSV's first line; nullopt when the line is not a "# schema=" comment.
// InputError naming `file` when it is one but malformed.
std::optional<FoundSchema> parse_csv_schema_line(std::string_view line, const std::string& file);

// Accepts `found` when it is `expected`'s format at a version from 1 to expected.version;
// otherwise InputError: "FILE: holds logpsm.runs version 2 (written by logpsm 0.3.0); this
// logpsm 0.1.0 reads logpsm.runs versions 1 to 1".
void check_schema(const std::string& file, const FoundSchema& found, const Schema& expected);

// The JSON form, {"schema": NAME, "version": V, "tool": "logpsm X.Y.Z"}. Templates over the
// JSON type (nlohmann::json, ordered_json), so core itself needs no JSON library.
template <class Json>
Json format_json(const Schema& schema) {
  Json j = Json::object();
  j["schema"] = std::string(schema.name);
  j["version"] = schema.version;
  j["tool"] = tool_version();
  return j;
}

// Checks a document's "format" object against `expected` (check_schema); a document without one
// is accepted as version 1 of `expected`.
template <class Json>
void check_json_schema(const std::string& file, const Json& doc, const Schema& expected) {
  if (!doc.is_object() || !doc.contains("format")) return;
  const Json& f = doc["format"];
  if (!f.is_object() || !f.contains("schema") || !f["schema"].is_string() ||
      !f.contains("version") || !f["version"].is_number_integer())
    throw InputError(file +
                     ": \"format\" must be an object with a string \"schema\" and an integer "
                     "\"version\"");
  FoundSchema found;
  found.name = f["schema"].template get<std::string>();
  found.version = f["version"].template get<int>();
  if (f.contains("tool") && f["tool"].is_string())
    found.tool = f["tool"].template get<std::string>();
  check_schema(file, found, expected);
}

}  // namespace logpsm
