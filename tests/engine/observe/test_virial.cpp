// The contact virial, contact forces, torques, contact count and dissipation
// of a sample step (Simulation::compute_forces(true), last_stress().contact)
// against a brute-force sum over ALL particle pairs and explicitly unfolded
// periodic images, for a sheared dense packing of spheres and of rods
// (Q = 1.05, Q = 2) whose Lees-Edwards offset is non-zero and with contacts
// across every boundary.
//
// The brute force shares nothing with the engine but the particle data: no
// neighbour list, no minimum image, no geometry::closest_points. For each
// pair (i, j), i <= j, it loops over the images of j at
//   x_j + n_x L_x e_x + n_y (offset e_x + L_y e_y) + n_z L_z e_z,
// n_y, n_z in {-1, 0, 1} and n_x in {-2, ..., 2} (the Lees-Edwards shift
// n_y offset, offset in [0, L_x), can need a second L_x), with velocity
// v_j + n_y gamma_dot L_y e_x (sheared_box.hpp). Each physical contact is
// met once (the image of i seen from j is the same contact). The closest
// points come from own_closest_points() below, itself checked against dense
// sampling. Then (docs/physics.md#stress-tensor, contact/normal_contact.hpp)
//   delta = R_i + R_j - |d|,  n = d / |d|,  contact point c midway through
//   the overlap, v_n = (v_i + w_i x (c - x_i) - v_j' - w_j x (c - x_j')) . n,
//   F = (k delta - b v_n) n on i, -F on the image j',
//   virial = sum r (x) F, r = x_i - x_j' the unfolded centre-to-centre vector,
//   dissipation = sum b v_n^2.
// Only the summation order and the closest-point algorithm differ from the
// engine, so the tolerances are round-off: 1e-9 of the norm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "kernel/dispatch.hpp"
#include "sim/shear_run.hpp"
#include "support/prepared_packing.hpp"

