// textr3mesh-cli remesh MESH --out OUT [--passes N] [--alpha A] [--beta B] [--json]:
// adaptive remesh passes on a static mesh (the stylized mesh is the mesh itself).
#include <fmt/format.h>

#include <map>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/quality.h"
#include "r3m/remesh/remesh.h"

namespace r3m::cli {

namespace {

struct RemeshArgs {
  std::string mesh;
  std::string out;
  int passes = 1;
  RemeshOptions options;
  bool json = false;
  bool lenient = false;
};

nlohmann::json report_json(const RemeshReport& r) {
  return {{"splits", r.splits.size()},
          {"collapses", r.collapses.size()},
          {"flips", r.flips.size()},
          {"split_candidates", r.split_candidates},
          {"collapse_candidates", r.collapse_candidates},
          {"flip_candidates", r.flip_candidates},
          {"vertices_before", r.vertices_before},
          {"vertices_after", r.vertices_after},
          {"faces_before", r.faces_before},
          {"faces_after", r.faces_after},
          {"target_vertices", r.target_vertices},
          {"vertex_budget", r.vertex_budget},
          {"seconds", r.seconds}};
}

nlohmann::json final_json(const Mesh& mesh) {
  const MeshStats s = compute_stats(mesh);
  return {{"vertices", s.vertices},
          {"faces", s.faces},
          {"manifold", s.manifold},
          {"closed", s.boundary_loops == 0},
          {"boundary_loops", s.boundary_loops},
          {"euler", s.euler},
          {"min_angle_degrees", min_angle_degrees(mesh.tri())},
          {"valence_energy", valence_energy(mesh.tri())}};
}

std::string pass_line(std::size_t pass, const nlohmann::json& r) {
  return fmt::format("pass {}: {} splits, {} collapses, {} flips; V {} -> {}, F {} -> {} ({:.1f} ms)\n", pass,
                     r["splits"].get<long>(), r["collapses"].get<long>(), r["flips"].get<long>(),
                     r["vertices_before"].get<long>(), r["vertices_after"].get<long>(), r["faces_before"].get<long>(),
                     r["faces_after"].get<long>(), 1e3 * r["seconds"].get<double>());
}

std::string final_line(const std::string& out, const nlohmann::json& f) {
  return fmt::format("wrote {}: V {}, F {}, manifold {}, {}, min angle {:.2f} deg\n", out, f["vertices"].get<long>(),
                     f["faces"].get<long>(), f["manifold"].get<bool>() ? "yes" : "no",
                     f["closed"].get<bool>() ? "closed" : "open", f["min_angle_degrees"].get<double>());
}

int run_remesh(const RemeshArgs& args) {
  validate(args.options);
  const std::string ext = mesh_extension(args.out);
  if (ext != "obj" && ext != "ply") {
    throw UnsupportedFormatError("--out " + args.out + ": remesh writes .obj or .ply, not '." + ext + "'");
  }
  Mesh mesh = load_mesh(args.mesh, LoadOptions{args.lenient}).mesh;
  const std::size_t input_vertices = mesh.n_vertices(), input_edges = mesh.n_edges();
  nlohmann::json passes = nlohmann::json::array();
  // As in a run: the input's creases, carried over each pass's splits.
  CreaseEdges creases = find_creases(mesh, args.options.crease_degrees);
  for (int pass = 0; pass < args.passes; ++pass) {
    const RemeshReport report =
        remesh(mesh, to_tensors(mesh).vertices, args.options, input_vertices, input_edges, &creases);
    carry_over(creases, report);
    passes.push_back(report_json(report));
  }
  save_mesh(mesh, args.out);
  const nlohmann::json final_stats = final_json(mesh);
  if (args.json) {
    print(nlohmann::json{{"file", args.mesh}, {"out", args.out}, {"passes", passes}, {"final", final_stats}}.dump() +
          "\n");
  } else {
    std::string text;
    for (std::size_t i = 0; i < passes.size(); ++i) text += pass_line(i + 1, passes[i]);
    print(text + final_line(args.out, final_stats));
  }
  return 0;
}

}  // namespace

Command add_remesh_command(CLI::App& app) {
  auto args = std::make_shared<RemeshArgs>();
  CLI::App* sub = app.add_subcommand("remesh", "Adaptive remesh passes (split / collapse / flip) on a static mesh");
  sub->add_option("mesh", args->mesh, "Input mesh (.obj, .ply, .off, .stl)")->required();
  add_lenient_flag(sub, args->lenient);
  sub->add_option("--out", args->out, "Output mesh (.obj or .ply), written atomically")->required();
  sub->add_option("--passes", args->passes, "Number of passes (default 1)")->check(CLI::Range(0, 1000));
  sub->add_option("--rule", args->options.sizing_rule,
                  "What selects splits and collapses: target_length (default) or paper (alpha/beta)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, SizingRule>{{"target_length", SizingRule::kTargetLength}, {"paper", SizingRule::kPaper}},
          CLI::ignore_case));
  sub->add_option("--budget", args->options.budget_factor,
                  "target_length: vertex budget as a multiple of the input's vertices (default 3.95; "
                  "at most a 1:4 subdivision's V + E)");
  sub->add_option("--growth", args->options.growth_per_pass,
                  "target_length: largest growth of the vertex count in one pass, as a fraction, in (0, 4] "
                  "(default 0.5: a large need is spread over passes, most under-resolved edges first)");
  sub->add_option("--crease-degrees", args->options.crease_degrees,
                  "target_length: edges between flat parts bent this much are creases, split first "
                  "(default 60; 180 = none)");
  sub->add_option("--alpha", args->options.alpha, "paper: split where Kbar/K <= alpha, in (0,1) (default 0.5)");
  sub->add_option("--beta", args->options.beta, "paper: collapse where Kbar/K >= beta, > 1 (default 2)");
  sub->add_option("--collapse", args->options.collapse,
                  "Also collapse edges below their target (target_length) or at flat vertices (paper) "
                  "(default false, as in runs)");
  sub->add_option("--flip", args->options.flip, "Also flip edges towards valence 6 (default false, as in runs)");
  sub->add_flag("--json", args->json, "Print the pass reports and final statistics as one JSON object");
  return {sub, [args] { return run_remesh(*args); }};
}

}  // namespace r3m::cli
