#pragma once
/// A run's files: the final mesh (OBJ + PLY + GLB) and the base mesh (OBJ +
/// PLY), with vertex colors, in input coordinates; config.json, log.jsonl (one
/// line per iteration) and PNG grids of the views. Every file is written
/// atomically.
#include <filesystem>
#include <functional>
#include <string>

#include "r3m/stylize/run_log.h"
#include "r3m/stylize/session.h"

namespace r3m {

/// Renders the stylized mesh of `snapshot` from `n_views` front views (seeded)
/// and tiles them into one [3, size, n_views * size] image, written as PNG.
void write_view_grid(const Snapshot& snapshot, const StylizeConfig& config, const std::filesystem::path& path);

/// Runs `session` to config.iterations or until `stop` returns true
/// (checked before each iteration), calling `on_iteration` after each one,
/// writing dir/renders/iter_NNNNN.png every config.render_every iterations
/// and dir/checkpoint.pt every config.checkpoint_every, before each remesh
/// pass (the step most likely to run out of memory) and at the end. The
/// loop of `stylize` and of each `batch` job; `config` is the run's (with a
/// budget that set_field may not have applied yet, as after a resume).
void run_with_outputs(Session& session, const StylizeConfig& config, const std::filesystem::path& dir,
                      const std::function<bool()>& stop,
                      const std::function<void(const IterationLog&)>& on_iteration = {});

/// Writes mesh.obj/.ply/.glb (stylized), base.obj/.ply, config.json (the settings
/// in force now), log.jsonl (with the session's events) and
/// renders/final.png into `dir` (created if missing); with config.texture,
/// last, textured/mesh.obj + mesh.mtl + mesh.png + mesh.glb (save_textured_mesh).
void write_outputs(const Session& session, const std::filesystem::path& dir);

}  // namespace r3m
