// The DEM time stepper: particles in a Lees-Edwards box, frictionless
// spring-dashpot contacts, velocity Verlet with exact free rotation between
// torque half kicks, neighbour list with a skin, and box control in y.
//
// Units: mean diameter d = 1, density 1, stiffness k = 1 (SPEC.md).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "contact/normal_contact.hpp"
#include "geometry/sheared_box.hpp"
#include "neighbor/verlet_list.hpp"
#include "system/particles.hpp"

namespace rodflow {

// How L_y evolves.
enum class ShearControl {
  Stress,  // L_y follows a feedback loop on sigma_yy = -p_y
  Volume,  // L_y fixed
};

// Which kernels run: spheres need no rotation and use the point distance.
enum class ShapePath { Sphere, Rod };

// A numerical blow-up detected by the guard: what, where, at which step.
class NumericalBlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StepSettings {
  double dt = 0.0;           // time step
  double gamma_dot = 0.0;    // imposed shear rate
  double skin = 0.3;         // Verlet skin, in mean diameters
  ShearControl control = ShearControl::Volume;
  double target_pressure = 1e-3;  // p_y, for ShearControl::Stress
  // Box strain rate of L_y: (P_yy - p_y) / (k/d) / controller_time, clamped
  // to +-max_box_rate.
  double controller_time = 100.0;
  double max_box_rate = 1e-3;
  double imposed_box_rate = 0.0;  // d ln L_y / dt in ShearControl::Volume (0: fixed L_y)
  double drag_rate = 0.0;         // velocity drag (preparation only), 1/time
  double overlap_limit = 0.5;     // blow-up: overlap beyond this fraction of the smaller radius
  double max_step_fraction = 0.5; // blow-up: a particle moving more than this fraction of R_min per step
};

// What a sample step measures, instantaneous values.
struct InstantStress {
  Mat3 contact = Mat3::Zero();  // sum over contacts of l_ij (x) F_ij
  Mat3 kinetic = Mat3::Zero();  // sum of m v' (x) v'
  double volume = 0.0;
  // sigma = -(contact + kinetic) / V, tension positive.
  Mat3 sigma() const { return -(contact + kinetic) / volume; }
};

class Simulation {
 public:
  Simulation(Particles particles, geometry::ShearedBox box, contact::NormalContactParams contact,
             StepSettings settings, ShapePath path);

  // One velocity-Verlet step. A sample step also accumulates the full contact
  // stress and the contact count of each particle (see last_sample()).
  void step(bool sample = false);

  // Forces and torques for the current configuration (also done by step()).
  void compute_forces(bool sample);

  // Measurements of the last sample step.
  InstantStress last_stress() const;
  const std::vector<std::uint16_t>& contact_counts() const noexcept { return contacts_; }
  std::uint64_t last_contact_total() const noexcept { return contact_total_; }
  double last_dissipation() const noexcept { return dissipation_; }

  // Energies (for tests and diagnostics; loop over the pair list).
  double kinetic_energy() const;            // translational + rotational, lab frame
  double potential_energy() const;          // sum of k delta^2 / 2

  // Mean normal stress P_yy = -sigma_yy of the last step (contact + kinetic).
  double pressure_yy() const noexcept { return pressure_yy_; }

  const Particles& particles() const noexcept { return p_; }
  Particles& particles_mutable() noexcept { return p_; }
  const geometry::ShearedBox& box() const noexcept { return box_; }
  const StepSettings& settings() const noexcept { return s_; }
  StepSettings& settings_mutable() noexcept { return s_; }
  const contact::NormalContactParams& contact_params() const noexcept { return c_; }
  ShapePath path() const noexcept { return path_; }

  double time() const noexcept { return time_; }
  double strain() const noexcept { return strain_; }
  std::uint64_t steps() const noexcept { return steps_; }
  std::uint64_t neighbor_builds() const noexcept { return list_.builds(); }
  double box_rate() const noexcept { return box_rate_; }
  const neighbor::VerletList& neighbor_list() const noexcept { return list_; }

  // Replace the box length L_y by scaling y positions affinely about the box
  // centre (used by preparation in volume control).
  void scale_ly(double factor);
  // Set velocities to the mean shear flow v_x = gamma_dot (y - L_y/2), zero spin.
  void impose_shear_profile();
  // Invalidate the neighbour list (after changing positions from outside).
  void rebuild_neighbors();

  // Expose the raw state for exact checkpoint / restore.
  void set_clock(double time, double strain, std::uint64_t steps) {
    time_ = time;
    strain_ = strain;
    steps_ = steps;
  }
  void set_box_rate(double rate) { box_rate_ = rate; }
  void set_box(const geometry::ShearedBox& b) { box_ = b; rebuild_neighbors(); }

 private:
  template <bool Rod, bool Sample>
  void force_kernel();
  template <bool Rod>
  void drift();
  template <bool Rod>
  void kick();
  void check_neighbors();
  void update_box_rate();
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
  double box_rate_ = 0.0;  // d ln L_y / dt applied in the next drift

  // Neighbour-list validity tracking.
  std::vector<Vec3> disp_;    // displacement since the last build
  std::vector<Vec3> u_ref_;   // axis at the last build
  double offset_travel_ = 0.0;
  double ly_at_build_ = 0.0;
  double max_move_ = 0.0;

  // Per-step measurements.
  double virial_yy_ = 0.0, kinetic_yy_ = 0.0, pressure_yy_ = 0.0;
  Mat3 virial_ = Mat3::Zero();
  std::vector<std::uint16_t> contacts_;
  std::uint64_t contact_total_ = 0;
  double dissipation_ = 0.0;
  bool bad_overlap_ = false, bad_speed_ = false;
  double r_min_ = 0.0;
};

}  // namespace rodflow
