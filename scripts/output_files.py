"""Reading a task's output.h5 from the Python scripts (plot_campaign.py,
campaign_report.py): the check that a file belongs to its task."""
import sys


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
