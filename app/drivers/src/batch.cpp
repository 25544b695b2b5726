#include "r3m/drivers/batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/core/memory.h"
#include "r3m/mesh/io.h"
#include "r3m/stylize/guidance_factory.h"
#include "r3m/stylize/outputs.h"
#include "r3m/stylize/session.h"

namespace r3m {

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---------------------------------------------------------------- manifest

namespace {

const char* const kKeys[] = {"name", "mesh", "prompt", "image", "target", "model", "vocab", "lenient", "config"};

std::string read_text(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileNotFoundError(what + " '" + path.string() + "' not found");
  if (!fs::is_regular_file(path, ec)) throw NotAFileError(what + " '" + path.string() + "' is not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw FileAccessError("cannot read " + what + " '" + path.string() + "'");
  return text.str();
}

std::string string_of(const json& j, const char* key) {
  if (!j.is_string()) throw InputError(std::string("\"") + key + "\" must be a string, got " + j.dump());
  return j.get<std::string>();
}

fs::path resolve(const fs::path& base, const std::string& path) {
  if (path.empty()) throw InputError("a path is empty");
  const fs::path p(path);
  return (p.is_absolute() ? p : base / p).lexically_normal();
}

fs::path existing_file(const fs::path& base, const json& j, const char* key) {
  const fs::path path = resolve(base, string_of(j, key));
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw FileNotFoundError(std::string(key) + " '" + j.get<std::string>() + "' not found (" + path.string() + ")");
  return path;
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 100 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'; });
}

// Leaves of a "config" object as (dotted name, value): {"nsf": {"width": 64}}
// and {"nsf.width": 64} both give ("nsf.width", 64).
void collect_overrides(const json& j, const std::string& prefix, std::vector<std::pair<std::string, json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string name = prefix + it.key();
    if (it.value().is_object()) {
      collect_overrides(it.value(), name + ".", out);
    } else {
      out.emplace_back(name, it.value());
    }
  }
}

// All overrides in one merge, validated once: fields that bound each other
// (radius, local_min_radius) need not be given in a particular order.
void apply_overrides(StylizeConfig& config, const json& overrides) {
  if (!overrides.is_object()) throw InputError("\"config\" must be an object of config fields, got " + overrides.dump());
  std::vector<std::pair<std::string, json>> leaves;
  collect_overrides(overrides, "", leaves);
  static const std::vector<std::string> names = config_field_names();
  json merged = json::parse(config_to_json(config));
  for (const auto& [name, value] : leaves) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw ConfigError("unknown config field '" + name + "'; `stylize --help-all` lists them");
    std::string pointer = "/" + name;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    merged[json::json_pointer(pointer)] = value;
  }
  config = config_from_json(merged.dump());
}

void add_prompts(StylizeConfig& config, const json& j) {
  if (j.is_string()) {
    config.prompts.push_back({j.get<std::string>(), 1.0});
    return;
  }
  if (!j.is_array() || j.empty()) throw InputError("\"prompt\" must be a string or a list of strings");
  for (const json& p : j) config.prompts.push_back({string_of(p, "prompt"), 1.0});
}

void apply_guidance(StylizeConfig& config, const json& j, const fs::path& base) {
  if (j.contains("prompt")) add_prompts(config, j["prompt"]);
  if (j.contains("image")) config.image_prompt = existing_file(base, j["image"], "image").string();
  if (j.contains("target")) config.target_mesh = existing_file(base, j["target"], "target").string();
  if (j.contains("model")) config.model = existing_file(base, j["model"], "model").string();
  if (j.contains("vocab")) config.vocab = existing_file(base, j["vocab"], "vocab").string();
  if (config.prompts.empty() && config.image_prompt.empty() && config.target_mesh.empty())
    throw ConfigError("no guidance: give \"prompt\", \"image\" or \"target\"");
}

void parse_job(const std::string& text, const fs::path& base, BatchJob& job) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception&) {
    throw ParseError("not a JSON object (one job per line: {\"mesh\": ..., \"target\" or \"prompt\": ...})");
  }
  if (!j.is_object()) throw ParseError("not a JSON object, got " + std::string(j.type_name()));
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(std::begin(kKeys), std::end(kKeys), it.key()) == std::end(kKeys))
      throw InputError("unknown key \"" + it.key() +
                       "\" (keys: name, mesh, prompt, image, target, model, vocab, lenient, config)");
  }
  if (j.contains("name")) job.name = string_of(j["name"], "name");
  if (!valid_name(job.name))
    throw InputError("name '" + job.name + "' is no folder name: use letters, digits, '-', '_', '.' (not first)");
  if (!j.contains("mesh")) throw InputError("no \"mesh\"");
  job.mesh = existing_file(base, j["mesh"], "mesh");
  if (j.contains("lenient")) {
    if (!j["lenient"].is_boolean()) throw InputError("\"lenient\" must be true or false");
    job.lenient = j["lenient"].get<bool>();
  }
  if (j.contains("config")) apply_overrides(job.config, j["config"]);
  apply_guidance(job.config, j, base);
  validate(job.config);
  job.spec = json{{"mesh", job.mesh.string()}, {"lenient", job.lenient},
                  {"config", json::parse(config_to_json(job.config))}}
                 .dump(1) +
             "\n";
}

