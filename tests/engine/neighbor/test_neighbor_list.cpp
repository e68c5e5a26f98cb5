// Tests of neighbor::VerletList and of the Lees-Edwards handling around it.
//
// Every expectation is an independent brute force written here:
//  1. the Verlet list equals all pairs within R_i + R_j + skin, found by
//     looping over the periodic / Lees-Edwards images explicitly (not
//     through ShearedBox::minimum_image), in dilute, dense, sheared,
//     strained, small (all-pairs) and big (cell) boxes;
//  2. the forces and torques of Simulation equal those of an explicitly
//     unfolded system (periodic images replicated, image velocities shifted
//     by n_y gamma_dot L_y), summed by all pairs;
//  3. during a sheared run with a changing L_y the list always holds every
//     pair in contact, equals the brute force right after each rebuild, and
//     is rebuilt rarely;
//  4. each term of the list's validity bound (Lees-Edwards offset,
//     translation, change of L_y, rotation) alone keeps a pair that comes into
//     contact listed.
//
// Image lattice: the image (n_x, n_y, n_z) of a point x is
//   x + n_x L_x x_hat + n_y (offset, L_y, 0) + n_z L_z z_hat,
// moving at v + n_y gamma_dot L_y x_hat. With offset in [0, L_x), the x shift
// n_x L_x + n_y offset reaches up to 2 L_x, so n_x runs over -2..2 (with only
// -1..1 an offset near L_x misses the nearest image of particles near the x
// faces); n_y and n_z run over -1..1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "contact/normal_contact.hpp"
#include "geometry/segment_distance.hpp"
#include "geometry/sheared_box.hpp"
#include "integrate/free_rotation.hpp"
#include "neighbor/verlet_list.hpp"
#include "sim/packing.hpp"
#include "sim/simulation.hpp"
#include "system/particles.hpp"
#include "system/random.hpp"

namespace rodflow {
namespace {

using geometry::ShearedBox;
using Pair = std::pair<std::uint32_t, std::uint32_t>;
using PairSet = std::set<Pair>;

constexpr int kImageX = 2;  // n_x in [-kImageX, kImageX], see the header comment
constexpr double kPolydispersity = 0.1;

// Translation of image (nx, ny, nz).
Vec3 image_shift(const ShearedBox& box, int nx, int ny, int nz) {
  return {nx * box.lx + ny * box.offset, ny * box.ly, nz * box.lz};
}

// Smallest squared axis-segment distance between i and any image of j
// (i != j), or between i and its own images other than itself (i == j).
// Images whose centre distance is at least `centre_cut` are skipped: their
// segment distance is at least centre_cut - h_i - h_j.
double smallest_dist2(const Particles& p, const ShearedBox& box, std::uint32_t i, std::uint32_t j,
                      double centre_cut) {
  double best = std::numeric_limits<double>::infinity();
  const Vec3 r0 = p.x[i] - p.x[j];
  for (int ny = -1; ny <= 1; ++ny) {
    const double dy = r0.y() - ny * box.ly;
    if (std::abs(dy) >= centre_cut) continue;
    for (int nz = -1; nz <= 1; ++nz) {
      const double dz = r0.z() - nz * box.lz;
      if (std::abs(dz) >= centre_cut) continue;
      for (int nx = -kImageX; nx <= kImageX; ++nx) {
        if (i == j && nx == 0 && ny == 0 && nz == 0) continue;
        const double dx = r0.x() - (nx * box.lx + ny * box.offset);
        if (std::abs(dx) >= centre_cut) continue;
        const Vec3 r(dx, dy, dz);
        if (r.squaredNorm() >= centre_cut * centre_cut) continue;
        const auto c =
            geometry::closest_points(r, p.u[i], p.half_length[i], p.u[j], p.half_length[j]);
        best = std::min(best, c.dist2);
      }
    }
  }
  return best;
}

// All pairs i < j whose smallest segment distance is below R_i + R_j + skin.
PairSet brute_force_pairs(const Particles& p, const ShearedBox& box, double skin) {
  PairSet out;
  const auto n = static_cast<std::uint32_t>(p.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double reach = p.radius[i] + p.radius[j] + skin;
      const double cut = reach + p.half_length[i] + p.half_length[j];
      if (smallest_dist2(p, box, i, j, cut) < reach * reach) out.emplace(i, j);
    }
  }
  return out;
}

// The list as a set; checks i < j and that no pair is listed twice.
PairSet list_pairs(const neighbor::VerletList& list) {
  PairSet out;
  EXPECT_EQ(list.first().size(), list.second().size());
  std::size_t duplicates = 0, misordered = 0;
  for (std::size_t m = 0; m < list.first().size(); ++m) {
    const std::uint32_t i = list.first()[m], j = list.second()[m];
    if (!(i < j)) ++misordered;
    if (!out.emplace(i, j).second) ++duplicates;
  }
  EXPECT_EQ(misordered, 0u) << "pairs not stored with i < j";
  EXPECT_EQ(duplicates, 0u) << "pairs listed more than once";
  return out;
}

std::string describe(const Particles& p, const ShearedBox& box, const Pair& pr, double skin) {
  const auto [i, j] = pr;
  const double reach = p.radius[i] + p.radius[j] + skin;
  const double cut = reach + p.half_length[i] + p.half_length[j];
  std::ostringstream os;
  os << "(" << i << ", " << j << ") segment distance "
     << std::sqrt(smallest_dist2(p, box, i, j, cut)) << " reach " << reach << " x_i = ("
     << p.x[i].transpose() << ") x_j = (" << p.x[j].transpose() << ")";
  return os.str();
}

// Expects list == brute force; reports a few of the differences.
void expect_same_pairs(const PairSet& listed, const PairSet& expected, const Particles& p,
                       const ShearedBox& box, double skin, const std::string& what) {
  std::vector<Pair> missing, extra;
  std::set_difference(expected.begin(), expected.end(), listed.begin(), listed.end(),
                      std::back_inserter(missing));
  std::set_difference(listed.begin(), listed.end(), expected.begin(), expected.end(),
                      std::back_inserter(extra));
  std::ostringstream os;
  for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 5); ++k)
    os << "\n  missing " << describe(p, box, missing[k], skin);
  for (std::size_t k = 0; k < std::min<std::size_t>(extra.size(), 5); ++k)
    os << "\n  extra " << describe(p, box, extra[k], skin);
  EXPECT_TRUE(missing.empty() && extra.empty())
      << what << ": " << missing.size() << " pairs missing, " << extra.size() << " extra, of "
      << expected.size() << os.str();
}

