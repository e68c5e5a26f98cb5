#include "sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>

#include "geometry/segment_distance.hpp"
#include "integrate/free_rotation.hpp"
#include "kernel/block_sum.hpp"
#include "kernel/dispatch.hpp"
#include "kernel/drift_kernel.hpp"
#include "kernel/pair_team.hpp"
#include "kernel/reference_pair.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace rodflow {

using kernel::block_lane_sum;
using kernel::kSumBlock;
using kernel::lane_tree;
namespace reference = kernel::reference;

Simulation::Simulation(Particles particles, geometry::ShearedBox box,
                       contact::NormalContactParams contact, StepSettings settings, ShapePath path)
    : p_(std::move(particles)), box_(box), c_(contact), s_(settings), path_(path) {
  if (!(s_.dt > 0.0)) throw std::invalid_argument("time step must be positive");
  const std::size_t n = p_.size();
  disp_.assign(n, Vec3::Zero());
  u_ref_ = p_.u;
  contacts_.assign(n, 0);
  r_min_ = n ? *std::min_element(p_.radius.begin(), p_.radius.end()) : 0.0;
  refresh_derived();
  set_force_backend(ForceBackend::Auto);
  for (std::size_t i = 0; i < n; ++i) {
    p_.u[i] = integrate::axis_of(p_.q[i]);
    p_.omega[i] = angular_velocity(p_.ang_mom[i], p_.u[i], p_.i_par[i], p_.i_perp[i]);
  }
  rebuild_neighbors();
  compute_forces(false);
}

void Simulation::refresh_derived() {
  const std::size_t n = p_.size();
  inv_i_par_.resize(n);
  inv_i_perp_.resize(n);
  double longest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    inv_i_par_[i] = 1.0 / p_.i_par[i];
    inv_i_perp_[i] = 1.0 / p_.i_perp[i];
    longest = std::max(longest, 2.0 * (p_.half_length[i] + p_.radius[i]));
  }
  longest_ = longest;
}

void Simulation::set_skin(double skin) {
  if (!(skin >= 0.0) || !std::isfinite(skin))
    throw std::invalid_argument("skin = " + std::to_string(skin) +
                                " is not allowed: must be finite and >= 0");
  s_.skin = skin;
  rebuild_neighbors();
}

void Simulation::set_friction(const contact::TangentialContactParams& t) {
  if (t.friction > 0.0 && !spins())
    throw std::invalid_argument("friction mu_p = " + std::to_string(t.friction) +
                                " needs a path with rotation (rod or spinning sphere)");
  t_ = t;
  friction_ = t.friction > 0.0;
  if (friction_) {
    xi_.assign(list_.size());
  } else {
    xi_ = neighbor::PairHistory{};
  }
  xi_old_ = neighbor::PairHistory{};
  friction_sample_ = FrictionSample{};
}

void Simulation::rebuild_neighbors() {
  if (friction_) {
    // The history of the pairs of the old list, matched to the new list's
    // below (docs/physics.md#friction).
    old_first_ = list_.first();
    old_second_ = list_.second();
    xi_old_.swap(xi_);
    sort_order_.clear();
  }
  list_.build(p_, box_, s_.skin);
  if (s_.sort_interval > 0 && ++builds_since_sort_ >= s_.sort_interval) {
    // Particles close in space close in memory: the force loop then reads
    // neighbours from cache. Deterministic (the cell order is), so runs and
    // checkpoint continuations stay bit-identical.
    builds_since_sort_ = 0;
    ++sorts_;
    const std::vector<std::uint32_t> order = list_.cell_order();
    p_.permute(order);
    refresh_derived();
    list_.build(p_, box_, s_.skin);
    if (friction_) sort_order_ = order;
  }
  if (friction_)
    neighbor::carry_history(old_first_, old_second_, xi_old_, list_.first(), list_.second(),
                            sort_order_, p_.size(), xi_, carry_scratch_);
  std::fill(disp_.begin(), disp_.end(), Vec3::Zero());
  u_ref_ = p_.u;
  index_pairs();
  offset_travel_ = 0.0;
  ly_at_build_ = box_.ly;
  max_move_ = 0.0;
}

// ---------------------------------------------------------------------------
// Forces. One kernel, specialised at compile time for spheres / rods and for
// ordinary / sample steps, so that nothing unused is computed in the loop.
// The pair's steps are kernel/reference_pair.hpp's; here they are chained
// and their results scattered and summed.

// One pass's sums (sample steps: all of them), in the order of
// kernel/block_sum.hpp.
struct Simulation::ReferenceSums {
  double vyy = 0.0;
  // The current block's r_y F_y terms, zero off contact, summed as the
  // pair kernel sums its per-pair results (block_lane_sum).
  std::array<double, kSumBlock> terms{};
  std::size_t block = 0;
  Mat3 vir = Mat3::Zero();
  std::uint64_t count = 0;
  double diss = 0.0;
  FrictionSample fs{};  // the tangential law's measurements
  double lost = 0.0;    // sum of |xi|^2 of the pairs that separate

  // Pair m's r_y F_y. Summed in blocks of kSumBlock pairs (lanes of 8 within
  // a block), then the block sums in order: the order the threaded kernel
  // keeps (pair_kernel_forces, block_lane_sum).
  void add_ryfy(std::size_t m, double term) {
    if (m / kSumBlock != block) {
      vyy += block_lane_sum(terms.data(), 0, kSumBlock);
      terms.fill(0.0);
      block = m / kSumBlock;
    }
    terms[m % kSumBlock] = term;
  }
  double virial_yy() const { return vyy + block_lane_sum(terms.data(), 0, kSumBlock); }
};

