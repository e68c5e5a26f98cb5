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
// With friction (DissipationParts::NormalAndTangential) each contact's
// tangential dissipation (Simulation's FrictionSample) is split and binned
// the same way, in a second array: the power density is then the sum of the
// normal and the tangential parts, each also given alone.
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

// What the map holds: the normal dashpot's power alone (frictionless), or
// also the tangential dissipation of friction, apart.
enum class DissipationParts { Normal, NormalAndTangential };

class DissipationMap {
 public:
  DissipationMap() = default;
  // Rings: band_rings over |z| in [0, h] (none for h = 0), cap_rings over
  // the cap latitude. h and R of the mean particle.
  DissipationMap(double q, int band_rings, int cap_rings,
                 DissipationParts parts = DissipationParts::Normal);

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
  // The tangential dissipation of a contact already counted by add()
  // (NormalAndTangential only).
  void add_tangential(int ring, double power) noexcept {
    tangential_[static_cast<std::size_t>(ring)] += power;
  }
  bool tangential() const noexcept { return parts_ == DissipationParts::NormalAndTangential; }
  // One more sample of `particles` particles has been added.
  void end_sample(std::size_t particles) noexcept {
    particle_samples_ += static_cast<double>(particles);
  }

  std::vector<double> power_density() const;             // per ring (normal + tangential)
  std::vector<double> normal_power_density() const;      // per ring, the normal dashpot's
  std::vector<double> tangential_power_density() const;  // per ring; empty without friction
  std::vector<double> contact_density() const;           // per ring
  // Ring bounds for output: kind (0 band, 1 cap) and the range of |z|/h or
  // of the latitude beta (radians).
  std::vector<double> ring_lower() const;
  std::vector<double> ring_upper() const;
  // ring_area(k) for every ring, for output (d^2): what turns a density back
  // into a total, so that readers of output.h5 need not know the formula.
  std::vector<double> ring_areas() const;
  DissipationMesh mesh(int azimuths) const;

  template <class Archive>
  void checkpoint(Archive& ar) {
    // Version 2: the tangential part (frictional runs only; a frictionless
    // map is written as version 1, as before friction existed).
    const int version = io_version_since(ar, "dissipation/version", tangential() ? 2 : 1, 1);
    if (tangential() && version < 2)
      throw CheckpointError(
          "checkpoint dissipation map (version 1) has no tangential part, which this "
          "frictional run's map holds: it was written before the map split the tangential "
          "dissipation");
    ar.io("dissipation/band_rings", band_rings_);
    ar.io("dissipation/cap_rings", cap_rings_);
    ar.io("dissipation/radius", radius_);
    ar.io("dissipation/half_length", half_length_);
    ar.io("dissipation/power", power_);
    ar.io("dissipation/contacts", contacts_);
    ar.io("dissipation/particle_samples", particle_samples_);
    if (tangential()) {
      ar.io("dissipation/tangential_power", tangential_);
      if (ar.loading() && tangential_.size() != power_.size())
        throw CheckpointError("checkpoint dissipation map has " + std::to_string(power_.size()) +
                              " rings but " + std::to_string(tangential_.size()) +
                              " tangential ones");
    }
  }

 private:
  int band_rings_ = 0, cap_rings_ = 0;
  double radius_ = 0.5, half_length_ = 0.0;
  DissipationParts parts_ = DissipationParts::Normal;
  std::vector<double> power_, contacts_;
  std::vector<double> tangential_;  // NormalAndTangential only
  double particle_samples_ = 0.0;
};

}  // namespace rodflow::observe
