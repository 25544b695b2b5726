#pragma once
// Shared plumbing of the textr3mesh-cli subcommands.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace r3m::cli {

/// A subcommand: its CLI11 parser and the body that runs when it is chosen.
/// The body throws r3m::Error for bad input (exit 2) and otherwise returns
/// the exit code. Options are bound to state the body's closure owns.
struct Command {
  CLI::App* parser = nullptr;
  std::function<int()> run;
};

/// Runs the chosen command and maps errors to one line on stderr.
int run_chosen(const std::vector<Command>& commands, bool verbose = false);

/// Adds `--lenient` (LoadOptions::lenient) to a command that reads a mesh;
/// its refusals of recoverable defects then name the flag.
void add_lenient_flag(CLI::App* sub, bool& lenient);

/// Refuses an --out a run could not write to, before any work: the nearest
/// existing folder on its path must take a file (a probe, removed again).
/// Throws NotAFileError or FileAccessError.
void check_out_writable(const std::filesystem::path& out);

/// Writes `text` to stdout in one piece.
void print(const std::string& text);

/// Adds a `--<field>` option (dots and underscores as dashes) for every
/// StylizeConfig field except the guidance inputs (prompts, image, target,
/// model, vocab), each appending (field, raw value) to `sink` when given,
/// with its type, default, range and description from config_fields();
/// `--help` shows one line per field group, `--help-all` every field.
void add_config_field_options(CLI::App* sub, std::vector<std::pair<std::string, std::string>>& sink);

// One registration function per subcommand (cmd_<name>.cpp).
Command add_info_command(CLI::App& app);
Command add_generate_command(CLI::App& app);
Command add_remesh_command(CLI::App& app);
Command add_clip_command(CLI::App& app);
Command add_fetch_model_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_stylize_command(CLI::App& app);
Command add_ablate_command(CLI::App& app);
Command add_evaluate_command(CLI::App& app);
Command add_batch_command(CLI::App& app);

}  // namespace r3m::cli
