#include "cli_common.h"

#include <cstdio>
#include <stdexcept>

#include "r3m/core/errors.h"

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

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace r3m::cli
