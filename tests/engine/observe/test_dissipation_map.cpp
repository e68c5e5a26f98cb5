// The dissipation map: geometry of its rings and mesh, binning, and that it
// changes nothing in the dynamics; with friction, its normal and tangential
// parts.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "observe/dissipation_map.hpp"
#include "sim/shear_run.hpp"
#include "support/prepared_packing.hpp"

namespace rodflow::observe {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DissipationMap, RingAreasAddUpToTheSurface) {
  for (double q : {1.02, 1.5, 3.0}) {
    DissipationMap m(q, 8, 6);
    const double r = 0.5, h = 0.5 * (q - 1.0);
    double total = 0.0;
    for (int k = 0; k < m.rings(); ++k) total += m.ring_area(k);
    EXPECT_NEAR(total, 4.0 * kPi * r * r + 2.0 * kPi * r * 2.0 * h, 1e-12) << q;
  }
}

TEST(DissipationMap, MeshApproximatesTheSurfaceRingByRing) {
  DissipationMap m(2.0, 4, 4);
  const auto mesh = m.mesh(64);
  ASSERT_EQ(mesh.triangles.size(), 3 * mesh.triangle_ring.size());
  std::vector<double> area(static_cast<std::size_t>(m.rings()), 0.0);
  for (std::size_t t = 0; t < mesh.triangle_ring.size(); ++t) {
    const Vec3& a = mesh.vertices[mesh.triangles[3 * t]];
    const Vec3& b = mesh.vertices[mesh.triangles[3 * t + 1]];
    const Vec3& c = mesh.vertices[mesh.triangles[3 * t + 2]];
    area[mesh.triangle_ring[t]] += 0.5 * (b - a).cross(c - a).norm();
  }
  // Flat facets under-estimate curved areas by O((2 pi / 64)^2) and the
  // chords of the meridian by O((pi / 8)^2 / 6) on the caps.
  for (int k = 0; k < m.rings(); ++k) EXPECT_NEAR(area[k] / m.ring_area(k), 1.0, 0.03) << k;
}

TEST(DissipationMap, PointsLandInTheirRings) {
  const double q = 3.0;
  DissipationMap m(q, 10, 9);
  const double h = 0.5 * (q - 1.0);
  const Vec3 u = Vec3::UnitZ(), side = Vec3::UnitX();
  // Band: ring from |s| / h, the same on both halves (mirror symmetry).
  EXPECT_EQ(m.ring_of(0.0, h, u, side), 0);
  EXPECT_EQ(m.ring_of(0.35 * h, h, u, side), 3);
  EXPECT_EQ(m.ring_of(-0.35 * h, h, u, side), 3);
  EXPECT_EQ(m.ring_of(0.999 * h, h, u, side), 9);
  // Caps: latitude from the cap's equator (normal perpendicular to the axis)
  // to the pole (normal along the axis).
  EXPECT_EQ(m.ring_of(h, h, u, side), 10);
  EXPECT_EQ(m.ring_of(h, h, u, u), 18);
  EXPECT_EQ(m.ring_of(-h, h, u, -u), 18);
  const double beta = 0.5 * kPi * 4.5 / 9.0;  // the middle of cap ring 4
  const Vec3 n(std::cos(beta), 0.0, std::sin(beta));
  EXPECT_EQ(m.ring_of(h, h, u, n), 14);
  EXPECT_EQ(m.ring_of(-h, h, u, Vec3(n.x(), n.y(), -n.z())), 14);
  // A particle of another size (polydispersity): relative position counts.
  EXPECT_EQ(m.ring_of(0.35 * 1.2 * h, 1.2 * h, u, side), 3);
}

