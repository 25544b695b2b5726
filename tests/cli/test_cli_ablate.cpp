// textr3mesh-cli ablate, run as a subprocess on a tiny budget.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "../common/temp_dir.h"
#include "cli_runner.h"
#include "r3m/stylize/config.h"

namespace r3m {
namespace {

using testing::run_cli;
using testing::TempDir;

const std::string kSuzanne = std::string(R3M_SHARED_DATA) + "/meshes/suzanne.obj";
const std::string kTiny =
    " --coarse 120 --iters 3 --samples 2000 --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16";

TEST(CliAblate, JsonRowsPerVariantWithTheirMeasurements) {
  TempDir dir;
  const std::string out = (dir / "rows.json").string();
  const auto r = run_cli("ablate '" + kSuzanne + "' --json --out '" + out + "'" + kTiny);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_EQ(rows.size(), 4u);
  const char* variants[] = {"input", "off", "on", "subdiv"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i]["mesh"], "suzanne");
    EXPECT_EQ(rows[i]["variant"], variants[i]);
    EXPECT_GT(rows[i]["chamfer"].get<double>(), 0.0);
    EXPECT_GT(rows[i]["normal_consistency"].get<double>(), 0.5);
    EXPECT_LE(rows[i]["normal_consistency"].get<double>(), 1.0);
  }
  EXPECT_LE(rows[0]["vertices_start"].get<int>(), 120);
  // The subdivided input has V + E vertices: about four times as many.
  EXPECT_GT(rows[3]["vertices_start"].get<int>(), 3 * rows[0]["vertices_start"].get<int>());
  std::ifstream written(out);
  std::stringstream text;
  text << written.rdbuf();
  EXPECT_EQ(text.str(), r.out);
}

// --seeds 2 runs seeds 1 and 2 (from --seed 1) and reports each and their
// mean: the runs are deterministic, so they equal two separate runs.
TEST(CliAblate, SeveralSeedsAreEachRunAndAveraged) {
  auto rows_of = [](const std::string& args) {
    const auto r = run_cli("ablate '" + kSuzanne + "' --variants on --json" + kTiny + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const nlohmann::json both = rows_of(" --seed 1 --seeds 2"), one = rows_of(" --seed 1"), two = rows_of(" --seed 2");
  ASSERT_EQ(both.size(), 1u);
  ASSERT_EQ(both[0]["per_seed"].size(), 2u);
  for (const char* metric : {"chamfer", "normal_consistency"}) {
    const double a = one[0][metric].get<double>(), b = two[0][metric].get<double>();
    EXPECT_NE(a, b) << metric << ": the seeds should give different runs";
    EXPECT_DOUBLE_EQ(both[0]["per_seed"][0][metric].get<double>(), a) << metric;
    EXPECT_DOUBLE_EQ(both[0]["per_seed"][1][metric].get<double>(), b) << metric;
    EXPECT_DOUBLE_EQ(both[0][metric].get<double>(), (a + b) / 2) << metric;
  }
  const auto table = run_cli("ablate '" + kSuzanne + "' --variants input on" + kTiny + " --seeds 2");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("| suzanne | on | "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find(") | 0."), std::string::npos) << "a range after the Chamfer mean: " << table.out;
  const auto bad = run_cli("ablate '" + kSuzanne + "' --seeds 0" + kTiny);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

TEST(CliAblate, MarkdownTableAndBadInputs) {
  auto r = run_cli("ablate '" + kSuzanne + "' --variants input" + kTiny);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| suzanne | input |"), std::string::npos) << r.out;
  for (const std::string& args : {"ablate '" + kSuzanne + "' --variants bogus" + kTiny,
                                 "ablate /nonexistent.obj" + kTiny,
                                 "ablate '" + kSuzanne + "' --coarse 2",
                                 "ablate '" + kSuzanne + "' --remesh-options-budget-factor 0.5" + kTiny,
                                 "ablate '" + kSuzanne + "' --input bogus" + kTiny,
                                 "ablate '" + kSuzanne + "' --input detail" + kTiny,
                                 "ablate --input uneven" + kTiny,
                                 "ablate '" + kSuzanne + "' --budgets 0.5" + kTiny,
                                 "ablate '" + kSuzanne + "' --preset papr" + kTiny}) {
    r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

// The generated protocols: the bumpy sphere needs no MESH, and the "on" rows
// (one per --budgets entry, the paper preset's) report the share of their
// added vertices on the detailed half.
TEST(CliAblate, DetailProtocolRowsCarryBudgetsAndTheShareOnTheDetail) {
  for (const char* input : {"detail", "live"}) {
    const auto r = run_cli(std::string("ablate --input ") + input + " --variants input on paper --budgets 2 --json" + kTiny);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json rows = nlohmann::json::parse(r.out);
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(rows[0]["mesh"], "bumpy-sphere");
    EXPECT_EQ(rows[0]["vertices_start"], 642);  // the level-3 icosphere
    EXPECT_EQ(rows[0]["detailed_share"], -1);
    EXPECT_EQ(rows[1]["variant"], "on");
    EXPECT_FLOAT_EQ(rows[1]["budget"].get<float>(), StylizeConfig{}.remesh_options.budget_factor);
    EXPECT_EQ(rows[2]["variant"], "paper");
    EXPECT_EQ(rows[3]["variant"], "on");
    EXPECT_EQ(rows[3]["budget"], 2);
    for (std::size_t i = 1; i < rows.size(); ++i) {
      EXPECT_GE(rows[i]["detailed_share"].get<double>(), 0.0) << input << " row " << i;
      EXPECT_LE(rows[i]["detailed_share"].get<double>(), 1.0) << input << " row " << i;
    }
  }
}

TEST(CliAblate, UnevenInputHasADenseAndACoarseHalf) {
  const auto r = run_cli("ablate '" + std::string(R3M_SHARED_DATA) + "/meshes/vase.obj' --input uneven --variants input subdiv --json" + kTiny);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_LE(rows[0]["vertices_start"].get<int>(), 700);
  EXPECT_GE(rows[0]["vertices_start"].get<int>(), 690);
  EXPECT_GT(rows[1]["vertices_start"].get<int>(), 3 * rows[0]["vertices_start"].get<int>());
}

// Its "on" rows say which share of the added vertices went to the coarse half.
TEST(CliAblate, UnevenRowsCarryTheShareOnTheCoarseHalf) {
  const auto r = run_cli("ablate '" + std::string(R3M_SHARED_DATA) +
                         "/meshes/vase.obj' --input uneven --variants subdiv on --json --iters 11 --samples 2000"
                         " --render-size 32 --n-views 2 --nsf-width 32 --nsf-fourier-features 16");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["detailed_share"], -1);  // the subdivision adds no vertex by remeshing
  EXPECT_GT(rows[1]["vertices_end"].get<int>(), rows[1]["vertices_start"].get<int>());  // the pass at iteration 10
  EXPECT_GT(rows[1]["detailed_share"].get<double>(), 0.0);
  EXPECT_LE(rows[1]["detailed_share"].get<double>(), 1.0);
}

}  // namespace
}  // namespace r3m