namespace {
// A sample step's tally of one frictional contact (FrictionSample) given
// its normal force fn; returns its tangential dissipation.
double tally_friction(const reference::Tangential& t, double fn,
                      const contact::TangentialContactParams& law, double dt, FrictionSample& fs) {
  const double power = reference::tangential_power(t, law.stiffness, dt);
  fs.dissipation += power;
  if (fn > 0.0) {
    ++fs.loaded;
    if (t.slip) ++fs.sliding;
    fs.mobilisation_sum += std::sqrt((t.ft[0] * t.ft[0] + t.ft[1] * t.ft[1]) + t.ft[2] * t.ft[2]) /
                           (law.friction * fn);
  }
  return power;
}
}  // namespace

template <bool Rod, bool Sample, bool Friction>
void Simulation::force_kernel() {
  // Rod: the segment geometry; Friction: tangential forces, and torques on
  // spheres too (ShapePath::SpinningSphere).
  constexpr bool Torques = Rod || Friction;
  begin_reference_pass<Torques, Sample>();
  const auto& first = list_.first();
  const auto& second = list_.second();
  const double image_speed = s_.gamma_dot * box_.ly;
  [[maybe_unused]] const reference::TangentialLaw tangential{-t_.stiffness, 1.0 / -t_.stiffness,
                                                             t_.damping, t_.friction, s_.dt};
  ReferenceSums sums;
  for (std::size_t m = 0; m < first.size(); ++m) {
    const std::uint32_t i = first[m], j = second[m];
    const reference::Body bi = body(i), bj = body(j);
    reference::PairGeometry g;
    if (!reference::pair_geometry<Rod>(box_, bi, bj, g)) {
      if constexpr (Friction) lose_history<Sample>(m, sums.lost);
      continue;
    }
    const reference::Contact c = reference::contact_of<Rod, Friction>(g, bi, bj, image_speed);
    if (reference::overlap_too_large(c.delta, bi.radius, bj.radius, s_.overlap_limit))
      bad_overlap_ = true;
    // The pair's dashpot: its reduced mass (set_pair_damping), or the one b.
    double b = c_.damping;
    [[maybe_unused]] reference::TangentialLaw law = tangential;
    if (pd_.on) {
      b = contact::PairDampingParams::damping<contact::ScalarOps>(
          p_.mass[i], p_.mass[j], c_.stiffness, pd_.neg_two_ln_e, pd_.root);
      law.gt = pd_.tangential_ratio * b;
    }
    const double fn = reference::normal_force(c, c_.stiffness, b);
    Vec3 force = fn * c.nrm;
    [[maybe_unused]] double tangential_power = 0.0;  // sample steps: this contact's D_t
    if constexpr (Friction) {
      // The tangential law on the history of pair m; the total force on i
      // (normal plus tangential) then takes the normal force's place in the
      // torques and the virial.
      reference::Tangential t;
      t.xi[0] = xi_.x[m], t.xi[1] = xi_.y[m], t.xi[2] = xi_.z[m];
      reference::tangential_force(c, fn, law, t);
      if constexpr (Sample) tangential_power = tally_friction(t, fn, t_, s_.dt, sums.fs);
      xi_.x[m] = t.xi[0], xi_.y[m] = t.xi[1], xi_.z[m] = t.xi[2];
      force = reference::with_tangential(force, t);
    }
    scatter_pair<Torques>(i, j, force, c);
    sums.add_ryfy(m, g.r.y() * force.y());
    if constexpr (Sample)
      sample_contact<Rod, Friction>(i, j, g, c, b, force, tangential_power, sums);
  }
  end_reference_pass<Sample, Friction>(sums);
}

// Zero forces (and torques), and on sample steps the measurements.
template <bool Torques, bool Sample>
void Simulation::begin_reference_pass() {
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) p_.f[i].setZero();
  if constexpr (Torques) {
    for (std::size_t i = 0; i < n; ++i) p_.torque[i].setZero();
  }
  if constexpr (Sample) {
    std::fill(contacts_.begin(), contacts_.end(), 0);
    virial_.setZero();
    contact_total_ = 0;
    dissipation_ = 0.0;
  }
}

// A listed pair m that does not touch loses its tangential history (sample
// steps count the energy its spring held: lost += |xi|^2).
template <bool Sample>
void Simulation::lose_history(std::size_t m, double& lost) {
  double &hx = xi_.x[m], &hy = xi_.y[m], &hz = xi_.z[m];
  if constexpr (Sample) lost += (hx * hx + hy * hy) + hz * hz;
  hx = hy = hz = 0.0;
}

// The force on i (-force on j), and with Torques the torques of the lever arms.
template <bool Torques>
void Simulation::scatter_pair(std::uint32_t i, std::uint32_t j, const Vec3& force,
                              const reference::Contact& c) {
  p_.f[i] += force;
  p_.f[j] -= force;
  if constexpr (Torques) {
    p_.torque[i] += c.arm_i.cross(force);
    p_.torque[j] -= c.arm_j.cross(force);
  }
}

