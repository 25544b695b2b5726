// textr3mesh-cli info and generate, run as a subprocess.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../common/temp_dir.h"
#include "cli_runner.h"

namespace r3m {
namespace {

using testing::run_cli;
using testing::TempDir;

const std::string kMeshes = std::string(R3M_SHARED_DATA) + "/meshes/";

TEST(CliInfo, JsonHasTheDocumentedFields) {
  const auto r = run_cli("info --json '" + kMeshes + "woody.obj'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "faces", "edges", "components", "boundary_loops", "euler", "genus", "manifold",
                          "bbox_min", "bbox_max", "edge_length", "warnings"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["vertices"].get<long>() - j["edges"].get<long>() + j["faces"].get<long>(), j["euler"].get<long>());
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["bbox_max"][0].get<double>(), 348.5);
  EXPECT_LE(j["edge_length"]["min"].get<double>(), j["edge_length"]["median"].get<double>());
}

TEST(CliInfo, TextReportListsWarnings) {
  const auto r = run_cli("info '" + kMeshes + "suzanne.obj'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("manifold        no"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: 468 polygons"), std::string::npos) << r.out;
}

TEST(CliInfo, BadInputsExit2WithOneLine) {
  TempDir dir;
  dir.write("empty.obj", "");
  dir.write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  dir.write("points.obj", "v 0 0 0\n");
  dir.write("garbage.ply", std::string(300, '\x01'));
  const std::string d = dir.path().string() + "/";
  for (const std::string& input : {d + "empty.obj", d + "nan.obj", d + "range.obj", d + "points.obj",
                                   d + "garbage.ply", d, d + "missing.obj"}) {
    const auto r = run_cli("info '" + input + "'");
    EXPECT_EQ(r.exit_code, 2) << input;
    EXPECT_EQ(r.err_lines(), 1) << input << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << input;
  }
}

TEST(CliInfo, NonUtf8FileNameExits2WithJsonAndWorksWithout) {
  TempDir dir;
  const std::string name = "caf\xe9.obj";  // Latin-1, not UTF-8
  dir.write(name, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string path = (dir / name).string();
  auto r = run_cli("info --json '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("not valid UTF-8"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run_cli("info '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliUsage, MissingArgumentsAndUnknownOptions) {
  for (const std::string args : {"", "info", "info --bogus x.obj", "nonsense", "generate sphere --out x.obj"}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines(), 1) << args << ": " << r.err;
  }
  EXPECT_EQ(run_cli("--help").exit_code, 0);
}

TEST(CliGenerate, WritesALoadableMeshAndNothingOnError) {
  TempDir dir;
  const auto r = run_cli("generate icosphere --level 2 --out '" + dir.path().string() + "/ico.ply'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = nlohmann::json::parse(run_cli("info --json '" + dir.path().string() + "/ico.ply'").out);
  EXPECT_EQ(info["vertices"], 162);
  EXPECT_EQ(info["genus"], 0);
  EXPECT_EQ(run_cli("generate icosphere --level 12 --out '" + dir.path().string() + "/big.obj'").exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "big.obj"));
}

TEST(Assets, DefaultMeshIsWhatTheGeneratorMakes) {
  TempDir dir;
  ASSERT_EQ(run_cli("generate cylinder --out '" + dir.path().string() + "/cylinder.obj'").exit_code, 0);
  EXPECT_EQ(testing::slurp(dir.path() / "cylinder.obj"),
            testing::slurp(std::string(R3M_SOURCE_DIR) + "/assets/meshes/cylinder.obj"))
      << "regenerate with: textr3mesh-cli generate cylinder --out assets/meshes/cylinder.obj";
}

}  // namespace
}  // namespace r3m
