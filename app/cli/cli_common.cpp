#include "cli_common.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/core/memory.h"
#include "r3m/stylize/config_fields.h"

namespace r3m::cli {

int run_chosen(const std::vector<Command>& commands, bool verbose) {
  for (const Command& command : commands) {
    if (!command.parser->parsed()) continue;
    const std::string name = command.parser->get_name();
    try {
      return command.run();
    } catch (const RecoverableDefectError& e) {
      const bool has_flag = command.parser->get_option_no_throw("--lenient") != nullptr;
      std::fprintf(stderr, "textr3mesh-cli %s: %s (%s)\n", name.c_str(), e.what(),
                   has_flag ? "--lenient accepts it with a warning" : "info --lenient reads it, with a warning");
      return 2;
    } catch (const r3m::Error& e) {
      std::fprintf(stderr, "textr3mesh-cli %s: %s\n", name.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      // A library's exception: its first line only (c10::Error carries its
      // frame list, which --verbose adds). Running out of memory is no bug.
      if (is_allocation_failure(e)) {
        std::fprintf(stderr, "textr3mesh-cli %s: out of memory: %s; lower the input's size or the run's views, "
                     "render size or vertex budget\n", name.c_str(), first_line(e).c_str());
        return 2;
      }
      std::fprintf(stderr, "textr3mesh-cli %s: internal error: %s (please report it%s)\n", name.c_str(),
                   first_line(e).c_str(), verbose ? "" : "; --verbose adds the library's frames");
      if (verbose) std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "textr3mesh-cli: no subcommand given; run textr3mesh-cli --help\n");
  return 2;
}

void check_out_writable(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path existing = out.empty() ? fs::path(".") : out;
  while (!fs::exists(existing, ec) && existing.parent_path() != existing)  // "runs/x" ends at "." when runs/ is new
    existing = existing.has_parent_path() ? existing.parent_path() : fs::path(".");
  if (!fs::is_directory(existing, ec))
    throw NotAFileError("--out '" + out.string() + "': '" + existing.string() + "' is not a folder");
  const fs::path probe = existing / ".textr3mesh-write-test";
  try {
    write_file_atomically(probe, "");
  } catch (const FileAccessError&) {
    throw FileAccessError("--out '" + out.string() + "' is not writable ('" + existing.string() +
                          "' takes no files); choose another folder");
  }
  fs::remove(probe, ec);
}

void add_lenient_flag(CLI::App* sub, bool& lenient) {
  sub->add_flag("--lenient", lenient,
                "Accept recoverable mesh file defects (lone CR line endings, missing endsolid, unknown OBJ "
                "directives, short faces, trailing data), each listed as a warning");
}

namespace {

std::string option_name(const std::string& field) {
  std::string name = "--" + field;
  for (char& c : name) c = (c == '.' || c == '_') ? '-' : c;
  return name;
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

std::string type_label(const ConfigFieldInfo& f) {
  switch (f.type) {
    case FieldType::Integer: return "INT";
    case FieldType::Number: return "NUMBER";
    case FieldType::Bool: return "true|false";
    case FieldType::Rgb: return "R,G,B";
    case FieldType::Choice: {
      std::string all;
      for (const std::string& c : f.choices) all += (all.empty() ? "" : "|") + c;
      return all;
    }
    case FieldType::Text:
    case FieldType::Prompts: return "TEXT";
  }
  return "TEXT";
}

// Defaults as a user types them: 1.33333337 -> 1.33333, "flat" -> flat, [1,1,1] -> 1,1,1.
std::string default_label(const ConfigFieldInfo& f) {
  std::string text = f.default_json;
  if (f.type == FieldType::Number) return number_text(std::stod(text));
  if (f.type == FieldType::Rgb) text = text.substr(1, text.size() - 2);
  text.erase(std::remove(text.begin(), text.end(), '"'), text.end());
  return text;
}

// " (usual range 1e-05..0.1; allowed in (0, 1])": the slider's range and the hard bounds.
std::string range_label(const ConfigFieldInfo& f) {
  std::vector<std::string> parts;
  if (f.range) parts.push_back("usual range " + number_text(f.range->min) + ".." + number_text(f.range->max));
  if (f.bounds) {
    FieldBounds bare = *f.bounds;
    bare.note = "";  // the note speaks to an error ("the default is ..."); help shows the default already
    parts.push_back("allowed " + bare.rule());
  }
  if (parts.empty()) return "";
  return " (" + parts[0] + (parts.size() > 1 ? "; " + parts[1] : "") + ")";
}

// `--help` lists the command's own options and one line per group of config
// fields; `--help-all` (CLI11's All mode) lists every field with its type,
// default, range and description, the description on a line of its own.
class FieldHelpFormatter : public CLI::Formatter {
 public:
  FieldHelpFormatter(std::vector<std::string> groups, std::string command)
      : groups_(std::move(groups)), command_(std::move(command)) {}

  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    all_ = mode == CLI::AppFormatMode::All;
    std::string text = CLI::Formatter::make_help(app, std::move(name), mode);
    if (!all_) {
      while (text.size() > 1 && text.compare(text.size() - 2, 2, "\n\n") == 0) text.pop_back();
      text += "\nEvery config field with its type, default, range and description:\n  textr3mesh-cli " + command_ +
              " --help-all\n";
    }
    return text;
  }

  std::string make_group(std::string group, bool is_positional, std::vector<const CLI::Option*> opts) const override {
    if (std::find(groups_.begin(), groups_.end(), group) == groups_.end())
      return CLI::Formatter::make_group(std::move(group), is_positional, std::move(opts));
    return all_ ? full_group(group, opts) : summary_line(group, opts);
  }

 private:
  static std::string full_group(const std::string& group, const std::vector<const CLI::Option*>& opts) {
    std::string text = group + " fields:\n";
    for (const CLI::Option* o : opts) {
      text += "  " + o->get_name() + " " + o->get_type_name() + "=" + o->get_default_str() + "\n";
      text += "      " + o->get_description() + "\n";
    }
    return text;
  }

  // "Views (9): --n-views --view-std ..." cut to 80 columns, one line per group.
  std::string summary_line(const std::string& group, const std::vector<const CLI::Option*>& opts) const {
    std::string line = (group == groups_.front() ? "Config fields, by group (--help-all for each):\n" : "") +
                       std::string("  ") + group + " (" + std::to_string(opts.size()) + "):";
    const std::size_t start = line.size() - line.rfind('\n');
    std::size_t width = start;
    for (const CLI::Option* o : opts) {
      if (width + o->get_name().size() + 1 > 76) {
        line += " ...";
        break;
      }
      line += " " + o->get_name();
      width += o->get_name().size() + 1;
    }
    return group == groups_.back() ? line + "\n" : line;  // CLI11 puts a newline between groups
  }

  std::vector<std::string> groups_;
  std::string command_;
  mutable bool all_ = false;  // the mode of the make_help call in progress
};

}  // namespace

void add_config_field_options(CLI::App* sub, std::vector<std::pair<std::string, std::string>>& sink) {
  std::vector<std::string> groups;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (f.guidance_input) continue;  // the guidance has dedicated options where a command takes it
    if (std::find(groups.begin(), groups.end(), f.group) == groups.end()) groups.push_back(f.group);
    const std::string field = f.name;
    sub->add_option_function<std::string>(
           option_name(field), [&sink, field](const std::string& v) { sink.emplace_back(field, v); },
           f.description + range_label(f))
        ->type_name(type_label(f))
        ->default_str(default_label(f))
        ->group(f.group);
  }
  sub->formatter(std::make_shared<FieldHelpFormatter>(groups, sub->get_name()));
}

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace r3m::cli
