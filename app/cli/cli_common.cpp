#include "cli_common.h"

#include <cstdio>
#include <stdexcept>

#include "r3m/core/errors.h"
#include "r3m/stylize/config.h"

namespace r3m::cli {

int run_chosen(const std::vector<Command>& commands) {
  for (const Command& command : commands) {
    if (!command.parser->parsed()) continue;
    const std::string name = command.parser->get_name();
    try {
      return command.run();
    } catch (const r3m::Error& e) {
      std::fprintf(stderr, "textr3mesh-cli %s: %s\n", name.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "textr3mesh-cli %s: internal error: %s (please report it)\n", name.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "textr3mesh-cli: no subcommand given; run textr3mesh-cli --help\n");
  return 2;
}

void add_config_field_options(CLI::App* sub, std::vector<std::pair<std::string, std::string>>& sink) {
  for (const std::string& field : config_field_names()) {
    if (field == "prompts" || field == "image_prompt" || field == "target_mesh" || field == "model" ||
        field == "vocab") {
      continue;  // the guidance has dedicated options where a command takes it
    }
    std::string name = "--" + field;
    for (char& c : name) c = (c == '.' || c == '_') ? '-' : c;
    sub->add_option_function<std::string>(
           name, [&sink, field](const std::string& v) { sink.emplace_back(field, v); }, "config field " + field)
        ->group("Config fields");
  }
}

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace r3m::cli
