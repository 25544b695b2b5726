// textr3mesh-cli batch JOBS.jsonl --out DIR [--index K] [--summary-only]:
// one stylization per manifest line (docs/batch.md). Finished jobs are
// skipped, interrupted ones resume from their checkpoints, and the summary
// is rebuilt from every job's run folder at the end of each call, so the
// same manifest runs whole, or one job per process as a Slurm array
// (--index defaults to SLURM_ARRAY_TASK_ID).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include "cli_common.h"
#include "r3m/core/errors.h"
#include "r3m/drivers/batch.h"

namespace r3m::cli {

namespace {

namespace fs = std::filesystem;

// SIGINT and SIGTERM (Slurm's time limit, scancel) only raise this flag; the
// running job then checkpoints after its current iteration.
std::atomic<bool> g_stop{false};

struct BatchArgs {
  std::string manifest, out, config_file, model, vocab;
  std::vector<std::pair<std::string, std::string>> fields;  // dotted name, raw value
  CLI::Option* index_option = nullptr;
  std::size_t index = 0;
  bool summary_only = false;
};

StylizeConfig make_defaults(const BatchArgs& a) {
  StylizeConfig config = a.config_file.empty() ? StylizeConfig{} : config_from_file(a.config_file);
  for (const auto& [field, value] : a.fields) set_config_field(config, field, value);
  if (!a.model.empty()) config.model = fs::absolute(a.model).string();
  if (!a.vocab.empty()) config.vocab = fs::absolute(a.vocab).string();
  validate(config);
  return config;
}

// --index, else SLURM_ARRAY_TASK_ID, else every job (nullopt).
std::optional<std::size_t> chosen_index(const BatchArgs& a, std::size_t jobs) {
  std::optional<std::size_t> index;
  std::string source = "--index " + std::to_string(a.index);
  if (a.index_option->count() > 0) {
    index = a.index;
  } else if (const char* task = std::getenv("SLURM_ARRAY_TASK_ID")) {
    char* end = nullptr;
    const unsigned long long value = std::strtoull(task, &end, 10);
    if (*task < '0' || *task > '9' || *end != '\0')
      throw ConfigError(std::string("SLURM_ARRAY_TASK_ID '") + task + "' is no job index; pass --index K");
    index = static_cast<std::size_t>(value);
    source = std::string("SLURM_ARRAY_TASK_ID=") + task;
  }
  if (index && *index >= jobs)
    throw ConfigError(source + " is out of range: '" + a.manifest + "' holds " + std::to_string(jobs) +
                      " jobs (indices 0 to " + std::to_string(jobs - 1) + ")");
  return index;
}

std::string job_label(const BatchJob& job) {
  return "job " + std::to_string(job.index) + " '" + job.name + "' (line " + std::to_string(job.line) + ")";
}

void report_iteration(const BatchJob& job, const IterationLog& log) {
  if (log.iteration % 10 != 0 && log.iteration != job.config.iterations) return;
  std::fprintf(stderr, "%s: iteration %lld/%lld  loss %.4f  vertices %zu\n", job_label(job).c_str(),
               static_cast<long long>(log.iteration), static_cast<long long>(job.config.iterations), log.loss,
               log.vertices);
}

void report_result(const BatchJob& job, const BatchResult& r, double seconds) {
  const std::string label = job_label(job);
  switch (r.status) {
    case BatchStatus::kDone:
      if (r.skipped) {
        std::fprintf(stderr, "%s: done before, skipped (final loss %.6g)\n", label.c_str(), r.final_loss);
      } else {
        const std::string resumed =
            r.resumed_from > 0 ? " (resumed from iteration " + std::to_string(r.resumed_from) + ")" : "";
        std::fprintf(stderr, "%s: done, %lld iterations%s, final loss %.6g, %.1f s\n", label.c_str(),
                     static_cast<long long>(r.iterations), resumed.c_str(), r.final_loss, seconds);
      }
      break;
    case BatchStatus::kInterrupted:
      std::fprintf(stderr, "%s: interrupted, checkpoint written; the next call resumes it\n", label.c_str());
      break;
    case BatchStatus::kRunning:
      std::fprintf(stderr, "%s: another process runs it now, left to it\n", label.c_str());
      break;
    case BatchStatus::kFailed: std::fprintf(stderr, "%s: failed: %s\n", label.c_str(), r.error.c_str()); break;
    case BatchStatus::kPending: break;
  }
}

void print_summary(const fs::path& out, const std::vector<BatchResult>& results) {
  std::map<BatchStatus, int> counts;
  for (const BatchResult& r : results) ++counts[r.status];
  std::printf("%s: %d done, %d failed, %d interrupted, %d running, %d pending\n",
              (out / "summary.html").string().c_str(), counts[BatchStatus::kDone], counts[BatchStatus::kFailed],
              counts[BatchStatus::kInterrupted], counts[BatchStatus::kRunning], counts[BatchStatus::kPending]);
  std::fflush(stdout);
}

// Runs the chosen jobs in order; the exit code: 130 when stopped by a
// signal, 2 when one of them failed, else 0.
int run_jobs(const std::vector<BatchJob>& jobs, std::optional<std::size_t> index, const fs::path& out) {
  BatchRunOptions options;
  options.stop = &g_stop;
  options.on_iteration = report_iteration;
  bool any_failed = false;
  for (const BatchJob& job : jobs) {
    if (index && job.index != *index) continue;
    if (g_stop) break;
    const auto start = std::chrono::steady_clock::now();
    const BatchResult r = run_batch_job(job, out, options);
    report_result(job, r, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    any_failed = any_failed || r.status == BatchStatus::kFailed;
  }
  return g_stop ? 130 : any_failed ? 2 : 0;
}

int run_batch(const BatchArgs& args) {
  const std::vector<BatchJob> jobs = read_batch_manifest(args.manifest, make_defaults(args));
  check_out_writable(args.out);
  const std::optional<std::size_t> index = chosen_index(args, jobs.size());
  int code = 0;
  if (!args.summary_only) {
    std::signal(SIGINT, [](int) { g_stop = true; });
    std::signal(SIGTERM, [](int) { g_stop = true; });
    code = run_jobs(jobs, index, args.out);
  }
  print_summary(args.out, write_batch_summary(jobs, args.manifest, args.out));
  return code;
}

}  // namespace

Command add_batch_command(CLI::App& app) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* sub = app.add_subcommand(
      "batch", "Run one stylization per line of a JSON Lines manifest; skips finished jobs, resumes interrupted ones");
  sub->add_option("manifest", args->manifest, "JSON Lines manifest: one job per line (docs/batch.md)")->required();
  sub->add_option("--out", args->out, "Output folder: runs/<job>/, summary.json, summary.html")->required();
  args->index_option = sub->add_option("--index", args->index,
                                       "Run only job K (0-based, blank lines not counted); default "
                                       "SLURM_ARRAY_TASK_ID when set, else every job");
  sub->add_flag("--summary-only", args->summary_only, "Run nothing; rebuild summary.json and summary.html");
  sub->add_option("--config", args->config_file, "JSON config of every job; the options below and each line's "
                                                 "\"config\" override it");
  sub->add_option("--model", args->model, "CLIP weights of the prompt jobs (default: the fetch-model cache)");
  sub->add_option("--vocab", args->vocab, "CLIP vocabulary (default: the fetch-model cache)");
  add_config_field_options(sub, args->fields);
  return {sub, [args] { return run_batch(*args); }};
}

}  // namespace r3m::cli