// A sample step's measurements of one contact: the virial, the contact
// counts, the dashpot's dissipation, and the dissipation map (rods).
template <bool Rod, bool Friction>
void Simulation::sample_contact(std::uint32_t i, std::uint32_t j, const reference::PairGeometry& g,
                                const reference::Contact& c, double b, const Vec3& force,
                                double tangential_power, ReferenceSums& sums) {
  sums.vir += g.r * force.transpose();
  ++contacts_[i];
  ++contacts_[j];
  ++sums.count;
  const double power = contact::NormalContactEvaluator::dissipation(c.vn, b);  // the pair's b
  sums.diss += power;
  if constexpr (Rod) {
    if (map_ != nullptr) {
      // Half of the power to each particle, at its own surface point
      // (outward normal -n on i, +n on j).
      const double half = 0.5 * power;
      map_->add(map_->ring_of(g.s, p_.half_length[i], p_.u[i], -c.nrm), half);
      map_->add(map_->ring_of(g.t, p_.half_length[j], p_.u[j], c.nrm), half);
      if constexpr (Friction) {  // the tangential part at the same points
        const double half_t = 0.5 * tangential_power;
        map_->add_tangential(map_->ring_of(g.s, p_.half_length[i], p_.u[i], -c.nrm), half_t);
        map_->add_tangential(map_->ring_of(g.t, p_.half_length[j], p_.u[j], c.nrm), half_t);
      }
    }
  }
}

// The pass's sums into the step's measurements.
template <bool Sample, bool Friction>
void Simulation::end_reference_pass(const ReferenceSums& sums) {
  virial_yy_ = sums.virial_yy();
  if constexpr (Sample) {
    virial_ = sums.vir;
    contact_total_ = sums.count;
    dissipation_ = sums.diss;
    if constexpr (Friction) {
      FrictionSample fs = sums.fs;
      fs.dissipation += 0.5 * t_.stiffness * sums.lost / s_.dt;
      friction_sample_ = fs;
      dissipation_ = sums.diss + fs.dissipation;
    }
  }
}

void Simulation::set_threads(int threads) {
  if (threads < 1 || threads > 1024)
    throw std::invalid_argument("threads = " + std::to_string(threads) +
                                " is not allowed: must be in [1, 1024]");
  threads_ = threads;
}

void Simulation::set_force_backend(ForceBackend backend) {
  if (backend == ForceBackend::Avx512 && !kernel::available(kernel::Backend::Avx512))
    throw std::invalid_argument(
        "force backend avx512 is not available: this CPU (or this build) has no AVX-512F/DQ/VL");
  backend_ = backend;
  use_pair_kernel_ = backend != ForceBackend::Reference;
  simd_ = backend == ForceBackend::Avx512 ||
          (backend == ForceBackend::Auto && kernel::best_backend() == kernel::Backend::Avx512);
}

namespace {
// First particle of thread t's range of `team` (multiples of 8: whole SIMD
// blocks); range_begin(n, team, team) = n: the equal ranges of the separate
// drift and kick (the pair kernel's step balances its own, kernel::PairTeam).
std::size_t range_begin(std::size_t n, std::size_t t, std::size_t team) {
  return t == team ? n : (n * t / team) & ~std::size_t{7};
}

using kernel::Clock;
using kernel::run_team;
using kernel::seconds_since;
}  // namespace

void Simulation::index_pairs() {
  team_.index(list_.first().data(), list_.second().data(), list_.size(), p_.size());
}

void Simulation::set_thread_shares(const std::vector<double>& shares) {
  team_.set_shares(shares, static_cast<std::size_t>(threads_));
}

double* Simulation::record_base() { return team_.records(); }

void Simulation::pair_kernel_forces() {
  force_pass_setup(false);
  run_team(threads_, [this](std::size_t tid, std::size_t size) { force_pass_body(tid, size); });
  force_pass_finish();
}

void Simulation::force_pass_setup(bool kick) {
  ForcePass& fp = pass_;
  fp.rod = path_ == ShapePath::Rod;
  fp.spin = spins();
  fp.kick = kick;
  fp.records_written = false;
  const std::size_t n = p_.size(), np = list_.size();
  kernel::PairInput& in = fp.in;
  // Packed records (pair_kernel.hpp), rewritten every step from the store.
  in.rec_pos = record_base();
  in.rec_vel = in.rec_pos + kernel::velocity_offset(fp.rod, fp.spin, n);
  in.first = list_.first().data();
  in.second = list_.second().data();
  in.lx = box_.lx;
  in.ly = box_.ly;
  in.lz = box_.lz;
  in.offset = box_.offset;
  in.image_speed = s_.gamma_dot * box_.ly;
  in.stiffness = c_.stiffness;
  in.damping = c_.damping;
  in.overlap_limit = s_.overlap_limit;
  const std::size_t team = static_cast<std::size_t>(threads_);
  fp.team = team;
  if (!team_.partitioned(team, n)) team_.partition(team, in.first, in.second);
  kernel::PairForces& out = fp.out;
  out = team_.outputs(n > 0 ? p_.f[0].data() : nullptr, n > 0 ? p_.torque[0].data() : nullptr);
  fp.chunk = kernel::chunk_function(lane_backend(), fp.rod, friction_, pd_.on);
  if (pd_.on) {
    in.neg_two_ln_e = pd_.neg_two_ln_e;
    in.damping_root = pd_.root;
    in.tangential_damping_ratio = pd_.tangential_ratio;
  }
  if (friction_) {
    in.friction = t_.friction;
    in.neg_tangential_stiffness = -t_.stiffness;
    in.inv_neg_tangential_stiffness = 1.0 / -t_.stiffness;
    in.tangential_damping = t_.damping;
    in.dt = s_.dt;
    out.xix = xi_.x.data();
    out.xiy = xi_.y.data();
    out.xiz = xi_.z.data();
  }

  team_.begin_pass(team, np);  // (the r_y F_y blocks, the overlap flags)

  // Thread t drifts and packs the particles [split[t], split[t+1]), holds
  // the rows [pair_split[t], pair_split[t+1]) of the list and closes the
  // particles [close_split[t], close_split[t+1]) (kernel::PairTeam).
  fp.kick_fn = nullptr;
  if (kick && n > 0) {
    fp.kin = kick_input();
    // (Spinning spheres take the rod kick: I_par = I_perp, so u drops out.)
    fp.kick_fn = kernel::kick_function(lane_backend(), fp.spin);
  }
  kick_bad_.assign(team, 0);
  if (kick) kinetic_sums_.assign((n + kSumBlock - 1) / kSumBlock, 0.0);
}

