#!/usr/bin/python3
"""The friction study (config/campaigns/friction.toml) as a Markdown page: the
quasi-static values per (Q, mu_p), what carries the stress, and the shape of
mu_c(Q) as friction grows, judged by rules fixed before the data existed.

Usage: friction_report.py --db DB [--out FILE.md] [--figure FILE.png] [--name TEXT]
       friction_report.py --campaign FILE [--with CSV ...] [--rodflow R] [--out FILE.md]
                          [--figure FILE.png]

--db reads a database on which `rodflow aggregate` has run (read only). --campaign
builds one in a temporary folder: the file's committed data and every --with CSV
(e.g. docs/data/paper-campaign-defended.csv, the frictionless curve under the same
protocol) loaded with `rodflow campaign import`, the file's other tasks queued (so
that the page counts what is left; nothing runs) and `rodflow aggregate` with the
file's fit window and exponents.

Every value is the fixed-alpha fit y_c of y(I) = y_c + y_1 I^alpha (rodflow
aggregate, docs/physics.md#quasi-static-fits), given as y_c ± sigma with sigma the
fit's statistical error and its form systematic f = |y_c(alpha free) - y_c(alpha
fixed)| in quadrature, as docs/verdicts.md defines it (s alone where no free fit
was made), "!" where chi2/dof > 3. --figure draws the study's figure (PNG and SVG
beside it; Debian's python3-matplotlib): mu_c(Q) per mu_p, the same less its
mu_c(1) (the shape the rules judge), phi_c(Q) and Z_c(Q), error bars sigma, open
markers chi2/dof > 3; the page links it. The shape of mu_c(Q) per mu_p, with the tests
of docs/verdicts.md (greater, equal within: at 2 combined sigma):
  - Q_max: the Q with the largest central mu_c (on a tie the smaller Q); "rise":
    mu_c(Q_max) - mu_c(1) ("—" where Q_max = 1);
    "fall": mu_c(Q_max) - mu_c(Q_last), Q_last the largest Q with a value ("—" where
    Q_max = Q_last).
  - non-monotonic: Q_max lies strictly between 1 and Q_last, and both
    greater(mu_c(Q_max), mu_c(1)) and greater(mu_c(Q_max), mu_c(Q_last)) hold;
    rising: not non-monotonic, and greater(mu_c(Q_last), mu_c(1)); falling: not
    non-monotonic, and greater(mu_c(1), mu_c(Q_last)); flat: none of these, and
    mu_c(Q_last) - mu_c(1) equal within 0.010 (the tolerance of the paper's
    statement 2); not resolved otherwise. Fewer than 3 Q with a value: "too few Q
    (n of 3)"; no value at Q = 1: "no sphere value".
  - the paper's two statements about the shape, per mu_p: the rise above
    spheres at Q = 1.05, greater(mu_c(1.05), mu_c(1)), and the return near
    Q = 2, mu_c(2) - mu_c(1) equal within 0.010 (reading A of statement 2).
"""
import argparse
import json
import os
import pathlib
import sqlite3
import subprocess
import sys
import tempfile

from campaign_file import Campaign
from campaign_report import (MU_BACK_TOL, NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED, comb,
                             equal_within, fmt_pm, fmt_q, form_of, greater, qkey)

REPO = pathlib.Path(__file__).resolve().parent.parent
COLUMNS = [("mu", "mu_c"), ("phi", "phi_c"), ("z", "Z_c"), ("n1", "N1_c/p_y"),
           ("n2", "N2_c/p_y"), ("sliding_fraction", "sliding_c"),
           ("mobilisation", "mobilisation_c")]
CHI2_FLAG = 3.0
SHAPE_MIN_QS = 3
SHAPE_WORDS = {REPRODUCED: "yes", NOT_REPRODUCED: "no", NOT_RESOLVED: "not resolved"}


def has_curves(con):
    return con.execute("select 1 from sqlite_master where name = 'curves'").fetchone() is not None


