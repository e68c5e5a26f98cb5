// The DEM time stepper: particles in a Lees-Edwards box, spring-dashpot
// contacts (frictionless, or with Coulomb friction and a tangential spring:
// set_friction), velocity Verlet with exact free rotation between
// torque half kicks, neighbour list with a skin, and box control in y.
//
// Units: mean diameter d = 1, density 1, stiffness k = 1 (docs/physics.md#units).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "contact/normal_contact.hpp"
#include "contact/tangential_contact.hpp"
#include "geometry/sheared_box.hpp"
#include "integrate/box_control.hpp"
#include "kernel/backend.hpp"
#include "kernel/drift_kernel.hpp"
#include "kernel/pair_kernel.hpp"
#include "kernel/pair_team.hpp"
#include "kernel/reference_pair.hpp"
#include "neighbor/contact_history.hpp"
#include "neighbor/verlet_list.hpp"
#include "observe/dissipation_map.hpp"
#include "system/archive.hpp"
#include "system/particles.hpp"

namespace rodflow {

// Which kernels run: spheres need no rotation and use the point distance;
// frictional spheres spin (torques from the tangential force) but need no
// orientation: the point distance, and the angular momentum without the
// free rotation of the rod path (docs/physics.md#friction). SpinningSphere
// is meant for friction (set_friction); without it the forces come from the
// reference loop.
enum class ShapePath { Sphere, Rod, SpinningSphere };

// Which code computes the forces of ordinary (non-sample) steps. Every
// choice gives the same bits (tests/engine/kernel/test_pair_kernel.cpp): Reference is
// the one-pair-at-a-time scatter loop (also used on sample steps, which
// measure the full stress, contacts and dissipation); Scalar and Avx512 are
// the one-pass pair kernel (sim/pair_kernel.hpp) with a per-particle gather,
// threaded; Auto picks Avx512 when the CPU has it.
enum class ForceBackend { Auto, Reference, Scalar, Avx512 };

// A numerical blow-up detected by the guard: what, where, at which step.
class NumericalBlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StepSettings {
  double dt = 0.0;         // time step
  double gamma_dot = 0.0;  // imposed shear rate
  double skin = 0.3;       // Verlet skin, in mean diameters
  ShearControl control = ShearControl::Volume;
  double target_pressure = 1e-3;  // p_y, for ShearControl::Stress
  // Integral feedback on L_y: d ln L_y / dt = (P_yy - p_y) * g, clamped to
  // +-max_box_rate, with g = max(1 / (k controller_time),
  // controller_gain gamma_dot / p_y). The first term is the elastic loop
  // (a stress error of k/d corrected in controller_time), right in the
  // quasi-static limit; the second measures time in strain (a relative stress
  // error of 1 corrects ln L_y by controller_gain per unit strain), right
  // where the pressure is collisional (high I, low p_y) and the elastic loop
  // lags by strains of order one.
  double controller_time = 100.0;
  double controller_gain = 0.0;
  double max_box_rate = 1e-3;
  double imposed_box_rate = 0.0;  // d ln L_y / dt in ShearControl::Volume (0: fixed L_y)
  double drag_rate = 0.0;         // velocity drag (preparation only), 1/time
  double overlap_limit = 0.5;     // blow-up: overlap beyond this fraction of the smaller radius
  double max_step_fraction =
      0.5;  // blow-up: a particle moving more than this fraction of R_min per step
  // Every this many neighbour-list builds, reorder the particle store by
  // cell for memory locality (0: never; indices then change).
  int sort_interval = 0;
  // > 0: also rebuild the neighbour list every this many steps, needed or
  // not (to measure and check the on-demand rebuild; 0 in production).
  int rebuild_interval = 0;
};

// What a sample step measures, instantaneous values.
struct InstantStress {
  Mat3 contact = Mat3::Zero();  // sum over contacts of l_ij (x) F_ij
  Mat3 kinetic = Mat3::Zero();  // sum of m v' (x) v'
  double volume = 0.0;
  // sigma = -(contact + kinetic) / V, tension positive.
  Mat3 sigma() const { return -(contact + kinetic) / volume; }
};

// What a sample step of a frictional run measures of the tangential law
// (docs/physics.md#friction), instantaneous values.
struct FrictionSample {
  std::uint64_t loaded = 0;       // contacts with F_n > 0 (F_n the normal force with damping)
  std::uint64_t sliding = 0;      // of those, the ones that slide (|F_t| = mu_p F_n)
  double mobilisation_sum = 0.0;  // sum of |F_t| / (mu_p F_n) over the loaded contacts
  // Tangential dissipation: over the contacts, the work of the tangential
  // force on the relative motion of the surfaces, -F_t . v_t, less the
  // change of the energy in the spring, k_t (|xi|^2 - |xi_before|^2) / (2 dt)
  // (a sticking contact: gamma_t |v_t|^2 + k_t |v_t|^2 dt / 2; a sliding
  // one: the work of the Coulomb force, less what the spring stores), plus
  // k_t |xi_before|^2 / (2 dt) of the pairs that separated this step (the
  // energy their history held).
  double dissipation = 0.0;
};

class Simulation {
 public:
  Simulation(Particles particles, geometry::ShearedBox box, contact::NormalContactParams contact,
             StepSettings settings, ShapePath path);

