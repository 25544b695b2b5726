#include "r3m/render/renderer.h"

#include <ATen/ATen.h>

#include <string>

#include "r3m/core/errors.h"
#include "r3m/render/interpolate.h"

namespace r3m {

namespace {

void check_inputs(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                  const Cameras& cams, const RenderOptions& o) {
  if (!vertices.defined() || vertices.dim() != 2 || vertices.size(1) != 3 ||
      (vertices.scalar_type() != at::kFloat && vertices.scalar_type() != at::kDouble))
    throw InputError("render vertices must be float32/float64 [V,3]");
  if (colors.defined() && (colors.dim() != 2 || colors.size(0) != vertices.size(0) || colors.size(1) != 3 ||
                           colors.scalar_type() != vertices.scalar_type()))
    throw InputError("render colors must be [V,3] with the vertices' dtype, V = " + std::to_string(vertices.size(0)));
  if (!cams.view.defined() || !cams.proj.defined() || cams.view.dim() != 3 || cams.view.size(1) != 4 ||
      cams.view.size(2) != 4 || !cams.proj.sizes().equals(cams.view.sizes()))
    throw InputError("render cameras must hold view and proj matrices [B,4,4]");
  if (o.size < 1 || o.size > 16384) throw ConfigError("render size must be in [1,16384], got " + std::to_string(o.size));
  (void)faces;  // checked by the rasterizer
}

// Camera-space face normal per pixel [B,H,W,3]: world normals gathered by face
// id, then rotated; this keeps memory O(B*H*W + F) rather than O(B*F).
at::Tensor pixel_normals(const at::Tensor& vertices, const at::Tensor& faces, const RasterOutput& r,
                         const at::Tensor& view) {
  const at::Tensor world = face_normals(vertices, faces);
  const int64_t b = r.face_id.size(0), h = r.face_id.size(1), w = r.face_id.size(2);
  const at::Tensor n = gather_face_attributes(world, r.face_id).view({b, h * w, 3});
  const at::Tensor rot = view.slice(1, 0, 3).slice(2, 0, 3).to(vertices.scalar_type());
  return at::bmm(n, rot.transpose(1, 2)).view({b, h, w, 3});
}

// Near = white, far = dark, per view over its covered pixels (`mask` [B,H,W,1] bool).
at::Tensor depth_image(const RasterOutput& r, const at::Tensor& mask) {
  const at::Tensor d = r.depth.detach().unsqueeze(-1);
  const at::Tensor big = at::full_like(d, 1e30);
  const at::Tensor lo = at::where(mask, d, big).amin({1, 2, 3}, true);
  const at::Tensor hi = at::where(mask, d, -big).amax({1, 2, 3}, true);
  const at::Tensor g = 1.0 - 0.8 * (d - lo) / (hi - lo).clamp_min(1e-12);
  return g.expand({-1, -1, -1, 3});
}

// A distinct, stable color per face (Knuth's multiplicative hash).
at::Tensor face_id_image(const RasterOutput& r, at::ScalarType dtype) {
  const at::Tensor h = (r.face_id.clamp_min(0) * static_cast<int64_t>(2654435761)).remainder(static_cast<int64_t>(16777216));
  return at::stack({h.remainder(256), h.div(256, "floor").remainder(256), h.div(65536, "floor")}, -1).to(dtype) / 255.0;
}

at::Tensor shade(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors, const Cameras& cams,
                 const RenderOptions& o, const RasterOutput& r, const at::Tensor& mask) {
  switch (o.mode) {
    case RenderMode::Shaded: {  // composited already: one fused pass instead of ~12 tensor ops
      const at::Tensor c = colors.defined() ? colors : at::full({vertices.size(0), 3}, 0.5, vertices.options());
      const at::Tensor world = gather_face_attributes(face_normals(vertices, faces), r.face_id);
      const at::Tensor rot = cams.view.slice(1, 0, 3).slice(2, 0, 3);
      return shade_sh(interpolate(c, r, faces), world, rot, r.face_id, o.background, o.sh);
    }
    case RenderMode::Normals:
      return pixel_normals(vertices, faces, r, cams.view) * 0.5 + 0.5;
    case RenderMode::Depth:
      return depth_image(r, mask);
    case RenderMode::FaceId:
      return face_id_image(r, vertices.scalar_type());
  }
  throw ConfigError("unknown render mode");
}

}  // namespace

RenderResult render(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                    const Cameras& cameras, const RenderOptions& o, const std::optional<EdgeTopology>& topology) {
  check_inputs(vertices, faces, colors, cameras, o);
  const at::Tensor clip = to_clip_space(vertices, cameras.mvp());
  RasterizeOptions ro;
  ro.height = ro.width = o.size;
  ro.cull_backfaces = o.cull_backfaces;
  ro.perspective_correct = o.perspective_correct;
  RenderResult result;
  result.raster = rasterize(clip, faces, ro);
  const RasterOutput& r = result.raster;
  const at::Tensor mask = (r.face_id >= 0).unsqueeze(-1);
  const at::Tensor bg = at::tensor({o.background[0], o.background[1], o.background[2]}, at::kDouble)
                            .to(vertices.scalar_type());
  at::Tensor img = shade(vertices, faces, colors, cameras, o, r, mask);
  if (o.mode != RenderMode::Shaded) img = at::where(mask, img, bg);
  const bool differentiable = o.mode == RenderMode::Shaded || o.mode == RenderMode::Normals;
  if (o.antialias && differentiable) {
    const EdgeTopology topo = topology ? *topology : build_edge_topology(faces, vertices.size(0));
    // A corner pixel can be blended from several sides; keep the result in range.
    img = antialias(img, r, clip, faces, topo).clamp(0, 1);
  }
  result.image = img.permute({0, 3, 1, 2}).contiguous();
  return result;
}

}  // namespace r3m
