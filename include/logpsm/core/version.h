#pragma once
// The tool's version. Its one source is `project(logpsm VERSION ...)` in the top CMakeLists.txt,
// passed to lib/core/version.cpp as a compile definition; `logpsm --version` and every output's
// format record (core/schema.h) print it.
#include <string>
#include <string_view>

namespace logpsm {

// "X.Y.Z".
std::string_view version();
// "logpsm X.Y.Z": the tool an output records as its writer.
std::string tool_version();

}  // namespace logpsm
