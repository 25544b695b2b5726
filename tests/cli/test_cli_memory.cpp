// Runs under an address-space limit (ulimit -v, i.e. setrlimit(RLIMIT_AS) in
// the child), as on a machine with less memory: each exits 0 (the remesh
// budget capped to what fits) or 2 with one line about memory, never a signal.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "cli_runner.h"

namespace r3m::memory_tests {
namespace {

namespace fs = std::filesystem;
using testing::run_command;
using testing::slurp;
using testing::TempDir;

const std::string kHorse = std::string(R3M_SHARED_DATA) + "/meshes/horse.obj";
const std::string kAssets = std::string(R3M_SOURCE_DIR) + "/assets/meshes/";
// The first pass at iteration 10 to the whole budget (3.95 x 21,867 vertices
// = 84,377 at the 1:4 cap), the growth of issue 37's trial.
const std::string kWholeBudget =
    " --remesh-options-budget-factor 3.95 --remesh-options-growth-per-pass 4 --remesh-options-red-green true"
    " --remesh-options-activity-exponent 0 --remesh-options-persistence-min 0";

testing::CliResult under_limit(double gib, const std::string& args) {
  const long kib = static_cast<long>(gib * 1024 * 1024);
  return run_command("ulimit -v " + std::to_string(kib) + " && exec '" + std::string(R3M_CLI) + "' " + args);
}

int lines_other_than_progress(const std::string& err) {
  int n = 0;
  std::size_t start = 0;
  for (std::size_t end; (end = err.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = err.substr(start, end - start);
    if (line.rfind("iteration ", 0) != 0 && line.rfind("precision ", 0) != 0) ++n;
  }
  return n;
}

TEST(CliMemory, HorseToItsWholeBudgetFitsOrSaysSoInOneLine) {
  int capped = 0, refused = 0;
  for (const double gib : {1.5, 2.0, 2.5, 3.0}) {
    TempDir dir;
    const auto r = under_limit(gib, "stylize --mesh '" + kHorse + "' --target '" + kHorse + "' --out '" +
                                        (dir / "run").string() + "' --iterations 12" + kWholeBudget);
    SCOPED_TRACE(std::to_string(gib) + " GiB: " + r.err);
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << "a signal or an internal error: " << r.exit_code;
    if (r.exit_code == 2) {
      ++refused;
      EXPECT_EQ(lines_other_than_progress(r.err), 1);
      EXPECT_TRUE(r.err.find("does not fit in memory") != std::string::npos ||
                  r.err.find("out of memory") != std::string::npos);
      EXPECT_EQ(r.err.find("internal error"), std::string::npos);
      continue;
    }
    const std::string log = slurp(dir / "run" / "log.jsonl");
    if (log.find("remesh budget capped at") != std::string::npos) {
      ++capped;
      EXPECT_NE(r.err.find("remesh budget capped at"), std::string::npos) << "the CLI says it too";
    }
  }
  EXPECT_GE(refused, 1) << "1.5 GiB holds libtorch and the horse's first iteration only with a refusal";
  EXPECT_GE(capped, 1) << "some limit between fits the input but not the whole budget";
}

TEST(CliMemory, ABatchJobThatCannotFitFailsAndTheNextRuns) {
  TempDir dir;
  const std::string small = " --render-size 32 --n-views 2 --nsf-width 32 --render-every 0 --checkpoint-every 0";
  const std::string manifest =
      dir.write("jobs.jsonl",
                R"({"name": "huge", "mesh": ")" + kHorse + R"(", "target": ")" + kHorse +
                    R"(", "config": {"iterations": 2, "n_views": 16, "render_size": 512, "nsf": {"width": 256}}})"
                    "\n" R"({"name": "small", "mesh": ")" + kAssets + R"(icosphere3.obj", "target": ")" + kAssets +
                    R"(cube.obj", "config": {"iterations": 2}})" "\n")
          .string();
  const auto r = under_limit(2.0, "--threads 1 batch '" + manifest + "' --out '" + (dir / "out").string() + "'" + small);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.exit_code << ": " << r.err;
  const auto summary = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  ASSERT_EQ(summary["jobs"].size(), 2u) << summary.dump(1);
  EXPECT_EQ(summary["jobs"][0]["status"], "failed") << summary.dump(1);
  EXPECT_NE(summary["jobs"][0]["error"].get<std::string>().find("does not fit in memory"), std::string::npos)
      << summary.dump(1);
  EXPECT_EQ(summary["jobs"][1]["status"], "done") << summary.dump(1);
}

}  // namespace
}  // namespace r3m::memory_tests
