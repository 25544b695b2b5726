// textr3mesh-cli stylize --mesh M (--prompt T | --image I | --target M2) --out DIR:
// the main job, headless. Every StylizeConfig field is an option (--nsf-sigma,
// --learning-rate, ...); --config FILE loads a JSON config first.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "cli_common.h"
#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/stylize/guidance_factory.h"
#include "r3m/stylize/outputs.h"

namespace r3m::cli {

namespace {

namespace fs = std::filesystem;

// SIGINT only raises this flag; the loop then stops cleanly and writes outputs.
std::atomic<bool> g_interrupted{false};

struct StylizeArgs {
  std::string mesh, out, config_file, image, target, model, vocab, resume, preset;
  std::vector<std::string> prompts;
  std::vector<std::pair<std::string, std::string>> fields;  // dotted name, raw value
  bool overwrite = false;
  bool lenient = false;
};

StylizeConfig make_config(const StylizeArgs& a) {
  StylizeConfig config = a.config_file.empty() ? StylizeConfig{} : config_from_file(a.config_file);
  if (!a.preset.empty()) apply_preset(config, a.preset);
  for (const auto& [field, value] : a.fields) set_config_field(config, field, value);
  for (const auto& p : a.prompts) config.prompts.push_back({p, 1.0});
  if (!a.image.empty()) config.image_prompt = a.image;
  if (!a.target.empty()) config.target_mesh = a.target;
  if (!a.model.empty()) config.model = a.model;
  if (!a.vocab.empty()) config.vocab = a.vocab;
  validate(config);
  return config;
}

// The checkpoint's own config names its guidance; rebuild it from there.
std::unique_ptr<Guidance> guidance_of_checkpoint(const fs::path& checkpoint) {
  StylizeConfig saved = Session::checkpoint_config(checkpoint);
  return make_guidance(saved);
}

void create_out_dirs(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out / "renders", ec);
  if (ec) throw FileAccessError("cannot create --out '" + out.string() + "': " + ec.message());
}

void check_out_dir(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw NotAFileError("--out '" + out.string() + "' is a file");
  if (fs::exists(out, ec) && !fs::is_empty(out, ec) && !overwrite) {
    throw InputError("--out '" + out.string() + "' is not empty; pass --overwrite to replace its files");
  }
  check_out_writable(out);
}

// The baked texture goes to <out>/textured at the very end; a file in its
// place would fail the run only after all the work.
void check_texture_folder(const fs::path& out, int64_t texture) {
  std::error_code ec;
  const fs::path folder = out / "textured";
  if (texture > 0 && fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw NotAFileError("--texture: '" + folder.string() + "' is a file where the textured meshes go; remove it");
}

void report_progress(const IterationLog& log, int64_t total, double elapsed, bool terminal) {
  const double rate = static_cast<double>(log.iteration) / std::max(elapsed, 1e-9);
  const double eta = static_cast<double>(total - log.iteration) / std::max(rate, 1e-9);
  if (terminal) {
    const int width = 30, done = static_cast<int>(width * log.iteration / std::max<int64_t>(total, 1));
    std::fprintf(stderr, "\r[%s%s] %lld/%lld  %.2f it/s  ETA %.0fs  loss %.4f  %zu vertices ",
                 std::string(done, '#').c_str(), std::string(width - done, '.').c_str(),
                 static_cast<long long>(log.iteration), static_cast<long long>(total), rate, eta, log.loss,
                 log.vertices);
  } else if (log.iteration % 10 == 0 || log.iteration == total || std::isfinite(log.score)) {
    std::fprintf(stderr, "iteration %lld/%lld  %.2f it/s  loss %.4f  vertices %zu\n",
                 static_cast<long long>(log.iteration), static_cast<long long>(total), rate, log.loss, log.vertices);
  }
  // The score and notices are rarer than the progress line: on a terminal, lines of their own.
  if (std::isfinite(log.score)) {
    std::fprintf(stderr, "%sMES %.4f at iteration %lld\n", terminal ? "\n" : "", log.score,
                 static_cast<long long>(log.iteration));
  }
  if (!log.notice.empty()) {
    std::fprintf(stderr, "%siteration %lld: %s\n", terminal ? "\n" : "", static_cast<long long>(log.iteration),
                 log.notice.c_str());
  }
}

bool gives_field(const StylizeArgs& args, const char* field) {
  return std::any_of(args.fields.begin(), args.fields.end(), [field](const auto& f) { return f.first == field; });
}

// A new session, or (--resume DIR) the one checkpointed in DIR, which keeps
// its own config apart from the iteration budget and the texture size.
std::unique_ptr<Session> open_session(const StylizeArgs& args, StylizeConfig& config) {
  if (args.resume.empty()) {
    check_out_dir(args.out, args.overwrite);
    BuiltMesh input = load_mesh(args.mesh, LoadOptions{args.lenient});
    std::unique_ptr<Guidance> guidance = make_guidance(config);
    MeshScorer scorer = make_scorer(config);
    create_out_dirs(args.out);
    auto session = std::make_unique<Session>(std::move(input.mesh), config, std::move(guidance));
    session->set_scorer(std::move(scorer));
    return session;
  }
  if (!args.mesh.empty())
    throw ConfigError("--mesh is not used with --resume: the checkpoint holds its own mesh; drop --mesh");
  const fs::path checkpoint = fs::path(args.resume) / "checkpoint.pt";
  if (!fs::exists(checkpoint)) throw FileNotFoundError("no checkpoint.pt in --resume '" + args.resume + "'");
  check_out_writable(args.out);
  const int64_t iterations = config.iterations, texture = config.texture;
  auto session = Session::resume(checkpoint, guidance_of_checkpoint(checkpoint));
  config = session->config();
  session->set_scorer(make_scorer(config));
  if (gives_field(args, "iterations")) {
    session->set_field("iterations", std::to_string(iterations));
    config.iterations = iterations;
  }
  if (gives_field(args, "texture")) {  // an output choice, not part of the run: --resume --texture bakes too
    session->set_field("texture", std::to_string(texture));
    config.texture = texture;
  }
  create_out_dirs(args.out);
  remove_stale_temporaries(args.out);  // left by a killed run; the checkpoint's folder is cleaned by resume
  remove_stale_temporaries(fs::path(args.out) / "renders");
  return session;
}

int run_stylize(const StylizeArgs& args) {
  if (args.resume.empty() && args.mesh.empty()) throw ConfigError("--mesh is required (or --resume DIR)");
  StylizeConfig config = make_config(args);
  const fs::path out = args.out;
  check_texture_folder(out, config.texture);
  std::unique_ptr<Session> owned = open_session(args, config);
  Session& session = *owned;
  session.set_snapshot_fields(false);  // no heatmap to show
  const std::string bf16_unit = cpu_bf16_support();
  std::fprintf(stderr, "precision %s (%s)\n", precision_name(session.config().precision),
               bf16_unit.empty() ? "this CPU has no native bf16" : ("this CPU has " + bf16_unit).c_str());

  std::signal(SIGINT, [](int) { g_interrupted = true; });
  const bool terminal = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  run_with_outputs(
      session, config, out, [] { return g_interrupted.load(); },
      [&](const IterationLog& log) {
        report_progress(log, config.iterations,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), terminal);
      });
  if (terminal) std::fprintf(stderr, "\n");
  write_outputs(session, out);
  if (g_interrupted) std::fprintf(stderr, "interrupted: outputs of iteration %lld written\n",
                                  static_cast<long long>(session.iteration()));
  return g_interrupted ? 130 : 0;
}

}  // namespace

