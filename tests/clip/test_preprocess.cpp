// Preprocessing: CLIP normalization, PIL-style bicubic resize and center
// crop of image prompts, bilinear resize of renders.
#include <gtest/gtest.h>

#include <stb_image_write.h>

#include "clip_test_util.h"
#include "r3m/clip/preprocess.h"
#include "r3m/core/errors.h"

namespace r3m::clip {
namespace {

constexpr double kMean[3] = {0.48145466, 0.4578275, 0.40821073};
constexpr double kStd[3] = {0.26862954, 0.26130258, 0.27577711};

void write_png(const std::filesystem::path& path, const at::Tensor& rgb) {
  const at::Tensor c = rgb.contiguous();
  ASSERT_NE(stbi_write_png(path.c_str(), static_cast<int>(c.size(1)), static_cast<int>(c.size(0)), 3, c.data_ptr(),
                           static_cast<int>(c.size(1) * 3)),
            0);
}

TEST(ClipPreprocess, NormalizationUsesClipStatistics) {
  const at::Tensor x = at::full({1, 3, 2, 2}, 0.5);
  const at::Tensor y = normalize_images(x);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(y[0][c][1][1].item<double>(), (0.5 - kMean[c]) / kStd[c], 1e-6);
}

TEST(ClipPreprocess, ConstantImagePromptStaysConstantAfterResizeAndCrop) {
  test::TempDir dir;
  at::Tensor rgb = at::empty({90, 150, 3}, at::kByte);
  rgb.select(2, 0).fill_(200);
  rgb.select(2, 1).fill_(30);
  rgb.select(2, 2).fill_(90);
  write_png(dir / "flat.png", rgb);
  const at::Tensor x = load_image_prompt(dir / "flat.png", 64);
  ASSERT_EQ(x.sizes(), (std::vector<int64_t>{1, 3, 64, 64}));
  const double values[3] = {200, 30, 90};
  for (int c = 0; c < 3; ++c) {
    const double want = (values[c] / 255.0 - kMean[c]) / kStd[c];
    EXPECT_NEAR(x[0][c].min().item<double>(), want, 1e-5);
    EXPECT_NEAR(x[0][c].max().item<double>(), want, 1e-5);
  }
}

TEST(ClipPreprocess, CenterCropKeepsTheMiddle) {
  // A wide image whose left and right thirds are black and middle is white:
  // after resizing the short side to 32 and cropping, everything is white.
  test::TempDir dir;
  at::Tensor rgb = at::zeros({64, 192, 3}, at::kByte);
  rgb.slice(1, 64, 128).fill_(255);
  write_png(dir / "bars.png", rgb);
  const at::Tensor x = load_image_prompt(dir / "bars.png", 32);
  ASSERT_EQ(x.size(3), 32);
  const double white = (1.0 - kMean[0]) / kStd[0];
  EXPECT_NEAR(x[0][0].slice(1, 2, 30).min().item<double>(), white, 1e-5);
}

TEST(ClipPreprocess, BicubicDownsampleAveragesLikePil) {
  // Shrinking a checkerboard by 2 with an antialiased filter gives mid grey.
  at::Tensor rgb = at::zeros({64, 64, 3}, at::kByte);
  auto acc = rgb.accessor<uint8_t, 3>();
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j)
      for (int c = 0; c < 3; ++c) acc[i][j][c] = ((i + j) % 2) ? 255 : 0;
  const at::Tensor small = resize_bicubic(rgb, 32, 32);
  const at::Tensor inner = small.slice(0, 4, 28).slice(1, 4, 28);
  EXPECT_NEAR(inner.min().item<double>(), 127.5, 1.0);
  EXPECT_NEAR(inner.max().item<double>(), 127.5, 1.0);
}

TEST(ClipPreprocess, SameSizeResizeIsIdentity) {
  const at::Tensor rgb = at::randint(0, 256, {16, 16, 3}, at::kByte);
  EXPECT_TRUE(at::equal(resize_bicubic(rgb, 16, 16), rgb.to(at::kFloat)));
}

TEST(ClipPreprocess, RendersAreResizedToModelResolution) {
  const at::Tensor renders = at::rand({2, 3, 40, 40});
  const at::Tensor x = prepare_renders(renders, 64);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{2, 3, 64, 64}));
  EXPECT_THROW(prepare_renders(at::rand({2, 4, 40, 40}), 64), InputError);
}

TEST(ClipPreprocess, BadImageFilesFailClearly) {
  test::TempDir dir;
  EXPECT_THROW(load_image_prompt(dir / "missing.png", 64), FileNotFoundError);
  test::write_file(dir / "fake.png", "not an image");
  EXPECT_THROW(load_image_prompt(dir / "fake.png", 64), ParseError);
}

}  // namespace
}  // namespace r3m::clip
