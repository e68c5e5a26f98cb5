#!/usr/bin/python3
"""Helper of scripts/compare_lammps.sh: rodflow <-> LAMMPS on the same system.

Subcommands (all file names are explicit; nothing is hidden in globals):
  plan JSON STRAIN                  from the start run's JSON: gamma_dot, dt, b, the
                                    sample interval, the segment's steps, the exact
                                    start strain and the LAMMPS start timestep
  shear-strain JSON                 only the exact double strain rodflow holds at the
                                    end of that run (its --strain-equilibrate for
                                    the continuation)
  datafile H5 DATA [--lead X]       rodflow's final state -> LAMMPS data file
  input ...                         LAMMPS input of the measured segment
  collision-input DIR ...           LAMMPS inputs of the two-particle checks
  collision-check DIR ...           reads them back: mass, e, spin (exit 1 on failure)
  report ...                        the comparison table (markdown) and notes

Units everywhere: mean diameter 1, density 1, stiffness k = 1 (docs/physics.md#units);
LAMMPS runs in `units lj` with these numbers, so its pressure is in k/d.
"""
import argparse
import json
import math
import re
import sys

import numpy as np


# ---------------------------------------------------------------------------
# Block averaging, the same algorithm as engine/observe/block_average.cpp
# (Flyvbjerg & Petersen 1989; block size by Lee et al. 2011: the smallest
# B with B^3 > 2 n (s_B / s_1)^4), so that both codes' errors mean the same.
def _naive_error(v, mean):
    n = len(v)
    if n < 2:
        return 0.0
    return math.sqrt(float(np.sum((v - mean) ** 2)) / (n * (n - 1)))


def _blocks(series, size):
    x = np.asarray(series, dtype=float)
    m = len(x) // size
    return x[:m * size].reshape(m, size).mean(axis=1)


def block_average(series):
    x = np.asarray(series, dtype=float)
    n = len(x)
    if n == 0:
        return {"mean": float("nan"), "error": float("nan"), "converged": False, "block": 0}
    mean = float(np.sum(x) / n)
    s1 = _naive_error(x, mean)
    if n < 4 or s1 == 0.0:
        return {"mean": mean, "error": s1, "converged": n >= 4, "block": 1}
    level, block, last = x, 1, s1
    while len(level) >= 4:
        sb = _naive_error(level, mean)
        last = sb
        ratio = sb / s1
        if block ** 3 > 2.0 * n * ratio ** 4:
            return {"mean": mean, "error": sb, "converged": True, "block": block}
        m = len(level) // 2
        level = 0.5 * (level[0:2 * m:2] + level[1:2 * m:2])
        block *= 2
    return {"mean": mean, "error": last, "converged": False, "block": block}


# ---------------------------------------------------------------------------
def shear_strain(args):
    """rodflow's strain after the run: strain_ += gamma_dot * dt once per shear
    step, in double precision (no FMA, no fast-math), from 0 at the start of
    the shear phase. Python floats do the same additions bit for bit."""
    print(repr(_strain_after(json.load(open(args.json)))))


def _strain_after(j):
    inc = j["gamma_dot"] * j["dt"]
    s = 0.0
    for _ in range(j["steps"] - j["preparation_steps"]):
        s += inc
    return s


def plan(args):
    """From the start run's JSON: gamma_dot, dt, b (exact doubles), rodflow's
    sample interval llround(sample_strain / (gamma_dot dt)) in steps, the
    segment's steps, the exact strain of the start state and the LAMMPS
    timestep to give the start state (see lammps_input)."""
    j = json.load(open(args.json))
    inc = j["gamma_dot"] * j["dt"]
    sample = max(1, int(math.floor(0.01 / inc + 0.5)))
    steps = math.ceil(args.strain / inc)
    print(repr(j["gamma_dot"]), repr(j["dt"]), repr(j["b"]), sample, steps, repr(_strain_after(j)),
          j["steps"] - 1)


def read_final(h5name):
    import h5py
    with h5py.File(h5name, "r") as f:
        x = np.array(f["final/positions"])
        v = np.array(f["final/velocities"])
        r = np.array(f["final/radius"])
        box = np.array(f["final/box"])
    return x, v, r, box


def read_omega(h5name):
    """final/angular_velocities if rodflow's output has it (it does not, as
    of this script), else None."""
    import h5py
    with h5py.File(h5name, "r") as f:
        return np.array(f["final/angular_velocities"]) if "final/angular_velocities" in f else None


