#!/usr/bin/python3
"""Tables and a plot of run time against error from an accuracy.sh database.

  accuracy.py --db DB --base-n N --base-strains EQ AV [--markdown F] [--plot F.png]
  accuracy.py --db DB --fixed-error Q LOG10I   (prints the median error of mu of
      the paper-protocol runs at that point: the target of the automatic runs)

Every task differs from the base run (N, strains EQ + AV, dt = t_c/100,
skin 0.3, seed 1) in one setting; the study it belongs to is that setting.
The error of a setting is its difference from the study's reference
(smallest dt, largest N, the paper's strains 25 + 5), quoted with the
combined statistical error of the two runs: a difference within about two
combined errors is not resolved.
"""
import argparse
import collections
import json
import math
import sqlite3
import statistics
import sys

import vocabulary

QUANTITIES = ["mu", "phi", "z"]


# The quantities whose error bars are calibrated: those automatic stopping
# may target (filled by load from the database's vocabulary).
CALIBRATED = []


def load(db):
    con = sqlite3.connect(db)
    try:
        CALIBRATED[:] = [q for q in vocabulary.quantities(con) if q["target"]]
    except vocabulary.OldDatabase as e:
        sys.exit(f"accuracy: {e}")
    con.row_factory = sqlite3.Row
    rows = con.execute(
        "SELECT t.id, t.params_json, r.* FROM tasks t JOIN results r ON r.task_id = t.id "
        "WHERE t.state = 'done'").fetchall()
    runs = []
    for row in rows:
        p = json.loads(row["params_json"])
        run = {k: row[k] for k in row.keys()}
        run["params"] = p
        runs.append(run)
    return runs


def point_of(run):
    p = run["params"]
    return (p["q"], round(math.log10(p["inertial"]), 3))


PAPER = [25.0, 5.0]


def is_paper(p):
    return p["strain_equilibrate"] == PAPER[0] and p["strain_average"] == PAPER[1]


def study_of(run, base):
    """The study a run belongs to, and its setting label, or None."""
    p = run["params"]
    if "target_error" in p:
        return "auto", "target %.3g" % p["target_error"]
    keys = ["particles", "strain_equilibrate", "strain_average", "dt_fraction", "skin", "seed"]
    diff = {k for k in keys if p[k] != base[k]}
    if is_paper(p) and diff <= {
            "strain_equilibrate", "strain_average", "seed"}:
        if p["seed"] != 1:
            return "paper", "seed %d" % p["seed"]
        return "strain", "%g + %g (paper)" % tuple(PAPER)
    if not diff:
        return "base", ""
    if diff == {"dt_fraction"}:
        return "dt", "t_c/%g" % round(1 / p["dt_fraction"])
    if diff == {"particles"}:
        return "n", "N = %d" % p["particles"]
    if diff <= {"strain_equilibrate", "strain_average"}:
        return "strain", "%g + %g" % (p["strain_equilibrate"], p["strain_average"])
    if diff == {"skin"}:
        return "skin", "skin %g" % p["skin"]
    if diff == {"seed"}:
        return "seeds", "seed %d" % p["seed"]
    return None


def cost(run):
    c = run.get("cpu_seconds")
    return c if c is not None else run["wall_seconds"]


def fixed_error(runs, q, li):
    errs = [r["mu_err"] for r in runs
            if point_of(r) == (q, round(li, 3)) and "target_error" not in r["params"]
            and is_paper(r["params"])]
    if not errs:
        sys.exit("accuracy.py: no paper-protocol runs (strains %g + %g) at Q = %g, log10 I = %g" %
                 (PAPER[0], PAPER[1], q, li))
    return statistics.median(errs)


def fmt(v, e):
    if v is None or e is None:
        return "-"
    digits = max(0, -int(math.floor(math.log10(e))) + 1) if e > 0 else 4
    return "%.*f ± %.*f" % (digits, v, digits, e)


def seed_groups(runs):
    """Fixed-protocol runs that differ only in the seed, by parameters."""
    groups = {}
    for r in runs:
        p = r["params"]
        if "target_error" in p:
            continue
        key = json.dumps({k: v for k, v in p.items() if k != "seed"}, sort_keys=True)
        groups.setdefault(key, []).append(r)
    return groups


def spread_ratio(members, qn):
    xs = [r[qn] for r in members if r[qn] is not None]
    es = [r[qn + "_err"] for r in members if r[qn] is not None]
    if len(xs) < 4:
        return None
    sd = statistics.stdev(xs)
    rms = math.sqrt(sum(e * e for e in es) / len(es))
    return statistics.mean(xs), sd, rms, sd / rms if rms else float("nan")


