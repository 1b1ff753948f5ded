#pragma once
/// Mathematical constants, defined once (the value of M_PI; float versions rounded from it).

namespace rasor {

constexpr double kPi = 3.14159265358979323846;
constexpr float kPiF = static_cast<float>(kPi);
/// Degrees to radians.
constexpr double kDegToRad = kPi / 180.0;
constexpr float kDegToRadF = kPiF / 180.f;

}  // namespace rasor