def datafile(args):
    """Writes rodflow's final configuration as a LAMMPS data file
    (atom_style sphere: id type diameter density x y z; Velocities: id vx vy
    vz wx wy wz). Same frame: y in [0, L_y), lab-frame velocities as rodflow
    has them (mean flow gamma_dot (y - L_y/2)). rodflow's image above (y +
    L_y) is shifted by +offset in x; a triclinic box's image is shifted by
    xy, so xy = offset folded into [-L_x/2, L_x/2). omega: rodflow's
    final/angular_velocities where output.h5 has it, else 0 (frictionless
    spheres carry no spin; frictional ones do, but output.h5 stores none:
    see read_omega and the report's note on the transient)."""
    x, v, r, box = read_final(args.h5)
    lx, ly, lz, off = (float(b) for b in box)
    # fix deform sets the box of step n at the end of step n, so the forces
    # (and the periodic wrapping) of step n+1 use the tilt of step n, while
    # rodflow advances its offset before the forces. A tilt one step ahead
    # (args.lead = gamma_dot L_y dt) gives both codes the same image offset
    # at every force evaluation.
    lead = args.lead if args.lead is not None else 0.0
    xy = math.fmod(off + lead, lx)
    xy = xy if xy < 0.5 * lx else xy - lx
    n = len(r)
    # Angular velocities: rodflow's output.h5 stores none (final/ holds
    # positions, velocities, axes, radius, half_length, box), so a frictional
    # start gives LAMMPS omega = 0 as well as zero contact history; the
    # report drops a transient (--strain-transient) for that.
    omega = read_omega(args.h5)
    # Wrap x into the slanted cell at each height (a shift by L_x only: no
    # velocity change, the Lees-Edwards jump belongs to y crossings).
    xs = x[:, 0] - lx * np.floor((x[:, 0] - xy * x[:, 1] / ly) / lx)
    with open(args.data, "w") as out:
        out.write("rodflow final state -> LAMMPS (scripts/compare_lammps.py)\n\n")
        out.write(f"{n} atoms\n1 atom types\n\n")
        out.write(f"0 {lx!r} xlo xhi\n0 {ly!r} ylo yhi\n0 {lz!r} zlo zhi\n")
        out.write(f"{xy!r} 0 0 xy xz yz\n\nAtoms # sphere\n\n")
        for i in range(n):
            out.write(f"{i + 1} 1 {2.0 * r[i]!r} 1 {xs[i]!r} {x[i, 1]!r} {x[i, 2]!r}\n")
        out.write("\nVelocities\n\n")
        for i in range(n):
            w = omega[i] if omega is not None else (0, 0, 0)
            out.write(f"{i + 1} {v[i, 0]!r} {v[i, 1]!r} {v[i, 2]!r} {w[0]!r} {w[1]!r} {w[2]!r}\n")
    mass = float(np.sum(4.0 / 3.0 * math.pi * r ** 3))
    json.dump({"n": n, "lx": lx, "ly": ly, "lz": lz, "xy": xy, "offset": off, "lead": lead,
               "mass": mass, "omega_from_rodflow": omega is not None,
               "phi": mass / (lx * ly * lz)}, open(args.data + ".json", "w"))


CONTACT_LAW = ("pair_style granular\n"
               "pair_coeff * * hooke {k!r} {b!r} tangential linear_nohistory 0.0 0.0 "
               "damping velocity\n")


# LAMMPS's older, faster frictionless Hooke style for the speed row: its
# normal damping is m_eff gamma_n v_n, proportional to each pair's reduced
# mass, so gamma_n = b / m_eff of two mean spheres (pi/12) gives the mean
# pair rodflow's b exactly and the others a b scaled by their reduced mass
# (radius spread 10 %: about +-30 %). Same system to that approximation;
# its observables are printed, its speed is what the row compares.
CONTACT_LAW_HOOKE = ("pair_style gran/hooke {k!r} 0.0 {gamma_n!r} 0.0 0.0 0\n"
                     "pair_coeff * *\n")


# With friction (--friction MU > 0): rodflow's law is that of pair granular
# with linear_history (docs/physics.md#friction): k_t = tangential_stiffness
# k (a stiffness, force/distance, in LAMMPS), gamma_t = x_gt b (LAMMPS:
# x_gamma_t times the normal damping prefactor, b for `damping velocity`),
# Coulomb cap mu. Rolling and twisting: none (the default).
CONTACT_LAW_FRICTION = ("pair_style granular\n"
                        "pair_coeff * * hooke {k!r} {b!r} tangential linear_history {kt!r} {xgt!r} "
                        "{mu!r} damping velocity\n")

