#include "r3m/drivers/ablation.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/session.h"

namespace r3m {

namespace {

constexpr struct {
  AblationVariant variant;
  const char* name;
} kVariantNames[] = {{AblationVariant::kInput, "input"},
                     {AblationVariant::kRemeshOff, "off"},
                     {AblationVariant::kRemeshOn, "on"},
                     {AblationVariant::kSubdivided, "subdiv"},
                     {AblationVariant::kPaper, "paper"}};

constexpr struct {
  AblationProtocol protocol;
  const char* name;
} kProtocolNames[] = {{AblationProtocol::kEven, "even"},
                      {AblationProtocol::kUneven, "uneven"},
                      {AblationProtocol::kDetail, "detail"},
                      {AblationProtocol::kLive, "live"}};

// kUneven: the whole mesh at this count, then its coarse half down to the final one.
constexpr std::size_t kUnevenUniform = 1200, kUnevenFinal = 700;
// kDetail and kLive: the start's icosphere level, the target's.
constexpr int kDetailStartLevel = 3, kDetailTargetLevel = 5;

// What a protocol's runs start from, and the target of kLive's first half.
struct ProtocolMeshes {
  Mesh start, subdivided;
  std::optional<Mesh> first_target;
};

ProtocolMeshes protocol_meshes(const Mesh& detailed, const AblationOptions& o) {
  switch (o.protocol) {
    case AblationProtocol::kEven: {
      Mesh coarse = decimate(detailed, o.coarse_vertices);
      Mesh subdivided = subdivide_midpoint(coarse);
      return {std::move(coarse), std::move(subdivided), std::nullopt};
    }
    case AblationProtocol::kUneven: {
      Mesh coarse = decimate_unevenly(detailed, kUnevenUniform, kUnevenFinal);
      Mesh subdivided = subdivide_midpoint(coarse);
      return {std::move(coarse), std::move(subdivided), std::nullopt};
    }
    case AblationProtocol::kDetail:
    case AblationProtocol::kLive:
      break;
  }
  std::optional<Mesh> smooth;
  if (o.protocol == AblationProtocol::kLive) smooth = make_icosphere(kDetailTargetLevel);
  return {make_icosphere(kDetailStartLevel), make_icosphere(kDetailStartLevel + 1), std::move(smooth)};
}

struct RunResult {
  Mesh mesh;
  double detailed_share = -1;
};

// Where a protocol's detailed part begins (x beyond it; added_share_on_detailed_half):
// the bumps' half of the sphere, the uneven input's coarse half; none for kEven.
std::optional<float> detailed_from_x(AblationProtocol protocol, const Mesh& start) {
  if (protocol == AblationProtocol::kEven) return std::nullopt;
  if (protocol != AblationProtocol::kUneven) return 0.f;
  const BoundingBox box = bounding_box(start);
  return 0.5f * (box.min[0] + box.max[0]);
}

// Stylizes `start` towards `detailed` for the config's iterations (towards
// `first_target` for the first half, when given); returns the stylized mesh
// in `start`'s coordinates and, given `detailed_from`, the share of the
// added vertices on the detailed part.
RunResult stylize_towards(const Mesh& start, const Mesh& detailed, const std::optional<Mesh>& first_target,
                          StylizeConfig config, std::optional<float> detailed_from) {
  config.prompts.clear();
  config.image_prompt.clear();
  config.target_mesh.clear();
  config.render_every = 0;
  Session session(start, config, std::make_unique<TargetMeshGuidance>(first_target ? *first_target : detailed));
  session.set_snapshot_fields(false);  // headless: no heatmap to show
  const int64_t switch_at = first_target ? config.iterations / 2 : -1;
  Mesh before_switch = start;
  for (int64_t i = 0; i < config.iterations; ++i) {
    if (i == switch_at) {
      before_switch = session.stylized_mesh();
      session.set_guidance(std::make_unique<TargetMeshGuidance>(detailed));
    }
    session.step();
  }
  RunResult out{session.stylized_mesh()};
  if (detailed_from) out.detailed_share = added_share_on_detailed_half(before_switch, out.mesh, *detailed_from);
  return out;
}

bool config_remeshes(AblationVariant v) { return v == AblationVariant::kRemeshOn || v == AblationVariant::kPaper; }

// The row's stylized runs, one per seed, and their mean.
void run_seeds(const ProtocolMeshes& meshes, const Mesh& start, const Mesh& detailed, const AblationOptions& options,
               AblationRow& row) {
  const std::optional<float> detailed_from = detailed_from_x(options.protocol, start);
  double vertices = 0, share = 0;
  for (int run = 0; run < options.seeds; ++run) {
    const auto start_time = std::chrono::steady_clock::now();
    StylizeConfig config = options.config;
    if (row.variant == AblationVariant::kPaper) apply_preset(config, "paper");
    config.remesh = config_remeshes(row.variant);
    if (row.budget > 0) config.remesh_options.budget_factor = row.budget;
    config.seed += static_cast<std::uint64_t>(run);
    const RunResult result = stylize_towards(start, detailed, meshes.first_target, config, detailed_from);
    row.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    vertices += static_cast<double>(result.mesh.n_vertices());
    share += result.detailed_share;
    if (!options.save_dir.empty()) {
      const std::string suffix = options.seeds > 1 ? "_seed" + std::to_string(config.seed) : "";
      const std::string budget = row.budget > 0 ? fmt::format("_budget{:g}", row.budget) : "";
      save_mesh(result.mesh,
                options.save_dir / (row.mesh + "_" + variant_name(row.variant) + budget + suffix + ".ply"));
    }
    row.per_seed.push_back(compare_meshes(result.mesh, detailed, options.compare));
    row.metrics.chamfer += row.per_seed.back().chamfer / options.seeds;
    row.metrics.normal_consistency += row.per_seed.back().normal_consistency / options.seeds;
  }
  row.seconds /= options.seeds;
  row.vertices_end = static_cast<std::size_t>(std::lround(vertices / options.seeds));
  if (detailed_from && config_remeshes(row.variant)) row.detailed_share = share / options.seeds;
}

void validate(const AblationOptions& options) {
  validate(options.config);
  if (options.seeds < 1 || options.seeds > 100) {
    throw ConfigError("ablation seeds must be in [1, 100], got " + std::to_string(options.seeds));
  }
  for (const float b : options.budgets) {
    if (!(b >= 1.f && b <= 64.f)) {
      throw ConfigError(fmt::format("ablation budget {:g} is out of range: each budget must be in [1, 64]", b));
    }
  }
}

// The rows to run: the variants, then one "on" row per extra budget.
std::vector<AblationRow> planned_rows(const std::string& name, const AblationOptions& options) {
  std::vector<AblationRow> rows;
  for (const AblationVariant variant : options.variants) {
    rows.emplace_back();
    rows.back().mesh = name, rows.back().variant = variant;
  }
  for (const float budget : options.budgets) {
    rows.emplace_back();
    rows.back().mesh = name, rows.back().variant = AblationVariant::kRemeshOn, rows.back().budget = budget;
  }
  return rows;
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
  throw ConfigError("unknown ablation variant '" + name + "'; use input, off, on, subdiv or paper");
}

std::string protocol_name(AblationProtocol protocol) {
  for (const auto& p : kProtocolNames) {
    if (p.protocol == protocol) return p.name;
  }
  return "?";
}

AblationProtocol parse_protocol(const std::string& name) {
  for (const auto& p : kProtocolNames) {
    if (name == p.name) return p.protocol;
  }
  throw ConfigError("unknown ablation input '" + name + "'; use even, uneven, detail or live");
}

Mesh protocol_target() { return bumpy_sphere(kDetailTargetLevel); }

std::vector<AblationRow> run_ablation(const std::string& name, const Mesh& detailed, const AblationOptions& options,
                                      const AblationProgress& progress) {
  validate(options);
  const ProtocolMeshes meshes = protocol_meshes(detailed, options);
  std::vector<AblationRow> rows = planned_rows(name, options);
  for (AblationRow& row : rows) {
    const Mesh& start = row.variant == AblationVariant::kSubdivided ? meshes.subdivided : meshes.start;
    row.vertices_start = row.vertices_end = start.n_vertices();
    if (row.variant == AblationVariant::kInput) {
      if (!options.save_dir.empty()) save_mesh(start, options.save_dir / (name + "_input.ply"));
      row.metrics = compare_meshes(start, detailed, options.compare);
    } else {
      if (row.variant == AblationVariant::kRemeshOn && row.budget == 0) {
        row.budget = options.config.remesh_options.budget_factor;
      }
      run_seeds(meshes, start, detailed, options, row);
    }
    if (progress) progress(row);
  }
  return rows;
}

std::string ablation_table(const std::vector<AblationRow>& rows) {
  std::string out =
      "| mesh | variant | budget | vertices | Chamfer (1e-5) | normal consistency | share on detail | seconds |\n"
      "|------|---------|--------|----------|----------------|--------------------|-----------------|---------|\n";
  for (const AblationRow& r : rows) {
    std::string chamfer = fmt::format("{:.2f}", 1e5 * r.metrics.chamfer);
    std::string consistency = fmt::format("{:.4f}", r.metrics.normal_consistency);
    if (r.per_seed.size() > 1) {  // the mean, then the range over the seeds
      const auto [c_lo, c_hi] = std::minmax_element(r.per_seed.begin(), r.per_seed.end(),
                                                    [](const auto& a, const auto& b) { return a.chamfer < b.chamfer; });
      const auto [n_lo, n_hi] =
          std::minmax_element(r.per_seed.begin(), r.per_seed.end(),
                              [](const auto& a, const auto& b) { return a.normal_consistency < b.normal_consistency; });
      chamfer += fmt::format(" ({:.2f}-{:.2f})", 1e5 * c_lo->chamfer, 1e5 * c_hi->chamfer);
      consistency += fmt::format(" ({:.4f}-{:.4f})", n_lo->normal_consistency, n_hi->normal_consistency);
    }
    const std::string budget = r.budget > 0 ? fmt::format("{:g}", r.budget) : "-";
    const std::string share = r.detailed_share >= 0 ? fmt::format("{:.3f}", r.detailed_share) : "-";
    out += fmt::format("| {} | {} | {} | {} -> {} | {} | {} | {} | {:.0f} |\n", r.mesh, variant_name(r.variant), budget,
                       r.vertices_start, r.vertices_end, chamfer, consistency, share, r.seconds);
  }
  return out;
}

}  // namespace r3m