def read_curves(con):
    """{mu_p: {qkey: {quantity: (value, sigma, stat, form, chi2, points)}}} of the fixed fits,
    sigma as the report's verdicts take it (campaign_report.form_of: f = |y_c(alpha free) -
    y_c(alpha fixed)|, docs/verdicts.md; s alone without a free fit)."""
    out = {}
    if not has_curves(con):
        return out  # nothing fitted yet
    free = {(q, mu_p, qty): value for q, mu_p, qty, value in con.execute(
        "select q, friction, quantity, value from curves where fit = 'free'")}
    rows = con.execute("select q, friction, quantity, value, error, reduced_chi2, points "
                       "from curves where fit = 'fixed' order by friction, q").fetchall()
    for q, mu_p, qty, value, error, chi2, points in rows:
        if value is None or error is None:
            continue
        form = form_of({"value": value, "free": free.get((q, mu_p, qty))})
        sigma = comb(error, form) if form is not None else error
        out.setdefault(float(mu_p), {}).setdefault(qkey(q), {})[qty] = (
            value, sigma, error, form, chi2, points)
    return out


def fit_settings_text(con):
    """A sentence naming mu's fit window and exponent, as the rules need them stated."""
    mu = con.execute("select distinct alpha, i_min, i_max from curves where fit = 'fixed' "
                     "and quantity = 'mu'").fetchall() if has_curves(con) else []
    if not mu:
        return ""
    parts = [f"alpha = {a:g} over {lo:.3g} <= I <= {hi:.3g}" for a, lo, hi in sorted(mu)]
    more = " (more than one setting: the rules assume one)" if len(parts) > 1 else ""
    return " mu's fits: " + "; ".join(parts) + more + "."


def read_counts(con):
    """{mu_p: (done, all)} of the tasks, from their parameters (friction absent: 0)."""
    counts = {}
    for params, state in con.execute("select params_json, state from tasks"):
        mu_p = float(json.loads(params).get("friction", 0.0))
        done, total = counts.get(mu_p, (0, 0))
        counts[mu_p] = (done + (state == "done"), total + 1)
    return counts


def cell(entry):
    if entry is None:
        return "—"
    value, sigma, _, form, chi2, _ = entry
    flag = " !" if chi2 is not None and chi2 > CHI2_FLAG else ""
    return fmt_pm(value, sigma) + (" †" if form is None else "") + flag


def shape(mu):
    """The shape of mu_c(Q) from {qkey: (value, sigma, ...)} by the module's rules:
    (label, facts) with facts the numbers behind it."""
    qs = sorted(mu)
    if len(qs) < SHAPE_MIN_QS:
        return f"too few Q ({len(qs)} of {SHAPE_MIN_QS})", {}
    if 1.0 not in mu:
        return "no sphere value", {}
    vs = {q: (mu[q][0], mu[q][1]) for q in qs}
    q_max = max(qs, key=lambda q: vs[q][0])
    q_last = qs[-1]
    rise = greater(vs[q_max], vs[1.0])
    fall = greater(vs[q_max], vs[q_last])
    facts = {"q_max": q_max, "q_last": q_last,
             "rise": (vs[q_max][0] - vs[1.0][0], comb(vs[q_max][1], vs[1.0][1])),
             "fall": (vs[q_max][0] - vs[q_last][0], comb(vs[q_max][1], vs[q_last][1])),
             "ends": (vs[q_last][0] - vs[1.0][0], comb(vs[q_last][1], vs[1.0][1]))}
    if 1.0 < q_max < q_last and rise == REPRODUCED and fall == REPRODUCED:
        return f"non-monotonic, highest at Q = {fmt_q(q_max)}", facts
    if greater(vs[q_last], vs[1.0]) == REPRODUCED:
        return "rising", facts
    if greater(vs[1.0], vs[q_last]) == REPRODUCED:
        return "falling", facts
    if equal_within(facts["ends"], MU_BACK_TOL) == REPRODUCED:
        return "flat", facts
    return "not resolved", facts


def paper_tests(mu):
    """The paper's rise at Q = 1.05 and return near Q = 2, for one mu_p."""
    out = {}
    if 1.0 in mu and 1.05 in mu:
        a, b = (mu[1.05][0], mu[1.05][1]), (mu[1.0][0], mu[1.0][1])
        out["rise"] = ((a[0] - b[0], comb(a[1], b[1])), greater(a, b))
    if 1.0 in mu and 2.0 in mu:
        d = (mu[2.0][0] - mu[1.0][0], comb(mu[2.0][1], mu[1.0][1]))
        out["back"] = (d, equal_within(d, MU_BACK_TOL))
    return out


