#include "r3m/render/antialias.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <string>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

// ---------------------------------------------------------------- pair analysis

struct Image {
  int64_t h, w, c;
};

template <typename T>
struct ViewData {
  const T* clip;          // [V,4]
  const int64_t* faces;   // [F,3]
  const int64_t* opp;     // [F,3]
  const int64_t* fid;     // [H,W]
  const T* depth;         // [H,W]
  const T* color;         // [H,W,C]
  int64_t n_vertices, n_faces;
};

// Per-view projections and silhouette flags, computed once per view so that
// the (many) pixel pairs on a dense mesh's interior are rejected by one load;
// the forward keeps them for the backward.
template <typename T>
struct ViewGeometry {
  T* ndc;               // [V,2] x/w, y/w
  uint8_t* silhouette;  // [F] bit k: edge k is a silhouette edge
};

// One silhouette crossing between the centers of pixels a (covered by the
// nearer face) and b: the edge (v1,v2) of that face crosses segment a->b at
// parameter t; the pixel the edge reaches into (target) is blended with the
// other by weight.
template <typename T>
struct Crossing {
  int64_t target, other;
  T weight, sign;        // weight = sign * (t - 1/2)
  int64_t v1, v2;        // vertex rows of the edge
  T ax, ay, bx, by;      // NDC pixel centers
  T ca, cb;              // edge functions at a and b
};

template <typename T>
void ndc_center(int64_t p, const Image& im, T& x, T& y) {
  const int64_t r = p / im.w, i = p % im.w;
  x = T(2 * i + 1) / T(im.w) - T(1);
  y = T(2 * (im.h - 1 - r) + 1) / T(im.h) - T(1);
}

template <typename T>
bool vertex_ndc(const T* clip, int64_t v, T& u, T& y) {
  const T* c = clip + 4 * v;
  if (!(c[3] > T(0))) return false;
  u = c[0] / c[3];
  y = c[1] / c[3];
  return true;
}

template <typename T>
T edge_fn(T u1, T v1, T u2, T v2, T x, T y) {
  return (u1 - x) * (v2 - y) - (u2 - x) * (v1 - y);
}

template <typename T>
void fill_view_geometry(const ViewData<T>& d, const ViewGeometry<T>& g) {
  std::fill(g.ndc, g.ndc + 2 * d.n_vertices, T(0));
  std::vector<int8_t> facing(d.n_faces, 0);
  std::vector<uint8_t> valid(d.n_vertices, 0);
  for (int64_t v = 0; v < d.n_vertices; ++v) valid[v] = vertex_ndc(d.clip, v, g.ndc[2 * v], g.ndc[2 * v + 1]);
  for (int64_t f = 0; f < d.n_faces; ++f) {
    const int64_t* face = d.faces + 3 * f;
    if (!valid[face[0]] || !valid[face[1]] || !valid[face[2]]) continue;
    const T* a = &g.ndc[2 * face[0]];
    const T* b = &g.ndc[2 * face[1]];
    const T* c = &g.ndc[2 * face[2]];
    const T area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    facing[f] = static_cast<int8_t>(area > 0 ? 1 : (area < 0 ? -1 : 0));
  }
  std::fill(g.silhouette, g.silhouette + d.n_faces, uint8_t{0});
  for (int64_t f = 0; f < d.n_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int64_t n = d.opp[3 * f + k];
      // The surface continues across the edge when the neighbour faces the same way.
      if (n < 0 || facing[n] == 0 || facing[n] != facing[f]) g.silhouette[f] |= static_cast<uint8_t>(1 << k);
    }
}

