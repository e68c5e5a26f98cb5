// A dense packing for the unit tests: N particles of aspect ratio Q placed
// and compressed by ShearRun's own preparation in volume control at phi,
// returned as the Simulation at the start of the shear (shear rate
// I sqrt(p_y) set, nothing sheared yet). Tests shear it further themselves.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sim/shear_run.hpp"

namespace rodflow::testing {

// friction: mu_p of the run (0: frictionless), from the preparation on.
inline Simulation prepared_packing(double q, std::size_t particles, double inertial, double phi,
                                   std::uint64_t seed = 1, double friction = 0.0) {
  RunParams p;
  p.friction = friction;
  p.q = q;
  p.particles = particles;
  p.inertial = inertial;
  p.volume_fraction = phi;
  p.seed = seed;
  ShearRun run(p);
  while (run.phase() == Phase::Prepare) run.advance(10000);
  return run.simulation();
}

}  // namespace rodflow::testing
