#!/usr/bin/env python3
"""Figures of a rodflow campaign, like the paper's (Nagy et al. 2017).

Reads the SQLite store (results, the results_by_point view and the curves
table written by `rodflow aggregate`) and, with --workdir, the per-task
HDF5 files for the orientation distributions. Writes PNG and SVG files:

  rheology_vs_I.*     mu, N1/p_y, N2/p_y, phi and Z against I per Q, with the fits
  quasistatic_vs_Q.*  mu_c, N1_c, N2_c, phi_c, Z_c against Q
  friction_vs_Q.*     the quasi-static sliding fraction and mobilisation against Q
                      per mu_p > 0 (campaigns with friction only)
  orientation.*       theta_av and S against Q (lowest I of each Q), and the
                      theta distributions when --workdir is given
  dissipation_maps.*  the dissipation maps of tasks run with --dissipation-map,
                      rendered on the particle surface (with --workdir)
  dissipation_rings.* the same maps ring by ring, from the middle of the band to the
                      pole, relative to the particle's mean: the seeds' mean with its
                      standard error and each seed (from the files, else --maps-data)

Usage: plot_campaign.py --db campaign.db --out DIR [--workdir WORK] [--maps-data FILE]
Needs Debian's python3-matplotlib and python3-numpy (python3-h5py for
--workdir). --maps-data (scripts/campaign_report.py's file of the maps'
rings and theta distributions) stands in for the HDF5 files that are not
here: the theta distributions are drawn from it, and the dissipation maps,
which need the files' meshes, are then not redrawn.
"""
import argparse
import json
import os
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from output_files import (MapsDataError, first_cap_ring, load_maps_data,  # noqa: E402
                          open_task_output, task_map)
import vocabulary  # noqa: E402

def labels(con):
    """Axis labels of the results quantities and of their quasi-static values,
    from the database's vocabulary."""
    per_point = {q["column"]: f"${q['symbol']}$" for q in vocabulary.result_quantities(con)}
    quasi_static = {q["column"]: f"${q['symbol']}$ ($I \\to 0$)"
                    for q in vocabulary.fitted(con)}
    return per_point, quasi_static


QUIET = False  # --quiet: no "wrote" lines (the report's figures go to a temporary folder)


def save(fig, out, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=110, bbox_inches="tight")
    plt.close(fig)
    if not QUIET:
        print(f"wrote {os.path.join(out, name)}.png/.svg")


def nice_ticks(lo, hi, most=5):
    """Ticks for a log axis spanning less than a decade: values 1, 2, 5 (or
    1..9 when few of those fall inside) times powers of ten in [lo, hi], thinned
    to at most `most`, so that their labels never overlap."""
    ticks = []
    for mantissas in ((1, 2, 5), (1, 2, 3, 4, 5, 6, 7, 8, 9)):
        ticks = [m * 10.0 ** e for e in range(int(np.floor(np.log10(lo))) - 1,
                                               int(np.ceil(np.log10(hi))) + 1)
                 for m in mantissas if lo <= m * 10.0 ** e <= hi]
        if len(ticks) >= 2:
            break
    while len(ticks) > most:
        ticks = ticks[::2]
    return ticks


def log_axis(ax, values):
    """A log x axis whose tick labels never overlap: over a decade or more,
    labels on at most 6 decades (minor ticks unlabelled); within less, a few
    plain 1-2-5 values."""
    from matplotlib import ticker
    values = [v for v in values if v and v > 0]
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())
    if not values:
        return
    lo, hi = min(values) / 1.25, max(values) * 1.25
    ax.set_xlim(lo, hi)
    if hi / lo >= 10:
        ax.xaxis.set_major_locator(ticker.LogLocator(base=10, numticks=6))
        ax.xaxis.set_major_formatter(ticker.LogFormatterSciNotation())
    else:
        ax.xaxis.set_major_locator(ticker.FixedLocator(nice_ticks(lo, hi)))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))


