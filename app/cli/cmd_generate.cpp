// textr3mesh-cli generate cube|icosphere|cylinder --out FILE: meshes made in code
// (the ones in assets/meshes come from here).
#include "cli_common.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"

namespace r3m::cli {

namespace {

struct GenerateArgs {
  std::string shape;
  std::string out;
  int level = 3;
  int segments = 32;
  int rings = 8;
};

Mesh make_shape(const GenerateArgs& a) {
  if (a.shape == "cube") return make_cube();
  if (a.shape == "icosphere") return make_icosphere(a.level);
  return make_cylinder(a.segments, a.rings);
}

}  // namespace

Command add_generate_command(CLI::App& app) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* sub = app.add_subcommand("generate", "Write a generated primitive mesh");
  sub->add_option("shape", args->shape, "cube, icosphere or cylinder")
      ->required()
      ->check(CLI::IsMember({"cube", "icosphere", "cylinder"}));
  sub->add_option("--out", args->out, "Output mesh (.obj or .ply)")->required();
  sub->add_option("--level", args->level, "Icosphere subdivision level (0-8)");
  sub->add_option("--segments", args->segments, "Cylinder segments around (>= 3)");
  sub->add_option("--rings", args->rings, "Cylinder height subdivisions (>= 1)");
  return {sub, [args] {
            save_mesh(make_shape(*args), args->out);
            return 0;
          }};
}

}  // namespace r3m::cli
