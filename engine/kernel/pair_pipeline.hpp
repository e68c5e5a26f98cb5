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
// the line of centres). PairDamping: each contact's b (and gamma_t) from the
// reduced mass of its pair (contact::PairDampingParams), the masses from the
// velocity records' mass_slot; false: the one b (and gamma_t) of PairInput.
template <class B, bool Rod, bool Friction = false, bool PairDamping = false>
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
  [[maybe_unused]] const V inv_neg_kt = B::set1(in.inv_neg_tangential_stiffness);
  M bad = B::first_n(0);
  std::size_t contacts = 0;

  // The chunk goes in batches of kBatch pairs, each in three passes:
  //   1. the geometry of every pair (minimum image, closest points, overlap
  //      test); the pairs in contact are packed, in list order, into the
  //      batch's columns below with what the force needs (W lanes at a time,
  //      compressed), the others get their zeros (r_y F_y, history, shares);
  //   2. the force and torques of the packed contacts, W at a time: every
  //      lane is a contact, where the list's groups hold about 40 % of them;
  //   3. the scatter, contact by contact in list order.
  // Each lane still performs the reference's operations on the same values,
  // so the bits are those of the one-pair-at-a-time loop.
  constexpr std::size_t kBatch = 128;
  constexpr std::size_t kCap = kBatch + W;  // a compressed store writes W lanes
  enum Column : int {
    cDX,
    cDY,
    cDZ,
    cD2,
    cRY,
    cIMG,
    cRI,
    cRJ,  // every shape
    cS,
    cT,
    cUIX,
    cUIY,
    cUIZ,
    cUJX,
    cUJY,
    cUJZ  // rods
  };
  constexpr int kColumns = Rod ? 16 : 8;
  constexpr int kHistory = Friction ? 3 : 1;
  // Per contact: force on i (3), torques on i (3) and j (3), r_y F_y.
  enum Result : int { rFX, rFY, rFZ, rTIX, rTIY, rTIZ, rTJX, rTJY, rTJZ, rRYFY };
  struct Packed {
    alignas(64) double col[kColumns][kCap];
    alignas(64) double xi[kHistory][kCap];
    alignas(64) double res[10][kCap];
    alignas(64) std::uint32_t m[kCap], i[kCap], j[kCap];
  };
  Packed pk;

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

  // Pass 1 over the pairs [m, m + W) of the batch: returns how many of them
  // touch, packed from pk's position n on.
  const auto sift = [&](std::size_t m, std::size_t n) -> std::size_t {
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

    const V sum_r = pi[3] + pj[3];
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
    // The pairs not in contact: no force, which leaves every sum unchanged
    // (zeros for the r_y F_y blocks and the gather), and no history.
    const M apart = B::mandnot(contact, valid);
    B::store(out.ryfy + m, zero, apart);
    if constexpr (Friction) {
      B::store(out.xix + m, zero, apart);
      B::store(out.xiy + m, zero, apart);
      B::store(out.xiz + m, zero, apart);
    }
    if (out.defer != nullptr) {
      B::store(out.fx + m, zero, apart);
      B::store(out.fy + m, zero, apart);
      B::store(out.fz + m, zero, apart);
      if constexpr (Torques) {
        B::store(out.tix + m, zero, apart);
        B::store(out.tiy + m, zero, apart);
        B::store(out.tiz + m, zero, apart);
        B::store(out.tjx + m, zero, apart);
        B::store(out.tjy + m, zero, apart);
        B::store(out.tjz + m, zero, apart);
      }
    }
    if (!B::any(contact)) return 0;
    B::compress_store(pk.col[cDX] + n, contact, dx);
    B::compress_store(pk.col[cDY] + n, contact, dy);
    B::compress_store(pk.col[cDZ] + n, contact, dz);
    B::compress_store(pk.col[cD2] + n, contact, dist2);
    B::compress_store(pk.col[cRY] + n, contact, ry);
    B::compress_store(pk.col[cIMG] + n, contact, image);
    B::compress_store(pk.col[cRI] + n, contact, pi[3]);
    B::compress_store(pk.col[cRJ] + n, contact, pj[3]);
    if constexpr (Rod) {
      B::compress_store(pk.col[cS] + n, contact, s);
      B::compress_store(pk.col[cT] + n, contact, t);
      B::compress_store(pk.col[cUIX] + n, contact, ui.x);
      B::compress_store(pk.col[cUIY] + n, contact, ui.y);
      B::compress_store(pk.col[cUIZ] + n, contact, ui.z);
      B::compress_store(pk.col[cUJX] + n, contact, uj.x);
      B::compress_store(pk.col[cUJY] + n, contact, uj.y);
      B::compress_store(pk.col[cUJZ] + n, contact, uj.z);
    }
    if constexpr (Friction) {
      B::compress_store(pk.xi[0] + n, contact, B::load(out.xix + m, contact));
      B::compress_store(pk.xi[1] + n, contact, B::load(out.xiy + m, contact));
      B::compress_store(pk.xi[2] + n, contact, B::load(out.xiz + m, contact));
    }
    B::compress_store_idx(pk.m + n, contact, B::iota_masked(static_cast<std::uint32_t>(m), valid));
    B::compress_store_idx(pk.i + n, contact, ii);
    B::compress_store_idx(pk.j + n, contact, jj);
    return B::popcount(contact);
  };

  // Pass 2 over the packed contacts [q, q + W) (fewer at the end): force and
  // torques (Simulation::force_kernel) into pk.res, the new history into pk.xi.
  const auto force = [&](std::size_t q, std::size_t n) {
    const int lanes = n - q < W ? static_cast<int>(n - q) : W;
    const M contact = B::first_n(lanes);
    const V dx = B::load(pk.col[cDX] + q, contact), dy = B::load(pk.col[cDY] + q, contact);
    const V dz = B::load(pk.col[cDZ] + q, contact), dist2 = B::load(pk.col[cD2] + q, contact);
    const V ry = B::load(pk.col[cRY] + q, contact), image = B::load(pk.col[cIMG] + q, contact);
    const V ri = B::load(pk.col[cRI] + q, contact), rj = B::load(pk.col[cRJ] + q, contact);
    const I ii = B::load_idx(pk.i + q, contact);
    const I jj = B::load_idx(pk.j + q, contact);
    const V sum_r = ri + rj;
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
      const V s = B::load(pk.col[cS] + q, contact), t = B::load(pk.col[cT] + q, contact);
      const Vec<B> ui{B::load(pk.col[cUIX] + q, contact), B::load(pk.col[cUIY] + q, contact),
                      B::load(pk.col[cUIZ] + q, contact)};
      const Vec<B> uj{B::load(pk.col[cUJX] + q, contact), B::load(pk.col[cUJY] + q, contact),
                      B::load(pk.col[cUJZ] + q, contact)};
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
    // The pair's dashpot (Simulation::force_kernel): its reduced mass, or the
    // one b (the instantiations without PairDamping are the code they were
    // before it existed: nothing of it is compiled into them).
    V b_pair = b;
    [[maybe_unused]] V gt_pair = gt;
    if constexpr (PairDamping) {
      constexpr int slot = static_cast<int>(mass_slot(Torques));
      b_pair = contact::PairDampingParams::damping<B>(
          vi[slot], vj[slot], k, B::set1(in.neg_two_ln_e), B::set1(in.damping_root));
      gt_pair = B::set1(in.tangential_damping_ratio) * b_pair;
    }
    const V fmag = contact::NormalContactEvaluator::force<V>(delta, vn, k, b_pair);
    Vec<B> f{fmag * nrm.x, fmag * nrm.y, fmag * nrm.z};
    if constexpr (Friction) {
      // The tangential law (Simulation::force_kernel) with the pair's history.
      V xi[3] = {B::load(pk.xi[0] + q, contact), B::load(pk.xi[1] + q, contact),
                 B::load(pk.xi[2] + q, contact)};
      const V n3[3] = {nrm.x, nrm.y, nrm.z};
      const V vt[3] = {vrel.x - vn * nrm.x, vrel.y - vn * nrm.y, vrel.z - vn * nrm.z};
      V ft[3];
      contact::TangentialContactEvaluator::force<B>(xi, n3, vt, fmag, neg_kt, inv_neg_kt, gt_pair,
                                                    mu, step, ft);
      for (int c = 0; c < 3; ++c) B::store(pk.xi[c] + q, xi[c], contact);
      f = {f.x + ft[0], f.y + ft[1], f.z + ft[2]};
    }
    B::store(pk.res[rFX] + q, f.x, contact);
    B::store(pk.res[rFY] + q, f.y, contact);
    B::store(pk.res[rFZ] + q, f.z, contact);
    B::store(pk.res[rRYFY] + q, ry * f.y, contact);
    if constexpr (Torques) {
      const Vec<B> ti = cross<B>(arm_i, f);
      const Vec<B> tj = cross<B>(arm_j, f);
      B::store(pk.res[rTIX] + q, ti.x, contact);
      B::store(pk.res[rTIY] + q, ti.y, contact);
      B::store(pk.res[rTIZ] + q, ti.z, contact);
      B::store(pk.res[rTJX] + q, tj.x, contact);
      B::store(pk.res[rTJY] + q, tj.y, contact);
      B::store(pk.res[rTJZ] + q, tj.z, contact);
    }
  };

  // Pass 3: the packed contacts [0, n) in list order: their per-pair outputs
  // at their list positions, and the scatter (Simulation::force_kernel:
  // f_i += F, f_j -= F, torque_i += arm_i x F, torque_j -= arm_j x F).
  const auto scatter = [&](std::size_t n) {
    for (std::size_t q = 0; q < n; ++q) {
      const std::size_t m = pk.m[q];
      const std::size_t i = 3 * static_cast<std::size_t>(pk.i[q]);
      const std::size_t j = 3 * static_cast<std::size_t>(pk.j[q]);
      double lane[9];
      for (int c = 0; c < 9; ++c) lane[c] = pk.res[c][q];
      out.ryfy[m] = pk.res[rRYFY][q];
      if constexpr (Friction) {
        out.xix[m] = pk.xi[0][q];
        out.xiy[m] = pk.xi[1][q];
        out.xiz[m] = pk.xi[2][q];
      }
      const unsigned share = out.defer != nullptr ? out.defer[m] : 0u;
      if (share != 0) {  // read by the gather (kernel::PairTeam::gather_shared)
        out.fx[m] = lane[rFX];
        out.fy[m] = lane[rFY];
        out.fz[m] = lane[rFZ];
        if constexpr (Torques) {
          out.tix[m] = lane[rTIX];
          out.tiy[m] = lane[rTIY];
          out.tiz[m] = lane[rTIZ];
          out.tjx[m] = lane[rTJX];
          out.tjy[m] = lane[rTJY];
          out.tjz[m] = lane[rTJZ];
        }
      }
      if ((share & 1u) == 0) {
        if (i != row) {
          flush();
          row = i;
          for (int c = 0; c < 3; ++c) acc[c] = out.f[i + c];
          if constexpr (Torques) {
            for (int c = 0; c < 3; ++c) acc[3 + c] = out.torque[i + c];
          }
        }
        for (int c = 0; c < 3; ++c) acc[c] += lane[c];
        if constexpr (Torques) {
          for (int c = 0; c < 3; ++c) acc[3 + c] += lane[3 + c];
        }
      }
      if ((share & 2u) == 0) {
        for (int c = 0; c < 3; ++c) out.f[j + c] -= lane[c];
        if constexpr (Torques) {
          for (int c = 0; c < 3; ++c) out.torque[j + c] -= lane[6 + c];
        }
      }
    }
  };

  for (std::size_t b0 = m0; b0 < m1; b0 += kBatch) {
    const std::size_t b1 = m1 - b0 < kBatch ? m1 : b0 + kBatch;
    std::size_t n = 0;
    for (std::size_t m = b0; m < b1; m += W) n += sift(m, n);
    contacts += n;
    for (std::size_t q = 0; q < n; q += W) force(q, n);
    scatter(n);
  }
  flush();
  if (B::any(bad)) *bad_overlap = true;
  return contacts;
}

// The instantiation of pair_chunk on backend B for a scene: rods or spheres,
// friction, pair damping (kernel::chunk_function and each backend's file).
template <class B>
ChunkFunction chunk_for(bool rod, bool friction, bool pair_damping) noexcept {
  if (pair_damping) {
    if (friction) return rod ? pair_chunk<B, true, true, true> : pair_chunk<B, false, true, true>;
    return rod ? pair_chunk<B, true, false, true> : pair_chunk<B, false, false, true>;
  }
  if (friction) return rod ? pair_chunk<B, true, true> : pair_chunk<B, false, true>;
  return rod ? pair_chunk<B, true> : pair_chunk<B, false>;
}

}  // namespace rodflow::kernel::pipeline
