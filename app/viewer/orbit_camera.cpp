#include "orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace r3m::viewer {

namespace {
constexpr float kMaxElevation = glm::radians(89.0f);  // the look-at up vector degenerates at the poles
constexpr float kRadiansPerPixel = 0.008f;
constexpr float kNear = 0.01f, kFar = 100.0f;
}  // namespace

glm::vec3 OrbitCamera::eye() const {
  const float ce = std::cos(elevation);
  return target + distance * glm::vec3(ce * std::cos(azimuth), std::sin(elevation), ce * std::sin(azimuth));
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(eye(), target, glm::vec3(0, 1, 0)); }

glm::mat4 OrbitCamera::projection(float aspect) const {
  return glm::perspective(glm::radians(fov_y_deg), std::max(aspect, 1e-3f), kNear, kFar);
}

void OrbitCamera::orbit(float dx_pixels, float dy_pixels) {
  // Dragging right carries the front of the mesh right: the eye moves the other way.
  azimuth += dx_pixels * kRadiansPerPixel;
  elevation = std::clamp(elevation + dy_pixels * kRadiansPerPixel, -kMaxElevation, kMaxElevation);
}

void OrbitCamera::pan(float dx_pixels, float dy_pixels, float viewport_height) {
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]);
  const glm::vec3 up(v[0][1], v[1][1], v[2][1]);
  // World units per pixel at the target's depth.
  const float scale = 2.0f * distance * std::tan(glm::radians(fov_y_deg) / 2) / std::max(viewport_height, 1.0f);
  target += (-dx_pixels * right + dy_pixels * up) * scale;
}

void OrbitCamera::zoom(float steps) { distance = std::clamp(distance * std::pow(0.9f, steps), 0.05f, 50.0f); }

void OrbitCamera::frame(const glm::vec3& center, float radius, float aspect) {
  target = center;
  // The sphere's silhouette fits the narrower field of view with 10 % margin.
  const float half_y = glm::radians(fov_y_deg) / 2;
  const float half_x = std::atan(std::tan(half_y) * std::max(aspect, 1e-3f));
  distance = std::max(radius, 1e-3f) * 1.1f / std::sin(std::min(half_x, half_y));
}

void OrbitCamera::look_from(float azimuth_deg, float elevation_deg) {
  azimuth = glm::radians(azimuth_deg);
  elevation = std::clamp(glm::radians(elevation_deg), -kMaxElevation, kMaxElevation);
}

}  // namespace r3m::viewer
