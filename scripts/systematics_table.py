#!/usr/bin/python3
"""The systematics of the headline curve (config/campaigns/systematics.toml) as a Markdown table.

Usage: systematics_table.py --db DB [--out FILE.md]

Reads a database of the systematics campaign files (scripts/systematics.sh loads the
committed data into one; read only: a worker may be writing it). Every task runs at I = 10^-2.5 from a fresh packing;
the conditions are told apart by their parameters: the done tasks are grouped by
params_json without q, seed and strain_steady_min (which the campaign file sets by Q,
5 for spheres and 20 for rods, within every condition), and each group is named by
how its parameters differ from the base's (particles 500, restitution 0.5,
dt_fraction 0.01, controller_gain 1, controller_time 2): "restitution 0.3",
"dt_fraction 0.005", "particles 2000", "controller_gain 2".

Prints, per condition and Q, the seeds' mean of mu, phi, Z, N1/p_y and N2/p_y with
its standard error (n >= 2 seeds: the larger of the seeds' sd/sqrt(n) and the rms
of the runs' own errors over sqrt(n); one seed: its run's error), and the table of
issue 28 item 4: each condition's shift against the base of mu(2) - mu(1),
mu(1.05) - mu(1), phi(1), Z(1) and N1(2), with errors in quadrature ("—" where a
condition or the base lacks the Q), and whether the shift moves mu(2) - mu(1) by
more than 2 sigma. Works on a partial database: the conditions not done yet are
left out, and a missing base is said. Runs that never found a steady state
(stop_reason max_strain_not_steady) are left out and named.
"""
import argparse
import collections
import json
import math
import os
import pathlib
import sqlite3
import sys

# One way to print v ± e, key a Q and combine errors in every report; the seeds' mean
# and its error by the report's rule.
from campaign_report import comb, fmt_pm, fmt_q, qkey
from campaign_report import seed_mean as report_seed_mean
import vocabulary

BASE = {"particles": 500, "restitution": 0.5, "dt_fraction": 0.01, "controller_gain": 1,
        "controller_time": 2}
LOG10_I = -2.5
# The base's protocol: automatic stopping to this error of mu. A condition with the base's
# five parameters under another protocol (the paper's fixed strains, item 4a) is not the base.
BASE_TARGET_ERROR = 0.003
# Parameters that are not the condition: the point's own, and those the campaign file sets by Q.
NOT_CONDITION = ("q", "seed", "strain_steady_min")
COLUMNS = [("mu", "mu"), ("phi", "phi"), ("z", "Z"), ("n1", "N1/p_y"), ("n2", "N2/p_y")]
NOT_STEADY = "max_strain_not_steady"


# ---------------------------------------------------------------- formatting

def pm(x):
    return fmt_pm(*x) if x else "—"


def fmt_value(v):
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


# ---------------------------------------------------------------- reading

def read_tasks(con):
    """Every task with its parameters, the results of the done ones."""
    cols = [c for c, _ in COLUMNS]
    have = {r[1] for r in con.execute("pragma table_info(results)")}
    lacking = [c for c in cols + [c + "_err" for c in cols] if c not in have]
    if lacking:
        sys.exit("systematics_table: the results table has no column " + ", ".join(lacking))
    stop = "r.stop_reason" if "stop_reason" in have else "null"
    rows = con.execute(
        f"select t.id, t.q, t.{vocabulary.tasks_inertial(con)}, t.seed, t.state, t.params_json, "
        + stop + ", "
        + ", ".join(f"r.{c}, r.{c}_err" for c in cols)
        + " from tasks t left join results r on r.task_id = t.id order by t.id").fetchall()
    tasks = []
    for row in rows:
        tid, q, inertial, seed, state, params_json, stop_reason = row[:7]
        try:
            params = json.loads(params_json or "{}")
        except ValueError:
            params = {}
        t = {"id": tid, "q": q, "i": inertial, "seed": seed, "state": state, "params": params,
             "stop": stop_reason, "done": state == "done" and row[7] is not None}
        for k, c in enumerate(cols):
            t[c], t[c + "_err"] = row[7 + 2 * k], row[8 + 2 * k]
        tasks.append(t)
    return tasks


def condition_key(params):
    return json.dumps({k: v for k, v in params.items() if k not in NOT_CONDITION},
                      sort_keys=True)


def is_base(params):
    return (all(k in params and params[k] == v for k, v in BASE.items())
            and abs(params.get("target_error", 0.0) - BASE_TARGET_ERROR) < 1e-12
            and "inertial" in params and abs(math.log10(params["inertial"]) - LOG10_I) < 1e-6)


