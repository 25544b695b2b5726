#include "r3m/render/rasterize.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

// ---------------------------------------------------------------- validation

std::string shape_of(const at::Tensor& t) {
  std::string s = "[";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? "," : "") + std::to_string(t.size(d));
  return s + "]";
}

// ---------------------------------------------------------------- forward kernel

// Coverage uses fixed-point screen positions (8 sub-pixel bits) and exact
// int64 edge functions: the two faces of a shared edge evaluate exactly
// negated functions, so the top-left rule gives each pixel center to exactly
// one of them. Barycentrics use the unquantized positions (they carry the
// gradients).
constexpr int64_t kSub = 256;
constexpr double kGuardPixels = 262144.0;

template <typename T>
struct FaceSetup {
  T u[3], v[3];       // NDC positions, original vertex order
  T zn[3], inv_w[3];  // NDC depth and 1/w per vertex
  T inv_area;         // 1 / signed NDC area (x2), orientation-independent barycentrics
  int64_t fx[3], fy[3];  // fixed-point screen positions, counter-clockwise order
  int32_t x0, x1, y0, y1;  // inclusive pixel bounding box (rows bottom-up)
  bool valid;
};

struct Frame {
  int64_t h, w;
};

// A vertex's projection, computed once per view and shared by its faces.
template <typename T>
struct VertexSetup {
  T u, v, zn, inv_w;  // NDC position, NDC depth, 1/w
  int64_t fx, fy;     // fixed-point screen position
  bool valid;         // in front of the camera, finite and inside the guard band
};

template <typename T>
void set_up_vertex(VertexSetup<T>& s, const T* c, Frame fr) {
  s.valid = false;
  if (!(c[3] > T(0)) || !std::isfinite(static_cast<double>(c[0] + c[1] + c[2] + c[3]))) return;
  s.inv_w = T(1) / c[3];
  s.u = c[0] * s.inv_w;
  s.v = c[1] * s.inv_w;
  s.zn = c[2] * s.inv_w;
  const double sx = (static_cast<double>(s.u) + 1.0) * 0.5 * static_cast<double>(fr.w);
  const double sy = (static_cast<double>(s.v) + 1.0) * 0.5 * static_cast<double>(fr.h);
  if (std::abs(sx) > kGuardPixels || std::abs(sy) > kGuardPixels) return;
  // Any rounding works as long as a vertex always rounds the same way.
  s.fx = static_cast<int64_t>(std::floor(sx * kSub + 0.5));
  s.fy = static_cast<int64_t>(std::floor(sy * kSub + 0.5));
  s.valid = true;
}

template <typename T>
void set_up_face(FaceSetup<T>& s, const VertexSetup<T>* vertices, const int64_t* face, Frame fr, bool cull) {
  s.valid = false;
  const VertexSetup<T>* corner[3] = {vertices + face[0], vertices + face[1], vertices + face[2]};
  int64_t fx[3], fy[3];
  for (int k = 0; k < 3; ++k) {
    if (!corner[k]->valid) return;
    s.inv_w[k] = corner[k]->inv_w;
    s.u[k] = corner[k]->u;
    s.v[k] = corner[k]->v;
    s.zn[k] = corner[k]->zn;
    fx[k] = corner[k]->fx;
    fy[k] = corner[k]->fy;
  }
  const T area = (s.u[1] - s.u[0]) * (s.v[2] - s.v[0]) - (s.u[2] - s.u[0]) * (s.v[1] - s.v[0]);
  const int64_t area_fixed = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fx[2] - fx[0]) * (fy[1] - fy[0]);
  if (area_fixed == 0 || area == T(0) || (cull && area_fixed < 0)) return;
  const int order[2][3] = {{0, 1, 2}, {0, 2, 1}};
  const int* o = order[area_fixed < 0 ? 1 : 0];
  for (int k = 0; k < 3; ++k) {
    s.fx[k] = fx[o[k]];
    s.fy[k] = fy[o[k]];
  }
  s.inv_area = T(1) / area;
  const int64_t mnx = std::min({fx[0], fx[1], fx[2]}), mxx = std::max({fx[0], fx[1], fx[2]});
  const int64_t mny = std::min({fy[0], fy[1], fy[2]}), mxy = std::max({fy[0], fy[1], fy[2]});
  // Pixel i's center is at i*kSub + kSub/2: the covered centers lie in [ceil, floor].
  auto floor_div = [](int64_t a) { return a >= 0 ? a / kSub : -((-a + kSub - 1) / kSub); };
  auto first = [&](int64_t lo) { return -floor_div(-(lo - kSub / 2)); };
  auto last = [&](int64_t hi) { return floor_div(hi - kSub / 2); };
  const int64_t x0 = std::max<int64_t>(first(mnx), 0), x1 = std::min<int64_t>(last(mxx), fr.w - 1);
  const int64_t y0 = std::max<int64_t>(first(mny), 0), y1 = std::min<int64_t>(last(mxy), fr.h - 1);
  if (x0 > x1 || y0 > y1) return;
  s.x0 = static_cast<int32_t>(x0);
  s.x1 = static_cast<int32_t>(x1);
  s.y0 = static_cast<int32_t>(y0);
  s.y1 = static_cast<int32_t>(y1);
  s.valid = true;
}

