#!/usr/bin/python3
"""Checks of the report scripts' rules, without the simulator: the tests of
docs/verdicts.md in campaign_report.py (greater, equal within T, in range, the
chi2 quantile, the seeds' standard error, statement 14's maps) and
systematics_table.py on made-up databases (a full one, one without the base, one
with a run that never found a steady state, an empty one).

Usage: /usr/bin/python3 scripts/test_report_rules.py   (exit 0: every check passed)
"""
import json
import math
import os
import sqlite3
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_report as c  # noqa: E402
import systematics_table as st  # noqa: E402
import friction_report as fr  # noqa: E402

FAILED = []


def check(what, ok):
    print(("PASS: " if ok else "FAIL: ") + what)
    if not ok:
        FAILED.append(what)


R, N, U, Y = c.REPRODUCED, c.NOT_REPRODUCED, c.NOT_RESOLVED, c.NOT_YET_RUN

# ---------------------------------------------------------------- the three tests
check("greater: R above 2 sigma", c.greater((1.0, 0.3), (0.0, 0.3)) == R)
check("greater: U within 2 sigma", c.greater((0.5, 0.3), (0.0, 0.3)) == U)
check("greater: N below -2 sigma", c.greater((0.0, 0.1), (1.0, 0.1)) == N)
check("equal within: R when |d| + 2 sigma <= T", c.equal_within((0.002, 0.003), 0.01) == R)
check("equal within: a large error never passes", c.equal_within((0.0, 0.01), 0.01) == U)
check("equal within: N when |d| - 2 sigma > T", c.equal_within((-0.03, 0.005), 0.01) == N)
check("in range: R only with the whole 2-sigma interval inside",
      c.in_range((2.5, 0.2), 2.0, 3.0) == R and c.in_range((2.5, 0.3), 2.0, 3.0) == U)
check("in range: N wholly outside", c.in_range((1.5, 0.2), 2.0, 3.0) == N)
check("in range: the old pass inside with 2 sigma <= width is now U",
      c.in_range((2.1, 0.4), 2.0, 3.0) == U)
check("several conditions: any N is N, all R is R",
      c.all_of(R, N, U) == N and c.all_of(R, R) == R and c.all_of(R, U) == U)
# Wilson-Hilferty against the 97.725 % quantiles from the incomplete gamma function
# (dof 7: 16.271, dof 20: 34.531).
check("chi2 97.7 % quantile", abs(c.chi2_limit(7) - 16.271) < 0.01
      and abs(c.chi2_limit(20) - 34.531) < 0.01)
fit = c.linear_fit([1, 2, 3, 4], [1.0, 2.0, 3.0, 4.1], [0.1] * 4)
check("line: close under A and B", fit["close_a"] == R and fit["close_b"] == R
      and abs(fit["slope"][0] - 1.03) < 1e-9)
fit = c.linear_fit([1, 2, 3, 4], [1.0, 1.3, 3.0, 4.0], [0.01] * 4)
check("line: far under A (chi2) and B (10 %)", fit["close_a"] == N and fit["close_b"] == N)

rows = [{"mu": 0.10, "mu_err": 0.001}, {"mu": 0.12, "mu_err": 0.001}]
m, e, n = c.seed_mean(rows, "mu")
check("seeds' mean: the spread when larger", n == 2 and abs(m - 0.11) < 1e-12
      and abs(e - math.sqrt(2e-4) / math.sqrt(2)) < 1e-12)
rows = [{"mu": 0.10, "mu_err": 0.01}, {"mu": 0.1001, "mu_err": 0.01}]
check("seeds' mean: the runs' errors when larger",
      abs(c.seed_mean(rows, "mu")[1] - 0.01 / math.sqrt(2)) < 1e-12)
check("seeds' mean: one seed, its own error", c.seed_mean(rows[:1], "mu") == (0.10, 0.01, 1))


# ---------------------------------------------------------------- statement 14

def maps_data(ratios):
    return {(c.qkey(q), -3.5): {"ratios": rs, "tasks": list(range(len(rs)))}
            for q, rs in ratios.items()}


