// textr3mesh-cli batch, run as a subprocess on tiny target-guided jobs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

#include "../common/temp_dir.h"
#include "cli_runner.h"

// Its own namespace: the unity build puts the other CLI tests' helpers (kMeshes,
// wait_for_file, ...) in the same file.
namespace r3m::batch_tests {
namespace {

namespace fs = std::filesystem;
using testing::run_command;
using testing::slurp;
using testing::TempDir;

const std::string kMeshes = std::string(R3M_SOURCE_DIR) + "/assets/meshes/";
// Every job: tiny renders and style field, no intermediate renders; one thread
// (a run is deterministic at a fixed thread count).
const std::string kSmall =
    " --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16 --render-every 0 --checkpoint-every 0";

// The CLI outside any Slurm job: SLURM_ARRAY_TASK_ID would pick one job.
testing::CliResult batch(const std::string& args, const std::string& env = "-u SLURM_ARRAY_TASK_ID") {
  return run_command("env " + env + " '" + std::string(R3M_CLI) + "' --threads 1 batch " + args);
}

// Three target-guided jobs: the second reads a mesh beside the manifest (a
// relative path), the third has no name (job-2).
std::string three_jobs(const TempDir& dir) {
  fs::copy_file(kMeshes + "cube.obj", dir / "cube.obj", fs::copy_options::overwrite_existing);
  return R"({"name": "sphere-to-cube", "mesh": ")" + kMeshes + R"(icosphere3.obj", "target": ")" + kMeshes +
         R"(cube.obj", "config": {"iterations": 3, "seed": 1}})" "\n" +
         R"({"name": "cube-to-cylinder", "mesh": "cube.obj", "target": ")" + kMeshes +
         R"(cylinder.obj", "config": {"iterations": 2, "nsf": {"width": 16}}})" "\n" +
         R"({"mesh": ")" + kMeshes + R"(icosphere3.obj", "target": ")" + kMeshes +
         R"(cylinder.obj", "config": {"iterations": 2, "seed": 7}})" "\n";
}

const char* const kNames[] = {"sphere-to-cube", "cube-to-cylinder", "job-2"};

nlohmann::json summary_of(const fs::path& out) { return nlohmann::json::parse(slurp(out / "summary.json")); }

