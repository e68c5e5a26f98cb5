// The production drift: half kick of the velocity, drift of the position
// through the sheared periodic box (affine L_y strain, Lees-Edwards wrap),
// and for rods the half kick of the angular momentum with the exact free
// rotation (free_rotation.hpp), over a range of particles, one SIMD lane per
// particle. Each lane repeats Simulation::drift operation for operation
// (Eigen's quaternion product and norm included), so every backend gives
// the reference's bits (tests/engine/kernel/test_pair_kernel.cpp). This header holds
// the data; the choice of backend is in kernel/dispatch.hpp, the arithmetic
// in kernel/drift_pipeline.hpp.
#pragma once

#include <cstddef>

namespace rodflow::kernel {

// Arrays hold 3 doubles per particle (q: 4, Eigen order x y z w).
struct DriftInput {
  double* x = nullptr;
  double* v = nullptr;
  const double* f = nullptr;
  double* disp = nullptr;  // displacement since the list build
  const double* inv_mass = nullptr;
  // rods only
  double* q = nullptr;
  double* u = nullptr;
  double* ang_mom = nullptr;
  double* omega = nullptr;
  const double* torque = nullptr;
  const double* u_ref = nullptr;  // axis at the list build
  const double* inv_i_par = nullptr;
  const double* inv_i_perp = nullptr;
  const double* half_length = nullptr;
  double dt = 0, hdt = 0;
  double scale = 1;  // L_y' / L_y this step
  double gamma_dot = 0;
  double ly_old = 0;                          // L_y before the step
  double lx = 0, ly = 0, lz = 0, offset = 0;  // the box after the step
  double jump = 0;                            // gamma_dot L_y
  double vmax2 = 0;                           // kick: the speed guard's limit, squared
};

// Drifts particles [i0, i1); returns the largest squared move bound.
using DriftFunction = double (*)(const DriftInput&, std::size_t i0, std::size_t i1);

// The closing half kick of particles [i0, i1) (Simulation::kick): velocity,
// angular momentum and angular velocity; returns true when a speed exceeds
// the guard (sqrt(vmax2)) or is NaN.
using KickFunction = bool (*)(const DriftInput&, std::size_t i0, std::size_t i1);

}  // namespace rodflow::kernel