// Largest possible centre-to-centre cut-off 2 (R_max + h_max) + skin.
double largest_cutoff(const Particles& p, double skin) {
  double r_max = 0.0, h_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_max = std::max(r_max, p.radius[i]);
    h_max = std::max(h_max, p.half_length[i]);
  }
  return 2.0 * (r_max + h_max) + skin;
}

// Random positions and orientations, overlaps allowed (dense states).
void place_overlapping(Particles& p, const ShearedBox& box, Random& rng) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = Vec3(rng.uniform() * box.lx, rng.uniform() * box.ly, rng.uniform() * box.lz);
    p.q[i] = rng.rotation();
    p.u[i] = integrate::axis_of(p.q[i]);
  }
}

double mean_mass(const Particles& p) {
  double m = 0.0;
  for (double mi : p.mass) m += mi;
  return m / static_cast<double>(p.size());
}

bool is_identity(const std::vector<std::uint32_t>& order) {
  for (std::size_t k = 0; k < order.size(); ++k)
    if (order[k] != k) return false;
  return true;
}

// Offsets tried in every box: zero, near zero, L_x/2 and just below, a
// generic value, near L_x and the largest double below L_x.
std::vector<double> offsets_for(double lx) {
  return {0.0,
          1e-13 * lx,
          0.5 * lx,
          std::nextafter(0.5 * lx, 0.0),
          0.2718 * lx,
          (1.0 - 1e-13) * lx,
          std::nextafter(lx, 0.0)};
}

// ---------------------------------------------------------------------------
// 1. The list equals the brute-force set of pairs.

struct ListCase {
  const char* name;
  std::size_t n;
  double q;
  double lx, ly, lz;
  double skin;
  bool overlapping;  // random overlapping positions (dense) or place_randomly
  bool cells;        // the box has at least 3 cells of width >= cut-off per axis
};

void PrintTo(const ListCase& c, std::ostream* os) { *os << c.name; }

class ListEqualsBruteForce : public ::testing::TestWithParam<ListCase> {};

