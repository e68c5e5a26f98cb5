#!/usr/bin/python3
"""Markdown report of the paper campaign (config/campaigns/nagy2017.toml) against Nagy et al. 2017.

Usage: campaign_report.py --db DB --out docs/campaign.md [--campaign config/campaigns/nagy2017.toml]
                          [--workdir paper-campaign/work]
                          [--maps-data docs/data/paper-campaign-maps.json]
                          [--figures-rel figures/paper] [--planned-tasks N]
(scripts/campaign_data.sh report FILE runs it.)

The campaign's grid (its Q, I, seeds, passes, N, target error and fit window)
is that of the campaign file (scripts/campaign_file.py reads it). Reads the SQLite store (tasks, results, the results_by_point view and the
curves table written by `rodflow aggregate`) and, where the work directory
is here, the dissipation maps of the per-task HDF5 files (else their rings
from --maps-data, which the maps read here are written to). Writes one
Markdown file: protocol, progress and provenance; every done task; the
quasi-static values; the CPU cost against the paper's fixed-strain
protocol; one row per statement of the paper's results section with
rodflow's numbers, the rule in short and the verdicts under its readings;
the figures that exist beside the output file.

The verdicts implement docs/verdicts.md, one rule per statement, under
reading A (the headline, which the tally counts) and reading B where the
paper's wording allows two: "reproduced", "not reproduced", "not resolved
(error too large)", or "not yet run" where the data the rule needs are
missing. Nothing is estimated where data are missing. Needs Debian's
python3-numpy (and python3-h5py for the maps).
"""
import argparse
import collections
import importlib.util
import json
import math
import os
import pathlib
import sqlite3
import sys

import numpy as np

from campaign_file import RUN_DEFAULTS, Campaign
from output_files import MAP_KEYS, MapsDataError, first_cap_ring, load_maps_data, task_map
import vocabulary

REPO = pathlib.Path(__file__).resolve().parent.parent

# The campaign's grid, from its campaign file (--campaign): filled by main.
CAMPAIGN = None
CAMPAIGN_QS = []        # the Q that run at every I of the file
CAMPAIGN_LOG10_I = []   # every log10 I of the file, from the highest down
EXTRA_POINTS = []       # the (Q, log10 I) of the other Q (Q = 4 at the three higher I)
OPTIONAL_TASKS = set()  # the (Q, log10 I, seed) that only the optional passes add
OPTIONAL_QS = []        # their Q, in file order
LOWEST_LOG10_I = -3.5   # the file's lowest I (the calibration check's row of its own)
# The Q of statement 15's turn "beyond Q ~ 2.5", in order.
BEYOND_QS = [2.0, 2.5, 3.0, 4.0]
MU_C_AIM = 0.005  # issue 11: "aim: error of mu_c <= 0.005 for every Q"
# aggregate's fixed-alpha fit needs this many I per Q.
FIT_MIN_POINTS = 3
# The paper's fixed protocol: strain before averaging (25 fresh, 10 warm) plus 5 averaged.
PAPER_STRAIN_FRESH, PAPER_STRAIN_WARM = 25.0 + 5.0, 10.0 + 5.0

# The quantities with a quasi-static fit: filled by main from the database's vocabulary.
QUANTITIES = []
QTY_LABEL = {"mu": "mu_c", "n1": "N1_c/p_y", "n2": "N2_c/p_y", "phi": "phi_c", "z": "Z_c"}

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_RESOLVED = "not resolved (error too large)"
NOT_YET_RUN = "not yet run"

FIGURES = [("quasistatic_vs_Q.png", "quasi-static values against Q"),
           ("rheology_vs_I.png", "mu, N1/p_y, N2/p_y against I, with the fits"),
           ("orientation.png", "orientation: theta_av and S against Q"),
           ("dissipation_maps.png", "dissipation maps on the particle surface"),
           ("dissipation_rings.png", "dissipation maps ring by ring, with the seeds' spread")]


# ---------------------------------------------------------------- formatting

def qkey(q):
    return round(float(q), 6)


def ikey(inertial):
    """The grid key of an inertial number: log10 I to 0.01."""
    return round(math.log10(inertial), 2)


def i_label(inertial):
    lg = math.log10(inertial)
    if abs(2 * lg - round(2 * lg)) < 1e-6:
        return f"10^{round(2 * lg) / 2:g}"
    return f"{inertial:.3g}"


def fmt(v, digits=4):
    if v is None or not math.isfinite(v):
        return "—"
    return f"{v:.{digits}g}"


def fmt_pm(v, e, sig=2):
    """v ± e with e to `sig` significant digits and v to the same decimal."""
    if v is None or not math.isfinite(v):
        return "—"
    if e is None or not math.isfinite(e) or e <= 0:
        return f"{v:.4g}"
    decimals = max(0, sig - 1 - math.floor(math.log10(e)))
    return f"{v:.{decimals}f} ± {e:.{decimals}f}"


def md_cell(text):
    """Text for a Markdown table cell: pipes escaped."""
    return text.replace("|", "\\|")


def fmt_q(q):
    return f"{q:g}"


def join_qs(qs):
    return ", ".join(fmt_q(q) for q in qs) if qs else "none"


# ---------------------------------------------------------------- reading

def table_exists(con, name):
    return con.execute("select 1 from sqlite_master where name = ?", (name,)).fetchone() is not None


def read_tasks(con):
    rows = con.execute(f"select id, q, {vocabulary.tasks_inertial(con)}, seed, params_json, "
                       "state, parent_id from tasks order by id").fetchall()
    tasks = []
    for tid, q, inertial, seed, params_json, state, parent in rows:
        try:
            params = json.loads(params_json)
        except (TypeError, ValueError):
            params = {}
        tasks.append({"id": tid, "q": q, "i": inertial, "seed": seed, "params": params,
                      "state": state, "parent": parent})
    return tasks


RUN_COLS = ["strain_steady", "strain_total", "strain_averaged", "stop_reason", "cpu_seconds",
            "git_hash", "version", "host", "finished_at", "extra_json"]


def value_cols(con):
    """Every results column of the database's vocabulary with its _err."""
    return [c for q in vocabulary.result_quantities(con) for c in (q["column"], q["column"] + "_err")]


def read_results(con):
    """Done tasks joined with their results, by task id."""
    RESULT_COLS = value_cols(con) + RUN_COLS
    inertial = vocabulary.tasks_inertial(con)
    rows = con.execute(
        f"select t.id, t.q, t.{inertial}, t.seed, t.parent_id, t.params_json, t.params_hash, "
        + ", ".join("r." + c for c in RESULT_COLS)
        + " from results r join tasks t on t.id = r.task_id where t.state = 'done' "
          f"order by t.q, t.{inertial} desc, t.seed, t.id").fetchall()
    out = []
    for row in rows:
        d = dict(zip(["id", "q", "i", "seed", "parent", "params_json", "hash"] + RESULT_COLS, row))
        try:
            d["params"] = json.loads(d.pop("params_json") or "{}")
        except ValueError:
            d["params"] = {}
        try:
            d["extra"] = json.loads(d.pop("extra_json") or "{}")
        except ValueError:
            d["extra"] = {}
        out.append(d)
    return out


def read_points(con):
    """One row per (Q, I), seeds averaged, runs with a steady state only."""
    names = [q["column"] for q in vocabulary.result_quantities(con)]
    cols = ["q", "i", "seeds"] + [c for n in names for c in (n, n + "_err")]
    # As the results_by_point view, without the runs that never found a
    # steady state (aggregate leaves them out too).
    agg = ", ".join(f"avg(r.{c}), sqrt(sum(r.{c}_err * r.{c}_err)) / count(r.{c})" for c in names)
    inertial = vocabulary.tasks_inertial(con)
    rows = con.execute(
        f"select t.q, t.{inertial}, count(*), {agg} from results r "
        "join tasks t on t.id = r.task_id "
        "where coalesce(r.stop_reason, '') != 'max_strain_not_steady' "
        f"group by t.q, t.{inertial} order by t.q, t.{inertial}").fetchall()
    return [dict(zip(cols, r)) for r in rows]


def read_curves(con):
    """Fixed-alpha fits: {quantity: {qkey: row}}."""
    fits = {qty: {} for qty in QUANTITIES}
    if not table_exists(con, "curves"):
        return fits
    base = "select q, quantity, value, error, alpha, i_min, i_max, points, reduced_chi2"
    for extra in (", form_systematic from curves where fit = 'fixed' and friction = 0",  # schema 8
                  ", form_systematic from curves where fit = 'fixed'",  # schema 7
                  ", null from curves where fit = 'fixed'"):
        try:
            rows = con.execute(base + extra + " order by q").fetchall()
            break
        except sqlite3.OperationalError:
            continue
    for q, qty, value, error, alpha, i_min, i_max, points, chi2, form in rows:
        if qty in fits and value is not None and error is not None:
            fits[qty][qkey(q)] = {"q": q, "value": value, "error": error, "alpha": alpha,
                                  "i_min": i_min, "i_max": i_max, "points": points,
                                  "chi2": chi2, "form": form, "free": None}
    # The free-alpha fits' values, for the verdicts' f = |y_c(free) - y_c(fixed)|.
    for where in ("fit = 'free' and friction = 0", "fit = 'free'"):
        try:
            free = con.execute(f"select q, quantity, value from curves where {where}").fetchall()
            break
        except sqlite3.OperationalError:
            free = []
    for q, qty, value in free:
        if qty in fits and qkey(q) in fits[qty] and value is not None:
            fits[qty][qkey(q)]["free"] = value
    return fits


def band_and_cap(rings):
    """Mean dissipated power per unit area over the band rings and over the cap rings, or
    None when the map has no band rings or no ring areas (a file from before ring_area
    with no committed row: read_maps names it); {"empty": True} for a map that holds
    nothing."""
    if "ring_area" not in rings:
        return None
    dens = np.array(rings["power_density"])
    cap = first_cap_ring(rings["ring_lower"])
    areas = np.array(rings["ring_area"])
    if cap == 0 or areas[:cap].sum() <= 0:
        return None
    if not dens.sum() > 0:
        # A run that stopped right after its map was restarted (before 31fcff4)
        # wrote an empty one.
        return {"empty": True}
    band_mean = float((dens[:cap] * areas[:cap]).sum() / areas[:cap].sum())
    cap_mean = float((dens[cap:] * areas[cap:]).sum() / areas[cap:].sum())
    return {"band": band_mean, "cap": cap_mean}


def write_maps_data(path, rows):
    """Write the maps data file atomically (a temporary file, then a rename)."""
    rows = sorted(rows, key=lambda row: (row["q"], -row["inertial"], row["seed"],
                                         row["params_hash"]))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"about": "rings of the paper campaign's dissipation maps (mean power per "
                            "unit area) and theta distributions, from the tasks' output.h5, by "
                            "params_hash; written by scripts/campaign_report.py, read by it and "
                            "by scripts/plot_campaign.py where the HDF5 files are not",
                   "maps": rows}, f, indent=0)
        f.write("\n")
    os.replace(tmp, path)


