// `logpsm analyze`: placeholder until issue 3 lands.
#include "cli_common.h"

#include <CLI/CLI.hpp>

namespace logpsm::app {

CommandHandle add_analyze_command(CLI::App& cli) {
  CLI::App* sub = cli.add_subcommand("analyze", "analytic error: Table IV, S(gamma) curves, face spacing (planned, issue 3)");
  sub->allow_extras();
  return {sub, [] { return not_implemented("analyze", 3); }};
}

}  // namespace logpsm::app