c.QUANTITIES[:] = ["mu", "n1", "n2", "phi", "z"]
empty_fits = {q: {} for q in c.QUANTITIES}
good = {1.05: [4.1, 4.2], 2.0: [0.7, 0.68], 2.5: [0.59, 0.6], 3.0: [0.45, 0.46]}
_, _, va, vb = c.v_dissipation(c.Data(empty_fits, [], maps_data(good), None))
check(f"statement 14: 2 maps per Q, clear ratios: A and B reproduced ({va}, {vb})",
      va == R and vb == R)
_, _, va, vb = c.v_dissipation(c.Data(empty_fits, [], maps_data({**good, 3.0: [0.45]}),
                                      None))
check(f"statement 14: one map at a Q: A not resolved, B reproduced ({va}, {vb})",
      va == U and vb == R)
_, _, va, _ = c.v_dissipation(c.Data(empty_fits, [], maps_data({**good, 2.0: [1.3, 1.4]}),
                                     None))
check(f"statement 14: band above cap at Q = 2: not reproduced ({va})", va == N)
text, _, va, vb = c.v_dissipation(c.Data(empty_fits, [], maps_data({1.05: [4.0, 4.1]}), None))
check("statement 14: a Q >= 2 without a map: not yet run", va == vb == Y and "Q = 2, 2.5, 3" in text)


# ---------------------------------------------------------------- systematics_table

BASE_PARAMS = {"inertial": 10 ** -2.5, "particles": 500, "restitution": 0.5, "pressure": 0.001,
               "dt_fraction": 0.01, "controller_time": 2, "controller_gain": 1,
               "target_error": 0.003, "strain_max": 120}


def make_db(path, tasks, inertial_column="inertial"):
    """tasks: [(q, seed, extra params, state, results or None, stop_reason)];
    inertial_column: the tasks column of the inertial number (inertial_number
    before schema 9)."""
    con = sqlite3.connect(path)
    con.execute(f"create table tasks (id integer primary key, q real, {inertial_column} real, "
                "seed integer, state text, params_json text, parent_id integer)")
    cols = [x for col, _ in st.COLUMNS for x in (col, col + "_err")]
    con.execute("create table results (task_id integer primary key, "
                + ", ".join(f"{x} real" for x in cols) + ", stop_reason text)")
    for k, (q, seed, extra, state, res, stop) in enumerate(tasks, 1):
        params = dict(BASE_PARAMS, q=q, seed=seed, strain_steady_min=5 if q == 1 else 20, **extra)
        con.execute("insert into tasks values (?, ?, ?, ?, ?, ?, null)",
                    (k, q, params["inertial"], seed, state, json.dumps(params)))
        if res:
            con.execute(f"insert into results values (?, {', '.join('?' * len(cols))}, ?)",
                        [k] + [res.get(x, 0.0) for x in cols] + [stop])
    con.commit()
    con.close()


def res(mu, err=0.002, phi=0.64, z=5.6, n1=0.01, n2=-0.015):
    return {"mu": mu, "mu_err": err, "phi": phi, "phi_err": 1e-4, "z": z, "z_err": 0.01,
            "n1": n1, "n1_err": 0.003, "n2": n2, "n2_err": 0.003}


def table(tasks, inertial_column="inertial"):
    with tempfile.TemporaryDirectory() as tmp:
        db = os.path.join(tmp, "s.db")
        make_db(db, tasks, inertial_column)
        con = sqlite3.connect(db)
        return st.report(db, st.read_tasks(con))


def row(text, name):
    return next((line for line in text.splitlines() if line.startswith(f"| {name} |")), "")


full = [(1.0, 1, {}, "done", res(0.130), "target_error"),
        (1.0, 2, {}, "done", res(0.132), "target_error"),
        (2.0, 1, {}, "done", res(0.120), "target_error"),
        (2.0, 2, {}, "done", res(0.122), "target_error"),
        (1.0, 1, {"restitution": 0.3}, "done", res(0.140), "target_error"),
        (1.0, 2, {"restitution": 0.3}, "done", res(0.142), "target_error"),
        (2.0, 1, {"restitution": 0.3}, "done", res(0.121), "target_error"),
        (2.0, 2, {"restitution": 0.3}, "done", res(0.123), "target_error"),
        (2.0, 1, {"dt_fraction": 0.005}, "done", res(0.121), "target_error"),
        (2.0, 2, {"dt_fraction": 0.005}, "queued", None, None),
        (1.05, 1, {}, "done", res(0.150), "target_error"),
        (1.0, 1, {"particles": 2000}, "done", res(0.131), "max_strain_not_steady"),
        (2.0, 1, {"controller_gain": 2}, "queued", None, None)]