FIGURE_PANELS = [("mu", r"$\mu_c$"), ("mu-shape", r"$\mu_c(Q) - \mu_c(1)$"),
                 ("phi", r"$\phi_c$"), ("z", r"$Z_c$")]


def draw_figure(curves, path):
    """The study's figure from read_curves' {mu_p: {Q: {quantity: entry}}}: one panel per
    FIGURE_PANELS entry, one series per mu_p; written as PATH (.png) and .svg beside it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, grid = plt.subplots(2, 2, figsize=(9, 7))
    axes = grid.flatten()
    for k, mu_p in enumerate(sorted(curves)):
        for ax, (panel, _) in zip(axes, FIGURE_PANELS):
            qty = "mu" if panel == "mu-shape" else panel
            rows = [(q, v[qty]) for q, v in sorted(curves[mu_p].items()) if qty in v]
            if panel == "mu-shape":
                if 1.0 not in curves[mu_p] or "mu" not in curves[mu_p][1.0]:
                    continue
                ref = curves[mu_p][1.0]["mu"]
                # The difference's error, as the rules combine it (none at Q = 1).
                rows = [(q, (e[0] - ref[0], comb(e[1], ref[1]) if q != 1.0 else 0.0) + e[2:])
                        for q, e in rows]
            if not rows:
                continue
            qs = [q for q, _ in rows]
            color = f"C{k % 10}"  # one colour per mu_p in every panel, as the legend
            ax.errorbar(qs, [e[0] for _, e in rows], yerr=[e[1] for _, e in rows],
                        fmt="-", lw=1, elinewidth=0.8, capsize=3, color=color,
                        label=f"$\\mu_p$ = {mu_p:g}")
            marker = "osD^v"[k % 5]
            for open_marker in (False, True):
                sel = [(q, e) for q, e in rows
                       if (e[4] is not None and e[4] > CHI2_FLAG) == open_marker]
                ax.plot([q for q, _ in sel], [e[0] for _, e in sel], marker, color=color,
                        ms=5 if open_marker else 4, mfc="white" if open_marker else color)
    for ax, (panel, label) in zip(axes, FIGURE_PANELS):
        ax.set_xlabel(r"aspect ratio $Q$")
        ax.set_ylabel(label + r" ($I \to 0$)")
        if panel == "mu-shape":
            ax.axhline(0, color="gray", lw=0.5)
            ax.axhspan(-MU_BACK_TOL, MU_BACK_TOL, color="gray", alpha=0.12, lw=0)
    axes[0].legend(fontsize=7)
    fig.suptitle("the friction study: quasi-static values against $Q$ per $\\mu_p$\n"
                 "error bars: 1 sigma, statistical and form systematic (of the difference, "
                 "top right); open: $\\chi^2$/dof > 3;\nband: the rules' $\\pm$0.010 about "
                 "$\\mu_c(1)$ (the rules test at 2 sigma)",
                 fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for out in (path, path.with_suffix(".svg")):
        fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


SIBLINGS = [("rheology_vs_I", "mu, N1, N2, phi, Z against I per (Q, mu_p), with the fits"),
            ("friction_vs_Q", "the sliding fraction and mobilisation at I -> 0 against Q"),
            ("quasistatic_vs_Q", "every quasi-static value of the study's own data")]


def report(con, name, figure_link=None, siblings=(), curves=None):
    """The page's Markdown; curves: read_curves(con), read here when not given."""
    if curves is None:
        curves = read_curves(con)
    counts = read_counts(con)
    frictions = sorted(set(curves) | set(counts))
    lines = ["# The friction study: mu_c(Q) as friction grows", "",
             f"Generated by `scripts/friction_report.py` from `{name}`. The study is "
             "`config/campaigns/friction.toml` (docs/guide/campaign-files.md); the rules "
             "of the shape below are in the script's header and in "
             "[docs/friction.md#rules](friction.md#rules), fixed before its data existed.", ""]
    lines += ["| mu_p | tasks done | tasks in all (done, queued or imported) |", "|---|---|---|"]
    for mu_p in frictions:
        done, total = counts.get(mu_p, (0, 0))
        lines.append(f"| {mu_p:g} | {done} | {total} |")
    lines.append("")
    lines += ["## Quasi-static values", "",
              "Fixed-alpha fits per (Q, mu_p); points: the I in mu's fit; ± the statistical "
              "error and the form systematic f = |y_c(alpha free) - y_c(alpha fixed)| in quadrature "
              "(docs/verdicts.md); † the statistical error alone (no free fit was made: "
              "too few I); ! chi2/dof > 3. "
              "sliding_c: the fraction of "
              "contacts at the Coulomb limit; mobilisation_c: the mean |F_t| / (mu_p F_n)." +
              fit_settings_text(con), ""]
    header = "| mu_p | Q | points | " + " | ".join(label for _, label in COLUMNS) + " |"
    lines += [header, "|" + "---|" * (len(COLUMNS) + 3)]
    any_row = False
    for mu_p in frictions:
        for q in sorted(curves.get(mu_p, {})):
            row = curves[mu_p][q]
            cells = [cell(row.get(qty)) if (mu_p > 0 or qty in ("mu", "phi", "z", "n1", "n2"))
                     else "—" for qty, _ in COLUMNS]
            points = row["mu"][5] if "mu" in row else "—"
            lines.append(f"| {mu_p:g} | {fmt_q(q)} | {points} | " + " | ".join(cells) + " |")
            any_row = True
    if not any_row:
        lines.append("| — | — | — | " + " | ".join("not yet fitted" for _ in COLUMNS) + " |")
    lines.append("")
    if figure_link:
        lines += [f"![mu_c, mu_c - mu_c(1), phi_c and Z_c against Q per mu_p]({figure_link})", ""]
        if siblings:
            lines += ["Beside it, from scripts/plot_campaign.py (the study's data only): " +
                      "; ".join(f"[{stem}]({link}) ({what})" for stem, link, what in siblings) +
                      ".", ""]
    lines += ["## The shape of mu_c(Q)", "",
              "| mu_p | Q with a value | shape | Q_max | rise mu_c(Q_max) - mu_c(1) | "
              "fall mu_c(Q_max) - mu_c(Q_last) | rise at 1.05 (greater) | "
              "mu_c(2) - mu_c(1), back within 0.010 |",
              "|---|---|---|---|---|---|---|---|"]
    for mu_p in frictions:
        mu = {q: v["mu"] for q, v in curves.get(mu_p, {}).items() if "mu" in v}
        label, facts = shape(mu)
        tests = paper_tests(mu)
        rise105 = (f"{fmt_pm(*tests['rise'][0])}: {SHAPE_WORDS[tests['rise'][1]]}"
                   if "rise" in tests else "—")
        back = (f"{fmt_pm(*tests['back'][0])}: {SHAPE_WORDS[tests['back'][1]]}"
                if "back" in tests else "—")
        qs = ", ".join(fmt_q(q) for q in sorted(mu)) or "none"
        if facts:
            rise = "— (Q_max = 1)" if facts["q_max"] == 1.0 else fmt_pm(*facts["rise"])
            fall = ("— (Q_max = Q_last" if facts["q_max"] == facts["q_last"]
                    else fmt_pm(*facts["fall"]) + " (Q_last") + f" = {fmt_q(facts['q_last'])})"
            lines.append(f"| {mu_p:g} | {qs} | {label} | {fmt_q(facts['q_max'])} | "
                         f"{rise} | {fall} | {rise105} | {back} |")
        else:
            lines.append(f"| {mu_p:g} | {qs} | {label} | — | — | — | {rise105} | {back} |")
    lines.append("")
    own = {mu_p: set(curves.get(mu_p, {})) for mu_p in frictions}
    study_qs = set().union(*(own[m] for m in frictions if m > 0)) if any(
        m > 0 for m in frictions) else set()
    if 0.0 in own and own[0.0] and study_qs and own[0.0] != study_qs:
        lines += ["mu_p = 0 is the frictionless reference loaded beside the study; its row is "
                  "judged over its own Q (" + ", ".join(fmt_q(q) for q in sorted(own[0.0])) +
                  "), the frictional rows over theirs (so far " +
                  ", ".join(fmt_q(q) for q in sorted(study_qs)) +
                  " in all), so a shape word compares like with like only over the Q "
                  "both have: read mu_c itself in the table above.", ""]
    return "\n".join(lines)


