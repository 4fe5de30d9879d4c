// logpsm: command-line front end. Each subcommand registers its flags (apps/*_cli.cpp); main
// parses, runs the one given and maps errors to exit statuses: 0 success, 2 bad input or
// arguments, 1 internal error.
#include "cli_common.h"

#include "logpsm/core/error.h"
#include "logpsm/core/version.h"

#include <CLI/CLI.hpp>

#include <exception>
#include <vector>

int main(int argc, char** argv) {
  using namespace logpsm;
  CLI::App cli{"logpsm: a reference simulator for logarithmic perspective shadow maps"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", tool_version());

  std::vector<app::CommandHandle> commands;
  commands.push_back(app::add_render_command(cli));
  commands.push_back(app::add_analyze_command(cli));
  commands.push_back(app::add_hw_command(cli));
  commands.push_back(app::add_sweep_command(cli));
  commands.push_back(app::add_report_command(cli));
  commands.push_back(app::add_explore_command(cli));
  commands.push_back(app::add_bench_command(cli));
  commands.push_back(app::add_config_command(cli));

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (const app::CommandHandle& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const InputError& e) {
    std::fprintf(stderr, "logpsm: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logpsm: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
