#include "pick.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace r3m::viewer {

Ray camera_ray(const OrbitCamera& camera, float aspect, glm::vec2 ndc) {
  const glm::mat4 inverse = glm::inverse(camera.view_projection(aspect));
  const glm::vec4 near = inverse * glm::vec4(ndc, -1.0f, 1.0f), far = inverse * glm::vec4(ndc, 1.0f, 1.0f);
  const glm::vec3 a = glm::vec3(near) / near.w, b = glm::vec3(far) / far.w;
  return {a, glm::normalize(b - a)};
}

std::optional<glm::vec2> viewport_ndc(const Viewport& vp, int fb_height, glm::vec2 pixel) {
  const float top = static_cast<float>(fb_height - vp.y - vp.height);
  const float x = (pixel.x - static_cast<float>(vp.x)) / static_cast<float>(vp.width);
  const float y = (pixel.y - top) / static_cast<float>(vp.height);
  if (x < 0 || x > 1 || y < 0 || y > 1) return std::nullopt;
  return glm::vec2(2 * x - 1, 1 - 2 * y);
}

std::optional<glm::vec2> window_pixel(const glm::mat4& view_projection, const Viewport& vp, int fb_height,
                                      glm::vec3 world) {
  const glm::vec4 clip = view_projection * glm::vec4(world, 1.0f);
  if (clip.w <= 0) return std::nullopt;
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  const float top = static_cast<float>(fb_height - vp.y - vp.height);
  return glm::vec2(static_cast<float>(vp.x) + 0.5f * (ndc.x + 1) * static_cast<float>(vp.width),
                   top + 0.5f * (1 - ndc.y) * static_cast<float>(vp.height));
}

RayHit cast_ray(const float* positions, std::size_t vertex_count, const std::int64_t* faces, std::size_t face_count,
                const Ray& ray) {
  // Moller-Trumbore against every face, both sides (open meshes show their inside).
  RayHit best;
  best.distance = std::numeric_limits<float>::max();
  auto corner = [positions](std::int64_t i) {
    return glm::vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
  };
  for (std::size_t f = 0; f < face_count; ++f) {
    const std::int64_t* c = faces + 3 * f;
    if (c[0] < 0 || c[1] < 0 || c[2] < 0 || static_cast<std::size_t>(std::max({c[0], c[1], c[2]})) >= vertex_count)
      continue;  // a bad index is skipped, not read
    const glm::vec3 p0 = corner(c[0]), e1 = corner(c[1]) - p0, e2 = corner(c[2]) - p0;
    const glm::vec3 h = glm::cross(ray.direction, e2);
    const float det = glm::dot(e1, h);
    if (std::abs(det) < 1e-12f) continue;
    const glm::vec3 s = ray.origin - p0;
    const float u = glm::dot(s, h) / det;
    if (u < 0 || u > 1) continue;
    const glm::vec3 q = glm::cross(s, e1);
    const float v = glm::dot(ray.direction, q) / det;
    if (v < 0 || u + v > 1) continue;
    const float t = glm::dot(e2, q) / det;
    if (t <= 0 || t >= best.distance) continue;
    best = {static_cast<std::int64_t>(f), t, glm::vec3(1 - u - v, u, v)};
  }
  if (best.face < 0) best.distance = 0.0f;
  return best;
}

namespace {

const at::Tensor& shown_positions(const Snapshot& snapshot, bool base) {
  return base && snapshot.base_vertices.defined() ? snapshot.base_vertices : snapshot.vertices;
}

float value_at(const at::Tensor& t, std::int64_t row) {
  return t.defined() && row < t.size(0) ? t[row].item<float>() : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace

std::optional<PickResult> pick(const Snapshot& snapshot, bool base, const Ray& ray) {
  const at::Tensor& vertices = shown_positions(snapshot, base);
  if (!vertices.defined() || !snapshot.faces.defined()) return std::nullopt;
  const at::Tensor p = vertices.to(at::kFloat).contiguous(), f = snapshot.faces.to(at::kLong).contiguous();
  const RayHit hit = cast_ray(p.data_ptr<float>(), static_cast<std::size_t>(p.size(0)), f.data_ptr<std::int64_t>(),
                              static_cast<std::size_t>(f.size(0)), ray);
  if (hit.face < 0) return std::nullopt;
  PickResult r;
  r.iteration = snapshot.iteration;
  r.face = hit.face;
  r.hit = ray.origin + hit.distance * ray.direction;
  const std::int64_t* c = f.data_ptr<std::int64_t>() + 3 * hit.face;
  r.corners = {c[0], c[1], c[2]};
  for (int k = 0; k < 3; ++k) {
    const float* q = p.data_ptr<float>() + 3 * c[k];
    r.corner_positions[k] = glm::vec3(q[0], q[1], q[2]);
  }
  // By distance: on a skewed face the largest barycentric weight can belong to a farther corner.
  float nearest = std::numeric_limits<float>::max();
  for (const std::int64_t v : r.corners) {
    const float* q = p.data_ptr<float>() + 3 * v;
    const float d = glm::length(glm::vec3(q[0], q[1], q[2]) - r.hit);
    if (d < nearest) {
      nearest = d;
      r.vertex = v;
    }
  }
  r.vertex_id = snapshot.ids.defined() ? snapshot.ids[r.vertex].item<std::int64_t>() : -1;
  fill_vertex_values(snapshot, base, r);
  return r;
}

void fill_vertex_values(const Snapshot& snapshot, bool base, PickResult& r) {
  const at::Tensor& vertices = shown_positions(snapshot, base);
  r.position = {value_at(vertices[r.vertex], 0), value_at(vertices[r.vertex], 1), value_at(vertices[r.vertex], 2)};
  const at::Tensor* heat[kHeatQuantityCount] = {&snapshot.mean_length, &snapshot.complexity, &snapshot.ratio,
                                                &snapshot.target_length, &snapshot.relative_length};
  for (int q = 0; q < kHeatQuantityCount; ++q) r.heat[q] = value_at(*heat[q], r.vertex);
  r.color = snapshot.colors.defined() && r.vertex < snapshot.colors.size(0)
                ? glm::vec3(value_at(snapshot.colors[r.vertex], 0), value_at(snapshot.colors[r.vertex], 1),
                            value_at(snapshot.colors[r.vertex], 2))
                : glm::vec3(-1.0f);
  r.shown_iteration = snapshot.iteration;
}

bool follow_pick(const Snapshot& snapshot, bool base, PickResult& r) {
  if (r.vertex_id < 0 || !snapshot.ids.defined()) return false;
  const at::Tensor ids = snapshot.ids.to(at::kLong).contiguous();
  const std::int64_t* id = ids.data_ptr<std::int64_t>();
  for (std::int64_t i = 0; i < ids.numel(); ++i) {
    if (id[i] != r.vertex_id) continue;
    r.vertex = i;
    fill_vertex_values(snapshot, base, r);
    return true;
  }
  return false;
}

}  // namespace r3m::viewer