TEST_P(ListEqualsBruteForce, AcrossOffsets) {
  const ListCase& c = GetParam();
  Random rng(0x5eed0000ULL + c.n);
  Particles p = make_particles(c.n, c.q, kPolydispersity, rng);
  ShearedBox box{c.lx, c.ly, c.lz, 0.0};
  if (c.overlapping) {
    place_overlapping(p, box, rng);
  } else {
    place_randomly(p, box, rng);
  }
  const double rc = largest_cutoff(p, c.skin);
  const double l_min = std::min({c.lx, c.ly, c.lz});
  // Precondition of the minimum image (ShearedBox): a pair within the
  // cut-off has a single such image when every box length is >= 2 rc.
  ASSERT_GE(l_min, 2.0 * rc) << "test box too small for the minimum image convention";
  // The case is meant for the branch it names (see verlet_list.hpp).
  ASSERT_EQ(c.cells, l_min >= 3.0 * rc) << "case does not hit the intended branch";

  for (double offset : offsets_for(c.lx)) {
    box.offset = offset;
    neighbor::VerletList list;
    list.build(p, box, c.skin);
    // The all-pairs build keeps the identity order; the cell build sorts
    // the particles by cell, which random positions never leave unchanged.
    EXPECT_EQ(is_identity(list.cell_order()), !c.cells) << "offset " << offset;
    std::ostringstream what;
    what << c.name << ", offset " << offset << " of L_x " << c.lx;
    expect_same_pairs(list_pairs(list), brute_force_pairs(p, box, c.skin), p, box, c.skin,
                      what.str());
    EXPECT_EQ(list.builds(), 1u);
  }
}

// Box sizes: phi ~ 0.6 for the dense cases (N v_p / V with the mean particle
// volume v_p of Q: 0.54 (Q = 1), 0.58 (1.05), 1.35 (2), 2.16 (3) including
// polydispersity). Cut-off rc = 2 R_max (1 + (Q - 1)) + skin with
// R_max = 0.5 (1 + 0.1 sqrt 3) = 0.587: 1.47 (Q = 1), 1.53 (1.05),
// 2.65 (2), 3.82 (3) for skin 0.3.
INSTANTIATE_TEST_SUITE_P(
    Boxes, ListEqualsBruteForce,
    ::testing::Values(
        // Big boxes, cell branch.
        ListCase{"dense_spheres_2000", 2000, 1.0, 12.0, 12.0, 12.0, 0.3, true, true},
        ListCase{"dense_q1_05", 1800, 1.05, 12.0, 12.0, 12.0, 0.3, true, true},
        ListCase{"dense_q2", 800, 2.0, 12.0, 12.0, 12.0, 0.3, true, true},
        ListCase{"dense_q3", 500, 3.0, 12.0, 12.0, 12.0, 0.3, true, true},
        ListCase{"dense_q2_short_ly", 800, 2.0, 13.0, 9.7, 13.0, 0.3, true, true},
        ListCase{"dense_q2_tall_ly", 800, 2.0, 10.0, 17.0, 10.0, 0.3, true, true},
        ListCase{"dense_q2_no_skin", 800, 2.0, 12.0, 12.0, 12.0, 0.0, true, true},
        ListCase{"dense_q2_wide_skin", 800, 2.0, 12.5, 12.5, 12.5, 0.9, true, true},
        ListCase{"dilute_q2", 250, 2.0, 14.0, 14.0, 14.0, 0.3, false, true},
        ListCase{"dilute_spheres", 300, 1.0, 14.0, 11.0, 12.0, 0.3, false, true},
        // Small boxes (fewer than 3 cells along some axis), all-pairs branch.
        ListCase{"small_spheres", 70, 1.0, 4.0, 4.0, 4.0, 0.3, true, false},
        ListCase{"small_q1_05", 75, 1.05, 4.2, 4.2, 4.2, 0.3, true, false},
        ListCase{"small_q2", 130, 2.0, 6.5, 6.5, 6.5, 0.3, true, false},
        ListCase{"small_q3", 170, 3.0, 8.5, 8.5, 8.5, 0.3, true, false},
        ListCase{"thin_z_q2", 500, 2.0, 14.0, 14.0, 6.0, 0.3, true, false},
        ListCase{"thin_y_q2", 500, 2.0, 14.0, 6.0, 14.0, 0.3, true, false},
        ListCase{"thin_x_q2", 500, 2.0, 6.0, 14.0, 14.0, 0.3, true, false},
        ListCase{"big_skin_falls_back", 800, 2.0, 12.0, 12.0, 12.0, 2.0, true, false},
        ListCase{"dilute_small_q1_05", 30, 1.05, 4.5, 4.5, 4.5, 0.3, false, false}),
    [](const ::testing::TestParamInfo<ListCase>& case_info) {
      return std::string(case_info.param.name);
    });

