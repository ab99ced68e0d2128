"""Names and helpers every module shares: state names and units, the strategy names, sort keys."""

import math
import os
from collections import OrderedDict

import numpy as np



HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # report/, beside paper_data.json
STATES = ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]
UNITS = dict([(s, "m") for s in STATES[:3]] + [(s, "m/s") for s in STATES[3:6]]
             + [(s, "rad") for s in STATES[6:9]] + [(s, "rad/s") for s in STATES[9:]])
STRATEGIES = ("interp", "forward", "backward")
# SPEC 6.3: hmax is searched over (0, 2] s, so 2 means "no limit found".
HMAX_CEILING = 2.0
# SPEC 4.2: the paper's error budget for choosing H.
E_POS_LIMIT = 0.10

# The control application's section is on a page of its own beside index.html.
CONTROL_PAGE = "control.html"

# How to produce each study's folder; the page quotes these when something is missing.
RUN = OrderedDict([
    ("eigen", "build/quadmr study eigen"),
    ("table2", "build/quadmr study table2"),
    ("worst-variable", "build/quadmr study worst-variable"),
    ("speedup", "build/quadmr study speedup"),
    ("work-precision", "build/quadmr study work-precision"),
    ("stability", "build/quadmr study stability"),
    ("crossover", "build/quadmr study crossover"),
    ("control", "build/quadmr study control"),
    ("scale", "build/quadmr study scale"),
    ("bench", "bench/run_bench.sh"),
])


def to_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def strategy_key(name):
    """'mr-euler-forward', 'Forw.', 'forward' -> 'forward'; other names unchanged."""
    low = name.lower()
    for s in STRATEGIES:
        if s[:4] in low:
            return s
    return name


def natural_key(value):
    """Sort strategies in the paper's order, numbers numerically, then text."""
    if isinstance(value, tuple):
        return tuple(natural_key(v) for v in value)
    s = strategy_key(str(value))
    rank = STRATEGIES.index(s) if s in STRATEGIES else len(STRATEGIES)
    v = to_float(value)
    return (rank, 0 if not math.isnan(v) else 1, 0.0 if math.isnan(v) else v, str(value))


def label_of(key):
    """A key tuple as text; empty parts dropped ('none' is a partition's name: kept)."""
    return " ".join(str(k) for k in key if str(k) not in ("", "-", "n/a"))


def finite(a):
    a = np.asarray(a, dtype=float)
    return a[np.isfinite(a)]
