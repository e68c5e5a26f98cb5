// Spherocylinder shape: a cylinder of length 2h capped by two hemispheres of
// radius R. Total length l = 2h + 2R, aspect ratio Q = l / 2R, so that
// h = R (Q - 1). Axis along the body z axis. Units: lengths in mean
// diameters, density rho (default 1), so masses in rho d^3.
#pragma once

#include <cmath>
#include <numbers>

namespace rodflow::shape {

// Half length of the cylindrical part for radius R and aspect ratio Q >= 1.
constexpr double half_length(double radius, double q) noexcept { return radius * (q - 1.0); }

// Volume pi R^2 (2h) + 4/3 pi R^3.
constexpr double volume(double radius, double h) noexcept {
  return std::numbers::pi * radius * radius * (2.0 * h) +
         4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

// Principal moments of inertia about the centre of mass, for density rho.
// Cylinder (mass m_c, length L = 2h): I_par = m_c R^2 / 2,
//   I_perp = m_c (R^2/4 + L^2/12).
// Two hemispheres (total mass m_s, a sphere split in two and moved apart):
//   I_par = 2/5 m_s R^2, I_perp = m_s (2/5 R^2 + L^2/4 + 3 L R / 8).
struct Inertia {
  double parallel;       // about the axis
  double perpendicular;  // about any axis through the centre normal to it
};

constexpr Inertia inertia(double radius, double h, double density = 1.0) noexcept {
  const double r2 = radius * radius;
  const double len = 2.0 * h;
  const double m_c = density * std::numbers::pi * r2 * len;
  const double m_s = density * 4.0 / 3.0 * std::numbers::pi * r2 * radius;
  return {m_c * r2 / 2.0 + 0.4 * m_s * r2,
          m_c * (r2 / 4.0 + len * len / 12.0) +
              m_s * (0.4 * r2 + len * len / 4.0 + 3.0 * len * radius / 8.0)};
}

}  // namespace rodflow::shape
