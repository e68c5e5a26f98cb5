// Dissipation map (docs/physics.md#dissipation-map, paper Fig. 4): where on the particle surface
// the contacts dissipate. Each contact's dissipative power b v_n^2 is split
// half and half between the two particles and binned at the contact's point
// on each particle's surface, in the particle's own frame (axis = body z).
//
// The shape is invariant under rotations about its axis and under the
// mirror z -> -z, and the paper turns every particle into one canonical
// orientation, so the map is symmetrised over those symmetries: the bins
// are rings of the half meridian, from the middle of the cylindrical band
// (|z| = 0) to the band's edge (|z| = h), then over the hemispherical cap
// from its equator (latitude beta = 0) to the pole (beta = pi/2). A
// triangular mesh of the whole surface (for rendering) takes each
// triangle's value from its ring.
//
// Values are per unit area of the mean particle (R = 1/2, h = (Q-1)/2)
// and per particle: power density in k d^2 / sqrt(rho d^3 / k) / d^2,
// contact density in contacts / d^2, averaged over samples.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/vec.hpp"
#include "system/archive.hpp"

namespace rodflow::observe {

struct DissipationMesh {
  std::vector<Vec3> vertices;                // body frame, mean particle
  std::vector<std::uint32_t> triangles;      // 3 vertex indices each
  std::vector<std::uint32_t> triangle_ring;  // ring of each triangle
};

class DissipationMap {
 public:
  DissipationMap() = default;
  // Rings: band_rings over |z| in [0, h] (none for h = 0), cap_rings over
  // the cap latitude. h and R of the mean particle.
  DissipationMap(double aspect_ratio, int band_rings, int cap_rings);

  int rings() const noexcept { return band_rings_ + cap_rings_; }
  // Ring of a surface point given by its axis parameter s in [-h_i, h_i] of
  // particle i (half length h_i) and the outward surface normal m (unit).
  int ring_of(double s, double h_i, const Vec3& axis, const Vec3& outward) const noexcept;
  // Area of a ring (both halves of the meridian, all azimuths), mean particle.
  double ring_area(int ring) const noexcept;

  void add(int ring, double power) noexcept {
    power_[static_cast<std::size_t>(ring)] += power;
    contacts_[static_cast<std::size_t>(ring)] += 1.0;
  }
  // One more sample of `particles` particles has been added.
  void end_sample(std::size_t particles) noexcept {
    particle_samples_ += static_cast<double>(particles);
  }

  std::vector<double> power_density() const;    // per ring
  std::vector<double> contact_density() const;  // per ring
  // Ring bounds for output: kind (0 band, 1 cap) and the range of |z|/h or
  // of the latitude beta (radians).
  std::vector<double> ring_lower() const;
  std::vector<double> ring_upper() const;
  DissipationMesh mesh(int azimuths) const;

  template <class Archive>
  void checkpoint(Archive& ar) {
    io_version(ar, "dissipation/version", 1);
    ar.io("dissipation/band_rings", band_rings_);
    ar.io("dissipation/cap_rings", cap_rings_);
    ar.io("dissipation/radius", radius_);
    ar.io("dissipation/half_length", half_length_);
    ar.io("dissipation/power", power_);
    ar.io("dissipation/contacts", contacts_);
    ar.io("dissipation/particle_samples", particle_samples_);
  }

 private:
  int band_rings_ = 0, cap_rings_ = 0;
  double radius_ = 0.5, half_length_ = 0.0;
  std::vector<double> power_, contacts_;
  double particle_samples_ = 0.0;
};

}  // namespace rodflow::observe
