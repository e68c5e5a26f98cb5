#include "system/particles.hpp"

namespace rodflow {

void Particles::resize(std::size_t n) {
  x.resize(n, Vec3::Zero());
  v.resize(n, Vec3::Zero());
  q.resize(n, Quat::Identity());
  u.resize(n, Vec3::UnitZ());
  ang_mom.resize(n, Vec3::Zero());
  omega.resize(n, Vec3::Zero());
  f.resize(n, Vec3::Zero());
  torque.resize(n, Vec3::Zero());
  radius.resize(n, 0.5);
  half_length.resize(n, 0.0);
  mass.resize(n, 1.0);
  inv_mass.resize(n, 1.0);
  i_par.resize(n, 1.0);
  i_perp.resize(n, 1.0);
}

namespace {
template <class T>
void apply(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  apply(x, order);
  apply(v, order);
  apply(q, order);
  apply(u, order);
  apply(ang_mom, order);
  apply(omega, order);
  apply(f, order);
  apply(torque, order);
  apply(radius, order);
  apply(half_length, order);
  apply(mass, order);
  apply(inv_mass, order);
  apply(i_par, order);
  apply(i_perp, order);
}

}  // namespace rodflow