namespace rodflow {
namespace {

struct Closest {
  double s, t;  // parameters on segment i and j
  Vec3 d;       // P(s) - Q(t)
  double dist2;
};

// Closest points of P(s) = r + s u_i, s in [-h_i, h_i] and Q(t) = t u_j,
// t in [-h_j, h_j], by enumeration: |d|^2 is a convex quadratic on the
// rectangle, so its minimum is the stationary point of the infinite lines
// when that lies inside, or else lies on an edge, where it is the clamped
// 1D stationary point. The smallest candidate wins. (The engine instead
// clamps twice in sequence, Vega & Lago.)
Closest own_closest_points(const Vec3& r, const Vec3& u_i, double h_i, const Vec3& u_j,
                           double h_j) {
  Closest best{0.0, 0.0, r, r.squaredNorm()};
  const auto consider = [&](double s, double t) {
    const Vec3 d = r + s * u_i - t * u_j;
    const double d2 = d.squaredNorm();
    if (d2 < best.dist2) best = {s, t, d, d2};
  };
  const auto clamp = [](double x, double h) { return std::min(std::max(x, -h), h); };
  consider(0.0, 0.0);
  for (double s : {-h_i, h_i}) consider(s, clamp((r + s * u_i).dot(u_j), h_j));
  for (double t : {-h_j, h_j}) consider(clamp(-(r - t * u_j).dot(u_i), h_i), t);
  const double a = u_i.dot(u_j), det = 1.0 - a * a;
  if (det > 1e-12) {
    const double s = (a * r.dot(u_j) - r.dot(u_i)) / det;
    const double t = (r.dot(u_j) - a * r.dot(u_i)) / det;
    if (std::abs(s) <= h_i && std::abs(t) <= h_j) consider(s, t);
  }
  return best;
}

// The routine above against a dense grid over (s, t): the distance is
// 1-Lipschitz in s and in t (unit axes), so the grid minimum exceeds the true
// minimum by at most half a grid spacing in each parameter.
TEST(OwnClosestPoints, MatchesDenseSampling) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const auto unit = [&] {
    Vec3 u;
    do u = Vec3(uni(gen), uni(gen), uni(gen));
    while (u.squaredNorm() > 1.0 || u.squaredNorm() < 1e-4);
    return Vec3(u.normalized());
  };
  const int grid = 400;
  for (int c = 0; c < 60; ++c) {
    const Vec3 u_i = unit();
    // Every third case (anti)parallel, every fifth end to end along the axis.
    const Vec3 u_j = c % 3 == 0 ? Vec3((c % 2 ? 1.0 : -1.0) * u_i) : unit();
    const double h_i = c % 7 == 0 ? 0.0 : 0.6 * (1.0 + uni(gen));
    const double h_j = 0.6 * (1.0 + uni(gen));
    const Vec3 r = c % 5 == 0 ? Vec3((h_i + h_j + 0.3 + 0.2 * uni(gen)) * u_i)
                              : Vec3(1.5 * Vec3(uni(gen), uni(gen), uni(gen)));
    const Closest got = own_closest_points(r, u_i, h_i, u_j, h_j);
    ASSERT_LE(std::abs(got.s), h_i);
    ASSERT_LE(std::abs(got.t), h_j);
    EXPECT_NEAR((r + got.s * u_i - got.t * u_j - got.d).norm(), 0.0, 1e-14);
    double sampled = 1e300;
    for (int a = 0; a <= grid; ++a) {
      const double s = -h_i + 2.0 * h_i * a / grid;
      for (int b = 0; b <= grid; ++b) {
        const double t = -h_j + 2.0 * h_j * b / grid;
        sampled = std::min(sampled, (r + s * u_i - t * u_j).norm());
      }
    }
    const double dist = std::sqrt(got.dist2);
    EXPECT_LE(dist, sampled + 1e-12) << "case " << c;
    EXPECT_LE(sampled - dist, (h_i + h_j) / grid + 1e-12) << "case " << c;
  }
}

// A dense packing prepared in volume control at phi = 0.6 and sheared for
// 2000 steps or more, until the Lees-Edwards offset is well inside (0, L_x);
// the particles then move relative to the mean flow. Prepared once per Q.
const Simulation& sheared(double q) {
  static std::map<double, Simulation> cache;
  if (auto it = cache.find(q); it != cache.end()) return it->second;
  Simulation sim = testing::prepared_packing(q, 250, 0.1, 0.6, 11);
  for (int k = 0; k < 2000; ++k) sim.step(false);
  // On to an offset away from 0 and L_x (about 10^4 steps per L_x).
  const double lx = sim.box().lx;
  for (int k = 0; k < 40000 && std::abs(sim.box().offset / lx - 0.5) > 0.3; ++k) sim.step(false);
  return cache.emplace(q, std::move(sim)).first->second;
}

struct BruteForce {
  Mat3 virial = Mat3::Zero();
  std::vector<Vec3> f, torque;
  std::vector<int> contacts;  // per particle
  std::uint64_t total = 0, across_y = 0, across_x = 0, across_z = 0;
  double dissipation = 0.0;
  double max_force = 0.0;  // largest single contact force
};

BruteForce brute_force(const Simulation& sim) {
  const Particles& p = sim.particles();
  const geometry::ShearedBox& box = sim.box();
  const double k = sim.contact_params().stiffness, b = sim.contact_params().damping;
  const double gd = sim.settings().gamma_dot;
  const std::size_t n = p.size();
  BruteForce out;
  out.f.assign(n, Vec3::Zero());
  out.torque.assign(n, Vec3::Zero());
  out.contacts.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n; ++j) {
      const double sum_r = p.radius[i] + p.radius[j];
      const double reach = sum_r + p.half_length[i] + p.half_length[j];
      for (int ny = -1; ny <= 1; ++ny) {
        for (int nx = -2; nx <= 2; ++nx) {
          for (int nz = -1; nz <= 1; ++nz) {
            if (i == j && nx == 0 && ny == 0 && nz == 0) continue;
            const Vec3 xj = p.x[j] + Vec3(nx * box.lx + ny * box.offset, ny * box.ly, nz * box.lz);
            const Vec3 vj = p.v[j] + Vec3(ny * gd * box.ly, 0.0, 0.0);
            const Vec3 r = p.x[i] - xj;
            if (r.norm() >= reach) continue;
            const Closest cp =
                own_closest_points(r, p.u[i], p.half_length[i], p.u[j], p.half_length[j]);
            const double dist = std::sqrt(cp.dist2);
            if (dist >= sum_r) continue;
            const double delta = sum_r - dist;
            const Vec3 nrm = cp.d / dist;
            const Vec3 c = p.x[i] + cp.s * p.u[i] - (p.radius[i] - 0.5 * delta) * nrm;
            const Vec3 vci = p.v[i] + p.omega[i].cross(c - p.x[i]);
            const Vec3 vcj = vj + p.omega[j].cross(c - xj);
            const double vn = (vci - vcj).dot(nrm);
            const Vec3 force = (k * delta - b * vn) * nrm;
            out.f[i] += force;
            out.f[j] -= force;
            out.torque[i] += (c - p.x[i]).cross(force);
            out.torque[j] -= (c - xj).cross(force);
            out.virial += r * force.transpose();
            out.dissipation += b * vn * vn;
            ++out.contacts[i];
            ++out.contacts[j];
            ++out.total;
            out.across_y += ny != 0;
            out.across_x += nx != 0;
            out.across_z += nz != 0;
            out.max_force = std::max(out.max_force, force.norm());
          }
        }
      }
    }
  }
  return out;
}

double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  return worst;
}

double max_norm(const std::vector<Vec3>& a) {
  double m = 0.0;
  for (const Vec3& x : a) m = std::max(m, x.norm());
  return m;
}

struct ForceChoice {
  ForceBackend backend;
  int threads;
  const char* name;
};

class Virial : public ::testing::TestWithParam<double> {};