TEST(DissipationMap, OnOrOffTheDynamicsAreIdenticalAndTheMapHoldsAllTheDissipation) {
  RunParams p;
  p.q = 1.5;
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.2;
  p.strain_average = 0.4;
  p.sample_strain = 0.02;
  ShearRun off(p);
  p.dissipation_map = DissipationMapMode::On;
  ShearRun on(p);
  while (!off.done()) off.advance(100000);
  while (!on.done()) on.advance(100000);
  ASSERT_EQ(off.series().columns, on.series().columns);  // bit for bit
  // Every contact's power is in the map: sum over rings of density * area
  // equals the mean total dissipation per particle.
  const auto& m = on.dissipation_map();
  const auto density = m.power_density();
  double mapped = 0.0;
  for (int k = 0; k < m.rings(); ++k) mapped += density[k] * m.ring_area(k);
  const auto& d = on.series().column("dissipation");
  double mean = 0.0;
  for (double x : d) mean += x;
  mean /= static_cast<double>(d.size()) * static_cast<double>(p.particles);
  EXPECT_GT(mean, 0.0);
  EXPECT_NEAR(mapped, mean, 1e-12 * mean);
}

TEST(DissipationMap, TheTangentialPartIsKeptApartAndAddsToThePowerDensity) {
  DissipationMap m(2.0, 4, 4, DissipationParts::NormalAndTangential);
  ASSERT_TRUE(m.tangential());
  m.add(1, 0.25);
  m.add_tangential(1, 0.5);
  m.add(6, 1.0);
  m.end_sample(10);
  const auto total = m.power_density(), normal = m.normal_power_density();
  const auto tangential = m.tangential_power_density();
  ASSERT_EQ(tangential.size(), total.size());
  EXPECT_DOUBLE_EQ(normal[1], 0.25 / (m.ring_area(1) * 10.0));
  EXPECT_DOUBLE_EQ(tangential[1], 0.5 / (m.ring_area(1) * 10.0));
  EXPECT_DOUBLE_EQ(total[1], 0.75 / (m.ring_area(1) * 10.0));
  EXPECT_DOUBLE_EQ(total[6], 1.0 / (m.ring_area(6) * 10.0));
  EXPECT_EQ(tangential[6], 0.0);
  // add_tangential counts no contact: the contact was counted by add.
  EXPECT_DOUBLE_EQ(m.contact_density()[1], 1.0 / (m.ring_area(1) * 10.0));
  // Frictionless: no tangential part.
  const DissipationMap plain(2.0, 4, 4);
  EXPECT_FALSE(plain.tangential());
  EXPECT_TRUE(plain.tangential_power_density().empty());
}

// A frictional sample step puts each contact's tangential dissipation, half
// on each particle, into the tangential part, and the normal dashpot's into
// the normal part: summed over the rings (density times area, times the
// particles), they are the step's FrictionSample dissipation and the rest
// of last_dissipation(). The second of two evaluations at one configuration
// is measured, so that no pair separates in it (a separating pair's energy
// is in the FrictionSample but has no point on the surface).
TEST(DissipationMap, AFrictionalSampleMapsItsNormalAndTangentialDissipation) {
  Simulation sim = testing::prepared_packing(2.0, 150, 0.1, 0.6, 3, 0.5);
  ASSERT_TRUE(sim.frictional());
  for (int k = 0; k < 2000; ++k) sim.step(false);
  DissipationMap m(2.0, 8, 8, DissipationParts::NormalAndTangential);
  sim.compute_forces(true);
  sim.set_dissipation_map(&m);
  sim.compute_forces(true);
  sim.set_dissipation_map(nullptr);
  const auto n = sim.particles().size();
  m.end_sample(n);
  const auto normal = m.normal_power_density(), tangential = m.tangential_power_density();
  double mapped_n = 0.0, mapped_t = 0.0;
  for (int k = 0; k < m.rings(); ++k) {
    mapped_n += normal[k] * m.ring_area(k) * static_cast<double>(n);
    mapped_t += tangential[k] * m.ring_area(k) * static_cast<double>(n);
  }
  const double d_t = sim.last_friction_sample().dissipation;
  const double d_n = sim.last_dissipation() - d_t;
  EXPECT_GT(d_t, 0.0);
  EXPECT_GT(d_n, 0.0);
  EXPECT_NEAR(mapped_t, d_t, 1e-10 * d_t);
  EXPECT_NEAR(mapped_n, d_n, 1e-10 * (d_n + d_t));
}

}  // namespace
}  // namespace rodflow::observe
