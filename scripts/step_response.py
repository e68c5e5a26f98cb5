#!/usr/bin/env python3
"""The relaxation strain of the flow after a step in I (issue 28, floor 2a).

Reads the step-response chains of scripts/step_response.sh (a parent at
I = 10^-2, its child warm-started at 10^-2.5 and sampled from the step on),
averages each Q's children's series over the seeds at equal strain, and fits

    y(g) = y_inf + A exp(-g / g_r)

to mu, phi, Z and S (g: shear strain since the step) by least squares: g_r
on a logarithmic grid, y_inf and A linear at each g_r. The error of g_r is
the spread of the single-seed fits over sqrt(seeds). A response is
"measured" when |A| exceeds twice its error (the seeds' spread of the
single-seed A over sqrt(seeds)); otherwise the step is below the noise and
g_r is not stated. The floor for warm starts is three times the largest
measured g_r of a Q (docs/verdicts.md), and the committed paper campaign's
warm starts are checked against it.

Writes the seed-mean series (docs/data/step-response-series.csv, so that the
fit can be redone without the HDF5 files) and docs/step-response.md.
Usage: step_response.py --db DB --workdir DIR --series CSV --out MD
"""
import argparse
import csv
import math
import os
import sqlite3
import sys

import numpy as np

QUANTITIES = [("mu", "mu"), ("phi", "phi"), ("z", "Z"), ("s", "S")]
GRID = np.exp(np.linspace(math.log(0.01), math.log(30.0), 400))


def fit_relaxation(g, y):
    """(g_r, y_inf, A, rms) of y = y_inf + A exp(-g / g_r), the least squares over GRID."""
    best = None
    for gr in GRID:
        e = np.exp(-g / gr)
        m = np.vstack([np.ones_like(g), e]).T
        coef, *_ = np.linalg.lstsq(m, y, rcond=None)
        r = y - m @ coef
        sse = float(r @ r)
        if best is None or sse < best[3]:
            best = (float(gr), float(coef[0]), float(coef[1]), sse)
    gr, y_inf, a, sse = best
    return gr, y_inf, a, math.sqrt(sse / max(len(g) - 3, 1))


def read_children(db, workdir):
    """{q: [(seed, strain array, {quantity: array})]} of the done children with an output.h5."""
    import h5py  # only where the HDF5 files are read

    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = con.execute(
        "select id, q, seed from tasks where parent_id is not null and state = 'done' order by q, seed"
    ).fetchall()
    out = {}
    for tid, q, seed in rows:
        path = os.path.join(workdir, f"task-{tid}", "output.h5")
        if not os.path.exists(path):
            continue
        with h5py.File(path, "r") as f:
            strain = np.array(f["series/strain"])
            series = {k: np.array(f["series/" + k]) for k, _ in QUANTITIES}
        out.setdefault(q, []).append((seed, strain - strain[0], series))
    return out


def seed_mean(children):
    """Common strain grid (the shortest child), per-quantity mean and standard error, and the single seeds."""
    n = min(len(c[1]) for c in children)
    g = children[0][1][:n]
    mean, se, single = {}, {}, {}
    for k, _ in QUANTITIES:
        stack = np.vstack([c[2][k][:n] for c in children])
        mean[k] = stack.mean(axis=0)
        se[k] = stack.std(axis=0, ddof=1) / math.sqrt(len(children)) if len(children) > 1 else np.zeros(n)
        single[k] = stack
    return g, mean, se, single


def write_series(path, table):
    with open(path + ".new", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["q", "seeds", "strain"] + sum(([k, k + "_se"] for k, _ in QUANTITIES), []))
        for q in sorted(table):
            g, mean, se, seeds = table[q]["g"], table[q]["mean"], table[q]["se"], table[q]["seeds"]
            for i in range(len(g)):
                w.writerow([repr(q), seeds, f"{g[i]:.6g}"] +
                           sum(([f"{mean[k][i]:.10g}", f"{se[k][i]:.4g}"] for k, _ in QUANTITIES), []))
    os.replace(path + ".new", path)