def points(con):
    value_cols = [c for q in vocabulary.result_quantities(con)
                  for c in (q["column"], q["column"] + "_err")]
    cols = ", ".join(value_cols)
    try:  # schema 8: one point per (Q, friction, I)
        rows = con.execute(f"select q, inertial, friction, {cols} from results_by_point "
                           "order by q, friction, inertial").fetchall()
    except sqlite3.OperationalError:  # an older file: frictionless
        rows = [r[:2] + (0.0,) + r[2:] for r in con.execute(
            f"select q, inertial, {cols} from results_by_point order by q, inertial")]
    return [dict(zip(["q", "i", "friction"] + value_cols, r)) for r in rows]


MARKERS = "osD^vP*X"


def series_label(q, friction, frictional):
    return f"Q = {q:g}" + (f", $\\mu_p$ = {friction:g}" if frictional else "")


def curves(con):
    """The fixed-alpha fits, with their form systematic and chi2/dof (schema 7;
    none for an older database's curves)."""
    keys = ["q", "quantity", "value", "error", "coef", "alpha", "i_min", "i_max", "chi2", "form",
            "friction"]
    for extra in ("reduced_chi2, form_systematic, friction", "reduced_chi2, form_systematic, 0",
                  "reduced_chi2, null, 0"):
        try:
            rows = con.execute(
                "select q, quantity, value, error, coefficient, alpha, i_min, i_max, "
                f"{extra} from curves where fit = 'fixed' order by q").fetchall()
            return [dict(zip(keys, r)) for r in rows]
        except sqlite3.OperationalError:
            continue
    return []


def plot_rheology(pts, fits, out, label):
    qs = sorted({p["q"] for p in pts})
    frictions = sorted({p["friction"] for p in pts})
    frictional = frictions != [0.0]
    fig, grid = plt.subplots(2, 3, figsize=(13, 7.5))
    axes = list(grid.flat)
    colors = plt.cm.viridis(np.linspace(0, 0.9, max(1, len(qs))))
    shown = [qty for qty in ["mu", "n1", "n2", "phi", "z"] if qty in label]
    for ax in axes[len(shown):]:
        ax.set_axis_off()
    # Colour: Q; marker: the friction coefficient mu_p.
    for ax, qty in zip(axes, shown):
        for (q, c), (k, mu_p) in [(qc, km) for qc in zip(qs, colors)
                                  for km in enumerate(frictions)]:
            sel = [p for p in pts
                   if p["q"] == q and p["friction"] == mu_p and p[qty] is not None]
            if not sel:
                continue
            ax.errorbar([p["i"] for p in sel], [p[qty] for p in sel],
                        yerr=[p[qty + "_err"] or 0 for p in sel], fmt=MARKERS[k % len(MARKERS)],
                        color=c, ms=4, capsize=2, label=series_label(q, mu_p, frictional))
            for f in fits:
                if f["q"] == q and f["friction"] == mu_p and f["quantity"] == qty:
                    x = np.logspace(np.log10(f["i_min"]), np.log10(f["i_max"]), 50)
                    ax.plot(x, f["value"] + f["coef"] * x ** f["alpha"], "-", color=c, lw=1)
        log_axis(ax, [p["i"] for p in pts])
        ax.set_xlabel(r"inertial number $I$")
        ax.set_ylabel(label[qty])
    axes[0].legend(fontsize=7)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.suptitle("steady-state rheology (lines: fits $y_c + y_1 I^\\alpha$)")
    save(fig, out, "rheology_vs_I")