# The older gran/hooke/history for the frictional speed row: Kn Kt gamma_n
# gamma_t xmu dampflag, both dampings per pair mass (m_eff gamma v), so
# gamma_n = b / m_eff(mean pair) and gamma_t = x_gt gamma_n as for gran/hooke;
# its lever arm is R (not R - delta/2), its history is projected, not turned.
CONTACT_LAW_HOOKE_HISTORY = ("pair_style gran/hooke/history {k!r} {kt!r} {gamma_n!r} {gamma_t!r} "
                             "{mu!r} 1\n"
                             "pair_coeff * *\n")


def contact_law(args):
    style = getattr(args, "style", "granular")
    mu = getattr(args, "friction", 0.0) or 0.0
    kt = getattr(args, "tangential_stiffness", 2.0 / 7.0) * args.k
    xgt = getattr(args, "tangential_damping", 0.5)
    gamma_n = args.b / (math.pi / 12.0)
    if style == "gran/hooke":
        return CONTACT_LAW_HOOKE.format(k=args.k, gamma_n=gamma_n)
    if style == "gran/hooke/history":
        return CONTACT_LAW_HOOKE_HISTORY.format(k=args.k, kt=kt, gamma_n=gamma_n,
                                                gamma_t=xgt * gamma_n, mu=mu)
    if mu > 0.0:
        return CONTACT_LAW_FRICTION.format(k=args.k, b=args.b, kt=kt, xgt=xgt, mu=mu)
    return CONTACT_LAW.format(k=args.k, b=args.b)


def lammps_input(args):
    """The measured segment. Measured every `sample` steps, like rodflow:
    the virial part of the pressure tensor (compute pressure NULL virial,
    W/V with W = sum over pairs r_ij (x) F_ij), the kinetic sums
    sum m v' (x) v' and sum m v' with v' = v - gamma_dot (y - L_y/2) x (the
    mean flow that rodflow subtracts), and the contact count."""
    g = args.gamma_dot
    yc = 0.5 * args.ly  # ylo = 0
    text = f"""# compare_lammps: measured segment, written by scripts/compare_lammps.py
units lj
atom_style sphere
dimension 3
boundary p p p
comm_modify vel yes
read_data {args.data}
{contact_law(args)}
neighbor {args.skin!r} bin
neigh_modify delay 0 every 1 check yes
timestep {args.dt!r}
fix integrate all nve/sphere
fix shear all deform 1 xy erate {g!r} remap v
compute wvir all pressure NULL virial
compute cont all contact/atom
compute zsum all reduce sum c_cont
variable vpx atom vx-{g!r}*(y-{yc!r})
variable kxx atom mass*v_vpx*v_vpx
variable kyy atom mass*vy*vy
variable kzz atom mass*vz*vz
variable kxy atom mass*v_vpx*vy
variable kxz atom mass*v_vpx*vz
variable kyz atom mass*vy*vz
variable mx atom mass*v_vpx
variable my atom mass*vy
variable mz atom mass*vz
compute ksum all reduce sum v_kxx v_kyy v_kzz v_kxy v_kxz v_kyz v_mx v_my v_mz
variable vol equal vol
fix series all ave/time {args.sample} 1 {args.sample} c_wvir[1] c_wvir[2] c_wvir[3] c_wvir[4] c_wvir[5] c_wvir[6] c_ksum[1] c_ksum[2] c_ksum[3] c_ksum[4] c_ksum[5] c_ksum[6] c_ksum[7] c_ksum[8] c_ksum[9] c_zsum v_vol file {args.series} format " %.17g"
# LAMMPS timestep T <-> rodflow's state after its global step T + 1: then
# fix ave/time samples (multiples of {args.sample}) fall on the states rodflow
# samples (during global steps that are multiples of its sample interval).
reset_timestep {args.first_step}
# Thermo rarely, in full and not normalised: its first row is the start
# state, checked against rodflow's configuration.
thermo_style custom step c_wvir[1] c_wvir[2] c_wvir[3] c_wvir[4] c_wvir[5] c_wvir[6] c_ksum[1] c_ksum[2] c_ksum[3] c_ksum[4] c_ksum[5] c_ksum[6] c_ksum[7] c_ksum[8] c_ksum[9] c_zsum v_vol
thermo_modify format float %.17g norm no
thermo {args.thermo}
run {args.steps}
"""
    open(args.input, "w").write(text)