def task_rings(results, workdir, committed):
    """[(result, rings or None)] for the done tasks with Q > 1 (output_files.task_map:
    the task's output.h5 where it is here, the committed row filling what it lacks)."""
    have_h5 = (bool(workdir) and os.path.isdir(workdir)
               and importlib.util.find_spec("h5py") is not None)
    h5py = importlib.import_module("h5py") if have_h5 else None
    out = [(r, task_map(workdir, r["id"], r.get("hash"), h5py, committed))
           for r in results if r["q"] > 1.0]
    return out, have_h5


def update_maps_data(path, pairs, committed):
    """The data file with every map read here; its other rows (tasks not done here, or
    whose files are not here) kept."""
    rows = dict(committed)
    for r, rings in pairs:
        if rings is not None:
            rows[r["hash"]] = {"params_hash": r["hash"], "q": r["q"], "inertial": r["i"],
                               "seed": r["seed"],
                               **{k: rings[k] for k in MAP_KEYS if k in rings}}
    if rows != committed:
        write_maps_data(path, rows.values())


def read_maps(results, workdir, maps_data_path=None):
    """Maps of the done tasks, {(qkey, ikey): {"q", "i", "band", "cap", "ratios", "tasks"}}
    (band and cap averaged over the runs, ratios: each run's band/cap), and a note on what is missing. A task's rings come from its output.h5 under
    workdir where that is here, else from the committed data file (maps_data_path, which
    is then written again with every map read here: a report on another machine, without
    the HDF5 files, still has the maps)."""
    committed = load_maps_data(maps_data_path)
    pairs, have_h5 = task_rings(results, workdir, committed)
    if maps_data_path:
        update_maps_data(maps_data_path, pairs, committed)
    acc = collections.defaultdict(list)
    empty, unread, no_area = [], [], []
    for r, rings in pairs:
        m = band_and_cap(rings) if rings is not None else None
        if rings is not None and "ring_area" not in rings:
            no_area.append(r)
        if rings is None and r["params"].get("dissipation_map") and ikey(r["i"]) == MAP_LOG10_I:
            unread.append(r)
        if m is None:
            continue
        if m.get("empty"):
            empty.append(r)
        else:
            acc[(qkey(r["q"]), ikey(r["i"]))].append((r, m))
    maps = {}
    for key, items in acc.items():
        maps[key] = {"q": items[0][0]["q"], "i": items[0][0]["i"],
                     "band": float(np.mean([m["band"] for _, m in items])),
                     "cap": float(np.mean([m["cap"] for _, m in items])),
                     "ratios": [m["band"] / m["cap"] for _, m in items if m["cap"] > 0],
                     "tasks": [r["id"] for r, _ in items]}
    notes = []
    if not maps:
        notes.append("no dissipation map in the HDF5 files under `" + str(workdir) + "`" if have_h5
                     else "the HDF5 files are not readable here (work directory `" + str(workdir)
                     + "` missing, or python3-h5py) and the data file has no map")
    if unread:
        notes.append("maps at I = 10^-3.5 neither in an HDF5 file here nor in the data file: "
                     + ", ".join(f"task {r['id']} (Q = {fmt_q(r['q'])}, seed {r['seed']})"
                                 for r in unread))
    if no_area:
        notes.append("maps left out because their output.h5 predates dissipation/ring_area "
                     "and the data file has no row for them (rerun the task, or the report "
                     "where its row was written): " + ", ".join(
                         f"task {r['id']} (Q = {fmt_q(r['q'])}, I = {i_label(r['i'])}, "
                         f"seed {r['seed']})" for r in no_area))
    if empty:
        notes.append("empty maps left out (runs stopped right after their map was restarted, "
                     "before 31fcff4): " + ", ".join(
                         f"task {r['id']} (Q = {fmt_q(r['q'])}, I = {i_label(r['i'])}, "
                         f"seed {r['seed']})" for r in empty))
    return maps, "; ".join(notes) or None


# ---------------------------------------------------------------- statistics
# The tests of docs/verdicts.md ("Definitions"). A value is (value, sigma); sigma
# is sqrt(s^2 + f^2) (Data.at), or s where no free fit was made.

def comb(*errors):
    return math.sqrt(sum(e * e for e in errors))


def all_of(*verdicts):
    """Several conditions: reproduced when every one is, not reproduced when any is not,
    not resolved otherwise (docs/verdicts.md)."""
    if NOT_REPRODUCED in verdicts:
        return NOT_REPRODUCED
    if all(v == REPRODUCED for v in verdicts):
        return REPRODUCED
    return NOT_RESOLVED


def greater(a, b):
    """The claim a > b, each (value, sigma), d = a - b: reproduced when d > 2 sigma, not
    reproduced when d < -2 sigma, not resolved otherwise."""
    d, s = a[0] - b[0], comb(a[1], b[1])
    if d > 2 * s:
        return REPRODUCED
    if d < -2 * s:
        return NOT_REPRODUCED
    return NOT_RESOLVED


def equal_within(d, tol):
    """The claim |d| <= tol, d = (value, sigma), an equivalence test: reproduced when
    |d| + 2 sigma <= tol, not reproduced when |d| - 2 sigma > tol, not resolved otherwise
    (a large error never passes)."""
    v, s = abs(d[0]), d[1]
    if v + 2 * s <= tol:
        return REPRODUCED
    if v - 2 * s > tol:
        return NOT_REPRODUCED
    return NOT_RESOLVED


def in_range(x, lo, hi):
    """The claim lo <= x <= hi, x = (value, sigma): reproduced when the whole 2-sigma
    interval is inside the range, not reproduced when it lies wholly outside, not
    resolved otherwise."""
    v, s = x
    if v - 2 * s >= lo and v + 2 * s <= hi:
        return REPRODUCED
    if v + 2 * s < lo or v - 2 * s > hi:
        return NOT_REPRODUCED
    return NOT_RESOLVED


def chi2_limit(dof):
    """The 97.7 % (2-sigma) quantile of chi2 with `dof` degrees of freedom
    (Wilson-Hilferty)."""
    k = float(dof)
    return k * (1.0 - 2.0 / (9.0 * k) + 2.0 * math.sqrt(2.0 / (9.0 * k))) ** 3


LINE_DEV = 0.10   # reading B of "close to a line": no value off by more than 10 % of the range


def linear_fit(xs, ys, es):
    """The weighted straight line y = a + b x through values with errors: the slope b
    and its error (scaled by sqrt(chi2/dof) where that exceeds 1, as `rodflow aggregate`
    scales its fits), chi2 and its 97.7 % quantile (reading A of "close to a line"), and
    the largest distance of a value from the unweighted line over the range of the
    values (reading B)."""
    x, y = np.asarray(xs, float), np.asarray(ys, float)
    e = np.asarray([v if v and v > 0 else 1e-12 for v in es], float)
    w = 1.0 / e ** 2
    s, sx, sy = w.sum(), (w * x).sum(), (w * y).sum()
    sxx, sxy = (w * x * x).sum(), (w * x * y).sum()
    det = s * sxx - sx * sx
    b = (s * sxy - sx * sy) / det
    a = (sy - b * sx) / s
    chi2 = float((w * (y - a - b * x) ** 2).sum())
    dof = len(x) - 2
    red = chi2 / dof if dof > 0 else float("nan")
    b_err = math.sqrt(s / det) * (math.sqrt(red) if dof > 0 and red > 1 else 1.0)
    slope_u, icpt_u = np.polyfit(x, y, 1)
    span = float(y.max() - y.min())
    dev = float(np.abs(y - icpt_u - slope_u * x).max() / span) if span > 0 else 0.0
    limit = chi2_limit(dof) if dof >= 1 else float("nan")
    return {"slope": (float(b), b_err), "chi2": chi2, "dof": dof, "chi2_limit": limit,
            "dev": dev,
            "close_a": REPRODUCED if dof >= 1 and chi2 <= limit else NOT_REPRODUCED,
            "close_b": REPRODUCED if dof >= 1 and dev <= LINE_DEV else NOT_REPRODUCED}


def line_text(fit):
    return (f"chi2 {fit['chi2']:.3g} for {fit['dof']} dof (97.7 % quantile "
            f"{fit['chi2_limit']:.3g}), largest deviation from the unweighted line "
            f"{100 * fit['dev']:.0f} % of the range")


def seed_mean(rows, col):
    """The seeds' mean of a result column with its standard error: for n >= 2 seeds the
    larger of the seeds' sd/sqrt(n) and the rms of the runs' own errors over sqrt(n), for
    one seed its own error; (None, None, 0) without a finite value."""
    pairs = [(r[col], r.get(col + "_err")) for r in rows
             if r.get(col) is not None and math.isfinite(r[col])]
    n = len(pairs)
    if not n:
        return None, None, 0
    vals = [v for v, _ in pairs]
    errs = [e for _, e in pairs if e is not None and math.isfinite(e)]
    mean = sum(vals) / n
    rms = math.sqrt(sum(e * e for e in errs) / len(errs)) if errs else 0.0
    if n == 1:
        return mean, rms, 1
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1))
    return mean, max(sd, rms) / math.sqrt(n), n


# ---------------------------------------------------------------- the data for verdicts

# docs/verdicts.md's grid (4 at I >= 10^-3 only): the rules' Q, fixed in advance.
GRID_QS = [1.0, 1.01, 1.02, 1.05, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0]


def form_of(f):
    """The verdicts' form systematic of a fixed fit, |y_c(alpha free) - y_c(alpha fixed)|,
    or None without a free fit."""
    return abs(f["free"] - f["value"]) if f.get("free") is not None else None


class Data:
    def __init__(self, fits, points, maps, maps_note, results=()):
        self.fits, self.points, self.maps, self.maps_note = fits, points, maps, maps_note
        # The runs that found a steady state, by (qkey, ikey), for the seeds' means.
        self.by_point = steady_points(results)

    def qs(self, qty):
        return sorted(self.fits[qty])

    def at(self, qty, q):
        """(value, sigma) of a quasi-static value, or None: sigma = sqrt(s^2 + f^2), the
        fit's statistical error s and the form systematic f = |y_c(alpha free) -
        y_c(alpha fixed)| (docs/verdicts.md), or s alone where no free fit was made."""
        f = self.fits[qty].get(qkey(q))
        if not f:
            return None
        form = form_of(f)
        return (f["value"], comb(f["error"], form) if form is not None else f["error"])

    def without_form(self):
        """The (quantity, Q) whose sigma is s alone (no free fit: too few I)."""
        return [(qty, f["q"]) for qty in self.fits for f in self.fits[qty].values()
                if form_of(f) is None]

    def series(self, qty, lo=-math.inf, hi=math.inf):
        return [(q, self.at(qty, q)) for q in self.qs(qty) if lo - 1e-9 <= q <= hi + 1e-9]

    def lacking(self, qty, qs):
        """The Q of `qs` without a fitted value of qty."""
        return [q for q in qs if not self.at(qty, q)]

    def point(self, q, log10_i, col):
        """The seeds' mean (value, error, n) of a result column at (Q, I), or None."""
        v, e, n = seed_mean(self.by_point.get((qkey(q), log10_i), []), col)
        return (v, e, n) if n else None


def missing(qty, qs, d):
    return (f"needs {QTY_LABEL[qty]} at Q = {join_qs(sorted(d.lacking(qty, qs)))}; fitted so far: "
            f"Q = {join_qs(d.qs(qty))}")


def pm(x):
    return fmt_pm(x[0], x[1])


