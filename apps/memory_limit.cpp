#include "memory_limit.h"

#include "logpsm/core/error.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <unistd.h>

namespace logpsm::app {

namespace {

constexpr const char* kEnv = "LOGPSM_MEMORY_LIMIT_GB";

std::string gigabytes(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, bytes >= 1e9 ? "%.1f" : "%.2g", bytes / 1e9);
  return b;
}

}  // namespace

double memory_limit_bytes() {
  if (const char* env = std::getenv(kEnv)) {
    char* end = nullptr;
    const double gb = std::strtod(env, &end);
    if (end == env || *end != 0 || !(gb > 0) || !std::isfinite(gb))
      throw InputError(std::string(kEnv) + ": '" + env + "' is not a positive number of gigabytes");
    return gb * 1e9;
  }
  double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  for (const char* path :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    if (FILE* f = std::fopen(path, "r")) {
      char buf[64] = {0};
      if (std::fgets(buf, sizeof buf, f)) {
        const double v = std::strtod(buf, nullptr);
        if (v > 0 && v < physical) physical = v;  // "max" parses as 0: no limit
      }
      std::fclose(f);
    }
  }
  return 0.5 * physical;
}

double frame_bytes(double pixels, size_t algorithms, double texels) {
  return pixels * (160.0 + 32.0 * double(algorithms)) + 9.0 * texels;
}

double hw_map_bytes(double texels) {
  return 40.0 * texels;
}

void require_memory(double bytes, const std::string& what, const std::string& advice) {
  const double limit = memory_limit_bytes();
  if (bytes <= limit) return;
  const char* env = std::getenv(kEnv);
  const std::string source =
      env ? std::string("set by ") + kEnv + "=" + env
          : std::string("half of this machine's memory; set ") + kEnv + " to change it";
  throw InputError(what + " needs about " + gigabytes(bytes) +
                   " GB of memory, more than the limit of " + gigabytes(limit) + " GB (" + source +
                   "): " + advice);
}

}  // namespace logpsm::app
