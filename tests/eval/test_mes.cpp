// X-Mesh's MES against a computation written out from its protocol.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <cmath>

#include "r3m/clip/clip.h"
#include "r3m/core/errors.h"
#include "r3m/eval/mes.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/render/camera.h"
#include "r3m/render/renderer.h"
#include "../common/shared_data.h"

namespace r3m {
namespace {

using testing::kData;

clip::Clip tiny_clip() {
  return clip::Clip::load(kData + "/clip/tiny-clip.pt", kData + "/clip/bpe_simple_vocab_16e6.txt.gz");
}

// generate_multiviews.py + test_MSE.py, step by step: bounding-sphere
// normalization, 3 elevations x 8 azimuths at radius 2.5 and a 45-degree
// lens, hard raster on white, 8-bit images, CLIP normalization, 100 cos.
double mes_by_hand(const MeshTensors& mesh, const clip::Clip& model, const std::string& prompt) {
  at::Tensor v = mesh.vertices - mesh.vertices.mean(0);
  v = v / v.norm(2, 1).max();
  std::vector<float> elev, azim;
  for (double e : {-30.0, 0.0, 30.0})
    for (int a = 0; a < 8; ++a) {
      elev.push_back(static_cast<float>(e * M_PI / 180));
      azim.push_back(static_cast<float>(a * M_PI / 4));
    }
  PerspectiveOptions lens;
  lens.fov_y_deg = 45;
  const Cameras cams = orbit_cameras(at::full({24}, 2.5), at::tensor(elev), at::tensor(azim), lens);
  RenderOptions o;
  o.size = model.model().hparams().image_resolution;
  o.antialias = false;
  at::NoGradGuard no_grad;
  at::Tensor images = render(v, mesh.faces, mesh.colors, cams, o).image;
  images = (images * 255).to(at::kByte).to(at::kFloat) / 255;
  const at::Tensor mean = at::tensor({0.48145466, 0.4578275, 0.40821073}).view({1, 3, 1, 1}).to(at::kFloat);
  const at::Tensor std = at::tensor({0.26862954, 0.26130258, 0.27577711}).view({1, 3, 1, 1}).to(at::kFloat);
  at::Tensor img = model.model().encode_image((images - mean) / std);
  at::Tensor text = model.model().encode_text(model.tokenize({prompt}));
  img = img / img.norm(2, 1, true);
  text = text / text.norm(2, 1, true);
  return (100 * at::matmul(img, text.t())).mean().item<double>();
}

TEST(Mes, EqualsTheProtocolComputedByHand) {
  const clip::Clip model = tiny_clip();
  MeshTensors candle = to_tensors(load_mesh(kData + "/meshes/candle.obj").mesh);
  candle.colors = at::rand({candle.vertices.size(0), 3});
  const std::string prompt = "a candle made of colorful crochet";
  const MesScore score = mesh_evaluation_score(candle.vertices, candle.faces, candle.colors, model, prompt);
  ASSERT_EQ(score.per_view.size(), 24u);
  EXPECT_NEAR(score.mean, mes_by_hand(candle, model, prompt), 1e-3);
  double sum = 0;
  for (double s : score.per_view) sum += s;
  EXPECT_NEAR(score.mean, sum / 24, 1e-9);
  // Scale and position do not matter (the bounding-sphere normalization).
  const MesScore moved = mesh_evaluation_score(candle.vertices * 7 + 3, candle.faces, candle.colors, model, prompt);
  EXPECT_NEAR(moved.mean, score.mean, 1e-3);
  // The views differ (a view-independent score would hide a camera bug) and
  // so do prompts.
  EXPECT_GT(*std::max_element(score.per_view.begin(), score.per_view.end()) -
                *std::min_element(score.per_view.begin(), score.per_view.end()),
            1e-3);
  EXPECT_GT(std::abs(mesh_evaluation_score(candle.vertices, candle.faces, candle.colors, model, "a horse").mean -
                     score.mean),
            1e-3);
}

TEST(Mes, ViewsAreElevationMajorAndRendersAreEightBit) {
  const ViewSet views = mes_views();
  ASSERT_EQ(views.elev.size(0), 24);
  EXPECT_NEAR(views.elev[0].item<double>(), -M_PI / 6, 1e-6);
  EXPECT_NEAR(views.elev[8].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(views.azim[1].item<double>(), M_PI / 4, 1e-6);
  EXPECT_NEAR(views.azim[8].item<double>(), 0.0, 1e-6);
  const MeshTensors candle = to_tensors(load_mesh(kData + "/meshes/candle.obj").mesh);
  const at::Tensor renders = mes_renders(candle.vertices, candle.faces, at::Tensor(), 32);
  EXPECT_EQ(renders.sizes(), (at::IntArrayRef{24, 3, 32, 32}));
  EXPECT_TRUE(at::equal(renders, (renders * 255).round() / 255)) << "not on the 8-bit grid";
  EXPECT_LT(renders.min().item<double>(), 0.9) << "the mesh is in view";
}

TEST(Mes, BadOptionsAreConfigErrors) {
  MesOptions o;
  o.elev_deg.clear();
  EXPECT_THROW(mes_views(o), ConfigError);
  o = {};
  o.radius = 0;
  EXPECT_THROW(mes_views(o), ConfigError);
  EXPECT_THROW(bounding_sphere_normalized(at::zeros({0, 3})), InputError);
}

}  // namespace
}  // namespace r3m