void refuse_repeated_names(std::vector<BatchJob>& jobs) {
  std::map<std::string, std::size_t> first_line;
  for (BatchJob& job : jobs) {
    if (!job.error.empty()) continue;
    const auto [it, fresh] = first_line.emplace(job.name, job.line);
    if (!fresh)
      job.error = "line " + std::to_string(job.line) + ": name '" + job.name + "' is also line " +
                  std::to_string(it->second) + "'s; give each job its own \"name\"";
  }
}

}  // namespace

std::vector<BatchJob> read_batch_manifest(const fs::path& manifest, const StylizeConfig& defaults) {
  std::istringstream lines(read_text(manifest, "manifest"));
  const fs::path base = fs::absolute(manifest).parent_path();
  std::vector<BatchJob> jobs;
  std::size_t line_number = 0;
  for (std::string text; std::getline(lines, text);) {
    ++line_number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    BatchJob job;
    job.index = jobs.size();
    job.line = line_number;
    job.name = "job-" + std::to_string(job.index);
    job.config = defaults;
    try {
      parse_job(text, base, job);
    } catch (const Error& e) {
      job.error = "line " + std::to_string(line_number) + ": " + e.what();
    }
    jobs.push_back(std::move(job));
  }
  if (jobs.empty())
    throw InputError("manifest '" + manifest.string() + "' holds no job (one JSON object per line)");
  refuse_repeated_names(jobs);
  return jobs;
}

// ------------------------------------------------------------------ state

const char* batch_status_name(BatchStatus status) {
  switch (status) {
    case BatchStatus::kPending: return "pending";
    case BatchStatus::kInterrupted: return "interrupted";
    case BatchStatus::kRunning: return "running";
    case BatchStatus::kDone: return "done";
    case BatchStatus::kFailed: return "failed";
  }
  return "pending";
}

fs::path batch_run_dir(const fs::path& out, const BatchJob& job) { return out / "runs" / job.name; }

namespace {

BatchResult result_of(const BatchJob& job) {
  BatchResult r;
  r.index = job.index;
  r.line = job.line;
  r.name = job.name;
  return r;
}

BatchResult failed_result(const BatchJob& job, const std::string& error) {
  BatchResult r = result_of(job);
  r.status = BatchStatus::kFailed;
  r.error = error;
  return r;
}

json result_json(const BatchResult& r) {
  json j = {{"index", r.index}, {"line", r.line}, {"name", r.name}, {"status", batch_status_name(r.status)}};
  if (r.status == BatchStatus::kFailed) j["error"] = r.error;
  if (r.status == BatchStatus::kDone) {
    j["iterations"] = r.iterations;
    j["final_loss"] = r.final_loss;
    if (std::isfinite(r.score)) j["mes"] = r.score;
    j["vertices"] = r.vertices;
    j["faces"] = r.faces;
    j["resumed_from"] = r.resumed_from;
  }
  return j;
}

// Why the job's folder cannot be used ("" = it can): it holds another job's
// run (the manifest changed under it), or files batch did not write.
std::string foreign_folder_error(const BatchJob& job, const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec) || fs::is_empty(dir, ec)) return "";
  const std::string where = "line " + std::to_string(job.line) + ": run folder '" + dir.string() + "'";
  if (!fs::exists(dir / "job.json", ec)) return where + " holds files of no batch job; move it away or rename the job";
  if (read_text(dir / "job.json", "job file") != job.spec)
    return where + " holds another job's run (its job.json differs from this line); remove it or rename the job";
  return "";
}

