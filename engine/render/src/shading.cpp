#include "r3m/render/shading.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

// Unit normals n = c / (|c| + eps), c = (v1 - v0) x (v2 - v0). A custom op:
// index_select's backward (index_add) is slow on the CPU and its order of
// summation is not ours to fix.
constexpr double kNormalEps = 1e-12;

template <typename T>
void cross3(const T* a, const T* b, T* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

template <typename T>
void edges(const T* v, const int64_t* face, T* e1, T* e2) {
  for (int k = 0; k < 3; ++k) {
    e1[k] = v[3 * face[1] + k] - v[3 * face[0] + k];
    e2[k] = v[3 * face[2] + k] - v[3 * face[0] + k];
  }
}

class FaceNormalsFunction : public torch::autograd::Function<FaceNormalsFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& v_in, const at::Tensor& f_in) {
    const at::Tensor v = v_in.contiguous(), f = f_in.contiguous();
    at::Tensor out = at::empty({f.size(0), 3}, v.options());
    AT_DISPATCH_FLOATING_TYPES(v.scalar_type(), "face_normals", [&] {
      const scalar_t* vp = v.data_ptr<scalar_t>();
      const int64_t* fp = f.data_ptr<int64_t>();
      scalar_t* o = out.data_ptr<scalar_t>();
      at::parallel_for(0, f.size(0), 4096, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
          scalar_t e1[3], e2[3], c[3];
          edges(vp, fp + 3 * i, e1, e2);
          cross3(e1, e2, c);
          const scalar_t len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + scalar_t(kNormalEps);
          for (int k = 0; k < 3; ++k) o[3 * i + k] = c[k] / len;
        }
      });
    });
    ctx->save_for_backward({v, f});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto s = ctx->get_saved_variables();
    const at::Tensor &v = s[0], &f = s[1];
    const at::Tensor g = grads[0].contiguous();
    at::Tensor gv = at::zeros_like(v);
    AT_DISPATCH_FLOATING_TYPES(v.scalar_type(), "face_normals_backward", [&] {
      const scalar_t* vp = v.data_ptr<scalar_t>();
      const int64_t* fp = f.data_ptr<int64_t>();
      const scalar_t* gp = g.data_ptr<scalar_t>();
      scalar_t* o = gv.data_ptr<scalar_t>();
      for (int64_t i = 0; i < f.size(0); ++i) {  // serial: a fixed summation order
        scalar_t e1[3], e2[3], c[3], gc[3], g1[3], g2[3];
        edges(vp, fp + 3 * i, e1, e2);
        cross3(e1, e2, c);
        const scalar_t norm = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        const scalar_t len = norm + scalar_t(kNormalEps);
        const scalar_t* gi = gp + 3 * i;
        const scalar_t dot = gi[0] * c[0] + gi[1] * c[1] + gi[2] * c[2];
        const scalar_t radial = norm > 0 ? dot / (len * len * norm) : scalar_t(0);
        for (int k = 0; k < 3; ++k) gc[k] = gi[k] / len - c[k] * radial;
        cross3(e2, gc, g1);  // dL/de1
        cross3(gc, e1, g2);  // dL/de2
        const int64_t* face = fp + 3 * i;
        for (int k = 0; k < 3; ++k) {
          o[3 * face[0] + k] -= g1[k] + g2[k];
          o[3 * face[1] + k] += g1[k];
          o[3 * face[2] + k] += g2[k];
        }
      }
    });
    return {gv, at::Tensor()};
  }
};

// ---------------------------------------------------------------- fused SH shading

// L(n) and dL/dn for the 9-coefficient basis of sh_lighting.
template <typename T>
T sh_value(const double* c, const T* n, T* grad) {
  const T x = n[0], y = n[1], z = n[2];
  const T k1 = T(0.48860251), k2 = T(1.09254843), k20 = T(0.94617470), k22 = T(0.54627422);
  grad[0] = k1 * T(c[1]) + k2 * (T(c[4]) * y + T(c[7]) * z) + k22 * T(c[8]) * 2 * x;
  grad[1] = k1 * T(c[2]) + k2 * (T(c[4]) * x + T(c[5]) * z) - k22 * T(c[8]) * 2 * y;
  grad[2] = k1 * T(c[3]) + k2 * (T(c[5]) * y + T(c[7]) * x) + k20 * T(c[6]) * 2 * z;
  return T(0.28209479) * T(c[0]) + k1 * (T(c[1]) * x + T(c[2]) * y + T(c[3]) * z) +
         k2 * (T(c[4]) * x * y + T(c[5]) * y * z + T(c[7]) * x * z) + T(c[6]) * (k20 * z * z - T(0.31539157)) +
         k22 * T(c[8]) * (x * x - y * y);
}

