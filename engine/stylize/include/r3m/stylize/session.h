#pragma once
/// A stylization run: the only thing the CLI and the viewer drive. One
/// iteration is step(); start() runs iterations on a worker thread that the
/// caller pauses, resumes, single-steps and stops. After every iteration an
/// immutable Snapshot is published; reading it never blocks the optimizer.
#include <ATen/core/Tensor.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "r3m/guidance/guidance.h"
#include "r3m/mesh/mesh.h"
#include "r3m/mesh/normalize.h"
#include "r3m/remesh/remesh.h"
#include "r3m/render/views.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/history.h"
#include "r3m/stylize/memory_model.h"

namespace r3m {

/// An immutable copy of the run's state, published after each iteration.
struct Snapshot {
  int64_t iteration = 0;
  at::Tensor vertices;      ///< [n,3] float32 stylized positions (unit box)
  at::Tensor faces;         ///< [m,3] int64
  at::Tensor colors;        ///< [n,3] float32 in [0,1]
  at::Tensor base_vertices; ///< [n,3] float32 base mesh M (NSF input)
  at::Tensor ids;           ///< [n] int64 stable vertex ids
  // The density and sizing fields (the viewer's heatmap); undefined while
  // Session::set_snapshot_fields(false).
  at::Tensor mean_length;   ///< [n] float32 l_p of the stylized mesh
  at::Tensor complexity;    ///< [n] float32 K_p
  at::Tensor ratio;         ///< [n] float32 Kbar/K_p
  at::Tensor target_length; ///< [n] float32 edge-length target of the next remesh pass (sizing field)
  at::Tensor relative_length; ///< [n] float32 l_p / target_length: > 4/3 splits, < 4/5 collapses
  std::size_t vertex_budget = 0;   ///< the run's vertex budget (budget_factor x input, at most its 1:4 subdivision)
  std::size_t input_vertices = 0;  ///< vertices of the run's input
  RemeshReport last_remesh; ///< markers of the latest pass
  int64_t last_remesh_iteration = 0;  ///< iteration of that pass (0 = none yet)
  IterationHistory history;           ///< every iteration so far (shared with the session: O(1) per snapshot)
  at::Tensor views;         ///< [B,3,H,W] float32 last full-set renders
  bool running = false, paused = false, finished = false;
};

/// The front-view sampler and render settings a config asks for (shared by
/// the optimization and the output renders).
FrontViewOptions front_view_options(const StylizeConfig& config);
RenderOptions render_options(const StylizeConfig& config);

/// Scores a stylized mesh (vertices [n,3], faces [m,3] int64, colors [n,3]
/// in [0,1]); higher is better. make_scorer builds the MES one.
using MeshScorer =
    std::function<double(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors)>;

class Session {
 public:
  /// `base` in any coordinates (normalized to the unit box here; exports go
  /// back through the inverse transform). Throws ConfigError for an invalid
  /// config and InputError when `guidance` is null.
  Session(Mesh base, StylizeConfig config, std::unique_ptr<Guidance> guidance);
  ~Session();  ///< stops the worker
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// One iteration on the calling thread (not while the worker runs).
  /// With config.memory_check, the first iteration of a process is refused
  /// (OutOfMemoryError) when the memory model says it cannot fit, and remesh
  /// passes are capped to what fits. An allocation failure is an
  /// OutOfMemoryError that leaves the state as before the iteration.
  IterationLog step();

  /// The shape the memory model reads: vertices, images, render size, precision, guidance.
  RunShape run_shape() const;

  // Worker control; every call but the two waits returns at once.
  void start();         ///< run until config.iterations or stop(); again after either
  void pause();
  void resume();
  void step_once();     ///< while paused: run exactly one iteration
  void stop();          ///< finish the current iteration, then end the worker
  void wait();          ///< block until the worker has ended
  /// After pause(): block until the worker waits between iterations (or has
  /// ended). It stays there until resume(), step_once() or stop(), so the
  /// caller may read the state meanwhile (save_checkpoint, stylized_mesh).
  void wait_until_parked();

  /// The worker's state now (a snapshot's flags date from its iteration).
  struct RunState {
    bool running = false, paused = false, finished = false;
    std::string error;  ///< why the worker ended early ("" = it did not)
  };
  RunState run_state() const;