// Particles exactly on the faces (coordinate 0 or the largest double below
// L), in every axis and in corners, where the cell index and the
// Lees-Edwards row shift are decided.
TEST(VerletList, ParticlesOnFacesAndCorners) {
  for (const double l : {12.0, 6.5}) {  // cell branch, then all-pairs branch
    Random rng(77);
    Particles p = make_particles(500, 2.0, kPolydispersity, rng);
    ShearedBox box{l, l, l, 0.0};
    place_overlapping(p, box, rng);
    const double len[3] = {box.lx, box.ly, box.lz};
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (int a = 0; a < 3; ++a) {
        const double dice = rng.uniform();
        if (dice < 0.2)
          p.x[i][a] = 0.0;
        else if (dice < 0.4)
          p.x[i][a] = std::nextafter(len[a], 0.0);
      }
    }
    for (double offset : offsets_for(box.lx)) {
      box.offset = offset;
      neighbor::VerletList list;
      list.build(p, box, 0.3);
      std::ostringstream what;
      what << "faces, L = " << l << ", offset " << offset;
      expect_same_pairs(list_pairs(list), brute_force_pairs(p, box, 0.3), p, box, 0.3, what.str());
    }
  }
}

// Rebuilding the same list object reuses it: the result does not depend on
// what was there before, and builds() counts.
TEST(VerletList, RebuildReplacesThePreviousList) {
  Random rng(5);
  Particles p = make_particles(800, 2.0, kPolydispersity, rng);
  ShearedBox box{12.0, 12.0, 12.0, 3.0};
  place_overlapping(p, box, rng);
  neighbor::VerletList list;
  list.build(p, box, 0.3);
  ShearedBox small{6.5, 6.5, 6.5, 1.0};
  Particles p2 = make_particles(130, 2.0, kPolydispersity, rng);
  place_overlapping(p2, small, rng);
  list.build(p2, small, 0.3);
  expect_same_pairs(list_pairs(list), brute_force_pairs(p2, small, 0.3), p2, small, 0.3,
                    "second build (all pairs)");
  list.build(p, box, 0.3);
  expect_same_pairs(list_pairs(list), brute_force_pairs(p, box, 0.3), p, box, 0.3,
                    "third build (cells)");
  EXPECT_EQ(list.builds(), 3u);
}

// ---------------------------------------------------------------------------
// 2. Forces through Lees-Edwards images equal an explicitly unfolded copy.

struct ForceCase {
  const char* name;
  std::size_t n;
  double q;
  double lx, ly, lz;
  double offset_fraction;  // offset / L_x
  ShapePath path;
};

void PrintTo(const ForceCase& c, std::ostream* os) { *os << c.name; }

class ForcesEqualUnfolded : public ::testing::TestWithParam<ForceCase> {};

