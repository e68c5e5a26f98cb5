// Initial configurations: particle sizes and random non-overlapping
// placement.
#pragma once

#include "geometry/sheared_box.hpp"
#include "system/particles.hpp"
#include "system/random.hpp"

namespace rodflow {

// n particles of aspect ratio q with radii uniform on [R(1-a), R(1+a)],
// R = 0.5 (mean diameter 1), a = polydispersity * sqrt(3) (so that the
// standard deviation is `polydispersity` times the mean), unit density.
// Lengths scale with the radius. Positions are left at the origin.
Particles make_particles(std::size_t n, double q, double polydispersity, Random& rng);

// Places every particle at a uniformly random position and orientation
// without overlap (random sequential addition). Throws std::runtime_error
// when a particle cannot be placed after many attempts (box too full).
void place_randomly(Particles& p, const geometry::ShearedBox& box, Random& rng);

// Total particle volume.
double particle_volume(const Particles& p);

}  // namespace rodflow
