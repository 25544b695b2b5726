// textr3mesh-cli evaluate: X-Mesh's MES from the command line.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <vector>

#include "../common/shared_data.h"
#include "cli_runner.h"
#include "r3m/clip/clip.h"
#include "r3m/eval/mes.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"

namespace r3m::testing {
namespace {

const std::string kModel = kData + "/clip/tiny-clip.pt", kVocab = kData + "/clip/bpe_simple_vocab_16e6.txt.gz";
const std::string kCandle = kData + "/meshes/candle.obj";

std::string evaluate_args(const std::string& mesh, const std::string& prompt) {
  return "evaluate '" + mesh + "' --prompt '" + prompt + "' --model '" + kModel + "' --vocab '" + kVocab + "'";
}

TEST(CliEvaluate, JsonScoreIsTheEnginesAndTheViewsAreWritten) {
  TempDir dir;
  const CliResult r = run_cli(evaluate_args(kCandle, "a candle") + " --json --renders '" + (dir / "views").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const MeshTensors candle = to_tensors(load_mesh(kCandle).mesh);
  const MesScore direct =
      mesh_evaluation_score(candle.vertices, candle.faces, at::Tensor(), clip::Clip::load(kModel, kVocab), "a candle");
  // Another process may split the matmuls over other threads: ~1e-5 apart.
  EXPECT_NEAR(j["mes"].get<double>(), direct.mean, 1e-4);
  ASSERT_EQ(j["views"].size(), 24u);
  EXPECT_EQ(j["views"][9]["elev_deg"].get<double>(), 0.0);
  EXPECT_EQ(j["views"][9]["azim_deg"].get<double>(), 45.0);
  EXPECT_NEAR(j["views"][9]["score"].get<double>(), direct.per_view[9], 1e-4);
  for (int i = 1; i <= 24; ++i) EXPECT_TRUE(std::filesystem::exists(dir.path() / "views" / (std::to_string(i) + ".png")));
  const CliResult text = run_cli(evaluate_args(kCandle, "a candle"));
  EXPECT_EQ(text.out.rfind("MES ", 0), 0u) << text.out;
}

TEST(CliEvaluate, BadInputIsOneLineAndExit2) {
  for (const std::string& args :
       {evaluate_args(kCandle, ""), evaluate_args("/no/such.obj", "a candle"),
        "evaluate '" + kCandle + "' --prompt x --model /no/such.pt --vocab '" + kVocab + "'",
        "evaluate '" + kCandle + "' --prompt x"}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines(), 1) << args << "\n" << r.err;
  }
}

// stylize --score-model: the run's MES on stderr and in log.jsonl, with the
// guidance's own model (here the same tiny CLIP, in a real run any other).
TEST(CliEvaluate, StylizeWithAScoreModelLogsTheMesEveryRenderEvery) {
  TempDir dir;
  const std::string sphere = std::string(R3M_SOURCE_DIR) + "/assets/meshes/icosphere3.obj";
  const CliResult r = run_cli("stylize --mesh '" + sphere + "' --prompt 'a candle' --model '" + kModel + "' --vocab '" +
                              kVocab + "' --score-model '" + kModel + "' --iters 3 --render-every 2 --out '" +
                              (dir / "run").string() +
                              "' --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("MES "), std::string::npos) << r.err;
  std::ifstream log(dir / "run" / "log.jsonl");
  std::vector<int64_t> scored;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("mes")) scored.push_back(j["iteration"].get<int64_t>());
  }
  EXPECT_EQ(scored, (std::vector<int64_t>{2, 3}));
  const CliResult bad = run_cli("stylize --mesh '" + sphere + "' --target '" + sphere + "' --score-model '" + kModel +
                                "' --iters 1 --out '" + (dir / "bad").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err_lines(), 1) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad")) << "refused before any work";
}

}  // namespace
}  // namespace r3m::testing
