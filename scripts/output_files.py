"""Reading a task's output.h5 from the Python scripts (plot_campaign.py,
campaign_report.py): the check that a file belongs to its task, and the
committed stand-in for files on another machine (the maps data)."""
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
