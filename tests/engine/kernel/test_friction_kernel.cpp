// Friction in the production kernels (kernel/pair_pipeline.hpp) and in the
// state of a run (docs/physics.md#friction):
// - the trajectory of a sheared frictional packing (spheres on the rod
//   path, Q = 2 rods) is the same bit for bit from the reference loop, the
//   scalar and the AVX-512 kernel, on 1 and 2 threads, the contact history
//   included, across list rebuilds, locality sorts and Lees-Edwards images;
// - the history survives list rebuilds and renumbering: rebuilding (and
//   sorting) at every step changes the trajectory only at rounding level;
// - a frictional run resumed from a checkpoint equals the uninterrupted run
//   bit for bit, and frictionless checkpoints hold no friction data;
// - the virial, forces and torques of a sample step with tangential forces
//   equal a brute-force sum over all pairs and unfolded images, with the
//   tangential law written out again here from its equations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "geometry/segment_distance.hpp"
#include "kernel/dispatch.hpp"
#include "sim/shear_run.hpp"
#include "support/bit_compare.hpp"
#include "support/memory_archive.hpp"

namespace rodflow {
namespace {

using testing::pair_damping;
using testing::pair_damping_changes_forces;
using testing::same_bits;

RunParams frictional(double q, double mu) {
  RunParams p;
  p.q = q;
  p.particles = 300;
  p.inertial = 0.1;
  p.volume_fraction = 0.6;
  p.friction = mu;
  return p;
}

// A sheared frictional packing under stress control, prepared once per Q
// (q = -1: spheres on the rod path, --rod-path).
const Simulation& sheared(double q) {
  static std::map<double, Simulation> cache;
  if (auto it = cache.find(q); it != cache.end()) return it->second;
  RunParams p = frictional(q < 0.0 ? 1.0 : q, 0.5);
  if (q < 0.0) p.path = PathChoice::Rod;
  ShearRun run(p);
  while (run.phase() == Phase::Prepare) run.advance(10000);
  Simulation sim = run.simulation();
  EXPECT_TRUE(sim.frictional());
  EXPECT_EQ(sim.path(), q == 1.0 ? ShapePath::SpinningSphere : ShapePath::Rod)
      << "frictional spheres spin: their own path, unless the rod path is asked for";
  StepSettings& s = sim.settings_mutable();
  s.control = ShearControl::Stress;
  s.target_pressure = RunParams{}.pressure;
  s.controller_gain = 1.0;
  sim.set_force_backend(ForceBackend::Reference);
  for (int k = 0; k < 1000; ++k) sim.step(false);
  return cache.emplace(q, std::move(sim)).first->second;
}

struct Case {
  double q;
  ForceBackend backend;
  int threads;
  bool pair_damping = false;  // each pair's b from its reduced mass (damping_mass = pair)
};

std::string name_of(const ::testing::TestParamInfo<Case>& info) {
  const std::string q = info.param.q == 1.0  ? "spheres"
                        : info.param.q < 0.0 ? "spheres_rodpath"
                                             : "q2";
  const char* b = info.param.backend == ForceBackend::Scalar ? "scalar" : "avx512";
  return q + "_" + b + "_" + std::to_string(info.param.threads) + "threads" +
         (info.param.pair_damping ? "_pair_damping" : "");
}

// Listed pairs with a history (those in contact at the last step).
std::size_t touching(const Simulation& sim) {
  const auto& h = sim.contact_history();
  std::size_t n = 0;
  for (std::size_t m = 0; m < h.size(); ++m) n += h.x[m] != 0.0 || h.y[m] != 0.0 || h.z[m] != 0.0;
  return n;
}

class FrictionKernel : public ::testing::TestWithParam<Case> {};

TEST_P(FrictionKernel, TrajectoryEqualsTheReferenceBitForBit) {
  const Case c = GetParam();
  if (c.backend == ForceBackend::Avx512 && !kernel::available(kernel::Backend::Avx512))
    GTEST_SKIP() << "this CPU has no AVX-512";
  Simulation ref = sheared(c.q), fast = sheared(c.q);
  fast.set_force_backend(c.backend);
  fast.set_threads(c.threads);
  if (c.pair_damping) {
    EXPECT_TRUE(pair_damping_changes_forces(ref));
    ref.set_pair_damping(pair_damping());
    fast.set_pair_damping(pair_damping());
  }
  const auto builds0 = ref.neighbor_builds();
  EXPECT_GT(touching(ref), ref.particles().size() / 2) << "a frictional dense packing";
  for (int k = 0; k < 1500; ++k) {
    const bool sample = k % 500 == 0;
    ref.step(sample);
    fast.step(sample);
  }
  EXPECT_GT(ref.neighbor_builds(), builds0 + 2) << "the run should rebuild its list";
  if (c.threads > 1) {
    EXPECT_GT(fast.shared_particles(), 0u);
  }
  const auto& a = ref.particles();
  const auto& b = fast.particles();
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.f, b.f));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.ang_mom, b.ang_mom));
  EXPECT_TRUE(same_bits(a.q, b.q));
  EXPECT_TRUE(same_bits(ref.contact_history().x, fast.contact_history().x));
  EXPECT_TRUE(same_bits(ref.contact_history().y, fast.contact_history().y));
  EXPECT_TRUE(same_bits(ref.contact_history().z, fast.contact_history().z));
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  EXPECT_EQ(std::memcmp(&ref.box().ly, &fast.box().ly, sizeof(double)), 0);
  EXPECT_EQ(ref.neighbor_builds(), fast.neighbor_builds());
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (double q : {1.0, 2.0})
    for (ForceBackend b : {ForceBackend::Scalar, ForceBackend::Avx512})
      for (int t : {1, 2}) out.push_back({q, b, t});
  out.push_back({-1.0, ForceBackend::Avx512, 1});
  out.push_back({-1.0, ForceBackend::Scalar, 2});
  // Each pair's b and gamma_t = x_gt b from its reduced mass (spinning
  // spheres and rods: the mass in slot 6 of the velocity records).
  for (double q : {1.0, 2.0})
    for (ForceBackend b : {ForceBackend::Scalar, ForceBackend::Avx512})
      out.push_back({q, b, q == 1.0 ? 2 : 1, true});
  out.push_back({-1.0, ForceBackend::Avx512, 2, true});
  return out;
}
INSTANTIATE_TEST_SUITE_P(Backends, FrictionKernel, ::testing::ValuesIn(cases()), name_of);

