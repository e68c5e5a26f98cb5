"""A campaign file (config/campaigns/*.toml, docs/reference/campaign-file.md) read for
the scripts: its passes' points (Q, log10 I, seed), the N and target errors of its
blocks, its data file and fit window.

`rodflow campaign` is the reader that checks a file and makes its tasks; this one
only takes the grid from a file that rodflow reads (the same keys: a block's I key
replaces any of [defaults], a block's key overrides the defaults'), so that a script
states no grid of its own. Python 3.11's tomllib; no other dependency.
"""
import math
import os
import tomllib

# RunParams{}'s values (engine/sim/shear_run.hpp; docs/reference/parameters.md) of the
# run parameters the scripts read, for a file that does not set them.
RUN_DEFAULTS = {"particles": 1000, "target-error": 0.0, "seeds": [1], "pressure": 1e-3,
                "restitution": 0.5, "dt-fraction": 0.01, "polydispersity": 0.1,
                "friction": 0.0, "strain-equilibrate": 25.0, "strain-average": 5.0,
                "strain-max": 100.0, "target-quantity": "mu", "strain-steady-min": 0.0}
I_KEYS = ("inertial", "log10-inertial", "log10-inertial-range")


def qkey(q):
    return round(float(q), 6)


def ikey_log10(li):
    """The grid key of log10 I: to 0.01, as campaign_report's ikey."""
    return round(float(li), 2)


def _list(v):
    return list(v) if isinstance(v, list) else [v]


def _log10_inertials(table):
    """The block's log10 I values, or None when the table has no I key."""
    if "inertial" in table:
        return [math.log10(i) for i in _list(table["inertial"])]
    if "log10-inertial" in table:
        return [float(x) for x in _list(table["log10-inertial"])]
    if "log10-inertial-range" in table:
        lo, hi, n = table["log10-inertial-range"]
        n = int(n)
        return [lo + (hi - lo) * k / (n - 1) for k in range(n)]
    return None


class Block:
    def __init__(self, block, defaults):
        # Every key of the block as the run sees it (the defaults', then the block's).
        self.settings = {**{k: v for k, v in defaults.items() if k not in I_KEYS}, **block}
        get = self.setting
        self.qs = [qkey(q) for q in _list(get("q", 1.0))]
        lis = _log10_inertials(block)
        if lis is None:
            lis = _log10_inertials(defaults)
        if lis is None:
            lis = [-2.0]  # RunParams{}'s I = 10^-2
        self.log10_is = [ikey_log10(li) for li in lis]
        self.seeds = [int(s) for s in _list(get("seeds"))]
        self.particles = int(get("particles"))
        self.target_error = float(get("target-error"))
        self.frictions = [float(m) for m in _list(get("friction"))]

    def setting(self, key, default=None):
        """Run parameter key as this block's runs see it: the block's, the defaults',
        else RunParams{}'s (RUN_DEFAULTS), else default."""
        return self.settings.get(key, RUN_DEFAULTS.get(key, default))

    def points(self):
        """(Q, log10 I, seed) of every task, in the block's order."""
        return [(q, li, s) for q in self.qs for s in self.seeds for li in self.log10_is]


class Pass:
    def __init__(self, table, defaults):
        self.name = table["name"]
        self.description = table.get("description", "")
        self.optional = bool(table.get("optional", False))
        self.blocks = [Block(b, defaults) for b in table.get("block", [])]

    def points(self):
        return [p for b in self.blocks for p in b.points()]


class Campaign:
    def __init__(self, path):
        self.file = path
        with open(path, "rb") as f:
            t = tomllib.load(f)
        self.name = t["name"]
        self.description = t.get("description", "")
        data = t.get("data", "")
        self.data = (os.path.normpath(os.path.join(os.path.dirname(path), data))
                     if data and not os.path.isabs(data) else data)
        defaults = t.get("defaults", {})
        self.defaults = defaults
        self.floors = t.get("floors", {})
        self.passes = [Pass(p, defaults) for p in t.get("pass", [])]
        self.fit = t.get("fit", {})
        self.repair = t.get("repair")

    def blocks(self):
        return [b for p in self.passes for b in p.blocks]

    def tasks(self, optional=False):
        """The distinct (Q, log10 I, seed) of the passes that are not optional (and of
        the optional ones with optional=True), in file order: a pass that lists a
        chain's higher I again adds nothing."""
        seen = {}
        for p in self.passes:
            if p.optional and not optional:
                continue
            for pt in p.points():
                seen.setdefault(pt, None)
        return list(seen)

    def optional_tasks(self):
        """The (Q, log10 I, seed) that only the optional passes add."""
        base = set(self.tasks())
        return [pt for pt in self.tasks(optional=True) if pt not in base]

    def optional_names(self):
        return [p.name for p in self.passes if p.optional]

    def grid(self):
        """The distinct (Q, log10 I) of every pass, each seed and pass together."""
        return list(dict.fromkeys((q, li) for q, li, _ in self.tasks(optional=True)))

    def log10_is(self):
        """Every log10 I of the file, from the highest down."""
        return sorted({li for _, li in self.grid()}, reverse=True)

    def full_qs(self):
        """The Q that run at every I of the file, in increasing order."""
        lis = set(self.log10_is())
        return sorted(q for q in {q for q, _ in self.grid()}
                      if {li for qq, li in self.grid() if qq == q} == lis)

    def extra_points(self):
        """The (Q, log10 I) of the other Q, by Q, I from the highest down."""
        full = set(self.full_qs())
        return sorted(((q, li) for q, li in self.grid() if q not in full),
                      key=lambda p: (p[0], -p[1]))

    def particles(self):
        return sorted({b.particles for b in self.blocks()})

    def target_errors(self):
        return sorted({b.target_error for b in self.blocks()})

    def frictional(self):
        """Whether any block has grains with friction (mu_p > 0)."""
        return any(m > 0 for b in self.blocks() for m in b.frictions)
