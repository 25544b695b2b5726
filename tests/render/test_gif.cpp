// Animated GIFs and turntables (issue 15 item 3).
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <cmath>
#include <cstdlib>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/camera.h"
#include "r3m/render/gif.h"
#include "r3m/render/turntable.h"
#include "../common/gif_decode.h"

namespace r3m {
namespace {

using testing::decode_gif;

// frames [N,3,H,W] float -> the RGB8 bytes the encoder starts from.
std::vector<std::uint8_t> rgb8(const at::Tensor& frames, int64_t f) {
  const at::Tensor t = (frames[f].clamp(0, 1) * 255).round().to(at::kByte).permute({1, 2, 0}).contiguous();
  return {t.data_ptr<std::uint8_t>(), t.data_ptr<std::uint8_t>() + t.numel()};
}

TEST(Gif, FewColorsRoundTripExactlyWithDelaysAndTheLoop) {
  // 200 colors on a grid of multiples of 8: each its own palette entry.
  const at::Tensor index = at::randint(0, 200, {3, 1, 20, 30}, at::TensorOptions().dtype(at::kLong));
  const at::Tensor r = (index % 8) * 32, g = ((index / 8) % 5) * 48, b = (index / 40) * 40;
  const at::Tensor frames = at::cat({r, g, b}, 1).to(at::kFloat) / 255.0;
  GifOptions options;
  options.delay_cs = 5;
  const testing::DecodedGif gif = decode_gif(encode_gif(frames, options));
  EXPECT_EQ(gif.width, 30);
  EXPECT_EQ(gif.height, 20);
  ASSERT_EQ(gif.frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(gif.frames[f], rgb8(frames, f)) << "frame " << f;
    EXPECT_EQ(gif.delays_cs[f], 5);
  }
  EXPECT_TRUE(gif.loops_forever);
  options.loop = false;
  EXPECT_FALSE(decode_gif(encode_gif(frames, options)).loops_forever);
}

TEST(Gif, ATurntableOfAColoredMeshKeepsItsColorsWithin3LevelsOnAverage) {
  const Mesh sphere = make_icosphere(3, 0.5f);
  const MeshTensors t = to_tensors(sphere);
  const at::Tensor colors = (t.vertices + 0.5).clamp(0, 1);  // a smooth rainbow: many colors, steady gradients
  TurntableOptions options;
  options.frames = 6;
  options.render.size = 64;
  const at::Tensor frames = turntable_frames(t.vertices, t.faces, colors, options);
  ASSERT_EQ(frames.sizes(), (at::IntArrayRef{6, 3, 64, 64}));
  const testing::DecodedGif gif = decode_gif(encode_gif(frames));
  ASSERT_EQ(gif.frames.size(), 6u);
  double sum = 0, worst = 0, count = 0;
  for (int f = 0; f < 6; ++f) {
    const std::vector<std::uint8_t> want = rgb8(frames, f);
    for (std::size_t i = 0; i < want.size(); ++i) {
      const double d = std::abs(static_cast<double>(gif.frames[f][i]) - want[i]);
      sum += d, worst = std::max(worst, d), ++count;
    }
  }
  // Median cut over 256 entries: measured mean 1.87, max 35 levels here (a
  // rare color merged into a large box); the bounds leave room for libtorch versions.
  EXPECT_LT(sum / count, 3.0);
  EXPECT_LT(worst, 64.0);
}

TEST(Turntable, FramesCircleTheUpAxisAtTheGivenElevation) {
  TurntableOptions options;
  options.frames = 4;
  options.elev_deg = 30;
  const ViewSet views = turntable_views(options);
  ASSERT_EQ(views.azim.size(0), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(views.azim[k].item<double>(), k * 3.14159265358979 / 2, 1e-6);
    EXPECT_NEAR(views.elev[k].item<double>(), 3.14159265358979 / 6, 1e-6);
    EXPECT_FLOAT_EQ(views.radius[k].item<float>(), 1.5f);
  }
  // Frame 0 is the plain render from azimuth 0; an asymmetric mesh looks different from azimuth 90.
  const MeshTensors cube = to_tensors(make_cube());
  const at::Tensor colors = (cube.vertices + 0.5).clamp(0, 1);
  options.render.size = 32;
  const at::Tensor frames = turntable_frames(cube.vertices, cube.faces, colors, options);
  const at::Tensor direct = render(cube.vertices, cube.faces, colors,
                                   orbit_cameras(views.radius.narrow(0, 0, 1), views.elev.narrow(0, 0, 1),
                                                 views.azim.narrow(0, 0, 1)),
                                   options.render)
                                .image;
  EXPECT_TRUE(at::allclose(frames[0], direct[0]));
  EXPECT_GT((frames[0] - frames[1]).abs().max().item<double>(), 0.1);
}

TEST(Turntable, BadOptionsAndFramesAreRefused) {
  TurntableOptions options;
  options.frames = 0;
  EXPECT_THROW(turntable_views(options), ConfigError);
  options.frames = 2;
  options.radius = 0;
  EXPECT_THROW(turntable_views(options), ConfigError);
  EXPECT_THROW(encode_gif(at::zeros({3, 8, 8})), InputError) << "one frame without the batch dimension";
  GifOptions slow;
  slow.delay_cs = 0;
  EXPECT_THROW(encode_gif(at::zeros({1, 3, 8, 8}), slow), InputError);
}

}  // namespace
}  // namespace r3m