int occurrences(const std::string& text, const std::string& part) {
  int n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(CliBatch, WholeAndPerIndexRunsGiveTheSameOutputsAndRerunsSkip) {
  TempDir dir;
  const std::string manifest = dir.write("jobs.jsonl", three_jobs(dir)).string();
  const fs::path whole = dir / "whole", split = dir / "split";
  auto r = batch("'" + manifest + "' --out '" + whole.string() + "'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 done, 0 failed"), std::string::npos) << r.out;
  // As a Slurm array would: one process per job, the middle one chosen by the environment.
  for (const std::string& choice : {std::string("--index 0"), std::string(""), std::string("--index 2")}) {
    r = batch("'" + manifest + "' --out '" + split.string() + "' " + choice + kSmall,
              choice.empty() ? "SLURM_ARRAY_TASK_ID=1" : "-u SLURM_ARRAY_TASK_ID");
    ASSERT_EQ(r.exit_code, 0) << choice << ": " << r.err;
    EXPECT_EQ(occurrences(r.err, ": done, "), 1) << "one job per call: " << r.err;
  }
  EXPECT_NE(r.out.find("3 done, 0 failed"), std::string::npos) << "the last call summarizes all: " << r.out;
  for (const char* name : kNames) {
    for (const char* file : {"mesh.obj", "mesh.ply", "base.obj", "base.ply", "renders/final.png"}) {
      const auto a = whole / "runs" / name / file, b = split / "runs" / name / file;
      ASSERT_TRUE(fs::exists(a)) << a;
      EXPECT_EQ(slurp(a), slurp(b)) << "byte-equal: " << name << "/" << file;
    }
  }
  const auto summary = summary_of(whole);
  EXPECT_EQ(summary["jobs"], summary_of(split)["jobs"]);
  ASSERT_EQ(summary["jobs"].size(), 3u);
  EXPECT_EQ(summary["jobs"][1]["iterations"], 2);
  EXPECT_EQ(summary["jobs"][2]["name"], "job-2");
  const std::string html = slurp(whole / "summary.html");
  for (const char* name : kNames)
    EXPECT_NE(html.find(std::string("<img src=\"runs/") + name + "/renders/final.png\""), std::string::npos) << html;

  // A rerun skips every job: nothing is rewritten.
  const auto mesh = whole / "runs" / "sphere-to-cube" / "mesh.obj";
  const auto checkpoint = whole / "runs" / "job-2" / "checkpoint.pt";
  const auto mesh_time = fs::last_write_time(mesh), checkpoint_time = fs::last_write_time(checkpoint);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a rewrite would get a later time stamp
  r = batch("'" + manifest + "' --out '" + whole.string() + "'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(occurrences(r.err, "done before, skipped"), 3) << r.err;
  EXPECT_EQ(fs::last_write_time(mesh), mesh_time);
  EXPECT_EQ(fs::last_write_time(checkpoint), checkpoint_time);
  EXPECT_EQ(summary_of(whole)["jobs"], summary["jobs"]);
}

// Starts the CLI in the background (outside Slurm); its pid.
pid_t spawn_batch(const std::string& args) {
  const std::string command =
      std::string("exec env -u SLURM_ARRAY_TASK_ID '") + R3M_CLI + "' --threads 1 batch " + args + " >/dev/null 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

bool wait_for_file(const fs::path& path, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!fs::exists(path)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Runs a 24-iteration job to its end, and again stopped by `signal` after its
// first checkpoint, then resumed: the resumed run must end byte-equal to the
// uninterrupted one. SIGKILL leaves the last periodic checkpoint; SIGTERM
// (Slurm's time limit, scancel) makes the call checkpoint, summarize and exit 130.
void stop_then_resume(int signal) {
  TempDir dir;
  const std::string manifest =
      dir.write("jobs.jsonl", R"({"name": "long", "mesh": ")" + kMeshes + R"(icosphere3.obj", "target": ")" +
                                  kMeshes + R"(cube.obj", "config": {"iterations": 24, "checkpoint_every": 2}})" "\n")
          .string();
  const std::string small = " --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16 --render-every 0";
  const fs::path reference = dir / "reference", stopped = dir / "stopped";
  ASSERT_EQ(batch("'" + manifest + "' --out '" + reference.string() + "'" + small).exit_code, 0);

  const pid_t pid = spawn_batch("'" + manifest + "' --out '" + stopped.string() + "'" + small);
  ASSERT_GT(pid, 0);
  const fs::path run = stopped / "runs" / "long";
  const bool checkpointed = wait_for_file(run / "checkpoint.pt", std::chrono::seconds(120));
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(checkpointed);
  ASSERT_FALSE(fs::exists(run / "result.json")) << "stopped before the end";
  EXPECT_FALSE(fs::exists(run / "mesh.obj"));
  if (signal == SIGTERM) {
    ASSERT_TRUE(WIFEXITED(status)) << "SIGTERM is handled, not fatal";
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_EQ(summary_of(stopped)["jobs"][0]["status"], "interrupted") << "the stopped call wrote the summary";
  }

  auto r = batch("'" + manifest + "' --out '" + stopped.string() + "' --summary-only" + small);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary_of(stopped)["jobs"][0]["status"], "interrupted");
  EXPECT_FALSE(fs::exists(run / "mesh.obj")) << "--summary-only runs nothing";

  r = batch("'" + manifest + "' --out '" + stopped.string() + "'" + small);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(resumed from iteration "), std::string::npos) << r.err;
  EXPECT_EQ(slurp(run / "mesh.obj"), slurp(reference / "runs" / "long" / "mesh.obj"));
  EXPECT_EQ(summary_of(stopped)["jobs"][0]["final_loss"], summary_of(reference)["jobs"][0]["final_loss"]);
}

TEST(CliBatch, KilledJobResumesFromItsCheckpointToTheUninterruptedResult) { stop_then_resume(SIGKILL); }

TEST(CliBatch, TerminatedJobCheckpointsExits130AndResumesToTheUninterruptedResult) { stop_then_resume(SIGTERM); }

TEST(CliBatch, AJobAnotherProcessRunsIsLeftToItAndShownRunning) {
  TempDir dir;
  const std::string rest = R"(icosphere3.obj", "target": ")" + kMeshes + R"(cube.obj", "config": {"iterations": 2}})";
  const std::string manifest = dir.write("jobs.jsonl", R"({"name": "held", "mesh": ")" + kMeshes + rest + "\n" +
                                                           R"({"name": "free", "mesh": ")" + kMeshes + rest + "\n")
                                   .string();
  const fs::path out = dir / "out";
  fs::create_directories(out / "runs");
  // What a process running job "held" holds (docs/batch.md): an OFD write lock on runs/.held.lock.
  const int fd = open((out / "runs" / ".held.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  struct ::flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  ASSERT_EQ(fcntl(fd, F_OFD_SETLK, &lock), 0);

  auto r = batch("'" + manifest + "' --out '" + out.string() + "'" + kSmall);
  EXPECT_EQ(r.exit_code, 0) << "leaving a job to its runner is no failure: " << r.err;
  EXPECT_NE(r.err.find("'held' (line 1): another process runs it now"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "runs" / "held")) << "its folder is the runner's";
  EXPECT_TRUE(fs::exists(out / "runs" / "free" / "result.json"));
  EXPECT_NE(r.out.find("1 done, 0 failed, 0 interrupted, 1 running, 0 pending"), std::string::npos) << r.out;
  EXPECT_EQ(summary_of(out)["jobs"][0]["status"], "running");
  EXPECT_NE(slurp(out / "summary.html").find("running in another process"), std::string::npos);

  close(fd);  // the runner ended (without a result): the next call runs the job
  r = batch("'" + manifest + "' --out '" + out.string() + "'" + kSmall);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary_of(out)["jobs"][0]["status"], "done");
  EXPECT_NE(r.err.find("'free' (line 2): done before, skipped"), std::string::npos) << r.err;
}