// Faces per tile in ascending face order (counting sort), so every tile sees
// its faces in the same order whatever the thread count.
struct Bins {
  std::vector<int64_t> start;  // [tiles + 1]
  std::vector<int64_t> faces;
};

struct TileGrid {
  int64_t size, nx, ny;
};

template <typename T>
Bins bin_faces(const std::vector<FaceSetup<T>>& setup, const TileGrid& g) {
  Bins bins;
  bins.start.assign(g.nx * g.ny + 1, 0);
  auto for_tiles = [&](const FaceSetup<T>& s, auto&& fn) {
    for (int64_t ty = s.y0 / g.size; ty <= s.y1 / g.size; ++ty)
      for (int64_t tx = s.x0 / g.size; tx <= s.x1 / g.size; ++tx) fn(ty * g.nx + tx);
  };
  for (const auto& s : setup)
    if (s.valid) for_tiles(s, [&](int64_t t) { ++bins.start[t + 1]; });
  for (size_t t = 1; t < bins.start.size(); ++t) bins.start[t] += bins.start[t - 1];
  bins.faces.resize(bins.start.back());
  std::vector<int64_t> fill(bins.start.begin(), bins.start.end() - 1);
  for (size_t f = 0; f < setup.size(); ++f)
    if (setup[f].valid) for_tiles(setup[f], [&](int64_t t) { bins.faces[fill[t]++] = static_cast<int64_t>(f); });
  return bins;
}

template <typename T>
struct ViewOut {
  int64_t* face_id;  // [H,W]
  T* bary;           // [H,W,3]
  T* depth;          // [H,W]
};

inline bool top_left(int64_t dx, int64_t dy) { return dy < 0 || (dy == 0 && dx < 0); }

template <typename T>
void raster_face_in_tile(const FaceSetup<T>& s, int64_t f, int64_t tx0, int64_t ty0, int64_t tx1, int64_t ty1,
                         Frame fr, T* zbuf, int64_t* fbuf, int64_t tw) {
  const int64_t x0 = std::max<int64_t>(s.x0, tx0), x1 = std::min<int64_t>(s.x1, tx1);
  const int64_t y0 = std::max<int64_t>(s.y0, ty0), y1 = std::min<int64_t>(s.y1, ty1);
  int64_t ex[3], ey[3], bias[3], ax[3], ay[3];
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    ax[k] = s.fx[a];
    ay[k] = s.fy[a];
    ex[k] = s.fx[b] - s.fx[a];
    ey[k] = s.fy[b] - s.fy[a];
    bias[k] = top_left(ex[k], ey[k]) ? 0 : 1;
  }
  for (int64_t j = y0; j <= y1; ++j) {
    const int64_t py = j * kSub + kSub / 2;
    const T ny = T(2 * j + 1) / T(fr.h) - T(1);
    for (int64_t i = x0; i <= x1; ++i) {
      const int64_t px = i * kSub + kSub / 2;
      bool inside = true;
      for (int k = 0; k < 3 && inside; ++k) inside = ex[k] * (py - ay[k]) - ey[k] * (px - ax[k]) >= bias[k];
      if (!inside) continue;
      const T nx = T(2 * i + 1) / T(fr.w) - T(1);
      T z = 0;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const T bk = ((s.u[a] - nx) * (s.v[b] - ny) - (s.u[b] - nx) * (s.v[a] - ny)) * s.inv_area;
        z += bk * s.zn[k];
      }
      if (!(z >= T(-1) && z <= T(1))) continue;
      const int64_t at = (j - ty0) * tw + (i - tx0);
      if (z < zbuf[at]) {
        zbuf[at] = z;
        fbuf[at] = f;
      }
    }
  }
}

