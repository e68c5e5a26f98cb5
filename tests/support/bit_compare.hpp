// What the kernel tests (tests/engine/kernel/) share: a bit-for-bit
// comparison of vectors, and the pair damping of the default parameters
// with the check that it changes a packing's forces.
#pragma once

#include <cstring>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::testing {

// a and b hold the same bits (NaNs and signed zeros included).
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// The pair damping of the default restitution and x_gt (run parameter
// damping_mass = pair).
inline contact::PairDampingParams pair_damping() {
  return contact::PairDampingParams::from_restitution(RunParams{}.restitution,
                                                      RunParams{}.tangential_damping);
}

// One step of start with the pair damping changes its forces: the particles'
// masses differ (polydisperse), so the option is on in the comparison.
inline bool pair_damping_changes_forces(const Simulation& start) {
  Simulation mean = start, pair = start;
  pair.set_pair_damping(pair_damping());
  mean.step(false);
  pair.step(false);
  return !same_bits(mean.particles().f, pair.particles().f);
}

}  // namespace rodflow::testing