def grid(lo=-math.inf, hi=math.inf, lo_open=False):
    return [q for q in GRID_QS if (q > lo + 1e-9 if lo_open else q >= lo - 1e-9) and q <= hi + 1e-9]


def listing(d, qty, qs):
    return ", ".join(f"{fmt_q(q)}: {pm(d.at(qty, q))}" for q in qs if d.at(qty, q))


# ---------------------------------------------------------------- one verdict per statement
# Each implements its statement of docs/verdicts.md and returns (rodflow's numbers as
# text, the rule in short, the verdict under reading A, the verdict under reading B or
# None where the statement has one reading).

def mu_peak_reading(d, window):
    """Statement 1 for one window W: (verdict, text)."""
    mu1, mu25 = d.at("mu", 1.0), d.at("mu", 2.5)
    qp = max(window, key=lambda q: d.at("mu", q)[0])
    peak = d.at("mu", qp)
    above = [q for q, x in d.series("mu") if qkey(q) not in {qkey(w) for w in window}
             and greater(x, peak) == REPRODUCED]
    rise = (peak[0] - mu1[0]) / (qp - 1.0)
    fall = (peak[0] - mu25[0]) / (2.5 - qp)
    verdict = all_of(greater(peak, mu1), NOT_REPRODUCED if above else REPRODUCED,
                     greater(peak, mu25), REPRODUCED if rise > fall else NOT_REPRODUCED)
    text = (f"Q_p = {fmt_q(qp)}, mu_c(Q_p) - mu_c(1) = {pm((peak[0] - mu1[0], comb(peak[1], mu1[1])))}"
            f", mu_c(Q_p) - mu_c(2.5) = {pm((peak[0] - mu25[0], comb(peak[1], mu25[1])))}, "
            f"rise {rise:.3g} per unit Q, fall {fall:.3g}"
            + (f", Q = {join_qs(above)} above mu_c(Q_p) at 2σ" if above else
               ", no Q outside W above it at 2σ"))
    return verdict, text


def v_mu_peak(d):
    win_a, win_b = [1.02, 1.05, 1.1], [1.05]
    rule = ("W = {1.02, 1.05, 1.1} (B: {1.05}), Q_p the largest mu_c of W: mu_c(Q_p) > "
            "mu_c(1) and > mu_c(2.5) at 2σ, no Q outside W above mu_c(Q_p) at 2σ, rise per "
            "unit Q from 1 to Q_p > fall from Q_p to 2.5")
    need = [1.0, 2.5] + win_a
    if d.lacking("mu", need):
        return missing("mu", need, d), rule, NOT_YET_RUN, NOT_YET_RUN
    va, ta = mu_peak_reading(d, win_a)
    vb, tb = mu_peak_reading(d, win_b)
    text = (f"mu_c: {listing(d, 'mu', d.qs('mu'))}. A: {ta}. B: {tb}")
    return text, rule, va, vb


MU_BACK_TOL = 0.010   # a tenth of the literature's mu_c of frictionless spheres (0.10)


def mu_back_points(d):
    """mu(2) - mu(1) at each I of the grid, from the seeds' means: the diagnostic."""
    parts = []
    for li in CAMPAIGN_LOG10_I:
        a, b = d.point(2.0, li, "mu"), d.point(1.0, li, "mu")
        if a and b:
            parts.append(f"10^{li:g}: {pm((a[0] - b[0], comb(a[1], b[1])))} "
                         f"({a[2]} and {b[2]} seeds)")
        else:
            parts.append(f"10^{li:g}: not yet run")
    return "; ".join(parts)


def v_mu_back(d):
    rule = (f"A: mu_c(2) equal to mu_c(1) within T = {MU_BACK_TOL:g} (|d| + 2σ <= T); "
            "B: mu_c(1.5) > mu_c(1) > mu_c(2.5) at 2σ (the crossing between 1.5 and 2.5)")
    mu1, mu2, mu15, mu25 = (d.at("mu", q) for q in (1.0, 2.0, 1.5, 2.5))
    parts, va, vb = [], NOT_YET_RUN, NOT_YET_RUN
    if mu1 and mu2:
        diff = (mu2[0] - mu1[0], comb(mu1[1], mu2[1]))
        stat = comb(d.fits["mu"][qkey(1.0)]["error"], d.fits["mu"][qkey(2.0)]["error"])
        parts.append(f"mu_c(2) = {pm(mu2)}, mu_c(1) = {pm(mu1)}: mu_c(2) - mu_c(1) = {pm(diff)}"
                     + (f" (statistical alone: ± {stat:.2g})" if stat < diff[1] else ""))
        va = equal_within(diff, MU_BACK_TOL)
    else:
        parts.append(missing("mu", [1.0, 2.0], d))
    if mu1 and mu15 and mu25:
        parts.append(f"mu_c(1.5) - mu_c(1) = {pm((mu15[0] - mu1[0], comb(mu15[1], mu1[1])))}, "
                     f"mu_c(1) - mu_c(2.5) = {pm((mu1[0] - mu25[0], comb(mu1[1], mu25[1])))}")
        vb = all_of(greater(mu15, mu1), greater(mu1, mu25))
    else:
        parts.append("B " + missing("mu", [1.0, 1.5, 2.5], d))
    parts.append("diagnostic (no verdict), mu(2) - mu(1) at the points, seeds' means: "
                 + mu_back_points(d))
    return "; ".join(parts), rule, va, vb


N1_ZERO_TOL = 0.01   # the paper resolves 1 % of p_y (it reports N2_c/p_y of 1 % as non-zero)


def v_n1_sphere(d):
    rule = f"A: |N1_c(1)| + 2σ <= {N1_ZERO_TOL:g} (equal to 0 within T); B: |N1_c(1)| <= 2σ"
    x = d.at("n1", 1.0)
    if not x:
        return missing("n1", [1.0], d), rule, NOT_YET_RUN, NOT_YET_RUN
    vb = REPRODUCED if abs(x[0]) <= 2 * x[1] else NOT_REPRODUCED
    return (f"N1_c(1)/p_y = {pm(x)} ({abs(x[0]) / x[1]:.2g}σ from 0)" if x[1] > 0
            else f"N1_c(1)/p_y = {pm(x)}"), rule, equal_within(x, N1_ZERO_TOL), vb


def v_n1_linear(d):
    qs = grid(1.0, 2.5)
    rule = ("Q = 1 ... 2.5 (every grid Q): weighted line's slope > 0 at 2σ; close: A chi2 <= "
            "its 97.7 % quantile, B every value within 10 % of the range of the unweighted line")
    if d.lacking("n1", qs):
        return missing("n1", qs, d), rule, NOT_YET_RUN, NOT_YET_RUN
    ser = [(q, d.at("n1", q)) for q in qs]
    fit = linear_fit([q for q, _ in ser], [x[0] for _, x in ser], [x[1] for _, x in ser])
    rises = greater(fit["slope"], (0.0, 0.0))
    text = (f"slope {pm(fit['slope'])} per unit Q over Q = {join_qs(qs)}, {line_text(fit)}")
    return text, rule, all_of(rises, fit["close_a"]), all_of(rises, fit["close_b"])


def v_n2_negative(d):
    qs = grid(1.0, lo_open=True)
    rule = ("every grid Q > 1; A: none > 0 at 2σ and the error-weighted mean < 0 at 2σ; "
            "B: every Q < 0 at 2σ (any > 0 at 2σ: N)")
    if d.lacking("n2", qs):
        return missing("n2", qs, d), rule, NOT_YET_RUN, NOT_YET_RUN
    ser = [(q, d.at("n2", q)) for q in qs]
    pos = [q for q, x in ser if x[0] - 2 * x[1] > 0]
    neg = [q for q, x in ser if x[0] + 2 * x[1] < 0]
    w = [1.0 / max(x[1], 1e-12) ** 2 for _, x in ser]
    mean = (sum(wi * x[0] for wi, (_, x) in zip(w, ser)) / sum(w), 1.0 / math.sqrt(sum(w)))
    va = NOT_REPRODUCED if pos else (REPRODUCED if mean[0] + 2 * mean[1] < 0 else NOT_RESOLVED)
    vb = NOT_REPRODUCED if pos else (REPRODUCED if len(neg) == len(ser) else NOT_RESOLVED)
    text = (f"weighted mean over Q = {join_qs(qs)}: {pm(mean)}; {len(neg)} of {len(ser)} Q below 0 "
            f"at 2σ, above 0 at 2σ: {join_qs(pos)}"
            + (f", neither: {join_qs([q for q in qs if q not in neg and q not in pos])}"
               if len(neg) + len(pos) < len(ser) else "")
            + f"; {listing(d, 'n2', qs)}")
    return text, rule, va, vb


def n2_ratio(d, qs):
    """R = sum N1_c / sum |N2_c| over qs with its error propagated from the sums."""
    n1, n2 = [d.at("n1", q) for q in qs], [d.at("n2", q) for q in qs]
    s1, s2 = sum(x[0] for x in n1), sum(abs(x[0]) for x in n2)
    e1, e2 = comb(*[x[1] for x in n1]), comb(*[x[1] for x in n2])
    if s1 == 0 or s2 == 0:
        return None
    ratio = s1 / s2
    return ratio, abs(ratio) * math.sqrt((e1 / s1) ** 2 + (e2 / s2) ** 2)


def v_n2_ratio(d):
    qs_a, qs_b = grid(1.0, 2.5, lo_open=True), grid(1.5, 2.5)
    rule = "R = Σ N1_c / Σ |N2_c| in range [2, 3] (2σ inside); A: Q in (1, 2.5]; B: Q in [1.5, 2.5]"
    lack = sorted(set(d.lacking("n1", qs_a)) | set(d.lacking("n2", qs_a)))
    if lack:
        return (f"needs N1_c and N2_c at Q = {join_qs(lack)}", rule, NOT_YET_RUN, NOT_YET_RUN)
    ra, rb = n2_ratio(d, qs_a), n2_ratio(d, qs_b)
    per_q = ", ".join(f"{fmt_q(q)}: {d.at('n1', q)[0] / abs(d.at('n2', q)[0]):.2g}"
                      if d.at("n2", q)[0] else f"{fmt_q(q)}: —" for q in qs_a)
    text = (f"A: R = {pm(ra) if ra else '—'} (Q = {join_qs(qs_a)}); "
            f"B: R = {pm(rb) if rb else '—'} (Q = {join_qs(qs_b)}); per Q: {per_q}")
    return (text, rule, in_range(ra, 2.0, 3.0) if ra else NOT_RESOLVED,
            in_range(rb, 2.0, 3.0) if rb else NOT_RESOLVED)


def v_n2_sphere(d):
    rule = "A: N2_c(1)/p_y in range [-0.015, -0.005]; B: |N2_c(1)|/p_y in range [0.005, 0.02]"
    x = d.at("n2", 1.0)
    if not x:
        return missing("n2", [1.0], d), rule, NOT_YET_RUN, NOT_YET_RUN
    return (f"N2_c(1)/p_y = {pm(x)} ({100 * x[0]:.1f} ± {100 * x[1]:.1f} % of p_y)", rule,
            in_range(x, -0.015, -0.005), in_range((abs(x[0]), x[1]), 0.005, 0.02))


N2_STRONG = 0.01   # a change as large as the sphere's N2_c itself (1 % of p_y)