def plot_quasistatic(fits, out, label):
    if not fits:
        print("no curves table (run `rodflow aggregate` first): skipping quasistatic_vs_Q")
        return
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    frictions = sorted({f["friction"] for f in fits})
    frictional = frictions != [0.0]
    for (qty, ax), mu_p in [(qa, m) for qa in [("mu", axes[0]), ("n1", axes[1]), ("n2", axes[1]),
                                               ("phi", axes[2]), ("z", axes[3])]
                            for m in frictions]:
        sel = [f for f in fits if f["quantity"] == qty and f["friction"] == mu_p]
        if not sel:
            continue
        qs = [f["q"] for f in sel]
        values = [f["value"] for f in sel]
        # Thin bars: the statistical error and the form systematic combined;
        # thick: the statistical error alone. Open markers: chi2/dof > 3.
        total = [np.hypot(f["error"], f["form"] or 0.0) for f in sel]
        name = label[qty] + (f", $\\mu_p$ = {mu_p:g}" if frictional else "")
        line = ax.errorbar(qs, values, yerr=total, fmt="-", lw=1, elinewidth=0.7, capsize=3,
                           label=name)
        color = line[0].get_color()
        ax.errorbar(qs, values, yerr=[f["error"] for f in sel], fmt="none", elinewidth=2.2,
                    capsize=0, color=color)
        good = [f for f in sel if not (f["chi2"] or 0) > 3]
        bad = [f for f in sel if (f["chi2"] or 0) > 3]
        ax.plot([f["q"] for f in good], [f["value"] for f in good], "o", ms=4, color=color)
        ax.plot([f["q"] for f in bad], [f["value"] for f in bad], "o", ms=5, mfc="white",
                color=color)
        ax.set_xlabel(r"aspect ratio $Q$")
    axes[0].set_ylabel(r"$\mu_c$")
    axes[1].set_ylabel(r"$N_{1,c}/p_y$, $N_{2,c}/p_y$")
    axes[1].legend(fontsize=7)
    if frictional:
        axes[0].legend(fontsize=7)
    axes[1].axhline(0, color="gray", lw=0.5)
    axes[2].set_ylabel(r"$\phi_c$")
    axes[3].set_ylabel(r"$Z_c$")
    fig.suptitle(r"quasi-static values ($I \to 0$ extrapolation); thick bars: statistical "
                 "error, thin: with the fit's form systematic; open: $\chi^2$/dof > 3",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    save(fig, out, "quasistatic_vs_Q")


def plot_friction(con, fits, out):
    """The measures of friction at I -> 0 (aggregate fits them for mu_p > 0 only: the
    vocabulary's friction quantities with a results column) against Q, per mu_p."""
    measures = [q for q in vocabulary.result_quantities(con) if q["applies"] == "friction"
                and any(f["quantity"] == q["column"] and f["friction"] > 0 for f in fits)]
    if not measures:
        return
    fig, axes = plt.subplots(1, len(measures), figsize=(4.5 * len(measures), 3.6), squeeze=False)
    frictions = sorted({f["friction"] for f in fits if f["friction"] > 0})
    for ax, m in zip(axes[0], measures):
        for k, mu_p in enumerate(frictions):
            sel = [f for f in fits if f["quantity"] == m["column"] and f["friction"] == mu_p]
            if not sel:
                continue
            # As quasistatic_vs_Q: thin bars with the form systematic, thick the
            # statistical error alone; open markers: chi2/dof > 3.
            qs = [f["q"] for f in sel]
            values = [f["value"] for f in sel]
            total = [np.hypot(f["error"], f["form"] or 0.0) for f in sel]
            line = ax.errorbar(qs, values, yerr=total, fmt="-", lw=1, elinewidth=0.7, capsize=3,
                               label=f"$\\mu_p$ = {mu_p:g}")
            color = line[0].get_color()
            ax.errorbar(qs, values, yerr=[f["error"] for f in sel], fmt="none", elinewidth=2.2,
                        capsize=0, color=color)
            good = [f for f in sel if not (f["chi2"] or 0) > 3]
            bad = [f for f in sel if (f["chi2"] or 0) > 3]
            marker = MARKERS[k % len(MARKERS)]
            ax.plot([f["q"] for f in good], [f["value"] for f in good], marker, ms=4,
                    color=color)
            ax.plot([f["q"] for f in bad], [f["value"] for f in bad], marker, ms=5, mfc="white",
                    color=color)
        ax.set_xlabel(r"aspect ratio $Q$")
        ax.set_ylabel(f"${m['symbol']}$ ($I \\to 0$)")
        ax.legend(fontsize=7)
    fig.suptitle("friction at $I \\to 0$ (fits $y_c + y_1 I^\\alpha$); open: $\\chi^2$/dof > 3",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    save(fig, out, "friction_vs_Q")


def theta_distribution(workdir, task_id, task_hash, h5py, committed):
    """(bins, pdf) of one task: from its output.h5 where that is here and holds one, else
    from the committed data; None when neither has it."""
    f = open_task_output(workdir, task_id, task_hash, h5py)
    if f is not None:
        with f:
            if "orientation/theta_pdf" in f:
                return f["orientation/theta_bins"][:], f["orientation/theta_pdf"][:]
    row = committed.get(task_hash)
    if row and "theta_pdf" in row:
        print(f"task {task_id}: theta distribution from the committed maps data",
              file=sys.stderr)
        return np.array(row["theta_bins"]), np.array(row["theta_pdf"])
    return None


def plot_orientation(con, pts, workdir, out, committed):
    rods = [p for p in pts if p["q"] > 1 and p["theta_av"] is not None]
    if not rods:
        print("no rods (Q > 1) in the campaign: skipping orientation")
        return
    lowest = {}
    for p in rods:
        if p["q"] not in lowest or p["i"] < lowest[p["q"]]["i"]:
            lowest[p["q"]] = p
    sel = [lowest[q] for q in sorted(lowest)]
    ncols = 3 if workdir or committed else 2
    fig, axes = plt.subplots(1, ncols, figsize=(4.5 * ncols, 3.6))
    axes[0].errorbar([p["q"] for p in sel], [p["theta_av"] for p in sel],
                     yerr=[p["theta_av_err"] for p in sel], fmt="o-", capsize=2)
    axes[0].set_xlabel(r"aspect ratio $Q$")
    axes[0].set_ylabel(r"$\theta_{av}$ (degrees)")
    axes[1].errorbar([p["q"] for p in sel], [p["s"] for p in sel],
                     yerr=[p["s_err"] for p in sel], fmt="o-", capsize=2)
    axes[1].set_xlabel(r"aspect ratio $Q$")
    axes[1].set_ylabel(r"nematic order $S$")
    if ncols == 3:
        h5py = None
        if workdir:
            try:
                import h5py
            except ImportError:
                print("python3-h5py missing: theta distributions from --maps-data only",
                      file=sys.stderr)
        if h5py or committed:
            for p in sel:
                # The lowest I of this Q whose file holds a distribution: a run
                # that stopped right after its histograms were restarted (before
                # 31fcff4) wrote an empty one; then the next I up is shown.
                inertial = vocabulary.tasks_inertial(con)
                rows = con.execute(
                    f"select id, params_hash, {inertial} from tasks where state = 'done' "
                    f"and abs(q - ?) < 1e-9 and {inertial} >= ? * (1 - 1e-12) "
                    f"order by {inertial}, id", (p["q"], p["i"])).fetchall()
                for task_id, task_hash, inertial in rows:
                    theta = theta_distribution(workdir, task_id, task_hash, h5py, committed)
                    if theta is None:
                        continue
                    bins, pdf = theta
                    if not pdf.sum() > 0:
                        print(f"task {task_id} (Q = {p['q']:g}, I = {inertial:.3g}): empty theta "
                              "distribution, skipped", file=sys.stderr)
                        continue
                    label = f"Q = {p['q']:g}"
                    if abs(inertial - p["i"]) > 1e-12 * p["i"]:
                        label += f" (I = {inertial:.3g})"
                    axes[2].plot(bins, pdf, label=label)
                    break
            axes[2].set_xlabel(r"$\theta$ (degrees)")
            axes[2].set_ylabel(r"$P(\theta)$ (1/degree)")
            axes[2].legend(fontsize=7)
    fig.suptitle("orientation at the lowest I of each Q")
    fig.tight_layout()
    save(fig, out, "orientation")


def plot_dissipation(con, workdir, out, committed):
    """Render the dissipation maps (tasks run with --dissipation-map) on the
    particle surface, the lowest I of each Q."""
    if not workdir:
        return
    try:
        import h5py
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    except ImportError:
        return
    found, absent = {}, []
    column = vocabulary.tasks_inertial(con)
    for tid, q, inertial, task_hash, params in con.execute(
            f"select id, q, {column}, params_hash, params_json from tasks "
            f"where state = 'done' and q > 1 order by q, {column}, id"):
        if q in found:
            continue
        f = open_task_output(workdir, tid, task_hash, h5py)
        if f is None or "dissipation" not in f:
            if f is not None:
                f.close()
            if json.loads(params or "{}").get("dissipation_map"):
                absent.append((tid, q, inertial, task_hash))
            continue
        with f:
            if not f["dissipation/power_density"][:].sum() > 0:
                # Stopped right after its map was restarted (before 31fcff4): the
                # next task of this Q (another seed, or the next I up) is shown.
                print(f"task {tid} (Q = {q:g}, I = {inertial:.3g}): empty dissipation map, "
                      "skipped", file=sys.stderr)
                continue
            found[q] = (inertial, f["dissipation/mesh_vertices"][:],
                        f["dissipation/mesh_triangles"][:], f["dissipation/mesh_triangle_ring"][:],
                        f["dissipation/power_density"][:])
    # A map whose file is not here (it ran on another machine) cannot be drawn: where
    # it would be drawn (a Q not found, or a lower I), keep the committed figure
    # rather than draw fewer or other maps. A map the committed data shows empty does
    # not count.
    blocking = [(tid, q, inertial) for tid, q, inertial, task_hash in absent
                if (q not in found or inertial < found[q][0] * (1 - 1e-12))
                and not (task_hash in committed
                         and not sum(committed[task_hash]["power_density"]) > 0)]
    first = {}
    for tid, q, inertial in blocking:  # in order of I: the one that would be drawn
        first.setdefault(q, (tid, q, inertial))
    if blocking:
        print("the maps of task(s) " + ", ".join(f"{tid} (Q = {q:g}, I = {inertial:.3g})"
                                                  for tid, q, inertial in first.values())
              + " are not here (their HDF5 files are on another machine): dissipation_maps "
              "not redrawn", file=sys.stderr)
        return
    if not found:
        print("no task with a dissipation map: skipping dissipation_maps")
        return
    fig = plt.figure(figsize=(3.2 * len(found), 3.6))
    for k, (q, (inertial, verts, tris, ring, dens)) in enumerate(sorted(found.items())):
        ax = fig.add_subplot(1, len(found), k + 1, projection="3d")
        values = dens[ring]
        norm = matplotlib.colors.Normalize(vmin=values.min(), vmax=values.max())
        polys = Poly3DCollection(verts[tris], facecolors=plt.cm.inferno(norm(values)),
                                 edgecolor="none")
        ax.add_collection3d(polys)
        lim = np.abs(verts).max()
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_zlim(-lim, lim)
        ax.set_box_aspect((1, 1, 1))
        ax.set_axis_off()
        ax.set_title(f"Q = {q:g}, I = {inertial:.2g}", fontsize=9)
        sm = plt.cm.ScalarMappable(norm=norm, cmap="inferno")
        fig.colorbar(sm, ax=ax, shrink=0.6, label="dissipated power per area")
    save(fig, out, "dissipation_maps")


def map_rings(con, workdir, committed):
    """Every done task's map rings, {(q, inertial): [rings]}, from its output.h5 where it is
    here, else from the committed data (output_files.task_map); maps without ring areas or
    empty (before 31fcff4) left out."""
    try:
        import h5py
    except ImportError:
        h5py = None
    column = vocabulary.tasks_inertial(con)
    found = {}
    for tid, q, inertial, task_hash in con.execute(
            f"select id, q, {column}, params_hash from tasks "
            f"where state = 'done' and q > 1 order by q, {column}, id"):
        rings = task_map(workdir, tid, task_hash, h5py, committed)
        if not rings or not all(k in rings for k in ("power_density", "ring_lower", "ring_area")):
            continue
        if not sum(rings["power_density"]) > 0:
            continue
        found.setdefault((q, inertial), []).append(rings)
    return found


def ring_profile(rings):
    """One map as (x, y): x the ring's middle on one axis from the middle of the band (0)
    to its end (1) and over the cap to the pole (2); y its power per area over the
    particle's mean power per area (the area-weighted mean of the rings)."""
    dens, area = np.array(rings["power_density"]), np.array(rings["ring_area"])
    cap = first_cap_ring(rings["ring_lower"])
    nb, nc = cap, len(dens) - cap
    x = np.concatenate([(np.arange(nb) + 0.5) / nb, 1.0 + (np.arange(nc) + 0.5) / nc])
    mean = (dens * area).sum() / area.sum()
    return x, dens / mean


def plot_dissipation_rings(con, workdir, out, committed):
    """The dissipation maps ring by ring, the lowest I of each Q with maps: the seeds'
    mean with its standard error (sd / sqrt(n), n >= 2) and each seed's map."""
    found = map_rings(con, workdir, committed)
    lowest = {}
    for (q, inertial), maps in found.items():
        if q not in lowest or inertial < lowest[q][0]:
            lowest[q] = (inertial, maps)
    if not lowest:
        print("no task with a dissipation map: skipping dissipation_rings")
        return
    qs = sorted(lowest)
    cols = min(4, len(qs))
    rows = (len(qs) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.8 * rows), squeeze=False)
    for k, q in enumerate(qs):
        ax = axes[k // cols][k % cols]
        inertial, maps = lowest[q]
        profiles = [ring_profile(r) for r in maps]
        x = profiles[0][0]
        ys = np.array([y for _, y in profiles])
        for y in ys:
            ax.plot(x, y, color="0.6", lw=0.6)
        mean = ys.mean(axis=0)
        if len(ys) >= 2:
            err = ys.std(axis=0, ddof=1) / np.sqrt(len(ys))
            ax.errorbar(x, mean, yerr=err, fmt="o-", ms=3, lw=1, capsize=2, color="C0")
        else:
            ax.plot(x, mean, "o-", ms=3, lw=1, color="C0")
        ax.axvline(1.0, color="k", lw=0.5, ls=":")
        ax.axhline(1.0, color="k", lw=0.5)
        ax.set_title(f"Q = {q:g}, I = {inertial:.2g}, {len(ys)} map{'s' if len(ys) > 1 else ''}",
                     fontsize=9)
        ax.set_xlim(0, 2)
        ax.set_xticks([0, 0.5, 1, 1.5, 2])
        ax.set_xticklabels(["mid", "", "band end", "", "pole"], fontsize=8)
        if k % cols == 0:
            ax.set_ylabel("power per area / mean")
    for k in range(len(qs), rows * cols):
        axes[k // cols][k % cols].set_axis_off()
    fig.tight_layout()
    save(fig, out, "dissipation_rings")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--workdir", default=None)
    ap.add_argument("--quiet", action="store_true", help="no 'wrote FILE' lines")
    ap.add_argument("--maps-data", default=None,
                    help="the maps' rings and theta distributions committed by "
                         "scripts/campaign_report.py, for tasks whose HDF5 files are not here")
    a = ap.parse_args()
    global QUIET
    QUIET = a.quiet
    if not os.path.exists(a.db):
        sys.exit(f"plot: database {a.db} does not exist")
    os.makedirs(a.out, exist_ok=True)
    con = sqlite3.connect(a.db)
    try:
        label, qs_label = labels(con)
    except vocabulary.OldDatabase as e:
        sys.exit(f"plot: {e}")
    pts = points(con)
    if not pts:
        sys.exit("plot: no results in the database yet")
    fits = curves(con)
    plot_rheology(pts, fits, a.out, label)
    plot_quasistatic(fits, a.out, qs_label)
    plot_friction(con, fits, a.out)
    try:
        committed = load_maps_data(a.maps_data)
    except MapsDataError as e:
        sys.exit(f"plot: {e}")
    plot_orientation(con, pts, a.workdir, a.out, committed)
    plot_dissipation(con, a.workdir, a.out, committed)
    plot_dissipation_rings(con, a.workdir, a.out, committed)


if __name__ == "__main__":
    main()
