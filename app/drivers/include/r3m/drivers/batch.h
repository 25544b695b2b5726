#pragma once
/// Batch runs: a JSON Lines manifest, one stylization job per line, each run
/// in its own folder <out>/runs/<name>/ (the files of `stylize`, plus
/// job.json and result.json). A job that finished is skipped, one with a
/// checkpoint resumes from it, and the summary (summary.json, summary.html)
/// is rebuilt from the manifest and the run folders, so any number of
/// processes (a Slurm array, one task per job) may run jobs of one manifest.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <functional>
#include <string>
#include <vector>

#include "r3m/stylize/config.h"
#include "r3m/stylize/history.h"

namespace r3m {

/// One line of a manifest, parsed.
struct BatchJob {
  std::size_t index = 0;  ///< 0-based among the manifest's jobs (--index, SLURM_ARRAY_TASK_ID)
  std::size_t line = 0;   ///< 1-based line of the manifest
  std::string name;       ///< its run folder under <out>/runs ("job-<index>" unless the line names one)
  std::filesystem::path mesh;  ///< the input mesh, absolute
  bool lenient = false;        ///< LoadOptions::lenient for the mesh
  StylizeConfig config;        ///< the batch's config, then the line's guidance and overrides; validated
  std::string spec;            ///< mesh + config as JSON: what the run folder is made for (job.json)
  std::string error;           ///< why the line cannot run, "line N: ..." ("" = it can)
};

/// Reads a manifest: one JSON object per non-blank line, with "mesh", any of
/// "prompt" (a string or a list), "image", "target", "model", "vocab", and
/// optionally "name", "lenient" and "config" (config fields, nested or dotted:
/// {"iterations": 300, "nsf": {"width": 64}}), applied over `defaults`.
/// Relative paths resolve against the manifest's folder. A bad line (not
/// JSON, an unknown key, a missing mesh, an invalid value, a repeated name)
/// becomes a job with its error. Throws FileNotFoundError / FileAccessError
/// when the manifest cannot be read and InputError when it holds no job.
std::vector<BatchJob> read_batch_manifest(const std::filesystem::path& manifest, const StylizeConfig& defaults);

/// Where a job stands, from its run folder.
enum class BatchStatus {
  kPending,      ///< nothing run yet
  kRunning,      ///< another process holds its lock (runs/.<name>.lock) and runs it now
  kInterrupted,  ///< a checkpoint, no result yet: the next call resumes it
  kDone,         ///< finished; the next call skips it
  kFailed,       ///< its line or its run failed (`error`)
};

/// "pending", "running", "interrupted", "done", "failed".
const char* batch_status_name(BatchStatus status);

/// A job's result (result.json), or its state when it has none.
struct BatchResult {
  std::size_t index = 0, line = 0;
  std::string name;
  BatchStatus status = BatchStatus::kPending;
  std::string error;              ///< why it failed
  int64_t iterations = 0;         ///< iterations run (done)
  double final_loss = 0;          ///< loss of the last iteration (done)
  double score = std::numeric_limits<double>::quiet_NaN();  ///< MES of the last scored iteration (done, score_model set)
  std::size_t vertices = 0, faces = 0;  ///< of the final base mesh (done)
  int64_t resumed_from = 0;       ///< the checkpoint's iteration the finishing call started at (0 = fresh)
  bool has_run_dir = false;       ///< its run folder exists (batch_job_state; a bad line has none)
  bool skipped = false;           ///< this call found it done (or running elsewhere) and ran nothing
};

/// The run folder of a job.
std::filesystem::path batch_run_dir(const std::filesystem::path& out, const BatchJob& job);

/// The state of `job` under `out`, read from its files (nothing runs).
BatchResult batch_job_state(const BatchJob& job, const std::filesystem::path& out);

struct BatchRunOptions {
  /// Raised by a signal handler: the job stops after its current iteration,
  /// writes its checkpoint and returns kInterrupted.
  const std::atomic<bool>* stop = nullptr;
  /// Called after each iteration (progress output).
  std::function<void(const BatchJob&, const IterationLog&)> on_iteration;
};

/// Runs one job under its lock: skips it when done, resumes it from its
/// checkpoint, else starts it; writes the run's files, then result.json
/// (atomically). A job another process runs is left to it (kRunning,
/// skipped). A job that fails returns kFailed with its error (written to
/// result.json where the folder is the job's own); nothing throws but
/// std::bad_alloc.
BatchResult run_batch_job(const BatchJob& job, const std::filesystem::path& out, const BatchRunOptions& options = {});

/// Rebuilds <out>/summary.json and <out>/summary.html from the state of
/// every job, under an exclusive lock on <out>/.summary.lock so that
/// concurrent callers end with the summary of the last one, which has seen
/// every result written before it. Returns the states.
std::vector<BatchResult> write_batch_summary(const std::vector<BatchJob>& jobs, const std::filesystem::path& manifest,
                                             const std::filesystem::path& out);

}  // namespace r3m
