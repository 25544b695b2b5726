// textr3mesh-cli stylize, run as a subprocess on tiny budgets.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "../common/temp_dir.h"
#include "cli_runner.h"

namespace r3m {
namespace {

using testing::run_cli;
using testing::TempDir;

const std::string kCube = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";
const std::string kSphere = std::string(R3M_SOURCE_DIR) + "/assets/meshes/icosphere3.obj";
const std::string kSmall =
    " --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16 --render-every 0 --checkpoint-every 0";

int count_lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// Offset of the middle of the largest record's data in a zip archive, from
// its central directory (libtorch writes sizes there and in data
// descriptors, not in the local headers); 0 when there is none.
size_t middle_of_largest_zip_record(const std::string& zip) {
  auto u16 = [&](size_t at) {
    return static_cast<size_t>(static_cast<unsigned char>(zip[at])) |
           static_cast<size_t>(static_cast<unsigned char>(zip[at + 1])) << 8;
  };
  auto u32 = [&](size_t at) { return u16(at) | u16(at + 2) << 16; };
  const size_t end = zip.rfind(std::string("PK\x05\x06", 4));
  if (end == std::string::npos || end + 22 > zip.size()) return 0;
  size_t best = 0, best_size = 0;
  for (size_t entry = u32(end + 16), n = 0; n < u16(end + 10) && entry + 46 <= zip.size(); ++n) {
    const size_t size = u32(entry + 20), local = u32(entry + 42);
    if (size > best_size && local + 30 <= zip.size())
      best = local + 30 + u16(local + 26) + u16(local + 28) + size / 2, best_size = size;
    entry += 46 + u16(entry + 28) + u16(entry + 30) + u16(entry + 32);
  }
  return best;
}

TEST(CliStylize, TargetRunWritesEveryOutputAndResumes) {
  TempDir dir;
  const std::string out = (dir / "run").string();
  auto r = run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 3 --out '" + out + "'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"mesh.obj", "mesh.ply", "mesh.glb", "base.obj", "base.ply", "config.json", "log.jsonl",
                           "checkpoint.pt", "renders/final.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / file)) << file;
  }
  EXPECT_EQ(count_lines(testing::slurp(dir / "run" / "log.jsonl")), 3);
  const auto config = nlohmann::json::parse(testing::slurp(dir / "run" / "config.json"));
  EXPECT_EQ(config["iterations"], 3);
  EXPECT_EQ(config["render_size"], 32);
  const std::string log = testing::slurp(dir / "run" / "log.jsonl");
  const auto line = nlohmann::json::parse(log.substr(0, log.find('\n')));
  for (const char* key : {"loss", "full", "local", "displ", "lambda", "lr", "vertices", "faces", "seconds"}) {
    EXPECT_TRUE(line.contains(key)) << key;
  }

