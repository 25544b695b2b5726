// textr3mesh-cli ablate MESH... [--coarse N] [--iters N] [--variants ...]:
// the remeshing ablation. Each mesh is decimated to a coarse input, the
// coarse copy is stylized with the full mesh as target guidance (no CLIP),
// and each variant's result is measured against the full mesh.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/drivers/ablation.h"

namespace r3m::cli {

namespace {

struct AblateArgs {
  std::vector<std::string> meshes;
  std::string config_file, out, meshes_out, preset;
  std::vector<std::string> variants;
  std::string input = "even";
  std::vector<float> budgets;
  std::vector<std::pair<std::string, std::string>> fields;  // dotted name, raw value
  std::size_t coarse = 300;
  std::size_t samples = 60000;
  int64_t iterations = 300;
  int seeds = 1;
  bool json = false;
};

AblationOptions make_options(const AblateArgs& a) {
  AblationOptions options;
  options.config = a.config_file.empty() ? StylizeConfig{} : config_from_file(a.config_file);
  options.config.iterations = a.iterations;
  if (!a.preset.empty()) apply_preset(options.config, a.preset);
  for (const auto& [field, value] : a.fields) set_config_field(options.config, field, value);
  validate(options.config);
  options.protocol = parse_protocol(a.input);
  options.budgets = a.budgets;
  options.coarse_vertices = a.coarse;
  options.compare.samples = a.samples;
  options.seeds = a.seeds;
  if (!a.meshes_out.empty()) {
    std::filesystem::create_directories(a.meshes_out);
    options.save_dir = a.meshes_out;
  }
  if (!a.variants.empty()) {
    options.variants.clear();
    for (const std::string& v : a.variants) options.variants.push_back(parse_variant(v));
  }
  return options;
}

nlohmann::json row_json(const AblationRow& r) {
  nlohmann::json per_seed = nlohmann::json::array();
  for (const MeshComparison& m : r.per_seed) {
    per_seed.push_back({{"chamfer", m.chamfer}, {"normal_consistency", m.normal_consistency}});
  }
  return {{"mesh", r.mesh},
          {"variant", variant_name(r.variant)},
          {"budget", r.budget},
          {"detailed_share", r.detailed_share},
          {"vertices_start", r.vertices_start},
          {"vertices_end", r.vertices_end},
          {"chamfer", r.metrics.chamfer},
          {"normal_consistency", r.metrics.normal_consistency},
          {"per_seed", per_seed},
          {"seconds", r.seconds}};
}

int run_ablate(const AblateArgs& args) {
  const AblationOptions options = make_options(args);
  std::vector<std::pair<std::string, Mesh>> inputs;  // load everything first: fail before hours of work
  if (generates_meshes(options.protocol)) {
    if (!args.meshes.empty()) {
      throw ConfigError("ablate --input " + args.input + " builds its own meshes (a bumpy sphere): give no MESH");
    }
    inputs.emplace_back("bumpy-sphere", protocol_target());
  } else if (args.meshes.empty()) {
    throw ConfigError("ablate --input " + args.input + " needs at least one MESH (.obj, .ply, .off, .stl)");
  }
  for (const std::string& path : args.meshes) {
    inputs.emplace_back(std::filesystem::path(path).stem().string(), load_mesh(path).mesh);
  }
  std::vector<AblationRow> rows;
  for (const auto& [name, mesh] : inputs) {
    const auto more = run_ablation(name, mesh, options, [](const AblationRow& r) {
      std::fprintf(stderr, "%s %s (budget %g): %zu -> %zu vertices, Chamfer %.3g, normal consistency %.4f, share %.3f (%.0f s)\n",
                   r.mesh.c_str(), variant_name(r.variant).c_str(), r.budget, r.vertices_start, r.vertices_end,
                   r.metrics.chamfer, r.metrics.normal_consistency, r.detailed_share, r.seconds);
    });
    rows.insert(rows.end(), more.begin(), more.end());
  }
  nlohmann::json all = nlohmann::json::array();
  for (const AblationRow& r : rows) all.push_back(row_json(r));
  const std::string text = args.json ? all.dump(1) + "\n" : ablation_table(rows);
  if (!args.out.empty()) write_file_atomically(args.out, text);
  print(text);
  return 0;
}

}  // namespace

Command add_ablate_command(CLI::App& app) {
  auto args = std::make_shared<AblateArgs>();
  CLI::App* sub = app.add_subcommand(
      "ablate", "Remeshing ablation: decimate, stylize towards the full mesh, measure Chamfer and normal consistency");
  sub->add_option("meshes", args->meshes,
                  "Detailed meshes (.obj, .ply, .off, .stl); none with --input detail or live");
  sub->add_option("--input", args->input,
                  "Protocol: even (decimated to --coarse), uneven (1200 vertices, then one half to 700), detail "
                  "(icosphere towards a half-bumpy sphere), live (the target turns bumpy mid-run) (default even)");
  sub->add_option("--budgets", args->budgets,
                  "Extra 'on' rows, one per remesh budget factor, e.g. --budgets 1.5 2 3 3.95")
      ->check(CLI::Range(1.0, 64.0));
  sub->add_option("--coarse", args->coarse, "Vertices of the decimated input (default 300)")
      ->check(CLI::Range(4, 1000000));
  sub->add_option("--iters", args->iterations, "Iterations per run (default 300)")->check(CLI::Range(0, 1000000));
  sub->add_option("--samples", args->samples, "Surface samples per mesh for the metrics (default 60000)")
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--variants", args->variants, "Variants to run: input off on subdiv paper (default all but paper)");
  sub->add_option("--seeds", args->seeds,
                  "Runs per stylized variant, seeded --seed, --seed + 1, ...; rows show their mean (range) "
                  "(default 1)")
      ->check(CLI::Range(1, 100));
  sub->add_option("--config", args->config_file, "JSON config of the runs; --<field> options override it");
  sub->add_option("--preset", args->preset, "Remeshing preset of the 'on' rows: adaptive (default) or paper");
  sub->add_option("--out", args->out, "Also write the table (or JSON) to this file, atomically");
  sub->add_option("--meshes-out", args->meshes_out,
                  "Write each row's mesh here as <mesh>_<variant>.ply (with --seeds N > 1: _seed<S>.ply)");
  sub->add_flag("--json", args->json, "Print the rows as JSON instead of a Markdown table");
  add_config_field_options(sub, args->fields);
  return {sub, [args] { return run_ablate(*args); }};
}

}  // namespace r3m::cli