# ---------------------------------------------------------------------------
# Two-particle checks of the contact law in the installed LAMMPS: two mean
# spheres (d = 1, mass pi/6) with dt = t_c/100. Head-on: restitution e.
# Oblique (impact parameter 0.5 d): any tangential force would exert a torque
# R n x F_t on a sphere, so a frictionless contact leaves the spins exactly 0.
def collision_input(args):
    for name, impact in (("headon", 0.0), ("oblique", 0.5)):
        v0 = 0.01
        text = f"""units lj
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -5 5 -5 5 -5 5
create_box 1 box
create_atoms 1 single -0.6 {-0.5 * impact!r} 0
create_atoms 1 single 0.6 {0.5 * impact!r} 0
set type 1 diameter 1.0
set type 1 density 1.0
velocity all set 0 0 0
set atom 1 vx {v0!r}
set atom 2 vx {-v0!r}
{CONTACT_LAW.format(k=args.k, b=args.b)}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep {args.dt!r}
fix integrate all nve/sphere
variable m1 equal mass[1]
variable dvx equal vx[1]-vx[2]
variable dvy equal vy[1]-vy[2]
compute om all property/atom omegax omegay omegaz
variable wabs atom abs(c_om[1])+abs(c_om[2])+abs(c_om[3])
compute wmax all reduce max v_wabs
thermo_style custom step v_m1 v_dvx v_dvy c_wmax
thermo_modify format float %.12g
thermo {int(round(40.0 / args.dt))}
run {2 * int(round(40.0 / args.dt))}
"""
        open(f"{args.dir}/{name}.in", "w").write(text)
        if name == "oblique" and (getattr(args, "friction", 0.0) or 0.0) > 0.0:
            law = CONTACT_LAW.format(k=args.k, b=args.b)
            assert law in text
            open(f"{args.dir}/friction.in", "w").write(text.replace(law, contact_law(args)))


def _thermo_last(log):
    rows = []
    lines = open(log).read().splitlines()
    for k, line in enumerate(lines):
        if line.split()[:1] == ["Step"]:
            cols = line.split()
            for row in lines[k + 1:]:
                if row.startswith("Loop time"):
                    break
                rows.append(dict(zip(cols, map(float, row.split()))))
    return rows


def collision_check(args):
    ln_e = math.log(args.e)
    m_eff = math.pi / 12.0
    ok = True
    h = _thermo_last(f"{args.dir}/headon.log")
    mass = h[0]["v_m1"]
    e = -h[-1]["v_dvx"] / h[0]["v_dvx"]
    o = _thermo_last(f"{args.dir}/oblique.log")
    spin = max(r["c_wmax"] for r in o)
    ok &= abs(mass - math.pi / 6.0) < 1e-12
    ok &= abs(e - args.e) < 0.01
    ok &= spin == 0.0
    fric = ""
    try:
        fo = _thermo_last(f"{args.dir}/friction.log")
    except FileNotFoundError:
        fo = None
    if fo is not None:
        # The frictional law in the installed binary: the same oblique
        # collision must now spin the spheres (a torque exists).
        fspin = max(r["c_wmax"] for r in fo)
        ok &= fspin > 0.0
        fric = f"; with the frictional law (linear_history) the same collision spins them, {fspin:.3g}"
    print(f"contact-law check (LAMMPS, two mean spheres, dt = t_c/100): mass {mass:.12g} "
          f"(pi/6 = {math.pi / 6:.12g}), head-on restitution e = {e:.4f} (target {args.e}, "
          f"b = {args.b:.5f} = -2 ln e sqrt(k m_eff)/sqrt(pi^2+ln^2 e) = "
          f"{-2 * ln_e * math.sqrt(m_eff) / math.sqrt(math.pi ** 2 + ln_e ** 2):.5f}), "
          f"largest spin in an oblique collision {spin:.3g} (frictionless: 0){fric}: "
          f"{'OK' if ok else 'FAILED'}")
    if not ok:
        sys.exit(1)


# ---------------------------------------------------------------------------
def lammps_log(log):
    text = open(log).read()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                       text)
    loops = [m for m in loops if int(m[2]) > 0]
    if not loops:
        sys.exit(f"compare_lammps: no 'Loop time' line of a run in {log}")
    m = loops[-1]
    out = {"loop_s": float(m[0]), "procs": int(m[1]), "steps": int(m[2]), "atoms": int(m[3])}
    tail = text[text.rindex("Loop time of"):]
    nb = re.search(r"Neighbor list builds = (\d+)", tail)
    dg = re.search(r"Dangerous builds = (\d+)", tail)
    out["neighbor_builds"] = int(nb.group(1)) if nb else -1
    out["dangerous_builds"] = int(dg.group(1)) if dg else -1
    # The start state (run 0): one thermo row with the series' columns.
    rows = _thermo_rows(text)
    out["start_row"] = rows[0] if rows else None
    return out


def _thermo_rows(text):
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if line.split()[:2] == ["Step", "c_wvir[1]"]:
            return [[float(x) for x in lines[k + 1].split()]]
    return []