  r = run_cli("stylize --resume '" + out + "' --iters 5 --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string resumed = testing::slurp(dir / "run" / "log.jsonl");
  EXPECT_EQ(count_lines(resumed), 6) << "history continues: 5 iterations and the budget change";
  EXPECT_NE(resumed.find(R"({"after_iteration":3,"event":"iterations","value":5})"), std::string::npos) << resumed;
}

TEST(CliStylize, TextureBakesATexturedFolderAlsoOnResume) {
  TempDir dir;
  const std::string out = (dir / "run").string();
  auto r = run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 2 --texture 256 --out '" + out +
                   "'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto textured = dir / "run" / "textured";
  for (const char* file : {"mesh.obj", "mesh.mtl", "mesh.png", "mesh.glb"})
    EXPECT_TRUE(std::filesystem::exists(textured / file)) << file;
  EXPECT_EQ(testing::slurp(textured / "mesh.glb").substr(0, 4), "glTF");
  EXPECT_NE(testing::slurp(textured / "mesh.obj").find("mtllib mesh.mtl"), std::string::npos);
  auto png_width = [&] {
    const std::string png = testing::slurp(textured / "mesh.png");
    EXPECT_GE(png.size(), 24u);
    std::uint32_t width = 0;
    for (int i = 16; i < 20 && png.size() >= 24; ++i) width = width << 8 | static_cast<std::uint8_t>(png[i]);
    return width;
  };
  EXPECT_EQ(png_width(), 256u);
  EXPECT_EQ(nlohmann::json::parse(testing::slurp(dir / "run" / "config.json"))["texture"], 256);

  r = run_cli("stylize --resume '" + out + "' --iters 3 --texture 512 --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(png_width(), 512u) << "--texture applies to a resumed run";
}

TEST(CliStylize, BadTextureSizesOrATexturedFileExit2BeforeAnyWork) {
  TempDir dir;
  const std::string base = "stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 1 --out '" +
                           (dir / "out").string() + "'" + kSmall;
  for (const char* size : {"1000", "16384", "8", "-256", "abc", "1024.5"}) {
    const auto r = run_cli(base + " --texture " + size);
    EXPECT_EQ(r.exit_code, 2) << size << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << size << ": " << r.err;
    EXPECT_NE(r.err.find("texture"), std::string::npos) << size << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << size;
  }
  std::filesystem::create_directories(dir / "out");
  dir.write("out/textured", "a file, not a folder");
  const auto r = run_cli(base + " --texture 64 --overwrite");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("textured"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "mesh.obj")) << "refused before the run";
}

TEST(CliStylize, BadUsageExits2WithOneLineAndWritesNothing) {
  TempDir dir;
  const std::string out = (dir / "out").string();
  const std::string cases[] = {
      "stylize --mesh '" + kCube + "' --out '" + out + "'",  // no guidance
      "stylize --mesh '" + kCube + "' --target '" + kCube + "' --out '" + out + "' --learning-rate -1",
      "stylize --mesh /nonexistent.obj --target '" + kCube + "' --out '" + out + "'",
      "stylize --mesh '" + kCube + "' --prompt hi --model /nonexistent.pt --out '" + out + "'",
      "stylize --resume '" + dir.path().string() + "' --out '" + out + "'",  // no checkpoint
  };
  for (const std::string& args : cases) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines(), 1) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
  }
  dir.write("occupied.txt", "keep");
  const auto r = run_cli("stylize --mesh '" + kCube + "' --target '" + kCube + "' --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
}

// Issue 18: values that used to be coerced or fail late; each is refused
// before any work, with one line and exit 2, and nothing is created.
TEST(CliStylize, CoercedValuesAndBadPathsExit2BeforeAnyWork) {
  TempDir dir;
  const std::string out = (dir / "out").string();
  // Small but not kSmall: the cases set some of its options themselves.
  const std::string small = " --iterations 2 --nsf-width 32 --nsf-fourier-features 16 --render-every 0";
  const std::string base = "stylize --mesh '" + kCube + "' --target '" + kCube + "' --out '" + out + "'" + small;
  dir.write("file.txt", "x");
  const std::pair<std::string, std::string> cases[] = {
      {base + " --seed -1", "seed must be an integer in [0, 18446744073709551615]"},
      {base + " --seed 18446744073709551616", "seed must be an integer"},
      {base + " --iters 2.5", "iterations must be an integer"},
      {base + " --n-views 1.5", "n_views must be an integer"},
      {base + " --render-size 64.9", "render_size must be an integer"},
      {base + " --remesh-options-collapse-rule bogus", "must be \"flat\" or \"literal\""},
      {base + " --radius 1e300", "radius must be in (0, 9]"},
      {base + " --radius 1e400", "radius must be a number a double can hold"},
      {base + " --center-elev-deg 400", "center_elev_deg must be in [-90, 90]"},
      {base + " --config '" + dir.path().string() + "'", "is not a regular file"},
      {"stylize --mesh '" + kCube + "' --target '" + kCube + "' --out /proc/r3m-no-such/run" + small,
       "is not writable"},
      {"stylize --mesh '" + kCube + "' --target '" + kCube + "' --out '" + (dir / "file.txt").string() + "/run'" +
           small,
       "is not a folder"},
      {"stylize --resume '" + out + "' --mesh '" + kCube + "' --out '" + out + "'", "--mesh is not used with --resume"},
  };
  for (const auto& [args, part] : cases) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
  }
}

// Temporary files anywhere under `folder` (renders/ included).
std::vector<std::string> temporaries_in(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) names.push_back(name);
  }
  return names;
}