  /// Changes a hyperparameter (JSON value), applied before the next
  /// iteration. Returns true when it only takes effect after a restart.
  bool set_field(const std::string& field, const std::string& json_value);
  /// The same with an edit parsed once where it entered (parse_config_edit).
  bool set_field(const ConfigEdit& edit);

  /// Replaces the guidance before the next iteration (a new prompt).
  void set_guidance(std::unique_ptr<Guidance> guidance);

  /// Scores the mesh after every render_every-th iteration and after the
  /// last one (IterationLog::score), from the next iteration on; an empty
  /// function stops scoring.
  void set_scorer(MeshScorer scorer);

  /// Whether snapshots carry the density and sizing fields (on by default,
  /// for the viewer's heatmap). A headless run turns them off: computing
  /// them after every iteration costs a stage's worth of time on large meshes.
  void set_snapshot_fields(bool on) { snapshot_fields_ = on; }

  /// Every set_field and set_guidance so far, at the iteration it took
  /// effect, oldest first (log.jsonl records them).
  std::vector<RunEvent> events() const;

  /// The latest snapshot (never null after construction).
  std::shared_ptr<const Snapshot> snapshot() const;

  /// Called on the worker after each iteration (progress bars, logs).
  void on_iteration(std::function<void(const IterationLog&)> callback);

  /// The config in force (a copy: the worker rewrites it between iterations).
  StylizeConfig config() const;
  const NormalizeTransform& transform() const { return transform_; }
  int64_t iteration() const;

  /// Writes everything the next iteration depends on (NSF, Adam state, mesh,
  /// ids, prior, iteration, history, config) to `path`, atomically. Not
  /// while the worker runs.
  void save_checkpoint(const std::filesystem::path& path) const;

  /// A session that continues a checkpoint exactly as the uninterrupted run
  /// would (same thread count). Throws InputError for a file that is no
  /// checkpoint.
  static std::unique_ptr<Session> resume(const std::filesystem::path& path, std::unique_ptr<Guidance> guidance);

  /// The config a checkpoint was written with (to rebuild its guidance).
  static StylizeConfig checkpoint_config(const std::filesystem::path& path);

  /// The stylized mesh (displaced, colored) in input coordinates.
  Mesh stylized_mesh() const;
  /// The base mesh M (remeshed, undisplaced) in input coordinates.
  Mesh base_mesh() const;

 private:
  struct Optimizer;
  Session() = default;  // for resume()
  void worker_loop();
  void apply_pending();
  // One iteration, in its stages (each times itself into IterationLog::seconds).
  struct IterationWork;
  IterationLog iterate();
  void style_field_stage(IterationWork& w);
  void guidance_stage(IterationWork& w);
  void density_stage(IterationWork& w);
  void backward_stage(IterationWork& w);
  void remesh_stage(IterationWork& w);
  void score_stage(IterationWork& w);
  static void refuse_unless_it_fits(const RunShape& shape, const MemoryNeed& need);
  std::string out_of_memory_line(const std::exception& e, const std::string& stage) const;
  RemeshOptions pass_options(IterationLog& log);
  void remesh_pass(IterationLog& log);
  void publish(const IterationLog* log, const at::Tensor& views);

  StylizeConfig config_;  // written by the stepping thread under control_mutex_, read elsewhere under it
  NormalizeTransform transform_;
  std::unique_ptr<Optimizer> opt_;  // mesh, NSF, Adam, prior: touched only by the stepping thread

  mutable std::mutex control_mutex_;
  std::condition_variable control_cv_;
  bool running_ = false, paused_ = false, parked_ = false, stop_requested_ = false, step_requested_ = false, finished_ = false;
  std::string error_;  // a worker iteration's exception
  std::vector<ConfigEdit> pending_fields_;
  std::vector<RunEvent> events_;
  std::unique_ptr<Guidance> pending_guidance_;
  std::optional<MeshScorer> pending_scorer_;
  std::function<void(const IterationLog&)> callback_;  // under control_mutex_; called outside it
  std::atomic<bool> snapshot_fields_{true};
  std::thread worker_;

  mutable std::mutex snapshot_mutex_;  // held only to swap or copy the pointer
  std::shared_ptr<const Snapshot> snapshot_;
};

}  // namespace r3m
