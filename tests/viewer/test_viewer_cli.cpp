// textr3mesh as a user runs it: --screenshot offscreen (OSMesa, no display)
// per display mode, bad input, a live run written on exit, and the real
// window under Xvfb (--window-screenshot).
#include <gtest/gtest.h>

#include <stb/stb_image.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

#include "../cli/cli_runner.h"
#include "../common/temp_dir.h"
#include "gl/colormap.h"

namespace r3m::testing {
namespace {

namespace fs = std::filesystem;
const std::string kData = R3M_SHARED_DATA;
const std::string kSuzanne = kData + "/meshes/suzanne.obj";

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Image load_png(const fs::path& path) {
  Image image;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &image.width, &image.height, &channels, 3);
  if (data) image.rgb.assign(data, data + static_cast<std::size_t>(image.width) * image.height * 3);
  stbi_image_free(data);
  return image;
}

// Pixels of the viewport column (between the 340 pt and 370 pt panels) that pass `keep`.
template <typename Keep>
int count_viewport(const Image& image, Keep keep) {
  int n = 0;
  for (int y = 80; y < image.height; ++y) {
    for (int x = 345; x < image.width - 375; ++x) n += keep(image.at(x, y));
  }
  return n;
}

int distance(const std::array<int, 3>& p, const std::array<float, 3>& c) {
  return std::abs(p[0] - static_cast<int>(c[0] * 255)) + std::abs(p[1] - static_cast<int>(c[1] * 255)) +
         std::abs(p[2] - static_cast<int>(c[2] * 255));
}

CliResult screenshot(const TempDir& dir, const std::string& mode, const std::string& extra = "") {
  return run_cli("--screenshot '" + (dir / (mode + ".png")).string() + "' --mesh '" + kSuzanne + "' --mode " + mode +
                 " --frames 2 --settings-dir '" + dir.path().string() + "' " + extra);
}

TEST(ViewerCli, HeatmapScreenshotShowsColormapColors) {
  TempDir dir;
  const CliResult r = screenshot(dir, "heatmap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image image = load_png(dir / "heatmap.png");
  ASSERT_EQ(image.width, 1280);
  ASSERT_EQ(image.height, 800);
  // Lit heatmap pixels: hue of a viridis entry within a shading factor. Count
  // pixels close (L1 < 60) to some entry scaled by 0.6..1.0; Suzanne covers
  // tens of thousands of viewport pixels, so at least 5000 must match.
  const auto& table = viewer::colormap_table(viewer::Colormap::Viridis);
  const int matches = count_viewport(image, [&](const std::array<int, 3>& p) {
    for (std::size_t i = 0; i < table.size(); i += 4) {
      for (float shade : {0.6f, 0.8f, 1.0f}) {
        const std::array<float, 3> c{table[i][0] * shade, table[i][1] * shade, table[i][2] * shade};
        if (distance(p, c) < 60) return true;
      }
    }
    return false;
  });
  EXPECT_GT(matches, 5000);
}

TEST(ViewerCli, MarkersScreenshotShowsSplitMarkers) {
  TempDir dir;
  const CliResult r = screenshot(dir, "markers");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image image = load_png(dir / "markers.png");
  // Split markers are (0.2, 0.9, 0.3): strongly green pixels, absent from a grey render.
  const int green =
      count_viewport(image, [](const std::array<int, 3>& p) { return p[1] > 180 && p[0] < 120 && p[2] < 140; });
  EXPECT_GT(green, 50);
  const CliResult grey = screenshot(dir, "grey");
  ASSERT_EQ(grey.exit_code, 0) << grey.err;
  const int grey_green = count_viewport(
      load_png(dir / "grey.png"), [](const std::array<int, 3>& p) { return p[1] > 180 && p[0] < 120 && p[2] < 140; });
  EXPECT_LT(grey_green, green / 10);
}

TEST(ViewerCli, WireframeDarkensTheMesh) {
  TempDir dir;
  ASSERT_EQ(screenshot(dir, "colors").exit_code, 0);
  ASSERT_EQ(screenshot(dir, "wireframe").exit_code, 0);
  auto dark = [](const std::array<int, 3>& p) { return p[0] + p[1] + p[2] < 90; };
  const int plain = count_viewport(load_png(dir / "colors.png"), dark);
  const int wired = count_viewport(load_png(dir / "wireframe.png"), dark);
  EXPECT_GT(wired, plain + 1000) << "dark edge pixels over the faces";
}

TEST(ViewerCli, BadInputIsOneLineAndNoFile) {
  TempDir dir;
  const CliResult missing =
      run_cli("--screenshot '" + (dir / "a.png").string() + "' --mesh '" + (dir / "missing.obj").string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err_lines(), 1) << missing.err;
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "a.png"));
  const CliResult mode = screenshot(dir, "sparkles");
  EXPECT_EQ(mode.exit_code, 2);
  EXPECT_EQ(mode.err_lines(), 1) << mode.err;
  EXPECT_NE(mode.err.find("--mode"), std::string::npos) << mode.err;
  const CliResult option = run_cli("--frames 0 --screenshot x.png");
  EXPECT_EQ(option.exit_code, 2);
}

TEST(ViewerCli, LiveRunScreenshotAndOutputsWrittenOnExit) {
  TempDir dir;
  dir.write("settings.json", "{\"output_root\": \"" + (dir / "runs").string() + "\"}");
  const fs::path config = dir.write("config.json",
                                    R"({"iterations": 100, "n_views": 2, "render_size": 64, "remesh_every": 2,
                                        "nsf": {"width": 64, "fourier_features": 64}})");
  const CliResult r = run_cli(
      "--screenshot '" + (dir / "run.png").string() + "' --mesh '" + kSuzanne + "' --prompt 'a red monkey' --model '" +
      kData + "/clip/tiny-clip.pt' --vocab '" + kData + "/clip/bpe_simple_vocab_16e6.txt.gz' --config '" +
      config.string() + "' --start --wait-iterations 3 --mode markers --settings-dir '" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "run.png"));
  std::vector<fs::path> runs;
  for (const auto& entry : fs::directory_iterator(dir / "runs")) runs.push_back(entry.path());
  ASSERT_EQ(runs.size(), 1u) << "closing writes the run's outputs";
  for (const char* file : {"mesh.obj", "config.json", "log.jsonl", "checkpoint.pt"}) {
    EXPECT_TRUE(fs::exists(runs[0] / file)) << file;
  }
}

TEST(ViewerCli, RealWindowUnderXvfb) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0) << "install xvfb and xauth (scripts/install-deps.sh)";
  TempDir dir;
  const fs::path out = dir / "window.png";
  const CliResult r = run_command("xvfb-run -a -s '-screen 0 1280x800x24' '" + std::string(R3M_CLI) + "' '" + kSuzanne +
                                  "' --window-screenshot '" + out.string() + "' --frames 5 --settings-dir '" +
                                  dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image image = load_png(out);
  ASSERT_EQ(image.width, 1280);
  ASSERT_EQ(image.height, 800);
  // The panels' window background fills the left column; the mesh (lit, grey
  // by default as Suzanne has no colors) is brighter than the background.
  // The column's left margin: no widget moves onto it when a panel gains a row.
  const auto panel = image.at(3, 780);
  EXPECT_LT(panel[0] + panel[1] + panel[2], 200) << "dark ImGui window background";
  const int lit = count_viewport(image, [](const std::array<int, 3>& p) { return p[0] + p[1] + p[2] > 250; });
  EXPECT_GT(lit, 5000) << "the mesh is drawn in the viewport";
}

}  // namespace
}  // namespace r3m::testing