  // One velocity-Verlet step. A sample step also accumulates the full contact
  // stress and the contact count of each particle (see last_stress() and
  // contact_counts()).
  void step(bool sample = false);

  // Forces and torques for the current configuration (also done by step()).
  void compute_forces(bool sample);

  // Measurements of the last sample step.
  InstantStress last_stress() const;
  const std::vector<std::uint16_t>& contact_counts() const noexcept { return contacts_; }
  std::uint64_t last_contact_total() const noexcept { return contact_total_; }
  // Dissipated power: normal dashpot, plus with friction the tangential
  // dissipation of last_friction_sample().
  double last_dissipation() const noexcept { return dissipation_; }
  // The tangential law's measurements (frictional runs only; zeros else).
  const FrictionSample& last_friction_sample() const noexcept { return friction_sample_; }

  // Energies (for tests and diagnostics; loop over the pair list).
  double kinetic_energy() const;    // translational + rotational, lab frame
  double potential_energy() const;  // sum of k delta^2 / 2 (+ k_t |xi|^2 / 2 with friction)

  // Mean normal stress P_yy = -sigma_yy of the last step (contact + kinetic).
  double pressure_yy() const noexcept { return pressure_yy_; }

  const Particles& particles() const noexcept { return p_; }
  Particles& particles_mutable() noexcept { return p_; }
  const geometry::ShearedBox& box() const noexcept { return box_; }
  const StepSettings& settings() const noexcept { return s_; }
  StepSettings& settings_mutable() noexcept { return s_; }
  const contact::NormalContactParams& contact_params() const noexcept { return c_; }

  // Coulomb friction with a tangential spring (contact/tangential_contact.hpp,
  // docs/physics.md#friction), from the next force evaluation on; friction
  // 0 switches it off (the frictionless kernels, nothing of it computed) and
  // clears every contact's history. Needs a path that spins (Rod,
  // SpinningSphere); throws std::invalid_argument otherwise.
  void set_friction(const contact::TangentialContactParams& t);
  bool frictional() const noexcept { return friction_; }
  // The dashpot of each pair from its reduced mass (run parameter
  // damping_mass = pair; contact::PairDampingParams), from the next force
  // evaluation on; on = false: the one b of contact_params() (and gamma_t
  // of friction_params()) for every pair. Part of the parameters, not of the
  // checkpoint (set it before loading, as set_friction).
  void set_pair_damping(const contact::PairDampingParams& d) noexcept { pd_ = d; }
  const contact::PairDampingParams& pair_damping() const noexcept { return pd_; }
  const contact::TangentialContactParams& friction_params() const noexcept { return t_; }
  // The tangential displacement of each listed pair (i relative to j),
  // indexed like neighbor_list(); zero for pairs not in contact. Empty
  // without friction.
  const neighbor::PairHistory& contact_history() const noexcept { return xi_; }
  ShapePath path() const noexcept { return path_; }
  // Whether the particles carry angular momentum (rods, spinning spheres).
  bool spins() const noexcept { return path_ != ShapePath::Sphere; }

  double time() const noexcept { return time_; }
  double strain() const noexcept { return strain_; }
  std::uint64_t steps() const noexcept { return steps_; }
  std::uint64_t neighbor_builds() const noexcept { return list_.builds(); }
  double box_rate() const noexcept { return control_.rate(); }
  const neighbor::VerletList& neighbor_list() const noexcept { return list_; }
  // Particles whose pairs several threads held in the last threaded force
  // pass (their sums gathered after it; the others' scattered at once).
  std::size_t shared_particles() const noexcept { return team_.shared_count(); }
  // Gather every particle's sums from stored per-pair results, as if all
  // were shared (the scheme before the direct scatter; same bits): for
  // benchmarks (rodflow_bench --production --scatter).
  void set_gather_all(bool on) { team_.set_gather_all(on); }

