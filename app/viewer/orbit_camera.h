#pragma once
/// The viewport camera: a turntable orbit around a target, in the engine's
/// convention (eye = target + d (cos e cos a, sin e, cos e sin a), up +y), so
/// the optimizer's front view is azimuth/elevation of the config.
#include <glm/glm.hpp>

namespace r3m::viewer {

struct OrbitCamera {
  glm::vec3 target{0.0f};
  float azimuth = 0.0f;     ///< radians
  float elevation = 0.0f;   ///< radians, kept inside (-90, 90) degrees
  float distance = 1.5f;    ///< to the target
  float fov_y_deg = 60.0f;  ///< the optimizer's field of view

  glm::vec3 eye() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
  glm::mat4 view_projection(float aspect) const { return projection(aspect) * view(); }

  /// Left-drag: pixels of mouse motion turn the camera around the target.
  void orbit(float dx_pixels, float dy_pixels);
  /// Right- or shift-drag: moves the target in the view plane so the point
  /// under the cursor follows it.
  void pan(float dx_pixels, float dy_pixels, float viewport_height);
  /// Wheel: each step moves 10 % closer (positive) or farther.
  void zoom(float steps);
  /// Fits a sphere (center, radius) into the view, keeping the direction.
  /// Fits the sphere in a viewport of this width / height: the narrower of
  /// the two fields of view decides (a split view's halves are tall).
  void frame(const glm::vec3& center, float radius, float aspect = 1.0f);
  /// Looks from a direction (degrees), keeping target and distance.
  void look_from(float azimuth_deg, float elevation_deg);
};

}  // namespace r3m::viewer
