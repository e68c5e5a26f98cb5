"""Reading a task's output.h5 from the Python scripts (plot_campaign.py,
campaign_report.py): the check that a file belongs to its task, the committed
stand-in for files on another machine (the maps data), and a task's
dissipation map from either."""
import json
import os
import sys


def open_task_output(workdir, task_id, task_hash, h5py):
    """This task's output.h5 under workdir, open, or None (not here, no h5py, unreadable,
    another task's file); the caller closes it."""
    path = os.path.join(workdir, f"task-{task_id}", "output.h5") if workdir else None
    if not (h5py and path and os.path.exists(path)):
        return None
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        print(f"{path}: not readable ({e}): skipped", file=sys.stderr)
        return None
    if not bound_to_task(f, path, task_hash):
        f.close()
        return None
    return f


class MapsDataError(Exception):
    """A maps data file that is there but not readable as one."""


def load_maps_data(path):
    """The committed rings of the maps and theta distributions (campaign_report.py's
    --maps-data file), {params_hash: row}; empty without the file. A file that is there
    but not readable as one raises MapsDataError: it is never replaced by less."""
    if not path or not os.path.exists(path):
        return {}
    try:
        with open(path) as f:
            rows = json.load(f)["maps"]
        return {row["params_hash"]: row for row in rows}
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise MapsDataError(f"{path} is not a maps data file of scripts/campaign_report.py "
                            f"({type(e).__name__}: {e}); fix or remove it (git checkout)")


def bound_to_task(f, path, task_hash):
    """Whether output.h5 (open as f) is this task's: it names its task in the root
    attribute params_hash. One of another task (a work directory reused by another
    campaign) is skipped with a warning; one written before task binding has no
    attribute and is taken as it is."""
    stored = f.attrs.get("params_hash")
    if stored is None:
        return True
    if isinstance(stored, bytes):
        stored = stored.decode()
    if task_hash and stored != task_hash:
        print(f"{path}: output of another task (params_hash {stored}, this task's is "
              f"{task_hash}): skipped", file=sys.stderr)
        return False
    return True


# A map's rings as rodflow writes them (dissipation/... in output.h5; the committed rows
# carry the same keys). ring_area: each ring's area on the mean particle, so that no
# formula is repeated here.
RING_KEYS = ("power_density", "ring_lower", "ring_upper", "ring_area")
THETA_KEYS = ("theta_bins", "theta_pdf")
MAP_KEYS = RING_KEYS + THETA_KEYS


def read_ring_data(f):
    """The rings of one task's dissipation map from its open output.h5: {"power_density",
    "ring_lower", "ring_upper", "ring_area"} (and "theta_bins", "theta_pdf") as lists, or
    None when the file has no map."""
    if "dissipation" not in f:
        return None
    # (files written before ring_area existed lack it: the committed row then gives it)
    rings = {k: [float(v) for v in f[f"dissipation/{k}"][:]] for k in RING_KEYS
             if f"dissipation/{k}" in f}
    if "orientation" in f:  # for scripts/plot_campaign.py's theta distributions
        rings.update({k: [float(v) for v in f[f"orientation/{k}"][:]] for k in THETA_KEYS})
    return rings


def task_map(workdir, task_id, task_hash, h5py, committed):
    """One task's map: its output.h5's rings under workdir where that is here and
    readable, the committed row (committed: load_maps_data's) filling the keys the file
    lacks; the committed row alone without a readable file; None without either."""
    rings = None
    f = open_task_output(workdir, task_id, task_hash, h5py)
    if f is not None:
        with f:
            try:
                rings = read_ring_data(f)
            except (OSError, KeyError):  # an older file without the ring bounds
                rings = None
    row = committed.get(task_hash)
    if rings is not None and row:
        rings = {**{k: row[k] for k in MAP_KEYS if k in row}, **rings}
    return rings if rings is not None else row


def first_cap_ring(lower):
    """The index of a map's first cap ring from its rings' lower bounds: band rings first
    (0, 1/n, ...), then cap rings (0, pi/2n, ...), so the last bound equal to zero; 0 for
    a map without band rings."""
    zeros = [k for k, v in enumerate(lower) if v == 0.0]
    return zeros[-1] if zeros else 0