  // Fixed shares of the threads' work (one per thread of threads(),
  // positive; the same for the drift, the pairs and the closing part)
  // instead of the measured load balance, until set_threads changes the
  // count; empty: back to measuring. Results do not depend on the split; for
  // tests and benchmarks. Throws std::invalid_argument on a bad share or
  // count.
  void set_thread_shares(const std::vector<double>& shares);

  // Replace the box length L_y by scaling y positions affinely about the box
  // centre (used by preparation in volume control).
  void scale_ly(double factor);
  // Set velocities to the mean shear flow v_x = gamma_dot (y - L_y/2), zero spin.
  void impose_shear_profile();
  // Invalidate the neighbour list (after changing positions from outside).
  void rebuild_neighbors();
  // A new Verlet skin (>= 0, in the units of the box), the list rebuilt
  // with it. The forces are the same; the order of the listed pairs, and so
  // the trajectory at rounding level, follows the skin. For benchmarks.
  void set_skin(double skin);
  double skin() const noexcept { return s_.skin; }

  // Accumulate the dissipation map on sample steps (rod path only); null:
  // off, and nothing is computed for it.
  void set_dissipation_map(observe::DissipationMap* map) noexcept { map_ = map; }

  // Threads for one step (>= 1; results do not depend on it, bit for bit).
  void set_threads(int threads);
  int threads() const noexcept { return threads_; }
  // Force code of ordinary steps (see ForceBackend); throws
  // std::invalid_argument when the CPU cannot run it.
  void set_force_backend(ForceBackend backend);
  ForceBackend force_backend() const noexcept { return backend_; }

  // Expose the raw state for exact checkpoint / restore.
  void set_clock(double time, double strain, std::uint64_t steps) {
    time_ = time;
    strain_ = strain;
    steps_ = steps;
  }
  void set_box_rate(double rate) { control_.set_rate(rate); }

  // Everything the future of the trajectory depends on, including the
  // forces of the last step (the next half kick uses them), the neighbour
  // list and its validity tracking.
  template <class Archive>
  void checkpoint(Archive& ar);

 private:
  // The reference loop (kernel/reference_pair.hpp for each pair) and its
  // parts: zeroing, a separated pair's history, the scatter of one pair, a
  // sample step's measurements of one contact, the pass's sums.
  template <bool Rod, bool Sample, bool Friction = false>
  void force_kernel();
  struct ReferenceSums;
  template <bool Torques, bool Sample>
  void begin_reference_pass();
  template <bool Sample>
  void lose_history(std::size_t m, double& lost);
  template <bool Torques>
  void scatter_pair(std::uint32_t i, std::uint32_t j, const Vec3& force,
                    const kernel::reference::Contact& c);
  template <bool Rod, bool Friction>
  void sample_contact(std::uint32_t i, std::uint32_t j, const kernel::reference::PairGeometry& g,
                      const kernel::reference::Contact& c, double b, const Vec3& force,
                      double tangential_power, ReferenceSums& sums);
  template <bool Sample, bool Friction>
  void end_reference_pass(const ReferenceSums& sums);
  kernel::reference::Body body(std::size_t i) const {
    return {p_.x[i], p_.v[i], p_.omega[i], p_.u[i], p_.radius[i], p_.half_length[i]};
  }
  // The pair kernel's forces alone (compute_forces); fused_step runs the
  // same pass with the closing half kick.
  void pair_kernel_forces();
  // Its three parts: serial set-up, each thread's share (barriers inside;
  // called from a parallel region, or directly on one thread), serial sums.
  void force_pass_setup(bool kick);
  void force_pass_body(std::size_t tid, std::size_t size);
  void force_pass_finish();
  void write_records(std::size_t i0, std::size_t i1);  // packed records of [i0, i1)
  void clear_sums(std::size_t i0, std::size_t i1);     // zero force (and torque) of [i0, i1)
  double* record_base();  // the team's records, 64-byte aligned: positions, then velocities
  // An ordinary step of the pair kernel, fused block by block, on several
  // threads in one parallel region: drift, list check (every thread; a
  // rebuild on one), force pass with the kick.
  void fused_step();
  // check_neighbors' test, all but the largest move fixed when it is made.
  struct RebuildTest {
    double offset = 0.0, affine = 0.0, skin = 0.0;
    bool forced = false;
    bool operator()(double max_move) const {
      return 2.0 * max_move + offset + affine > skin || forced;
    }
  };
  RebuildTest rebuild_test() const;
  void index_pairs();  // the team's per-particle views of the list (after each build)
  template <bool Rod, bool Spin = Rod>
  void drift();
  void drift_kernel();  // the same, through integrate/drift_kernel.hpp
  void drift_setup();   // its serial part: the box moves, drift_in_ is filled
  void finish_step();   // drag, clock and box control after the forces and kick
  void kick_kernel();
  // The pair kernel runs this path's forces (not SpinningSphere without
  // friction, which the reference loop serves).
  bool pair_kernel_on() const noexcept {
    return use_pair_kernel_ && (path_ != ShapePath::SpinningSphere || friction_);
  }
  kernel::DriftInput kick_input();  // the kick's view of the store (n > 0)
  kernel::Backend lane_backend() const noexcept {
    return simd_ ? kernel::Backend::Avx512 : kernel::Backend::Scalar;
  }
  double kinetic_yy_sum();  // sum of m v_y^2 (blocked, thread-independent order)
  double kinetic_block_sum(std::size_t q) const;  // its block q
  template <bool Rod>
  void kick();
  void check_neighbors();
  void refresh_derived();  // inverse moments of inertia
  void update_box_rate();  // P_yy of this step, then the rate of the next (control_)
  integrate::BoxFeedback box_feedback() const noexcept;
  [[noreturn]] void report_overlap() const;
  [[noreturn]] void report_speed() const;

