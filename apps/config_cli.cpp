// `logpsm config`: the experiment configuration's registry and resolved form
// (docs/configuration.md).
#include "cli_common.h"

#include "logpsm/config/experiment.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

namespace logpsm::app {

namespace {
struct ConfigCommandFlags {
  ConfigFlags config;
  bool list = false, markdown = false;
};

// A Markdown table of every key (docs/configuration.md holds this table; a test compares them).
std::string markdown_table() {
  std::string out = "| key | type | default | unit | range | description |\n";
  out += "| --- | --- | --- | --- | --- | --- |\n";
  const auto cell = [](std::string s) {
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
    return s;
  };
  for (const config::ConfigKey& k : config::config_keys())
    out += "| `" + k.key + "` | " + k.type + " | " +
           (k.default_value.empty() ? "" : "`" + cell(k.default_value) + "`") + " | " +
           cell(k.unit) + " | " + cell(k.range) + " | " + cell(k.description) + " |\n";
  return out;
}
}  // namespace

CommandHandle add_config_command(CLI::App& cli) {
  auto f = std::make_shared<ConfigCommandFlags>();
  CLI::App* cmd = cli.add_subcommand(
      "config",
      "the experiment configuration: every key (--list), or the resolved form of --config and "
      "--set as JSON");
  add_config_flags(cmd, f->config);
  cmd->add_flag("--list", f->list, "every key with its type, default, unit, range and description");
  cmd->add_flag("--markdown", f->markdown, "with --list: as a Markdown table");
  return {cmd, [f]() {
            if (f->list) {
              const std::string text = f->markdown ? markdown_table() : config::config_table();
              std::fputs(text.c_str(), stdout);
              return 0;
            }
            const config::ExperimentConfig c = resolve_experiment(f->config, {});
            std::printf("%s\n", config::config_json(c).c_str());
            return 0;
          }};
}

}  // namespace logpsm::app