// The kernel's packed records of particles [i0, i1) (pair_kernel.hpp): rods
// 8 doubles a record, of which the kernel reads a[0..7], b[0..5]; spheres 4,
// all written (b[3] = 0, so that whole lines are written).
void Simulation::write_records(std::size_t i0, std::size_t i1) {
  const bool rod = path_ == ShapePath::Rod;
  const std::size_t width = kernel::record_width(rod);
  double* const rec_pos = record_base();
  double* const rec_vel = rec_pos + kernel::velocity_offset(rod, spins(), p_.size());
  if (path_ == ShapePath::SpinningSphere) {
    // Positions as a sphere's (x y z R), velocities as a rod's (v, omega).
    for (std::size_t i = i0; i < i1; ++i) {
      double* a = rec_pos + width * i;
      double* b = rec_vel + 8 * i;
      const Vec3& x = p_.x[i];
      const Vec3& v = p_.v[i];
      const Vec3& w = p_.omega[i];
      a[0] = x.x(), a[1] = x.y(), a[2] = x.z(), a[3] = p_.radius[i];
      b[0] = v.x(), b[1] = v.y(), b[2] = v.z();
      b[3] = w.x(), b[4] = w.y(), b[5] = w.z();
    }
  } else if (rod) {
    for (std::size_t i = i0; i < i1; ++i) {
      double* a = rec_pos + width * i;
      double* b = rec_vel + width * i;
      const Vec3& x = p_.x[i];
      const Vec3& v = p_.v[i];
      const Vec3& u = p_.u[i];
      const Vec3& w = p_.omega[i];
      a[0] = x.x(), a[1] = x.y(), a[2] = x.z(), a[3] = p_.radius[i];
      a[4] = u.x(), a[5] = u.y(), a[6] = u.z(), a[7] = p_.half_length[i];
      b[0] = v.x(), b[1] = v.y(), b[2] = v.z();
      b[3] = w.x(), b[4] = w.y(), b[5] = w.z();
    }
  } else {
    for (std::size_t i = i0; i < i1; ++i) {
      double* a = rec_pos + width * i;
      double* b = rec_vel + width * i;
      const Vec3& x = p_.x[i];
      const Vec3& v = p_.v[i];
      a[0] = x.x(), a[1] = x.y(), a[2] = x.z(), a[3] = p_.radius[i];
      b[0] = v.x(), b[1] = v.y(), b[2] = v.z(), b[3] = 0.0;
    }
  }
  if (pd_.on) {  // the masses of the pair damping (kernel::mass_slot)
    const std::size_t vw = spins() ? 8 : width, slot = kernel::mass_slot(spins());
    for (std::size_t i = i0; i < i1; ++i) rec_vel[vw * i + slot] = p_.mass[i];
  }
}

// Zero sums for the scatter of the pair kernel (kernel::PairForces).
void Simulation::clear_sums(std::size_t i0, std::size_t i1) {
  for (std::size_t i = i0; i < i1; ++i) p_.f[i].setZero();
  if (spins())
    for (std::size_t i = i0; i < i1; ++i) p_.torque[i].setZero();
}

// One thread's part of the pass (tid of size threads; on one thread called
// directly, where the barriers do nothing): records and zero sums (unless
// the drift did them), the thread's rows of pairs (scattered at once, shared
// particles' shares stored), then the shared particles' sums and the closing
// half kick, then (with the kick) the blocks of the m v_y^2 sum.
void Simulation::force_pass_body(std::size_t tid, std::size_t size) {
  const ForcePass& fp = pass_;
  const std::size_t team = fp.team;
  const std::size_t* const ps = team_.split().data();
  if (!fp.records_written) {
    for (std::size_t t = tid; t < team; t += size) {
      write_records(ps[t], ps[t + 1]);
      clear_sums(ps[t], ps[t + 1]);
    }
#pragma omp barrier
  }
  for (std::size_t t = tid; t < team; t += size) team_.pair_rows(t, fp.chunk, fp.in, fp.out);
#pragma omp barrier
  // Block by block of the m v_y^2 sum (while the block's velocities are in
  // cache): the shared particles' sums, the kick, and the block's sum when it
  // lies within the thread's particles (the others in force_pass_finish).
  const std::size_t n = p_.size();
  const std::size_t* const cs = team_.close_split().data();
  const bool timed = team > 1;  // for the load balance
  for (std::size_t t = tid; t < team; t += size) {
    const Clock::time_point t0 = timed ? Clock::now() : Clock::time_point{};
    for (std::size_t lo = cs[t]; lo < cs[t + 1];) {
      const std::size_t q = lo / kSumBlock;
      const std::size_t block_end = std::min(n, (q + 1) * kSumBlock);
      const std::size_t hi = std::min(cs[t + 1], block_end);
      if (team_.has_shared())
        team_.gather_shared(fp.out, fp.spin, p_.f.data(), p_.torque.data(), lo, hi);
      if (fp.kick_fn != nullptr && fp.kick_fn(fp.kin, lo, hi)) kick_bad_[t] = 1;
      if (fp.kick && lo == q * kSumBlock && hi == block_end)
        kinetic_sums_[q] = kinetic_block_sum(q);
      lo = hi;
    }
    if (timed) team_.add_time(t, kernel::PairTeam::kClosePart, seconds_since(t0));
  }
}