text = table(full)
r03 = row(text, "restitution 0.3")
# base: mu(2) - mu(1) = 0.121 - 0.131 = -0.010; restitution 0.3: 0.122 - 0.141 = -0.019.
check("systematics: restitution 0.3 named and shifted by -0.009", "-0.009" in r03.split("|")[2])
check("systematics: restitution 0.3 moves mu(2) - mu(1) by > 2 sigma", "| yes (" in r03)
# dt_fraction runs at Q = 2 only: its shift of mu(2) (0.121 - 0.121), marked, with the note.
dt_cell = row(text, "dt_fraction 0.005").split("|")[2].strip()
check(f"systematics: a condition at Q = 2 only shifts mu(2), marked (a) ({dt_cell})",
      dt_cell.startswith("0.000") and dt_cell.endswith("(a)")
      and "(a) The condition runs at Q = 2 only" in text)
check("systematics: ... and has — for what needs Q = 1",
      row(text, "dt_fraction 0.005").split("|")[5].strip() == "—")
check("systematics: the base's Q = 1.05 and the conditions lacking it",
      "mu(1.05) - mu(1) = 0.019" in text and r03.split("|")[4].strip() == "—")
# The paper's fixed protocol (item 4a) on the base's five parameters, with as many done
# tasks as the base: not the base, and named by its protocol.
fixed = {"target_error": 0, "strain_max": 40}
proto = table([t for t in full if not t[2]]
              + [(q, s, fixed, "done", res(0.125), "fixed") for q in (1.0, 2.0, 1.05)
                 for s in (1, 2)])
check("systematics: a fixed-protocol condition is not taken for the base",
      "mu(2) - mu(1) = -0.010" in proto and row(proto, "strain_max 40, target_error 0") != "")
check("systematics: a run without a steady state left out and named",
      "Left out, no steady state found: task 12" in text and row(text, "particles 2000") == "")
check("systematics: a queued condition listed, not in the shifts",
      "### controller_gain 2" in text and row(text, "controller_gain 2") == "")
check("systematics: strain_steady_min (set by Q) does not split the base",
      text.count("### base") == 1 and "### strain_steady_min" not in text)
check("systematics: a file before schema 9 (tasks.inertial_number) gives the same table",
      table(full, "inertial_number").splitlines()[3:] == text.splitlines()[3:])
try:
    table(full, "inertia")
    check("systematics: a tasks table without the inertial number is refused", False)
except c.vocabulary.OldDatabase as e:
    check("systematics: a tasks table without the inertial number is refused",
          "no column inertial" in str(e))
text = table([t for t in full if t[2]])
check("systematics: without the base, says so and names the others",
      "The base condition has no task yet" in text and "### restitution 0.3" in text)
text = table([])
check("systematics: an empty database", "No task is done yet." in text)

# ---------------------------------------------------------------- sigma of one value
def fit(value, error, free):
    return {"q": 1.0, "value": value, "error": error, "free": free, "form": 0.5}


fits = {q: {} for q in c.QUANTITIES}
fits["mu"] = {c.qkey(1.0): fit(0.10, 0.003, 0.104), c.qkey(2.0): {**fit(0.09, 0.002, None),
                                                                  "q": 2.0}}
dd = c.Data(fits, [], [], None)
check("sigma: s and f = |free - fixed| in quadrature (not aggregate's wider form column)",
      abs(dd.at("mu", 1.0)[1] - 0.005) < 1e-12)
check("sigma: s alone without a free fit, and the value named",
      dd.at("mu", 2.0)[1] == 0.002 and dd.without_form() == [("mu", 2.0)])

# ---------------------------------------------------------------- the friction study's shape
def mus(pairs):  # {Q: (value, sigma, ...)} as friction_report.read_curves gives mu
    return {q: (v, e, e, None, 1.0, 4) for q, (v, e) in pairs.items()}


peak = mus({1.0: (0.10, 0.002), 1.05: (0.13, 0.002), 1.5: (0.12, 0.002), 3.0: (0.09, 0.002)})
check("friction shape: a peak inside above both ends at 2 sigma is non-monotonic, at its Q",
      fr.shape(peak)[0] == "non-monotonic, highest at Q = 1.05")