template <typename T>
bool find_crossing(const ViewData<T>& d, const ViewGeometry<T>& g, const Image& im, int64_t p, int64_t q,
                   Crossing<T>& out) {
  const int64_t fp = d.fid[p], fq = d.fid[q];
  if (fp == fq) return false;
  const bool p_front = fq < 0 || (fp >= 0 && d.depth[p] <= d.depth[q]);
  const int64_t a = p_front ? p : q, b = p_front ? q : p, f = d.fid[a];
  if (g.silhouette[f] == 0) return false;
  const int64_t* face = d.faces + 3 * f;
  T u[3], v[3];
  for (int k = 0; k < 3; ++k) u[k] = g.ndc[2 * face[k]], v[k] = g.ndc[2 * face[k] + 1];
  T ax, ay, bx, by;
  ndc_center(a, im, ax, ay);
  ndc_center(b, im, bx, by);
  // The segment leaves the face through the edge with the smallest crossing t.
  int best = -1;
  T best_t = T(2), best_ca = 0, best_cb = 0;
  for (int k = 0; k < 3; ++k) {
    const int i1 = (k + 1) % 3, i2 = (k + 2) % 3;
    const T ca = edge_fn(u[i1], v[i1], u[i2], v[i2], ax, ay), cb = edge_fn(u[i1], v[i1], u[i2], v[i2], bx, by);
    if (ca == cb || (ca >= 0) == (cb >= 0)) continue;
    const T t = ca / (ca - cb);
    if (t < best_t) best = k, best_t = t, best_ca = ca, best_cb = cb;
  }
  if (best < 0 || best_t < T(0) || best_t > T(1) || !(g.silhouette[f] & (1 << best))) return false;
  const bool into_b = best_t >= T(0.5);
  out = {into_b ? b : a, into_b ? a : b, into_b ? best_t - T(0.5) : T(0.5) - best_t, into_b ? T(1) : T(-1),
         face[(best + 1) % 3], face[(best + 2) % 3], ax, ay, bx, by, best_ca, best_cb};
  return true;
}

// Calls fn(crossing) for every silhouette crossing of the view, in pixel order.
template <typename T, typename Fn>
void for_crossings(const ViewData<T>& d, const ViewGeometry<T>& g, const Image& im, Fn&& fn) {
  Crossing<T> x;
  for (int64_t r = 0; r < im.h; ++r)
    for (int64_t i = 0; i < im.w; ++i) {
      const int64_t p = r * im.w + i;
      if (i + 1 < im.w && find_crossing(d, g, im, p, p + 1, x)) fn(x);
      if (r + 1 < im.h && find_crossing(d, g, im, p, p + im.w, x)) fn(x);
    }
}

// ---------------------------------------------------------------- kernels

template <typename T>
void forward_view(const ViewData<T>& d, const ViewGeometry<T>& g, const Image& im, T* out) {
  for_crossings(d, g, im, [&](const Crossing<T>& x) {
    for (int64_t c = 0; c < im.c; ++c)
      out[x.target * im.c + c] += x.weight * (d.color[x.other * im.c + c] - d.color[x.target * im.c + c]);
  });
}

template <typename T>
void chain_to_clip(const T* clip, int64_t v, T du, T dv, T* grad) {
  const T* c = clip + 4 * v;
  const T u = c[0] / c[3], y = c[1] / c[3];
  T* g = grad + 4 * v;
  g[0] += du / c[3];
  g[1] += dv / c[3];
  g[3] -= (du * u + dv * y) / c[3];
}

template <typename T>
void backward_view(const ViewData<T>& d, const ViewGeometry<T>& g, const Image& im, const T* grad_out,
                   T* grad_color, T* grad_clip) {
  for_crossings(d, g, im, [&](const Crossing<T>& x) {
    T dt = 0;
    for (int64_t c = 0; c < im.c; ++c) {
      const T g = grad_out[x.target * im.c + c];
      grad_color[x.target * im.c + c] -= x.weight * g;
      grad_color[x.other * im.c + c] += x.weight * g;
      dt += g * (d.color[x.other * im.c + c] - d.color[x.target * im.c + c]);
    }
    dt *= x.sign;
    const T den = (x.ca - x.cb) * (x.ca - x.cb);
    const T dca = -x.cb / den * dt, dcb = x.ca / den * dt;
    T u1 = 0, v1 = 0, u2 = 0, v2 = 0;
    vertex_ndc(d.clip, x.v1, u1, v1);
    vertex_ndc(d.clip, x.v2, u2, v2);
    // c(X) = (u1 - X)(v2 - Y) - (u2 - X)(v1 - Y), evaluated at a and b.
    const T du1 = dca * (v2 - x.ay) + dcb * (v2 - x.by), dv2 = dca * (u1 - x.ax) + dcb * (u1 - x.bx);
    const T du2 = -(dca * (v1 - x.ay) + dcb * (v1 - x.by)), dv1 = -(dca * (u2 - x.ax) + dcb * (u2 - x.bx));
    chain_to_clip(d.clip, x.v1, du1, dv1, grad_clip);
    chain_to_clip(d.clip, x.v2, du2, dv2, grad_clip);
  });
}