def v_n2_near_one(d):
    qs = [1.0, 1.01, 1.02, 1.05, 1.1]
    rule = (f"Q = 1 ... 1.1; A: some pair differs at 2σ and by >= {N2_STRONG:g} (N: every pair's "
            f"|d| + 2σ < {N2_STRONG:g}); B: |N2_c(1.1) - N2_c(1)|/0.1 > "
            "|N2_c(2.5) - N2_c(1.1)|/1.4 at 2σ")
    if d.lacking("n2", qs):
        return missing("n2", qs, d), rule, NOT_YET_RUN, NOT_YET_RUN
    ser = [(q, d.at("n2", q)) for q in qs]
    pairs = [(qa, qb, (b[0] - a[0], comb(a[1], b[1])))
             for k, (qa, a) in enumerate(ser) for qb, b in ser[k + 1:]]
    qa, qb, big = max(pairs, key=lambda t: abs(t[2][0]) - 2 * t[2][1])
    if any(abs(x[0]) > 2 * x[1] and abs(x[0]) >= N2_STRONG for _, _, x in pairs):
        va = REPRODUCED
    elif all(abs(x[0]) + 2 * x[1] < N2_STRONG for _, _, x in pairs):
        va = NOT_REPRODUCED
    else:
        va = NOT_RESOLVED
    text = (f"{listing(d, 'n2', qs)}; A: the most significant change N2_c({fmt_q(qb)}) - "
            f"N2_c({fmt_q(qa)}) = {pm(big)}")
    n1, n11, n25 = d.at("n2", 1.0), d.at("n2", 1.1), d.at("n2", 2.5)
    vb = NOT_YET_RUN
    if n25:
        near = (abs(n11[0] - n1[0]) / 0.1, comb(n11[1], n1[1]) / 0.1)
        far = (abs(n25[0] - n11[0]) / 1.4, comb(n25[1], n11[1]) / 1.4)
        vb = greater(near, far)
        text += f"; B: rate near spheres {pm(near)}, over the rods {pm(far)} per unit Q"
    else:
        text += "; B " + missing("n2", [2.5], d)
    return text, rule, va, vb


def v_phi_max(d):
    qs = grid(1.0, 2.5)
    rule = ("every grid Q in [1, 2.5], Q_m the largest phi_c: Q_m inside (1, 2.5), phi_c(Q_m) > "
            "phi_c(1) and > phi_c(2.5) at 2σ, rise per unit Q from 1 to Q_m > fall from Q_m "
            "to 2.5; one reading")
    if d.lacking("phi", qs):
        return missing("phi", qs, d), rule, NOT_YET_RUN, None
    ser = [(q, d.at("phi", q)) for q in qs]
    qm, top = max(ser, key=lambda t: t[1][0])
    first, last = ser[0][1], ser[-1][1]
    text = listing(d, "phi", qs)
    if qm in (qs[0], qs[-1]):
        others = [x for q, x in ser if q != qm]
        text += f"; maximum at the end Q = {fmt_q(qm)}"
        above_all = all(greater(top, x) == REPRODUCED for x in others)
        return text, rule, NOT_REPRODUCED if above_all else NOT_RESOLVED, None
    rise = (top[0] - first[0]) / (qm - 1.0)
    fall = (top[0] - last[0]) / (2.5 - qm)
    text += (f"; Q_m = {fmt_q(qm)}: phi_c(Q_m) - phi_c(1) = "
             f"{pm((top[0] - first[0], comb(top[1], first[1])))}, phi_c(Q_m) - phi_c(2.5) = "
             f"{pm((top[0] - last[0], comb(top[1], last[1])))}; rise {rise:.3g} per unit Q, "
             f"fall {fall:.3g}")
    return text, rule, all_of(greater(top, first), greater(top, last),
                              REPRODUCED if rise > fall else NOT_REPRODUCED), None


def z_sphere_reading(x, hi):
    v, e = x
    if v + 2 * e < 6.0 or v - 2 * e > hi:
        return NOT_REPRODUCED
    if v - 2 * e > 6.0 and v + 2 * e <= hi:
        return REPRODUCED
    return NOT_RESOLVED


def v_z_sphere(d):
    rule = "Z_c(1) > 6 at 2σ and Z_c(1) + 2σ <= 6.5 (B: 6.3)"
    x = d.at("z", 1.0)
    if not x:
        return missing("z", [1.0], d), rule, NOT_YET_RUN, NOT_YET_RUN
    return (f"Z_c(1) = {pm(x)}: 2σ interval [{x[0] - 2 * x[1]:.3f}, {x[0] + 2 * x[1]:.3f}]", rule,
            z_sphere_reading(x, 6.5), z_sphere_reading(x, 6.3))


Z_WINDOW = [1.5, 2.0, 2.5]   # "around Q = 1.8": its grid neighbours and the next
Z_FLAT = 0.25                # flat: the spread over W at most a quarter of the rise


def z_max_reading(d, qp):
    """Statement 11 with the peak at qp: (verdict, text). Outside the peak's window
    (W for reading A, {2} for reading B) no Q may be above it at 2 sigma."""
    peak_window = Z_WINDOW if qp is None else [qp]
    if qp is None:
        qp = max(Z_WINDOW, key=lambda q: d.at("z", q)[0])
    z1, peak = d.at("z", 1.0), d.at("z", qp)
    hi_q = max(Z_WINDOW, key=lambda q: d.at("z", q)[0])
    lo_q = min(Z_WINDOW, key=lambda q: d.at("z", q)[0])
    hi, lo = d.at("z", hi_q), d.at("z", lo_q)
    spread = (hi[0] - lo[0], comb(hi[1], lo[1]))
    rise = peak[0] - z1[0]
    above = [q for q, x in d.series("z") if qkey(q) not in {qkey(w) for w in peak_window}
             and greater(x, peak) == REPRODUCED]
    flat = REPRODUCED if spread[0] <= Z_FLAT * rise or spread[0] <= 2 * spread[1] else NOT_REPRODUCED
    verdict = all_of(greater(peak, z1), NOT_REPRODUCED if above else REPRODUCED, flat)
    text = (f"Q_p = {fmt_q(qp)}, rise Z_c(Q_p) - Z_c(1) = {pm((rise, comb(peak[1], z1[1])))}"
            + (f", Q = {join_qs(above)} above it at 2σ" if above else "")
            + f", spread over W {pm(spread)} ({'flat' if flat == REPRODUCED else 'not flat'})")
    return verdict, text


def v_z_max(d):
    rule = ("W = {1.5, 2, 2.5}, Q_p the largest Z_c of W (B: Q_p = 2): Z_c(Q_p) > Z_c(1) at "
            "2σ, no Q outside W (B: no other Q) above Z_c(Q_p) at 2σ, flat: max - min over W "
            "<= a quarter of the rise or within 2σ")
    need = [1.0] + Z_WINDOW
    if d.lacking("z", need):
        return missing("z", need, d), rule, NOT_YET_RUN, NOT_YET_RUN
    va, ta = z_max_reading(d, None)
    vb, tb = z_max_reading(d, 2.0)
    return f"Z_c: {listing(d, 'z', d.qs('z'))}. A: {ta}. B: {tb}", rule, va, vb


MAP_LOG10_I = -3.5   # the paper's I = 3.16e-4: statements 12, 13, 14


def v_theta_45(d):
    rule = "theta_av(Q = 1.01, I = 10^-3.5), the seeds' mean, in range [42°, 48°] (B: [40°, 50°])"
    th = d.point(1.01, MAP_LOG10_I, "theta_av")
    if not th:
        return "needs theta_av at Q = 1.01, I = 10^-3.5", rule, NOT_YET_RUN, NOT_YET_RUN
    s = d.point(1.01, MAP_LOG10_I, "s")
    x = th[:2]
    return (f"theta_av = {pm(x)}° at I = 10^-3.5 ({th[2]} seed(s)), S = "
            f"{pm(s[:2]) if s else '—'}", rule,
            in_range(x, 42.0, 48.0), in_range(x, 40.0, 50.0))


def v_theta_s_linear(d):
    rule = ("I = 10^-3.5, every grid Q > 1 there (seeds' means): theta_av's slope < 0 and S's > 0 "
            "at 2σ, both lines close (A: chi2 <= its 97.7 % quantile; B: within 10 % of the range)")
    ps = [(q, d.point(q, MAP_LOG10_I, "theta_av"), d.point(q, MAP_LOG10_I, "s"))
          for q in grid(1.0, lo_open=True)]
    ps = [(q, t, s) for q, t, s in ps if t and s]
    if len(ps) < 3:
        return ("needs theta_av and S at 3 Q > 1 at I = 10^-3.5; there: Q = "
                + join_qs([q for q, _, _ in ps])), rule, NOT_YET_RUN, NOT_YET_RUN
    qs = [q for q, _, _ in ps]
    th = linear_fit(qs, [t[0] for _, t, _ in ps], [t[1] for _, t, _ in ps])
    s = linear_fit(qs, [x[0] for _, _, x in ps], [x[1] for _, _, x in ps])
    falls = greater((0.0, 0.0), th["slope"])
    rises = greater(s["slope"], (0.0, 0.0))
    text = (f"Q = {join_qs(qs)}: theta_av " + ", ".join(f"{t[0]:.1f}" for _, t, _ in ps)
            + f"° (slope {pm(th['slope'])}° per unit Q, {line_text(th)}); S "
            + ", ".join(f"{x[0]:.3f}" for _, _, x in ps)
            + f" (slope {pm(s['slope'])}, {line_text(s)})")
    return (text, rule, all_of(falls, rises, th["close_a"], s["close_a"]),
            all_of(falls, rises, th["close_b"], s["close_b"]))


MAP_QS = [1.01, 1.05, 2.0, 3.0]  # the (and the paper's figure's) maps at 10^-3.5
MAP_TOL = 0.05   # reading B, the earlier rule without errors: band/cap beyond 1 by 5 %
MAP_MIN_SEEDS = 2
# The grid's Q >= 2 at I = 10^-3.5 (Q = 4 runs at I >= 10^-3 only).
MAP_ROD_QS = [q for q in GRID_QS if 2.0 <= q < 4.0]


def map_ratio(m):
    """r = band/cap of one (Q, I): the mean of the tasks' ratios, its standard error over
    the tasks (None with fewer than MAP_MIN_SEEDS), and the number of tasks."""
    rs = m["ratios"]
    mean = sum(rs) / len(rs)
    if len(rs) < MAP_MIN_SEEDS:
        return mean, None, len(rs)
    sd = math.sqrt(sum((r - mean) ** 2 for r in rs) / (len(rs) - 1))
    return mean, sd / math.sqrt(len(rs)), len(rs)