// ---------------------------------------------------------------------------
// The history belongs to the contact, not to the list: a run that rebuilds
// its list and renumbers its particles at every step follows the same
// trajectory to rounding (particles matched by their radius, which is
// unique). Had a rebuild lost or misplaced the history, the tangential
// forces would differ by their own size at once.
TEST(FrictionHistory, SurvivesRebuildsAndRenumberingAtEveryStep) {
  for (double q : {1.0, 2.0}) {
    SCOPED_TRACE(q);
    Simulation a = sheared(q), b = sheared(q);
    b.settings_mutable().rebuild_interval = 1;
    b.settings_mutable().sort_interval = 1;
    const auto builds_a = a.neighbor_builds(), builds_b = b.neighbor_builds();
    for (int k = 0; k < 300; ++k) {
      a.step(false);
      b.step(false);
    }
    EXPECT_GE(b.neighbor_builds(), builds_b + 300);
    EXPECT_LT(a.neighbor_builds(), builds_a + 30);
    std::map<double, std::size_t> index;
    for (std::size_t i = 0; i < b.particles().size(); ++i) index[b.particles().radius[i]] = i;
    ASSERT_EQ(index.size(), b.particles().size());
    double worst_x = 0.0, worst_w = 0.0, scale_w = 0.0;
    for (std::size_t i = 0; i < a.particles().size(); ++i) {
      const std::size_t j = index.at(a.particles().radius[i]);
      Vec3 d = a.particles().x[i] - b.particles().x[j];
      a.box().minimum_image(d);
      worst_x = std::max(worst_x, d.norm());
      worst_w = std::max(worst_w, (a.particles().omega[i] - b.particles().omega[j]).norm());
      scale_w = std::max(scale_w, a.particles().omega[i].norm());
    }
    EXPECT_LT(worst_x, 1e-9);
    EXPECT_LT(worst_w, 1e-7 * scale_w);
    // The same contacts carry the same history, up to rounding.
    const auto& la = a.neighbor_list();
    const auto& lb = b.neighbor_list();
    std::map<std::pair<std::size_t, std::size_t>, Vec3> hb;
    for (std::size_t m = 0; m < lb.size(); ++m) {
      const auto& h = b.contact_history();
      hb[{lb.first()[m], lb.second()[m]}] = Vec3(h.x[m], h.y[m], h.z[m]);
    }
    std::size_t matched = 0;
    double worst_xi = 0.0, scale_xi = 0.0;
    for (std::size_t m = 0; m < la.size(); ++m) {
      const auto& h = a.contact_history();
      const Vec3 xa(h.x[m], h.y[m], h.z[m]);
      if (xa.norm() == 0.0) continue;
      std::size_t i = index.at(a.particles().radius[la.first()[m]]);
      std::size_t j = index.at(a.particles().radius[la.second()[m]]);
      const double sign = i < j ? 1.0 : -1.0;  // the pair's order in b
      if (i > j) std::swap(i, j);
      const auto it = hb.find({i, j});
      ASSERT_NE(it, hb.end());
      worst_xi = std::max(worst_xi, (xa - sign * it->second).norm());
      scale_xi = std::max(scale_xi, xa.norm());
      ++matched;
    }
    EXPECT_GT(matched, a.particles().size() / 2);
    EXPECT_LT(worst_xi, 1e-7 * scale_xi);
  }
}