// With a score model a prompt job's summary carries its MES; a target job,
// which has no text to score against, fails with that reason.
TEST(CliBatch, AScoreModelPutsEachPromptJobsMesInTheSummary) {
  TempDir dir;
  const std::string clip = std::string(R3M_SHARED_DATA) + "/clip/";
  const std::string model = clip + "tiny-clip.pt", vocab = clip + "bpe_simple_vocab_16e6.txt.gz";
  const std::string manifest =
      dir.write("jobs.jsonl", R"({"name": "candle", "mesh": ")" + kMeshes + R"(icosphere3.obj", "prompt": "a candle", )" +
                                  R"("model": ")" + model + R"(", "vocab": ")" + vocab +
                                  R"(", "config": {"iterations": 2}})" "\n" +
                                  R"({"name": "cube", "mesh": ")" + kMeshes + R"(icosphere3.obj", "target": ")" +
                                  kMeshes + R"(cube.obj", "config": {"iterations": 2}})" "\n")
          .string();
  const fs::path out = dir / "out";
  const auto r = batch("'" + manifest + "' --out '" + out.string() + "' --score-model '" + model + "'" + kSmall);
  EXPECT_EQ(r.exit_code, 2) << "the target job fails: " << r.err;
  const auto jobs = summary_of(out)["jobs"];
  ASSERT_EQ(jobs.size(), 2u);
  ASSERT_EQ(jobs[0]["status"], "done") << jobs[0];
  ASSERT_TRUE(jobs[0].contains("mes")) << jobs[0];
  const std::string log = slurp(out / "runs" / "candle" / "log.jsonl");
  const auto last = nlohmann::json::parse(log.substr(log.rfind('\n', log.size() - 2) + 1));
  EXPECT_EQ(jobs[0]["mes"].get<double>(), last["mes"].get<double>()) << "the last iteration's score";
  EXPECT_EQ(jobs[1]["status"], "failed");
  EXPECT_NE(jobs[1]["error"].get<std::string>().find("no text prompt"), std::string::npos) << jobs[1];
  char cell[32];
  std::snprintf(cell, sizeof cell, "<td>%.4f</td>", jobs[0]["mes"].get<double>());
  EXPECT_NE(slurp(out / "summary.html").find(cell), std::string::npos);
}