def v_dissipation(d):
    rule = ("r = band/cap power per area at I = 10^-3.5 (mean of the tasks' maps, error their "
            f"standard error, >= {MAP_MIN_SEEDS} maps, else U); A: r(1.05) > 1 and r(Q) < 1 at "
            f"2σ for every grid Q >= 2; B (no errors): r(1.05) > {1 + MAP_TOL:g}, r(Q) < "
            f"1/{1 + MAP_TOL:g}")
    ratio = {k: map_ratio(m) for k, m in d.maps.items() if m["ratios"]}
    at_i = {q: r for (q, li), r in ratio.items() if li == MAP_LOG10_I}
    others = sorted((k for k in ratio if k[1] != MAP_LOG10_I), key=lambda k: (k[0], -k[1]))
    info = ""
    if others:
        info = "; maps at other I (not used): " + ", ".join(
            f"Q = {fmt_q(q)}, I = 10^{li:g}: {ratio[(q, li)][0]:.2f}" for q, li in others)
    lacking = [q for q in MAP_QS if q not in at_i]
    info += ("; no map at I = 10^-3.5 yet for Q = " + join_qs(lacking) if lacking else "")
    info += f"; {d.maps_note}" if d.maps_note else ""

    def show(q, r):
        v, e, n = r
        return (f"Q = {fmt_q(q)}: " + (fmt_pm(v, e) if e is not None else f"{v:.2f}, no error")
                + f" ({n} map{'s' if n > 1 else ''})")

    listed = ", ".join(show(q, r) for q, r in sorted(at_i.items())) or "no map"
    need = [1.05] + MAP_ROD_QS
    lack = [q for q in need if q not in at_i]
    if lack:
        return (f"band/cap at I = 10^-3.5: {listed}; needs maps at Q = {join_qs(lack)}{info}",
                rule, NOT_YET_RUN, NOT_YET_RUN)
    text = f"band/cap mean power per area at I = 10^-3.5: {listed}{info}"
    rods = [at_i[q] for q in need[1:]]
    band = at_i[1.05]
    # A Q with fewer than MAP_MIN_SEEDS maps has no error: its condition is not resolved.
    conds = [greater(band[:2], (1.0, 0.0)) if band[1] is not None else NOT_RESOLVED]
    conds += [greater((1.0, 0.0), r[:2]) if r[1] is not None else NOT_RESOLVED for r in rods]
    va = all_of(*conds)
    hi, lo = 1.0 + MAP_TOL, 1.0 / (1.0 + MAP_TOL)
    if band[0] < lo or any(r[0] > hi for r in rods):
        vb = NOT_REPRODUCED
    elif band[0] > hi and all(r[0] < lo for r in rods):
        vb = REPRODUCED
    else:
        vb = NOT_RESOLVED
    return text, rule, va, vb


BEYOND = ["n1", "n2", "phi", "z"]


def beyond_reading_a(pts):
    steps = [greater(b, a) for a, b in zip(pts, pts[1:])]
    signs = {s for s in steps if s != NOT_RESOLVED}
    if len(signs) == 2:
        return REPRODUCED
    if NOT_RESOLVED not in steps:
        return NOT_REPRODUCED
    return NOT_RESOLVED


def beyond_reading_b(pts):
    x2, x4 = pts[0], pts[-1]
    for x in pts[1:-1]:
        if (greater(x, x2) == greater(x, x4) == REPRODUCED
                or greater(x2, x) == greater(x4, x) == REPRODUCED):
            return REPRODUCED
    # Monotonic (not reproduced) as in reading A: every step significant with one sign.
    return NOT_REPRODUCED if beyond_reading_a(pts) == NOT_REPRODUCED else NOT_RESOLVED


def v_beyond_2_5(d):
    rule = ("Q = 2, 2.5, 3, 4, each of N1_c, N2_c, phi_c, Z_c: A: two neighbour steps "
            "significant at 2σ with opposite signs; B: 2.5 or 3 above (below) both Q = 2 and "
            "Q = 4 at 2σ; N (either): every step significant with one sign")
    parts, va, vb = [], [], []
    for qty in BEYOND:
        if d.lacking(qty, BEYOND_QS):
            parts.append(missing(qty, BEYOND_QS, d))
            va.append(NOT_YET_RUN)
            vb.append(NOT_YET_RUN)
            continue
        pts = [d.at(qty, q) for q in BEYOND_QS]
        a, b = beyond_reading_a(pts), beyond_reading_b(pts)
        parts.append(f"{QTY_LABEL[qty]} steps: "
                     + ", then ".join(f"{y[0] - x[0]:+.3g} ± {comb(x[1], y[1]):.2g}"
                                      for x, y in zip(pts, pts[1:]))
                     + f" (A: {short(a)}, B: {short(b)})")
        va.append(a)
        vb.append(b)
    text = "; ".join(parts)
    overall = [NOT_YET_RUN if NOT_YET_RUN in v and NOT_REPRODUCED not in v else all_of(*v)
               for v in (va, vb)]
    return text, rule, overall[0], overall[1]


SHORT = {REPRODUCED: "R", NOT_REPRODUCED: "N", NOT_RESOLVED: "U", NOT_YET_RUN: "not yet run"}


def short(v):
    return SHORT.get(v, v)


STATEMENTS = [
    ("mu_c is non-monotonic in Q: it rises steeply above Q = 1, is highest around Q = 1.05, "
     "then decreases slowly.", v_mu_peak),
    ("mu_c comes back to the sphere value near Q = 2 (Fig. 1d; the readings of docs/verdicts.md).",
     v_mu_back),
    ("N1_c vanishes for spheres.", v_n1_sphere),
    ("N1_c increases close to linearly with Q for Q ≲ 2.5.", v_n1_linear),
    ("N2_c is negative.", v_n2_negative),
    ("|N2_c| is 2-3 times smaller than N1_c.", v_n2_ratio),
    ("Even for spheres N2_c/p_y ≃ 1 %.", v_n2_sphere),
    ("N2_c has a very strong Q dependence for nearly spherical particles.", v_n2_near_one),
    ("phi_c first quickly increases with Q, then slowly decreases (Q ≲ 2.5).", v_phi_max),
    ("Z_c is slightly larger than 6 for spheres (finite pressure).", v_z_sphere),
    ("Z_c increases sharply but continuously, reaching a flat maximum around Q ≈ 1.8.",
     v_z_max),
    ("theta_av ≃ 45° even at Q = 1.01 (paper: at I = 3.16e-4).", v_theta_45),
    ("Increasing Q reduces theta_av and increases S, in almost linear fashions.",
     v_theta_s_linear),
    ("Dissipation is densest in the cylindrical band at Q = 1.05; for more elongated "
     "particles it is dominated at the hemispherical caps (maps at I = 3.16e-4).",
     v_dissipation),
    ("N1, N2, phi and Z behave non-monotonically for Q ≳ 2.5.", v_beyond_2_5),
]


# ---------------------------------------------------------------- sections

def section_header(out, a, results, fits):
    rows = [f for qty in QUANTITIES for f in fits[qty].values()]
    if rows:
        i_min, i_max = min(f["i_min"] for f in rows), max(f["i_max"] for f in rows)
        alphas = sorted({f["alpha"] for f in rows if f["alpha"] is not None})
        window = (f"the fits in table `curves` cover {i_min:.3g} <= I <= {i_max:.3g} with alpha "
                  f"= {', '.join(f'{x:g}' for x in alphas)}")
    else:
        window = "no fit is in table `curves` yet"
    last = max((r["finished_at"] for r in results if r["finished_at"]), default=None)
    out += [
        f"# The paper campaign `{CAMPAIGN.name}`: Nagy et al. 2017 at the paper's window",
        "",
        f"Written by `scripts/campaign_report.py` from {db_text(a.db)}"
        + (f" (data up to the last finished task, {last})." if last else "."),
        f"Do not edit by hand: `{report_command(a)}` writes it again.",
        "",
        f"The campaign (`{a.campaign_rel}`" + (f": {CAMPAIGN.description}" if
                                                CAMPAIGN.description else "") + "). "
        + describe_campaign(CAMPAIGN)
        + f" Quasi-static values from `rodflow aggregate`: {fit_text(CAMPAIGN)}, weighted by "
        f"the error bars, at least {FIT_MIN_POINTS} I per Q; {window}.",
        "",
        "To rerun or continue it (resumable: done results are imported from "
        f"`{os.path.relpath(CAMPAIGN.data, REPO)}`):",
        "",
        "```",
        f"rodflow campaign plan {a.campaign_rel} --db OUT/campaign.db  # expected CPU-hours of "
        "what is left",
        f"scripts/campaign_data.sh run {a.campaign_rel}     # run it (one core, nice), export after "
        "each task",
        f"{report_command(a)}  # aggregate, figures, this file",
        "```",
        "",
        "(OUT: the folder of the database and the workers' files, not in git; "
        "`scripts/campaign_data.sh` takes it from the environment, by default the data "
        "file's name.)",
        "",
    ]


def _values(c, key):
    """The distinct values of run parameter key over the file's blocks, as the runs see
    them (a list: a key may take a list, e.g. friction)."""
    out = []
    for b in c.blocks():
        v = b.setting(key)
        for x in (v if isinstance(v, list) else [v]):
            if x not in out:
                out.append(x)
    return out


def _by_value(c, key):
    """{value: [Q, ...]} of run parameter key over the file's blocks, in file order."""
    out = {}
    for b in c.blocks():
        v = b.setting(key)
        qs = out.setdefault(json.dumps(v), [])
        qs += [q for q in b.qs if q not in qs]
    return {json.loads(k): v for k, v in out.items()}


def _pass_overrides(c, key):
    """{value: [pass name, ...]} of the passes with a block that sets key to another value
    than the defaults'."""
    out = {}
    for p in c.passes:
        for b in p.blocks:
            if key in b.settings and b.settings[key] != c.defaults.get(key):
                names = out.setdefault(b.settings[key], [])
                if p.name not in names:
                    names.append(p.name)
    return out


def _log10_list(lis):
    return ", ".join(f"10^{li:g}" for li in lis)