// The stored result of the job's last finished or failed run, if any.
std::optional<BatchResult> stored_result(const BatchJob& job, const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "result.json", ec)) return std::nullopt;
  BatchResult r = result_of(job);
  try {
    const json j = json::parse(read_text(dir / "result.json", "result file"));
    const std::string status = j.at("status");
    if (status == "done") {
      r.status = BatchStatus::kDone;
      r.iterations = j.at("iterations");
      r.final_loss = j.at("final_loss");
      if (j.contains("mes")) r.score = j.at("mes");
      r.vertices = j.at("vertices");
      r.faces = j.at("faces");
      r.resumed_from = j.at("resumed_from");
    } else {
      r.status = BatchStatus::kFailed;
      r.error = j.at("error");
    }
  } catch (const json::exception& e) {  // written atomically, so only by hand
    return failed_result(job, "line " + std::to_string(job.line) + ": unreadable '" + (dir / "result.json").string() +
                           "' (" + e.what() + "); the next call reruns the job");
  }
  return r;
}

}  // namespace

namespace {

// The lock a process holds while it runs a job: runs/.<name>.lock (a job
// name never starts with '.', so no run folder is called so). A POSIX
// open-file-description lock, not flock: F_OFD_GETLK tests it without taking
// it, so a summary looking at a job never makes a starting run think the job
// busy.
fs::path job_lock_path(const fs::path& out, const BatchJob& job) { return out / "runs" / ("." + job.name + ".lock"); }

struct ::flock whole_file_lock(short type) {
  struct ::flock lock {};
  lock.l_type = type;
  lock.l_whence = SEEK_SET;
  return lock;  // l_start = l_len = 0: the whole file
}

// Holds the job's lock for its lifetime, if no other process does (held()).
class JobLock {
 public:
  explicit JobLock(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0) throw FileAccessError("cannot open lock file '" + path.string() + "': " + std::strerror(errno));
    struct ::flock lock = whole_file_lock(F_WRLCK);
    held_ = ::fcntl(fd_, F_OFD_SETLK, &lock) == 0;
    if (!held_ && errno != EAGAIN && errno != EACCES) {
      const int error = errno;
      ::close(fd_);
      throw FileAccessError("cannot lock '" + path.string() + "': " + std::strerror(error));
    }
  }
  ~JobLock() { ::close(fd_); }  // releases the lock
  JobLock(const JobLock&) = delete;
  JobLock& operator=(const JobLock&) = delete;
  bool held() const { return held_; }

 private:
  int fd_;
  bool held_ = false;
};

// Whether a process holds the job's lock now (a test: nothing is taken).
bool running_elsewhere(const fs::path& out, const BatchJob& job) {
  const int fd = ::open(job_lock_path(out, job).c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;  // never run
  struct ::flock lock = whole_file_lock(F_WRLCK);
  const bool locked = ::fcntl(fd, F_OFD_GETLK, &lock) == 0 && lock.l_type != F_UNLCK;
  ::close(fd);
  return locked;
}

BatchResult running_result(const BatchJob& job) {
  BatchResult r = result_of(job);
  r.status = BatchStatus::kRunning;
  r.skipped = true;
  return r;
}

// A failure no run can mend: the line's own error or a folder that is not
// the job's (nullopt = the job may run).
std::optional<BatchResult> unrunnable(const BatchJob& job, const fs::path& dir) {
  if (!job.error.empty()) return failed_result(job, job.error);
  try {
    if (const std::string error = foreign_folder_error(job, dir); !error.empty()) return failed_result(job, error);
  } catch (const Error& e) {
    return failed_result(job, "line " + std::to_string(job.line) + ": " + e.what());
  }
  return std::nullopt;
}

}  // namespace

namespace {

BatchResult state_in_folder(const BatchJob& job, const fs::path& out) {
  const fs::path dir = batch_run_dir(out, job);
  if (job.error.empty() && running_elsewhere(out, job)) return running_result(job);  // its folder is in flux
  if (auto refusal = unrunnable(job, dir)) return *refusal;
  if (auto stored = stored_result(job, dir)) return *stored;
  BatchResult r = result_of(job);
  std::error_code ec;
  if (fs::exists(dir / "checkpoint.pt", ec)) r.status = BatchStatus::kInterrupted;
  return r;
}

}  // namespace

