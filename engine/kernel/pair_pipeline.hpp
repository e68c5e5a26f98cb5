// The pair kernel (kernel/pair_kernel.hpp), written once for any
// backend B: a lane type V of B::W doubles, a mask M, an index vector I,
// and the operations below. Included only by the backend files; everything
// is a template on B, so that no inline function is shared between files
// compiled for different instruction sets. The lane vectors are in
// kernel/lanes.hpp.
//
// Each expression repeats the scalar reference (kernel/reference_pair.hpp,
// chained by Simulation::force_kernel; geometry::closest_points,
// ShearedBox::minimum_image) operation for operation, so that every lane
// gives the reference's bits:
//   std::max(a, b) is B::max(a, b) ((a < b) ? b : a), std::min likewise;
//   dot products sum (x + y) + z; cross products as Eigen's.
#pragma once

#include <cstddef>
#include <cstdint>

#include "contact/normal_contact.hpp"
#include "contact/tangential_contact.hpp"
#include "kernel/lanes.hpp"
#include "kernel/pair_kernel.hpp"

namespace rodflow::kernel::pipeline {

// Friction: the tangential law with each pair's history (PairForces::xi*),
// the frictionless instantiations untouched by it; with Rod false, spinning
// spheres (velocity records with the spin, torques from the contact point on
// the line of centres).
template <class B, bool Rod, bool Friction = false>
std::size_t pair_chunk(const PairInput& in, const PairForces& out, std::size_t m0, std::size_t m1,
                       bool* bad_overlap) {
  constexpr bool Torques = Rod || Friction;
  using V = typename B::V;
  using M = typename B::M;
  using I = typename B::I;
  constexpr int W = B::W;
  const V lx = B::set1(in.lx), ly = B::set1(in.ly), lz = B::set1(in.lz);
  const V hlx = B::set1(0.5 * in.lx), hly = B::set1(0.5 * in.ly), hlz = B::set1(0.5 * in.lz);
  const V off = B::set1(in.offset);
  const V zero = B::set1(0.0), one = B::set1(1.0), minus_one = B::set1(-1.0);
  const V half = B::set1(0.5);
  [[maybe_unused]] const V par_tol = B::set1(1e-26);  // geometry::kParallelSin2
  const V k = B::set1(in.stiffness), b = B::set1(in.damping);
  const V limit = B::set1(in.overlap_limit), speed = B::set1(in.image_speed);
  [[maybe_unused]] const V mu = B::set1(in.friction), neg_kt = B::set1(in.neg_tangential_stiffness);
  [[maybe_unused]] const V gt = B::set1(in.tangential_damping), step = B::set1(in.dt);
  M bad = B::first_n(0);
  std::size_t contacts = 0;
  // The sums of the row's particle i (3 i: its offset in f), held while the
  // chunk's contacts stay in its row: the same additions on f_i in the same
  // order. (j > i in every pair, so no j is the held particle.)
  constexpr std::size_t kNone = ~std::size_t{0};
  std::size_t row = kNone;
  double acc[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const auto flush = [&] {
    if (row == kNone) return;
    for (int c = 0; c < 3; ++c) out.f[row + c] = acc[c];
    if constexpr (Torques) {
      for (int c = 0; c < 3; ++c) out.torque[row + c] = acc[3 + c];
    }
  };
  // One group's forces and torques, lane by lane, with the mask of its
  // contacts, waiting for the scatter.
  struct Group {
    alignas(64) double lane[9][W];
    unsigned bits = 0;
    std::size_t m = 0;
  };
  // The group of pairs [m, m + W): its forces into g (g.bits = 0 when no
  // pair touches), the per-pair outputs stored.
  const auto compute = [&](std::size_t m, Group& g) {
    g.m = m;
    g.bits = 0;
    const int lanes = m1 - m < W ? static_cast<int>(m1 - m) : W;
    const M valid = B::first_n(lanes);
    const I ii = B::load_idx(in.first + m, valid);
    const I jj = B::load_idx(in.second + m, valid);
    V pi[8], pj[8];  // x y z R ux uy uz h of i and j
    if constexpr (Rod) {
      B::load_records(in.rec_pos, ii, pi);
      B::load_records(in.rec_pos, jj, pj);
    } else {  // x y z R only
      B::load_records4(in.rec_pos, ii, pi);
      B::load_records4(in.rec_pos, jj, pj);
    }
    V rx = pi[0] - pj[0], ry = pi[1] - pj[1], rz = pi[2] - pj[2];
    // Minimum image (ShearedBox::minimum_image).
    const M up = B::gt(ry, hly), down = B::mandnot(up, B::lt(ry, -hly));
    ry = B::select(up, ry - ly, B::select(down, ry + ly, ry));
    rx = B::select(up, rx - off, B::select(down, rx + off, rx));
    const V image = B::select(up, one, B::select(down, minus_one, zero));
    const M gx = B::gt(rx, hlx);
    rx = B::select(gx, rx - lx, rx);
    rx = B::select(B::mand(gx, B::gt(rx, hlx)), rx - lx, rx);
    const M sx = B::mandnot(gx, B::lt(rx, -hlx));
    rx = B::select(sx, rx + lx, rx);
    rx = B::select(B::mand(sx, B::lt(rx, -hlx)), rx + lx, rx);
    const M gz = B::gt(rz, hlz), sz = B::mandnot(gz, B::lt(rz, -hlz));
    rz = B::select(gz, rz - lz, B::select(sz, rz + lz, rz));

    const V ri = pi[3], rj = pj[3];
    const V sum_r = ri + rj;
    const Vec<B> r{rx, ry, rz};
    V dx = rx, dy = ry, dz = rz, dist2;
    [[maybe_unused]] V s, t;
    [[maybe_unused]] Vec<B> ui, uj;
    M contact;
    if constexpr (Rod) {
      const V hi = pi[7], hj = pj[7];
      const V reach = sum_r + hi + hj;
      // NaN separations count as contacts, as in the reference (the overlap
      // guard then reports them).
      const M near = B::mnot(B::ge(dot<B>(r, r), reach * reach));
      // geometry::closest_points
      ui = {pi[4], pi[5], pi[6]};
      uj = {pj[4], pj[5], pj[6]};
      const V a = dot<B>(ui, uj);
      const V r_i = dot<B>(r, ui);
      const V r_j = dot<B>(r, uj);
      const Vec<B> c = cross<B>(ui, uj);
      const V sin2 = dot<B>(c, c);
      const M parallel = B::lt(sin2, par_tol);
      const V s_line = (a * r_j - r_i) / B::max(sin2, par_tol);
      const V s_mid = half * (B::max(-hi, -r_i - hj) + B::min(hi, -r_i + hj));
      const V s_0 = clamp<B>(B::select(parallel, s_mid, s_line), hi);
      t = clamp<B>(a * s_0 + r_j, hj);
      s = clamp<B>(a * t - r_i, hi);
      dx = (rx + s * ui.x) - t * uj.x;
      dy = (ry + s * ui.y) - t * uj.y;
      dz = (rz + s * ui.z) - t * uj.z;
      dist2 = (dx * dx + dy * dy) + dz * dz;
      contact = B::mand(valid, B::mand(near, B::mnot(B::ge(dist2, sum_r * sum_r))));
    } else {
      dist2 = (dx * dx + dy * dy) + dz * dz;
      contact = B::mand(valid, B::mnot(B::ge(dist2, sum_r * sum_r)));
    }
    // Whether a share of this group's pairs is deferred (PairForces): then
    // the group's per-pair results are stored for the gather.
    bool keep = false;
    if (out.defer != nullptr)
      for (int l = 0; l < lanes; ++l) keep = keep || out.defer[m + l] != 0;
    if (!B::any(contact)) {
      // No force: zeros, which leave every sum of the gather unchanged.
      B::store(out.ryfy + m, zero, valid);
      if constexpr (Friction) {  // no contact, no history
        B::store(out.xix + m, zero, valid);
        B::store(out.xiy + m, zero, valid);
        B::store(out.xiz + m, zero, valid);
      }
      if (keep) {
        B::store(out.fx + m, zero, valid);
        B::store(out.fy + m, zero, valid);
        B::store(out.fz + m, zero, valid);
        if constexpr (Torques) {
          B::store(out.tix + m, zero, valid);
          B::store(out.tiy + m, zero, valid);
          B::store(out.tiz + m, zero, valid);
          B::store(out.tjx + m, zero, valid);
          B::store(out.tjy + m, zero, valid);
          B::store(out.tjz + m, zero, valid);
        }
      }
      return;
    }
    contacts += B::popcount(contact);

    // Force and torques (Simulation::force_kernel), kept on contact lanes.
    const V dist = B::sqrt(dist2);
    const V delta = sum_r - dist;
    bad = B::mor(bad, B::mand(contact, B::mnot(B::le(delta, limit * B::min(ri, rj)))));
    const M positive = B::gt(dist, zero);
    const V inv = one / B::select(positive, dist, one);
    const Vec<B> nrm{B::select(positive, dx * inv, zero), B::select(positive, dy * inv, one),
                     B::select(positive, dz * inv, zero)};
    V vi[8], vj[8];  // vx vy vz wx wy wz of i and j
    if constexpr (Torques) {
      B::load_records(in.rec_vel, ii, vi);
      B::load_records(in.rec_vel, jj, vj);
    } else {  // vx vy vz only
      B::load_records4(in.rec_vel, ii, vi);
      B::load_records4(in.rec_vel, jj, vj);
    }
    Vec<B> vrel{vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
    vrel.x = vrel.x - image * speed;
    [[maybe_unused]] Vec<B> arm_i, arm_j;
    if constexpr (Rod) {
      const V ci = ri - half * delta, cj = rj - half * delta;
      arm_i = {s * ui.x - ci * nrm.x, s * ui.y - ci * nrm.y, s * ui.z - ci * nrm.z};
      arm_j = {t * uj.x + cj * nrm.x, t * uj.y + cj * nrm.y, t * uj.z + cj * nrm.z};
      const Vec<B> wi = cross<B>(Vec<B>{vi[3], vi[4], vi[5]}, arm_i);
      const Vec<B> wj = cross<B>(Vec<B>{vj[3], vj[4], vj[5]}, arm_j);
      vrel = {vrel.x + (wi.x - wj.x), vrel.y + (wi.y - wj.y), vrel.z + (wi.z - wj.z)};
    } else if constexpr (Friction) {  // spinning spheres: the line of centres
      const V ci = ri - half * delta, cj = rj - half * delta;
      const V nci = -ci;
      arm_i = {nci * nrm.x, nci * nrm.y, nci * nrm.z};
      arm_j = {cj * nrm.x, cj * nrm.y, cj * nrm.z};
      const Vec<B> wi = cross<B>(Vec<B>{vi[3], vi[4], vi[5]}, arm_i);
      const Vec<B> wj = cross<B>(Vec<B>{vj[3], vj[4], vj[5]}, arm_j);
      vrel = {vrel.x + (wi.x - wj.x), vrel.y + (wi.y - wj.y), vrel.z + (wi.z - wj.z)};
    }
    const V vn = dot<B>(vrel, nrm);
    const V fmag = contact::NormalContactEvaluator::force<V>(delta, vn, k, b);
    Vec<B> force{fmag * nrm.x, fmag * nrm.y, fmag * nrm.z};
    if constexpr (Friction) {
      // The tangential law (Simulation::force_kernel), its history kept on
      // contact lanes and zeroed on the others.
      V xi[3] = {B::load(out.xix + m, valid), B::load(out.xiy + m, valid),
                 B::load(out.xiz + m, valid)};
      const V n3[3] = {nrm.x, nrm.y, nrm.z};
      const V vt[3] = {vrel.x - vn * nrm.x, vrel.y - vn * nrm.y, vrel.z - vn * nrm.z};
      V ft[3];
      contact::TangentialContactEvaluator::force<B>(xi, n3, vt, fmag, neg_kt, gt, mu, step, ft);
      B::store(out.xix + m, B::select(contact, xi[0], zero), valid);
      B::store(out.xiy + m, B::select(contact, xi[1], zero), valid);
      B::store(out.xiz + m, B::select(contact, xi[2], zero), valid);
      force = {force.x + ft[0], force.y + ft[1], force.z + ft[2]};
    }
    B::store(out.ryfy + m, B::select(contact, ry * force.y, zero), valid);
    [[maybe_unused]] Vec<B> ti, tj;
    if constexpr (Torques) {
      ti = cross<B>(arm_i, force);
      tj = cross<B>(arm_j, force);
    }
    if (keep) {
      B::store(out.fx + m, B::select(contact, force.x, zero), valid);
      B::store(out.fy + m, B::select(contact, force.y, zero), valid);
      B::store(out.fz + m, B::select(contact, force.z, zero), valid);
      if constexpr (Torques) {
        B::store(out.tix + m, B::select(contact, ti.x, zero), valid);
        B::store(out.tiy + m, B::select(contact, ti.y, zero), valid);
        B::store(out.tiz + m, B::select(contact, ti.z, zero), valid);
        B::store(out.tjx + m, B::select(contact, tj.x, zero), valid);
        B::store(out.tjy + m, B::select(contact, tj.y, zero), valid);
        B::store(out.tjz + m, B::select(contact, tj.z, zero), valid);
      }
    }
    double(&lane)[9][W] = g.lane;
    const M all = B::first_n(W);
    B::store(lane[0], force.x, all);
    B::store(lane[1], force.y, all);
    B::store(lane[2], force.z, all);
    if constexpr (Torques) {
      B::store(lane[3], ti.x, all);
      B::store(lane[4], ti.y, all);
      B::store(lane[5], ti.z, all);
      B::store(lane[6], tj.x, all);
      B::store(lane[7], tj.y, all);
      B::store(lane[8], tj.z, all);
    }
    g.bits = B::bits(contact);
  };
  // The scatter of a computed group, contact by contact in list order
  // (Simulation::force_kernel: f_i += F, f_j -= F, torque_i += arm_i x F,
  // torque_j -= arm_j x F).
  const auto scatter = [&](const Group& g) {
    const std::size_t m = g.m;
    const double(&lane)[9][W] = g.lane;
    for (unsigned bits = g.bits; bits != 0; bits &= bits - 1) {
      const int l = __builtin_ctz(bits);
      const std::size_t i = 3 * static_cast<std::size_t>(in.first[m + l]);
      const std::size_t j = 3 * static_cast<std::size_t>(in.second[m + l]);
      const unsigned share = out.defer != nullptr ? out.defer[m + l] : 0u;
      if ((share & 1u) == 0) {
        if (i != row) {
          flush();
          row = i;
          for (int c = 0; c < 3; ++c) acc[c] = out.f[i + c];
          if constexpr (Torques) {
            for (int c = 0; c < 3; ++c) acc[3 + c] = out.torque[i + c];
          }
        }
        for (int c = 0; c < 3; ++c) acc[c] += lane[c][l];
        if constexpr (Torques) {
          for (int c = 0; c < 3; ++c) acc[3 + c] += lane[3 + c][l];
        }
      }
      if ((share & 2u) == 0) {
        for (int c = 0; c < 3; ++c) out.f[j + c] -= lane[c][l];
        if constexpr (Torques) {
          for (int c = 0; c < 3; ++c) out.torque[j + c] -= lane[6 + c][l];
        }
      }
    }
  };
  // Software pipelined: group n + 1 is computed before group n is scattered,
  // so that its arithmetic (a chain of square roots and divisions with
  // friction) is issued ahead of the scatter's data-dependent branches and
  // overlaps them. The scatter keeps list order, so the sums are the same.
  Group groups[2];
  int cur = 0;
  bool pending = false;
  for (std::size_t m = m0; m < m1; m += W) {
    compute(m, groups[cur]);
    if (pending) scatter(groups[cur ^ 1]);
    pending = true;
    cur ^= 1;
  }
  if (pending) scatter(groups[cur ^ 1]);
  flush();
  if (B::any(bad)) *bad_overlap = true;
  return contacts;
}

}  // namespace rodflow::kernel::pipeline
