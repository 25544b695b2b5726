// textr3mesh-cli render --turntable N --out spin.gif.
#include <gtest/gtest.h>
#include <unistd.h>

#include "../common/gif_decode.h"
#include "../common/shared_data.h"
#include "cli_runner.h"

namespace r3m::testing {
namespace {

const std::string kSuzanne = kData + "/meshes/suzanne.obj";

TEST(CliTurntable, WritesOneLoopingGifOfNFramesAroundTheMesh) {
  TempDir dir;
  const std::string out = (dir / "sub" / "spin.gif").string();
  const CliResult r = run_cli("render '" + kSuzanne + "' --turntable 6 --size 48 --fps 20 --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const DecodedGif gif = decode_gif(slurp(out));
  EXPECT_EQ(gif.width, 48);
  ASSERT_EQ(gif.frames.size(), 6u);
  EXPECT_EQ(gif.delays_cs[0], 5) << "20 fps";
  EXPECT_TRUE(gif.loops_forever);
  EXPECT_NE(gif.frames[0], gif.frames[1]) << "the mesh turns";
  // Suzanne has no vertex colors: --grey changes nothing but must still work.
  const CliResult grey = run_cli("render '" + kSuzanne + "' --turntable 2 --size 16 --grey --out '" + out + "'");
  ASSERT_EQ(grey.exit_code, 0) << grey.err;
  EXPECT_EQ(decode_gif(slurp(out)).frames.size(), 2u) << "replaced atomically";
}

TEST(CliTurntable, BadRequestsExit2WithOneLineAndWriteNothing) {
  TempDir dir;
  const std::string gif = " --out '" + (dir / "spin.gif").string() + "'";
  for (const std::string& args : {
           "render '" + kSuzanne + "' --turntable 4 --out '" + (dir / "spin.png").string() + "'",
           "render '" + kSuzanne + "' --turntable 4 --views 3" + gif,
           "render '" + kSuzanne + "' --turntable 4 --azim 0,90" + gif,
           "render '" + kSuzanne + "' --turntable 4 --fps 0" + gif,
           "render '" + kSuzanne + "' --turntable 0" + gif,
           "render '" + kSuzanne + "' --turntable 720 --size 4096" + gif,
           "render /no/such.obj --turntable 4" + gif,
           "render '" + kSuzanne + "' --turntable 4 --out '" + dir.path().string() + "'",
       }) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines(), 1) << args << "\n" << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "spin.gif"));
}

TEST(CliTurntable, AnUnwritableFolderIsOneLine) {
  TempDir dir;
  std::filesystem::create_directories(dir / "ro");
  std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const CliResult r =
      run_cli("render '" + kSuzanne + "' --turntable 2 --size 16 --out '" + (dir / "ro" / "spin.gif").string() + "'");
  std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_all);
  if (::geteuid() == 0) GTEST_SKIP() << "root writes anywhere";
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1) << r.err;
}

}  // namespace
}  // namespace r3m::testing
