#include "r3m/stylize/outputs.h"

#include <ATen/ATen.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "r3m/core/atomic_file.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/texture_bake.h"
#include "r3m/render/image_io.h"
#include "r3m/render/renderer.h"
#include "r3m/render/views.h"

namespace r3m {

void write_view_grid(const Snapshot& snapshot, const StylizeConfig& config, const std::filesystem::path& path) {
  at::NoGradGuard no_grad;
  const ViewSet views = sample_front_views(front_view_options(config), config.seed);
  const at::Tensor images = render(snapshot.vertices, snapshot.faces, snapshot.colors,
                                   orbit_cameras(views.radius, views.elev, views.azim), render_options(config))
                                .image;  // [B,3,H,W]
  write_png(path, at::cat(images.unbind(0), 2));
}

void run_with_outputs(Session& session, const StylizeConfig& config, const std::filesystem::path& dir,
                      const std::function<bool()>& stop,
                      const std::function<void(const IterationLog&)>& on_iteration) {
  const std::filesystem::path checkpoint = dir / "checkpoint.pt";
  while (session.iteration() < config.iterations && !(stop && stop())) {
    const IterationLog log = session.step();
    if (on_iteration) on_iteration(log);
    if (config.render_every > 0 && log.iteration % config.render_every == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "iter_%05lld.png", static_cast<long long>(log.iteration));
      write_view_grid(*session.snapshot(), config, dir / "renders" / name);
    }
    // And before each remesh pass: the step most likely to grow memory.
    const StylizeConfig now = session.config();
    const bool pass_next = now.remesh && (log.iteration + 1) % now.remesh_every == 0;
    if ((config.checkpoint_every > 0 && log.iteration % config.checkpoint_every == 0) || pass_next) {
      session.save_checkpoint(checkpoint);
    }
  }
  session.save_checkpoint(checkpoint);
}

void write_outputs(const Session& session, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "renders");
  const auto snap = session.snapshot();
  const Mesh stylized = session.stylized_mesh();
  const Mesh base = session.base_mesh();
  save_mesh(stylized, dir / "mesh.obj");
  save_mesh(stylized, dir / "mesh.ply");
  save_mesh(stylized, dir / "mesh.glb");
  save_mesh(base, dir / "base.obj");
  save_mesh(base, dir / "base.ply");
  write_file_atomically(dir / "config.json", config_to_json(session.config()) + "\n");
  write_file_atomically(dir / "log.jsonl", log_jsonl(snap->history, session.events()));
  write_view_grid(*snap, session.config(), dir / "renders" / "final.png");
  // Last: baking can refuse the mesh (charts that do not fit), and the
  // vertex-colored outputs above must exist whatever it says.
  if (session.config().texture > 0)
    save_textured_mesh(stylized, dir / "textured", AtlasOptions{static_cast<int>(session.config().texture)});
}

}  // namespace r3m