check("friction shape: its rise and fall", abs(fr.shape(peak)[1]["rise"][0] - 0.03) < 1e-12
      and abs(fr.shape(peak)[1]["fall"][0] - 0.04) < 1e-12)
check("friction shape: a peak within 2 sigma of an end is not non-monotonic",
      fr.shape(mus({1.0: (0.10, 0.002), 1.05: (0.104, 0.002), 3.0: (0.09, 0.002)}))[0]
      == "falling")
check("friction shape: the largest value at the last Q is rising",
      fr.shape(mus({1.0: (0.30, 0.01), 1.5: (0.35, 0.01), 3.0: (0.40, 0.01)}))[0] == "rising")
check("friction shape: ends equal within 0.010 at 2 sigma and no peak is flat",
      fr.shape(mus({1.0: (0.30, 0.001), 1.5: (0.301, 0.002), 3.0: (0.302, 0.001)}))[0]
      == "flat")
check("friction shape: large errors are not resolved",
      fr.shape(mus({1.0: (0.30, 0.05), 1.5: (0.35, 0.05), 3.0: (0.32, 0.05)}))[0]
      == "not resolved")
check("friction shape: fewer than 3 Q named as such, no sphere value named as such",
      fr.shape(mus({1.0: (0.3, 0.01), 2.0: (0.3, 0.01)}))[0] == "too few Q (2 of 3)"
      and fr.shape(mus({1.05: (0.3, 0.01), 1.5: (0.3, 0.01), 2.0: (0.3, 0.01)}))[0]
      == "no sphere value")
t = fr.paper_tests(peak)
check("friction: the paper's rise at 1.05 (greater) and no Q = 2 without a value",
      t["rise"][1] == R and "back" not in t)
t = fr.paper_tests(mus({1.0: (0.10, 0.002), 2.0: (0.095, 0.001)}))
check("friction: the return at Q = 2 equal within 0.010",
      t["back"][1] == R and abs(t["back"][0][0] + 0.005) < 1e-12)


# ---------------------------------------------------------------- RunParams{}'s defaults
# campaign_file.RUN_DEFAULTS against docs/reference/parameters.md (generated by `rodflow
# parameters`, a test checks it is that output): the scripts read no default of their own.
reference = {}
with open(os.path.join(c.REPO, "docs/reference/parameters.md")) as f:
    for line in f:
        cells = [x.strip() for x in line.split("|")]
        if len(cells) > 5 and cells[1].startswith("`"):
            reference[cells[1].strip("`")] = cells[4]
wrong = []
for key, value in c.RUN_DEFAULTS.items():
    name, v = ("seed", value[0]) if key == "seeds" else (key.replace("-", "_"), value)
    ref = reference.get(name)
    if not (ref == v if isinstance(v, str) else ref is not None and float(ref) == v):
        wrong.append((key, value, ref))
check(f"RUN_DEFAULTS are RunParams{{}}'s, as docs/reference/parameters.md gives them {wrong}",
      not wrong)