BatchResult batch_job_state(const BatchJob& job, const fs::path& out) {
  BatchResult r = state_in_folder(job, out);
  // A runner that took the lock after the test above may have a half-made
  // folder (no job.json yet): that is its run, not a foreign folder.
  if (r.status != BatchStatus::kDone && job.error.empty() && running_elsewhere(out, job)) r = running_result(job);
  std::error_code ec;
  r.has_run_dir = fs::is_directory(batch_run_dir(out, job), ec);
  return r;
}

// -------------------------------------------------------------------- run

namespace {

std::unique_ptr<Session> open_job_session(const BatchJob& job, const fs::path& checkpoint, int64_t& resumed_from) {
  std::error_code ec;
  if (fs::exists(checkpoint, ec)) {
    // job.json matched, so the checkpoint was written for this very config.
    auto session = Session::resume(checkpoint, make_guidance(job.config));
    session->set_scorer(make_scorer(job.config));
    resumed_from = session->iteration();
    return session;
  }
  BuiltMesh input = load_mesh(job.mesh, LoadOptions{job.lenient});
  auto session = std::make_unique<Session>(std::move(input.mesh), job.config, make_guidance(job.config));
  session->set_scorer(make_scorer(job.config));
  return session;
}

void prepare_folder(const BatchJob& job, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "renders", ec);
  if (ec) throw FileAccessError("cannot create run folder '" + dir.string() + "': " + ec.message());
  if (!fs::exists(dir / "job.json", ec)) write_file_atomically(dir / "job.json", job.spec);
  remove_stale_temporaries(dir);  // a killed run's leftovers: the job's lock keeps other runs out
  remove_stale_temporaries(dir / "renders");
  fs::remove(dir / "result.json", ec);  // an earlier failure, retried now
}

BatchResult run_in_folder(const BatchJob& job, const fs::path& dir, const BatchRunOptions& options) {
  prepare_folder(job, dir);
  BatchResult r = result_of(job);
  std::unique_ptr<Session> session = open_job_session(job, dir / "checkpoint.pt", r.resumed_from);
  session->set_snapshot_fields(false);  // headless: no heatmap to show
  run_with_outputs(
      *session, job.config, dir, [&] { return options.stop && *options.stop; },
      [&](const IterationLog& log) {
        if (options.on_iteration) options.on_iteration(job, log);
      });
  if (session->iteration() < job.config.iterations) {
    r.status = BatchStatus::kInterrupted;
    return r;
  }
  write_outputs(*session, dir);
  const IterationHistory history = session->snapshot()->history;
  r.status = BatchStatus::kDone;
  r.iterations = session->iteration();
  if (!history.empty()) {
    r.final_loss = history.back().loss;
    for (const IterationLog& log : history) {
      if (std::isfinite(log.score)) r.score = log.score;  // the last scored one
    }
    r.vertices = history.back().vertices;
    r.faces = history.back().faces;
  }
  write_file_atomically(dir / "result.json", result_json(r).dump(1) + "\n");  // last: it marks the job done
  return r;
}

// The job's lock file, its folder created.
fs::path lock_of(const BatchJob& job, const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw FileAccessError("cannot create '" + (out / "runs").string() + "': " + ec.message());
  return job_lock_path(out, job);
}

}  // namespace

BatchResult run_batch_job(const BatchJob& job, const fs::path& out, const BatchRunOptions& options) {
  if (!job.error.empty()) return failed_result(job, job.error);
  std::optional<JobLock> lock;
  try {
    lock.emplace(lock_of(job, out));
  } catch (const Error& e) {
    return failed_result(job, "line " + std::to_string(job.line) + ": " + e.what());
  }
  if (!lock->held()) return running_result(job);  // e.g. a resubmitted array task while the first still runs
  const fs::path dir = batch_run_dir(out, job);
  if (auto refusal = unrunnable(job, dir)) return *refusal;
  if (auto stored = stored_result(job, dir); stored && stored->status == BatchStatus::kDone) {
    stored->skipped = true;
    return *stored;
  }  // a stored failure is retried
  try {
    return run_in_folder(job, dir, options);
  } catch (const std::exception& e) {
    // Out of memory is this job's failure, not the batch's: the next job may fit.
    const char* kind = dynamic_cast<const Error*>(&e) ? "" : is_allocation_failure(e) ? "out of memory: " : "internal error: ";
    BatchResult r = failed_result(job, "line " + std::to_string(job.line) + ": " + kind + first_line(e));
    try {
      write_file_atomically(dir / "result.json", result_json(r).dump(1) + "\n");
    } catch (const Error&) {
      // The folder takes no file (the disk is full): the caller still reports r.
    }
    return r;
  }
}

