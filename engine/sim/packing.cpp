#include "sim/packing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/segment_distance.hpp"
#include "integrate/free_rotation.hpp"
#include "system/shape.hpp"

namespace rodflow {

Particles make_particles(std::size_t n, double q, double polydispersity, Random& rng) {
  Particles p;
  p.resize(n);
  const double a = polydispersity * std::sqrt(3.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.5 * rng.uniform(1.0 - a, 1.0 + a);
    const double h = shape::half_length(r, q);
    const auto in = shape::inertia(r, h);
    p.radius[i] = r;
    p.half_length[i] = h;
    p.mass[i] = shape::volume(r, h);
    p.inv_mass[i] = 1.0 / p.mass[i];
    p.i_par[i] = in.parallel;
    p.i_perp[i] = in.perpendicular;
  }
  return p;
}

double particle_volume(const Particles& p) {
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) v += shape::volume(p.radius[i], p.half_length[i]);
  return v;
}

void place_randomly(Particles& p, const geometry::ShearedBox& box, Random& rng) {
  const std::size_t n = p.size();
  double reach = 0.0;  // largest centre distance at which two particles can touch
  for (std::size_t i = 0; i < n; ++i)
    reach = std::max(reach, 2.0 * (p.radius[i] + p.half_length[i]));
  // Cell hash with cells at least `reach` wide; with fewer than 3 cells
  // along an axis every cell is checked.
  const int nx = std::max(1, static_cast<int>(box.lx / reach));
  const int ny = std::max(1, static_cast<int>(box.ly / reach));
  const int nz = std::max(1, static_cast<int>(box.lz / reach));
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx) * ny * nz);
  auto cell_of = [&](const Vec3& x, int& cx, int& cy, int& cz) {
    cx = std::min(nx - 1, static_cast<int>(x.x() / box.lx * nx));
    cy = std::min(ny - 1, static_cast<int>(x.y() / box.ly * ny));
    cz = std::min(nz - 1, static_cast<int>(x.z() / box.lz * nz));
  };
  auto wrap = [](int c, int m) { return ((c % m) + m) % m; };
  const std::size_t max_attempts = 20000;
  for (std::size_t i = 0; i < n; ++i) {
    bool placed = false;
    for (std::size_t attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      const Vec3 x(rng.uniform() * box.lx, rng.uniform() * box.ly, rng.uniform() * box.lz);
      const Quat q = rng.rotation();
      const Vec3 u = integrate::axis_of(q);
      int cx, cy, cz;
      cell_of(x, cx, cy, cz);
      auto clashes_in = [&](std::size_t cell) {
        for (auto j : cells[cell]) {
          Vec3 r = x - p.x[j];
          box.minimum_image(r);
          const auto cp =
              geometry::closest_points(r, u, p.half_length[i], p.u[j], p.half_length[j]);
          const double touch = p.radius[i] + p.radius[j];
          if (cp.dist2 < touch * touch) return true;
        }
        return false;
      };
      bool clash = false;
      if (nx < 3 || ny < 3 || nz < 3) {
        // Too few cells for a stencil: check them all.
        for (std::size_t cell = 0; cell < cells.size() && !clash; ++cell) clash = clashes_in(cell);
      } else {
        for (int dy = -1; dy <= 1 && !clash; ++dy) {
          // Rows beyond the y boundary are Lees-Edwards images shifted in x.
          int cx_row = cx;
          if (cy + dy >= ny || cy + dy < 0) {
            const double shift = cy + dy >= ny ? 1.0 : -1.0;
            double xs = x.x() - shift * box.offset;
            xs -= box.lx * std::floor(xs / box.lx);
            cx_row = std::min(nx - 1, static_cast<int>(xs / box.lx * nx));
          }
          for (int dx = -1; dx <= 1 && !clash; ++dx)
            for (int dz = -1; dz <= 1 && !clash; ++dz)
              // NOLINTNEXTLINE(bugprone-misplaced-widening-cast): a cell index, < nx ny nz cells
              clash = clashes_in(static_cast<std::size_t>(
                  (wrap(cy + dy, ny) * nz + wrap(cz + dz, nz)) * nx + wrap(cx_row + dx, nx)));
        }
      }
      if (clash) continue;
      p.x[i] = x;
      p.q[i] = q;
      p.u[i] = u;
      // NOLINTNEXTLINE(bugprone-misplaced-widening-cast): a cell index, < nx ny nz cells
      cells[static_cast<std::size_t>((cy * nz + cz) * nx + cx)].push_back(
          static_cast<std::uint32_t>(i));
      placed = true;
    }
    if (!placed) {
      throw std::runtime_error("could not place particle " + std::to_string(i) + " of " +
                               std::to_string(n) + " without overlap: initial box too full");
    }
  }
}

}  // namespace rodflow