template <typename T>
void write_pixel(const FaceSetup<T>& s, int64_t f, int64_t i, int64_t j, Frame fr, bool persp, ViewOut<T>& out) {
  const int64_t at = (fr.h - 1 - j) * fr.w + i;  // output row 0 is the top
  const T nx = T(2 * i + 1) / T(fr.w) - T(1), ny = T(2 * j + 1) / T(fr.h) - T(1);
  T b[3], q = 0;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, c = (k + 2) % 3;
    b[k] = ((s.u[a] - nx) * (s.v[c] - ny) - (s.u[c] - nx) * (s.v[a] - ny)) * s.inv_area;
    q += b[k] * s.inv_w[k];
  }
  out.face_id[at] = f;
  out.depth[at] = T(1) / q;
  for (int k = 0; k < 3; ++k) out.bary[3 * at + k] = persp ? b[k] * s.inv_w[k] / q : b[k];
}

template <typename T>
void raster_tile(const std::vector<FaceSetup<T>>& setup, const Bins& bins, const TileGrid& g, int64_t t, Frame fr,
                 bool persp, ViewOut<T>& out) {
  const int64_t tx0 = (t % g.nx) * g.size, ty0 = (t / g.nx) * g.size;
  const int64_t tx1 = std::min(tx0 + g.size, fr.w) - 1, ty1 = std::min(ty0 + g.size, fr.h) - 1;
  const int64_t tw = tx1 - tx0 + 1, th = ty1 - ty0 + 1;
  std::vector<T> zbuf(tw * th, std::numeric_limits<T>::infinity());
  std::vector<int64_t> fbuf(tw * th, -1);
  for (int64_t n = bins.start[t]; n < bins.start[t + 1]; ++n) {
    const int64_t f = bins.faces[n];
    raster_face_in_tile(setup[f], f, tx0, ty0, tx1, ty1, fr, zbuf.data(), fbuf.data(), tw);
  }
  for (int64_t j = ty0; j <= ty1; ++j)
    for (int64_t i = tx0; i <= tx1; ++i) {
      const int64_t f = fbuf[(j - ty0) * tw + (i - tx0)];
      if (f >= 0) write_pixel(setup[f], f, i, j, fr, persp, out);
    }
}

template <typename T>
void raster_view(const T* clip, int64_t n_vertices, const int64_t* faces, int64_t n_faces, const RasterizeOptions& o,
                 ViewOut<T> out) {
  const Frame fr{o.height, o.width};
  std::vector<VertexSetup<T>> vertices(n_vertices);
  at::parallel_for(0, n_vertices, 4096, [&](int64_t begin, int64_t end) {
    for (int64_t v = begin; v < end; ++v) set_up_vertex(vertices[v], clip + 4 * v, fr);
  });
  std::vector<FaceSetup<T>> setup(n_faces);
  at::parallel_for(0, n_faces, 4096, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f)
      set_up_face(setup[f], vertices.data(), faces + 3 * f, fr, o.cull_backfaces);
  });
  const TileGrid g{o.tile_size, (o.width + o.tile_size - 1) / o.tile_size, (o.height + o.tile_size - 1) / o.tile_size};
  const Bins bins = bin_faces(setup, g);
  at::parallel_for(0, g.nx * g.ny, 1, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) raster_tile(setup, bins, g, t, fr, o.perspective_correct, out);
  });
}

// ---------------------------------------------------------------- backward kernel