# ---------------------------------------------------------------- the page's description
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "study.toml")
    with open(path, "w") as f:
        f.write('name = "study"\ndescription = "two passes"\n[defaults]\nparticles = 300\n'
                'seeds = [1, 2]\nwarm-start = true\ntarget-error = 0.004\nstrain-average = 3\n'
                'strain-max = 50\nrestitution = 0.7\n[floors]\nstrain-average-rods = 3\n'
                '[repair]\nstop-reason = "max_strain_not_steady"\nstrain-max = 90\n'
                '[[pass]]\nname = "first"\ndescription = "spheres"\n[[pass.block]]\nq = 1\n'
                'log10-inertial = [-2, -3]\nstrain-steady-min = 5\n'
                '[[pass]]\nname = "second"\noptional = true\n[[pass.block]]\nq = [2, 3]\n'
                'log10-inertial = [-2]\nseeds = [4]\nstrain-max = 80\nstrain-steady-min = 20\n'
                'dissipation-map = true\n')
    camp = c.Campaign(path)
    text = c.describe_campaign(camp)
    for what, piece in [
            ("the run parameters, a set one among them", "N = 300, p_y = 0.001, e = 0.7,"),
            ("each pass's blocks with their seeds",
             "`first` (spheres): Q = 1 at I = 10^-2, 10^-3, seeds 1, 2; then `second` "
             "(optional): Q = 2, 3 at I = 10^-2, seed 4."),
            ("the stopping rule and a pass's own strain-max",
             "error of mu is at most 0.004, over at least strain 3, at most strain 50 in all; "
             "at most strain 80 in pass `second`"),
            ("the steady-state floors per Q",
             "no average before strain 5 (Q = 1) or 20 (Q = 2, 3) of a fresh packing"),
            ("maps, floors and repair", "dissipation maps at Q = 2, 3; the floors `[floors]` "
             "enforced (strain-average-rods 3; docs/verdicts.md); a run that stops with "
             "max_strain_not_steady is run again from a fresh packing with strain-max 90")]:
        check(f"campaign description: {what}", piece in text)
    check("campaign description: nothing of the paper campaign's own wording",
          "pass 5" not in text and "seed 1," not in text and "Q = 4" not in text)

    class Args:
        campaign_rel = "my/study.toml"
        out = str(c.REPO / "pages/study.md")
        figures_rel = "figs"
    check("report command: --markdown and --figures where not the defaults",
          c.report_command(Args) == "scripts/campaign_data.sh report my/study.toml"
          " --markdown pages/study.md --figures pages/figs")
    Args.out, Args.figures_rel = str(c.REPO / "docs/campaign.md"), "figures/paper"
    check("report command: neither at the defaults",
          c.report_command(Args) == "scripts/campaign_data.sh report my/study.toml")
    check("the database named by its path in the repository, a copy elsewhere by its name",
          c.db_text(str(c.REPO / "x/campaign.db")) == "`x/campaign.db`"
          and c.db_text(os.path.join(tmp, "c.db")) == "a copy of the campaign's database (`c.db`)")


def friction_page(rows):
    """friction_report.report on an in-memory database with the fixed (and free) fits of
    mu given as {(mu_p, Q): (value, error, free or None)}."""
    con = sqlite3.connect(":memory:")
    con.execute("create table curves (q, friction, quantity, fit, value, error, alpha, i_min, "
                "i_max, points, reduced_chi2)")
    con.execute("create table tasks (params_json, state)")
    for (mu_p, q), (v, e, free) in rows.items():
        con.execute("insert into curves values (?, ?, 'mu', 'fixed', ?, ?, 0.4, 3.1e-4, "
                    "0.0101, 4, 1.0)", (q, mu_p, v, e))
        if free is not None:
            con.execute("insert into curves values (?, ?, 'mu', 'free', ?, 0.01, 0.5, 3.1e-4, "
                        "0.0101, 4, 1.0)", (q, mu_p, free))
    return fr.report(con, "test")


page = friction_page({(0.5, 1.0): (0.40, 0.002, None), (0.5, 1.5): (0.35, 0.002, None),
                      (0.5, 3.0): (0.30, 0.002, None), (0.0, 1.0): (0.10, 0.002, 0.101),
                      (0.0, 1.05): (0.13, 0.002, 0.131), (0.0, 2.0): (0.09, 0.002, 0.091)})
row = [ln for ln in page.splitlines() if ln.startswith("| 0.5 | 1, 1.5, 3 |")]
check("friction page: the highest value at Q = 1 has no rise, shown as a dash",
      len(row) == 1 and "| falling | 1 | — (Q_max = 1) | 0.1000 ± 0.0028 (Q_last = 3) |" in row[0])
check("friction page: a value without a free fit marked † (statistical error alone)",
      "| 0.5 | 1 | 4 | 0.4000 ± 0.0020 † |" in page
      and "| 0 | 1 | 4 | 0.1000 ± 0.0022 |" in page)
check("friction page: mu's fit window and exponent stated",
      "mu's fits: alpha = 0.4 over 0.00031 <= I <= 0.0101." in page)
check("friction page: the reference judged over other Q than the study's, said so",
      "judged over its own Q (1, 1.05, 2), the frictional rows over theirs (so far 1, 1.5, 3 in all)" in page)
page = friction_page({(0.5, 1.0): (0.40, 0.002, None), (0.5, 3.0): (0.30, 0.002, None),
                      (0.5, 1.5): (0.45, 0.002, None)})
check("friction page: no reference, no note about it",
      "reference loaded beside" not in page and "| 0.5 | 1, 1.5, 3 | non-monotonic" in page)

print(f"{len(FAILED)} failed" if FAILED else "all passed")
sys.exit(1 if FAILED else 0)