def start_state_stress(h5name, k, b, gamma_dot, lead=0.0, gamma_t=0.0, mu=0.0):
    """sigma (xx yy zz xy xz yz) and Z of rodflow's final configuration,
    computed here from the definitions of docs/physics.md#stress-tensor with rodflow's Lees-Edwards
    minimum image, independently of both codes: LAMMPS's sample at step 0
    (the start state, before any step) must reproduce it to rounding. `lead`
    is added to the offset, as in the data file. With friction (gamma_t, mu)
    it is LAMMPS's own start: zero contact history and zero spin, so the
    tangential force of its first evaluation (setup: the history is not
    advanced) is the dashpot alone, -gamma_t v_t, or 0 where that exceeds
    mu |F_n| (a zero history above the cap gives F_t = 0 in LAMMPS)."""
    x, v, r, box = read_final(h5name)
    lx, ly, lz, off = (float(c) for c in box)
    off += lead
    n = len(r)
    w = np.zeros((3, 3))
    contacts = 0
    for i in range(n - 1):
        d = x[i] - x[i + 1:]
        img = np.where(d[:, 1] > 0.5 * ly, 1, np.where(d[:, 1] < -0.5 * ly, -1, 0))
        d[:, 1] -= img * ly
        d[:, 0] -= img * off
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
        d[:, 2] -= lz * np.round(d[:, 2] / lz)
        dist = np.sqrt(np.sum(d * d, axis=1))
        sel = dist < r[i] + r[i + 1:]
        if not np.any(sel):
            continue
        dd, ds, im = d[sel], dist[sel], img[sel]
        nrm = dd / ds[:, None]
        vrel = v[i] - v[i + 1:][sel]
        vrel[:, 0] -= im * gamma_dot * ly
        vn = np.sum(vrel * nrm, axis=1)
        fn = k * (r[i] + r[i + 1:][sel] - ds) - b * vn
        f = fn[:, None] * nrm
        if gamma_t > 0.0:
            vt = vrel - vn[:, None] * nrm
            ft = -gamma_t * vt
            fs = np.sqrt(np.sum(ft * ft, axis=1))
            cap = mu * np.abs(fn)
            # LAMMPS (pair_granular.cpp, linear_history): above the cap it
            # rescales the history; with a zero history it sets F_t = 0
            f = f + ft * (fs <= cap)[:, None]
        w += dd.T @ f
        contacts += int(np.sum(sel))
    m = 4.0 / 3.0 * math.pi * r ** 3
    vp = v.copy()
    vp[:, 0] -= gamma_dot * (x[:, 1] - 0.5 * ly)
    vp -= np.sum(m[:, None] * vp, axis=0) / np.sum(m)
    kin = (m[:, None] * vp).T @ vp
    sig = -(w + kin) / (lx * ly * lz)
    return np.array([sig[0, 0], sig[1, 1], sig[2, 2], sig[0, 1], sig[0, 2], sig[1, 2]]), 2.0 * contacts / n


def lammps_series(path, mass, n, first_step=None):
    """Per-sample stress tensor (tension positive, rodflow's convention),
    p = -trace/3, mu = sigma_xy / (-sigma_yy), Z."""
    d = np.loadtxt(path, comments="#", ndmin=2)
    if first_step is not None:
        d = d[d[:, 0] > first_step]  # the start state itself is not part of the segment
    return stress_from_rows(d, mass, n)


def stress_from_rows(d, mass, n):
    """Rows: step, W/V (xx yy zz xy xz yz), sum m v'v' (same order), sum m v', contacts x 2, V."""
    w = d[:, 1:7]
    kin = d[:, 7:13]
    mom = d[:, 13:16]
    z = d[:, 16] / n  # sum of contact/atom = 2 x pairs in contact
    vol = d[:, 17]
    # (with friction the tensor is not symmetric: LAMMPS's virial xy is
    # sum del_x F_y, rodflow's sigma(0, 1) is sum l_x F_y: the same entry)
    # Centre-of-mass drift of v' removed, as rodflow does: K - P P^T / M.
    pp = np.stack([mom[:, 0] ** 2, mom[:, 1] ** 2, mom[:, 2] ** 2, mom[:, 0] * mom[:, 1],
                   mom[:, 0] * mom[:, 2], mom[:, 1] * mom[:, 2]], axis=1) / mass
    sig = -(w + (kin - pp) / vol[:, None])  # xx yy zz xy xz yz
    return {"step": d[:, 0], "sigma": sig, "mu": sig[:, 3] / (-sig[:, 1]), "p": -(sig[:, 0] + sig[:, 1] + sig[:, 2]) / 3.0,
            "z": z, "sxy": sig[:, 3], "syy": sig[:, 1],
            # rodflow's volume-control definitions: p_y = -sigma_yy per sample
            "n1": (sig[:, 0] - sig[:, 1]) / (-sig[:, 1]), "n2": (sig[:, 1] - sig[:, 2]) / (-sig[:, 1]),
            "phi": mass / vol}


