// textr3mesh-cli stylize, run as a subprocess on tiny budgets.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>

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

TEST(CliStylize, TargetRunWritesEveryOutputAndResumes) {
  TempDir dir;
  const std::string out = (dir / "run").string();
  auto r = run_cli("stylize --mesh '" + kSphere + "' --target '" + kCube + "' --iters 3 --out '" + out + "'" + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"mesh.obj", "mesh.ply", "base.obj", "base.ply", "config.json", "log.jsonl",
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
  EXPECT_EQ(count_lines(testing::slurp(dir / "run" / "log.jsonl")), 5) << "history continues";
}

TEST(CliStylize, BadUsageExits2WithOneLineAndWritesNothing) {
  TempDir dir;
  const std::string out = (dir / "out").string();
  const std::string cases[] = {
      "stylize --mesh '" + kCube + "' --out '" + out + "'",                                  // no guidance
      "stylize --mesh '" + kCube + "' --target '" + kCube + "' --out '" + out + "' --learning-rate -1",
      "stylize --mesh /nonexistent.obj --target '" + kCube + "' --out '" + out + "'",
      "stylize --mesh '" + kCube + "' --prompt hi --model /nonexistent.pt --out '" + out + "'",
      "stylize --resume '" + dir.path().string() + "' --out '" + out + "'",                    // no checkpoint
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

}  // namespace
}  // namespace r3m
