#include "logpsm/core/version.h"

#ifndef LOGPSM_VERSION
#error "LOGPSM_VERSION is defined by lib/CMakeLists.txt from the project's VERSION"
#endif

namespace logpsm {

std::string_view version() {
  return LOGPSM_VERSION;
}

std::string tool_version() {
  return "logpsm " + std::string(version());
}

}  // namespace logpsm
