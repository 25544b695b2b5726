#include "run_controller.h"

#include <nlohmann/json.hpp>

#include "r3m/core/memory.h"
#include "r3m/stylize/guidance_factory.h"
#include "r3m/stylize/outputs.h"

namespace r3m::viewer {

namespace {

using Clock = std::chrono::steady_clock;

template <typename T>
bool ready(const std::future<T>& f) {
  return f.valid() && f.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

}  // namespace

const char* phase_name(RunPhase phase) {
  switch (phase) {
    case RunPhase::Idle:
      return "idle";
    case RunPhase::Starting:
      return "starting";
    case RunPhase::Running:
      return "running";
    case RunPhase::Paused:
      return "paused";
    case RunPhase::Stopped:
      return "stopped";
    case RunPhase::Finished:
      return "finished";
  }
  return "?";
}

RunController::~RunController() {
  if (start_job_.valid()) start_job_.wait();  // its session is dropped with it
  if (guidance_job_.valid()) guidance_job_.wait();
  if (calibration_job_.valid()) calibration_job_.wait();
}

namespace {

// What an iteration's cost depends on: not the prompt's words, the seed or
// the schedule, so editing those keeps the calibration.
std::string cost_key(const StylizeConfig& c) {
  nlohmann::json key = {{"views", front_view_options(c).n_views}, {"size", c.render_size},
                        {"precision", precision_name(effective_precision(c.precision))},
                        {"sets", {c.weight_full != 0, c.weight_local != 0, c.weight_displ != 0}},
                        {"nsf", nlohmann::json::parse(config_to_json(c)).at("nsf")}, {"threads", c.threads},
                        {"clip", needs_clip(c) ? clip_paths(c).weights.string() : ""}, {"target", c.target_mesh}};
  return key.dump();
}

}  // namespace

std::optional<RunController::Calibration> RunController::calibration(const StylizeConfig& config) {
  const std::string key = cost_key(config);
  if (ready(calibration_job_)) {
    try {
      calibration_ = calibration_job_.get();
    } catch (const std::exception& e) {
      calibration_.reset();  // e.g. a target that does not load: Start reports it
      log_.info(std::string("no cost estimate: ") + first_line(e));
    }
  }
  if (key == calibration_key_) return calibration_job_.valid() ? std::nullopt : calibration_;
  if (calibration_job_.valid() || session_ || starting_) return std::nullopt;  // one at a time; a run's CPU is its own
  calibration_key_ = key;
  calibration_.reset();
  calibration_job_ = std::async(std::launch::async, [this, config]() {
    const clip::Clip* model = clip_for(config);
    GuidanceFootprint footprint;
    const IterationCost cost = calibrate_iteration_cost(config, [&] {
      std::unique_ptr<Guidance> g = make_guidance(config, model);
      footprint = g->footprint();
      return g;
    });
    return Calibration{cost, footprint};
  });
  return std::nullopt;
}

const clip::Clip* RunController::clip_for(const StylizeConfig& config) {
  if (!needs_clip(config)) return nullptr;
  const ClipPaths paths = clip_paths(config);
  const std::string key =
      paths.weights.string() + "|" + paths.vocab.string() + "|" + precision_name(effective_precision(config.precision));
  std::lock_guard<std::mutex> lock(clip_mutex_);
  if (!clip_ || clip_key_ != key) {
    log_.info("loading CLIP " + paths.weights.string());
    clip_.emplace(load_clip(config));
    clip_key_ = key;
  }
  return &*clip_;
}

void RunController::start(const Mesh& input, const StylizeConfig& config) {
  reset();
  starting_ = true;
  start_job_ = std::async(std::launch::async, [this, input, config]() {
    // No log line per iteration: the plots show them, and the Log panel keeps
    // to events (a skipped iteration is one: poll() reports it).
    auto session = std::make_unique<Session>(input, config, make_guidance(config, clip_for(config)));
    session->set_scorer(make_scorer(config));
    return session;
  });
}

void RunController::apply_guidance(const StylizeConfig& config) {
  if (!session_) return;
  guidance_job_ = std::async(std::launch::async, [this, config]() {
    return GuidanceUpdate{make_guidance(config, clip_for(config)), make_scorer(config)};
  });
}

std::string RunController::poll() {
  std::string error;
  if (ready(start_job_)) {
    starting_ = false;
    try {
      session_ = start_job_.get();
      session_->start();
      rate_samples_.clear();
      log_.info("run started");
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (ready(guidance_job_)) {
    try {
      GuidanceUpdate update = guidance_job_.get();
      if (session_) {
        log_.info("guidance: " + update.guidance->describe());
        session_->set_guidance(std::move(update.guidance));
        session_->set_scorer(std::move(update.scorer));
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (session_) {
    const std::string worker_error = session_->run_state().error;
    if (!worker_error.empty() && worker_error != reported_error_) error = worker_error;
    reported_error_ = worker_error;
    if (const std::string skipped = newly_skipped(); !skipped.empty() && error.empty()) error = skipped;
    log_new_notices();
    track_rate(session_->iteration());
  }
  if (!error.empty()) log_.error(error);
  return error;
}

std::string RunController::newly_skipped() {
  const auto snap = session_->snapshot();
  if (snap->history.empty() || !snap->history.back().skipped) return "";
  const int64_t iteration = snap->history.back().iteration;
  if (iteration <= reported_skip_) return "";
  reported_skip_ = iteration;
  return "iteration " + std::to_string(iteration) +
         ": non-finite loss or gradient (NaN); the step was skipped and the learning rate halved";
}

void RunController::log_new_notices() {
  const IterationHistory history = session_->snapshot()->history;
  std::size_t first = history.size();
  while (first > 0 && history[first - 1].iteration > reported_notice_) --first;
  for (std::size_t i = first; i < history.size(); ++i) {
    if (!history[i].notice.empty()) log_.info("iteration " + std::to_string(history[i].iteration) + ": " + history[i].notice);
  }
  if (history.size() > 0) reported_notice_ = history.back().iteration;
}

bool RunController::job_ready() const {
  return ready(start_job_) || ready(guidance_job_) || ready(calibration_job_);
}

void RunController::pause() {
  if (session_) session_->pause();
}

void RunController::resume() {
  if (!session_) return;
  session_->resume();
  session_->start();  // no-op while the worker runs; restarts a stopped one
}

void RunController::step_once() {
  if (!session_) return;
  session_->pause();
  session_->step_once();
  session_->start();
}

void RunController::stop() {
  if (session_) session_->stop();
}

void RunController::reset() {
  if (start_job_.valid()) start_job_.wait();  // a half-built session is dropped below
  start_job_ = {};
  starting_ = false;
  session_.reset();  // ~Session stops and joins the worker
  rate_samples_.clear();
  reported_error_.clear();
  reported_skip_ = 0;
  reported_notice_ = 0;
}

RunPhase RunController::phase() const {
  if (starting_) return RunPhase::Starting;
  if (!session_) return RunPhase::Idle;
  const Session::RunState s = session_->run_state();
  if (s.running) return s.paused ? RunPhase::Paused : RunPhase::Running;
  return session_->iteration() >= session_->config().iterations ? RunPhase::Finished : RunPhase::Stopped;
}

std::shared_ptr<const Snapshot> RunController::snapshot() const { return session_ ? session_->snapshot() : nullptr; }

void RunController::track_rate(int64_t iteration) {
  const auto now = Clock::now();
  if (rate_samples_.empty() || rate_samples_.back().second != iteration) rate_samples_.emplace_back(now, iteration);
  while (rate_samples_.size() > 2 && now - rate_samples_.front().first > std::chrono::seconds(10)) {
    rate_samples_.pop_front();
  }
}

double RunController::iterations_per_second() const {
  if (rate_samples_.size() < 2 || phase() != RunPhase::Running) return 0.0;
  const auto& [t0, i0] = rate_samples_.front();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return seconds > 0 ? static_cast<double>(rate_samples_.back().second - i0) / seconds : 0.0;
}

bool RunController::set_field(const std::string& field, const std::string& json_value) {
  return session_ ? session_->set_field(field, json_value) : false;
}

bool RunController::set_field(const ConfigEdit& edit) { return session_ ? session_->set_field(edit) : false; }

int64_t RunController::write_outputs(const std::filesystem::path& dir) {
  if (!session_) return -1;
  const bool was_running = phase() == RunPhase::Running;
  session_->pause();
  session_->wait_until_parked();
  struct ResumeAfter {  // also when writing throws (a full disk): the run goes on
    Session& session;
    bool resume;
    ~ResumeAfter() {
      if (resume) session.resume();
    }
  } resume_after{*session_, was_running};
  r3m::write_outputs(*session_, dir);  // creates dir
  session_->save_checkpoint(dir / "checkpoint.pt");
  const int64_t iteration = session_->iteration();
  log_.info("run written to " + dir.string() + " (iteration " + std::to_string(iteration) + ")");
  return iteration;
}

}  // namespace r3m::viewer