def describe(key, reference):
    """How a condition's parameters differ from the reference's: "restitution 0.3"."""
    p = json.loads(key)
    parts = []
    for k in sorted(set(p) | set(reference)):
        if p.get(k) == reference.get(k):
            continue
        if k == "inertial" and k in p:
            parts.append(f"I = 10^{math.log10(p[k]):.3g}")
        else:
            parts.append(f"{k} {fmt_value(p[k])}" if k in p else f"no {k}")
    return ", ".join(parts)


def conditions(tasks):
    """[(name, key, tasks)] in the order of their first task (the campaign file's order of
    work), the base first, and the base's key or None."""
    groups = collections.OrderedDict()
    for t in tasks:
        groups.setdefault(condition_key(t["params"]), []).append(t)
    bases = [k for k in groups if is_base(json.loads(k))]
    # Several groups with the base's five parameters (differing in another): the one
    # with the most done tasks is the base, the others are named by that difference.
    base = max(bases, key=lambda k: sum(t["done"] for t in groups[k])) if bases else None
    if base is not None:
        reference = json.loads(base)
    else:
        # No base task at all: name the conditions by the base's five parameters, and
        # by any other parameter whose value differs between the conditions.
        keys = [json.loads(k) for k in groups]
        varying = {n for n in set().union(*keys) if len({json.dumps(k.get(n)) for k in keys}) > 1}
        reference = dict(BASE)
        for n in varying - set(BASE):
            values = collections.Counter(json.dumps(k.get(n)) for k in keys)
            reference[n] = json.loads(values.most_common(1)[0][0])
        for k in keys:
            for n in set(k) - set(reference) - varying:
                reference[n] = k[n]
    out = []
    for k, ts in groups.items():
        name = "base" if k == base else (describe(k, reference) or "base parameters")
        out.append((name, k, ts))
    out.sort(key=lambda c: (c[1] != base, min(t["id"] for t in c[2])))
    return out, base


# ---------------------------------------------------------------- statistics

def seed_mean(rows, col):
    """(mean, standard error, n) of a column over the runs (campaign_report's rule: n >= 2,
    the larger of the seeds' sd/sqrt(n) and the rms of the runs' errors over sqrt(n); n = 1,
    its run's error), or None without a finite value. A run without an error gives nan,
    not 0: a difference with it has no error either."""
    mean, err, n = report_seed_mean(rows, col)
    if n == 0:
        return None
    return mean, err if err else float("nan"), n


def by_q(ts):
    """The steady done runs of a condition by Q."""
    out = collections.defaultdict(list)
    for t in ts:
        if t["done"] and t["stop"] != NOT_STEADY:
            out[qkey(t["q"])].append(t)
    return out


def value(means, q, col):
    m = means.get(qkey(q), {}).get(col)
    return m[:2] if m else None


def diff(a, b):
    return (a[0] - b[0], comb(a[1], b[1])) if a and b else None


# The compared quantities: name, and how to get it from a condition's means.
COMPARED = [
    ("mu(2) - mu(1)", lambda m: diff(value(m, 2, "mu"), value(m, 1, "mu"))),
    ("mu(1.05) - mu(1)", lambda m: diff(value(m, 1.05, "mu"), value(m, 1, "mu"))),
    ("phi(1)", lambda m: value(m, 1, "phi")),
    ("Z(1)", lambda m: value(m, 1, "z")),
    ("N1(2)/p_y", lambda m: value(m, 2, "n1")),
]


# ---------------------------------------------------------------- the report