def campaign_warm_starts():
    """(q, inertial, seed, strain_steady) of the committed paper campaign's warm starts."""
    path = "docs/data/paper-campaign.csv"
    if not os.path.exists(path):
        return []
    out = []
    for r in csv.DictReader(open(path, newline="")):
        if r["parent_hash"]:
            out.append((float(r["q"]), float(r["inertial"]), int(r["seed"]), float(r["strain_steady"])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--series", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    table = {}
    if os.path.exists(a.db):
        for q, children in read_children(a.db, a.workdir).items():
            g, mean, se, single = seed_mean(children)
            table[q] = {"g": g, "mean": mean, "se": se, "single": single, "seeds": len(children)}
    if not table:
        # The page says where the measurement stands, and nothing else.
        state = "no database yet"
        if os.path.exists(a.db):
            con = sqlite3.connect(f"file:{a.db}?mode=ro", uri=True)
            counts = dict(con.execute("select state, count(*) from tasks group by state").fetchall())
            state = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
        with open(a.out + ".new", "w") as f:
            f.write("# The response to a step in I: relaxation strains (issue 28, floor 2a)\n\n"
                    "Written by `scripts/step_response.sh` (`scripts/step_response.py`); do not edit "
                    "by hand.\n\nNot measured yet: no step-response child has finished "
                    f"(tasks: {state}). `scripts/step_response.sh run --commit` runs the chains "
                    "(about 1.5 CPU-hours for Q = 2, 1, 1.05, 3 with 3 seeds) and writes the "
                    "relaxation strains here.\n")
        os.replace(a.out + ".new", a.out)
        print("step_response.py: no finished child with its output.h5 yet", file=sys.stderr)
        return 0
    write_series(a.series, table)

    lines = [
        "# The response to a step in I: relaxation strains (issue 28, floor 2a)",
        "",
        "Written by `scripts/step_response.sh` (`scripts/step_response.py`); do not edit by hand.",
        "Each Q: parents sheared at I = 10^-2 from fresh packings (strain 25, then 8), children",
        "warm-started from their final states at I = 10^-2.5 and sampled every strain 0.02 from",
        "the step on; N = 500, the paper's contact parameters. The seeds' mean series of each",
        "quantity is fitted with y(g) = y_inf + A exp(-g / g_r), g the strain since the step;",
        "the error of g_r and of A is the spread of the single-seed fits over sqrt(seeds). A",
        "response is measured when |A| > 2 err(A); otherwise the step is under the noise and",
        "no g_r is stated. The seed-mean series are in `docs/data/step-response-series.csv`.",
        "",
        "| Q | seeds | strain after the step | quantity | y(0+) | y_inf | A | g_r | measured |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    floors = {}
    for q in sorted(table):
        t = table[q]
        g = t["g"]
        for k, label in QUANTITIES:
            if k == "s" and q == 1.0:
                continue  # spheres have no orientation
            gr, y_inf, amp, rms = fit_relaxation(g, t["mean"][k])
            singles = [fit_relaxation(g, row) for row in t["single"][k]] if t["seeds"] > 1 else []
            gr_err = (np.std([s[0] for s in singles], ddof=1) / math.sqrt(len(singles))
                      if len(singles) > 1 else float("nan"))
            a_err = (np.std([s[2] for s in singles], ddof=1) / math.sqrt(len(singles))
                     if len(singles) > 1 else float("nan"))
            measured = bool(np.isfinite(a_err) and abs(amp) > 2 * a_err and gr < 0.5 * g[-1])
            if measured:
                floors[q] = max(floors.get(q, 0.0), gr)
            gr_text = f"{gr:.2f} ± {gr_err:.2f}" if measured else "-"
            lines.append(
                f"| {q:g} | {t['seeds']} | {g[-1]:.1f} | {label} | {t['mean'][k][0]:.4g} | {y_inf:.4g} | "
                f"{amp:+.3g} ± {a_err:.2g} | {gr_text} | {'yes' if measured else 'no (under the noise)'} |")
    lines += ["", "## The floor for warm starts", ""]
    if floors:
        lines += ["Three relaxation strains of the slowest measured quantity of each Q:", "",
                  "| Q | largest g_r | floor (3 g_r) |", "|---|---|---|"]
        for q in sorted(floors):
            lines.append(f"| {q:g} | {floors[q]:.2f} | {3 * floors[q]:.2f} |")
        warm = campaign_warm_starts()
        if warm:
            lines += ["", "The committed paper campaign's warm starts (docs/data/paper-campaign.csv) "
                      "whose averages began before that floor (strain_steady, the strain of the "
                      "task's own run where its averages begin):", ""]
            below = [w for w in warm if w[0] in floors and w[3] < 3 * floors[w[0]]]
            checked = [w for w in warm if w[0] in floors]
            lines.append(f"{len(below)} of the {len(checked)} warm starts of these Q:")
            lines.append("")
            for q, i, seed, st in below:
                lines.append(f"- Q = {q:g}, I = 10^{math.log10(i):.1f}, seed {seed}: "
                             f"averages from strain {st:.2f} (floor {3 * floors[q]:.2f})")
    else:
        lines.append("No response measured yet above the noise.")
    with open(a.out + ".new", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(a.out + ".new", a.out)
    print(f"step_response.py: {a.out} written ({len(table)} Q)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