TEST_P(ForcesEqualUnfolded, ForceAndTorque) {
  const ForceCase& c = GetParam();
  const double gamma_dot = 0.05;
  Random rng(0xf0ce + c.n);
  Particles p = make_particles(c.n, c.q, kPolydispersity, rng);
  ShearedBox box{c.lx, c.ly, c.lz, std::min(c.offset_fraction * c.lx, std::nextafter(c.lx, 0.0))};
  place_overlapping(p, box, rng);
  const bool rod = c.path == ShapePath::Rod;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Mean shear flow plus random velocities, random spins for rods.
    p.v[i] = Vec3(gamma_dot * (p.x[i].y() - 0.5 * box.ly), 0.0, 0.0) +
             0.1 * rng.uniform() * rng.unit_vector();
    if (rod) p.ang_mom[i] = 0.2 * p.i_perp[i] * rng.uniform() * rng.unit_vector();
  }
  const auto params = contact::NormalContactParams::from_restitution(1.0, 0.5, 0.5 * mean_mass(p));
  StepSettings s;
  s.dt = params.collision_time / 100.0;
  s.gamma_dot = gamma_dot;
  s.control = ShearControl::Volume;
  s.overlap_limit = 1e9;  // random dense positions overlap deeply on purpose
  const Simulation sim(p, box, params, s, c.path);
  const Particles& sp = sim.particles();  // axes and spins as the simulation holds them
  ASSERT_GE(std::min({c.lx, c.ly, c.lz}), 2.0 * largest_cutoff(sp, s.skin));

  // The unfolded system: every particle in every image.
  struct Image {
    Vec3 x, v;
    std::uint32_t j;
    bool original;
    bool across_y, across_xz;
  };
  std::vector<Image> images;
  const Vec3 x_hat = Vec3::UnitX();
  for (int ny = -1; ny <= 1; ++ny)
    for (int nz = -1; nz <= 1; ++nz)
      for (int nx = -kImageX; nx <= kImageX; ++nx)
        for (std::uint32_t j = 0; j < sp.size(); ++j)
          images.push_back({sp.x[j] + image_shift(box, nx, ny, nz),
                            sp.v[j] + ny * gamma_dot * box.ly * x_hat, j,
                            nx == 0 && ny == 0 && nz == 0, ny != 0, nx != 0 || nz != 0});

  const double k = params.stiffness, b = params.damping;
  std::size_t contacts = 0, contacts_across_y = 0, contacts_across_xz = 0;
  double worst_f = 0.0, worst_t = 0.0;
  for (std::uint32_t i = 0; i < sp.size(); ++i) {
    Vec3 f = Vec3::Zero(), torque = Vec3::Zero();
    for (const Image& im : images) {
      if (im.j == i && im.original) continue;
      const std::uint32_t j = im.j;
      const Vec3 r = sp.x[i] - im.x;
      const double sum_r = sp.radius[i] + sp.radius[j];
      const double cut = sum_r + sp.half_length[i] + sp.half_length[j];
      if (r.squaredNorm() >= cut * cut) continue;
      const auto cp =
          geometry::closest_points(r, sp.u[i], sp.half_length[i], sp.u[j], sp.half_length[j]);
      const double dist = std::sqrt(cp.dist2);
      const double delta = sum_r - dist;
      if (!(delta > 0.0)) continue;
      ++contacts;
      if (im.across_y) ++contacts_across_y;
      if (im.across_xz) ++contacts_across_xz;
      const Vec3 nrm = cp.d / dist;  // from j's closest point to i's
      // Contact point midway through the overlap, from each centre.
      const Vec3 arm_i = cp.s * sp.u[i] - (sp.radius[i] - 0.5 * delta) * nrm;
      const Vec3 arm_j = cp.t * sp.u[j] + (sp.radius[j] - 0.5 * delta) * nrm;
      Vec3 vc_i = sp.v[i], vc_j = im.v;
      if (rod) {
        vc_i += sp.omega[i].cross(arm_i);
        vc_j += sp.omega[j].cross(arm_j);
      }
      const double vn = (vc_i - vc_j).dot(nrm);
      const Vec3 force = (k * delta - b * vn) * nrm;
      f += force;
      torque += arm_i.cross(force);
    }
    const double tol_f = 1e-12 * std::max(1.0, f.norm());
    const double tol_t = 1e-12 * std::max(1.0, torque.norm());
    worst_f = std::max(worst_f, (sp.f[i] - f).norm());
    EXPECT_LE((sp.f[i] - f).norm(), tol_f)
        << "force on " << i << ": simulation (" << sp.f[i].transpose() << "), unfolded ("
        << f.transpose() << ")";
    if (rod) {
      worst_t = std::max(worst_t, (sp.torque[i] - torque).norm());
      EXPECT_LE((sp.torque[i] - torque).norm(), tol_t)
          << "torque on " << i << ": simulation (" << sp.torque[i].transpose() << "), unfolded ("
          << torque.transpose() << ")";
    }
  }
  // The configuration exercises what it should: many contacts, some through
  // the Lees-Edwards boundary, some through the x / z faces.
  EXPECT_GT(contacts, sp.size());
  EXPECT_GT(contacts_across_y, 10u);
  EXPECT_GT(contacts_across_xz, 10u);
  std::ostringstream errors;
  errors << "force " << worst_f << ", torque " << worst_t << ", contacts " << contacts
         << " (through y " << contacts_across_y << ")";
  RecordProperty("worst_errors", errors.str());
}

INSTANTIATE_TEST_SUITE_P(
    Boxes, ForcesEqualUnfolded,
    ::testing::Values(
        ForceCase{"rods_q2", 300, 2.0, 9.0, 8.0, 9.5, 0.37, ShapePath::Rod},
        ForceCase{"rods_q2_offset_near_lx", 300, 2.0, 9.0, 8.0, 9.5, 1.0, ShapePath::Rod},
        ForceCase{"rods_q2_offset_near_zero", 300, 2.0, 9.0, 8.0, 9.5, 1e-13, ShapePath::Rod},
        ForceCase{"rods_q2_offset_half", 300, 2.0, 9.0, 8.0, 9.5, 0.5, ShapePath::Rod},
        ForceCase{"rods_q1_05", 400, 1.05, 7.5, 7.0, 8.0, 0.81, ShapePath::Rod},
        ForceCase{"rods_q3_all_pairs", 170, 3.0, 8.5, 8.5, 8.5, 0.63, ShapePath::Rod},
        ForceCase{"spheres_rod_path", 400, 1.0, 7.5, 7.0, 8.0, 0.44, ShapePath::Rod},
        ForceCase{"spheres_sphere_path", 400, 1.0, 7.5, 7.0, 8.0, 0.44, ShapePath::Sphere},
        ForceCase{"spheres_sphere_path_near_lx", 400, 1.0, 7.5, 7.0, 8.0, 1.0, ShapePath::Sphere}),
    [](const ::testing::TestParamInfo<ForceCase>& case_info) {
      return std::string(case_info.param.name);
    });

