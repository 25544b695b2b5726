// textr3mesh-cli: headless entry point. Parses the command line, sets up
// libtorch threads, warns about a slow BLAS, and runs one subcommand.

#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

#include "cli_common.h"
#include "r3m/core/errors.h"
#include "r3m/core/runtime.h"
#include "r3m/mesh/io.h"
#include "version.h"

namespace {

void set_up_compute(int threads) {
  r3m::set_compute_threads(threads);
  if (const auto warning = r3m::slow_blas_warning()) std::fprintf(stderr, "warning: %s\n", warning->c_str());
}

// The first word that is no option of the top level, when it names no
// subcommand: CLI11 would otherwise answer `frobnicate --help` with the
// top-level help and exit 0.
std::optional<std::string> unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0) {
      ++i;  // its value
    } else if (argv[i][0] != '-') {
      const auto subs = app.get_subcommands([&](const CLI::App* sub) { return sub->check_name(argv[i]); });
      if (subs.empty()) return std::string(argv[i]);
      return std::nullopt;
    }
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  r3m::silence_openmesh_streams();
  r3m::tune_allocator();
  CLI::App app{"TextR3Mesh: stylize 3D meshes from text, headless.", "textr3mesh-cli"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print the full help (for stylize and ablate: every config field) and exit");
  int threads = 0;
  app.add_option("--threads", threads, "libtorch threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  bool verbose = false;
  app.add_flag("--verbose", verbose, "On an internal error, also print the library's stack frames");
  const std::vector<r3m::cli::Command> commands = {
      r3m::cli::add_info_command(app),
      r3m::cli::add_generate_command(app),
      r3m::cli::add_remesh_command(app),
      r3m::cli::add_clip_command(app),
      r3m::cli::add_fetch_model_command(app),
      r3m::cli::add_render_command(app),
      r3m::cli::add_stylize_command(app),
      r3m::cli::add_ablate_command(app),
      r3m::cli::add_evaluate_command(app),
      r3m::cli::add_batch_command(app),
  };
  app.set_version_flag("--version", std::string("textr3mesh-cli ") + r3m::app::version());
  if (const auto unknown = unknown_subcommand(app, argc, argv)) {
    std::fprintf(stderr, "textr3mesh-cli: unknown subcommand '%s'; run textr3mesh-cli --help for the list\n",
                 unknown->c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "textr3mesh-cli: %s; run textr3mesh-cli --help for usage\n", e.what());
    return 2;
  }
  try {
    set_up_compute(threads);
  } catch (const r3m::Error& e) {
    std::fprintf(stderr, "textr3mesh-cli: %s\n", e.what());
    return 2;
  }
  return r3m::cli::run_chosen(commands, verbose);
}
