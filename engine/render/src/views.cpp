#include "r3m/render/views.h"

#include <ATen/ATen.h>

#include <cmath>
#include <random>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

// Box-Muller over mt19937_64: same numbers on every platform, unlike
// std::normal_distribution whose algorithm is implementation-defined.
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
};

void check_front(const FrontViewOptions& o) {
  if (o.n_views < 1) throw ConfigError("number of views must be >= 1, got " + std::to_string(o.n_views));
  if (!(o.std > 0.0)) throw ConfigError("view spread std must be > 0, got " + std::to_string(o.std));
  if (!(o.radius > 0.0)) throw ConfigError("camera radius must be > 0, got " + std::to_string(o.radius));
}

at::Tensor to_tensor(const std::vector<float>& v) {
  return at::from_blob(const_cast<float*>(v.data()), {static_cast<int64_t>(v.size())}, at::kFloat).clone();
}

}  // namespace

ViewSet sample_front_views(const FrontViewOptions& o, std::uint64_t seed) {
  check_front(o);
  NormalStream rng(seed);
  std::vector<float> elev(o.n_views), azim(o.n_views), radius(o.n_views, static_cast<float>(o.radius));
  elev[0] = static_cast<float>(o.center_elev);
  azim[0] = static_cast<float>(o.center_azim);
  // Text2Mesh draws all elevations, then all azimuths.
  for (int i = 1; i < o.n_views; ++i) elev[i] = static_cast<float>(o.center_elev + rng.normal() * M_PI / o.std);
  for (int i = 1; i < o.n_views; ++i) azim[i] = static_cast<float>(o.center_azim + rng.normal() * 2.0 * M_PI / o.std);
  return {to_tensor(azim), to_tensor(elev), to_tensor(radius), false};
}

const char* render_set_name(RenderSetKind kind) {
  constexpr const char* names[] = {"full", "local", "displ"};  // in enumerator order
  return names[static_cast<int>(kind)];
}

ViewSet sample_view_set(RenderSetKind kind, const FrontViewOptions& o, std::uint64_t seed, double local_min_radius) {
  ViewSet set = sample_front_views(o, seed);
  if (kind == RenderSetKind::Full) return set;
  if (!(local_min_radius > 0.0 && local_min_radius <= o.radius))
    throw ConfigError("local view radius range must satisfy 0 < min <= radius, got min " +
                      std::to_string(local_min_radius) + ", radius " + std::to_string(o.radius));
  NormalStream rng(seed ^ 0x9e3779b97f4a7c15ULL);  // a second, independent stream of the same seed
  std::vector<float> radius(o.n_views);
  for (auto& r : radius) r = static_cast<float>(local_min_radius + (o.radius - local_min_radius) * rng.uniform());
  set.radius = to_tensor(radius);
  set.grey = kind == RenderSetKind::Displ;
  return set;
}

}  // namespace r3m
