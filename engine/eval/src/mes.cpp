#include "r3m/eval/mes.h"

#include <ATen/ATen.h>

#include <cmath>

#include "r3m/core/angles.h"
#include "r3m/core/errors.h"
#include "r3m/render/camera.h"
#include "r3m/render/renderer.h"

namespace r3m {

namespace {

void check_options(const MesOptions& o) {
  if (o.elev_deg.empty() || o.azimuths < 1) throw ConfigError("MES needs at least one elevation and one azimuth");
  if (!(o.radius > 0)) throw ConfigError("MES radius must be > 0, got " + std::to_string(o.radius));
  if (!(o.fov_deg > 0 && o.fov_deg < 180)) throw ConfigError("MES fov must be in (0, 180) degrees");
  if (o.size < 0) throw ConfigError("MES render size must be >= 0 (0: the model's), got " + std::to_string(o.size));
}

}  // namespace

ViewSet mes_views(const MesOptions& options) {
  check_options(options);
  std::vector<float> elev, azim;
  for (double e : options.elev_deg) {
    for (int64_t a = 0; a < options.azimuths; ++a) {
      elev.push_back(static_cast<float>(e * kRadiansPerDegree));
      azim.push_back(static_cast<float>(360.0 * static_cast<double>(a) / static_cast<double>(options.azimuths) *
                                        kRadiansPerDegree));
    }
  }
  const auto n = static_cast<int64_t>(elev.size());
  return {at::tensor(azim), at::tensor(elev), at::full({n}, options.radius, at::kFloat), false};
}

at::Tensor bounding_sphere_normalized(const at::Tensor& vertices) {
  if (vertices.dim() != 2 || vertices.size(1) != 3 || vertices.size(0) == 0)
    throw InputError("MES needs vertices [n,3] with n >= 1");
  const at::Tensor centered = vertices.to(at::kFloat) - vertices.to(at::kFloat).mean(0, /*keepdim=*/true);
  const double reach = centered.norm(2, 1).max().item<double>();
  return reach > 0 ? centered / reach : centered;
}

at::Tensor mes_renders(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors, int64_t size,
                       const MesOptions& options) {
  const ViewSet views = mes_views(options);
  PerspectiveOptions perspective;
  perspective.fov_y_deg = options.fov_deg;
  const Cameras cameras = orbit_cameras(views.radius, views.elev, views.azim, perspective);
  RenderOptions render_options;
  render_options.size = size;
  render_options.antialias = false;  // X-Mesh renders through Kaolin's hard rasterizer
  render_options.background = options.background;
  const at::Tensor positions = bounding_sphere_normalized(vertices);
  const at::Tensor rgb = colors.defined() ? colors.to(at::kFloat) : at::full_like(positions, 0.5);
  at::NoGradGuard no_grad;
  const at::Tensor image = render(positions, faces, rgb, cameras, render_options).image;
  return (image.clamp(0, 1) * 255.0).floor() / 255.0;  // ToPILImage: mul(255).byte()
}

std::vector<MesScore> score_renders(const at::Tensor& renders, const clip::Clip& clip,
                                   const std::vector<std::string>& prompts) {
  at::NoGradGuard no_grad;
  const at::Tensor images = clip.encode_renders(renders).to(at::kDouble);
  const at::Tensor unit_images = images / images.norm(2, 1, true);
  std::vector<MesScore> scores;
  for (const std::string& prompt : prompts) {
    const at::Tensor text = clip.text_embedding(prompt).to(at::kDouble);
    const at::Tensor cosines = (100.0 * at::matmul(unit_images, text / text.norm())).contiguous();
    MesScore score;
    score.mean = cosines.mean().item<double>();
    score.per_view.assign(cosines.data_ptr<double>(), cosines.data_ptr<double>() + cosines.numel());
    scores.push_back(std::move(score));
  }
  return scores;
}

MesScore score_renders(const at::Tensor& renders, const clip::Clip& clip, const std::string& prompt) {
  return score_renders(renders, clip, std::vector<std::string>{prompt}).front();
}

int64_t mes_render_size(const clip::Clip& clip, const MesOptions& options) {
  return options.size > 0 ? options.size : clip.model().hparams().image_resolution;
}

MesScore mesh_evaluation_score(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                               const clip::Clip& clip, const std::string& prompt, const MesOptions& options) {
  return score_renders(mes_renders(vertices, faces, colors, mes_render_size(clip, options), options), clip, prompt);
}

}  // namespace r3m