def report(db, tasks, with_data=()):
    conds, base = conditions(tasks)
    done = sum(t["done"] for t in tasks)
    states = collections.Counter(t["state"] for t in tasks)
    beside = "".join(f" and `{f}`" for f in with_data)
    out = ["# Systematics at I = 10^-2.5 (config/campaigns/systematics.toml)", "",
           f"From `{db}`{beside}: {done} task(s) done of {len(tasks)}"
           + "".join(f", {states[s]} {s}" for s in ("running", "queued", "failed", "cancelled")
                     if states.get(s)) + ". "
           "Every task at I = 10^-2.5 from a fresh packing. Conditions are told apart by their "
           "parameters (params_json without q, seed and strain_steady_min, which "
           "the campaign file sets by Q) and named by how they differ from the base ("
           + ", ".join(f"{k} {fmt_value(v)}" for k, v in BASE.items()) + "). Errors: the "
           "seeds' standard error, the larger of their sd/sqrt(n) and the rms of the runs' "
           "own errors over sqrt(n) (n >= 2), or the single run's error; differences and "
           "shifts in quadrature.", ""]
    not_steady = [t for t in tasks if t["done"] and t["stop"] == NOT_STEADY]
    if not_steady:
        out += ["Left out, no steady state found: " + ", ".join(
            f"task {t['id']} (Q = {fmt_q(t['q'])}, seed {t['seed']})" for t in not_steady)
            + ".", ""]
    means = {}
    for name, key, ts in conds:
        means[key] = {q: {c: seed_mean(rs, c) for c, _ in COLUMNS} for q, rs in by_q(ts).items()}

    out += ["## Shifts against the base", ""]
    done_conds = [(n, k, ts) for n, k, ts in conds if means[k]]
    if base is None or not means.get(base):
        out += ["The base condition has " + ("no task" if base is None else "no done task")
                + " yet: no shift can be computed.", ""]
    else:
        bm = means[base]
        out += ["The base: " + "; ".join(f"{label} = {pm(get(bm))}" for label, get in COMPARED)
                + ".", "",
                "Each condition's value minus the base's. A shift measured here, at I = 10^-2.5, "
                "is carried to mu_c unchanged (docs/verdicts.md, statement 2); \"moves it\": "
                "|shift of mu(2) - mu(1)| > 2σ.", "",
                "| condition | Δ(mu(2) - mu(1)) | moves it by > 2σ | Δ(mu(1.05) - mu(1)) | "
                "Δphi(1) | ΔZ(1) | ΔN1(2)/p_y |",
                "|---|---|---|---|---|---|---|"]
        others = [(n, k) for n, k, _ in done_conds if k != base]
        q2_only = False
        for name, key in others:
            shifts = [diff(get(means[key]), get(bm)) for _, get in COMPARED]
            d = shifts[0]
            mark = ""
            if d is None and value(means[key], 1, "mu") is None:
                # Run at Q = 2 only (the time step, the controller): its shift of
                # mu(2), mu(1) taken as the base's.
                d = diff(value(means[key], 2, "mu"), value(bm, 2, "mu"))
                mark = " (a)" if d else ""
                q2_only = q2_only or bool(d)
            moves = ("—" if not d else
                     f"{'yes' if abs(d[0]) > 2 * d[1] else 'no'} ({abs(d[0]) / d[1]:.1f}σ)"
                     if d[1] > 0 else ("yes" if d[0] else "no"))
            out.append(f"| {name} | {pm(d)}{mark} | {moves} | "
                       + " | ".join(pm(s) for s in shifts[1:]) + " |")
        if not others:
            out.append("| (no other condition done yet) | — | — | — | — | — | — |")
        out.append("")
        if q2_only:
            out += ["(a) The condition runs at Q = 2 only (as the issue asks for the time step "
                    "and the controller): the shift of mu(2), with mu(1) taken as the base's, "
                    "i.e. assuming the condition leaves the spheres' mu as it is.", ""]

    out += ["## Per condition and Q", ""]
    if not done_conds:
        out += ["No task is done yet.", ""]
    for name, key, ts in conds:
        n_done = sum(t["done"] for t in ts)
        n_unsteady = sum(t["done"] and t["stop"] == NOT_STEADY for t in ts)
        qs_all = sorted({qkey(t["q"]) for t in ts})
        out += [f"### {name}", "",
                f"{n_done} of {len(ts)} task(s) done"
                + (f" ({n_unsteady} without a steady state, left out)" if n_unsteady else "")
                + "; Q = " + ", ".join(map(fmt_q, qs_all)) + ".", ""]
        if not means[key]:
            continue
        out += ["| Q | seeds | " + " | ".join(label for _, label in COLUMNS) + " |",
                "|---|---|" + "---|" * len(COLUMNS)]
        for q in sorted(means[key]):
            row = means[key][q]
            n = max((m[2] for m in row.values() if m), default=0)
            out.append(f"| {fmt_q(q)} | {n} | " + " | ".join(pm(row[c][:2] if row[c] else None)
                                                            for c, _ in COLUMNS) + " |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", required=True, help="the systematics database (systematics/systematics.db)")
    ap.add_argument("--out", help="the Markdown file to write (default: standard output)")
    ap.add_argument("--name", help="the database's name in the text (default: --db)")
    ap.add_argument("--with", dest="with_data", action="append", default=[],
                    help="a data file imported into --db beside the study's own (named in the text)")
    a = ap.parse_args()
    if not os.path.exists(a.db):
        sys.exit(f"systematics_table: database {a.db} does not exist")
    con = sqlite3.connect(pathlib.Path(a.db).resolve().as_uri() + "?mode=ro", uri=True)
    try:
        tasks = read_tasks(con)
    except sqlite3.DatabaseError as e:
        sys.exit(f"systematics_table: {a.db}: {e}")
    text = report(a.name or a.db, tasks, a.with_data)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as f:
            f.write(text)
        print(f"wrote {a.out}")
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