void Simulation::force_pass_finish() {
  if (pass_.kick) {
    // The m v_y^2 blocks that two threads' closing ranges share.
    const std::size_t n = p_.size();
    const std::size_t* const cs = team_.close_split().data();
    for (std::size_t t = 1; t < pass_.team; ++t) {
      const std::size_t q = cs[t] / kSumBlock;
      if (cs[t] % kSumBlock != 0 && cs[t] < n) kinetic_sums_[q] = kinetic_block_sum(q);
    }
    double kyy = 0.0;
    for (double s : kinetic_sums_) kyy += s;
    kinetic_yy_ = kyy;
    bad_speed_ = false;
    for (char b : kick_bad_)
      if (b) bad_speed_ = true;
  }
  bool bad = false;
  virial_yy_ = team_.finish_pass(pass_.out, &bad);
  if (bad) bad_overlap_ = true;
}

void Simulation::compute_forces(bool sample) {
  if (friction_ && path_ == ShapePath::Rod) {
    if (sample) {
      force_kernel<true, true, true>();
    } else if (use_pair_kernel_) {
      pair_kernel_forces();
    } else {
      force_kernel<true, false, true>();
    }
  } else if (friction_) {  // spinning spheres (set_friction: a path that spins)
    if (sample) {
      force_kernel<false, true, true>();
    } else if (use_pair_kernel_) {
      pair_kernel_forces();
    } else {
      force_kernel<false, false, true>();
    }
  } else if (path_ == ShapePath::Rod) {
    if (sample) {
      force_kernel<true, true>();
    } else if (use_pair_kernel_) {
      pair_kernel_forces();
    } else {
      force_kernel<true, false>();
    }
  } else {
    if (sample) {
      force_kernel<false, true>();
    } else if (pair_kernel_on()) {
      pair_kernel_forces();
    } else {
      force_kernel<false, false>();
    }
  }
  if (bad_overlap_) report_overlap();
}

// ---------------------------------------------------------------------------
// Integration.
template <bool Rod, bool Spin>
void Simulation::drift() {
  const std::size_t n = p_.size();
  const double dt = s_.dt, hdt = 0.5 * s_.dt;
  const double scale = control_.scale(dt);  // L_y' = scale * L_y
  const double ly_old = box_.ly;
  const double gd = s_.gamma_dot;
  box_.ly *= scale;
  const double dx_offset = gd * box_.ly * dt;
  box_.advance_offset(dx_offset);
  offset_travel_ += std::abs(dx_offset);
  const double lx = box_.lx, ly = box_.ly, lz = box_.lz, off = box_.offset;
  const double jump = gd * ly;
  double max_move2 = 0.0;
  // Each particle on its own: threads change nothing (max is exact).
#pragma omp parallel for num_threads(threads_) if (threads_ > 1 && n >= 256) \
    reduction(max                                                            \
              : max_move2) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& v = p_.v[i];
    v += p_.f[i] * (p_.inv_mass[i] * hdt);
    Vec3 x = p_.x[i] + v * dt;
    Vec3 moved = v * dt;
    if (scale != 1.0) {
      // Affine y strain about the box centre, keeping the velocity relative
      // to the mean flow gamma_dot (y - L_y/2) unchanged.
      // The affine part is not counted in the displacement since the list
      // build: it changes every separation by the same factor, bounded in
      // check_neighbors by (longest particle + skin) |L_y / L_y(build) - 1|.
      const double dy = (scale - 1.0) * x.y();
      v.x() += gd * (scale - 1.0) * (x.y() - 0.5 * ly_old);
      x.y() += dy;
    }
    if (x.y() >= ly) {
      x.y() -= ly;
      x.x() -= off;
      v.x() -= jump;
    } else if (x.y() < 0.0) {
      x.y() += ly;
      x.x() += off;
      v.x() += jump;
    }
    // One period at most per step (the speed guard bounds the motion); the
    // Lees-Edwards shift above may need two in x.
    if (x.x() >= lx) x.x() -= lx;
    if (x.x() >= lx) x.x() -= lx;
    if (x.x() < 0.0) x.x() += lx;
    if (x.x() < 0.0) x.x() += lx;
    if (x.z() >= lz) x.z() -= lz;
    if (x.z() < 0.0) x.z() += lz;
    p_.x[i] = x;
    disp_[i] += moved;
    double move2 = disp_[i].squaredNorm();
    if constexpr (Rod) {
      Vec3& lm = p_.ang_mom[i];
      lm += p_.torque[i] * hdt;
      p_.q[i] =
          integrate::free_rotation_inv(p_.q[i], lm, p_.u[i], inv_i_par_[i], inv_i_perp_[i], dt);
      p_.u[i] = integrate::axis_of(p_.q[i]);
      p_.omega[i] = angular_velocity_inv(lm, p_.u[i], inv_i_par_[i], inv_i_perp_[i]);
      const double move = std::sqrt(move2) + p_.half_length[i] * (p_.u[i] - u_ref_[i]).norm();
      move2 = move * move;
    } else if constexpr (Spin) {
      // A spinning sphere: the half kick of L, no orientation to turn.
      Vec3& lm = p_.ang_mom[i];
      lm += p_.torque[i] * hdt;
      p_.omega[i] = angular_velocity_inv(lm, p_.u[i], inv_i_par_[i], inv_i_perp_[i]);
    }
    max_move2 = std::max(max_move2, move2);
  }
  max_move_ = std::sqrt(max_move2);
}