// ---------------------------------------------------------------------------
// Checkpoints.
RunParams small_run(double q) {
  RunParams p;
  p.q = q;
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.3;
  p.strain_average = 0.3;
  p.sample_strain = 0.02;
  p.friction = 0.4;
  return p;
}

TEST(FrictionCheckpoint, ResumedRunIsBitIdenticalToTheUninterruptedOne) {
  for (double q : {1.0, 2.0}) {
    SCOPED_TRACE(q);
    const RunParams p = small_run(q);
    ShearRun probe(p);
    while (probe.phase() == Phase::Prepare) probe.advance(1000);
    const std::uint64_t split = probe.total_steps() + 2345;

    ShearRun whole(p);
    while (!whole.done()) whole.advance(100000);
    ShearRun first(p);
    first.advance(split);
    testing::MemoryArchive ar;
    first.checkpoint(ar);
    ShearRun resumed(p);
    ar.start_loading();
    resumed.checkpoint(ar);
    while (!resumed.done()) resumed.advance(100000);

    const Simulation& a = whole.simulation();
    const Simulation& b = resumed.simulation();
    ASSERT_EQ(whole.total_steps(), resumed.total_steps());
    EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
    EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
    EXPECT_TRUE(same_bits(a.particles().ang_mom, b.particles().ang_mom));
    EXPECT_TRUE(same_bits(a.contact_history().x, b.contact_history().x));
    EXPECT_TRUE(same_bits(a.contact_history().z, b.contact_history().z));
    EXPECT_GT(touching(b), 0u);
    EXPECT_EQ(whole.series().columns, resumed.series().columns);
  }
}

TEST(FrictionCheckpoint, OnlyFrictionalCheckpointsHoldFrictionData) {
  RunParams p = small_run(1.0);
  ShearRun with(p);
  with.advance(500);
  testing::MemoryArchive ar_with;
  with.checkpoint(ar_with);
  p.friction = 0.0;
  ShearRun without(p);
  without.advance(500);
  testing::MemoryArchive ar_without;
  without.checkpoint(ar_without);
  // Six entries: mu_p, k_t, gamma_t and the three history components.
  EXPECT_EQ(ar_with.entries(), ar_without.entries() + 6);
  EXPECT_EQ(without.simulation().path(), ShapePath::Sphere);
  EXPECT_EQ(with.simulation().path(), ShapePath::SpinningSphere);
}

// ---------------------------------------------------------------------------
// The virial with tangential forces against a brute-force sum over all
// pairs and explicitly unfolded images. The tangential law from its
// equations (docs/physics.md#friction), on the engine's history before the
// step: turn xi into the tangent plane keeping its length, add v_t dt,
// F_t = -k_t xi - gamma_t v_t, capped at mu_p max(F_n, 0).
struct Brute {
  Mat3 virial = Mat3::Zero();
  std::vector<Vec3> f, torque;
  std::size_t sliding = 0, sticking = 0, across_y = 0;
  double max_force = 0.0;
};

