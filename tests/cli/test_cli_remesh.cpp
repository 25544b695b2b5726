// textr3mesh-cli remesh, run as a subprocess on a cube.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../common/temp_dir.h"
#include "cli_runner.h"

namespace r3m {
namespace {

using testing::run_cli;
using testing::TempDir;

const std::string kUnitCube = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";  // +-0.5

// How many of the written vertices lie on a cube edge (two coordinates at
// +-0.5), on a face only (one) and at a corner (three).
std::array<int, 4> cube_vertices_by_faces_touched(const std::string& obj) {
  std::array<int, 4> count{};
  std::istringstream in(obj);
  std::string tag;
  for (std::string line; std::getline(in, line);) {
    std::istringstream row(line);
    double p[3];
    if (!(row >> tag) || tag != "v" || !(row >> p[0] >> p[1] >> p[2])) continue;
    int touched = 0;
    for (double c : p) touched += std::abs(std::abs(c) - 0.5) < 1e-4;
    ++count[touched];
  }
  return count;
}

// Passes carry the input's creases over their splits, as a run does: the
// cube's twelve edges are split before any face diagonal. Re-finding
// creases on each pass's mesh would also call bent edges next to split
// (coplanar) halves creases.
TEST(CliRemesh, ACubeSplitsItsTwelveEdgesBeforeItsFaces) {
  TempDir dir;
  const std::string cube = kUnitCube;
  const auto out = dir / "out.obj";
  // 25 % per pass, so that the order shows (the default fills the budget at once).
  const auto r = run_cli("remesh '" + cube + "' --passes 4 --growth 0.25 --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::array<int, 4> where = cube_vertices_by_faces_touched(testing::slurp(out));
  EXPECT_EQ(where[3], 8);   // the corners
  EXPECT_EQ(where[2], 12);  // one split on each edge (8 -> 10 -> 13 -> 17 -> 22 vertices)
  EXPECT_EQ(where[1], 2);
  const auto never =
      run_cli("remesh '" + cube + "' --passes 4 --growth 0.25 --crease-degrees 180 --out '" + out.string() + "'");
  ASSERT_EQ(never.exit_code, 0) << never.err;
  EXPECT_LT(cube_vertices_by_faces_touched(testing::slurp(out))[2], 12);
}

// A growth outside (0, 4] is one line naming the field, exit 2, and no file.
TEST(CliRemesh, GrowthOutOfRangeIsOneLine) {
  TempDir dir;
  const auto out = dir / "out.obj";
  for (const char* growth : {"0", "5"}) {
    const auto r = run_cli("remesh '" + kUnitCube + "' --growth " + growth + " --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find("growth_per_pass"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace r3m