TEST(CliBatch, BadLinesFailOnlyTheirOwnJobWithTheirLineNumbers) {
  TempDir dir;
  const std::string target = R"(, "target": ")" + kMeshes + R"(cube.obj", "config": {"iterations": 2}})";
  const std::string manifest = dir.write("jobs.jsonl", "{\"name\": \"good\", \"mesh\": \"" + kMeshes +
                                                           "icosphere3.obj\"" + target + "\n\n" +  // blank: no job
                                                           "this is not json\n" +
                                                           R"({"mesh": "missing.obj")" + target + "\n" +
                                                           R"({"mesh": "x.obj", "promt": "typo"})" "\n")
                                   .string();
  const fs::path out = dir / "out";
  const auto r = batch("'" + manifest + "' --out '" + out.string() + "'" + kSmall);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(fs::exists(out / "runs" / "good" / "mesh.obj")) << "the good job ran";
  const auto jobs = summary_of(out)["jobs"];
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[0]["status"], "done");
  const std::pair<int, std::string> expected[] = {
      {3, "line 3: not a JSON object"},
      {4, "line 4: mesh 'missing.obj' not found"},
      {5, "line 5: unknown key \"promt\""},
  };
  for (int i = 0; i < 3; ++i) {
    const auto& job = jobs[i + 1];
    EXPECT_EQ(job["status"], "failed") << job;
    EXPECT_EQ(job["line"], expected[i].first) << job;
    EXPECT_EQ(job["error"].get<std::string>().rfind(expected[i].second, 0), 0u) << job;
    EXPECT_NE(r.err.find("failed: " + expected[i].second), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "runs" / job["name"].get<std::string>())) << "no folder for a bad line";
    EXPECT_FALSE(job.contains("run")) << "no link to a folder that is not there: " << job;
  }
  EXPECT_EQ(jobs[0]["run"], "runs/good");
  const std::string html = slurp(out / "summary.html");
  EXPECT_NE(html.find("line 4: mesh &#39;missing.obj&#39;"), std::string::npos) << html;
  EXPECT_NE(html.find("<a href=\"runs/good/\">good</a>"), std::string::npos) << html;
  EXPECT_EQ(html.find("<a href=\"runs/job-"), std::string::npos) << "bad lines have no folder to link: " << html;

  // A changed line does not reuse the run folder made for the old one.
  std::string changed = slurp(manifest);
  changed.replace(changed.find("\"iterations\": 2"), 15, "\"iterations\": 3");
  dir.write("jobs.jsonl", changed);
  const auto again = batch("'" + manifest + "' --out '" + out.string() + "' --index 0" + kSmall);
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("holds another job's run"), std::string::npos) << again.err;
}

TEST(CliBatch, BadUsageExits2WithOneLineBeforeAnyWork) {
  TempDir dir;
  const std::string manifest = dir.write("jobs.jsonl", three_jobs(dir)).string();
  dir.write("empty.jsonl", "\n  \n");
  const std::string out = (dir / "out").string();
  const std::pair<std::string, std::string> cases[] = {
      {"'" + (dir / "none.jsonl").string() + "' --out '" + out + "'", "manifest '"},
      {"'" + (dir / "empty.jsonl").string() + "' --out '" + out + "'", "holds no job"},
      {"'" + manifest + "' --out /proc/r3m-no-such/out", "is not writable"},
      {"'" + manifest + "' --out '" + out + "' --index 3", "--index 3 is out of range"},
      {"'" + manifest + "' --out '" + out + "' --learning-rate -1", "learning_rate must be in (0, 1]"},
  };
  for (const auto& [args, part] : cases) {
    const auto r = batch(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  for (const char* task : {"SLURM_ARRAY_TASK_ID=7", "SLURM_ARRAY_TASK_ID=x1"}) {
    const auto r = batch("'" + manifest + "' --out '" + out + "'", task);
    EXPECT_EQ(r.exit_code, 2) << task << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << task << ": " << r.err;
    EXPECT_NE(r.err.find("SLURM_ARRAY_TASK_ID"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << task;
  }
}

}  // namespace
}  // namespace r3m::batch_tests
