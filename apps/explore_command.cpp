#include "explore_command.h"

#include "input_check.h"
#include "logpsm/core/error.h"
#include "logpsm/sweep/explore.h"

#include <cstdio>

namespace logpsm::app {

namespace fs = std::filesystem;

int run_explore_command(const ExploreOptions& o) {
  if (o.from.empty()) throw InputError("explore: --from DIR is required");
  if (!fs::is_directory(o.from))
    throw InputError("--from " + o.from.string() + ": not a folder (a sweep's --out)");
  const fs::path out = o.out.empty() ? o.from : o.out;
  check_output_folder(out, "--out");
  sweep::ExploreSettings settings;
  settings.budget = o.budget;
  settings.minimize = o.minimize;
  settings.by = o.by;
  // Every input is checked and every result computed before a file is written.
  const sweep::ExploreResult result = sweep::explore_folder(o.from, settings);
  create_output_folder(out, "--out");
  sweep::write_explore(result, out);
  std::fputs(sweep::explore_summary(result).c_str(), stdout);
  std::printf("wrote explore.csv, explore.svg and explore.png in %s\n",
              o.out.empty() ? "the --from folder" : "the --out folder");
  return result.every_group_met() ? 0 : 1;
}

}  // namespace logpsm::app