// The resumed run's checkpoint write fails; the one before must survive.
void expect_failed_checkpoint_keeps_the_previous(const std::string& limit_prefix, const std::filesystem::path& run) {
  const std::string before = testing::slurp(run / "checkpoint.pt");
  const auto r = testing::run_command(limit_prefix + "'" + R3M_CLI + "' stylize --resume '" + run.string() +
                                      "' --iters 5 --out '" + run.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // The progress line of the last iteration, then the one error line.
  const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_EQ(last.rfind("textr3mesh-cli stylize: writing '", 0), 0u) << r.err;
  EXPECT_NE(last.find("checkpoint.pt' failed (disk full?)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("textr3mesh-cli"), r.err.rfind("textr3mesh-cli")) << "one error line: " << r.err;
  EXPECT_EQ(testing::slurp(run / "checkpoint.pt"), before) << "the previous checkpoint is intact";
  EXPECT_TRUE(temporaries_in(run).empty()) << "no temporary left";
}

// Starts the CLI with `args` (shell words) in the background; its pid.
pid_t spawn_cli(const std::string& args) {
  const std::string command = std::string("exec '") + R3M_CLI + "' " + args + " >/dev/null 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

bool wait_for_file(const std::filesystem::path& path, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!std::filesystem::exists(path)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Each log line without its wall time, which differs between runs.
std::vector<nlohmann::json> log_without_seconds(const std::filesystem::path& run) {
  std::vector<nlohmann::json> lines;
  std::istringstream log(testing::slurp(run / "log.jsonl"));
  for (std::string line; std::getline(log, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("seconds");
    lines.push_back(j);
  }
  return lines;
}

TEST(CliStylize, KilledRunLeavesCompleteFilesAndResumesToTheUninterruptedResult) {
  // Issue 13: kill -9 at any point; the folder then holds complete files only,
  // and --resume ends where the uninterrupted run ends, each iteration logged once.
  TempDir dir;
  const std::string run_args = " --mesh '" + kSphere + "' --target '" + kCube +
                               "' --iters 24 --checkpoint-every 2 --render-size 32 --n-views 2 --nsf-width 32"
                               " --nsf-fourier-features 16 --render-every 0";
  const auto reference = dir / "reference";
  ASSERT_EQ(run_cli("--threads 1 stylize" + run_args + " --out '" + reference.string() + "'").exit_code, 0);
  const auto expected = log_without_seconds(reference);
  ASSERT_EQ(expected.size(), 24u);
  for (const int delay_ms : {0, 15, 60}) {
    const auto run = dir / ("killed-" + std::to_string(delay_ms));
    const pid_t pid = spawn_cli("--threads 1 stylize" + run_args + " --out '" + run.string() + "'");
    ASSERT_GT(pid, 0);
    const bool checkpointed = wait_for_file(run / "checkpoint.pt", std::chrono::seconds(120));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    ASSERT_TRUE(checkpointed) << delay_ms;
    EXPECT_FALSE(std::filesystem::exists(run / "log.jsonl")) << "killed before the end, " << delay_ms << " ms";
    EXPECT_TRUE(temporaries_in(run).empty()) << "killed after " << delay_ms << " ms";

    const auto r = run_cli("--threads 1 stylize --resume '" + run.string() + "' --out '" + run.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(log_without_seconds(run), expected) << "killed after " << delay_ms << " ms";
    EXPECT_EQ(testing::slurp(run / "mesh.obj"), testing::slurp(reference / "mesh.obj")) << delay_ms;
  }
}

TEST(CliStylize, CorruptCheckpointExits2WithOneLine) {
  // Issue 18: 8 overwritten bytes used to resume as if nothing happened.
  TempDir dir;
  const auto run = dir / "run";
  ASSERT_EQ(run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 3 --out '" + run.string() + "'" +
                    kSmall)
                .exit_code,
            0);
  std::string bytes = testing::slurp(run / "checkpoint.pt");
  // Into the largest record's data: a fixed offset such as the file's middle
  // can land in a local header's alignment padding, which no CRC covers
  // (and record order varies between runs).
  const size_t at = middle_of_largest_zip_record(bytes);
  ASSERT_GT(at, 0u);
  for (size_t i = 0; i < 8; ++i) bytes[at + i] = '\x5a';
  std::ofstream(run / "checkpoint.pt", std::ios::binary) << bytes;
  const auto r = run_cli("stylize --resume '" + run.string() + "' --iters 5 --out '" + run.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("checkpoint"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(testing::slurp(run / "log.jsonl")), 3) << "nothing ran";
}

TEST(CliStylize, FileSizeLimitDuringACheckpointExits2AndKeepsThePrevious) {
  TempDir dir;
  const auto run = dir / "run";
  ASSERT_EQ(run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 3 --out '" + run.string() + "'" +
                    kSmall)
                .exit_code,
            0);
  // write() fails with EFBIG past 4 KiB, as it fails with ENOSPC on a full disk.
  expect_failed_checkpoint_keeps_the_previous("trap '' XFSZ; ulimit -f 4; ", run);
}

TEST(CliStylize, FullDiskDuringACheckpointExits2AndKeepsThePrevious) {
  // A real ENOSPC on a small tmpfs; needs mount rights (root), skipped without.
  TempDir dir;
  const auto mnt = dir / "mnt";
  std::filesystem::create_directory(mnt);
  if (std::system(("mount -t tmpfs -o size=4m tmpfs '" + mnt.string() + "' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here";
  const auto run = mnt / "run";
  const auto first = run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 3 --out '" +
                             run.string() + "'" + kSmall);
  EXPECT_EQ(first.exit_code, 0) << first.err;
  // Fill the file system to the last block.
  std::system(("dd if=/dev/zero of='" + (mnt / "filler").string() + "' bs=4k 2>/dev/null").c_str());
  if (first.exit_code == 0) expect_failed_checkpoint_keeps_the_previous("", run);
  std::system(("umount '" + mnt.string() + "'").c_str());
}

}  // namespace
}  // namespace r3m