// ---------------------------------------------------------------------------
// 3. The list stays complete during a sheared run with a changing L_y.

struct RunCase {
  const char* name;
  double gamma_dot;
  double box_rate;     // imposed d ln L_y / dt: +box_rate, then -box_rate
  bool shear_profile;  // start on the mean flow (else at rest in the lab frame)
  double noise;        // random velocity amplitude
  int steps;
  int min_steps_per_build;  // rebuilds are rare: at most steps / this many
};

void PrintTo(const RunCase& c, std::ostream* os) { *os << c.name; }

class ListCompleteDuringRun : public ::testing::TestWithParam<RunCase> {};

TEST_P(ListCompleteDuringRun, ContactsAlwaysListed) {
  const RunCase& c = GetParam();
  Random rng(2024);
  Particles p = make_particles(300, 2.0, kPolydispersity, rng);
  // phi ~ 0.29; 4 x 3 x 4 cells of width >= rc = 2.65 (cell branch). The
  // offset starts at 0 and advances with the shear. (place_randomly with a
  // nonzero offset leaves overlaps through the y boundary, see the report.)
  const ShearedBox box0{11.5, 10.5, 11.5, 0.0};
  place_randomly(p, box0, rng);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v[i] = c.noise * rng.uniform() * rng.unit_vector();
    if (c.shear_profile) p.v[i].x() += c.gamma_dot * (p.x[i].y() - 0.5 * box0.ly);
    p.ang_mom[i] = 0.05 * p.i_perp[i] * rng.uniform() * rng.unit_vector();
  }
  const auto params = contact::NormalContactParams::from_restitution(1.0, 0.5, 0.5 * mean_mass(p));
  StepSettings s;
  s.dt = params.collision_time / 100.0;
  s.gamma_dot = c.gamma_dot;
  s.control = ShearControl::Volume;
  s.imposed_box_rate = c.box_rate;
  Simulation sim(p, box0, params, s, ShapePath::Rod);
  ASSERT_EQ(sim.neighbor_builds(), 1u);

  const int check_every = 5;
  std::size_t contacts_seen = 0, contacts_across_y = 0, rebuild_checks = 0;
  double offset_travel = 0.0, max_step_travel = 0.0, ly_mid = 0.0;
  for (int step = 1; step <= c.steps; ++step) {
    if (step == c.steps / 2 + 1) sim.settings_mutable().imposed_box_rate = -c.box_rate;
    const std::uint64_t builds_before = sim.neighbor_builds();
    sim.step();
    const ShearedBox& box = sim.box();
    const double travel = std::abs(c.gamma_dot) * box.ly * s.dt;
    offset_travel += travel;
    max_step_travel = std::max(max_step_travel, travel);
    if (step == c.steps / 2) ly_mid = box.ly;
    const Particles& sp = sim.particles();
    if (sim.neighbor_builds() != builds_before) {
      // Rebuilt in this step, after the drift: the list must be exact now.
      ++rebuild_checks;
      std::ostringstream what;
      what << c.name << ", rebuilt at step " << step << " (L_y " << box.ly << ", offset "
           << box.offset << ")";
      expect_same_pairs(list_pairs(sim.neighbor_list()), brute_force_pairs(sp, box, s.skin), sp,
                        box, s.skin, what.str());
    } else if (step % check_every == 0) {
      const PairSet listed = list_pairs(sim.neighbor_list());
      const auto n = static_cast<std::uint32_t>(sp.size());
      std::size_t missing = 0;
      std::string first_missing;
      for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = i + 1; j < n; ++j) {
          const double sum_r = sp.radius[i] + sp.radius[j];
          const double cut = sum_r + sp.half_length[i] + sp.half_length[j];
          if (!(smallest_dist2(sp, box, i, j, cut) < sum_r * sum_r)) continue;
          ++contacts_seen;
          if (std::abs(sp.x[i].y() - sp.x[j].y()) > 0.5 * box.ly) ++contacts_across_y;
          if (!listed.count({i, j})) {
            if (missing++ == 0) first_missing = describe(sp, box, {i, j}, 0.0);
          }
        }
      }
      EXPECT_EQ(missing, 0u) << c.name << ", step " << step << ": contacts not in the list, "
                             << "first " << first_missing;
      if (missing) break;
    }
  }
  // The run exercised what it should.
  EXPECT_GT(contacts_seen, 200u);
  EXPECT_GT(contacts_across_y, 10u);
  // L_y changed every step: L_y *= 1 + rate dt, rate = +box_rate for one
  // half, -box_rate for the other. The rate of a step's drift is the one set
  // at the end of the step before (none before the first step), hence a
  // tolerance of two steps.
  const double rdt = c.box_rate * s.dt;
  const int half = c.steps / 2;
  const double ly_mid_expected = box0.ly * std::pow(1.0 + rdt, half);
  const double ly_end_expected = ly_mid_expected * std::pow(1.0 - rdt, c.steps - half);
  EXPECT_NEAR(ly_mid, ly_mid_expected, 2.0 * std::abs(rdt) * ly_mid_expected);
  EXPECT_NEAR(sim.box().ly, ly_end_expected, 2.0 * std::abs(rdt) * ly_mid_expected);
  // Rebuilds are rare, but at least as frequent as the Lees-Edwards offset
  // alone demands: each interval between builds lets the offset travel at
  // most skin plus one step.
  const std::uint64_t rebuilds = sim.neighbor_builds() - 1;
  EXPECT_EQ(rebuilds, rebuild_checks);
  EXPECT_GE(static_cast<double>(rebuilds + 1), offset_travel / (s.skin + max_step_travel));
  EXPECT_LE(rebuilds, static_cast<std::uint64_t>(c.steps / c.min_steps_per_build));
  RecordProperty("rebuilds", std::to_string(rebuilds));
  RecordProperty("contacts_seen", std::to_string(contacts_seen));
}

