#pragma once
/// The remeshing ablation (docs/method.md, "Ablation"): decimate a detailed mesh to
/// a coarse input, stylize the coarse copy with the detailed mesh as target
/// guidance, and measure how close each variant ends to the detailed mesh.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "r3m/eval/mesh_compare.h"
#include "r3m/mesh/mesh.h"
#include "r3m/stylize/config.h"

namespace r3m {

/// What a row of the ablation ran.
enum class AblationVariant {
  kInput,       ///< the coarse input itself, no optimization
  kRemeshOff,   ///< stylized with remeshing off
  kRemeshOn,    ///< stylized with remeshing on (the config's remesh options)
  kSubdivided,  ///< the coarse input subdivided 1:4, stylized with remeshing off
  kPaper,       ///< stylized with the "paper" preset (apply_preset): sections 3.3-3.4 as written
};

/// What the runs start from and are guided towards.
enum class AblationProtocol {
  /// The detailed mesh decimated to coarse_vertices, guided towards the mesh.
  kEven,
  /// The detailed mesh decimated to 1200 vertices, then its half x >= the box
  /// centre further to 700 (decimate_unevenly): one half dense, one coarse.
  kUneven,
  /// A level-3 icosphere guided towards a level-6 sphere whose half x > 0
  /// carries 40 bumps (bumpy_sphere): detail that develops during the run.
  /// The subdivided row is the level-4 icosphere.
  kDetail,
  /// As kDetail, but the target is the plain sphere for the first half of the
  /// run and switches to the bumpy one (Session::set_guidance, the viewer's
  /// Apply) at the middle: a live change from smooth to detailed.
  kLive,
};

/// "even", "uneven", "detail", "live".
std::string protocol_name(AblationProtocol protocol);
/// Inverse of protocol_name; throws ConfigError naming the valid names.
AblationProtocol parse_protocol(const std::string& name);
/// Whether the protocol builds its own meshes (the bumpy sphere) instead of reading them.
inline bool generates_meshes(AblationProtocol p) { return p == AblationProtocol::kDetail || p == AblationProtocol::kLive; }
/// The generated detailed mesh of kDetail and kLive.
Mesh protocol_target();

/// "input", "off", "on", "subdiv", "paper".
std::string variant_name(AblationVariant variant);
/// Inverse of variant_name; throws ConfigError naming the valid names.
AblationVariant parse_variant(const std::string& name);

struct AblationOptions {
  AblationProtocol protocol = AblationProtocol::kEven;
  /// Vertices of the decimated input of kEven (default 300).
  std::size_t coarse_vertices = 300;
  /// Everything else of a run (iterations, seed, remesh options, ...); the
  /// variants override only `remesh`, and the guidance is the detailed mesh.
  StylizeConfig config;
  /// Variants to run, in table order.
  std::vector<AblationVariant> variants = {AblationVariant::kInput, AblationVariant::kRemeshOff,
                                           AblationVariant::kRemeshOn, AblationVariant::kSubdivided};
  /// Extra "on" rows, one per vertex budget (budget_factor), for a
  /// quality-against-vertices sweep; each in [1, 64]. Empty: none.
  std::vector<float> budgets;
  /// Sampling of the two metrics.
  CompareOptions compare;
  /// Runs of each stylized variant, seeded config.seed, config.seed + 1, ...
  /// (default 1, in [1, 100]); a row reports their mean. One early split
  /// changes a whole run, so one seed's row can differ from the next by
  /// more than the margins the protocols compare.
  int seeds = 1;
  /// When set, each row's mesh is written here as <mesh>_<variant>.ply
  /// (<mesh>_<variant>_seed<N>.ply with several seeds), to look at.
  std::filesystem::path save_dir;
};

/// One row: a variant of one mesh, measured against the detailed mesh.
struct AblationRow {
  std::string mesh;  ///< the mesh's name
  AblationVariant variant = AblationVariant::kInput;
  float budget = 0;  ///< budget_factor of an "on" row (0 for the other variants)
  std::size_t vertices_start = 0, vertices_end = 0;  ///< vertices_end: the mean over the seeds
  /// kDetail: share of the added vertices on the detailed half; kLive: of
  /// those added after the change; kUneven: on the coarse half. Mean over
  /// the seeds; -1 where not measured.
  double detailed_share = -1;
  MeshComparison metrics;                ///< the mean over per_seed (the input row: its own)
  std::vector<MeshComparison> per_seed;  ///< one per run, in seed order (empty for the input row)
  double seconds = 0;                    ///< mean wall time of a run (0 for the input row)
};

/// Called after each row (progress output).
using AblationProgress = std::function<void(const AblationRow&)>;

/// Runs every variant of `options` on `detailed` (named `name`; for kDetail
/// and kLive pass protocol_target()). Throws InputError when the mesh cannot
/// be decimated or sampled, ConfigError for bad options.
std::vector<AblationRow> run_ablation(const std::string& name, const Mesh& detailed, const AblationOptions& options,
                                      const AblationProgress& progress = {});

/// The rows as a Markdown table (Chamfer in units of 1e-5).
std::string ablation_table(const std::vector<AblationRow>& rows);

}  // namespace r3m