struct Inputs {
  at::Tensor color, clip, fid, depth, faces, opp;
  at::Tensor ndc, silhouette;  // [B,V,2], [B,F] uint8: ViewGeometry per view, filled by the forward
};

Image image_of(const at::Tensor& color) { return {color.size(1), color.size(2), color.size(3)}; }

template <typename T>
ViewData<T> view_data(const Inputs& in, int64_t view) {
  const Image im = image_of(in.color);
  const int64_t hw = im.h * im.w;
  return {in.clip.data_ptr<T>() + view * in.clip.size(1) * 4, in.faces.data_ptr<int64_t>(), in.opp.data_ptr<int64_t>(),
          in.fid.data_ptr<int64_t>() + view * hw, in.depth.data_ptr<T>() + view * hw,
          in.color.data_ptr<T>() + view * hw * im.c, in.clip.size(1), in.faces.size(0)};
}

template <typename T>
ViewGeometry<T> view_geometry(const Inputs& in, int64_t view) {
  return {in.ndc.data_ptr<T>() + view * 2 * in.clip.size(1),
          in.silhouette.data_ptr<uint8_t>() + view * in.faces.size(0)};
}

// Fills in.ndc and in.silhouette.
at::Tensor antialias_forward(Inputs& in) {
  at::Tensor out = in.color.clone();
  const Image im = image_of(in.color);
  const int64_t b = in.color.size(0);
  in.ndc = at::empty({b, in.clip.size(1), 2}, in.clip.options());
  in.silhouette = at::empty({b, in.faces.size(0)}, at::kByte);
  AT_DISPATCH_FLOATING_TYPES(in.color.scalar_type(), "antialias", [&] {
    at::parallel_for(0, b, 1, [&](int64_t begin, int64_t end) {
      for (int64_t view = begin; view < end; ++view) {
        const ViewData<scalar_t> d = view_data<scalar_t>(in, view);
        const ViewGeometry<scalar_t> g = view_geometry<scalar_t>(in, view);
        fill_view_geometry(d, g);
        forward_view(d, g, im, out.data_ptr<scalar_t>() + view * im.h * im.w * im.c);
      }
    });
  });
  return out;
}

std::pair<at::Tensor, at::Tensor> antialias_backward(const Inputs& in, const at::Tensor& grad_out_in) {
  const at::Tensor grad_out = grad_out_in.contiguous();
  at::Tensor grad_color = grad_out.clone(), grad_clip = at::zeros_like(in.clip);
  const Image im = image_of(in.color);
  const int64_t v = in.clip.size(1);
  AT_DISPATCH_FLOATING_TYPES(in.color.scalar_type(), "antialias_backward", [&] {
    // Views own disjoint slices of both gradients: no races, fixed order.
    at::parallel_for(0, in.color.size(0), 1, [&](int64_t begin, int64_t end) {
      for (int64_t view = begin; view < end; ++view) {
        const int64_t off = view * im.h * im.w * im.c;
        backward_view(view_data<scalar_t>(in, view), view_geometry<scalar_t>(in, view), im,
                      grad_out.data_ptr<scalar_t>() + off,
                      grad_color.data_ptr<scalar_t>() + off, grad_clip.data_ptr<scalar_t>() + view * v * 4);
      }
    });
  });
  return {grad_color, grad_clip};
}

class AntialiasFunction : public torch::autograd::Function<AntialiasFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& color, const at::Tensor& clip,
                            const at::Tensor& fid, const at::Tensor& depth, const at::Tensor& faces,
                            const at::Tensor& opp) {
    Inputs in{color.contiguous(), clip.contiguous(), fid.contiguous(), depth.contiguous(), faces.contiguous(),
              opp.contiguous(), {}, {}};
    at::Tensor out = antialias_forward(in);
    ctx->save_for_backward({in.color, in.clip, in.fid, in.depth, in.faces, in.opp, in.ndc, in.silhouette});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto s = ctx->get_saved_variables();
    auto [grad_color, grad_clip] = antialias_backward({s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]}, grads[0]);
    return {grad_color, grad_clip, at::Tensor(), at::Tensor(), at::Tensor(), at::Tensor()};
  }
};

