#pragma once
/// Picking on the CPU: a ray from the camera through a viewport pixel, cast
/// against the shown snapshot's triangles (a plain loop: a click is rare and
/// 200k faces take a few ms), gives the face under the cursor and its
/// nearest corner. No GL readback, so the frame-loop tests can check it.
#include <array>
#include <cstdint>
#include <optional>

#include <glm/glm.hpp>

#include "app_state.h"
#include "orbit_camera.h"

namespace r3m::viewer {

struct Ray {
  glm::vec3 origin{0.0f}, direction{0.0f, 0.0f, -1.0f};  ///< direction normalized
};

/// The ray through a point of the viewport in normalized device coordinates
/// ([-1,1]^2, y up) for the camera drawn at `aspect`.
Ray camera_ray(const OrbitCamera& camera, float aspect, glm::vec2 ndc);

/// Where a window point (top-left origin, framebuffer pixels) falls in a GL
/// viewport (bottom-left origin) of a framebuffer `fb_height` tall, as NDC;
/// nullopt outside the viewport.
std::optional<glm::vec2> viewport_ndc(const Viewport& viewport, int fb_height, glm::vec2 pixel);

/// The inverse of viewport_ndc for a world point: its window pixel (top-left
/// origin, framebuffer pixels); nullopt behind the camera.
std::optional<glm::vec2> window_pixel(const glm::mat4& view_projection, const Viewport& viewport, int fb_height,
                                      glm::vec3 world);

/// The nearest triangle a ray hits: positions [n,3] and faces [m,3] flat.
struct RayHit {
  std::int64_t face = -1;  ///< -1: no hit
  float distance = 0.0f;   ///< along the ray
  glm::vec3 barycentric{0.0f};
};
RayHit cast_ray(const float* positions, std::size_t vertex_count, const std::int64_t* faces, std::size_t face_count,
                const Ray& ray);

/// What a pick found: the face, its corner nearest to the hit and that
/// vertex's values in the snapshot it was picked on.
struct PickResult {
  std::int64_t iteration = 0;        ///< of the snapshot picked on (the face and corner rows refer to it)
  std::int64_t shown_iteration = 0;  ///< of the snapshot the vertex values come from
  std::int64_t face = -1;
  std::array<std::int64_t, 3> corners{};
  std::array<glm::vec3, 3> corner_positions{};  ///< the face's outline in the view
  std::int64_t vertex = -1;     ///< row in the snapshot
  std::int64_t vertex_id = -1;  ///< stable id (survives remeshing); -1 without ids
  glm::vec3 hit{0.0f};          ///< the point on the face (unit box)
  glm::vec3 position{0.0f};     ///< the vertex (unit box)
  std::array<float, kHeatQuantityCount> heat{};  ///< by HeatQuantity; NaN where the snapshot lacks one
  glm::vec3 color{-1.0f};       ///< stylized color; negative without colors
  bool input = false;           ///< picked on the input (split view's left side)
};

/// Casts `ray` against `snapshot` (its base mesh M when `base`); nullopt on a miss.
std::optional<PickResult> pick(const Snapshot& snapshot, bool base, const Ray& ray);

/// The values of `result.vertex` in `snapshot` (heat, color, position, shown_iteration).
void fill_vertex_values(const Snapshot& snapshot, bool base, PickResult& result);

/// Follows a picked vertex into a newer snapshot by its stable id: false
/// when it was removed (or the snapshot has no ids).
bool follow_pick(const Snapshot& snapshot, bool base, PickResult& result);

}  // namespace r3m::viewer
