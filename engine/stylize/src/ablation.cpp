#include "r3m/stylize/ablation.h"

#include <fmt/format.h>

#include <chrono>
#include <memory>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/stylize/session.h"

namespace r3m {

namespace {

constexpr struct {
  AblationVariant variant;
  const char* name;
} kVariantNames[] = {{AblationVariant::kInput, "input"},
                     {AblationVariant::kRemeshOff, "off"},
                     {AblationVariant::kRemeshOn, "on"},
                     {AblationVariant::kSubdivided, "subdiv"}};

// Stylizes `start` towards `detailed` for the config's iterations; returns the
// stylized mesh in `start`'s coordinates.
Mesh stylize_towards(const Mesh& start, const Mesh& detailed, StylizeConfig config) {
  config.prompts.clear();
  config.image_prompt.clear();
  config.target_mesh.clear();
  config.render_every = 0;
  Session session(start, config, std::make_unique<TargetMeshGuidance>(detailed));
  for (int64_t i = 0; i < config.iterations; ++i) session.step();
  return session.stylized_mesh();
}

}  // namespace

std::string variant_name(AblationVariant variant) {
  for (const auto& v : kVariantNames) {
    if (v.variant == variant) return v.name;
  }
  return "?";
}

AblationVariant parse_variant(const std::string& name) {
  for (const auto& v : kVariantNames) {
    if (name == v.name) return v.variant;
  }
  throw ConfigError("unknown ablation variant '" + name + "'; use input, off, on or subdiv");
}

std::vector<AblationRow> run_ablation(const std::string& name, const Mesh& detailed, const AblationOptions& options,
                                      const AblationProgress& progress) {
  validate(options.config);
  const Mesh coarse = decimate(detailed, options.coarse_vertices);
  std::vector<AblationRow> rows;
  for (const AblationVariant variant : options.variants) {
    const auto start_time = std::chrono::steady_clock::now();
    AblationRow row;
    row.mesh = name;
    row.variant = variant;
    const Mesh start = variant == AblationVariant::kSubdivided ? subdivide_midpoint(coarse) : coarse;
    row.vertices_start = start.n_vertices();
    Mesh result = start;
    if (variant != AblationVariant::kInput) {
      StylizeConfig config = options.config;
      config.remesh = variant == AblationVariant::kRemeshOn;
      result = stylize_towards(start, detailed, config);
      row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    }
    row.vertices_end = result.n_vertices();
    if (!options.save_dir.empty()) save_mesh(result, options.save_dir / (name + "_" + variant_name(variant) + ".ply"));
    row.metrics = compare_meshes(result, detailed, options.compare);
    rows.push_back(row);
    if (progress) progress(row);
  }
  return rows;
}

std::string ablation_table(const std::vector<AblationRow>& rows) {
  std::string out =
      "| mesh | variant | vertices | Chamfer (1e-5) | normal consistency | seconds |\n"
      "|------|---------|----------|----------------|--------------------|---------|\n";
  for (const AblationRow& r : rows) {
    out += fmt::format("| {} | {} | {} -> {} | {:.2f} | {:.4f} | {:.0f} |\n", r.mesh, variant_name(r.variant),
                       r.vertices_start, r.vertices_end, 1e5 * r.metrics.chamfer, r.metrics.normal_consistency,
                       r.seconds);
  }
  return out;
}

}  // namespace r3m