void check_inputs(const at::Tensor& color, const RasterOutput& r, const at::Tensor& clip, const at::Tensor& faces,
                  const EdgeTopology& topo) {
  if (!clip.defined() || clip.dim() != 3 || clip.size(2) != 4 || !clip.is_floating_point())
    throw InputError("antialias clip positions must be float [B,V,4]");
  if (!r.face_id.defined() || r.face_id.dim() != 3 || !r.depth.defined())
    throw InputError("antialias needs the raster's face ids [B,H,W] and depth [B,H,W]");
  if (!color.defined() || color.dim() != 4 || color.size(0) != r.face_id.size(0) ||
      color.size(1) != r.face_id.size(1) || color.size(2) != r.face_id.size(2))
    throw InputError("antialias color must be [B,H,W,C] matching the raster's [B,H,W]");
  if (color.scalar_type() != clip.scalar_type() || r.depth.scalar_type() != clip.scalar_type())
    throw InputError("antialias color, depth and clip positions must share one float dtype");
  if (clip.size(0) != color.size(0)) throw InputError("antialias clip positions and color differ in batch size");
  if (!faces.defined() || faces.dim() != 2 || faces.size(1) != 3 || faces.scalar_type() != at::kLong)
    throw InputError("faces must be int64 [F,3]");
  if (!topo.opposite.defined() || !topo.opposite.sizes().equals(faces.sizes()))
    throw InputError("antialias edge topology must be [F,3] for the same faces (build_edge_topology)");
}

}  // namespace

EdgeTopology build_edge_topology(const at::Tensor& faces_in, int64_t n_vertices) {
  if (!faces_in.defined() || faces_in.dim() != 2 || faces_in.size(1) != 3 || faces_in.scalar_type() != at::kLong)
    throw InputError("faces must be int64 [F,3]");
  const at::Tensor faces = faces_in.contiguous();
  const int64_t nf = faces.size(0);
  const int64_t* f = faces.data_ptr<int64_t>();
  if (nf > 0 && (faces.min().item<int64_t>() < 0 || faces.max().item<int64_t>() >= n_vertices))
    throw InputError("faces index vertices outside [0," + std::to_string(n_vertices) + ")");
  auto lo = [&](int64_t h) { return std::min(f[3 * (h / 3) + (h % 3 + 1) % 3], f[3 * (h / 3) + (h % 3 + 2) % 3]); };
  auto hi = [&](int64_t h) { return std::max(f[3 * (h / 3) + (h % 3 + 1) % 3], f[3 * (h / 3) + (h % 3 + 2) % 3]); };
  // Half-edges bucketed by their smaller vertex (counting sort); partners
  // share the bucket and the larger vertex.
  std::vector<int64_t> start(n_vertices + 1, 0), items(3 * nf);
  for (int64_t h = 0; h < 3 * nf; ++h) ++start[lo(h) + 1];
  for (int64_t i = 0; i < n_vertices; ++i) start[i + 1] += start[i];
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  for (int64_t h = 0; h < 3 * nf; ++h) items[fill[lo(h)]++] = h;
  at::Tensor opp = at::full({nf, 3}, -1, at::kLong);
  int64_t* o = opp.data_ptr<int64_t>();
  for (int64_t vtx = 0; vtx < n_vertices; ++vtx)
    for (int64_t i = start[vtx]; i < start[vtx + 1]; ++i) {
      int64_t partner = -1, matches = 0;
      for (int64_t j = start[vtx]; j < start[vtx + 1]; ++j)
        if (j != i && hi(items[j]) == hi(items[i])) partner = items[j], ++matches;
      if (matches == 1) o[items[i]] = partner / 3;  // boundary (0) and non-manifold (>1) stay -1
    }
  return {opp};
}

at::Tensor antialias(const at::Tensor& color, const RasterOutput& raster, const at::Tensor& clip,
                     const at::Tensor& faces, const EdgeTopology& topology) {
  check_inputs(color, raster, clip, faces, topology);
  return AntialiasFunction::apply(color, clip, raster.face_id, raster.depth.detach(), faces, topology.opposite);
}

}  // namespace r3m