INSTANTIATE_TEST_SUITE_P(Runs, ListCompleteDuringRun,
                         ::testing::Values(
                             // As in production: on the mean flow, slowly changing L_y.
                             RunCase{"sheared_slow_ly", 0.01, 1e-4, true, 0.05, 2000, 20},
                             // L_y changing fast (expansion, then compression).
                             RunCase{"sheared_fast_ly", 0.01, 3e-3, true, 0.05, 2000, 20},
                             // Particles start at rest in the lab frame while the images sweep
                             // past at gamma_dot L_y (the offset term alone: see
                             // NeighborListValidity.ImageSweepsOntoParticleAtRest). The offset
                             // alone needs a build every skin / (gamma_dot L_y dt) ~ 21 steps.
                             RunCase{"images_sweep_past_rest", 0.05, -1e-4, false, 0.0, 1500, 5}),
                         [](const ::testing::TestParamInfo<RunCase>& case_info) {
                           return std::string(case_info.param.name);
                         });

// ---------------------------------------------------------------------------
// 4. Each term of the validity bound, alone: two particles approach each
// other only by the Lees-Edwards offset, only by translation, only by the
// change of L_y, or only by rotation, starting just beyond the skin. After
// every step each pair in contact must be in the list.

StepSettings settings_for(const Particles& p, double gamma_dot,
                          contact::NormalContactParams& params) {
  params = contact::NormalContactParams::from_restitution(1.0, 0.5, 0.5 * mean_mass(p));
  StepSettings s;
  s.dt = params.collision_time / 100.0;
  s.gamma_dot = gamma_dot;
  s.control = ShearControl::Volume;
  s.overlap_limit = 1e9;  // only the list is under test here
  return s;
}

// Steps and checks; returns the number of steps with (0, 1) in contact.
int steps_in_contact(Simulation& sim, int steps) {
  int in_contact = 0;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    const PairSet contacts = brute_force_pairs(sim.particles(), sim.box(), 0.0);
    const PairSet listed = list_pairs(sim.neighbor_list());
    for (const Pair& pr : contacts) {
      EXPECT_TRUE(listed.count(pr))
          << "step " << k
          << ": contact not in the list: " << describe(sim.particles(), sim.box(), pr, 0.0);
      if (!listed.count(pr)) return -1;
    }
    in_contact += static_cast<int>(contacts.count({0, 1}));
  }
  return in_contact;
}

TEST(NeighborListValidity, ImageSweepsOntoParticleAtRest) {
  Random rng(11);
  Particles p = make_particles(2, 1.0, kPolydispersity, rng);
  contact::NormalContactParams params;
  const StepSettings s = settings_for(p, 0.05, params);
  ShearedBox box{12.0, 12.0, 12.0, 0.0};
  // 0 just below the top face, 1 just above the bottom face: the image of 1
  // (n_y = +1) is 0.4 above 0 and, with offset = L_x - D, a distance D to
  // its left, D beyond R_0 + R_1 + skin. It moves at +gamma_dot L_y.
  p.x[0] = Vec3(6.0, box.ly - 0.2, 6.0);
  p.x[1] = Vec3(6.0, 0.2, 6.0);
  const double gap = p.radius[0] + p.radius[1] + s.skin + 0.5;
  box.offset = box.lx - gap;
  Simulation sim(p, box, params, s, ShapePath::Sphere);
  EXPECT_EQ(sim.neighbor_list().size(), 0u);
  // It passes (travel ~ 2 gap) in ~ 2 gap / (gamma_dot L_y dt) steps.
  const int steps = static_cast<int>(2.0 * gap / (s.gamma_dot * box.ly * s.dt)) + 50;
  EXPECT_GT(steps_in_contact(sim, steps), 0);
}