template <typename T>
void bary_backward_pixel(const T* g_in, const T* clip, const int64_t* face, T nx, T ny, bool persp, T* grad) {
  T x[3], y[3], w[3], u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    const T* c = clip + 4 * face[k];
    x[k] = c[0], y[k] = c[1], w[k] = c[3];
    u[k] = x[k] / w[k], v[k] = y[k] / w[k];
  }
  const T area = (u[1] - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (v[1] - v[0]);
  T b[3], g[3], gw[3] = {0, 0, 0}, q = 0;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, c = (k + 2) % 3;
    b[k] = ((u[a] - nx) * (v[c] - ny) - (u[c] - nx) * (v[a] - ny)) / area;
    q += b[k] / w[k];
  }
  if (persp) {  // b'_k = (b_k / w_k) / q
    T s = 0;
    for (int k = 0; k < 3; ++k) s += g_in[k] * b[k] / w[k] / q;
    for (int k = 0; k < 3; ++k) {
      const T dq = (g_in[k] - s) / q;
      g[k] = dq / w[k];
      gw[k] = -dq * b[k] / (w[k] * w[k]);
    }
  } else {
    for (int k = 0; k < 3; ++k) g[k] = g_in[k];
  }
  // Moving vertex k by d moves every barycentric like moving the pixel by -b_k d.
  T gx = 0, gy = 0;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, c = (k + 2) % 3;
    gx += g[k] * (v[a] - v[c]) / area;
    gy += g[k] * (u[c] - u[a]) / area;
  }
  for (int k = 0; k < 3; ++k) {
    const T du = -b[k] * gx, dv = -b[k] * gy;
    T* o = grad + 4 * face[k];
    o[0] += du / w[k];
    o[1] += dv / w[k];
    o[3] += gw[k] - (du * u[k] + dv * v[k]) / w[k];
  }
}

template <typename T>
void raster_backward_view(const T* grad_bary, const T* clip, const int64_t* faces, const int64_t* face_id,
                          const RasterizeOptions& o, T* grad) {
  for (int64_t r = 0; r < o.height; ++r) {
    const int64_t j = o.height - 1 - r;
    const T ny = T(2 * j + 1) / T(o.height) - T(1);
    for (int64_t i = 0; i < o.width; ++i) {
      const int64_t at = r * o.width + i, f = face_id[at];
      if (f < 0) continue;
      const T nx = T(2 * i + 1) / T(o.width) - T(1);
      bary_backward_pixel(grad_bary + 3 * at, clip, faces + 3 * f, nx, ny, o.perspective_correct, grad);
    }
  }
}

// ---------------------------------------------------------------- autograd

class RasterizeFunction : public torch::autograd::Function<RasterizeFunction> {
 public:
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx, const at::Tensor& clip,
                                                const at::Tensor& faces, RasterizeOptions o) {
    RasterOutput r = rasterize_forward(clip, faces, o);
    ctx->save_for_backward({clip, faces, r.face_id});
    ctx->saved_data["h"] = o.height;
    ctx->saved_data["w"] = o.width;
    ctx->saved_data["persp"] = o.perspective_correct;
    ctx->mark_non_differentiable({r.face_id, r.depth});
    return {r.bary, r.face_id, r.depth};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    RasterizeOptions o;
    o.height = ctx->saved_data["h"].toInt();
    o.width = ctx->saved_data["w"].toInt();
    o.perspective_correct = ctx->saved_data["persp"].toBool();
    RasterOutput r;
    r.face_id = saved[2];
    at::Tensor grad_clip = grads[0].defined() ? rasterize_backward(grads[0], saved[0], saved[1], r, o)
                                              : at::zeros_like(saved[0]);
    return {grad_clip, at::Tensor(), at::Tensor()};
  }
};

}  // namespace