def build_db(args, camp, folder):
    """The --campaign mode's database: the data imported, the rest queued, aggregated."""
    r = args.rodflow
    db = str(pathlib.Path(folder) / "friction.db")
    if args.with_data or (camp.data and pathlib.Path(camp.data).is_file()):
        subprocess.run([r, "campaign", "import", args.campaign, *args.with_data, "--db", db],
                       check=True, stdout=subprocess.DEVNULL)
    subprocess.run([r, "campaign", "submit", args.campaign, "--db", db], check=True,
                   stdout=subprocess.DEVNULL)
    fit = camp.fit
    agg = [r, "aggregate", "--db", db]
    for key, opt in (("i-min", "--i-min"), ("i-max", "--i-max"), ("alpha", "--alpha"),
                     ("alpha-z", "--alpha-z")):
        if key in fit:
            agg += [opt, str(fit[key])]
    con = sqlite3.connect(db)
    done = con.execute("select count(*) from tasks where state = 'done'").fetchone()[0]
    con.close()
    if done:  # (aggregate refuses a database without results)
        subprocess.run(agg, check=True, stdout=subprocess.DEVNULL)
    return db


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--db", help="a database on which rodflow aggregate has run (read only)")
    src.add_argument("--campaign", help="the study's campaign file: its committed data loaded "
                     "into a temporary database")
    ap.add_argument("--with", dest="with_data", action="append", default=[],
                    help="(--campaign) another results CSV to load beside the file's data")
    ap.add_argument("--rodflow", default=str(REPO / "build/jobrunner/rodflow"),
                    help="(--campaign) the rodflow binary (default build/jobrunner/rodflow)")
    ap.add_argument("--out", help="the Markdown file to write (default: standard output)")
    ap.add_argument("--name", help="the data's name in the text (default: --db or the files)")
    ap.add_argument("--figure", help="the figure to draw (FILE.png, FILE.svg beside it); "
                    "the page links it")
    args = ap.parse_args()
    if args.figure and not args.figure.endswith(".png"):
        ap.error(f"--figure '{args.figure}' must end in .png (the SVG is written beside it)")
    if args.with_data and not args.campaign:
        ap.error("--with needs --campaign")
    with tempfile.TemporaryDirectory() as tmp:
        if args.campaign:
            for f in [args.campaign, *args.with_data]:
                if not pathlib.Path(f).is_file():
                    ap.error(f"'{f}' does not exist")
            camp = Campaign(args.campaign)
            db = build_db(args, camp, tmp)
            name = args.name or ", ".join(
                str(pathlib.Path(p).resolve().relative_to(REPO)) if
                pathlib.Path(p).resolve().is_relative_to(REPO) else p
                for p in [camp.data, *args.with_data] if p)
        else:
            if not pathlib.Path(args.db).is_file():
                ap.error(f"--db '{args.db}' does not exist")
            db, name = args.db, args.name or args.db
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        link, siblings = None, []
        if args.figure:
            base = pathlib.Path(args.out).resolve().parent if args.out else pathlib.Path.cwd()
            link = os.path.relpath(pathlib.Path(args.figure).resolve(), base)
            folder = pathlib.Path(args.figure).resolve().parent
            siblings = [(stem, os.path.relpath(folder / f"{stem}.png", base), what)
                        for stem, what in SIBLINGS if (folder / f"{stem}.png").is_file()]
        try:
            curves = read_curves(con)
            if args.figure:
                draw_figure(curves, args.figure)
                print(f"friction_report.py: {args.figure} drawn", file=sys.stderr)
            text = report(con, name, link, siblings, curves)
        except sqlite3.OperationalError as e:
            sys.exit(f"friction_report.py: {db} is not an aggregated rodflow database ({e}); "
                     "run rodflow aggregate on it first")
        finally:
            con.close()
    if args.out:
        pathlib.Path(args.out).write_text(text + "\n")
        print(f"friction_report.py: {args.out} written", file=sys.stderr)
    else:
        print(text)


if __name__ == "__main__":
    main()