  Particles p_;
  geometry::ShearedBox box_;
  contact::NormalContactParams c_;
  StepSettings s_;
  ShapePath path_;
  neighbor::VerletList list_;

  double time_ = 0.0, strain_ = 0.0;
  std::uint64_t steps_ = 0;
  integrate::BoxControl control_;  // d ln L_y / dt applied in the next drift

  // Neighbour-list validity tracking.
  std::vector<Vec3> disp_;   // displacement since the last build
  std::vector<Vec3> u_ref_;  // axis at the last build
  double offset_travel_ = 0.0;
  double ly_at_build_ = 0.0;
  double longest_ = 0.0;  // longest particle, 2 (h + R) (refresh_derived)
  double max_move_ = 0.0;

  // Per-step measurements.
  double virial_yy_ = 0.0, kinetic_yy_ = 0.0, pressure_yy_ = 0.0;
  Mat3 virial_ = Mat3::Zero();
  std::vector<std::uint16_t> contacts_;
  std::uint64_t contact_total_ = 0;
  double dissipation_ = 0.0;
  FrictionSample friction_sample_{};
  bool bad_overlap_ = false, bad_speed_ = false;
  double r_min_ = 0.0;
  std::vector<double> inv_i_par_, inv_i_perp_;
  observe::DissipationMap* map_ = nullptr;
  int builds_since_sort_ = 0;

  // Friction (set_friction): the law, and the history of each listed pair,
  // carried across list rebuilds (neighbor/contact_history.hpp).
  contact::TangentialContactParams t_{};
  bool friction_ = false;
  contact::PairDampingParams pd_{};  // set_pair_damping
  neighbor::PairHistory xi_, xi_old_;
  std::vector<std::uint32_t> old_first_, old_second_, sort_order_, carry_scratch_;