TEST(NeighborListValidity, HeadOnApproach) {
  Random rng(12);
  Particles p = make_particles(2, 1.0, kPolydispersity, rng);
  contact::NormalContactParams params;
  const StepSettings s = settings_for(p, 0.0, params);
  const ShearedBox box{12.0, 12.0, 12.0, 0.0};
  // Surface gap skin + 0.05, closing at 2 x 0.2: each particle alone moves
  // less than the skin before they touch.
  const double half = 0.5 * (p.radius[0] + p.radius[1] + s.skin + 0.05);
  p.x[0] = Vec3(6.0 - half, 6.0, 6.0);
  p.x[1] = Vec3(6.0 + half, 6.0, 6.0);
  p.v[0] = Vec3(0.2, 0.0, 0.0);
  p.v[1] = Vec3(-0.2, 0.0, 0.0);
  Simulation sim(p, box, params, s, ShapePath::Sphere);
  EXPECT_EQ(sim.neighbor_list().size(), 0u);
  const int steps = static_cast<int>((s.skin + 0.05) / (0.4 * s.dt)) + 100;
  EXPECT_GT(steps_in_contact(sim, steps), 0);
}

TEST(NeighborListValidity, ImageApproachesAsLyShrinks) {
  Random rng(14);
  Particles p = make_particles(2, 1.0, kPolydispersity, rng);
  contact::NormalContactParams params;
  StepSettings s = settings_for(p, 0.0, params);
  s.imposed_box_rate = -1e-2;  // d ln L_y / dt
  const ShearedBox box{12.0, 12.0, 12.0, 0.0};
  // 0 sits a below the top face and moves up at exactly the speed at which
  // the affine compression carries it down, so that it stays (nearly) at
  // rest; 1 sits b above the bottom face. The image of 1 (n_y = +1) comes
  // down with L_y: the centre gap a + b (surface gap skin + 0.05) closes
  // by |dL_y| while neither particle moves by much.
  const double a = 0.7;
  const double b = p.radius[0] + p.radius[1] + s.skin + 0.05 - a;
  p.x[0] = Vec3(6.0, box.ly - a, 6.0);
  p.x[1] = Vec3(6.0, b, 6.0);
  p.v[0] = Vec3(0.0, -s.imposed_box_rate * p.x[0].y(), 0.0);
  Simulation sim(p, box, params, s, ShapePath::Sphere);
  EXPECT_EQ(sim.neighbor_list().size(), 0u);
  const int steps = static_cast<int>((s.skin + 0.05) / (-s.imposed_box_rate * box.ly * s.dt)) + 100;
  EXPECT_GT(steps_in_contact(sim, steps), 0);
}

TEST(NeighborListValidity, SpinningRodTip) {
  Random rng(13);
  Particles p = make_particles(2, 3.0, kPolydispersity, rng);
  contact::NormalContactParams params;
  const StepSettings s = settings_for(p, 0.0, params);
  const ShearedBox box{12.0, 12.0, 12.0, 0.0};
  // Rod 0 along x spins about z at omega; rod 1 along z stands at distance
  // h_0 + R_0 + R_1 - 0.05 along y: rod 0's tip reaches it after a quarter
  // turn, while no centre moves.
  const double omega = 0.15;
  p.x[0] = Vec3(6.0, 6.0, 6.0);
  p.q[0] = Quat(Eigen::AngleAxisd(0.5 * std::numbers::pi, Vec3::UnitY()));
  p.ang_mom[0] = p.i_perp[0] * omega * Vec3::UnitZ();
  p.x[1] = Vec3(6.0, 6.0 + p.half_length[0] + p.radius[0] + p.radius[1] - 0.05, 6.0);
  p.q[1] = Quat::Identity();
  for (int i = 0; i < 2; ++i) p.u[i] = integrate::axis_of(p.q[i]);
  ASSERT_NEAR(p.u[0].x(), 1.0, 1e-15);
  Simulation sim(p, box, params, s, ShapePath::Rod);
  EXPECT_EQ(sim.neighbor_list().size(), 0u);
  const int steps = static_cast<int>(0.5 * std::numbers::pi / (omega * s.dt)) + 100;
  EXPECT_GT(steps_in_contact(sim, steps), 0);
}

}  // namespace
}  // namespace rodflow