// ---------------------------------------------------------------- summary

namespace {

// An exclusive flock, held for the object's lifetime.
class FileLock {
 public:
  explicit FileLock(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0) throw FileAccessError("cannot open lock file '" + path.string() + "': " + std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        const int error = errno;
        ::close(fd_);
        throw FileAccessError("cannot lock '" + path.string() + "': " + std::strerror(error));
      }
    }
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

std::string run_path(const BatchResult& r, const char* file) { return "runs/" + r.name + "/" + file; }

json summary_json(const std::vector<BatchResult>& results, const fs::path& manifest) {
  json jobs = json::array();
  std::map<std::string, int> counts = {{"pending", 0}, {"running", 0}, {"interrupted", 0}, {"done", 0}, {"failed", 0}};
  for (const BatchResult& r : results) {
    json j = result_json(r);
    if (r.has_run_dir) j["run"] = "runs/" + r.name;
    if (r.status == BatchStatus::kDone) {
      j["render"] = run_path(r, "renders/final.png");
      j["mesh"] = run_path(r, "mesh.ply");
    }
    jobs.push_back(j);
    ++counts[batch_status_name(r.status)];
  }
  return {{"manifest", fs::absolute(manifest).lexically_normal().string()}, {"counts", counts}, {"jobs", jobs}};
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string html_row(const BatchResult& r) {
  const std::string status = batch_status_name(r.status);
  const std::string name = r.has_run_dir ? "<a href=\"" + html_escape("runs/" + r.name) + "/\">" +
                                               html_escape(r.name) + "</a>"
                                         : html_escape(r.name);
  std::string row = "<tr class=\"" + status + "\"><td>" + std::to_string(r.index) + "</td><td>" +
                    std::to_string(r.line) + "</td><td>" + name + "</td><td>" + status + "</td>";
  if (r.status == BatchStatus::kDone) {
    char loss[32], score[32] = "-";
    std::snprintf(loss, sizeof loss, "%.6g", r.final_loss);
    if (std::isfinite(r.score)) std::snprintf(score, sizeof score, "%.4f", r.score);
    const std::string render = html_escape(run_path(r, "renders/final.png"));
    row += "<td>" + std::string(loss) + "</td><td>" + std::string(score) + "</td><td>" + std::to_string(r.iterations) + "</td><td>" +
           std::to_string(r.vertices) + "</td><td><a href=\"" + render + "\"><img src=\"" + render +
           "\" alt=\"final render of " + html_escape(r.name) + "\"></a></td>";
  } else {
    const std::string note = r.status == BatchStatus::kRunning ? "running in another process" : r.error;
    row += "<td colspan=\"5\">" + html_escape(note) + "</td>";
  }
  return row + "</tr>\n";
}

std::string summary_html(const std::vector<BatchResult>& results, const fs::path& manifest) {
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>TextR3Mesh batch</title>\n"
      "<style>body{font-family:sans-serif}td,th{padding:4px 8px;border-bottom:1px solid #ccc;text-align:left}"
      "img{height:160px}.failed{color:#a00}</style></head><body>\n<h1>Batch " +
      html_escape(fs::absolute(manifest).lexically_normal().string()) +
      "</h1>\n<table>\n<tr><th>index</th><th>line</th><th>job</th><th>status</th><th>final loss</th><th>MES</th>"
      "<th>iterations</th><th>vertices</th><th>final render</th></tr>\n";
  for (const BatchResult& r : results) html += html_row(r);
  return html + "</table>\n</body></html>\n";
}

}  // namespace

std::vector<BatchResult> write_batch_summary(const std::vector<BatchJob>& jobs, const fs::path& manifest,
                                             const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw FileAccessError("cannot create --out '" + out.string() + "': " + ec.message());
  const FileLock lock(out / ".summary.lock");
  std::vector<BatchResult> results;
  for (const BatchJob& job : jobs) results.push_back(batch_job_state(job, out));
  write_file_atomically(out / "summary.json", summary_json(results, manifest).dump(1) + "\n");
  write_file_atomically(out / "summary.html", summary_html(results, manifest));
  return results;
}

}  // namespace r3m
