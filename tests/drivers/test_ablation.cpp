// The ablation's names, its option checks, an input-only run and its table.
#include <gtest/gtest.h>

#include "../common/shared_data.h"
#include "r3m/core/errors.h"
#include "r3m/drivers/ablation.h"
#include "r3m/mesh/io.h"

namespace r3m {
namespace {

using testing::kData;

TEST(AblationNames, RoundTripAndABadNameListsTheValidOnes) {
  for (const AblationProtocol p :
       {AblationProtocol::kEven, AblationProtocol::kUneven, AblationProtocol::kDetail, AblationProtocol::kLive}) {
    EXPECT_EQ(parse_protocol(protocol_name(p)), p);
  }
  for (const AblationVariant v : {AblationVariant::kInput, AblationVariant::kRemeshOff, AblationVariant::kRemeshOn,
                                  AblationVariant::kSubdivided, AblationVariant::kPaper}) {
    EXPECT_EQ(parse_variant(variant_name(v)), v);
  }
  try {
    parse_variant("uniform");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("subdiv"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_protocol("sideways"), ConfigError);
  EXPECT_TRUE(generates_meshes(AblationProtocol::kLive));
  EXPECT_FALSE(generates_meshes(AblationProtocol::kUneven));
}

TEST(Ablation, BadOptionsAreConfigErrors) {
  const Mesh mesh = load_mesh(kData + "/meshes/candle.obj").mesh;
  AblationOptions options;
  options.variants = {AblationVariant::kInput};
  options.seeds = 0;
  EXPECT_THROW(run_ablation("candle", mesh, options), ConfigError);
  options.seeds = 1;
  options.budgets = {0.5f};
  EXPECT_THROW(run_ablation("candle", mesh, options), ConfigError);
}

TEST(Ablation, TheInputRowIsTheDecimatedMeshMeasuredAgainstTheDetailedOne) {
  const Mesh mesh = load_mesh(kData + "/meshes/candle.obj").mesh;
  AblationOptions options;
  options.variants = {AblationVariant::kInput};
  options.coarse_vertices = 200;
  int progress = 0;
  const std::vector<AblationRow> rows =
      run_ablation("candle", mesh, options, [&progress](const AblationRow&) { ++progress; });
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(progress, 1);
  const AblationRow& row = rows[0];
  EXPECT_LE(row.vertices_start, 200u);
  EXPECT_GE(row.vertices_start, 190u);
  EXPECT_EQ(row.vertices_end, row.vertices_start);
  EXPECT_GT(row.metrics.chamfer, 0.0);  // coarser than the mesh it came from
  EXPECT_LT(row.metrics.normal_consistency, 1.0);
  EXPECT_GT(row.metrics.normal_consistency, 0.9);
  EXPECT_TRUE(row.per_seed.empty());
  EXPECT_EQ(row.detailed_share, -1);

  const std::string table = ablation_table(rows);
  EXPECT_EQ(table.rfind("| mesh | variant | budget | vertices |", 0), 0u) << table;
  const std::string cells = "| candle | input | - | " + std::to_string(row.vertices_start) + " -> " +
                            std::to_string(row.vertices_end) + " | ";
  EXPECT_NE(table.find(cells), std::string::npos) << table;
}

}  // namespace
}  // namespace r3m
