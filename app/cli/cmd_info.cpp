// textr3mesh-cli info MESH [--json] [--lenient]: statistics and validation findings.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/stats.h"

namespace r3m::cli {

namespace {

struct InfoArgs {
  std::string mesh;
  bool json = false;
  LoadOptions load;
};

nlohmann::json vec_json(const Vec3& v) { return {v[0], v[1], v[2]}; }

// nlohmann::json::dump throws on invalid UTF-8; find out before any work.
bool valid_utf8(const std::string& text) {
  try {
    (void)nlohmann::json(text).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

nlohmann::json info_json(const std::string& path, const MeshStats& s, const BuiltMesh& built) {
  return {{"file", path},
          {"vertices", s.vertices},
          {"faces", s.faces},
          {"edges", s.edges},
          {"components", s.components},
          {"boundary_loops", s.boundary_loops},
          {"closed", s.boundary_loops == 0},
          {"euler", s.euler},
          {"genus", s.genus},
          {"manifold", s.manifold && built.report.input_manifold()},
          {"has_colors", built.mesh.has_colors()},
          {"bbox_min", vec_json(s.bbox.min)},
          {"bbox_max", vec_json(s.bbox.max)},
          {"edge_length", {{"min", s.edge_length.min}, {"median", s.edge_length.median}, {"max", s.edge_length.max}}},
          {"warnings", built.report.warnings}};
}

std::string info_text(const nlohmann::json& j) {
  auto vec = [](const nlohmann::json& v) {
    return fmt::format("({:.6g}, {:.6g}, {:.6g})", v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  };
  const auto& el = j["edge_length"];
  std::string out = fmt::format(
      "{}\n  vertices        {}\n  faces           {}\n  edges           {}\n  components      {}\n"
      "  boundary loops  {}{}\n  euler           {}\n  genus           {}\n  manifold        {}\n"
      "  vertex colors   {}\n  bbox            {} .. {}\n"
      "  edge length     min {:.6g}  median {:.6g}  max {:.6g}  (unit-box normalized)\n",
      j["file"].get<std::string>(), j["vertices"].get<long>(), j["faces"].get<long>(), j["edges"].get<long>(),
      j["components"].get<long>(), j["boundary_loops"].get<long>(), j["closed"].get<bool>() ? " (closed)" : " (open)",
      j["euler"].get<long>(), j["genus"].get<long>(), j["manifold"].get<bool>() ? "yes" : "no",
      j["has_colors"].get<bool>() ? "yes" : "no", vec(j["bbox_min"]), vec(j["bbox_max"]), el["min"].get<double>(),
      el["median"].get<double>(), el["max"].get<double>());
  for (const auto& w : j["warnings"]) out += "  warning: " + w.get<std::string>() + "\n";
  return out;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Mesh statistics and validation findings");
  sub->add_option("mesh", args->mesh, "Mesh file (.obj, .ply, .off, .stl)")->required();
  sub->add_flag("--json", args->json, "Print one JSON object");
  add_lenient_flag(sub, args->load.lenient);
  return {sub, [args] {
            if (args->json && !valid_utf8(args->mesh))
              throw InputError(
                  "the file name is not valid UTF-8, which JSON output cannot carry; rename the file "
                  "or run info without --json");
            const BuiltMesh built = load_mesh(args->mesh, args->load);
            const nlohmann::json j = info_json(args->mesh, compute_stats(built.mesh), built);
            print(args->json ? j.dump() + "\n" : info_text(j));
            return 0;
          }};
}

}  // namespace r3m::cli