void check_raster_inputs(const at::Tensor& clip, const at::Tensor& faces, const RasterizeOptions& o) {
  if (!clip.defined() || clip.dim() != 3 || clip.size(2) != 4)
    throw InputError("clip positions must be float [B,V,4], got " + (clip.defined() ? shape_of(clip) : "none"));
  if (clip.scalar_type() != at::kFloat && clip.scalar_type() != at::kDouble)
    throw InputError("clip positions must be float32 or float64, got " + std::string(c10::toString(clip.scalar_type())));
  if (!faces.defined() || faces.dim() != 2 || faces.size(1) != 3 || faces.scalar_type() != at::kLong)
    throw InputError("faces must be int64 [F,3], got " + (faces.defined() ? shape_of(faces) : "none"));
  if (faces.numel() > 0 && (faces.min().item<int64_t>() < 0 || faces.max().item<int64_t>() >= clip.size(1)))
    throw InputError("faces index vertices outside [0," + std::to_string(clip.size(1)) + ")");
  if (o.height < 1 || o.width < 1 || o.height > 16384 || o.width > 16384)
    throw ConfigError("image size must be in [1,16384] x [1,16384], got " + std::to_string(o.width) + " x " +
                      std::to_string(o.height));
  if (o.tile_size < 1) throw ConfigError("tile size must be >= 1, got " + std::to_string(o.tile_size));
}

RasterOutput rasterize_forward(const at::Tensor& clip_in, const at::Tensor& faces_in, const RasterizeOptions& o) {
  check_raster_inputs(clip_in, faces_in, o);
  const at::Tensor clip = clip_in.detach().contiguous(), faces = faces_in.contiguous();
  const int64_t b = clip.size(0), v = clip.size(1), f = faces.size(0);
  RasterOutput r;
  r.face_id = at::full({b, o.height, o.width}, -1, at::kLong);
  r.bary = at::zeros({b, o.height, o.width, 3}, clip.options());
  r.depth = at::zeros({b, o.height, o.width}, clip.options());
  const int64_t hw = o.height * o.width;
  AT_DISPATCH_FLOATING_TYPES(clip.scalar_type(), "rasterize_forward", [&] {
    auto views = [&](int64_t begin, int64_t end) {
      for (int64_t view = begin; view < end; ++view) {
        ViewOut<scalar_t> out{r.face_id.data_ptr<int64_t>() + view * hw, r.bary.data_ptr<scalar_t>() + view * hw * 3,
                              r.depth.data_ptr<scalar_t>() + view * hw};
        raster_view<scalar_t>(clip.data_ptr<scalar_t>() + view * v * 4, v, faces.data_ptr<int64_t>(), f, o, out);
      }
    };
    // Whole views per thread: face set-up and binning are serial within a
    // view, so splitting one view's tiles across threads scaled badly (the
    // nested parallel_for calls run inline). One view keeps the tile split.
    if (b > 1) {
      at::parallel_for(0, b, 1, views);
    } else {
      views(0, b);
    }
  });
  return r;
}

at::Tensor rasterize_backward(const at::Tensor& grad_bary_in, const at::Tensor& clip_in, const at::Tensor& faces_in,
                              const RasterOutput& raster, const RasterizeOptions& o) {
  const at::Tensor clip = clip_in.detach().contiguous(), faces = faces_in.contiguous();
  const at::Tensor grad_bary = grad_bary_in.to(clip.scalar_type()).contiguous();
  const at::Tensor face_id = raster.face_id.contiguous();
  const int64_t b = clip.size(0), v = clip.size(1), hw = o.height * o.width;
  at::Tensor grad = at::zeros_like(clip);
  AT_DISPATCH_FLOATING_TYPES(clip.scalar_type(), "rasterize_backward", [&] {
    // Views write disjoint slices of grad; each view is summed in pixel order.
    at::parallel_for(0, b, 1, [&](int64_t begin, int64_t end) {
      for (int64_t view = begin; view < end; ++view)
        raster_backward_view<scalar_t>(grad_bary.data_ptr<scalar_t>() + view * hw * 3,
                                       clip.data_ptr<scalar_t>() + view * v * 4, faces.data_ptr<int64_t>(),
                                       face_id.data_ptr<int64_t>() + view * hw, o,
                                       grad.data_ptr<scalar_t>() + view * v * 4);
    });
  });
  return grad;
}

RasterOutput rasterize(const at::Tensor& clip, const at::Tensor& faces, const RasterizeOptions& options) {
  check_raster_inputs(clip, faces, options);
  auto outs = RasterizeFunction::apply(clip, faces, options);
  return {outs[1], outs[0], outs[2]};
}

}  // namespace r3m