TEST_P(Virial, SampleStepEqualsBruteForceOverAllPairsAndImages) {
  const Simulation& start = sheared(GetParam());
  const BruteForce bf = brute_force(start);
  const geometry::ShearedBox& box = start.box();
  const bool rod = start.path() == ShapePath::Rod;
  EXPECT_EQ(rod, GetParam() != 1.0);

  // The configuration exercises what it should.
  EXPECT_GT(box.offset, 0.1 * box.lx);
  EXPECT_LT(box.offset, 0.9 * box.lx);
  // phi = 0.6 under shear at I = 0.1: a collisional flow, Z of order 2.
  EXPECT_GT(bf.total, start.particles().size() / 2) << "a dense packing";
  EXPECT_GT(bf.across_y, 5u) << "contacts across the Lees-Edwards boundary";
  EXPECT_GT(bf.across_x, 5u);
  EXPECT_GT(bf.across_z, 5u);
  EXPECT_GT(bf.dissipation, 0.0);
  const double tol = 1e-9;
  const double f_scale = bf.max_force;
  const double t_scale = std::max(max_norm(bf.torque), 1e-300);

  std::vector<ForceChoice> setups = {{ForceBackend::Auto, 1, "default"},
                                     {ForceBackend::Auto, 2, "default, 2 threads"},
                                     {ForceBackend::Reference, 1, "reference"},
                                     {ForceBackend::Scalar, 2, "scalar, 2 threads"}};
  if (kernel::available(kernel::Backend::Avx512))
    setups.push_back({ForceBackend::Avx512, 2, "avx512, 2 threads"});
  std::printf(
      "Q %.2f: %zu particles, %llu contacts (%llu across y, %llu across x, %llu across z), "
      "offset / L_x = %.3f\n",
      GetParam(), start.particles().size(), static_cast<unsigned long long>(bf.total),
      static_cast<unsigned long long>(bf.across_y), static_cast<unsigned long long>(bf.across_x),
      static_cast<unsigned long long>(bf.across_z), box.offset / box.lx);
  double worst_virial = 0.0, worst_force = 0.0, worst_torque = 0.0;  // relative
  for (const ForceChoice& setup : setups) {
    SCOPED_TRACE(setup.name);
    Simulation sim = start;
    sim.set_force_backend(setup.backend);
    sim.set_threads(setup.threads);

    // Ordinary step forces (the pair kernel, unless Reference).
    sim.compute_forces(false);
    EXPECT_LE(max_difference(sim.particles().f, bf.f), tol * f_scale);
    if (rod) {
      EXPECT_LE(max_difference(sim.particles().torque, bf.torque), tol * t_scale);
    }

    // Sample step: forces, torques and every measurement.
    sim.compute_forces(true);
    EXPECT_LE(max_difference(sim.particles().f, bf.f), tol * f_scale);
    if (rod) {
      EXPECT_LE(max_difference(sim.particles().torque, bf.torque), tol * t_scale);
    }
    const InstantStress st = sim.last_stress();
    worst_virial = std::max(worst_virial, (st.contact - bf.virial).norm() / bf.virial.norm());
    worst_force = std::max(worst_force, max_difference(sim.particles().f, bf.f) / f_scale);
    if (rod) {
      worst_torque =
          std::max(worst_torque, max_difference(sim.particles().torque, bf.torque) / t_scale);
    }
    EXPECT_LE((st.contact - bf.virial).norm(), tol * bf.virial.norm())
        << "engine\n"
        << st.contact << "\nbrute force\n"
        << bf.virial;
    EXPECT_DOUBLE_EQ(st.volume, box.lx * box.ly * box.lz);
    EXPECT_EQ(sim.last_contact_total(), bf.total);
    for (std::size_t i = 0; i < bf.contacts.size(); ++i)
      ASSERT_EQ(sim.contact_counts()[i], bf.contacts[i]) << "particle " << i;
    EXPECT_NEAR(sim.last_dissipation(), bf.dissipation, tol * bf.dissipation);
  }
  std::printf("  largest relative differences: virial %.1e, force %.1e, torque %.1e\n",
              worst_virial, worst_force, worst_torque);
  // The rods' virial is not symmetric: its antisymmetric part is minus the
  // total contact torque (sum tau = -sum r x F, since r = arm_j - arm_i).
  if (rod) {
    Simulation sim = start;
    sim.compute_forces(true);
    Vec3 total_torque = Vec3::Zero();
    for (const Vec3& t : sim.particles().torque) total_torque += t;
    const Mat3 w = sim.last_stress().contact;
    const Vec3 r_cross_f(w(1, 2) - w(2, 1), w(2, 0) - w(0, 2), w(0, 1) - w(1, 0));
    EXPECT_GT(r_cross_f.norm(), 1e-6 * w.norm()) << "the test should see an asymmetric virial";
    EXPECT_LE((total_torque + r_cross_f).norm(), tol * w.norm());
  }
}

INSTANTIATE_TEST_SUITE_P(SpheresAndRods, Virial, ::testing::Values(1.0, 1.05, 2.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param == 1.0  ? std::string("spheres")
                                  : info.param < 1.5 ? std::string("q1_05")
                                                     : std::string("q2");
                         });

}  // namespace
}  // namespace rodflow