def seed_table(runs, compare=None):
    """Markdown: per point and quantity, the spread of the seeds' means against the rms
    reported error; with `compare` (the same runs with another binary) its ratio beside."""
    old = seed_groups(compare) if compare else {}
    lines = ["| Q | log10 I | N | strains | seeds | quantity | mean | sd of means | rms reported "
             "error | ratio |" + (" ratio before |" if compare else ""),
             "|---|---|---|---|---|---|---|---|---|---|" + ("---|" if compare else "")]
    for key, members in sorted(seed_groups(runs).items(),
                               key=lambda kv: (point_of(kv[1][0]), kv[0])):
        if len(members) < 4:
            continue
        pt, p = point_of(members[0]), members[0]["params"]
        names = [q["column"] for q in CALIBRATED if vocabulary.defined_for(q, p["q"])]
        for qn in names:
            got = spread_ratio(members, qn)
            if got is None:
                continue
            mean, sd, rms, ratio = got
            line = "| %g | %g | %d | %g + %g | %d | %s | %.5g | %.3g | %.3g | %.2f |" % (
                pt[0], pt[1], p["particles"], p["strain_equilibrate"], p["strain_average"],
                len(members), qn, mean, sd, rms, ratio)
            if compare:
                before = spread_ratio(old.get(key, []), qn) if key in old else None
                line += " %s |" % ("%.2f" % before[3] if before else "-")
            lines.append(line)
    return lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--db", required=True)
    ap.add_argument("--fixed-error", nargs=2, type=float, metavar=("Q", "LOG10I"))
    ap.add_argument("--base-n", type=int, default=250)
    ap.add_argument("--base-strains", nargs=2, type=float, default=[1, 3])
    ap.add_argument("--paper-strains", nargs=2, type=float, default=[25, 5])
    ap.add_argument("--markdown")
    ap.add_argument("--seed-table-only", action="store_true",
                    help="only the table of error bars against the spread over seeds")
    ap.add_argument("--compare-db", help="with --seed-table-only: the same runs with another "
                    "binary (e.g. the previous error estimator), its ratio printed beside")
    ap.add_argument("--plot")
    a = ap.parse_args()
    PAPER[:] = a.paper_strains
    runs = load(a.db)
    if a.fixed_error:
        print("%.6g" % fixed_error(runs, a.fixed_error[0], a.fixed_error[1]))
        return
    if a.seed_table_only:
        text = "\n".join(seed_table(runs, load(a.compare_db) if a.compare_db else None))
        print(text)
        if a.markdown:
            with open(a.markdown, "w") as f:
                f.write(text + "\n")
        return
    base = {"particles": a.base_n, "strain_equilibrate": a.base_strains[0],
            "strain_average": a.base_strains[1], "dt_fraction": 0.01, "skin": 0.3, "seed": 1}
    by = {}  # (point, study) -> [(label, run)]
    for r in runs:
        s = study_of(r, base)
        if s is None:
            continue
        by.setdefault((point_of(r), s[0]), []).append((s[1], r))
    points = sorted({k[0] for k in by})
    out = []

    def emit(line=""):
        print(line)
        out.append(line)

    # Studies against their references.
    emit("## Error against cost, one setting changed from the base run")
    emit("")
    emit("Base: N = %d, strains %g + %g, dt = t_c/100, skin 0.3, seed 1. Δ = value − reference "
         "± combined statistical error; cost = CPU seconds of the task (one core)." %
         (a.base_n, a.base_strains[0], a.base_strains[1]))
    emit("")
    emit("| Q | log10 I | study | setting | mu | phi | Z | Δmu | Δphi | ΔZ | CPU s |")
    emit("|---|---|---|---|---|---|---|---|---|---|---|")
    plot_rows = []
    for pt in points:
        base_runs = by.get((pt, "base"), [])
        for study, ref_pick in [("dt", lambda r: -r["params"]["dt_fraction"]),
                                ("n", lambda r: r["params"]["particles"]),
                                ("strain", lambda r: is_paper(r["params"])),
                                ("skin", lambda r: r["params"]["skin"] == 0.3)]:
            members = by.get((pt, study), [])
            if not members:
                continue
            label_base = {"dt": "t_c/100", "n": "N = %d" % a.base_n,
                          "strain": "%g + %g" % tuple(a.base_strains), "skin": "skin 0.3"}[study]
            members = members + [(label_base, r) for _, r in base_runs]
            ref = max(members, key=lambda m: ref_pick(m[1]))[1]
            for label, r in sorted(members, key=lambda m: cost(m[1])):
                cells = []
                for qn in QUANTITIES:
                    cells.append(fmt(r[qn], r[qn + "_err"]))
                deltas = []
                for qn in QUANTITIES:
                    if r is ref:
                        deltas.append("ref.")
                        continue
                    d = r[qn] - ref[qn]
                    e = math.hypot(r[qn + "_err"], ref[qn + "_err"])
                    deltas.append(fmt(d, e))
                    plot_rows.append((pt, study, qn, cost(r), abs(d), e))
                emit("| %g | %g | %s | %s | %s | %s | %.0f |" %
                     (pt[0], pt[1], study, label, " | ".join(cells), " | ".join(deltas), cost(r)))

    # Error bars against the spread over seeds.
    emit("")
    emit("## Error bars against the spread over seeds")
    emit("")
    emit("Per quantity: the standard deviation of the per-seed means against the root-mean-square "
         "of the reported errors (ratio 1 when the errors are right; with n seeds the ratio itself "
         "is uncertain by about 1/sqrt(2(n-1)))")
    emit("")
    emit("| Q | log10 I | strains | seeds | quantity | mean | sd of means | rms reported error | ratio |")
    emit("|---|---|---|---|---|---|---|---|---|")
    for key, members in sorted(seed_groups(runs).items(),
                               key=lambda kv: (point_of(kv[1][0]), kv[0])):
        if len(members) < 4:
            continue
        pt, p = point_of(members[0]), members[0]["params"]
        for qn in [q["column"] for q in CALIBRATED if q["applies"] == "all"]:
            mean, sd, rms, ratio = spread_ratio(members, qn)
            emit("| %g | %g | %g + %g | %d | %s | %.5g | %.3g | %.3g | %.2f |" %
                 (pt[0], pt[1], p["strain_equilibrate"], p["strain_average"], len(members), qn,
                  mean, sd, rms, ratio))

    # Automatic stopping against the paper's fixed protocol.
    emit("")
    emit("## Automatic stopping against the fixed protocol (strains %g + %g)" % tuple(PAPER))
    emit("")
    emit("| Q | log10 I | protocol | runs | mean mu | median err(mu) | mean strain | steady from | "
         "stop reasons | mean CPU s | CPU ratio |")
    emit("|---|---|---|---|---|---|---|---|---|---|---|")
    for pt in points:
        fixed = [r for _, r in by.get((pt, "paper"), []) + by.get((pt, "strain"), [])
                 if is_paper(r["params"])]
        auto = [r for _, r in by.get((pt, "auto"), [])]
        if not fixed or not auto:
            continue
        fixed_cpu = statistics.mean(cost(r) for r in fixed)
        for name, group in [("fixed %g + %g" % tuple(PAPER), fixed), ("target error", auto)]:
            reasons = collections.Counter(r.get("stop_reason") or "fixed_strain" for r in group)
            total = [r.get("strain_total") or (r["params"]["strain_equilibrate"] + r["params"]["strain_average"]) for r in group]
            steady = [r.get("strain_steady") if r.get("strain_steady") is not None else r["params"]["strain_equilibrate"] for r in group]
            cpu = statistics.mean(cost(r) for r in group)
            emit("| %g | %g | %s | %d | %.4f | %.4f | %.1f | %.1f | %s | %.0f | %.2f |" %
                 (pt[0], pt[1], name, len(group), statistics.mean(r["mu"] for r in group),
                  statistics.median(r["mu_err"] for r in group), statistics.mean(total),
                  statistics.mean(steady), ", ".join("%s %d" % kv for kv in sorted(reasons.items())),
                  cpu, fixed_cpu / cpu))

    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write("\n".join(out) + "\n")
    if a.plot and plot_rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 3, figsize=(13, 4))
        markers = {"dt": "o", "n": "s", "strain": "^", "skin": "x"}
        colors = {}
        for pt, study, qn, c, d, e in plot_rows:
            ax = axes[QUANTITIES.index(qn)]
            col = colors.setdefault(pt, "C%d" % len(colors))
            # filled: the difference; open, joined to it: the statistical error
            ax.plot([c, c], [max(d, 1e-7), e], color=col, lw=0.6, alpha=0.5)
            ax.plot(c, max(d, 1e-7), markers[study], color=col, ms=5, alpha=0.85)
            ax.plot(c, e, markers[study], color=col, ms=5, mfc="none", alpha=0.85)
        for ax, qn in zip(axes, QUANTITIES):
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("CPU seconds (one core)")
            ax.set_ylabel("|%s − reference| (filled), combined stat. error (open)" % qn)
        from matplotlib.lines import Line2D
        handles = [Line2D([], [], marker=m, ls="", color="k", label=s) for s, m in markers.items()]
        handles += [Line2D([], [], marker="o", ls="", color=c, label="Q=%g, log10 I=%g" % pt)
                    for pt, c in colors.items()]
        axes[0].legend(handles=handles, fontsize=7)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print("plot: %s" % a.plot)


if __name__ == "__main__":
    main()
