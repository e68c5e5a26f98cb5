// The production pair kernel: contact forces of a chunk of the Verlet list,
// one SIMD lane per pair: minimum image, closest points of the axes
// (spheres: the centres), overlap test, and for the pairs in contact the
// normal, the relative velocity at the contact point, the contact law
// (contact::NormalContactEvaluator), the force on i and the torques on i and
// j, added to the particles' sums in list order (PairForces), or, for a
// particle whose pairs several threads hold, stored per pair for the caller
// to gather in list order (Simulation): the sums are those of the one-pair-
// at-a-time scatter loop, bit for bit, for any backend and any number of threads:
// each lane performs the same IEEE operations, in the same order, as the
// scalar code (no FMA: -ffp-contract=off; std::min/max semantics kept).
//
// This header holds the kernel's data (what it reads and writes); the
// backends are in kernel/backend.hpp, the choice among them in
// kernel/dispatch.hpp, the arithmetic in kernel/pair_pipeline.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rodflow::kernel {

// Particle and pair data as raw arrays. The particles are packed, built
// from the store before each force pass, 64-byte aligned: a lane loads a
// whole record at once (and transposes) instead of gathering each value.
// Rods: 8 doubles (one cache line) per particle and record; spheres: 4 (half
// a line: a sphere needs no axis, length or spin, and the records of a large
// system then take half the cache). Slots a kernel does not use (rec_vel 6,
// 7 of a rod, 3 of a sphere) are loaded with the record; with the pair
// damping (PairInput::pair_damping) the velocity record's slot 6 (rods,
// spinning spheres) or 3 (spheres) holds the particle's mass, else they are
// never used.
inline constexpr std::size_t record_width(bool rod) noexcept { return rod ? 8 : 4; }
// Spinning spheres (friction) have a sphere's position records and a rod's
// velocity records (vx vy vz wx wy wz - -), the latter 64-byte aligned.
// Where the velocity records start, in doubles after the position records'
// start, for n particles.
inline constexpr std::size_t velocity_offset(bool rod, bool spin, std::size_t n) noexcept {
  return rod ? 8 * n : (spin ? (4 * n + 7) & ~std::size_t{7} : 4 * n);
}
struct PairInput {
  const double* rec_pos = nullptr;  // rods: x y z R ux uy uz h; spheres: x y z R
  const double* rec_vel =
      nullptr;  // rods, spinning spheres: vx vy vz wx wy wz - -; spheres: vx vy vz -
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  double lx = 0, ly = 0, lz = 0, offset = 0;
  double image_speed = 0;  // gamma_dot L_y: speed of the image above
  double stiffness = 0, damping = 0;
  double overlap_limit = 0;  // fraction of the smaller radius
  // Friction (rods and spinning spheres, contact/tangential_contact.hpp):
  // mu_p, -k_t, 1 / -k_t, gamma_t and the time step of the history.
  double friction = 0, neg_tangential_stiffness = 0, inv_neg_tangential_stiffness = 0;
  double tangential_damping = 0, dt = 0;
  // The dashpot from each pair's reduced mass (contact::PairDampingParams;
  // the kernels of chunk_function(..., pair_damping = true)): -2 ln e,
  // sqrt(pi^2 + ln^2 e) and x_gt; the masses in the velocity records.
  double neg_two_ln_e = 0, damping_root = 0, tangential_damping_ratio = 0;
};
// The slot of the velocity record that holds the mass (pair damping).
inline constexpr std::size_t mass_slot(bool rod_or_spin) noexcept { return rod_or_spin ? 6 : 3; }

// What the kernel does with each pair's results.
// Scatter: the force and torques of each contact are added to the
// particles' sums (f, torque: x y z per particle, zeroed before the pass)
// at once, lane by lane in list order: the order of the one-pair-at-a-time
// loop, so the sums are its bits. A pair's share of a particle that several
// threads' pairs reach (defer[m] bit 0: i's share, bit 1: j's share) is not
// added; every group of pairs holding such a share stores its per-pair
// results instead (the arrays below), which the caller gathers in list order
// after the pass. defer = nullptr: nothing deferred (one thread).
// Per-pair results, each array as long as the pair list: the force on i
// (j gets minus it), the torques on i and j; exact zeros for pairs not in
// contact (adding them leaves any sum unchanged: the sums start at +0 and
// never become -0). r_y F_y is stored for every pair (the block sums of the
// virial). Chunks of pairs write disjoint ranges.
struct PairForces {
  double *fx = nullptr, *fy = nullptr, *fz = nullptr;
  double *tix = nullptr, *tiy = nullptr, *tiz = nullptr;  // rods only
  double *tjx = nullptr, *tjy = nullptr, *tjz = nullptr;  // rods only
  double* ryfy = nullptr;
  double* f = nullptr;       // particles' force sums
  double* torque = nullptr;  // particles' torque sums (rods only)
  const std::uint8_t* defer = nullptr;
  // Friction: each pair's tangential history (in and out; set to zero for
  // pairs not in contact), x y z one array each, as long as the pair list.
  // With friction the force and torques above include the tangential force.
  double *xix = nullptr, *xiy = nullptr, *xiz = nullptr;
};

// Contacts of pairs [m0, m1): returns their number; sets *bad_overlap when an
// overlap exceeds overlap_limit times the smaller radius (or is NaN).
// (The frictional variant also updates the history of PairForces.)
using ChunkFunction = std::size_t (*)(const PairInput&, const PairForces&, std::size_t m0,
                                      std::size_t m1, bool* bad_overlap);

}  // namespace rodflow::kernel