def report(args):
    import h5py
    r1 = json.load(open(args.rodflow_prep_json))
    r2 = json.load(open(args.rodflow_json))
    info = json.load(open(args.data_json))
    n = info["n"]
    first = r1["steps"] - 1  # LAMMPS timestep of the start state (see lammps_input)
    lg = lammps_log(args.lammps_log)
    ls = lammps_series(args.lammps_series, info["mass"], n, first_step=first)
    with h5py.File(args.rodflow_h5, "r") as f:
        rs = {k: np.array(f["series/" + k])
              for k in ("mu", "p", "z", "strain", "sxy", "syy", "n1", "n2", "phi")}
    inc = args.gamma_dot * args.dt
    start_strain = _strain_after(r1)
    # With friction LAMMPS starts with zero contact history and zero spin
    # (rodflow's start state has both): the first --strain-transient of the
    # segment is dropped from both series, the same samples on both sides.
    first_r = {k: v[0] for k, v in rs.items() if len(v)}
    first_l = {k: v[0] for k, v in ls.items() if len(v)}
    tr = args.strain_transient
    if tr > 0.0:
        keep = rs["strain"] > start_strain + tr
        rs = {k: v[keep] for k, v in rs.items()}
        keep = (ls["step"] - first) * inc > tr
        ls = {k: (v[keep] if np.ndim(v) and len(v) == len(keep) else v) for k, v in ls.items()}

    # Speeds. LAMMPS: loop time of the measured run. rodflow: the shear phase
    # of the continuation run (JSON), and the measured segment alone, i.e.
    # the continuation minus the run that produced the start state (the two
    # are the same trajectory up to that state).
    lam_speed = lg["steps"] * lg["atoms"] / lg["loop_s"]
    rod_speed = r2["shear_particle_steps_per_second"]
    seg_steps = r2["steps"] - r1["steps"]
    seg_wall = r2["shear_wall_seconds"] - r1["shear_wall_seconds"]
    seg_speed = seg_steps * n / seg_wall if seg_wall > 0 else float("nan")
    seg_builds = r2["neighbor_builds"] - r1["neighbor_builds"]

    rows = []
    for key, label in (("mu", "mu = sigma_xy/(-sigma_yy)"), ("p", "p = -tr(sigma)/3"),
                       ("n1", "N1/(-sigma_yy)"), ("n2", "N2/(-sigma_yy)"),
                       ("z", "Z (contacts/particle)"), ("phi", "phi (fixed: volume control)")):
        a = block_average(rs[key])
        b = block_average(ls[key])
        comb = math.hypot(a["error"], b["error"])
        diff = abs(a["mean"] - b["mean"])
        scale = 1e-12 * max(abs(a["mean"]), abs(b["mean"]))
        if comb > scale:
            dev = diff / comb
        else:  # a constant (phi in volume control): equal to rounding or not
            dev = 0.0 if diff <= scale else float("inf")
        rows.append((key, label, a, b, dev, r2.get(key, float("nan")),
                     r2.get(key + "_err", float("nan"))))

    def fmt(e, key):
        if key == "p":
            s = f"{e['mean']:.4e} ± {e['error']:.1e}"
        elif key == "phi":
            s = f"{e['mean']:.6f} ± {e['error']:.1e}"
        else:
            s = f"{e['mean']:.4f} ± {e['error']:.4f}"
        return s + ("" if e["converged"] else " (nc)")

    strain_l = lg["steps"] * inc
    fr = ""
    if args.friction > 0.0:
        fr = (f", friction mu_p = {args.friction:g}, k_t = {args.tangential_stiffness:.6g} k, "
              f"gamma_t = {args.tangential_damping:g} b, transient strain {tr:g} dropped from both")
    print()
    print(f"rodflow vs LAMMPS: N = {n}, phi = {info['phi']:.4f}, gamma_dot = {args.gamma_dot:.6g}, "
          f"dt = {args.dt:.6g}, b = {args.b:.6g}, measured strain {strain_l:.3g} from the common "
          f"start at strain {start_strain:.4g} ({lg['steps']} steps; rodflow {seg_steps}), "
          f"one core each (the same CPU, pinned), one after the other{fr}")
    print()
    print("| quantity | rodflow | LAMMPS | abs(diff) / combined error | agree (< 2) |")
    print("|---|---|---|---|---|")
    print(f"| speed (particle-steps/s) | {rod_speed:.3e} | {lam_speed:.3e} | | |")
    print(f"| speed ratio rodflow/LAMMPS | {rod_speed / lam_speed:.2f} | | | |")
    hooke_speed = None
    if args.lammps_hooke_log:
        hg = lammps_log(args.lammps_hooke_log)
        hooke_speed = hg["steps"] * hg["atoms"] / hg["loop_s"]
        print(f"| speed, LAMMPS pair_style {args.lammps_hooke_style} | | {hooke_speed:.3e} | | |")
        print(f"| speed ratio rodflow / LAMMPS's faster style | "
              f"{rod_speed / max(lam_speed, hooke_speed):.2f} | | | |")
    for key, label, a, b, dev, _, _ in rows:
        print(f"| {label} | {fmt(a, key)} | {fmt(b, key)} | {dev:.2f} | "
              f"{'yes' if dev < 2.0 else 'NO'} |")
    print()
    print(f"- speeds: rodflow = shear_particle_steps_per_second of the continuation run (its whole "
          f"shear phase, {r2['steps'] - r2['preparation_steps']} steps); rodflow over the measured "
          f"segment alone ({seg_steps} steps, {seg_wall:.1f} s) {seg_speed:.3e}; LAMMPS = loop time "
          f"{lg['loop_s']:.1f} s for {lg['steps']} steps, {lg['procs']} proc")
    print(f"- neighbour lists: skin {args.skin} in both (rodflow --skin, LAMMPS `neighbor {args.skin} "
          f"bin`, `neigh_modify delay 0 every 1 check yes`); rebuilds in the segment: rodflow "
          f"{seg_builds}, LAMMPS {lg['neighbor_builds']} (dangerous {lg['dangerous_builds']})")

    # The common start: LAMMPS's stress at the start state (run 0) against
    # docs/physics.md's formulas applied to rodflow's final configuration.
    gt = args.tangential_damping * args.b if args.friction > 0.0 else 0.0
    sig0, z0 = start_state_stress(args.start_h5, 1.0, args.b, args.gamma_dot, info["lead"],
                                  gamma_t=gt, mu=args.friction)
    if lg["start_row"] is not None:
        l0 = stress_from_rows(np.array(lg["start_row"])[None, :], info["mass"], n)
        rel = float(np.max(np.abs(l0["sigma"][0] - sig0)) / np.max(np.abs(sig0)))
        what = ("docs/physics.md's formulas applied to rodflow's final configuration" if gt == 0.0 else
                "the normal law plus LAMMPS's own frictional start (history 0, spin 0: F_t = "
                "-gamma_t v_t, or 0 above mu |F_n|) applied to rodflow's final configuration")
        print(f"- start state: LAMMPS's stress tensor at step 0 matches {what} to {rel:.1e} (relative), "
              f"Z {l0['z'][0]:.4f} vs {z0:.4f} (box tilt = offset + {info['lead']:.3g}, one step "
              f"ahead, in both)")
    if args.friction > 0.0:
        print(f"- frictional start: rodflow's output.h5 holds no angular velocities, so LAMMPS starts "
              f"with omega = {'rodflow' if info.get('omega_from_rodflow') else '0'} and zero contact "
              f"history; rodflow continues with both. The first strain {tr:g} of the segment is "
              f"dropped from both series (samples kept: rodflow {len(rs['mu'])}, LAMMPS {len(ls['mu'])})")
    # The first samples after the start: the two trajectories leave the same
    # state; how far they still agree shows it (they decorrelate by chaos).
    if first_r and first_l:
        ds = first_r["strain"] - start_strain
        dl = (first_l["step"] - first) * inc
        print(f"- first samples after the start (strain +{ds:.4f} rodflow, +{dl:.4f} LAMMPS): "
              f"sigma_xy {first_r['sxy']:.9e} vs {first_l['sxy']:.9e}, sigma_yy {first_r['syy']:.9e} vs "
              f"{first_l['syy']:.9e}")
    print(f"- samples: rodflow {len(rs['mu'])}, LAMMPS {len(ls['mu'])} (every {args.sample} steps, "
          f"strain 0.01); rodflow's own JSON: " + ", ".join(
              f"{k} {v:.5g} ± {e:.2g}" for (k, _, _, _, _, v, e) in rows))
    print("- errors: block averaging (Flyvbjerg-Petersen, block size by Lee et al.), the same "
          "code path for both series; (nc) = not converged")
    # A cross-check of the error bars: the plain standard error of the means
    # of the longest blocks that still leave at least 8 of them.
    nb = min(len(rs["mu"]), len(ls["mu"]))
    big = 1
    while nb // (2 * big) >= 8:
        big *= 2
    parts = []
    for key, _, a, b, _, _, _ in rows:
        if key == "phi":
            continue
        ea = _naive_error(_blocks(rs[key], big), a["mean"])
        eb = _naive_error(_blocks(ls[key], big), b["mean"])
        parts.append(f"{key} {ea / abs(a['mean']):.1%} / {eb / abs(b['mean']):.1%} "
                     f"(|diff| = {abs(a['mean'] - b['mean']) / math.hypot(ea, eb):.2f} of those)")
    print(f"- error cross-check, relative standard error from {nb // big} blocks of strain "
          f"{big * 0.01:.2f} (rodflow / LAMMPS): " + "; ".join(parts))
    if args.json_out:
        json.dump({"n": n, "phi": info["phi"], "gamma_dot": args.gamma_dot, "dt": args.dt,
                   "strain": strain_l, "rodflow_speed": rod_speed, "rodflow_segment_speed": seg_speed,
                   "lammps_speed": lam_speed, "ratio": rod_speed / lam_speed,
                   "lammps_hooke_speed": hooke_speed, "lammps_hooke_style": args.lammps_hooke_style,
                   "friction": args.friction, "tangential_stiffness": args.tangential_stiffness,
                   "tangential_damping": args.tangential_damping, "strain_transient": tr,
                   "rodflow": {r[0]: r[2] for r in rows}, "lammps": {r[0]: r[3] for r in rows},
                   "deviation_sigma": {r[0]: r[4] for r in rows}}, open(args.json_out, "w"),
                  indent=1)


