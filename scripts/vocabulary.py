"""The output quantities as a rodflow database describes them (table
`quantities`, written from the engine's vocabulary whenever rodflow opens the
file): the Python scripts take the quantity names, results columns, units and
plot symbols from here instead of keeping their own lists."""
import sqlite3


class OldDatabase(RuntimeError):
    pass


def quantities(con):
    """Every quantity, in the vocabulary's order: dicts with name, column (results
    column or None), unit, symbol (matplotlib mathtext, without $), meaning, applies
    ('all', 'rods' or 'friction'), fit ('none', 'alpha', 'alpha_z') and target (bool)."""
    try:
        rows = con.execute(
            "select name, result_column, unit, symbol, meaning, applies, fit, target "
            "from quantities order by position, name").fetchall()
    except sqlite3.OperationalError as e:
        raise OldDatabase(
            f"this database has no table quantities ({e}): it was written by an older "
            "rodflow; open it once with this one (e.g. `rodflow status --db FILE`) to "
            "migrate it") from e
    if not rows:
        raise OldDatabase("this database's table quantities is empty: open it once with "
                          "rodflow (e.g. `rodflow status --db FILE`) to fill it")
    keys = ["name", "column", "unit", "symbol", "meaning", "applies", "fit", "target"]
    out = [dict(zip(keys, r)) for r in rows]
    for q in out:
        q["target"] = bool(q["target"])
    return out


def result_quantities(con):
    """The quantities with a results column (mean in `column`, error in `column_err`)."""
    return [q for q in quantities(con) if q["column"]]


def fitted(con):
    """The quantities with a quasi-static fit (aggregate's curves), in order."""
    return [q for q in quantities(con) if q["fit"] != "none"]


def tasks_inertial(con):
    """The column of table tasks that holds the inertial number: `inertial` (the
    parameter's name) from schema 9 on; `inertial_number` in a file written
    before and not opened by rodflow since (a read-only open does not migrate)."""
    columns = {r[1] for r in con.execute("pragma table_info(tasks)")}
    if "inertial" in columns:
        return "inertial"
    if "inertial_number" in columns:
        return "inertial_number"
    raise OldDatabase("this database's table tasks has no column inertial (nor the "
                      "inertial_number of schemas before 9): not a rodflow database?")


def defined_for(quantity, q, friction=0.0):
    """Whether `quantity` is defined for a run of aspect ratio q and friction
    coefficient mu_p (orientation is not, for spheres; the measures of friction
    are not, for mu_p = 0)."""
    if quantity["applies"] == "rods":
        return q > 1.0
    if quantity["applies"] == "friction":
        return friction > 0.0
    return True
