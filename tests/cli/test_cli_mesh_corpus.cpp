// textr3mesh-cli info over the mesh corpus of tests/data: every malformed
// file exits 2 with one line on stderr and nothing on stdout; --lenient
// accepts the recoverable ones and lists each defect as a warning.
#include <gtest/gtest.h>

#include <filesystem>
#include <future>

#include <nlohmann/json.hpp>

#include "../common/mesh_corpus.h"
#include "cli_runner.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;
using testing::MalformedMesh;
using testing::run_cli;
const fs::path kData = testing::kMeshCorpus;

// Runs `info` on every row, a few processes at a time (each start loads libtorch).
std::vector<testing::CliResult> info_of_all(const std::vector<MalformedMesh>& all) {
  std::vector<testing::CliResult> results(all.size());
  constexpr std::size_t kParallel = 4;
  for (std::size_t start = 0; start < all.size(); start += kParallel) {
    std::vector<std::future<testing::CliResult>> batch;
    for (std::size_t i = start; i < std::min(all.size(), start + kParallel); ++i) {
      batch.push_back(std::async(std::launch::async, [path = kData / "mesh_malformed" / all[i].file] {
        return run_cli("info '" + path.string() + "'");
      }));
    }
    for (std::size_t k = 0; k < batch.size(); ++k) results[start + k] = batch[k].get();
  }
  return results;
}

TEST(CliMeshCorpus, MalformedFilesExit2WithOneLine) {
  const auto all = testing::malformed_meshes();
  ASSERT_GE(all.size(), 90u);
  const auto results = info_of_all(all);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const MalformedMesh& r = all[i];
    const auto& result = results[i];
    EXPECT_EQ(result.exit_code, 2) << r.file << ": " << result.err;
    EXPECT_EQ(result.err_lines(), 1) << r.file << ": " << result.err;
    EXPECT_NE(result.err.find(r.strict), std::string::npos) << r.file << ": " << result.err;
    EXPECT_TRUE(result.out.empty()) << r.file;
  }
}

TEST(CliMeshCorpus, LenientListsEachAcceptedDefect) {
  int accepted = 0;
  for (const MalformedMesh& r : testing::malformed_meshes()) {
    if (r.lenient != "accept") continue;
    const auto result = run_cli("info --json --lenient '" + (kData / "mesh_malformed" / r.file).string() + "'");
    ASSERT_EQ(result.exit_code, 0) << r.file << ": " << result.err;
    const auto warnings = nlohmann::json::parse(result.out)["warnings"];
    ASSERT_FALSE(warnings.empty()) << r.file;
    EXPECT_EQ(warnings[0].get<std::string>().rfind("lenient read: ", 0), 0u) << warnings[0];
    ++accepted;
  }
  EXPECT_GE(accepted, 9);
  const auto text = run_cli("info --lenient '" + (kData / "mesh_malformed" / "obj_lone_cr.obj").string() + "'");
  EXPECT_NE(text.out.find("warning: lenient read: 8 x lone CR line ending"), std::string::npos) << text.out;
}

TEST(CliMeshCorpus, WellFormedFilesLoad) {
  for (const auto& entry : fs::directory_iterator(kData / "mesh_wellformed")) {
    const auto result = run_cli("info --json '" + entry.path().string() + "'");
    EXPECT_EQ(result.exit_code, 0) << entry.path() << ": " << result.err;
  }
}

}  // namespace
}  // namespace r3m