struct ShadeParams {
  std::array<double, 3> background;
  ShCoefficients sh;
};

template <typename T>
void rotate(const T* r, const T* n, T* out) {
  for (int i = 0; i < 3; ++i) out[i] = r[3 * i] * n[0] + r[3 * i + 1] * n[1] + r[3 * i + 2] * n[2];
}

template <typename T>
void shade_forward(const T* rgb, const T* nrm, const T* rot, const int64_t* fid, int64_t b, int64_t hw,
                   const ShadeParams& p, T* out) {
  at::parallel_for(0, b * hw, 2048, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      T* o = out + 3 * i;
      if (fid[i] < 0) {
        for (int c = 0; c < 3; ++c) o[c] = T(p.background[c]);
        continue;
      }
      T n[3], dl[3];
      rotate(rot + 9 * (i / hw), nrm + 3 * i, n);
      const T l = sh_value(p.sh.data(), n, dl);
      for (int c = 0; c < 3; ++c) o[c] = std::min(std::max(std::min(std::max(rgb[3 * i + c], T(0)), T(1)) * l, T(0)), T(1));
    }
  });
}

template <typename T>
void shade_backward(const T* g, const T* rgb, const T* nrm, const T* rot, const int64_t* fid, int64_t b, int64_t hw,
                    const ShadeParams& p, T* g_rgb, T* g_nrm) {
  at::parallel_for(0, b * hw, 2048, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      if (fid[i] < 0) continue;
      const T* r = rot + 9 * (i / hw);
      T n[3], dl[3];
      rotate(r, nrm + 3 * i, n);
      const T l = sh_value(p.sh.data(), n, dl);
      T g_l = 0;
      for (int c = 0; c < 3; ++c) {
        const T v = rgb[3 * i + c], cv = std::min(std::max(v, T(0)), T(1)), s = cv * l;
        if (!(s > T(0) && s < T(1))) continue;  // the outer clamp is active
        g_l += g[3 * i + c] * cv;
        if (v > T(0) && v < T(1)) g_rgb[3 * i + c] = g[3 * i + c] * l;
      }
      // n_cam = R n_world, so dL/dn_world = R^T dL/dn_cam.
      for (int k = 0; k < 3; ++k) g_nrm[3 * i + k] = g_l * (r[k] * dl[0] + r[3 + k] * dl[1] + r[6 + k] * dl[2]);
    }
  });
}

class ShadeFunction : public torch::autograd::Function<ShadeFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& rgb_in, const at::Tensor& n_in,
                            const at::Tensor& rot_in, const at::Tensor& fid_in, ShadeParams p) {
    const at::Tensor rgb = rgb_in.contiguous(), n = n_in.contiguous(), fid = fid_in.contiguous();
    const at::Tensor rot = rot_in.to(rgb.scalar_type()).contiguous();
    at::Tensor out = at::empty_like(rgb);
    const int64_t b = rgb.size(0), hw = rgb.size(1) * rgb.size(2);
    AT_DISPATCH_FLOATING_TYPES(rgb.scalar_type(), "shade_sh", [&] {
      shade_forward<scalar_t>(rgb.data_ptr<scalar_t>(), n.data_ptr<scalar_t>(), rot.data_ptr<scalar_t>(),
                              fid.data_ptr<int64_t>(), b, hw, p, out.data_ptr<scalar_t>());
    });
    ctx->save_for_backward({rgb, n, rot, fid});
    ctx->saved_data["bg"] = std::vector<double>(p.background.begin(), p.background.end());
    ctx->saved_data["sh"] = std::vector<double>(p.sh.begin(), p.sh.end());
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto s = ctx->get_saved_variables();
    ShadeParams p;
    const auto bg = ctx->saved_data["bg"].toDoubleVector(), sh = ctx->saved_data["sh"].toDoubleVector();
    std::copy(bg.begin(), bg.end(), p.background.begin());
    std::copy(sh.begin(), sh.end(), p.sh.begin());
    const at::Tensor g = grads[0].contiguous();
    at::Tensor g_rgb = at::zeros_like(s[0]), g_n = at::zeros_like(s[1]);
    const int64_t b = s[0].size(0), hw = s[0].size(1) * s[0].size(2);
    AT_DISPATCH_FLOATING_TYPES(s[0].scalar_type(), "shade_sh_backward", [&] {
      shade_backward<scalar_t>(g.data_ptr<scalar_t>(), s[0].data_ptr<scalar_t>(), s[1].data_ptr<scalar_t>(),
                               s[2].data_ptr<scalar_t>(), s[3].data_ptr<int64_t>(), b, hw, p,
                               g_rgb.data_ptr<scalar_t>(), g_n.data_ptr<scalar_t>());
    });
    return {g_rgb, g_n, at::Tensor(), at::Tensor(), at::Tensor()};
  }
};

}  // namespace

