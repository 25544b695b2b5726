#pragma once
/// Camera view sampling: Text2Mesh's front-view sampler and the paper's three
/// view sets. Seeded and reproducible across platforms (own normal sampler
/// over std::mt19937_64, not std::normal_distribution).
#include <ATen/core/Tensor.h>

#include <cstdint>

namespace r3m {

/// Orbit positions of a batch of views, all [B] float32 (angles in radians).
struct ViewSet {
  at::Tensor azim;    ///< [B] float32 azimuth a
  at::Tensor elev;    ///< [B] float32 elevation e
  at::Tensor radius;  ///< [B] float32 distance to the origin
  bool grey = false;  ///< geometry-only set: render with all vertex colors 0.5
};

/// Text2Mesh's front-view sampler.
struct FrontViewOptions {
  int n_views = 5;           ///< number of views B (>= 1); view 0 is the center
  double center_azim = 0.0;  ///< center azimuth c_a, radians
  double center_elev = 0.0;  ///< center elevation c_e, radians
  double std = 4.0;          ///< spread: elev = c_e + N(0,1) pi/std, azim = c_a + N(0,1) 2 pi/std
  double radius = 1.5;       ///< camera distance of every view
};

/// Views: view 0 at (c_a, c_e), the others Gaussian around it. Throws
/// ConfigError for n_views < 1, std <= 0 or radius <= 0.
ViewSet sample_front_views(const FrontViewOptions& options, std::uint64_t seed);

/// The paper's three render sets (section 3.2): the views each is sampled
/// from, and the loss term it gives (one enum from sampling to log.jsonl).
enum class RenderSetKind {
  Full,   ///< radius 1.5 (FrontViewOptions::radius)
  Local,  ///< radius ~ U(local_min_radius, radius) per view
  Displ,  ///< radii as Local, grey colors (geometry only)
};

/// Every kind, in the order of their loss weights (weight_full, _local, _displ).
constexpr RenderSetKind kRenderSetKinds[] = {RenderSetKind::Full, RenderSetKind::Local, RenderSetKind::Displ};

/// "full", "local", "displ": the loss term's name in IterationLog and log.jsonl.
const char* render_set_name(RenderSetKind kind);

/// Samples one of the paper's sets from the front-view sampler (angles as
/// sample_front_views with the same seed); Local and Displ draw radii in
/// [local_min_radius, options.radius] from a second stream of the seed.
ViewSet sample_view_set(RenderSetKind kind, const FrontViewOptions& options, std::uint64_t seed,
                        double local_min_radius = 1.0);

}  // namespace r3m