void Simulation::drift_setup() {
  kernel::DriftInput& in = drift_in_;
  in = kernel::DriftInput{};
  in.dt = s_.dt;
  in.hdt = 0.5 * s_.dt;
  in.scale = control_.scale(in.dt);
  in.ly_old = box_.ly;
  in.gamma_dot = s_.gamma_dot;
  box_.ly *= in.scale;
  const double dx_offset = s_.gamma_dot * box_.ly * in.dt;
  box_.advance_offset(dx_offset);
  offset_travel_ += std::abs(dx_offset);
  in.lx = box_.lx;
  in.ly = box_.ly;
  in.lz = box_.lz;
  in.offset = box_.offset;
  in.jump = s_.gamma_dot * box_.ly;
  if (p_.size() == 0) return;
  in.x = p_.x[0].data();
  in.v = p_.v[0].data();
  in.f = p_.f[0].data();
  in.disp = disp_[0].data();
  in.inv_mass = p_.inv_mass.data();
  in.q = p_.q[0].coeffs().data();
  in.u = p_.u[0].data();
  in.ang_mom = p_.ang_mom[0].data();
  in.omega = p_.omega[0].data();
  in.torque = p_.torque[0].data();
  in.u_ref = u_ref_[0].data();
  in.inv_i_par = inv_i_par_.data();
  in.inv_i_perp = inv_i_perp_.data();
  in.half_length = p_.half_length.data();
}

void Simulation::drift_kernel() {
  drift_setup();
  const std::size_t n = p_.size();
  if (n == 0) {
    max_move_ = 0.0;
    return;
  }
  const kernel::DriftInput& in = drift_in_;
  const kernel::DriftFunction fn =
      kernel::drift_function(lane_backend(), path_ == ShapePath::Rod, spins());
  const int nthreads = threads_;
  const std::size_t chunks = static_cast<std::size_t>(nthreads);
  double max_move2 = 0.0;
  if (nthreads > 1 && n >= 256) {
#pragma omp parallel for num_threads(nthreads) reduction(max : max_move2) schedule(static)
    for (std::size_t q = 0; q < chunks; ++q) {
      const std::size_t i0 = range_begin(n, q, chunks), i1 = range_begin(n, q + 1, chunks);
      max_move2 = std::max(max_move2, fn(in, i0, i1));
    }
  } else {
    max_move2 = fn(in, 0, n);  // the max is exact: the same value as by ranges
  }
  max_move_ = std::sqrt(max_move2);
}

void Simulation::fused_step() {
  // The sequence of step() for an ordinary step of the pair kernel (drift,
  // check_neighbors, pair_kernel_forces with the kick), the same operations
  // on the same particles, fused: each block of particles is drifted, packed
  // and its sums zeroed at once (while in cache), and on several threads all
  // of it runs in one parallel region: one fork and join per step, and two
  // barriers (after the drift, after the pairs) unless the list is rebuilt.
  // On one thread the body runs directly (the barriers then do nothing).
  drift_setup();
  const std::size_t n = p_.size();
  const std::size_t team = static_cast<std::size_t>(threads_);
  const kernel::DriftFunction fn =
      kernel::drift_function(lane_backend(), path_ == ShapePath::Rod, spins());
  thread_max_.assign(team, 0.0);
  force_pass_setup(true);  // this step's box and list; again after a rebuild
  pass_.records_written = true;
  // Taken before the region: the thread that rebuilds changes its inputs.
  const RebuildTest needs_rebuild = rebuild_test();
  const auto largest_move = [this] {
    double m2 = 0.0;
    for (double x : thread_max_) m2 = std::max(m2, x);
    return std::sqrt(m2);
  };
  bool rebuilt = false;
  std::exception_ptr error;
  const auto body = [&](std::size_t tid, std::size_t size) {
    // Each thread drifts its particles and packs their records, a block at a
    // time (the largest move is a max: exact in any grouping).
    for (std::size_t t = tid; t < team && n > 0; t += size) {
      const Clock::time_point t0 = team > 1 ? Clock::now() : Clock::time_point{};
      const std::size_t i0 = team_.split()[t], i1 = team_.split()[t + 1];
      double m2 = 0.0;
      for (std::size_t lo = i0; lo < i1; lo += kSumBlock) {
        const std::size_t hi = std::min(i1, lo + kSumBlock);
        m2 = std::max(m2, fn(drift_in_, lo, hi));
        write_records(lo, hi);
        clear_sums(lo, hi);
      }
      thread_max_[t] = m2;
      if (team > 1) team_.add_time(t, kernel::PairTeam::kDriftPart, seconds_since(t0));
    }
#pragma omp barrier
    // Every thread takes the same decision from the same numbers.
    if (needs_rebuild(largest_move())) {
#pragma omp single
      {
        try {
          const std::uint64_t sorts = sorts_;
          rebuild_neighbors();
          force_pass_setup(true);
          // A rebuild that sorted the particles moved them: pack again.
          if (sorts_ != sorts) write_records(0, n);
          pass_.records_written = true;
          rebuilt = true;
        } catch (...) {
          error = std::current_exception();
        }
      }  // (implicit barrier)
    }
    if (!error) force_pass_body(tid, size);
  };
  run_team(threads_, body);
  if (error) std::rethrow_exception(error);
  if (!rebuilt) max_move_ = largest_move();  // (a rebuild resets it to 0)
  force_pass_finish();
}