at::Tensor shade_sh(const at::Tensor& rgb, const at::Tensor& normals, const at::Tensor& rotation,
                    const at::Tensor& face_id, const std::array<double, 3>& background,
                    const ShCoefficients& coefficients) {
  if (!rgb.defined() || rgb.dim() != 4 || rgb.size(3) != 3 || !rgb.is_floating_point())
    throw InputError("shade_sh colors must be float [B,H,W,3]");
  if (!normals.defined() || !normals.sizes().equals(rgb.sizes()) || normals.scalar_type() != rgb.scalar_type())
    throw InputError("shade_sh normals must be [B,H,W,3] with the colors' shape and dtype");
  if (!rotation.defined() || rotation.dim() != 3 || rotation.size(0) != rgb.size(0) || rotation.size(1) != 3 ||
      rotation.size(2) != 3)
    throw InputError("shade_sh rotation must be [B,3,3]");
  if (!face_id.defined() || face_id.scalar_type() != at::kLong || face_id.dim() != 3 ||
      face_id.size(0) != rgb.size(0) || face_id.size(1) != rgb.size(1) || face_id.size(2) != rgb.size(2))
    throw InputError("shade_sh face ids must be int64 [B,H,W] matching the colors");
  return ShadeFunction::apply(rgb, normals, rotation.detach(), face_id, ShadeParams{background, coefficients});
}

at::Tensor face_normals(const at::Tensor& vertices, const at::Tensor& faces) {
  if (!vertices.defined() || vertices.dim() != 2 || vertices.size(1) != 3 || !vertices.is_floating_point())
    throw InputError("face_normals vertices must be float [V,3]");
  if (!faces.defined() || faces.dim() != 2 || faces.size(1) != 3 || faces.scalar_type() != at::kLong)
    throw InputError("face_normals faces must be int64 [F,3]");
  if (faces.numel() > 0 && (faces.min().item<int64_t>() < 0 || faces.max().item<int64_t>() >= vertices.size(0)))
    throw InputError("face_normals faces index vertices outside [0," + std::to_string(vertices.size(0)) + ")");
  return FaceNormalsFunction::apply(vertices, faces);
}

at::Tensor sh_lighting(const at::Tensor& normals, const ShCoefficients& c) {
  if (normals.dim() < 1 || normals.size(-1) != 3) throw InputError("sh_lighting normals must be [...,3]");
  const at::Tensor x = normals.select(-1, 0), y = normals.select(-1, 1), z = normals.select(-1, 2);
  // Real SH basis up to band 2 (DIB-R's ordering: x, y, z in band 1).
  at::Tensor l = at::full_like(x, 0.28209479 * c[0]);
  l = l + 0.48860251 * (c[1] * x + c[2] * y + c[3] * z);
  if (c[4] != 0 || c[5] != 0 || c[6] != 0 || c[7] != 0 || c[8] != 0)
    l = l + 1.09254843 * (c[4] * x * y + c[5] * y * z) + c[6] * (0.94617470 * z * z - 0.31539157) +
        c[7] * 1.09254843 * x * z + c[8] * 0.54627422 * (x * x - y * y);
  return l;
}

}  // namespace r3m