Command add_stylize_command(CLI::App& app) {
  auto args = std::make_shared<StylizeArgs>();
  CLI::App* sub = app.add_subcommand("stylize", "Stylize a mesh from a text prompt, an image or a target mesh");
  sub->add_option("--mesh", args->mesh, "Input mesh (.obj, .ply, .off, .stl); not with --resume");
  add_lenient_flag(sub, args->lenient);
  sub->add_option("--out", args->out, "Output folder")->required();
  sub->add_option("--prompt", args->prompts, "Text prompt (repeatable)");
  sub->add_option("--image", args->image, "Image prompt (PNG/JPEG)");
  sub->add_option("--target", args->target, "Target mesh for inverse-rendering guidance (no CLIP)");
  sub->add_option("--config", args->config_file, "JSON config; options below override it");
  sub->add_option("--preset", args->preset,
                  "Remeshing preset over the config: adaptive (the defaults) or paper (sections 3.3-3.4 as written)");
  sub->add_option("--model", args->model, "CLIP weights (default: the fetch-model cache)");
  sub->add_option("--vocab", args->vocab, "CLIP vocabulary (default: the fetch-model cache)");
  sub->add_flag("--overwrite", args->overwrite, "Replace files in a non-empty --out");
  sub->add_option("--resume", args->resume, "Continue the run checkpointed in this folder (its checkpoint.pt)");
  add_config_field_options(sub, args->fields);  // all but the guidance, which has dedicated options above
  sub->add_option_function<std::string>(
      "--iters", [args](const std::string& v) { args->fields.emplace_back("iterations", v); }, "Alias of --iterations")
      ->type_name("INT");
  return {sub, [args] { return run_stylize(*args); }};
}

}  // namespace r3m::cli
