#pragma once
/// Owns the Session of the viewer. Building a guidance (loading CLIP, encoding
/// a prompt) runs on a background job so the frame loop never waits for it;
/// poll() picks up finished jobs once per frame.
#include <chrono>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "log_buffer.h"
#include "r3m/clip/clip.h"
#include "r3m/stylize/run_estimate.h"
#include "r3m/stylize/session.h"

namespace r3m::viewer {

enum class RunPhase {
  Idle,      ///< no session (the input is shown)
  Starting,  ///< building guidance and session
  Running,
  Paused,
  Stopped,   ///< worker ended before the budget (stop or error); can continue
  Finished,  ///< the iteration budget is done
};
const char* phase_name(RunPhase phase);

class RunController {
 public:
  explicit RunController(LogBuffer& log) : log_(log) {}
  ~RunController();
  RunController(const RunController&) = delete;
  RunController& operator=(const RunController&) = delete;

  /// Starts a new run on `input` (any coordinates) in the background; the
  /// previous session is dropped. Errors arrive through poll().
  void start(const Mesh& input, const StylizeConfig& config);
  /// Replaces the running session's guidance with the one `config` names.
  void apply_guidance(const StylizeConfig& config);
  /// Once per frame: installs finished jobs. Returns an error line when a
  /// job or the worker failed since the last call ("" otherwise).
  std::string poll();
  /// Whether a background job has finished and poll() would install it.
  bool job_ready() const;

  void pause();
  void resume();  ///< also continues a stopped or extended run
  void step_once();
  void stop();   ///< the worker ends after its iteration (non-blocking)
  void reset();  ///< drops the session (blocks for the iteration in flight)

  RunPhase phase() const;
  bool has_session() const { return session_ != nullptr; }
  Session* session() { return session_.get(); }
  /// The session's latest snapshot, or null without a session.
  std::shared_ptr<const Snapshot> snapshot() const;
  /// Iterations per second over the last few seconds (0 when idle).
  double iterations_per_second() const;

  /// What an iteration of `config` costs on this machine and the footprint
  /// of its guidance (the pre-Start estimate). Starts the calibration
  /// (calibrate_iteration_cost) in the background when none for the same
  /// views, render size, precision, style field and guidance kind is known
  /// or running, and not while a run is; nullopt until it is done.
  struct Calibration {
    IterationCost cost;
    GuidanceFootprint footprint;
  };
  std::optional<Calibration> calibration(const StylizeConfig& config);
  bool calibrating() const { return calibration_job_.valid(); }

  /// Applies a field to the running session (returns "needs a restart").
  bool set_field(const std::string& field, const std::string& json_value);
  bool set_field(const ConfigEdit& edit);
  /// Writes the run's outputs and checkpoint to `dir` between two
  /// iterations (waits for the one in flight); a running run goes on.
  /// Returns the iteration written.
  int64_t write_outputs(const std::filesystem::path& dir);

 private:
  const clip::Clip* clip_for(const StylizeConfig& config);  // job thread only
  void track_rate(int64_t iteration);
  std::string newly_skipped();  // a line for a new non-finite iteration, else ""
  void log_new_notices();       // IterationLog::notice of iterations since the last poll (a capped budget)

  LogBuffer& log_;
  std::unique_ptr<Session> session_;
  std::future<std::unique_ptr<Session>> start_job_;
  struct GuidanceUpdate {
    std::unique_ptr<Guidance> guidance;
    MeshScorer scorer;  // the new prompts' score (empty without a score_model)
  };
  std::future<GuidanceUpdate> guidance_job_;
  std::future<Calibration> calibration_job_;
  std::string calibration_key_;  // of the job, or of `calibration_` once done
  std::optional<Calibration> calibration_;
  std::mutex clip_mutex_;  // the cached model; jobs may overlap
  std::optional<clip::Clip> clip_;
  std::string clip_key_;  // paths + precision of clip_
  bool starting_ = false;
  std::string reported_error_;
  int64_t reported_skip_ = 0;  // latest skipped (non-finite) iteration already reported
  int64_t reported_notice_ = 0;  // latest iteration whose notice was logged
  mutable std::deque<std::pair<std::chrono::steady_clock::time_point, int64_t>> rate_samples_;
};

}  // namespace r3m::viewer