def _friction_args(s):
    s.add_argument("--friction", type=float, default=0.0, help="mu_p (0: frictionless)")
    s.add_argument("--tangential-stiffness", type=float, default=2.0 / 7.0, help="k_t / k")
    s.add_argument("--tangential-damping", type=float, default=0.5, help="x_gt = gamma_t / b")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("shear-strain")
    s.add_argument("json")
    s.set_defaults(fn=shear_strain)
    s = sub.add_parser("plan")
    s.add_argument("json")
    s.add_argument("strain", type=float)
    s.set_defaults(fn=plan)
    s = sub.add_parser("datafile")
    s.add_argument("h5")
    s.add_argument("data")
    s.add_argument("--lead", type=float, help="tilt ahead of rodflow's offset (gamma_dot L_y dt)")
    s.set_defaults(fn=datafile)
    s = sub.add_parser("input")
    for a in ("--data", "--series", "--input"):
        s.add_argument(a, required=True)
    for a in ("--k", "--b", "--dt", "--gamma-dot", "--skin", "--ly"):
        s.add_argument(a, type=float, required=True)
    for a in ("--steps", "--sample", "--thermo", "--first-step"):
        s.add_argument(a, type=int, required=True)
    s.add_argument("--style", choices=("granular", "gran/hooke", "gran/hooke/history"),
                   default="granular")
    _friction_args(s)
    s.set_defaults(fn=lammps_input)
    s = sub.add_parser("collision-input")
    s.add_argument("dir")
    for a in ("--k", "--b", "--dt"):
        s.add_argument(a, type=float, required=True)
    _friction_args(s)
    s.set_defaults(fn=collision_input)
    s = sub.add_parser("collision-check")
    s.add_argument("dir")
    for a in ("--b", "--e"):
        s.add_argument(a, type=float, required=True)
    s.set_defaults(fn=collision_check)
    s = sub.add_parser("report")
    for a in ("--rodflow-prep-json", "--rodflow-json", "--rodflow-h5", "--start-h5", "--data-json",
              "--lammps-log", "--lammps-series"):
        s.add_argument(a, required=True)
    for a in ("--gamma-dot", "--dt", "--b", "--skin"):
        s.add_argument(a, type=float, required=True)
    s.add_argument("--sample", type=int, required=True)
    s.add_argument("--lammps-hooke-log", help="log of the same segment with pair_style gran/hooke")
    s.add_argument("--lammps-hooke-style", default="gran/hooke",
                   help="its style (gran/hooke/history with friction)")
    s.add_argument("--strain-transient", type=float, default=0.0,
                   help="strain dropped at the start of the segment from both series")
    _friction_args(s)
    s.add_argument("--json-out")
    s.set_defaults(fn=report)
    args = ap.parse_args()
    args.fn(args)


if __name__ == "__main__":
    main()