Brute brute_force(const Simulation& sim) {
  const Particles& p = sim.particles();
  const geometry::ShearedBox& box = sim.box();
  const double k = sim.contact_params().stiffness, b = sim.contact_params().damping;
  const auto& t = sim.friction_params();
  const double gd = sim.settings().gamma_dot, dt = sim.settings().dt;
  // The history by pair (i < j, as listed).
  std::map<std::pair<std::size_t, std::size_t>, Vec3> history;
  const auto& list = sim.neighbor_list();
  for (std::size_t m = 0; m < list.size(); ++m)
    history[{list.first()[m], list.second()[m]}] =
        Vec3(sim.contact_history().x[m], sim.contact_history().y[m], sim.contact_history().z[m]);
  const std::size_t n = p.size();
  Brute out;
  out.f.assign(n, Vec3::Zero());
  out.torque.assign(n, Vec3::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double sum_r = p.radius[i] + p.radius[j];
      for (int ny = -1; ny <= 1; ++ny) {
        for (int nx = -2; nx <= 2; ++nx) {
          for (int nz = -1; nz <= 1; ++nz) {
            const Vec3 xj = p.x[j] + Vec3(nx * box.lx + ny * box.offset, ny * box.ly, nz * box.lz);
            const Vec3 vj = p.v[j] + Vec3(ny * gd * box.ly, 0.0, 0.0);
            const Vec3 r = p.x[i] - xj;
            if (r.norm() >= sum_r + p.half_length[i] + p.half_length[j]) continue;
            const auto cp =
                geometry::closest_points(r, p.u[i], p.half_length[i], p.u[j], p.half_length[j]);
            const double dist = std::sqrt(cp.dist2);
            if (dist >= sum_r) continue;
            const double delta = sum_r - dist;
            const Vec3 nrm = cp.d / dist;
            const Vec3 c = p.x[i] + cp.s * p.u[i] - (p.radius[i] - 0.5 * delta) * nrm;
            const Vec3 vc =
                (p.v[i] + p.omega[i].cross(c - p.x[i])) - (vj + p.omega[j].cross(c - xj));
            const double vn = vc.dot(nrm);
            const Vec3 vt = vc - vn * nrm;
            const double fn = k * delta - b * vn;
            Vec3 xi = history.at({i, j});
            const double len = xi.norm();
            xi -= xi.dot(nrm) * nrm;
            xi = xi.norm() > 0.0 ? Vec3(xi * (len / xi.norm())) : Vec3::Zero();
            xi += vt * dt;
            Vec3 ft = -t.stiffness * xi - t.damping * vt;
            const double limit = t.friction * std::max(fn, 0.0);
            if (ft.norm() > limit) {
              ft *= limit / ft.norm();
              ++out.sliding;
            } else {
              ++out.sticking;
            }
            const Vec3 force = fn * nrm + ft;
            out.f[i] += force;
            out.f[j] -= force;
            out.torque[i] += (c - p.x[i]).cross(force);
            out.torque[j] -= (c - xj).cross(force);
            out.virial += r * force.transpose();
            out.across_y += ny != 0;
            out.max_force = std::max(out.max_force, force.norm());
          }
        }
      }
    }
  }
  return out;
}

TEST(FrictionVirial, SampleStepEqualsBruteForceWithTangentialForces) {
  for (double q : {1.0, -1.0, 2.0}) {
    SCOPED_TRACE(q);
    const Simulation& start = sheared(q);
    const Brute bf = brute_force(start);
    EXPECT_GT(bf.sliding, 5u) << "some contacts slide";
    EXPECT_GT(bf.sticking, 5u) << "some contacts stick";
    EXPECT_GT(bf.across_y, 3u) << "contacts across the Lees-Edwards boundary";
    for (ForceBackend backend : {ForceBackend::Reference, ForceBackend::Auto}) {
      Simulation sim = start;
      sim.set_force_backend(backend);
      sim.compute_forces(true);
      const Mat3 virial = sim.last_stress().contact;
      EXPECT_LE((virial - bf.virial).norm(), 1e-9 * bf.virial.norm()) << "engine\n"
                                                                      << virial << "\nbrute force\n"
                                                                      << bf.virial;
      // With friction the virial of spheres is not symmetric either.
      EXPECT_GT(std::abs(virial(0, 1) - virial(1, 0)), 1e-6 * virial.norm());
      double worst_f = 0.0, worst_t = 0.0, scale_t = 0.0;
      for (std::size_t i = 0; i < bf.f.size(); ++i) {
        worst_f = std::max(worst_f, (sim.particles().f[i] - bf.f[i]).norm());
        worst_t = std::max(worst_t, (sim.particles().torque[i] - bf.torque[i]).norm());
        scale_t = std::max(scale_t, bf.torque[i].norm());
      }
      EXPECT_LE(worst_f, 1e-9 * bf.max_force);
      EXPECT_LE(worst_t, 1e-9 * scale_t);
      // The ordinary step's kernel gives the same forces.
      Simulation plain = start;
      plain.set_force_backend(backend);
      plain.compute_forces(false);
      EXPECT_TRUE(same_bits(plain.particles().f, sim.particles().f));
    }
  }
}

}  // namespace
}  // namespace rodflow