kernel::DriftInput Simulation::kick_input() {
  kernel::DriftInput in;
  in.hdt = 0.5 * s_.dt;
  const double vmax = s_.max_step_fraction * r_min_ / s_.dt;
  in.vmax2 = vmax * vmax;
  in.v = p_.v[0].data();
  in.f = p_.f[0].data();
  in.inv_mass = p_.inv_mass.data();
  in.u = p_.u[0].data();
  in.ang_mom = p_.ang_mom[0].data();
  in.omega = p_.omega[0].data();
  in.torque = p_.torque[0].data();
  in.inv_i_par = inv_i_par_.data();
  in.inv_i_perp = inv_i_perp_.data();
  return in;
}

void Simulation::kick_kernel() {
  const bool rod = spins();  // (spinning spheres: the rod kick, I_par = I_perp)
  const std::size_t n = p_.size();
  if (n == 0) return;
  const kernel::DriftInput in = kick_input();
  const kernel::KickFunction fn = kernel::kick_function(lane_backend(), rod);
  const int nthreads = threads_;
  const std::size_t chunks = static_cast<std::size_t>(nthreads);
  bool bad = false;
  if (nthreads > 1 && n >= 256) {
#pragma omp parallel for num_threads(nthreads) reduction(|| : bad) schedule(static)
    for (std::size_t q = 0; q < chunks; ++q) {
      const std::size_t i0 = range_begin(n, q, chunks), i1 = range_begin(n, q + 1, chunks);
      if (fn(in, i0, i1)) bad = true;
    }
  } else {
    bad = fn(in, 0, n);
  }
  kinetic_yy_ = kinetic_yy_sum();
  bad_speed_ = bad;
}

double Simulation::kinetic_block_sum(std::size_t q) const {
  // m v_y^2 of particles [q kSumBlock, (q + 1) kSumBlock), lanes as block_lane_sum.
  const std::size_t n = p_.size();
  double a[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = q * kSumBlock; i < std::min(n, (q + 1) * kSumBlock); ++i)
    a[i & 7] += p_.mass[i] * p_.v[i].y() * p_.v[i].y();
  return lane_tree(a);
}

double Simulation::kinetic_yy_sum() {
  // sum of m v_y^2 in blocks of kSumBlock particles (see kSumBlock).
  const std::size_t n = p_.size();
  const std::size_t blocks = (n + kSumBlock - 1) / kSumBlock;
  kinetic_sums_.assign(blocks, 0.0);
  double* const sums = kinetic_sums_.data();
  const int nthreads = threads_;
  // A parallel region costs more than the sum below some 8 blocks.
  if (nthreads > 1 && blocks >= 8) {
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (std::size_t q = 0; q < blocks; ++q) sums[q] = kinetic_block_sum(q);
  } else {
    for (std::size_t q = 0; q < blocks; ++q) sums[q] = kinetic_block_sum(q);
  }
  double kyy = 0.0;
  for (std::size_t q = 0; q < blocks; ++q) kyy += sums[q];
  return kyy;
}

template <bool Rod>
void Simulation::kick() {
  const std::size_t n = p_.size();
  const double hdt = 0.5 * s_.dt;
  const double vmax = s_.max_step_fraction * r_min_ / s_.dt;
  const double vmax2 = vmax * vmax;
  bool bad = false;
#pragma omp parallel for num_threads(threads_) if (threads_ > 1 && n >= 256) reduction(||     \
                                                                                       : bad) \
    schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& v = p_.v[i];
    v += p_.f[i] * (p_.inv_mass[i] * hdt);
    if (!(v.squaredNorm() <= vmax2)) bad = true;
    if constexpr (Rod) {
      p_.ang_mom[i] += p_.torque[i] * hdt;
      p_.omega[i] = angular_velocity_inv(p_.ang_mom[i], p_.u[i], inv_i_par_[i], inv_i_perp_[i]);
    }
  }
  kinetic_yy_ = kinetic_yy_sum();
  bad_speed_ = bad;
}

void Simulation::check_neighbors() {
  if (rebuild_test()(max_move_)) rebuild_neighbors();
}

Simulation::RebuildTest Simulation::rebuild_test() const {
  // Separations change by the particles' own moves (2 max_move), the
  // Lees-Edwards offset (image pairs) and the affine y strain of the box,
  // which scales every separation: at most reach |L_y / L_y(build) - 1| for
  // the pairs that matter (closer than reach).
  const double reach = longest_ + s_.skin;  // no pair farther apart can touch within a skin
  RebuildTest test;
  test.offset = offset_travel_;
  test.affine = reach * std::abs(box_.ly / ly_at_build_ - 1.0);
  test.skin = s_.skin;
  test.forced =
      s_.rebuild_interval > 0 && steps_ % static_cast<std::uint64_t>(s_.rebuild_interval) == 0;
  return test;
}

void Simulation::update_box_rate() {
  pressure_yy_ = (virial_yy_ + kinetic_yy_) / box_.volume();
  control_.update(s_.control, pressure_yy_, box_feedback(), s_.imposed_box_rate);
}

integrate::BoxFeedback Simulation::box_feedback() const noexcept {
  integrate::BoxFeedback f;
  f.target_pressure = s_.target_pressure;
  f.controller_time = s_.controller_time;
  f.controller_gain = s_.controller_gain;
  f.max_box_rate = s_.max_box_rate;
  f.stiffness = c_.stiffness;
  f.gamma_dot = s_.gamma_dot;
  return f;
}

