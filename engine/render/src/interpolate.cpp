#include "r3m/render/interpolate.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <string>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

struct Dims {
  int64_t b, hw, v, c;
  bool per_view;  // attr is [B,V,C] rather than [V,C]
};

Dims check_inputs(const at::Tensor& attr, const RasterOutput& r, const at::Tensor& faces) {
  if (!r.bary.defined() || r.bary.dim() != 4 || r.bary.size(3) != 3)
    throw InputError("interpolate needs raster barycentrics [B,H,W,3]");
  if (!r.face_id.defined() || r.face_id.scalar_type() != at::kLong || r.face_id.dim() != 3)
    throw InputError("interpolate needs raster face ids int64 [B,H,W]");
  if (!attr.defined() || (attr.dim() != 2 && attr.dim() != 3))
    throw InputError("attributes must be [V,C] or [B,V,C], got " + std::to_string(attr.defined() ? attr.dim() : 0) +
                     " dimensions");
  if (attr.scalar_type() != r.bary.scalar_type())
    throw InputError("attributes must have the barycentrics' dtype " + std::string(c10::toString(r.bary.scalar_type())) +
                     ", got " + std::string(c10::toString(attr.scalar_type())));
  const bool per_view = attr.dim() == 3;
  const int64_t b = r.bary.size(0);
  if (per_view && attr.size(0) != b)
    throw InputError("per-view attributes must be [B,V,C] with B = " + std::to_string(b) + " views, got B = " +
                     std::to_string(attr.size(0)));
  const int64_t v = attr.size(per_view ? 1 : 0);
  if (faces.numel() > 0 && faces.max().item<int64_t>() >= v)
    throw InputError("faces index vertices beyond the " + std::to_string(v) + " attribute rows");
  return {b, r.bary.size(1) * r.bary.size(2), v, attr.size(per_view ? 2 : 1), per_view};
}

template <typename T>
void forward_kernel(const T* attr, const T* bary, const int64_t* fid, const int64_t* faces, const Dims& d, T* out) {
  at::parallel_for(0, d.b * d.hw, 2048, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      T* o = out + p * d.c;
      const int64_t f = fid[p];
      if (f < 0) continue;
      const T* a = attr + (d.per_view ? (p / d.hw) * d.v * d.c : 0);
      for (int k = 0; k < 3; ++k) {
        const T* row = a + faces[3 * f + k] * d.c;
        for (int64_t c = 0; c < d.c; ++c) o[c] += bary[3 * p + k] * row[c];
      }
    }
  });
}

template <typename T>
void grad_bary_kernel(const T* grad, const T* attr, const int64_t* fid, const int64_t* faces, const Dims& d, T* gb) {
  at::parallel_for(0, d.b * d.hw, 2048, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      const int64_t f = fid[p];
      if (f < 0) continue;
      const T* a = attr + (d.per_view ? (p / d.hw) * d.v * d.c : 0);
      for (int k = 0; k < 3; ++k) {
        const T* row = a + faces[3 * f + k] * d.c;
        T s = 0;
        for (int64_t c = 0; c < d.c; ++c) s += grad[p * d.c + c] * row[c];
        gb[3 * p + k] = s;
      }
    }
  });
}

// Scatters views [v0,v1) in pixel order into `out` ([V,C]).
template <typename T>
void scatter_views(const T* grad, const T* bary, const int64_t* fid, const int64_t* faces, const Dims& d, int64_t v0,
                   int64_t v1, T* out) {
  for (int64_t p = v0 * d.hw; p < v1 * d.hw; ++p) {
    const int64_t f = fid[p];
    if (f < 0) continue;
    for (int k = 0; k < 3; ++k) {
      T* row = out + faces[3 * f + k] * d.c;
      for (int64_t c = 0; c < d.c; ++c) row[c] += bary[3 * p + k] * grad[p * d.c + c];
    }
  }
}

// Per-view attributes own disjoint gradient slices. Shared ones get one buffer
// per contiguous group of views (as many groups as threads), summed in group
// order: deterministic for a fixed thread count, O(threads * V) memory.
template <typename T>
at::Tensor grad_attr_kernel(const T* grad, const T* bary, const int64_t* fid, const int64_t* faces, const Dims& d,
                            const at::TensorOptions& opts) {
  if (d.per_view) {
    at::Tensor out = at::zeros({d.b, d.v, d.c}, opts);
    T* o = out.data_ptr<T>();
    at::parallel_for(0, d.b, 1, [&](int64_t begin, int64_t end) {
      for (int64_t view = begin; view < end; ++view)
        scatter_views(grad, bary, fid, faces, d, view, view + 1, o + view * d.v * d.c);
    });
    return out;
  }
  const int64_t groups = std::max<int64_t>(1, std::min<int64_t>(d.b, at::get_num_threads()));
  at::Tensor parts = at::zeros({groups, d.v, d.c}, opts);
  T* o = parts.data_ptr<T>();
  at::parallel_for(0, groups, 1, [&](int64_t begin, int64_t end) {
    for (int64_t g = begin; g < end; ++g)
      scatter_views(grad, bary, fid, faces, d, g * d.b / groups, (g + 1) * d.b / groups, o + g * d.v * d.c);
  });
  return groups == 1 ? parts[0] : parts.sum(0);
}

