#include "observe/dissipation_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rodflow::observe {

namespace {
constexpr double kPi = std::numbers::pi;
}

DissipationMap::DissipationMap(double q, int band_rings, int cap_rings, DissipationParts parts)
    : band_rings_(q > 1.0 ? band_rings : 0),
      cap_rings_(cap_rings),
      radius_(0.5),
      half_length_(0.5 * (q - 1.0)),
      parts_(parts) {
  power_.assign(static_cast<std::size_t>(rings()), 0.0);
  contacts_.assign(static_cast<std::size_t>(rings()), 0.0);
  if (tangential()) tangential_.assign(static_cast<std::size_t>(rings()), 0.0);
}

int DissipationMap::ring_of(double s, double h_i, const Vec3& axis,
                            const Vec3& outward) const noexcept {
  // Inside the band when the closest axis point is strictly between the
  // ends; on a cap (including its equator) when it is at an end.
  if (band_rings_ > 0 && std::abs(s) < h_i) {
    const int k = static_cast<int>(std::abs(s) / h_i * band_rings_);
    return std::min(k, band_rings_ - 1);
  }
  // Latitude on the cap at the end s = sign(s) h: sin(beta) = m . (+-u).
  const double side = s >= 0.0 ? 1.0 : -1.0;
  const double sin_beta = std::clamp(side * outward.dot(axis), 0.0, 1.0);
  const double beta = std::asin(sin_beta);
  const int k = static_cast<int>(beta / (0.5 * kPi) * cap_rings_);
  return band_rings_ + std::min(k, cap_rings_ - 1);
}

double DissipationMap::ring_area(int ring) const noexcept {
  const double r = radius_;
  if (ring < band_rings_) return 2.0 * (2.0 * kPi * r * half_length_ / band_rings_);
  const int k = ring - band_rings_;
  const double b1 = 0.5 * kPi * k / cap_rings_, b2 = 0.5 * kPi * (k + 1) / cap_rings_;
  return 2.0 * (2.0 * kPi * r * r * (std::sin(b2) - std::sin(b1)));
}

std::vector<double> DissipationMap::power_density() const {
  std::vector<double> out(power_.size(), 0.0);
  for (int k = 0; k < rings(); ++k) {
    const double power = tangential() ? power_[k] + tangential_[k] : power_[k];
    if (particle_samples_ > 0) out[k] = power / (ring_area(k) * particle_samples_);
  }
  return out;
}

std::vector<double> DissipationMap::normal_power_density() const {
  std::vector<double> out(power_.size(), 0.0);
  for (int k = 0; k < rings(); ++k)
    if (particle_samples_ > 0) out[k] = power_[k] / (ring_area(k) * particle_samples_);
  return out;
}

std::vector<double> DissipationMap::tangential_power_density() const {
  std::vector<double> out(tangential_.size(), 0.0);
  for (int k = 0; k < static_cast<int>(tangential_.size()); ++k)
    if (particle_samples_ > 0) out[k] = tangential_[k] / (ring_area(k) * particle_samples_);
  return out;
}

std::vector<double> DissipationMap::contact_density() const {
  std::vector<double> out(contacts_.size(), 0.0);
  for (int k = 0; k < rings(); ++k)
    if (particle_samples_ > 0) out[k] = contacts_[k] / (ring_area(k) * particle_samples_);
  return out;
}

std::vector<double> DissipationMap::ring_lower() const {
  std::vector<double> out;
  for (int k = 0; k < band_rings_; ++k) out.push_back(static_cast<double>(k) / band_rings_);
  for (int k = 0; k < cap_rings_; ++k) out.push_back(0.5 * kPi * k / cap_rings_);
  return out;
}

std::vector<double> DissipationMap::ring_upper() const {
  std::vector<double> out;
  for (int k = 0; k < band_rings_; ++k) out.push_back(static_cast<double>(k + 1) / band_rings_);
  for (int k = 0; k < cap_rings_; ++k) out.push_back(0.5 * kPi * (k + 1) / cap_rings_);
  return out;
}

std::vector<double> DissipationMap::ring_areas() const {
  std::vector<double> out;
  for (int k = 0; k < rings(); ++k) out.push_back(ring_area(k));
  return out;
}

DissipationMesh DissipationMap::mesh(int azimuths) const {
  // The meridian as a polyline from the bottom pole to the top pole; each
  // consecutive pair of circles is joined by 2 triangles per azimuth step.
  struct Circle {
    double z, rho;
    int ring;  // ring of the strip above this circle
  };
  std::vector<Circle> circles;
  const double r = radius_, h = half_length_;
  auto cap_ring = [&](int k) { return band_rings_ + k; };
  // Bottom cap from the pole (beta = pi/2) to its equator.
  for (int k = cap_rings_; k > 0; --k) {
    const double beta = 0.5 * kPi * k / cap_rings_;
    circles.push_back({-h - r * std::sin(beta), r * std::cos(beta), cap_ring(k - 1)});
  }
  // Band from -h to h (rings mirrored about z = 0).
  const int nb = std::max(band_rings_, 0);
  for (int k = 0; k < 2 * nb; ++k) {
    const double z = -h + 2.0 * h * k / (2 * nb);
    const int ring = k < nb ? nb - 1 - k : k - nb;
    circles.push_back({z, r, ring});
  }
  // Top cap from its equator to the pole.
  for (int k = 0; k <= cap_rings_; ++k) {
    const double beta = 0.5 * kPi * k / cap_rings_;
    circles.push_back(
        {h + r * std::sin(beta), r * std::cos(beta), k < cap_rings_ ? cap_ring(k) : -1});
  }
  DissipationMesh m;
  for (const auto& c : circles)
    for (int a = 0; a < azimuths; ++a) {
      const double phi = 2.0 * kPi * a / azimuths;
      m.vertices.emplace_back(c.rho * std::cos(phi), c.rho * std::sin(phi), c.z);
    }
  for (std::size_t c = 0; c + 1 < circles.size(); ++c) {
    for (int a = 0; a < azimuths; ++a) {
      const auto i0 = static_cast<std::uint32_t>(c * azimuths + a);
      const auto i1 = static_cast<std::uint32_t>(c * azimuths + (a + 1) % azimuths);
      const auto j0 = static_cast<std::uint32_t>((c + 1) * azimuths + a);
      const auto j1 = static_cast<std::uint32_t>((c + 1) * azimuths + (a + 1) % azimuths);
      m.triangles.insert(m.triangles.end(), {i0, i1, j1, i0, j1, j0});
      const auto ring = static_cast<std::uint32_t>(circles[c].ring);
      m.triangle_ring.insert(m.triangle_ring.end(), {ring, ring});
    }
  }
  return m;
}

}  // namespace rodflow::observe