  // Pair kernel (not part of the state: rebuilt with the list).
  int threads_ = 1;
  ForceBackend backend_ = ForceBackend::Auto;
  bool use_pair_kernel_ = false;
  bool simd_ = false;
  // The threads' pairs and particles, the load balance, the per-pair
  // results and the packed records (kernel/pair_team.hpp).
  kernel::PairTeam team_;
  std::vector<double> kinetic_sums_;  // the blocks of the m v_y^2 sum
  std::vector<char> kick_bad_;        // per thread: a speed beyond the limit
  struct ForcePass {                  // one pass of the pair kernel (force_pass_setup)
    kernel::PairInput in;
    kernel::PairForces out;
    kernel::ChunkFunction chunk = nullptr;
    kernel::DriftInput kin;
    kernel::KickFunction kick_fn = nullptr;
    std::size_t team = 1;
    bool rod = false, spin = false, kick = false;
    bool records_written = false;  // by the drift (fused_step)
  } pass_;
  std::uint64_t sorts_ = 0;         // locality sorts so far (rebuild_neighbors)
  kernel::DriftInput drift_in_;     // the drift of a fused step
  std::vector<double> thread_max_;  // its per-thread largest move^2
};

template <class Archive>
void Simulation::checkpoint(Archive& ar) {
  const int version = io_version_since(ar, "simulation/version", 2, 1);
  ar.io("particles/x", p_.x);
  ar.io("particles/v", p_.v);
  ar.io("particles/q", p_.q);
  ar.io("particles/u", p_.u);
  ar.io("particles/angular_momentum", p_.ang_mom);
  ar.io("particles/omega", p_.omega);
  ar.io("particles/force", p_.f);
  ar.io("particles/torque", p_.torque);
  ar.io("particles/radius", p_.radius);
  ar.io("particles/half_length", p_.half_length);
  ar.io("particles/mass", p_.mass);
  ar.io("particles/inv_mass", p_.inv_mass);
  ar.io("particles/i_par", p_.i_par);
  ar.io("particles/i_perp", p_.i_perp);
  ar.io("box/lx", box_.lx);
  ar.io("box/ly", box_.ly);
  ar.io("box/lz", box_.lz);
  ar.io("box/offset", box_.offset);
  ar.io("contact/stiffness", c_.stiffness);
  ar.io("contact/damping", c_.damping);
  ar.io("contact/collision_time", c_.collision_time);
  ar.io("settings/dt", s_.dt);
  ar.io("settings/gamma_dot", s_.gamma_dot);
  ar.io("settings/skin", s_.skin);
  io_enum(ar, "settings/control", s_.control);
  ar.io("settings/target_pressure", s_.target_pressure);
  ar.io("settings/controller_time", s_.controller_time);
  if (version >= 2) {
    ar.io("settings/controller_gain", s_.controller_gain);
    ar.io("settings/rebuild_interval", s_.rebuild_interval);
  } else {
    s_.controller_gain = 0.0;  // version 1: the elastic loop only
  }
  ar.io("settings/max_box_rate", s_.max_box_rate);
  ar.io("settings/imposed_box_rate", s_.imposed_box_rate);
  ar.io("settings/drag_rate", s_.drag_rate);
  ar.io("settings/overlap_limit", s_.overlap_limit);
  ar.io("settings/max_step_fraction", s_.max_step_fraction);
  ar.io("settings/sort_interval", s_.sort_interval);
  ar.io("neighbor/builds_since_sort", builds_since_sort_);
  io_enum(ar, "simulation/path", path_);
  ar.io("clock/time", time_);
  ar.io("clock/strain", strain_);
  ar.io("clock/steps", steps_);
  control_.checkpoint(ar);
  ar.io("control/virial_yy", virial_yy_);
  ar.io("control/kinetic_yy", kinetic_yy_);
  ar.io("control/pressure_yy", pressure_yy_);
  list_.checkpoint(ar);
  ar.io("neighbor/displacement", disp_);
  ar.io("neighbor/axis_at_build", u_ref_);
  ar.io("neighbor/offset_travel", offset_travel_);
  ar.io("neighbor/ly_at_build", ly_at_build_);
  ar.io("neighbor/max_move", max_move_);
  ar.io("simulation/r_min", r_min_);
  // Only frictional runs have these (a frictionless checkpoint is what it
  // was before friction existed); whether a run is frictional comes from its
  // parameters (set_friction before loading).
  if (friction_) {
    ar.io("contact/friction", t_.friction);
    ar.io("contact/tangential_stiffness", t_.stiffness);
    ar.io("contact/tangential_damping", t_.damping);
    ar.io("contact/history_x", xi_.x);
    ar.io("contact/history_y", xi_.y);
    ar.io("contact/history_z", xi_.z);
    if (ar.loading() && (xi_.x.size() != list_.size() || xi_.y.size() != list_.size() ||
                         xi_.z.size() != list_.size()))
      throw CheckpointError("checkpoint contact history has " + std::to_string(xi_.x.size()) +
                            " pairs, its neighbour list " + std::to_string(list_.size()));
  }
  if (ar.loading()) {
    refresh_derived();
    index_pairs();  // the per-particle views of the loaded list
    contacts_.assign(p_.size(), 0);
    const std::size_t n = p_.size();
    if (p_.v.size() != n || p_.q.size() != n || p_.radius.size() != n || disp_.size() != n ||
        u_ref_.size() != n) {
      throw CheckpointError("checkpoint particle arrays have inconsistent lengths");
    }
  }
}

}  // namespace rodflow