class InterpolateFunction : public torch::autograd::Function<InterpolateFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& attr_in, const at::Tensor& bary_in,
                            const at::Tensor& fid_in, const at::Tensor& faces_in) {
    const at::Tensor attr = attr_in.contiguous(), bary = bary_in.contiguous();
    const at::Tensor fid = fid_in.contiguous(), faces = faces_in.contiguous();
    RasterOutput r{fid, bary, {}};
    const Dims d = check_inputs(attr, r, faces);
    at::Tensor out = at::zeros({d.b, bary.size(1), bary.size(2), d.c}, attr.options());
    AT_DISPATCH_FLOATING_TYPES(attr.scalar_type(), "interpolate", [&] {
      forward_kernel<scalar_t>(attr.data_ptr<scalar_t>(), bary.data_ptr<scalar_t>(), fid.data_ptr<int64_t>(),
                               faces.data_ptr<int64_t>(), d, out.data_ptr<scalar_t>());
    });
    ctx->save_for_backward({attr, bary, fid, faces});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto s = ctx->get_saved_variables();
    const at::Tensor &attr = s[0], &bary = s[1], &fid = s[2], &faces = s[3];
    const at::Tensor grad = grads[0].contiguous();
    const Dims d = check_inputs(attr, RasterOutput{fid, bary, {}}, faces);
    at::Tensor grad_attr, grad_bary = at::zeros_like(bary);
    AT_DISPATCH_FLOATING_TYPES(attr.scalar_type(), "interpolate_backward", [&] {
      const scalar_t* g = grad.data_ptr<scalar_t>();
      grad_bary_kernel<scalar_t>(g, attr.data_ptr<scalar_t>(), fid.data_ptr<int64_t>(), faces.data_ptr<int64_t>(), d,
                                 grad_bary.data_ptr<scalar_t>());
      grad_attr = grad_attr_kernel<scalar_t>(g, bary.data_ptr<scalar_t>(), fid.data_ptr<int64_t>(),
                                             faces.data_ptr<int64_t>(), d, attr.options());
    });
    return {grad_attr, grad_bary, at::Tensor(), at::Tensor()};
  }
};

// ---------------------------------------------------------------- flat gather

class GatherFunction : public torch::autograd::Function<GatherFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& attr_in, const at::Tensor& fid_in) {
    const at::Tensor attr = attr_in.contiguous(), fid = fid_in.contiguous();
    const int64_t n = fid.numel(), c = attr.size(1);
    at::Tensor out = at::zeros({fid.size(0), fid.size(1), fid.size(2), c}, attr.options());
    AT_DISPATCH_FLOATING_TYPES(attr.scalar_type(), "gather_face_attributes", [&] {
      const scalar_t* a = attr.data_ptr<scalar_t>();
      const int64_t* f = fid.data_ptr<int64_t>();
      scalar_t* o = out.data_ptr<scalar_t>();
      at::parallel_for(0, n, 4096, [&](int64_t begin, int64_t end) {
        for (int64_t p = begin; p < end; ++p)
          if (f[p] >= 0)
            for (int64_t k = 0; k < c; ++k) o[p * c + k] = a[f[p] * c + k];
      });
    });
    ctx->save_for_backward({fid});
    ctx->saved_data["faces"] = attr.size(0);
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const at::Tensor fid = ctx->get_saved_variables()[0], grad = grads[0].contiguous();
    const int64_t nf = ctx->saved_data["faces"].toInt(), c = grad.size(3), b = fid.size(0);
    const int64_t hw = fid.size(1) * fid.size(2);
    // One buffer per group of views, summed in group order (as interpolate).
    const int64_t groups = std::max<int64_t>(1, std::min<int64_t>(b, at::get_num_threads()));
    at::Tensor parts = at::zeros({groups, nf, c}, grad.options());
    AT_DISPATCH_FLOATING_TYPES(grad.scalar_type(), "gather_face_attributes_backward", [&] {
      const scalar_t* g = grad.data_ptr<scalar_t>();
      const int64_t* f = fid.data_ptr<int64_t>();
      scalar_t* o = parts.data_ptr<scalar_t>();
      at::parallel_for(0, groups, 1, [&](int64_t begin, int64_t end) {
        for (int64_t gr = begin; gr < end; ++gr)
          for (int64_t p = gr * b / groups * hw; p < (gr + 1) * b / groups * hw; ++p)
            if (f[p] >= 0)
              for (int64_t k = 0; k < c; ++k) o[(gr * nf + f[p]) * c + k] += g[p * c + k];
      });
    });
    return {groups == 1 ? parts[0] : parts.sum(0), at::Tensor()};
  }
};

}  // namespace

at::Tensor gather_face_attributes(const at::Tensor& face_attr, const at::Tensor& face_id) {
  if (!face_attr.defined() || face_attr.dim() != 2 || !face_attr.is_floating_point())
    throw InputError("face attributes must be float [F,C]");
  if (!face_id.defined() || face_id.dim() != 3 || face_id.scalar_type() != at::kLong)
    throw InputError("face ids must be int64 [B,H,W]");
  if (face_id.numel() > 0 && face_id.max().item<int64_t>() >= face_attr.size(0))
    throw InputError("face ids reach beyond the " + std::to_string(face_attr.size(0)) + " face attribute rows");
  return GatherFunction::apply(face_attr, face_id);
}

at::Tensor interpolate(const at::Tensor& attr, const RasterOutput& raster, const at::Tensor& faces) {
  if (!faces.defined() || faces.dim() != 2 || faces.size(1) != 3 || faces.scalar_type() != at::kLong)
    throw InputError("faces must be int64 [F,3]");
  check_inputs(attr, raster, faces);
  return InterpolateFunction::apply(attr, raster.bary, raster.face_id, faces);
}

}  // namespace r3m
