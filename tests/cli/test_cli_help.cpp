// textr3mesh-cli explains itself: --help of stylize fits one screen of field
// groups, --help-all gives every config field with type, default, range and
// description from config_fields(); --version; unknown subcommands.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>

#include "cli_runner.h"
#include "r3m/stylize/config_fields.h"

namespace r3m {
namespace {

using testing::run_cli;

std::string option_of(const std::string& field) {
  std::string name = "--" + field;
  std::replace(name.begin(), name.end(), '.', '-');
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(CliHelp, StylizeHelpFitsOneScreenOfGroups) {
  const auto r = run_cli("stylize --help");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LE(lines(r.out), 40) << r.out;
  for (const std::string& group : config_field_groups()) {
    if (group == "Guidance") continue;  // its inputs are the command's own options; the rest is a group line too
    EXPECT_NE(r.out.find("  " + group + " ("), std::string::npos) << group << " in\n" << r.out;
  }
  EXPECT_NE(r.out.find("--help-all"), std::string::npos);
  EXPECT_EQ(r.out.find("--remesh-options-max-flip-dihedral-degrees"), std::string::npos) << "summarized, not listed";
}

TEST(CliHelp, HelpAllListsEveryFieldWithTypeDefaultAndDescription) {
  const auto r = run_cli("stylize --help-all");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int listed = 0;
  for (const ConfigFieldInfo& f : config_fields()) {
    const std::size_t at = r.out.find("  " + option_of(f.name) + " ");
    if (f.guidance_input) {
      continue;  // --prompt, --image, --target, --model, --vocab
    }
    ASSERT_NE(at, std::string::npos) << f.name;
    const std::size_t end = r.out.find('\n', r.out.find('\n', at) + 1);
    const std::string entry = r.out.substr(at, end - at);
    EXPECT_NE(entry.find(f.description), std::string::npos) << entry;
    EXPECT_NE(entry.find('='), std::string::npos) << "a default: " << entry;
    EXPECT_EQ(entry.find("usual range") != std::string::npos, f.range.has_value()) << entry;
    EXPECT_EQ(entry.find("allowed ") != std::string::npos, f.bounds.has_value()) << entry;
    ++listed;
  }
  EXPECT_GE(listed, 60);
  EXPECT_NE(
      r.out.find("--learning-rate NUMBER=0.0005\n      Adam learning rate (usual range 1e-05..0.1; allowed in (0, 1])"),
      std::string::npos);
  EXPECT_NE(
      r.out.find("--threads INT=0\n      libtorch threads (0 = all cores) (usual range 0..64; allowed in [0, 1024])"),
      std::string::npos);
  EXPECT_NE(r.out.find("--remesh-options-collapse-rule flat|literal=flat"), std::string::npos);
  EXPECT_NE(r.out.find("--background R,G,B=1.0,1.0,1.0"), std::string::npos);
  EXPECT_NE(r.out.find("Remeshing fields:"), std::string::npos);
}

TEST(CliHelp, AblateSharesTheFieldOptions) {
  const auto r = run_cli("ablate --help-all");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("--nsf-sigma NUMBER=5"), std::string::npos) << r.out;
}

TEST(CliHelp, AFieldOptionSetsTheField) {
  testing::TempDir dir;
  const std::string cube = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";
  const auto r = run_cli("stylize --mesh '" + cube + "' --target '" + cube + "' --out '" + dir.path().string() +
                         "/run' --iterations 1 --render-size 32 --n-views 1 --remesh false --learning-rate 0.002");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string config = testing::slurp(dir.path() / "run" / "config.json");
  EXPECT_NE(config.find("\"learning_rate\": 0.002"), std::string::npos) << config;
  EXPECT_NE(config.find("\"remesh\": false"), std::string::npos) << config;
}

// README's walkthrough on a fresh clone: --out runs/candle where no runs/ exists yet.
TEST(CliHelp, ARelativeOutInANewFolderIsCreated) {
  testing::TempDir dir;
  const std::string cube = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";
  const auto r = testing::run_command("cd '" + dir.path().string() + "' && '" + R3M_CLI + "' stylize --mesh '" + cube +
                                      "' --target '" + cube + "' --out runs/first --iterations 1 --render-size 32" +
                                      " --n-views 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "runs" / "first" / "mesh.ply"));
}

TEST(CliHelp, VersionIsTheProjectVersion) {
  const auto r = run_cli("--version");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(^textr3mesh-cli \d+\.\d+\.\d+( \(git [0-9a-f]{12}(-dirty)?\))?\n$)")))
      << r.out;
}

TEST(CliHelp, HelpOfAnUnknownSubcommandIsOneLineAndExit2) {
  for (const char* args : {"frobnicate --help", "--help frobnicate", "frobnicate", "--threads 1 frobnicate -h"}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines(), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("unknown subcommand 'frobnicate'"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace r3m
