#pragma once
/// Degrees to radians: options and docs speak degrees, cameras radians.
namespace r3m {

inline constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

}  // namespace r3m
