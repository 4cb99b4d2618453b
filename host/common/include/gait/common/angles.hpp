#pragma once
/// \file
/// Angle units. Everything inside the host stages is in radians; degrees exist only at the edges
/// (OpenSim files, the built-in walk's text, summaries for people).

namespace gait {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegreesPerRadian = 180.0 / kPi;

constexpr double rad_from_deg(double angle_deg) { return angle_deg / kDegreesPerRadian; }
constexpr double deg_from_rad(double angle_rad) { return angle_rad * kDegreesPerRadian; }

}  // namespace gait