def describe_campaign(c):
    """The study of campaign file c in words, from the file alone: the run parameters,
    every pass's blocks and the protocol (stopping, floors, repair)."""
    def one(key, fmt=lambda v: f"{v:g}"):
        return ", ".join(fmt(v) for v in _values(c, key))
    mu_p = [m for m in _values(c, "friction") if m]
    text = ("Spherocylinders" + (f" with friction mu_p = {', '.join(f'{m:g}' for m in mu_p)}"
                                  if mu_p else ", frictionless"))
    text += (f", N = {', '.join(str(n) for n in c.particles())}, p_y = "
             f"{one('pressure')}, e = {one('restitution')}, "
             f"dt = t_c x {one('dt-fraction')}, radii polydispersity "
             f"{one('polydispersity')}.")
    passes = []
    for p in c.passes:
        blocks = "; ".join(
            f"Q = {', '.join(fmt_q(q) for q in b.qs)} at I = {_log10_list(b.log10_is)}, seed"
            f"{'s' if len(b.seeds) > 1 else ''} {', '.join(str(x) for x in b.seeds)}"
            for b in p.blocks)
        about = "; ".join(x for x in ("optional" if p.optional else "", p.description) if x)
        passes.append(f"`{p.name}`" + (f" ({about})" if about else "") + f": {blocks}")
    text += " Passes, in the order of work: " + "; then ".join(passes) + "."
    # The protocol.
    warm = any(b.setting("warm-start") for b in c.blocks())
    targets = [t for t in _values(c, "target-error") if t]
    proto = []
    if warm:
        proto.append("warm-start chains from the highest I down (each task starts from its "
                     "parent's final state at the next higher I)")
    if targets:
        stop = (f"automatic stopping: the steady state found from the time series, averages "
                f"until the error of {one('target-quantity', str)} is at most "
                f"{', '.join(f'{t:g}' for t in targets)}, over at least strain "
                f"{one('strain-average')}, at most strain")
        stop += f" {c.defaults.get('strain-max', RUN_DEFAULTS['strain-max']):g} in all"
        if "strain-max-warm" in c.defaults:
            stop += f", a warm start {c.defaults['strain-max-warm']:g}"
        for key, what in (("strain-max", "at most strain"),
                          ("strain-max-warm", "a warm start at most")):
            for value, names in _pass_overrides(c, key).items():
                stop += (f"; {what} {value:g} in pass{'es' if len(names) > 1 else ''} "
                         + ", ".join(f"`{n}`" for n in names))
        proto.append(stop)
    else:
        proto.append(f"fixed strains: strain {one('strain-equilibrate')} "
                     f"before the averages, averages over strain "
                     f"{one('strain-average')}")
    steady = {m: qs for m, qs in _by_value(c, "strain-steady-min").items() if m}
    if steady:
        proto.append("no average before strain " + " or ".join(
            f"{m:g} (Q = {', '.join(fmt_q(q) for q in qs)})" for m, qs in steady.items())
            + " of a fresh packing")
    if c.defaults.get("strain-steady-min-warm"):
        proto.append(f"a warm start's averages from strain {c.defaults['strain-steady-min-warm']:g} "
                     "after the step in I")
    maps = [q for q, v in ((q, b.setting("dissipation-map")) for b in c.blocks()
                           for q in b.qs) if v]
    if maps:
        proto.append("dissipation maps at Q = " + ", ".join(fmt_q(q) for q in dict.fromkeys(maps)))
    if c.floors:
        proto.append("the floors `[floors]` enforced (" + ", ".join(
            f"{k} {v:g}" for k, v in c.floors.items()) + "; docs/verdicts.md)")
    if c.repair:
        proto.append(f"a run that stops with {c.repair.get('stop-reason', '?')} is run again "
                     f"from a fresh packing with strain-max {c.repair.get('strain-max', '?'):g}")
    text += " Protocol: " + "; ".join(proto) + "."
    text += (" A point's error is at least its seeds' spread, sd/sqrt(n), where it has 3 "
             "seeds; with fewer, the error of mu, N1, N2, phi or Z is scaled by its Q's ratio "
             "of section \"Error bars against the spread of the seeds\", where above 1 and on "
             f"at least {MIN_CALIBRATION_DOF} dof.")
    return text


def fit_text(c):
    """The file's fit ([fit]) in words."""
    f = c.fit
    alpha = f.get("alpha", 0.4)
    text = (f"y(I) = y_c + y_1 I^alpha over {f.get('i-min', 0):.3g} <= I <= "
            f"{f.get('i-max', 1):.3g} with alpha = {alpha:g}")
    if "alpha-z" in f:
        text += f" ({f['alpha-z']:g} for Z)"
    return text


def db_text(db):
    """The database named on the page: its path in the repository, else its file name
    (a copy elsewhere is no address a reader can use)."""
    path = pathlib.Path(db).resolve()
    if path.is_relative_to(REPO):
        return f"`{path.relative_to(REPO)}`"
    return f"a copy of the campaign's database (`{path.name}`)"


def report_command(a):
    """The command that writes this page again, with its --markdown and --figures where
    they are not campaign_data.sh's defaults."""
    cmd = f"scripts/campaign_data.sh report {a.campaign_rel}"
    if a.out:
        md = os.path.relpath(os.path.abspath(a.out), REPO)
        figures = os.path.normpath(os.path.join(os.path.dirname(md), a.figures_rel))
        if md != "docs/campaign.md":
            cmd += f" --markdown {md}"
        if figures != "docs/figures/paper":
            cmd += f" --figures {figures}"
    return cmd


def section_progress(out, a, tasks):
    states = collections.Counter(t["state"] for t in tasks)
    done = states.get("done", 0)
    # A run that never found a steady state is run again under a new hash (a
    # larger strain limit): the same (Q, I, seed) done twice.
    distinct = len({(qkey(t["q"]), ikey(t["i"]), t["seed"]) for t in tasks if t["state"] == "done"})
    reruns = (f" ({distinct} of them planned, {done - distinct} rerun(s) of runs that never found "
              "a steady state)") if done > distinct else ""
    out += ["## Progress", ""]
    out.append(f"{done} task(s) done of {a.planned_tasks} planned{reruns}"
               + "".join(f", {states[s]} {s}" for s in ["running", "queued", "failed", "cancelled"]
                         if states.get(s)) + ".")
    by_point = collections.defaultdict(list)
    for t in tasks:
        by_point[(qkey(t["q"]), ikey(t["i"]))].append(t)
    qs = sorted(set(CAMPAIGN_QS) | {k[0] for k in by_point})
    lis = sorted(set(CAMPAIGN_LOG10_I) | {k[1] for k in by_point}, reverse=True)
    grid = [(q, li) for q in CAMPAIGN_QS for li in CAMPAIGN_LOG10_I] + EXTRA_POINTS
    done_pts = [p for p in grid if any(t["state"] == "done" for t in by_point.get(p, []))]
    todo = [p for p in grid if p not in done_pts]
    out.append(f"(Q, I) points of the campaign's grid done: {len(done_pts)} of {len(grid)}"
               + (": " + ", ".join(f"({fmt_q(q)}, 10^{li:g})" for q, li in done_pts)
                  if done_pts else "") + ".")
    if todo:
        by_q = collections.defaultdict(list)
        for q, li in todo:
            by_q[q].append(f"10^{li:g}")
        out.append("Not yet run (or still running): "
                   + "; ".join(f"Q = {fmt_q(q)} at I = {', '.join(v)}" for q, v in by_q.items())
                   + ".")
    off = sorted({k for k in by_point if k not in set(grid)})
    if off:
        out.append("Points outside the campaign's grid in this database: "
                   + ", ".join(f"({fmt_q(q)}, 10^{li:g})" for q, li in off) + ".")
    out += ["", "| Q \\ I | " + " | ".join(f"10^{li:g}" for li in lis) + " |",
            "|---|" + "---|" * len(lis)]
    for q in qs:
        cells = []
        for li in lis:
            ts = by_point.get((q, li), [])
            if not ts:
                cells.append("not submitted" if (q, li) in set(grid) else "")
                continue
            c = collections.Counter(t["state"] for t in ts)
            cells.append(", ".join(f"{s}" + (f" ({n})" if n > 1 else "")
                                   for s, n in sorted(c.items())))
        out.append(f"| {fmt_q(q)} | " + " | ".join(cells) + " |")
    out.append("")
    if a.remaining:
        low_rods = any(t["state"] in ("queued", "running") and t["q"] > 1.0
                       and ikey(t["i"]) == MAP_LOG10_I for t in tasks)
        out += [f"What is queued or running: {a.remaining.strip()}, by `rodflow status`"
                + ("; the model underestimates the rod points at 10^-3.5 (README)"
                   if low_rods else "") + ".", ""]


def section_provenance(out, results):
    cpu = [r["cpu_seconds"] for r in results if r["cpu_seconds"] is not None]
    out.append(f"CPU time of the done tasks: {sum(cpu) / 3600:.3g} CPU-hours "
               f"({len(cpu)} task(s)"
               + (f"; {len(results) - len(cpu)} without a recorded CPU time"
                  if len(cpu) < len(results) else "") + ").")

    def distinct(key):
        c = collections.Counter(r[key] or "unknown" for r in results)
        return ", ".join(f"`{k}` ({n})" for k, n in sorted(c.items())) or "none"

    out.append(f"Provenance of the results: git hash {distinct('git_hash')}; host "
               f"{distinct('host')}; version {distinct('version')}.")
    particles = collections.Counter(r["params"].get("particles") for r in results)
    target = collections.Counter(r["params"].get("target_error", 0) for r in results)
    odd = []
    if any(n not in CAMPAIGN.particles() for n in particles):
        odd.append("N = " + ", ".join(f"{n} ({k} task(s))" for n, k in sorted(particles.items(),
                                                                            key=str)))
    if any(t not in CAMPAIGN.target_errors() for t in target):
        odd.append("target error of mu " + ", ".join(
            f"{t:g} ({k} task(s))" if t else f"none, fixed strains ({k} task(s))"
            for t, k in sorted(target.items())))
    if odd:
        out.append("**Not the campaign's protocol** (N = "
                   + ", ".join(str(n) for n in CAMPAIGN.particles()) + ", target error "
                   + ", ".join(f"{t:g}" for t in CAMPAIGN.target_errors()) + "): "
                   + "; ".join(odd) + ".")
    out.append("")


def section_results(out, results):
    out += ["## Every done task", ""]
    if not results:
        out += ["No task is done yet.", ""]
        return
    out += ["Steady-state averages with their statistical errors; strains: where the steady "
            "state (the averages) began, and the total (including the preparation of a fresh "
            "packing).", "",
            "| task | Q | I | seed | mu | N1/p_y | N2/p_y | phi | Z | theta_av (°) | S | "
            "steady from | total strain | stop | CPU s |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        out.append(
            f"| {r['id']} | {fmt_q(r['q'])} | {i_label(r['i'])} | {r['seed']} | "
            f"{fmt_pm(r['mu'], r['mu_err'])} | {fmt_pm(r['n1'], r['n1_err'])} | "
            f"{fmt_pm(r['n2'], r['n2_err'])} | {fmt_pm(r['phi'], r['phi_err'])} | "
            f"{fmt_pm(r['z'], r['z_err'])} | {fmt_pm(r['theta_av'], r['theta_av_err'])} | "
            f"{fmt_pm(r['s'], r['s_err'])} | {fmt(r['strain_steady'], 3)} | "
            f"{fmt(r['strain_total'], 3)} | {r['stop_reason'] or '—'} | "
            f"{fmt(r['cpu_seconds'], 3)} |")
    out.append("")


def window_points(points, q, fits):
    rows = [f for qty in QUANTITIES for f in fits[qty].values()]
    i_min = min((f["i_min"] for f in rows), default=CAMPAIGN.fit.get("i-min", 0.0))
    i_max = max((f["i_max"] for f in rows), default=CAMPAIGN.fit.get("i-max", math.inf))
    return sum(1 for p in points if qkey(p["q"]) == qkey(q)
               and i_min * (1 - 1e-9) <= p["i"] <= i_max * (1 + 1e-9))


# A fresh packing of rods overshoots in mu while the rods align (Q = 2,
# I = 10^-2: strain 1-3, docs/notes/accuracy.md); averages that began before this
# strain, without --strain-steady-min, may hold part of it. Measured at Q = 2;
# below Q = 1.5 the rods order little (S < 0.3) and it is not looked at.
OVERSHOOT_STRAIN = 5.0
OVERSHOOT_Q_MIN = 1.5


def fresh_packing(r):
    """Whether a run began from a fresh packing: no parent, or a chained task whose parent's
    final state was not there (it prepared a packing: preparation_steps > 0)."""
    return r["parent"] is None or (r.get("extra") or {}).get("preparation_steps", 0) > 0