void Simulation::step(bool sample) {
  if (pair_kernel_on() && !sample) {
    fused_step();
    if (bad_overlap_) report_overlap();
    if (bad_speed_) report_speed();
    finish_step();
    return;
  }
  // Sample steps (and the reference backend): drift, list check, the
  // reference loop's forces, kick.
  if (use_pair_kernel_) {
    drift_kernel();
  } else if (path_ == ShapePath::Rod) {
    drift<true>();
  } else if (path_ == ShapePath::SpinningSphere) {
    drift<false, true>();
  } else {
    drift<false>();
  }
  check_neighbors();
  compute_forces(sample);
  if (use_pair_kernel_) {
    kick_kernel();
  } else if (spins()) {
    kick<true>();  // (spinning spheres: L and omega; I_par = I_perp, u drops out)
  } else {
    kick<false>();
  }
  if (bad_speed_) report_speed();  // before the drag changes the speeds it reports
  finish_step();
}

void Simulation::finish_step() {
  if (s_.drag_rate > 0.0) {
    const double keep = std::exp(-s_.drag_rate * s_.dt);
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] *= keep;
      if (spins()) {
        p_.ang_mom[i] *= keep;
        p_.omega[i] *= keep;
      }
    }
  }
  time_ += s_.dt;
  strain_ += s_.gamma_dot * s_.dt;
  ++steps_;
  update_box_rate();
}

// ---------------------------------------------------------------------------
InstantStress Simulation::last_stress() const {
  InstantStress out;
  out.contact = virial_;
  out.volume = box_.volume();
  // Velocity fluctuations about the mean flow, centre-of-mass drift removed.
  const std::size_t n = p_.size();
  Vec3 mean = Vec3::Zero();
  double mtot = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 vp = p_.v[i];
    vp.x() -= s_.gamma_dot * (p_.x[i].y() - 0.5 * box_.ly);
    mean += p_.mass[i] * vp;
    mtot += p_.mass[i];
  }
  if (mtot > 0.0) mean /= mtot;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 vp = p_.v[i];
    vp.x() -= s_.gamma_dot * (p_.x[i].y() - 0.5 * box_.ly);
    vp -= mean;
    out.kinetic += p_.mass[i] * vp * vp.transpose();
  }
  return out;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    e += 0.5 * p_.mass[i] * p_.v[i].squaredNorm();
    if (spins()) e += 0.5 * p_.ang_mom[i].dot(p_.omega[i]);
  }
  return e;
}

double Simulation::potential_energy() const {
  double e = 0.0;
  const auto& first = list_.first();
  const auto& second = list_.second();
  for (std::size_t m = 0; m < first.size(); ++m) {
    const auto i = first[m], j = second[m];
    Vec3 r = p_.x[i] - p_.x[j];
    box_.minimum_image(r);
    const auto cp =
        geometry::closest_points(r, p_.u[i], p_.half_length[i], p_.u[j], p_.half_length[j]);
    const double delta = p_.radius[i] + p_.radius[j] - std::sqrt(cp.dist2);
    if (delta > 0.0) e += contact::NormalContactEvaluator(c_).energy(delta);
    if (friction_) {  // the tangential springs (zero off contact)
      const double xi[3] = {xi_.x[m], xi_.y[m], xi_.z[m]};
      e += contact::TangentialContactEvaluator::energy(t_.stiffness, xi);
    }
  }
  return e;
}

void Simulation::scale_ly(double factor) {
  const double ly_old = box_.ly;
  box_.ly *= factor;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.x[i].y() *= factor;
    p_.v[i].x() += s_.gamma_dot * (factor - 1.0) * (p_.x[i].y() / factor - 0.5 * ly_old);
    if (p_.x[i].y() >= box_.ly) p_.x[i].y() -= box_.ly;
  }
  rebuild_neighbors();
}

void Simulation::impose_shear_profile() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.v[i] = Vec3(s_.gamma_dot * (p_.x[i].y() - 0.5 * box_.ly), 0.0, 0.0);
    p_.ang_mom[i].setZero();
    p_.omega[i].setZero();
  }
}

// ---------------------------------------------------------------------------
void Simulation::report_overlap() const {
  // Find the worst pair again (only on failure, so no cost on normal steps).
  double worst = -1.0;
  std::uint32_t wi = 0, wj = 0;
  const auto& first = list_.first();
  const auto& second = list_.second();
  for (std::size_t m = 0; m < first.size(); ++m) {
    const auto i = first[m], j = second[m];
    Vec3 r = p_.x[i] - p_.x[j];
    box_.minimum_image(r);
    const auto cp =
        geometry::closest_points(r, p_.u[i], p_.half_length[i], p_.u[j], p_.half_length[j]);
    double frac =
        (p_.radius[i] + p_.radius[j] - std::sqrt(cp.dist2)) / std::min(p_.radius[i], p_.radius[j]);
    if (std::isnan(frac)) frac = 1e300;
    if (frac > worst) {
      worst = frac;
      wi = i;
      wj = j;
    }
  }
  std::ostringstream os;
  os << "numerical blow-up at step " << steps_ << " (strain " << strain_ << "): overlap of "
     << "particles " << wi << " and " << wj << " is " << worst
     << " of the smaller radius, beyond the limit " << s_.overlap_limit
     << " (time step too large, shear rate or pressure too high?)";
  throw NumericalBlowUp(os.str());
}

void Simulation::report_speed() const {
  std::size_t worst = 0;
  double vmax = -1.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    double sp = p_.v[i].norm();
    if (std::isnan(sp)) sp = 1e300;
    if (sp > vmax) {
      vmax = sp;
      worst = i;
    }
  }
  std::ostringstream os;
  os << "numerical blow-up at step " << steps_ << " (strain " << strain_
     << "): runaway kinetic energy, particle " << worst << " at position ("
     << p_.x[worst].transpose() << ") has speed " << vmax << ", moving " << vmax * s_.dt / r_min_
     << " of the smallest radius per step (limit " << s_.max_step_fraction << ")";
  throw NumericalBlowUp(os.str());
}

}  // namespace rodflow
