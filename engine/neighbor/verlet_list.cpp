#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/segment_distance.hpp"

namespace rodflow::neighbor {

namespace {
int wrap_index(int c, int n) noexcept {
  c %= n;
  return c < 0 ? c + n : c;
}
}  // namespace

void VerletList::consider(const Particles& p, const geometry::ShearedBox& box, double skin,
                          std::uint32_t i, std::uint32_t j) {
  Vec3 r = p.x[i] - p.x[j];
  box.minimum_image(r);
  const double reach = p.radius[i] + p.radius[j] + skin;
  const double centre_reach = reach + p.half_length[i] + p.half_length[j];
  if (r.squaredNorm() >= centre_reach * centre_reach) return;
  const auto c = geometry::closest_points(r, p.u[i], p.half_length[i], p.u[j], p.half_length[j]);
  if (c.dist2 >= reach * reach) return;
  first_.push_back(i);
  second_.push_back(j);
}

void VerletList::build(const Particles& p, const geometry::ShearedBox& box, double skin) {
  ++builds_;
  first_.clear();
  second_.clear();
  double r_max = 0.0, h_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_max = std::max(r_max, p.radius[i]);
    h_max = std::max(h_max, p.half_length[i]);
  }
  const double rc = 2.0 * (r_max + h_max) + skin;
  if (box.lx < 3.0 * rc || box.ly < 3.0 * rc || box.lz < 3.0 * rc) {
    build_all_pairs(p, box, skin);
  } else {
    build_cells(p, box, skin, rc);
  }
}

void VerletList::build_all_pairs(const Particles& p, const geometry::ShearedBox& box, double skin) {
  const auto n = static_cast<std::uint32_t>(p.size());
  cell_particles_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) cell_particles_[i] = i;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) consider(p, box, skin, i, j);
}

void VerletList::build_cells(const Particles& p, const geometry::ShearedBox& box, double skin,
                             double rc) {
  const int nx = static_cast<int>(box.lx / rc);
  const int ny = static_cast<int>(box.ly / rc);
  const int nz = static_cast<int>(box.lz / rc);
  const double wx = box.lx / nx, wy = box.ly / ny, wz = box.lz / nz;
  const auto n = static_cast<std::uint32_t>(p.size());
  const std::size_t ncell = static_cast<std::size_t>(nx) * ny * nz;
  auto cell_index = [&](int cx, int cy, int cz) {
    return (static_cast<std::size_t>(cy) * nz + cz) * nx + cx;
  };

  // Counting sort of particles into cells.
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>(p.x[i].x() / wx));
    const int cy = std::min(ny - 1, static_cast<int>(p.x[i].y() / wy));
    const int cz = std::min(nz - 1, static_cast<int>(p.x[i].z() / wz));
    cell_of_[i] = static_cast<std::uint32_t>(cell_index(cx, cy, cz));
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::uint32_t i = 0; i < n; ++i) cell_particles_[fill[cell_of_[i]]++] = i;
  }

  for (std::uint32_t i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>(p.x[i].x() / wx));
    const int cy = std::min(ny - 1, static_cast<int>(p.x[i].y() / wy));
    const int cz = std::min(nz - 1, static_cast<int>(p.x[i].z() / wz));
    for (int dy = -1; dy <= 1; ++dy) {
      const int cy2 = cy + dy;
      // Rows beyond the y boundary are Lees-Edwards images shifted by
      // +-offset in x: find the x cells that the shifted images cover.
      int shift = 0;
      if (cy2 >= ny) shift = 1;
      if (cy2 < 0) shift = -1;
      int x_lo = cx - 1, x_hi = cx + 1;
      if (shift != 0) {
        const double xc = p.x[i].x() - shift * box.offset;
        x_lo = static_cast<int>(std::floor((xc - rc) / wx));
        x_hi = static_cast<int>(std::floor((xc + rc) / wx));
      }
      const int row = wrap_index(cy2, ny);
      for (int ix = x_lo; ix <= x_hi; ++ix) {
        const int cx2 = wrap_index(ix, nx);
        for (int dz = -1; dz <= 1; ++dz) {
          const int cz2 = wrap_index(cz + dz, nz);
          const std::size_t c = cell_index(cx2, row, cz2);
          for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const std::uint32_t j = cell_particles_[k];
            if (j > i) consider(p, box, skin, i, j);
          }
        }
      }
    }
  }
}

}  // namespace rodflow::neighbor
