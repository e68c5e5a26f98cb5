#!/usr/bin/env python3
"""Provenance of the committed results (issue 28, item 6): for each build
(git_hash) in the committed CSVs, rerun with this build the cheapest task of
that build that started from a fresh packing (no parent), with exactly its
stored parameters, and compare every result value bit for bit (the CSVs hold
17 significant digits: the doubles themselves). Equal: the build's physics is
this build's for that path (fresh packing, the protocol, automatic stopping).
A build whose tasks are all warm starts is listed with the CPU its cheapest
whole chain would take, not rerun.

Usage: provenance.py --rodflow BINARY [--data CSV ...] [--out docs/provenance.md]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

# The result columns compared (those `run --json` also prints under the same
# name), and the bookkeeping that must agree too.
VALUES = ["mu", "n1", "n2", "phi", "z", "z_nr", "theta_av", "s", "p", "inertial_measured"]
BOOK = ["steps", "samples", "strain_steady", "strain_total", "strain_averaged"]


def options(params):
    """The run options of a task's canonical parameters."""
    out = []
    for k, v in params.items():
        if k == "path":
            if v == "rod":
                out.append("--rod-path")
            continue
        if k == "dissipation_map":
            if v:
                out.append("--dissipation-map")
            continue
        out += ["--" + k.replace("_", "-"), repr(v) if isinstance(v, float) else str(v)]
    return out


def chain_cpu(row, by_hash):
    cpu = 0.0
    while row is not None:
        cpu += float(row["cpu_seconds"] or 0)
        row = by_hash.get(row["parent_hash"]) if row["parent_hash"] else None
    return cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rodflow", required=True)
    ap.add_argument("--data", nargs="*", default=["docs/data/paper-campaign.csv",
                                                   "docs/data/systematics.csv"])
    ap.add_argument("--out", default="docs/provenance.md")
    a = ap.parse_args()
    rows = []
    for f in a.data:
        for r in csv.DictReader(open(f, newline="")):
            r["file"] = os.path.basename(f)
            rows.append(r)
    by_hash = {r["params_hash"]: r for r in rows}
    builds = {}
    for r in rows:
        builds.setdefault(r["git_hash"], []).append(r)
    head = subprocess.run([a.rodflow, "--version"], capture_output=True, text=True).stdout.strip()
    lines = ["# Provenance of the committed results", "",
             "Written by `scripts/provenance.py --rodflow BINARY` (issue 28, item 6). For each "
             "build that produced committed results, its cheapest task that started from a fresh "
             "packing is run again by the build below, with exactly its stored parameters; every "
             "result value and step count is compared bit for bit. Equal means the build's "
             "physics, on that path (fresh packing, protocol, automatic stopping), is this build's.",
             "", f"This build: `{head}`.", "",
             "| build | results | task rerun (Q, I, seed) | CPU s | compared | verdict |",
             "|---|---|---|---|---|---|"]
    equal = different = unchecked = 0
    for build, rs in sorted(builds.items(), key=lambda kv: -len(kv[1])):
        roots = [r for r in rs if not r["parent_hash"]]
        if not roots:
            cheapest = min(rs, key=lambda r: chain_cpu(r, by_hash))
            lines.append(f"| `{build[:7]}` | {len(rs)} | none from a fresh packing | | | not "
                         f"rerun: its cheapest task is a warm start whose chain takes "
                         f"{chain_cpu(cheapest, by_hash) / 3600:.1f} CPU-h |")
            unchecked += 1
            continue
        r = min(roots, key=lambda x: float(x["cpu_seconds"] or 0))
        params = json.loads(r["params_json"])
        t0 = time.process_time()
        p = subprocess.run([a.rodflow, "run", *options(params), "--json", "--quiet"],
                           capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"provenance: the rerun of {r['params_hash']} failed: {p.stderr}")
        got = json.loads(p.stdout)
        diffs, n = [], 0
        for k in VALUES + [v + "_err" for v in VALUES] + BOOK:
            want = r.get(k, "")
            if want in ("", "nan"):
                continue
            have = got.get(k)
            n += 1
            if have is None or float(want) != float(have):
                diffs.append(f"{k}: {want} against {have}")
        verdict = "bit-identical" if not diffs else "DIFFERENT: " + "; ".join(diffs[:3])
        equal += not diffs
        different += bool(diffs)
        lines.append(f"| `{build[:7]}` | {len(rs)} | {float(r['q']):g}, {float(r['inertial']):.3g}, "
                     f"{r['seed']} ({r['file']}) | {float(r['cpu_seconds']):.0f} | {n} values | "
                     f"{verdict} |")
        print(f"{build[:7]}: {verdict}", flush=True)
    covered = sum(len(rs) for b, rs in builds.items() if any(not r["parent_hash"] for r in rs))
    lines += ["", f"{equal} build(s) bit-identical, {different} different, {unchecked} not rerun; "
              f"the builds checked produced {covered} of the {len(rows)} committed results.", ""]
    open(a.out, "w").write("\n".join(lines))
    print(f"provenance: wrote {a.out}")
    return 1 if different else 0


if __name__ == "__main__":
    sys.exit(main())
