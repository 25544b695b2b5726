#include "r3m/render/camera.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <cmath>
#include <string>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

void check_perspective(const PerspectiveOptions& o) {
  if (!(o.fov_y_deg > 0.0 && o.fov_y_deg < 180.0))
    throw ConfigError("camera fov must be in (0, 180) degrees, got " + std::to_string(o.fov_y_deg));
  if (!(o.aspect > 0.0)) throw ConfigError("camera aspect must be > 0, got " + std::to_string(o.aspect));
  if (!(o.near > 0.0 && o.far > o.near))
    throw ConfigError("camera clipping range must satisfy 0 < near < far, got near " + std::to_string(o.near) +
                      ", far " + std::to_string(o.far));
}

void check_orbit_sizes(const at::Tensor& radius, const at::Tensor& elev, const at::Tensor& azim) {
  if (radius.dim() != 1 || elev.dim() != 1 || azim.dim() != 1 || radius.size(0) != elev.size(0) ||
      radius.size(0) != azim.size(0) || radius.size(0) == 0)
    throw ConfigError("orbit cameras need radius, elev and azim as [B] tensors of one size B >= 1");
  if (!(radius > 0).all().item<bool>()) throw ConfigError("camera radius must be > 0 for every view");
}

// Rows of the rotation: camera x, y, z axes in world space (z points back to the eye).
void write_view(double* m, const double* eye) {
  const double len = std::sqrt(eye[0] * eye[0] + eye[1] * eye[1] + eye[2] * eye[2]);
  const double z[3] = {eye[0] / len, eye[1] / len, eye[2] / len};
  // x = up x z with up = (0,1,0).
  double x[3] = {z[2], 0.0, -z[0]};
  double xl = std::sqrt(x[0] * x[0] + x[2] * x[2]);
  if (xl < 1e-12) {  // looking straight up or down: up is parallel to z
    x[0] = 1.0;
    x[2] = 0.0;
    xl = 1.0;
  }
  x[0] /= xl;
  x[2] /= xl;
  const double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
  const double* axes[3] = {x, y, z};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[r * 4 + c] = axes[r][c];
    m[r * 4 + 3] = -(axes[r][0] * eye[0] + axes[r][1] * eye[1] + axes[r][2] * eye[2]);
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
}

// clip[b,v] = mvp[b] (p_v, 1): a broadcast matmul of [V,4] by [B,4,4] is one
// BLAS call per view with K = 4, which OpenBLAS runs slower than this loop
// (it splits each tiny product across threads). The backward sums views per
// vertex, in view order, whatever the thread count.
class ClipSpaceFunction : public torch::autograd::Function<ClipSpaceFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& points_in,
                            const at::Tensor& mvp_in) {
    const at::Tensor points = points_in.contiguous(), mvp = mvp_in.contiguous();
    const int64_t b = mvp.size(0), v = points.size(0);
    at::Tensor out = at::empty({b, v, 4}, points.options());
    AT_DISPATCH_FLOATING_TYPES(points.scalar_type(), "to_clip_space", [&] {
      const scalar_t *p = points.data_ptr<scalar_t>(), *m = mvp.data_ptr<scalar_t>();
      scalar_t* o = out.data_ptr<scalar_t>();
      at::parallel_for(0, b * v, 8192, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
          const scalar_t* mi = m + 16 * (i / v);
          const scalar_t* pi = p + 3 * (i % v);
          for (int r = 0; r < 4; ++r)
            o[4 * i + r] = mi[4 * r] * pi[0] + mi[4 * r + 1] * pi[1] + mi[4 * r + 2] * pi[2] + mi[4 * r + 3];
        }
      });
    });
    ctx->save_for_backward({mvp});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const at::Tensor mvp = ctx->get_saved_variables()[0], g = grads[0].contiguous();
    const int64_t b = g.size(0), v = g.size(1);
    at::Tensor out = at::empty({v, 3}, g.options());
    AT_DISPATCH_FLOATING_TYPES(g.scalar_type(), "to_clip_space_backward", [&] {
      const scalar_t *gp = g.data_ptr<scalar_t>(), *m = mvp.data_ptr<scalar_t>();
      scalar_t* o = out.data_ptr<scalar_t>();
      at::parallel_for(0, v, 2048, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
          scalar_t acc[3] = {0, 0, 0};
          for (int64_t view = 0; view < b; ++view) {
            const scalar_t *gi = gp + 4 * (view * v + i), *mi = m + 16 * view;
            for (int c = 0; c < 3; ++c)
              acc[c] += mi[c] * gi[0] + mi[4 + c] * gi[1] + mi[8 + c] * gi[2] + mi[12 + c] * gi[3];
          }
          for (int c = 0; c < 3; ++c) o[3 * i + c] = acc[c];
        }
      });
    });
    return {out, at::Tensor()};
  }
};

}  // namespace

at::Tensor Cameras::mvp() const { return at::matmul(proj, view); }

at::Tensor perspective_matrix(const PerspectiveOptions& o) {
  check_perspective(o);
  const double f = 1.0 / std::tan(o.fov_y_deg * M_PI / 360.0);
  at::Tensor p = at::zeros({4, 4}, at::kDouble);
  auto a = p.accessor<double, 2>();
  a[0][0] = f / o.aspect;
  a[1][1] = f;
  a[2][2] = (o.far + o.near) / (o.near - o.far);
  a[2][3] = 2.0 * o.far * o.near / (o.near - o.far);
  a[3][2] = -1.0;
  return p;
}

at::Tensor look_at_origin(const at::Tensor& eye) {
  if (eye.dim() != 2 || eye.size(1) != 3) throw InputError("look_at eye must be [B,3]");
  const at::Tensor e = eye.to(at::kDouble).contiguous();
  const int64_t b = e.size(0);
  at::Tensor view = at::empty({b, 4, 4}, at::kDouble);
  for (int64_t i = 0; i < b; ++i) write_view(view.data_ptr<double>() + 16 * i, e.data_ptr<double>() + 3 * i);
  return view;
}

Cameras orbit_cameras(const at::Tensor& radius, const at::Tensor& elev, const at::Tensor& azim,
                      const PerspectiveOptions& options) {
  check_orbit_sizes(radius, elev, azim);
  const at::Tensor r = radius.to(at::kDouble), e = elev.to(at::kDouble), a = azim.to(at::kDouble);
  const at::Tensor eye = at::stack({r * at::cos(e) * at::cos(a), r * at::sin(e), r * at::cos(e) * at::sin(a)}, 1);
  Cameras cams;
  cams.view = look_at_origin(eye).to(at::kFloat);
  cams.proj = perspective_matrix(options).to(at::kFloat).unsqueeze(0).repeat({r.size(0), 1, 1});
  cams.eye = eye.to(at::kFloat);
  return cams;
}

at::Tensor to_clip_space(const at::Tensor& points, const at::Tensor& mvp) {
  if (points.dim() != 2 || points.size(1) != 3) throw InputError("to_clip_space points must be [V,3]");
  if (mvp.dim() != 3 || mvp.size(1) != 4 || mvp.size(2) != 4) throw InputError("to_clip_space mvp must be [B,4,4]");
  const at::Tensor m = mvp.to(points.scalar_type());
  if (m.requires_grad()) {  // camera gradients: ATen's matmul differentiates both
    const at::Tensor hom = at::cat({points, at::ones({points.size(0), 1}, points.options())}, 1);
    return at::matmul(hom.unsqueeze(0), m.transpose(1, 2));
  }
  return ClipSpaceFunction::apply(points, m);
}

}  // namespace r3m
