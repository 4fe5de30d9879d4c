// `logpsm hw`: placeholder until issue 4 lands.
#include "cli_common.h"

#include <CLI/CLI.hpp>

namespace logpsm::app {

CommandHandle add_hw_command(CLI::App& cli) {
  CLI::App* sub = cli.add_subcommand("hw", "hardware-model report and design-space sweeps (planned, issue 4)");
  sub->allow_extras();
  return {sub, [] { return not_implemented("hw", 4); }};
}

}  // namespace logpsm::app