def early_fresh_rods(results):
    """The fresh-packing runs of Q >= OVERSHOOT_Q_MIN whose averages began before
    OVERSHOOT_STRAIN, with no --strain-steady-min: [(q, i, seed, strain_steady)]."""
    return [(r["q"], r["i"], r["seed"], r["strain_steady"]) for r in results
            if fresh_packing(r) and r["q"] >= OVERSHOOT_Q_MIN - 1e-9
            and r["params"].get("target_error", 0) > 0
            and not r["params"].get("strain_steady_min", 0)
            and r["strain_steady"] is not None and r["strain_steady"] < OVERSHOOT_STRAIN
            and r["stop_reason"] != "max_strain_not_steady"]


def with_form(f):
    """value ± error [form systematic] of a fixed fit (no bracket where none was made)."""
    text = fmt_pm(f["value"], f["error"])
    form = f.get("form")
    return text + (f" [{form:.2g}]" if form is not None else "")


def chi2_text(f):
    return fmt(f["chi2"], 2) + (" !" if (f["chi2"] or 0) > 3 else "")


def section_quasistatic(out, points, fits, results=()):
    out += ["## Quasi-static values (fixed alpha)", "",
            "From table `curves` (fit = 'fixed'); the errors include the scaling by "
            "sqrt(chi2/dof) where chi2/dof > 1. In brackets: the fit's form systematic (the "
            "largest shift of the value under the free-alpha fit or alpha -+ 0.1, "
            "docs/physics.md#quasi-static-fits), beside the statistical error. chi2/dof in the "
            "order mu, N1, N2, phi, Z; ! marks chi2/dof > 3 (the form does not describe the "
            "points).", "",
            "| Q | points | mu_c | N1_c/p_y | N2_c/p_y | phi_c | Z_c | chi2/dof |",
            "|---|---|---|---|---|---|---|---|"]
    qs = sorted(set(CAMPAIGN_QS) | {qkey(p["q"]) for p in points}
                | {q for qty in QUANTITIES for q in fits[qty]})
    stale = []
    for q in qs:
        row = [fits[qty].get(q) for qty in QUANTITIES]
        k = window_points(points, q, fits)
        if not any(row):
            out.append(f"| {fmt_q(q)} | {k} | not yet run ({k} of {FIT_MIN_POINTS} points) "
                       "| | | | | |")
            continue
        npts = max(f["points"] or 0 for f in row if f)
        if k > npts:
            stale.append(q)
        out.append(f"| {fmt_q(q)} | {npts} | "
                   + " | ".join(with_form(f) if f else "—" for f in row)
                   + " | " + ", ".join(chi2_text(f) if f else "—" for f in row) + " |")
    out.append("")
    mu_fits = {q: f for q, f in fits.get("mu", {}).items() if f}
    if mu_fits:
        over = [q for q in sorted(mu_fits) if mu_fits[q]["error"] > MU_C_AIM]
        out.append(f"The issue's aim, an error of mu_c of at most {MU_C_AIM:g} at every Q: met at "
                   f"{len(mu_fits) - len(over)} of {len(mu_fits)} Q"
                   + ("; not met at " + ", ".join(
                       f"Q = {fmt_q(q)} ({mu_fits[q]['error']:.2g})" for q in over) if over else "")
                   + ".")
    z_chi2 = sorted(f["chi2"] for f in fits.get("z", {}).values() if f and f["chi2"] is not None)
    if z_chi2 and z_chi2[len(z_chi2) // 2] > 2.0:
        out.append(f"The Z fits have chi2/dof {fmt(z_chi2[0], 2)} to {fmt(z_chi2[-1], 2)} (median "
                   f"{fmt(z_chi2[len(z_chi2) // 2], 2)}): Z(I) = Z_c + Z_1 I^0.5 does not describe "
                   "the points within their errors over this window (or those errors are too small: "
                   "see the seed check below), so Z_c depends on the form more than its (scaled) "
                   "error says.")
    cold = [r for r in results if r["parent"] is not None and fresh_packing(r)]
    if cold:
        out.append(f"{len(cold)} chained task(s) ran from a fresh packing, not warm-started: "
                   "their parent's final state was not in the work directory where they ran "
                   "(preparation_steps > 0): "
                   + ", ".join(f"Q = {fmt_q(r['q'])} at {i_label(r['i'])} seed {r['seed']}"
                               for r in cold)
                   + ". Their steady state was found from the time series all the same.")
    early = early_fresh_rods(results)
    if early:
        by_q = collections.defaultdict(list)
        for q, i, seed, steady in early:
            by_q[qkey(q)].append(f"{i_label(i)} seed {seed} from strain {steady:.2g}")
        out.append(f"{len(early)} fresh packing(s) of rods (Q >= {OVERSHOOT_Q_MIN:g}) began their "
                   f"averages before strain {OVERSHOOT_STRAIN:g}, without `--strain-steady-min` "
                   "(which came later): "
                   + "; ".join(f"Q = {fmt_q(q)}: " + ", ".join(v) for q, v in sorted(by_q.items()))
                   + ". While the rods align, mu overshoots (Q = 2: about +0.01 over strain 1-3), "
                   "so those points may be high by a few 10^-3 and the mu_c of their Q somewhat "
                   "low (docs/notes/accuracy.md, \"Toward a target error of mu_c\").")
    out.append("")
    if stale:
        out += [f"The fits of Q = {join_qs(stale)} have fewer points than the results now hold: "
                "`rodflow aggregate` has not run since (`scripts/campaign_data.sh report` runs "
                "it).", ""]


SEED_CHECK = [("mu", "mu"), ("n1", "N1"), ("n2", "N2"), ("phi", "phi"), ("z", "Z"),
              ("p", "p"), ("theta_av", "theta_av"), ("s", "S")]


def pooled_seed_ratio(pts, col):
    """(ratio, dof) of the seeds' spread against their reported errors, pooled over the
    points `pts` (lists of results) that have MIN_SEEDS_FOR_SPREAD or more finite seeds: ratio^2 =
    sum (n - 1) sd^2 / rms^2 over sum (n - 1); (None, 0) without such a point."""
    num = dof = 0
    for v in pts:
        # As aggregate: a seed with a missing or non-finite value or error does not count.
        pairs = [(r[col], r[col + "_err"]) for r in v
                 if r[col] is not None and r[col + "_err"] is not None
                 and math.isfinite(r[col]) and math.isfinite(r[col + "_err"])]
        if len(pairs) < MIN_SEEDS_FOR_SPREAD:
            continue
        m = sum(x for x, _ in pairs) / len(pairs)
        sd2 = sum((x - m) ** 2 for x, _ in pairs) / (len(pairs) - 1)
        rms2 = sum(e * e for _, e in pairs) / len(pairs)
        if rms2 > 0:
            num += (len(pairs) - 1) * sd2 / rms2
            dof += len(pairs) - 1
    return (math.sqrt(num / dof), dof) if dof else (None, 0)


# aggregate's rule (jobrunner/campaign/result_grid.hpp): a point with 3 or more seeds
# (kMinSeedsForSpread) has at least their spread as its error; a Q's points with
# fewer are scaled by max(1, ratio) of the points with more when that rests on
# >= 4 dof (kMinCalibrationDof).
# The calibrated quantities are aggregate's fitted ones: QUANTITIES, from the vocabulary.
MIN_SEEDS_FOR_SPREAD = 3
MIN_CALIBRATION_DOF = 4


def steady_points(results):
    by_point = collections.defaultdict(list)
    for r in results:
        if r["stop_reason"] != "max_strain_not_steady":
            by_point[(qkey(r["q"]), ikey(r["i"]))].append(r)
    return by_point


def section_seed_errors(out, results):
    """The reported errors against the spread of the seeds, pooled per Q over the
    points with 3 or more steady seeds: ratio^2 = sum (n - 1) sd^2 / rms^2
    over sum (n - 1), sd the seeds' standard deviation, rms the rms reported error. Then
    the calibration that aggregate takes from it, tested on points it was not taken from
    (section_calibration_check)."""
    out += ["## Error bars against the spread of the seeds", ""]
    by_point = steady_points(results)
    rows = []
    for q in sorted({k[0] for k in by_point}):
        pts = [v for k, v in by_point.items() if k[0] == q and len(v) >= MIN_SEEDS_FOR_SPREAD]
        ratios = [pooled_seed_ratio(pts, col) for col, _ in SEED_CHECK]
        dof_all = max(dof for _, dof in ratios)
        if dof_all:
            seeds = sum(len(v) for v in pts)
            rows.append(f"| {fmt_q(q)} | {len(pts)} | {seeds} | "
                        + " | ".join(f"{r:.2f}" if dof else "—" for r, dof in ratios)
                        + f" | ±{1 / math.sqrt(2 * dof_all):.2f} |")
    if not rows:
        out += ["Not yet run: no (Q, I) point has 3 steady seeds.", ""]
        return
    out += ["Per Q, over its points with 3 or more steady seeds: the standard deviation of the seeds' "
            "means over their rms reported error, pooled over the points (1 when the errors are "
            "right; the last column is the ratio's own relative uncertainty, 1/sqrt(2 dof)). "
            "Where it is above 1, a single-seed point's error is too small by about that factor: "
            "`aggregate` takes at least the seeds' spread at the points with 3 seeds, and "
            "multiplies the errors of the Q's points with fewer seeds by the ratio of mu, N1, "
            f"N2, phi or Z, where it is above 1 and rests on at least {MIN_CALIBRATION_DOF} dof "
            "(it prints the factors).", "",
            "| Q | points | seeds | " + " | ".join(n for _, n in SEED_CHECK) + " | uncertainty |",
            "|---|---|---|" + "---|" * (len(SEED_CHECK) + 1)] + rows + [""]
    section_calibration_check(out, by_point)


NEAR_SPHERE_Q_MAX = 1.5  # the seed check's near-spheres; longer rods above


def calibration_rows(q, li):
    """The rows of the calibration check a held-out point (Q, log10 I) counts in: its
    Q, its group, I = 10^-3.5 where it lies there, and all; (None, None): the pooled
    rows in table order."""
    lowest = f"I = 10^{LOWEST_LOG10_I:g} only"
    near, rods = f"Q <= {fmt_q(NEAR_SPHERE_Q_MAX)}", f"Q > {fmt_q(NEAR_SPHERE_Q_MAX)}"
    if q is None:
        return [near, rods, lowest, "all"]
    return ([fmt_q(q), near if q <= NEAR_SPHERE_Q_MAX else rods]
            + ([lowest] if li == LOWEST_LOG10_I else []) + ["all"])


def section_calibration_check(out, by_point):
    """aggregate's calibration tested where it was not measured: each 3-seed point held
    out in turn, its seeds' spread against its reported errors raw and scaled by the
    ratio of the Q's other 3-seed points (leave one out), pooled per Q and per group
    (calibration_rows)."""
    out += ["### The calibration tested on points it was not taken from", ""]
    names = dict(SEED_CHECK)
    # per row: quantity -> [raw num, calibrated num, dof]
    groups = {}
    def add(row, col, raw, cal, dof):
        g = groups.setdefault(row, {c: [0.0, 0.0, 0] for c in QUANTITIES})[col]
        g[0] += dof * raw ** 2
        g[1] += dof * cal ** 2
        g[2] += dof
    held = 0
    for (q, li), v in sorted(by_point.items()):
        if len(v) < MIN_SEEDS_FOR_SPREAD:
            continue
        others = [w for k, w in by_point.items()
                  if k[0] == q and k[1] != li and len(w) >= MIN_SEEDS_FOR_SPREAD]
        used = False
        for col in QUANTITIES:
            raw, dof = pooled_seed_ratio([v], col)
            cal, cal_dof = pooled_seed_ratio(others, col)
            if not dof or cal_dof < MIN_CALIBRATION_DOF:
                continue
            scaled = raw / max(1.0, cal)
            used = True
            for row in calibration_rows(q, li):
                add(row, col, raw, scaled, dof)
        held += used
    if not held:
        out += ["Not yet run: no Q has 3 points with 3 steady seeds.", ""]
        return
    pooled = calibration_rows(None, None)
    order = [r for r in groups if r not in pooled] + [r for r in pooled if r in groups]
    rows = []
    for row in order:
        by_col = groups[row]
        dof = max(g[2] for g in by_col.values())
        cells = [f"{math.sqrt(g[0] / g[2]):.2f} → {math.sqrt(g[1] / g[2]):.2f}" if g[2] else "—"
                 for g in by_col.values()]
        rows.append(f"| {row} | " + " | ".join(cells) + f" | ±{1 / math.sqrt(2 * dof):.2f} |")
    out += ["Each point with 3 seeds held out in turn: its seeds' spread over their rms reported "
            "error, raw → scaled as `aggregate` scales a single-seed point, by the ratio of the "
            "Q's other points with 3 seeds (not the point itself; where above 1 and on at least "
            f"{MIN_CALIBRATION_DOF} dof), pooled over the points of a row (1 when right; the last "
            f"column is the row's uncertainty). {held} point(s); those at I = 10^"
            f"{LOWEST_LOG10_I:g} (pass {', '.join(CAMPAIGN.optional_names())}), the lowest I of the "
            "fits and furthest from the points "
            "that calibrate them, have a row of their own once they have 3 seeds.", "",
            "| Q | " + " | ".join(names.get(c, c) for c in QUANTITIES) + " | uncertainty |",
            "|---|" + "---|" * (len(QUANTITIES) + 1)] + rows + [""]


def section_cost(out, results):
    out += ["## Cost against the paper's fixed protocol", ""]
    usable = [r for r in results if r["cpu_seconds"] and r["strain_total"]]
    if not usable:
        out += ["Not yet run: no done task has a CPU time and a total strain.", ""]
        return
    spent = sum(r["cpu_seconds"] for r in usable)
    paper = 0.0
    # The paper's strain goes by the task's place in its chain (the paper
    # warm-starts every chained task); the counts by how each task ran.
    fresh = 0
    for r in usable:
        strain = PAPER_STRAIN_WARM if r["parent"] else PAPER_STRAIN_FRESH
        fresh += fresh_packing(r)
        paper += r["cpu_seconds"] * strain / r["strain_total"]
    out += [f"Spent: {spent / 3600:.3g} CPU-hours for {len(usable)} task(s) ({fresh} fresh "
            f"packing(s), {len(usable) - fresh} warm start(s)), automatic stopping.",
            f"The paper's fixed protocol (strain 25 before averaging for a fresh packing, 10 for "
            f"a warm start, then 5 averaged) for the same tasks, estimated per task as CPU "
            f"seconds × paper strain / total strain (30 or 15): {paper / 3600:.3g} CPU-hours, "
            f"{paper / spent:.2g} times what was spent.",
            "The estimate scales the whole CPU time, a fresh packing's compression included, "
            "with the strain; the errors of the averages would differ too (the paper's "
            "protocol averages over strain 5, the campaign until the error of mu is 0.003).",
            ""]


def without_form_text(data):
    """The values whose sigma lacks f (no free fit), named, or nothing."""
    lacking = data.without_form()
    if not lacking:
        return ""
    by_qty = collections.defaultdict(list)
    for qty, q in lacking:
        by_qty[qty].append(q)
    return ("; s alone where no free fit was made (fewer I than a free fit needs): " +
            ", ".join(f"{QTY_LABEL.get(qty, qty)} at Q = {join_qs(sorted(qs))}"
                      for qty, qs in by_qty.items()))


def section_verdicts(out, data):
    out += ["## Against the paper, statement by statement", "",
            "Each row applies the rule that `docs/verdicts.md` fixes for its statement (written "
            "before the defended-curve data; one function per row in "
            "`scripts/campaign_report.py`): under reading A, the headline, and under reading B "
            "where the paper's wording allows a second one (\"—\": one reading). The tests, "
            "at 2 combined sigma: *greater* (a > b: R when a - b > 2σ, N when a - b < -2σ); "
            "*equal within T* (R when |d| + 2σ <= T, N when |d| - 2σ > T: an equivalence "
            "test, a large error never passes); *in range* (R when the whole 2σ interval is "
            "inside the range, N when it lies wholly outside). R: reproduced, N: not "
            "reproduced, U: not resolved (error too large); \"not yet run\" where the data "
            "lack a Q or I the rule needs. A statement with several conditions is R when "
            "every one is, N when any is, U otherwise.", "",
            "A quasi-static value's sigma here is sqrt(s^2 + f^2), the fit's statistical "
            "error s and its form systematic f = |y_c(alpha free) - y_c(alpha fixed)|, as "
            "`docs/verdicts.md` defines it (f from table `curves`' free fit; the brackets of "
            "the table above are aggregate's wider form systematic, which also tries alpha "
            "-+ 0.1, and are not used here)" + without_form_text(data) + ". Values at "
            "one I (statement 2's diagnostic, 12, 13) are the seeds' means of the runs that "
            "found a steady state, their error the larger of the seeds' sd/sqrt(n) and the "
            "rms of the runs' own errors over sqrt(n) (one seed: its own error).", "",
            "| # | The paper | rodflow | Rule | Verdict A | Verdict B |",
            "|---|---|---|---|---|---|"]
    tally_a, tally_b = collections.Counter(), collections.Counter()
    single = []
    for k, (claim, rule) in enumerate(STATEMENTS, 1):
        text, short_rule, va, vb = rule(data)
        tally_a[va] += 1
        if vb is None:
            single.append(k)
        tally_b[va if vb is None else vb] += 1
        out.append(f"| {k} | {md_cell(claim)} | {md_cell(text)} | {md_cell(short_rule)} | "
                   f"**{va}** | " + (f"**{vb}**" if vb is not None else "—") + " |")

    def tally(c):
        return ", ".join(f"{n} {v}" for v, n in c.most_common())
    out += ["", f"Tally (reading A): {tally(tally_a)}.",
            f"Under reading B: {tally(tally_b)}"
            + (f" (statement{'s' if len(single) > 1 else ''} {', '.join(map(str, single))}: one "
               "reading, counted with its verdict)" if single else "") + ".", ""]


def section_figures(out, a):
    base = os.path.dirname(os.path.abspath(a.out))
    present = [(name, what) for name, what in FIGURES
               if os.path.exists(os.path.join(base, a.figures_rel, name))]
    out += ["## Figures", ""]
    if not present:
        out += [f"No figure in `{a.figures_rel}/` beside this file yet "
                f"(`scripts/campaign_data.sh report {a.campaign_rel}` draws them).", ""]
        return
    for name, what in present:
        out += [f"![{what}]({a.figures_rel}/{name})", ""]
    drawn = {name for name, _ in present}
    absent = [name for name, _ in FIGURES if name not in drawn]
    if absent:
        out += ["Not drawn yet: " + ", ".join(f"`{n}`" for n in absent) + ".", ""]


def use_campaign(c):
    """The grid's globals from the campaign file c."""
    global CAMPAIGN, LOWEST_LOG10_I
    CAMPAIGN = c
    CAMPAIGN_QS[:] = c.full_qs()
    CAMPAIGN_LOG10_I[:] = c.log10_is()
    EXTRA_POINTS[:] = c.extra_points()
    OPTIONAL_TASKS.clear()
    OPTIONAL_TASKS.update(c.optional_tasks())
    OPTIONAL_QS[:] = list(dict.fromkeys(q for q, _, _ in c.optional_tasks()))
    LOWEST_LOG10_I = min(CAMPAIGN_LOG10_I)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", required=True, help="the campaign's SQLite database")
    ap.add_argument("--out", help="the Markdown file to write (required unless --maps-only)")
    ap.add_argument("--workdir", default="paper-campaign/work",
                    help="the workers' directory with task-ID/output.h5 (for the maps)")
    ap.add_argument("--maps-data", default=None,
                    help="JSON file of the maps' rings: read where a task's output.h5 is not "
                         "here, written again with the maps read here "
                         "(scripts/campaign_data.sh: the campaign's data file with -maps.json, "
                         "docs/data/paper-campaign-maps.json)")
    ap.add_argument("--maps-only", action="store_true",
                    help="only bring --maps-data up to date with the HDF5 files here (what "
                         "`campaign_data.sh run` does after each task)")
    ap.add_argument("--remaining", default=None,
                    help="the `remaining:` line of `rodflow status` (what is queued, in CPU-hours)")
    ap.add_argument("--figures-rel", default="figures/paper",
                    help="the figures' folder, relative to the output file's folder")
    ap.add_argument("--planned-tasks", type=int,
                    help="tasks of the whole campaign (default: those of the campaign file's "
                         "passes that are not optional, and of the optional ones where the "
                         "database has their tasks)")
    ap.add_argument("--campaign", default=str(REPO / "config/campaigns/nagy2017.toml"),
                    help="the campaign file whose grid this is (default: %(default)s)")
    a = ap.parse_args()
    use_campaign(Campaign(a.campaign))
    a.campaign_rel = os.path.relpath(os.path.abspath(a.campaign), REPO)
    if a.maps_only and not a.maps_data:
        ap.error("--maps-only needs --maps-data")
    if not a.maps_only and not a.out:
        ap.error("--out is required (unless --maps-only)")
    if not os.path.exists(a.db):
        sys.exit(f"campaign_report: database {a.db} does not exist")
    # Read-only: the report never writes to the campaign (a worker may be running).
    con = sqlite3.connect(pathlib.Path(a.db).resolve().as_uri() + "?mode=ro", uri=True)
    try:
        QUANTITIES[:] = [q["column"] for q in vocabulary.fitted(con)]
    except vocabulary.OldDatabase as e:
        sys.exit(f"campaign_report: {e}")
    tasks = read_tasks(con)
    a.pass6 = any((qkey(t["q"]), ikey(t["i"]), t["seed"]) in OPTIONAL_TASKS
                  and t["state"] != "cancelled" for t in tasks)
    if a.planned_tasks is None:
        a.planned_tasks = len(CAMPAIGN.tasks()) + (len(OPTIONAL_TASKS) if a.pass6 else 0)
    results = read_results(con)
    try:
        if a.maps_only:
            committed = load_maps_data(a.maps_data)
            update_maps_data(a.maps_data, task_rings(results, a.workdir, committed)[0], committed)
            return
        maps, maps_note = read_maps(results, a.workdir, a.maps_data)
    except MapsDataError as e:
        sys.exit(f"campaign_report: {e}")
    points = read_points(con)
    fits = read_curves(con)
    out = []
    section_header(out, a, results, fits)
    section_progress(out, a, tasks)
    section_provenance(out, results)
    section_results(out, results)
    section_quasistatic(out, points, fits, results)
    section_seed_errors(out, results)
    section_cost(out, results)
    section_verdicts(out, Data(fits, points, maps, maps_note, results))
    section_figures(out, a)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write("\n".join(out).rstrip() + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
