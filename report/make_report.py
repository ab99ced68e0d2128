#!/usr/bin/python3
"""Turn a quadmr results folder into one HTML page with figures beside it.

    /usr/bin/python3 report/make_report.py --results results --out report/out

Reads results/<study>/ as SPEC 6.3 lists them (eigen, table2, worst-variable, speedup,
work-precision, stability, control, bench) and the paper's published numbers from
paper_data.json next to this script.  Writes OUT/index.html and OUT/*.png (and *.svg
with --svg).  A missing study or file becomes a message in the page and one line on
stderr naming the command to run; the rest of the page still builds.

Only the standard library, numpy and matplotlib (Agg) are used, so Debian's
python3-matplotlib and python3-numpy are enough.
"""

import argparse
import csv
import datetime
import glob
import html
import json
import math
import os
import re
import sys
from collections import OrderedDict

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    import numpy as np
except ImportError as exc:  # the python3 first on PATH may lack them
    sys.exit("make_report: %s; run with /usr/bin/python3 (Debian's python3-matplotlib "
             "and python3-numpy, installed by scripts/install-deps.sh)" % exc)

HERE = os.path.dirname(os.path.abspath(__file__))
STATES = ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]
UNITS = dict([(s, "m") for s in STATES[:3]] + [(s, "m/s") for s in STATES[3:6]]
             + [(s, "rad") for s in STATES[6:9]] + [(s, "rad/s") for s in STATES[9:]])
STRATEGIES = ("interp", "forward", "backward")
# SPEC 6.3: hmax is searched over (0, 2] s, so 2 means "no limit found".
HMAX_CEILING = 2.0
# SPEC 4.2: the paper's error budget for choosing H.
E_POS_LIMIT = 0.10

# How to produce each study's folder; the page quotes these when something is missing.
RUN = OrderedDict([
    ("eigen", "build/quadmr study eigen"),
    ("table2", "build/quadmr study table2"),
    ("worst-variable", "build/quadmr study worst-variable"),
    ("speedup", "build/quadmr study speedup"),
    ("work-precision", "build/quadmr study work-precision"),
    ("stability", "build/quadmr study stability"),
    ("control", "build/quadmr study control"),
    ("bench", "bench/run_bench.sh"),
])


# ----------------------------------------------------------------------------- data

class ResultProblem(Exception):
    """A results file is missing or unusable; the page shows `message` in place of the part."""

    def __init__(self, study, message):
        super().__init__(message)
        self.study = study
        self.message = message

    def advice(self):
        return "%s: run `%s`, then rebuild the report." % (self.message, RUN.get(self.study, "build/quadmr study " + self.study))


def to_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


class Table:
    """A CSV file held column by column: stability/rho.csv can have ~10^6 rows, too many
    for a dict per row.  Values stay text until a caller asks for numbers."""

    def __init__(self, columns, data, name=""):
        self.columns = columns
        self.data = data
        self.name = name
        self._num = {}
        self._numeric = {}

    @classmethod
    def read(cls, path, name):
        with open(path, newline="") as f:
            reader = csv.reader(f, skipinitialspace=True)
            columns = [c.strip() for c in next(reader, [])]
            if not columns:
                raise ValueError("empty file")
            data = OrderedDict((c, []) for c in columns)
            # Appending cell by cell beats building row lists and transposing on 10^6 rows.
            appends = [v.append for v in data.values()]
            n = len(columns)
            for row in reader:
                if len(row) != n:
                    if not row:
                        continue
                    row = (row + [""] * n)[:n]
                for add, v in zip(appends, row):
                    add(v)
        return cls(columns, data, name)

    def __len__(self):
        return len(self.data[self.columns[0]]) if self.columns else 0

    def has(self, *names):
        return all(n in self.data for n in names)

    def text(self, name):
        return self.data[name]

    def num(self, name):
        if name not in self._num:
            try:
                self._num[name] = np.array(self.data[name], dtype=float)
            except ValueError:  # some cells are not numbers: those become nan
                self._num[name] = np.array([to_float(v) for v in self.data[name]], dtype=float)
        return self._num[name]

    def is_numeric(self, name):
        """True when every non-empty value parses as a number (nan and inf count)."""
        if name not in self._numeric:
            vals = [v for v in self.data[name] if v != ""]
            try:
                np.array(vals, dtype=float)
                self._numeric[name] = bool(vals)
            except ValueError:
                self._numeric[name] = False
        return self._numeric[name]

    def varies(self, name):
        return len(set(self.data[name])) > 1

    def subset(self, idx):
        idx = list(idx)
        return Table(self.columns, OrderedDict((c, [v[i] for i in idx]) for c, v in self.data.items()), self.name)

    def where(self, name, value):
        return self.subset(i for i, v in enumerate(self.data[name]) if v == value)

    def groups(self, names):
        """[(key tuple, index array)] in order of first appearance."""
        out = OrderedDict()
        for i, key in enumerate(zip(*[self.data[n] for n in names]) if names else [()] * len(self)):
            out.setdefault(key, []).append(i)
        return [(k, np.array(v, dtype=int)) for k, v in out.items()]

    def rows(self):
        return [dict(zip(self.columns, vals)) for vals in zip(*self.data.values())]

    def require(self, study, *names):
        lacking = [n for n in names if n not in self.data]
        if lacking:
            raise ResultProblem(study, "%s lacks the column(s) %s (it has %s)" % (
                self.name, ", ".join(lacking), ", ".join(self.columns)))
        return self


class Results:
    """The results folder; a missing or unreadable file raises ResultProblem."""

    def __init__(self, root):
        self.root = root

    def path(self, study, name=""):
        return os.path.join(self.root, study, name)

    def _locate(self, study, name):
        if not os.path.isdir(self.path(study)):
            raise ResultProblem(study, "the study `%s` has no results (%s is missing)" % (study, self.path(study)))
        path = self.path(study, name)
        if not os.path.isfile(path):
            failed = self.failure(study)
            if failed:  # one message for the study, not one per file it did not write
                raise ResultProblem(study, "the study `%s` did not finish (meta.json: %s)" % (study, failed))
            raise ResultProblem(study, "%s is missing" % path)
        return path

    def meta(self, study):
        try:
            with open(self.path(study, "meta.json")) as f:
                meta = json.load(f)
            return meta if isinstance(meta, dict) else {}
        except (OSError, ValueError):
            return {}

    def failure(self, study):
        """The reason meta.json gives when the study's status is not ok, else ''."""
        meta = self.meta(study)
        status = str(meta.get("status", "ok"))
        if status.lower() == "ok":
            return ""
        return "status %s, %s" % (status, meta.get("error") or meta.get("reason") or "no reason given")

    def table(self, study, name):
        path = self._locate(study, name)
        try:
            tbl = Table.read(path, "%s/%s" % (study, name))
        except (OSError, ValueError, csv.Error) as exc:
            raise ResultProblem(study, "%s cannot be read (%s)" % (path, exc))
        if not len(tbl):
            raise ResultProblem(study, "%s has no rows" % path)
        return tbl

    def json(self, study, name):
        path = self._locate(study, name)
        try:
            with open(path) as f:
                return json.load(f)
        except (OSError, ValueError) as exc:
            raise ResultProblem(study, "%s cannot be read (%s)" % (path, exc))

    def optional(self, loader, study, name):
        try:
            return loader(study, name)
        except ResultProblem:
            return None


# ------------------------------------------------------------------------ formatting

class Raw(str):
    """HTML that must not be escaped again."""


def esc(text):
    return text if isinstance(text, Raw) else html.escape(str(text))


def fmt(x, digits=4):
    if x is None or x == "":
        return "–"
    if isinstance(x, bool):
        return "true" if x else "false"
    v = to_float(x)
    if math.isnan(v):
        return str(x) if isinstance(x, str) and x.lower() != "nan" else "nan"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if v == int(v) and abs(v) < 1e12:
        return str(int(v))
    return "%.*g" % (digits, v)


def pct(frac, digits=2):
    v = to_float(frac)
    return "–" if math.isnan(v) else "%.*f %%" % (digits, 100 * v)


def tag(name, inner, cls=None):
    return Raw("<%s%s>%s</%s>" % (name, ' class="%s"' % cls if cls else "", esc(inner), name))


def html_table(headers, rows, row_classes=None, cls=None):
    out = ['<table%s><thead><tr>' % (' class="%s"' % cls if cls else "")]
    out += ["<th>%s</th>" % esc(h) for h in headers]
    out.append("</tr></thead><tbody>")
    for i, row in enumerate(rows):
        rc = row_classes[i] if row_classes else None
        out.append("<tr%s>" % (' class="%s"' % rc if rc else ""))
        out += ["<td>%s</td>" % esc(c) for c in row]
        out.append("</tr>")
    out.append("</tbody></table>")
    return Raw("".join(out))


def table_html(tbl, max_rows=300, row_classes=None):
    """Any Table as HTML, numbers shortened; long files are cut with a note."""
    rows = [[fmt(v) if tbl.is_numeric(c) else v for c, v in zip(tbl.columns, vals)]
            for vals in zip(*tbl.data.values())]
    note = ""
    if len(rows) > max_rows:
        note = "<p class=note>First %d of %d rows; the whole file is %s.</p>" % (max_rows, len(rows), esc(tbl.name))
        rows = rows[:max_rows]
    return Raw(html_table(tbl.columns, rows, row_classes) + note)


def json_html(obj):
    """Any JSON value as nested HTML tables (meta.json, suggested.json, peers)."""
    if isinstance(obj, dict):
        return html_table(["key", "value"], [[k, json_html(v)] for k, v in obj.items()], cls="kv")
    if isinstance(obj, list):
        if all(isinstance(v, dict) for v in obj) and obj:
            keys = list(OrderedDict((k, 0) for v in obj for k in v))
            return html_table(keys, [[json_html(v.get(k, "")) for k in keys] for v in obj])
        if all(not isinstance(v, (dict, list)) for v in obj):
            return Raw(esc(", ".join(v if isinstance(v, str) else fmt(v, 6) for v in obj)))
        return Raw("<br>".join(json_html(v) for v in obj))
    return Raw(esc(obj if isinstance(obj, str) else fmt(obj, 8)))


def details(summary, inner):
    return Raw("<details><summary>%s</summary>%s</details>" % (esc(summary), esc(inner)))


def para(text, cls=None):
    return tag("p", text, cls)


def find_key(obj, names):
    """First value under any of `names` anywhere in a nested JSON value."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k.lower() in names and not isinstance(v, (dict, list)):
                return v
        for v in obj.values():
            found = find_key(v, names)
            if found is not None:
                return found
    elif isinstance(obj, list):
        for v in obj:
            found = find_key(v, names)
            if found is not None:
                return found
    return None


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


# --------------------------------------------------------------------------- figures

def subplots(nrows=1, ncols=1, w=5.2, h=3.6, **kw):
    return plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False,
                        layout="constrained", **kw)


def marker_cycle(i):
    colors = plt.get_cmap("tab10").colors
    return dict(color=colors[i % 10], marker="os^vDP*Xh<>"[(i // 10) % 11])


def outside_legend(ax, **kw):
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", frameon=False, **kw)


def log_if_wide(ax, axis, values):
    v = finite(values)
    if len(v) and v.min() > 0 and v.max() / v.min() > 100:
        (ax.set_xscale if axis == "x" else ax.set_yscale)("log")


def boxplot(ax, groups, labels, ylabel, highlight=()):
    """One box per group with the runs drawn over it, so 5 runs are not read as a distribution."""
    data = [finite(g) for g in groups]
    keep = [i for i, d in enumerate(data) if len(d)]
    if not keep:
        ax.text(0.5, 0.5, "no finite values", ha="center", transform=ax.transAxes)
        return
    bp = ax.boxplot([data[i] for i in keep], showmeans=True, patch_artist=True)
    for j, i in enumerate(keep):
        bp["boxes"][j].set_facecolor("#f6c28b" if labels[i] in highlight else "#cfe0f3")
        xs = j + 1 + np.linspace(-0.12, 0.12, len(data[i])) if len(data[i]) > 1 else [j + 1]
        ax.plot(xs, data[i], ".", color="k", alpha=0.5, ms=3)
    ax.set_xticks(range(1, len(keep) + 1), [labels[i] for i in keep], rotation=30, ha="right")
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)


# ---------------------------------------------------------------------------- report

class Section:
    def __init__(self, sid, title):
        self.sid = sid
        self.title = title
        self.parts = []
        self._shown = set()

    def add(self, *fragments):
        self.parts.extend(fragments)

    def problem(self, message):
        # Several parts of one section often miss the same folder: say it once.
        if message not in self._shown:
            self._shown.add(message)
            self.add(para(message, "missing"))


class Report:
    def __init__(self, results, out, paper, svg=False, strict=False):
        self.results = results
        self.out = out
        self.paper = paper
        self.svg = svg
        self.strict = strict
        self.sections = []
        self.facts = {}  # numbers each section found, compared with the paper at the end
        self._warned = set()
        self._names = set()

    def warn(self, line):
        if line not in self._warned:
            self._warned.add(line)
            print("make_report: " + line, file=sys.stderr)

    def section(self, sid, title, intro, parts):
        sec = Section(sid, title)
        if intro:
            sec.add(para(intro))
        for part in parts:
            self.attempt(sec, part)
        self.sections.append(sec)
        return sec

    def attempt(self, sec, part):
        try:
            part(self, sec)
        except ResultProblem as exc:
            self.problem(sec, exc)
        except Exception as exc:  # a malformed file must not cost the whole page
            if self.strict:
                raise
            msg = "could not draw %s (%s: %s)" % (part.__name__.replace("part_", ""), type(exc).__name__, exc)
            if sec.sid in RUN:
                msg += "; check results/%s or rerun `%s`" % (sec.sid, RUN[sec.sid])
            sec.problem(msg)
            self.warn(msg)
        finally:
            plt.close("all")

    def problem(self, sec, exc):
        sec.problem(exc.advice())
        self.warn(exc.advice())

    def json_or_note(self, sec, study, name):
        """A JSON file the part can do without: {} and a note when it is missing."""
        try:
            obj = self.results.json(study, name)
            return obj if isinstance(obj, dict) else {}
        except ResultProblem as exc:
            self.problem(sec, exc)
            return {}

    def figure(self, fig, name, caption):
        base = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
        stem, n = base, 2
        while stem in self._names:
            stem, n = "%s_%d" % (base, n), n + 1
        self._names.add(stem)
        fig.savefig(os.path.join(self.out, stem + ".png"), dpi=110, bbox_inches="tight")
        link = ""
        if self.svg:
            fig.savefig(os.path.join(self.out, stem + ".svg"), bbox_inches="tight")
            link = ' (<a href="%s.svg">SVG</a>)' % stem
        plt.close(fig)
        return Raw('<figure><img src="%s.png" alt="%s"><figcaption>%s%s</figcaption></figure>'
                   % (stem, esc(caption), esc(caption), link))


# ----------------------------------------------------------------------- overview

def part_overview(rep, sec):
    rows = []
    for study, cmd in RUN.items():
        folder = rep.results.path(study)
        code = Raw("<code>%s</code>" % esc(cmd))
        if not os.path.isdir(folder):
            rows.append([study, tag("span", "missing", "bad"), "", "", code])
            continue
        meta = rep.results.meta(study)
        failed = rep.results.failure(study)
        wall = find_key(meta, ("wall_time_s", "wall_time", "wall_s", "elapsed_s"))
        rows.append([study, tag("span", failed, "bad") if failed else "ok", ", ".join(sorted(os.listdir(folder))),
                     fmt(wall) if wall is not None else "", code])
    sec.add(html_table(["study", "status", "files found", "wall time [s]", "command"], rows))
    ours = next((c for c in (find_key(rep.results.meta(s), ("cpu", "cpu_model", "processor", "machine"))
                             for s in RUN) if c), None)
    m = rep.paper["machine"]
    sec.add(para("Paper's machine: %s, %s %s. Ours: %s. Times are therefore compared as "
                 "ratios, not as absolute numbers." % (m["cpu"], m["memory"], m["kind"],
                                                        ours or "not recorded in meta.json")))


# ------------------------------------------------------------------------- table 2

def part_table2(rep, sec):
    tbl = rep.results.table("table2", "table2.csv").require(
        "table2", "strategy", "H", "m", "e_pos_paper", "time_us_mean")
    ours = {}
    for r in tbl.rows():
        ours.setdefault(strategy_key(r["strategy"]), []).append(r)
    for rs in ours.values():  # the paper's case order: (H,2), (H,4), (H/2,2), (H/2,4)
        rs.sort(key=lambda r: (-to_float(r["H"]), to_float(r["m"])))
    paper = {}
    for r in rep.paper["table2"]["rows"]:
        paper.setdefault(r["strategy"], []).append(r)

    def err_cell(e):
        return tag("span", pct(e), "bad") if to_float(e) >= E_POS_LIMIT else pct(e)

    rows, pairs = [], []
    for s in sorted(set(paper) | set(ours), key=natural_key):
        pr, orr = paper.get(s, []), ours.get(s, [])
        for i in range(max(len(pr), len(orr))):
            p = pr[i] if i < len(pr) else None
            o = orr[i] if i < len(orr) else None
            cells = [p["case"] if p else "", s]
            cells += [fmt(p["H"]), p["m"], err_cell(p["e_pos"]), fmt(p["time_us"])] if p else [""] * 4
            if o:
                cells += [fmt(o["H"]), o["m"], err_cell(o["e_pos_paper"]),
                          err_cell(o.get("e_pos_exact", "")),
                          "%s ± %s" % (fmt(o["time_us_mean"]), fmt(o.get("time_us_std", ""), 2)),
                          fmt(o.get("time_us_median", "")),
                          fmt(o.get("rhs_slow", "")), fmt(o.get("rhs_fast", ""))]
            else:
                cells += [""] * 8
            rows.append(cells)
            pairs.append((s, p, o))
    sec.add(html_table(["case", "strategy", "paper H [s]", "paper m", "paper e_pos", "paper time [µs]",
                        "our H [s]", "our m", "our e_pos (RK4 ref.)", "our e_pos (CVODE ref.)",
                        "our time [µs] mean ± std", "our time [µs] median", "RHS slow", "RHS fast"],
                       rows, cls="wide"))
    sec.add(para("e_pos is the maximum position relative error (SPEC 3); red marks e_pos ≥ 10 %%, "
                 "the paper's budget. The paper's times were measured on %s; ours on this machine. "
                 "The paper's rule uses the mean of the runs; the median beside it shows where one "
                 "disturbed run moved the mean." % rep.paper["machine"]["cpu"], "note"))

    # Figure: errors and times case by case, the paper's bars beside ours.
    fig, axs = subplots(1, 2, w=6.2)
    a1, a2 = axs[0]
    x = np.arange(len(pairs))
    labels = ["%s\n%d" % (s[:4], i + 1) for i, (s, _, _) in enumerate(pairs)]
    for ax, pkey, okey, ylabel in ((a1, "e_pos", "e_pos_paper", "max position relative error [%]"),
                                   (a2, "time_us", "time_us_mean", "mean execution time [µs]")):
        scale = 100.0 if pkey == "e_pos" else 1.0
        pv = [scale * p[pkey] if p else math.nan for _, p, _ in pairs]
        ov = [scale * to_float(o[okey]) if o else math.nan for _, _, o in pairs]
        ax.bar(x - 0.2, pv, 0.4, label="paper", color="#999999")
        ax.bar(x + 0.2, ov, 0.4, label="ours", color="#1f77b4")
        ax.set_xticks(x, labels, fontsize="small")
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
        log_if_wide(ax, "y", pv + ov)
    a1.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    a1.legend(fontsize="small")
    a2.set_yscale("log")
    sec.add(rep.figure(fig, "table2", "Table 2 case by case: error (left) and mean execution time "
                       "(right, log axis), the paper's (grey) beside ours (blue). Case numbers as in the paper."))

    chosen = {s: to_float(rs[0]["H"]) for s, rs in ours.items() if rs}
    within = [(to_float(r["time_us_mean"]), s, r) for s, rs in ours.items() for r in rs
              if to_float(r["e_pos_paper"]) < E_POS_LIMIT]
    ratios = [to_float(o["time_us_mean"]) / p["time_us"] for _, p, o in pairs if p and o]
    rep.facts["table2"] = dict(chosen=chosen, best=min(within, key=lambda w: w[0]) if within else None,
                               time_ratio=float(np.median(finite(ratios))) if len(finite(ratios)) else None)


def part_table2_search(rep, sec):
    tbl = rep.results.table("table2", "search.csv").require("table2", "strategy", "H")
    err = next((c for c in ("e_pos_paper", "e_pos", "e_pos_exact") if tbl.has(c)),
               next((c for c in tbl.columns if c.startswith("e_pos") or "err" in c), None))
    if err is None:
        raise ResultProblem("table2", "table2/search.csv has no error column (e_pos...)")
    chosen_col = next((c for c in tbl.columns if c.lower() in ("chosen", "selected")), None)
    by = [c for c in tbl.columns if c not in ("H", err, chosen_col) and tbl.varies(c)
          and (not tbl.is_numeric(c) or c == "m") and c.lower() not in ("status", "reason")]
    fig, ax = subplots(w=6.5, h=4.0)
    ax = ax[0][0]
    for i, (key, idx) in enumerate(sorted(tbl.groups(by), key=lambda g: natural_key(g[0]))):
        H, e = tbl.num("H")[idx], tbl.num(err)[idx]
        o = np.argsort(H)
        ax.plot(H[o], 100 * e[o], "-", label=label_of(key) or err, **marker_cycle(i))
        if chosen_col:
            pick = np.array([tbl.text(chosen_col)[j].lower() in ("1", "true", "yes", "chosen") for j in idx])
            ax.plot(H[pick], 100 * e[pick], "o", mfc="none", mec="k", ms=11)
    ax.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("macro step H [s]")
    ax.set_ylabel("max position relative error [%%] (%s)" % err)
    ax.grid(alpha=0.3)
    outside_legend(ax)
    sec.add(rep.figure(fig, "table2_search", "Every H the Table 2 rule tried; black rings mark the chosen H."
                       if chosen_col else "Every H the Table 2 rule tried."))
    sec.add(details("search.csv (%d rows)" % len(tbl), table_html(tbl)))


# --------------------------------------------------------------------------- eigen

def pick_times(times, count=6):
    """About `count` times spread over the trajectory, snapped to the ones present."""
    times = np.unique(finite(times))
    if len(times) <= count:
        return list(times)
    targets = np.linspace(times[0], times[-1], count)
    return sorted(set(times[np.argmin(abs(times - t))] for t in targets))


def timescale_gap(re_parts):
    """The time-scale separation in one spectrum: the largest ratio between consecutive
    |Re λ| sorted ascending (conjugate pairs share a real part).  Returns
    (ratio, width in units of the real axis, slow edge, fast edge) or None."""
    a = np.unique(np.round(np.abs(finite(re_parts)), 9))
    a = a[a > 1e-9]
    if len(a) < 2:
        return None
    k = int(np.argmax(a[1:] / a[:-1]))
    return a[k + 1] / a[k], a[k + 1] - a[k], a[k], a[k + 1]


def part_eigenvalues(rep, sec):
    tbl = rep.results.table("eigen", "eigenvalues.csv").require("eigen", "t", "index", "re", "im")
    t, re_, im = tbl.num("t"), tbl.num("re"), tbl.num("im")
    shown = pick_times(t)
    fig, axs = subplots(1, 2, w=5.6)
    ax = axs[0][0]
    cmap = plt.get_cmap("viridis")
    for i, ti in enumerate(shown):
        sel = t == ti
        ax.plot(re_[sel], im[sel], "os^vDP*Xh"[i % 9], ls="none", mfc="none", ms=7,
                color=cmap(i / max(1, len(shown) - 1)), label="t = %s s" % fmt(ti))
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("Re λ [1/s]")
    ax.set_ylabel("Im λ [1/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("closed-loop Jacobian eigenvalues")
    ax = axs[0][1]
    sc = ax.scatter(t, re_, c=np.abs(im), s=8, cmap="plasma")
    fig.colorbar(sc, ax=ax, label="|Im λ| [1/s]")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Re λ [1/s]")
    ax.grid(alpha=0.3)
    ax.set_title("real parts along the trajectory (%d times)" % len(np.unique(t)))
    sec.add(rep.figure(fig, "eigen_fig2", "Fig. 2: eigenvalues of the closed-loop Jacobian on the scenario's "
                       "trajectory, at %d times (left) and all times (right)." % len(shown)))

    rows, widths = [], []
    for ti in np.unique(finite(t)):
        gap = timescale_gap(re_[t == ti])
        if gap:
            widths.append(gap[1])
            if ti in shown:
                rows.append([fmt(ti), "−%s" % fmt(gap[3], 3), "−%s" % fmt(gap[2], 3), fmt(gap[1], 3), fmt(gap[0], 3)])
    sec.add(html_table(["t [s]", "fast side Re λ", "slow side Re λ", "gap width [1/s]", "ratio"], rows))
    sec.add(para("Gap = the largest ratio between consecutive |Re λ| in the spectrum at one time; its width "
                 "is what the paper reads as \"a gap of approximately five units\".", "note"))
    if widths:
        rep.facts["eigen_gap"] = (min(widths), float(np.median(widths)), max(widths))


def part_participation(rep, sec):
    tbl = rep.results.table("eigen", "participation.csv").require("eigen", "t", "mode", "state", "factor")
    eig = rep.results.optional(rep.results.table, "eigen", "eigenvalues.csv")
    shown = pick_times(tbl.num("t"), 3)
    fig, axs = subplots(1, len(shown), w=4.6, h=4.4)
    for ax, ti in zip(axs[0], shown):
        sub = tbl.subset(np.nonzero(tbl.num("t") == ti)[0])
        states = sorted(set(sub.text("state")), key=lambda s: (STATES.index(s) if s in STATES else 99, s))
        modes = sorted(set(sub.text("mode")), key=natural_key)
        names = {m: "mode %s" % m for m in modes}
        if eig is not None and eig.has("t", "index", "re", "im"):
            at = eig.num("t") == ti
            lam = {eig.text("index")[j]: (eig.num("re")[j], eig.num("im")[j]) for j in np.nonzero(at)[0]}
            lam = {k: v for k, v in lam.items() if k in names}
            modes.sort(key=lambda m: lam.get(m, (0.0, 0.0))[0])  # fastest (most negative) first
            names.update({m: "%.1f" % v[0] if abs(v[1]) < 0.05 else "%.1f%+.1fi" % v for m, v in lam.items()})
        grid = np.full((len(states), len(modes)), np.nan)
        for s, m, f in zip(sub.text("state"), sub.text("mode"), sub.num("factor")):
            grid[states.index(s), modes.index(m)] = abs(f)
        im = ax.imshow(grid, cmap="viridis", aspect="auto", vmin=0)
        ax.set_yticks(range(len(states)), states)
        ax.set_xticks(range(len(modes)), [names[m] for m in modes], rotation=70, fontsize="x-small")
        ax.set_title("t = %s s" % fmt(ti))
        ax.set_xlabel("mode (eigenvalue)")
        fig.colorbar(im, ax=ax, shrink=0.8, label="|participation factor|")
    sec.add(rep.figure(fig, "eigen_participation", "Participation factors (state × mode); modes ordered "
                       "from the fastest (left) to the slowest."))


def part_partitions(rep, sec):
    tbl = rep.results.table("eigen", "partitions.csv")
    first = tbl.columns[0]
    classes = ["hl" if v in ("paper", "suggested") else None for v in tbl.text(first)]
    sec.add(tag("h3", "Partitions compared"), table_html(tbl, row_classes=classes))


def part_suggested(rep, sec):
    sug = rep.results.json("eigen", "suggested.json")
    fast = None
    for k in ("fast", "fast_states", "states", "partition"):
        v = sug.get(k) if isinstance(sug, dict) else None
        if isinstance(v, list) and all(isinstance(s, str) for s in v):
            fast = v
            break
    sec.add(tag("h3", "Suggested partition"))
    if fast is not None:
        paper = rep.paper["partition"]["fast"]
        rep.facts["suggested"] = fast
        sec.add(para("Suggested fast set: {%s}; the paper's: {%s}%s." % (
            ", ".join(fast), ", ".join(paper),
            " (the same)" if set(fast) == set(paper) else "")))
    sec.add(json_html(sug))


# ------------------------------------------------------------------ worst variable

def series_from(tbl, x, prefer=()):
    """Curves y(x) from a long table (x, a text key, a value) or a wide one (x plus one
    numeric column per curve).  Text columns holding a single value are labels, not keys.
    Returns (OrderedDict name -> (x, y), {label column: value})."""
    skip = {x, "seed", "run", "index"}
    text = [c for c in tbl.columns if c not in skip and not tbl.is_numeric(c)]
    keys = [c for c in text if tbl.varies(c)]
    labels = {c: tbl.text(c)[0] for c in text if c not in keys}
    numeric = [c for c in tbl.columns if c not in skip and tbl.is_numeric(c)]
    out = OrderedDict()
    if keys:
        key = "setting" if "setting" in keys else keys[0]
        value = next((c for c in prefer if c in numeric), numeric[0] if numeric else None)
        if value is None:
            raise ValueError("%s has no numeric value column" % tbl.name)
        for (k,), idx in tbl.groups([key]):
            xs, ys = tbl.num(x)[idx], tbl.num(value)[idx]
            o = np.argsort(xs, kind="stable")
            out[k] = (xs[o], ys[o])
    else:
        for c in numeric:
            out[c] = (tbl.num(x), tbl.num(c))
    return out, labels


def part_mae(rep, sec):
    tbl = rep.results.table("worst-variable", "mae.csv")
    names = [c for c in tbl.columns if not tbl.is_numeric(c)]
    if names:  # long: one row per state
        state_col = "state" if "state" in names else names[0]
        value = "mae" if tbl.has("mae") else next(c for c in tbl.columns if tbl.is_numeric(c))
        states, maes = tbl.text(state_col), list(tbl.num(value))
    else:  # wide: one column per state
        states = [c for c in tbl.columns if c in STATES] or tbl.columns
        maes = [tbl.num(c)[0] for c in states]
    k = int(np.nanargmax(maes))
    rep.facts["worst"] = (states[k], maes[k])
    rows = [[s, fmt(v)] for s, v in zip(states, maes)]
    sec.add(html_table(["state", "MAE of min-max normalised state"], rows,
                       row_classes=["hl" if i == k else None for i in range(len(rows))]))
    p = rep.paper["worst_variable"]
    sec.add(para("Worst state here: %s (MAE %s). Paper: %s (MAE %s, reported in %s although the "
                 "normalised MAE is dimensionless)." % (states[k], fmt(maes[k]), p["state"], fmt(p["mae"]), p["unit"])))


def part_trajectory(rep, sec):
    tbl = rep.results.table("worst-variable", "trajectory.csv").require("worst-variable", "t")
    series, labels = series_from(tbl, "t")
    state = labels.get("state") or labels.get("variable") or rep.facts.get("worst", ("",))[0]
    fig, axs = subplots(2 if len(series) == 2 else 1, 1, w=7.5, h=2.8)
    ax = axs[0][0]
    for i, (name, (t, y)) in enumerate(series.items()):
        base = re.search(r"base|rk4|ref", name, re.I)
        ax.plot(t, y, "-" if base else "--", lw=1.6 if base else 1.3, label=name, color=marker_cycle(i)["color"])
    ax.set_ylabel("%s [%s]" % (state, UNITS.get(state, "")) if state else "value")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if len(series) == 2:
        (n0, (t0, y0)), (n1, (t1, y1)) = series.items()
        axs[1][0].plot(t1, y1 - np.interp(t1, t0, y0), color="k", lw=1)
        axs[1][0].set_ylabel("%s − %s" % (n1, n0))
        axs[1][0].grid(alpha=0.3)
    axs[-1][0].set_xlabel("t [s]")
    sec.add(rep.figure(fig, "worst_variable_fig3", "Fig. 3: the state with the largest MAE (%s), "
                       "baseline (solid) against multirate (dashed)%s." % (
                           state or "?", ", and their difference" if len(series) == 2 else "")))


# ------------------------------------------------------------------------- speedup

def part_speedup(rep, sec):
    tbl = rep.results.table("speedup", "runs.csv").require("speedup", "method", "time_us")
    summary = rep.json_or_note(sec, "speedup", "summary.json")
    stats = [(method, finite(tbl.num("time_us")[idx])) for (method,), idx in tbl.groups(["method"])]
    means = [v.mean() for _, v in stats]
    stds = [v.std(ddof=1) if len(v) > 1 else 0.0 for _, v in stats]
    saving, how = summary.get("saving_percent"), "summary.json"
    base = [mu for (m, _), mu in zip(stats, means) if "rk4" in m.lower()]
    mr = [mu for (m, _), mu in zip(stats, means) if "rk4" not in m.lower()]
    if saving is None and base and mr:
        saving, how = 100 * (1 - mr[0] / base[0]), "recomputed from runs.csv means"
    p = rep.paper["speedup"]

    fig, ax = subplots(w=4.8, h=4.0)
    ax = ax[0][0]
    x = np.arange(len(stats))
    ax.bar(x, means, yerr=stds, capsize=8, color=["#999999" if "rk4" in m.lower() else "#1f77b4" for m, _ in stats])
    for xi, (_, v) in zip(x, stats):
        ax.plot(xi + np.linspace(-0.15, 0.15, len(v)), v, ".", color="k", alpha=0.5, ms=3)
    ax.set_xticks(x, [m for m, _ in stats])
    ax.set_ylabel("execution time [µs]")
    ax.grid(axis="y", alpha=0.3)
    if saving is not None:
        ax.set_title("saving %s %% (paper: %s %%)" % (fmt(saving, 3), fmt(p["saving_percent"])), fontsize="medium")
    sec.add(rep.figure(fig, "speedup_fig4", "Fig. 4: mean execution time with ±1 std error bars "
                       "(dots: individual runs)."))
    sec.add(html_table(["method", "runs", "mean [µs]", "std [µs]", "min [µs]", "median [µs]"],
                       [[m, len(v), fmt(mu), fmt(sd), fmt(v.min()), fmt(np.median(v))]
                        for (m, v), mu, sd in zip(stats, means, stds)]))

    e_pos = find_key(summary, ("e_pos", "e_pos_paper", "e_pos_multirate"))
    rows = [["saving in execution time", "%s %%" % fmt(p["saving_percent"]),
             "%s %%" % fmt(saving, 3) if saving is not None else "–", how],
            ["e_pos of the multirate run", "< %s" % pct(p["e_pos_below"], 0),
             pct(e_pos) if e_pos is not None else "–", "summary.json"]]
    sec.add(html_table(["quantity", "paper", "ours", "source"], rows))
    if summary:
        sec.add(details("speedup/summary.json", json_html(summary)))
    rep.facts["speedup"] = (saving, e_pos)


# ------------------------------------------------------------------ work-precision

def pareto(cost, err):
    """Indices of the points no other point beats in both cost and error, by cost."""
    front, best = [], math.inf
    for i in np.argsort(cost, kind="stable"):
        if err[i] < best:
            front.append(i)
            best = err[i]
    return np.array(front, dtype=int)


def cheapest_sentences(tbl, ok, cost_col, unit, record=None):
    """One sentence per decade of error: the cheapest curve reaching it, and how much
    cheaper it is than the best curve of any other method.  `record`, a list, receives
    (decade exponent, winner's label, winner's method) per sentence."""
    err, cost = tbl.num("error"), tbl.num(cost_col)
    good = ok & np.isfinite(cost)
    if not good.any():
        return []
    parts = tbl.text("partition") if tbl.has("partition") else [""] * len(tbl)
    # "rk4", "mr-euler-forward/m=2 on paper": the method name already holds m.
    labels = [m if p in ("", "none") and not wp_base(m).startswith(("mr-euler", "arkode-mri"))
              else "%s on %s" % (m, p) for m, p in zip(tbl.text("method"), parts)]
    methods = tbl.text("method")
    lo, hi = math.floor(math.log10(err[good].min())), math.ceil(math.log10(err[good].max()))
    out = []
    for k in range(hi, lo - 1, -1):
        reach = np.nonzero(good & (err <= 10.0 ** k))[0]
        if not len(reach):
            continue
        win = reach[np.argmin(cost[reach])]
        if record is not None:
            record.append((k, labels[win], methods[win]))
        others = [i for i in reach if methods[i] != methods[win]]
        s = "Error ≤ 1e%d: cheapest is %s (parameter %s) at %s %s" % (
            k, labels[win], fmt(tbl.text("parameter")[win] if tbl.has("parameter") else ""),
            fmt(cost[win], 3), unit)
        if others:
            run = min(others, key=lambda i: cost[i])
            s += "; the best other method, %s, needs %s %s (%.1f× more)" % (
                labels[run], fmt(cost[run], 3), unit, cost[run] / cost[win])
        else:
            s += "; no other method reaches this accuracy"
        out.append(s + ".")
    return out


def wp_base(method):
    """'mr-euler-interp/m=2' -> 'mr-euler-interp'; 'arkode-mri/MIS_KW3' -> 'arkode-mri'."""
    return method.split("/")[0]


def wp_overview_key(method):
    """The overview panel's curve a point belongs to: multirate methods pooled over
    partition and m (mr-euler per strategy, arkode-mri per coupling); others as named."""
    base = wp_base(method)
    return base if base.startswith("mr-euler") else method


M_MARKERS = {1: "o", 2: "o", 4: "s", 8: "^", 16: "D", 32: "v"}
STRATEGY_COLORS = {"interp": "#1f77b4", "forward": "#ff7f0e", "backward": "#2ca02c"}


def wp_draw_curve(ax, cost, err, param, idx, ok, label, **style):
    """One method's points in parameter order; its failed points as red crosses on the
    top edge (they have no error to plot)."""
    good = idx[ok[idx] & np.isfinite(cost[idx])]
    if len(good):
        order = np.argsort(param[good] if np.isfinite(param[good]).all() else cost[good], kind="stable")
        ax.plot(cost[good][order], err[good][order], label=label, **style)
    bad = idx[~ok[idx] & np.isfinite(cost[idx]) & (cost[idx] > 0)]
    if len(bad):
        ax.plot(cost[bad], np.full(len(bad), 1.0), "rx", ms=6, mew=1.5,
                clip_on=False, transform=ax.get_xaxis_transform())


def wp_figure(sub, ok, cost_col, xlabel):
    """A grid of panels sharing both axes: an overview (single-rate methods as curves,
    each multirate family as the lower envelope of all its partitions and m), one panel
    per partition for the hand-written multirate Euler (colour = strategy, marker = m),
    one for arkode-mri (colour = partition, line = coupling).  Every panel shows all
    points in grey and the Pareto front of all points, so a panel reads against the rest."""
    err, cost = sub.num("error"), sub.num(cost_col)
    param = sub.num("parameter") if sub.has("parameter") else np.full(len(sub), np.nan)
    methods = sub.text("method")
    parts = sub.text("partition") if sub.has("partition") else [""] * len(sub)
    # SPEC 6.3's points.csv has no m column (the study adds one); the name holds it too.
    ms = sub.text("m") if sub.has("m") else [m.split("/m=")[1] if "/m=" in m else "1" for m in methods]
    every = np.arange(len(sub))
    mr = [i for i in every if wp_base(methods[i]).startswith("mr-euler")]
    mri = [i for i in every if wp_base(methods[i]) == "arkode-mri"]
    mr_parts = sorted(set(parts[i] for i in mr), key=lambda v: (v == "none", v))
    panels = [("overview: every method at its best", "overview", every)]
    panels += [("mr-euler on partition %s" % pt, "mr", np.array([i for i in mr if parts[i] == pt], dtype=int))
               for pt in mr_parts]
    if mri:
        panels.append(("arkode-mri (SUNDIALS MRIStep)", "mri", np.array(mri, dtype=int)))
    ncols = min(4, len(panels) + 1)
    nrows = -(-(len(panels) + 1) // ncols)
    fig, axs = plt.subplots(nrows, ncols, figsize=(3.9 * ncols, 3.3 * nrows), squeeze=False,
                            sharex=True, sharey=True, layout="constrained")
    flat = [a for row in axs for a in row]
    okc = np.nonzero(ok & np.isfinite(cost))[0]
    front = okc[pareto(cost[okc], err[okc])] if len(okc) else okc
    colors = plt.get_cmap("tab10").colors
    # Colours for the overview's non-mr-euler curves, avoiding the three strategy colours.
    others = [colors[k] for k in (3, 4, 5, 6, 7, 8, 9)] + ["k"]
    overview_handles = []
    for ax, (title, kind, idx) in zip(flat, panels):
        ax.plot(cost[okc], err[okc], ".", color="0.82", ms=3, zorder=0)
        if len(front):
            ax.step(cost[front], err[front], "k--", where="post", lw=1.2, zorder=1,
                    label="Pareto front of all points" if kind == "overview" else None)
        if kind == "overview":
            keys = sorted(set(wp_overview_key(methods[i]) for i in idx), key=natural_key)
            n_other = 0
            for key in keys:
                members = np.array([i for i in idx if wp_overview_key(methods[i]) == key], dtype=int)
                if key.startswith("mr-euler") or key.startswith("arkode-mri/"):
                    pooled = members[ok[members] & np.isfinite(cost[members])]
                    if not len(pooled):
                        continue
                    f = pooled[pareto(cost[pooled], err[pooled])]
                    if key.startswith("mr-euler"):
                        color = STRATEGY_COLORS.get(strategy_key(key), "k")
                    else:
                        color, n_other = others[n_other % len(others)], n_other + 1
                    ax.step(cost[f], err[f], "-", where="post", lw=1.6, color=color,
                            label="%s (lower envelope over partitions%s)"
                            % (key, ", m" if key.startswith("mr-euler") else ""))
                else:
                    color, n_other = others[n_other % len(others)], n_other + 1
                    wp_draw_curve(ax, cost, err, param, members, ok, key, lw=1.2, ms=3,
                                  color=color, marker="s")
            overview_handles = ax.get_legend_handles_labels()
        elif kind == "mr":
            # The method name "mr-euler-<strategy>/m=<m>" holds m: one curve per name.
            for key, members in sorted(sub.subset(idx).groups(["method"]), key=lambda g: natural_key(g[0])):
                rows = idx[members]
                mval = to_float(ms[rows[0]])
                wp_draw_curve(ax, cost, err, param, rows, ok, None, lw=1.0, ms=3.5,
                              color=STRATEGY_COLORS.get(strategy_key(key[0]), "k"),
                              marker=M_MARKERS.get(int(mval) if math.isfinite(mval) else 1, "*"))
            if title.endswith(" none"):
                title += " (no fast states)"
        else:
            pnames = sorted(set(parts[i] for i in idx))
            couplings = sorted(set(methods[i] for i in idx))
            for i_c, coupling in enumerate(couplings):
                for i_p, pt in enumerate(pnames):
                    rows = np.array([i for i in idx if methods[i] == coupling and parts[i] == pt], dtype=int)
                    wp_draw_curve(ax, cost, err, param, rows, ok,
                                  "%s on %s" % (coupling.split("/", 1)[-1], pt), lw=1.0, ms=3.5,
                                  color=colors[i_p % 10], marker="os^vD"[i_c % 5], ls=["-", "--", ":"][i_c % 3])
            ax.legend(fontsize=6.5, loc="lower left", frameon=True, framealpha=0.85)
        ax.set_title(title, fontsize="medium")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
    for ax in flat[len(panels):]:
        ax.axis("off")
    if len(flat) > len(panels):
        # The spare cell holds the keys, so no legend hides a curve.
        key_ax = flat[len(panels)]
        from matplotlib.lines import Line2D
        first = key_ax.legend(*overview_handles, title="overview panel", loc="upper left",
                              fontsize=6.5, title_fontsize=7.5, frameon=False)
        key_ax.add_artist(first)
        mr_ms = sorted(set(int(to_float(ms[i])) for i in mr if math.isfinite(to_float(ms[i]))))
        proxies = [Line2D([], [], color=c, lw=1.5, label=st) for st, c in STRATEGY_COLORS.items()]
        proxies += [Line2D([], [], color="0.4", ls="", marker=M_MARKERS.get(m, "*"), label="m = %d" % m)
                    for m in mr_ms]
        proxies += [Line2D([], [], color="0.82", ls="", marker=".", label="every point of the scenario"),
                    Line2D([], [], color="r", ls="", marker="x", label="failed (blow-up or singular "
                           "attitude), on the top edge")]
        key_ax.legend(handles=proxies, title="mr-euler panels", loc="lower left", fontsize=6.5,
                      title_fontsize=7.5, frameon=False, ncol=2)
    for row in axs:
        row[0].set_ylabel("global state error\n(scaled max norm)")
    for ax in axs[-1]:
        ax.set_xlabel(xlabel)
        ax.xaxis.set_tick_params(labelbottom=True)
    return fig


def part_work_precision(rep, sec):
    tbl = rep.results.table("work-precision", "points.csv").require(
        "work-precision", "method", "error", "time_us", "rhs_evals", "status")
    scenarios = tbl.groups(["scenario"]) if tbl.has("scenario") else [((""), np.arange(len(tbl)))]
    for scen, sidx in scenarios:
        sub = tbl.subset(sidx)
        scen = label_of(scen) if isinstance(scen, tuple) else scen
        err = sub.num("error")
        ok = np.array([s.lower() == "ok" for s in sub.text("status")]) & np.isfinite(err) & (err > 0)
        title = " on scenario %s" % scen if scen else ""
        if scen:
            sec.add(tag("h3", "Scenario %s" % scen))
        for cost_col, xlabel, what in (("time_us", "wall time per run [µs]", "wall time"),
                                       ("rhs_evals", "RHS component evaluations", "RHS evaluations")):
            fig = wp_figure(sub, ok, cost_col, xlabel)
            sec.add(rep.figure(fig, "work_precision_%s_%s" % (scen or "all", cost_col),
                               "Work-precision%s against %s, log-log. Overview first (every method at its "
                               "best: single-rate methods as curves over their step or tolerance, each "
                               "multirate family as the lower envelope over partitions and m), then one "
                               "panel per partition for mr-euler and one for arkode-mri; grey: all points; "
                               "dashed black: the Pareto front of all points." % (title, what)))
        record = rep.facts.setdefault("wp_cheapest", OrderedDict()).setdefault(scen or "all", [])
        sentences = cheapest_sentences(sub, ok, "time_us", "µs", record)
        by_rhs = cheapest_sentences(sub, ok, "rhs_evals", "RHS evaluations")
        if sentences:
            sec.add(tag("h4", "Cheapest method per accuracy (by wall time)"),
                    Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(s) for s in sentences)))
        if by_rhs:
            sec.add(details("the same by RHS evaluations", Raw("<ul>%s</ul>" % "".join(
                "<li>%s</li>" % esc(s) for s in by_rhs))))
        failed = sub.subset(np.nonzero(~ok)[0])
        if len(failed):
            cols = [c for c in ("scenario", "method", "partition", "m", "parameter", "error", "status", "reason")
                    if failed.has(c)]
            sec.add(tag("h4", "Failed points (%d of %d), listed, not dropped" % (len(failed), len(sub))),
                    table_html(Table(cols, OrderedDict((c, failed.text(c)) for c in cols), tbl.name),
                               row_classes=["failed"] * len(failed)))
        else:
            sec.add(para("No failed points (all %d have status ok)." % len(sub), "note"))


def part_pareto_file(rep, sec):
    tbl = rep.results.table("work-precision", "pareto.csv")
    sec.add(details("work-precision/pareto.csv as the study wrote it (%d rows)" % len(tbl), table_html(tbl)))


# ----------------------------------------------------------------------- stability

def facet_axes(row_keys, col_keys, w=4.4, h=3.3):
    fig, axs = subplots(len(row_keys), len(col_keys), w=w, h=h)
    return fig, {(r, c): axs[i][j] for i, r in enumerate(row_keys) for j, c in enumerate(col_keys)}


def part_rho(rep, sec):
    tbl = rep.results.table("stability", "rho.csv").require("stability", "strategy", "partition", "m", "H", "rho")
    extra = [c for c in tbl.columns if c not in ("strategy", "partition", "m", "H", "t", "rho")
             and not tbl.is_numeric(c)]
    rows_by = ["partition"] + extra
    # The quadrotor's partitions first, then the verification model's ("linear2:split").
    row_keys = sorted({k for k, _ in tbl.groups(rows_by)}, key=lambda k: (":" in k[0], natural_key(k)))
    col_keys = sorted(set(tbl.text("strategy")), key=natural_key)
    ms = sorted(set(tbl.text("m")), key=natural_key)
    fig, axes = facet_axes(row_keys, col_keys, h=2.9)
    H_all, rho_all = tbl.num("H"), tbl.num("rho")
    for key, idx in tbl.groups(rows_by + ["strategy", "m"]):
        ax = axes[(key[:-2], key[-2])]
        H = H_all[idx]
        rho = np.where(np.isnan(rho_all[idx]), np.inf, rho_all[idx])
        o = np.argsort(H, kind="stable")
        uh, start = np.unique(H[o], return_index=True)
        hi = np.maximum.reduceat(rho[o], start)  # worst over the linearisation times
        lo = np.minimum.reduceat(rho[o], start)
        c = marker_cycle(ms.index(key[-1]))["color"]
        ax.plot(uh, hi, "-", color=c, lw=1.4, label="m = %s" % key[-1])
        ax.fill_between(uh, lo, hi, color=c, alpha=0.15, lw=0)
    shown = finite(rho_all)  # one y range for all panels, so they compare at a glance
    ylim = (max(1e-3, shown.min() * 0.5), min(1e4, shown.max() * 2)) if len(shown) else (1e-3, 10)
    # Below H = 0.01 every curve sits at rho = 1 - O(H): the panels start there.
    H_shown = finite(H_all)
    xlim = (max(H_shown.min(), 1e-2), H_shown.max() * 1.05) if len(H_shown) else None
    for (r, c), ax in axes.items():
        ax.axhline(1.0, color="k", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(*ylim)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_title("%s, partition %s" % (c, " ".join(str(k) for k in r if str(k) != "")), fontsize="medium")
        ax.set_xlabel("macro step H [s]")
        ax.set_ylabel("spectral radius ρ")
        ax.grid(alpha=0.3)
    outside_legend(axes[(row_keys[0], col_keys[-1])])
    sec.add(rep.figure(fig, "stability_rho", "Spectral radius of the one-macro-step amplification matrix "
                       "against H: line = worst over the linearisation times, band = best to worst; "
                       "ρ ≤ 1 (dotted) is stable."))


def forward_claim(groups):
    """groups: {row key: {strategy: value}}.  Rows where forward is largest (ties count),
    and the rows where it is not."""
    holds, fails = [], []
    for key, vals in groups.items():
        if "forward" not in vals or len(vals) < 2:
            continue
        best = max(vals.values())
        (holds if vals["forward"] >= best * (1 - 1e-9) else fails).append(key)
    return holds, fails


def claim_sentence(holds, fails, what, names=()):
    """names: the columns of a row key, so a case reads "partition paper, m = 2"."""
    def case(key):
        return ", ".join(("m = %s" % v) if n == "m" else ("%s %s" % (n, v)) if n else str(v)
                         for n, v in zip(list(names) + [""] * len(key), key))
    total = len(holds) + len(fails)
    if not total:
        return "The claim cannot be checked from %s (no row with forward and another strategy)." % what
    verdict = "holds" if not fails else ("does not hold" if not holds else "holds only in part")
    s = "\"Forward has the largest stability region\" %s by %s: forward is largest (ties included) in %d of %d cases" % (
        verdict, what, len(holds), total)
    if fails:
        s += "; not in: %s" % "; ".join(case(k) for k in fails[:12]) + (" …" if len(fails) > 12 else "")
    return s + "."


def part_hmax(rep, sec):
    tbl = rep.results.table("stability", "hmax.csv").require("stability", "strategy", "m", "hmax")
    by = [c for c in tbl.columns if c not in ("strategy", "hmax") and
          (not tbl.is_numeric(c) or c == "m")]
    strategies = sorted(set(tbl.text("strategy")), key=natural_key)
    groups = OrderedDict()
    for r in sorted(tbl.rows(), key=lambda r: natural_key(tuple(r[c] for c in by))):
        groups.setdefault(tuple(r[c] for c in by), {})[strategy_key(r["strategy"])] = to_float(r["hmax"])
    rows = []
    for key, vals in groups.items():
        best = max(vals.values())
        cells = list(key)
        for s in strategies:
            v = vals.get(strategy_key(s))
            text = "–" if v is None else ("≥ %s (no limit)" % fmt(HMAX_CEILING) if v >= HMAX_CEILING else fmt(v))
            cells.append(tag("b", text) if v is not None and v >= best * (1 - 1e-9) else text)
        rows.append(cells)
    sec.add(tag("h3", "Largest stable H (hmax)"),
            html_table(by + ["hmax [s] %s" % s for s in strategies], rows))
    sec.add(para("hmax is the supremum of H with ρ ≤ 1 on all of (0, H], searched over (0, %s] s; for the "
                 "quadrotor the minimum over the linearisation times. Bold: the largest in the row."
                 % fmt(HMAX_CEILING), "note"))
    holds, fails = forward_claim(groups)
    sentence = claim_sentence(holds, fails, "hmax", by)
    sec.add(para(sentence, "finding"))
    rep.facts["claim_hmax"] = (holds, fails, sentence)

    if "m" in by:  # hmax against m, a panel per remaining key (partition)
        rest = [c for c in by if c != "m"]
        panels = sorted({k for k, _ in tbl.groups(rest)}, key=lambda k: (":" in "".join(k), natural_key(k)))
        ncols = min(4, len(panels))
        nrows = -(-len(panels) // ncols)
        fig, axs = subplots(nrows, ncols, w=3.6, h=3.0)
        flat = [a for row in axs for a in row]
        for ax in flat[len(panels):]:
            ax.axis("off")
        for ax, pk in zip(flat, panels):
            sub = tbl.subset(i for i, k in enumerate(zip(*[tbl.text(c) for c in rest])) if k == pk)
            for j, (s, idx) in enumerate(sorted(sub.groups(["strategy"]), key=lambda g: natural_key(g[0]))):
                m, h = sub.num("m")[idx], sub.num("hmax")[idx]
                o = np.argsort(m)
                ax.plot(m[o], h[o], "-", label=s[0], **marker_cycle(j))
            ax.set_xscale("log", base=2)
            ticks = np.unique(finite(sub.num("m")))
            ax.set_xticks(ticks, [fmt(t) for t in ticks])
            ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            ax.set_yscale("log")
            ax.set_xlabel("multirate factor m")
            ax.set_ylabel("hmax [s]")
            ax.set_title(label_of(pk) or "all", fontsize="medium")
            ax.grid(alpha=0.3)
        flat[0].legend(fontsize="small")
        sec.add(rep.figure(fig, "stability_hmax", "Largest stable macro step against m, per strategy, one "
                           "panel per partition (the quadrotor's, then linear2's); where a strategy's line "
                           "is hidden it coincides with another."))


def part_region(rep, sec):
    tbl = rep.results.table("stability", "region.csv")
    value = next((c for c in ("rho", "spectral_radius", "stable") if tbl.has(c)), None)
    sec.add(tag("h3", "Stability regions on linear2"))
    if value is None:
        sec.add(para("region.csv has no rho or stable column; shown as a table.", "note"), table_html(tbl, 100))
        return
    cats = [c for c in tbl.columns if c != value and (not tbl.is_numeric(c) or c == "m") and tbl.varies(c)]
    grid_cols = [c for c in tbl.columns if c not in cats and c != value and tbl.is_numeric(c) and tbl.varies(c)]
    if len(grid_cols) not in (1, 2):
        sec.add(para("region.csv varies along %d numeric columns (%s); it cannot be drawn as a plane, so it "
                     "is shown as a table." % (len(grid_cols), ", ".join(grid_cols)), "note"), table_html(tbl, 100))
        return
    v = tbl.num(value)
    stable = v > 0.5 if value == "stable" else v <= 1.0
    row_by = ["m"] if "m" in cats else []
    col_by = [c for c in cats if c != "m"]
    row_keys = sorted({k for k, _ in tbl.groups(row_by)}, key=natural_key)
    col_keys = sorted({k for k, _ in tbl.groups(col_by)}, key=natural_key)
    fig, axes = facet_axes(row_keys, col_keys, w=4.0, h=3.4)
    areas = OrderedDict()
    xc = grid_cols[0]
    for key, idx in tbl.groups(row_by + col_by):
        rk, ck = key[:len(row_by)], key[len(row_by):]
        ax = axes[(rk, ck)]
        x = tbl.num(xc)[idx]
        areas.setdefault(rk, {})[strategy_key(label_of(ck))] = float(np.mean(stable[idx]))
        if len(grid_cols) == 1:
            o = np.argsort(x)
            ax.plot(x[o], v[idx][o], "-")
            ax.axhline(1.0, color="k", ls=":")
            ax.set_ylabel(value)
            log_if_wide(ax, "y", v[idx])
        else:
            y = tbl.num(grid_cols[1])[idx]
            xs, ys = np.unique(x), np.unique(y)
            z = np.full((len(ys), len(xs)), np.nan)
            z[np.searchsorted(ys, y), np.searchsorted(xs, x)] = (
                np.log10(np.clip(v[idx], 1e-3, 1e3)) if value != "stable" else stable[idx].astype(float))
            mesh = ax.pcolormesh(xs, ys, z, shading="nearest", cmap="RdBu_r",
                                 vmin=-2 if value != "stable" else 0, vmax=2 if value != "stable" else 1)
            if value != "stable" and len(xs) > 1 and len(ys) > 1 and np.isfinite(z).any():
                ax.contour(xs, ys, z, levels=[0.0], colors="k", linewidths=1.2)
            ax.set_ylabel(grid_cols[1])
            log_if_wide(ax, "y", ys)
        ax.set_xlabel(xc)
        log_if_wide(ax, "x", x)
        ax.set_title(" ".join((["m = %s" % rk[0]] if rk else []) + ([label_of(ck)] if ck else [])),
                     fontsize="medium")
    if len(grid_cols) == 2:
        fig.colorbar(mesh, ax=list(axes.values()), shrink=0.6,
                     label="log10 ρ (black line: ρ = 1)" if value != "stable" else "stable")
    sec.add(rep.figure(fig, "stability_region", "linear2 stability regions: blue is stable (ρ < 1), red "
                       "unstable; one panel per strategy and m."))
    strategies = sorted({s for a in areas.values() for s in a}, key=natural_key)
    sec.add(html_table((["m"] if row_by else []) + ["stable share of the grid, %s" % s for s in strategies],
                       [list(rk) + [pct(a.get(s)) if s in a else "–" for s in strategies] for rk, a in areas.items()]))
    holds, fails = forward_claim(areas)
    sentence = claim_sentence(holds, fails, "the linear2 region area", row_by)
    sec.add(para(sentence, "finding"))
    rep.facts["claim_region"] = (holds, fails, sentence)


# ------------------------------------------------------------------------- control

MAIN_SETTING = re.compile(r"^(no-model|dt_m=[-+0-9.eE]+)$")


def setting_family(name):
    """Group control settings: the paper's sweep ('no-model', 'dt_m=<s>') is 'main'; any
    other name by its first token, e.g. 'latency=0.2/dt_m=0.15' -> ('latency', '0.2',
    'dt_m=0.15'), 'square/no-model' -> ('square', '', 'no-model')."""
    if MAIN_SETTING.match(name):
        return "main", "", name
    tokens = re.split(r"[/,;|]", name)
    head, rest = tokens[0], "/".join(tokens[1:])
    key, eq, val = head.partition("=")
    return (key, val, rest) if eq else (head, "", rest)


def dt_m_of(setting):
    m = re.match(r"dt_m=([-+0-9.eE]+)$", setting)
    return to_float(m.group(1)) if m else math.nan


def welch_one_sided(without, with_):
    """Welch's t-test, H1: mean(with) < mean(without).  t < 0 when the model lowers the
    error; p = P(T_dof <= t).  An independent check of summary.json."""
    a, b = finite(without), finite(with_)
    if len(a) < 2 or len(b) < 2:
        return None
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    diff = b.mean() - a.mean()
    if va + vb == 0:
        return (math.copysign(math.inf, diff), math.nan, 0.0 if diff < 0 else 1.0) if diff else None
    t = diff / math.sqrt(va + vb)
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return t, dof, student_t_cdf(t, dof)


def student_t_cdf(t, dof):
    tail = 0.5 * betainc(dof / 2.0, 0.5, dof / (dof + t * t))
    return tail if t < 0 else 1.0 - tail


def betainc(a, b, x):
    """Regularised incomplete beta I_x(a, b) by Lentz's continued fraction (Numerical Recipes 6.4)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    if x > (a + 1.0) / (a + b + 2.0):  # the fraction converges fast only on this side
        return 1.0 - betainc(b, a, 1.0 - x)
    tiny, f, c, d = 1e-300, 1.0, 1.0, 0.0
    for i in range(400):
        m = i // 2
        if i == 0:
            num = 1.0
        elif i % 2 == 0:
            num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        else:
            num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
        d = 1.0 + num * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + num / c
        c = c if abs(c) > tiny else tiny
        f *= c * d
        if abs(1.0 - c * d) < 1e-15:
            break
    return front * (f - 1.0) / a


class ControlRuns:
    """control/runs.csv by setting; runs whose status is not ok are counted, not averaged."""

    def __init__(self, rep):
        self.tbl = rep.results.table("control", "runs.csv").require("control", "setting", "rmse_x", "iae_x")
        status = self.tbl.text("status") if self.tbl.has("status") else ["ok"] * len(self.tbl)
        self.ok = np.array([s.lower() == "ok" for s in status])
        self.index = {k[0]: idx for k, idx in self.tbl.groups(["setting"])}
        self.settings = list(self.index)

    def values(self, setting, col):
        idx = self.index[setting]
        return finite(self.tbl.num(col)[idx[self.ok[idx]]])

    def not_ok(self, setting):
        return int((~self.ok[self.index[setting]]).sum())

    def reference(self, setting):
        """The no-model run a setting is compared with: the same family and value
        ('latency=0.2/no-model' for 'latency=0.2/dt_m=0.15'), else the paper's no-model."""
        fam, val, _ = setting_family(setting)
        if fam != "main":
            same = [s for s in self.settings if s != setting and "no-model" in s
                    and setting_family(s)[:2] == (fam, val)]
            if same:
                return same[0]
        return "no-model" if "no-model" in self.index and setting != "no-model" else None


def settings_table(runs, settings):
    """Per setting: runs, not-ok runs, mean ± std of every metric, and the change of
    rmse_x and iae_x against the setting's own no-model reference."""
    metrics = [c for c in runs.tbl.columns if c not in ("setting", "seed", "run") and runs.tbl.is_numeric(c)]
    rows = []
    for s in settings:
        cells = [s, len(runs.index[s]), runs.not_ok(s)]
        for c in metrics:
            v = runs.values(s, c)
            cells.append("%s ± %s" % (fmt(v.mean()), fmt(v.std(ddof=1), 2)) if len(v) > 1
                         else fmt(v.mean() if len(v) else None))
        ref = runs.reference(s)
        cells.append(ref or "")
        for c in ("rmse_x", "iae_x"):
            cells.append("%+.2f %%" % (100 * (runs.values(s, c).mean() / runs.values(ref, c).mean() - 1))
                         if ref else "")
        rows.append(cells)
    return html_table(["setting", "runs", "not ok"] + ["%s mean ± std" % c for c in metrics]
                      + ["compared with", "Δ rmse_x", "Δ iae_x"], rows, cls="wide")


def rest_label(rest):
    """'no-model' -> 'w/o model', 'dt_m=0.15' -> 'Δt_m = 0.15'; other names unchanged."""
    return "w/o model" if rest == "no-model" else rest.replace("dt_m=", "Δt_m = ")


# The two measures of SPEC 5 every control figure shows: column, axis label.
CONTROL_METRICS = (("rmse_x", "RMSE of e_x [m]"), ("iae_x", "IAE of e_x [m s]"))


def error_plot(rep, series, settings, name, caption, best=None):
    fig, ax = subplots(w=8.0, h=3.8)
    ax = ax[0][0]
    for i, s in enumerate(settings):
        t, e = series[s]
        lab = rest_label(s) + (" s" if s.startswith("dt_m=") else "")
        ax.plot(t, e, "-", lw=2.2 if s == best else 1.1, color="k" if s == "no-model" else marker_cycle(i)["color"],
                label=lab + (" (best)" if s == best else ""))
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("e_x = x_r − x [m]")
    ax.grid(alpha=0.3)
    outside_legend(ax)
    return rep.figure(fig, name, caption)


def boxes(rep, runs, settings, name, caption, highlight=()):
    fig, axs = subplots(1, 2, w=max(4.0, 0.55 * len(settings) + 2), h=3.8)
    for ax, (col, label) in zip(axs[0], CONTROL_METRICS):
        boxplot(ax, [runs.values(s, col) for s in settings], settings, label, highlight)
    return rep.figure(fig, name, caption)


def part_control_main(rep, sec):
    runs = ControlRuns(rep)
    summary = rep.results.optional(rep.results.json, "control", "summary.json") or {}
    settings = sorted((s for s in runs.settings if MAIN_SETTING.match(s)), key=lambda s: (s != "no-model", dt_m_of(s)))
    if not settings:
        raise ResultProblem("control", "control/runs.csv has no `no-model` or `dt_m=...` settings")
    means = {s: runs.values(s, "rmse_x").mean() for s in settings if s != "no-model"}
    best = summary.get("best_setting") or (min(means, key=means.get) if means else None)
    rep.facts["control_best"] = best
    sec.add(tag("h3", "The paper's Δt_m sweep"), settings_table(runs, settings))
    sec.add(boxes(rep, runs, settings, "control_fig6", "Fig. 6: RMSE and IAE of the x error per setting "
                  "(box: quartiles, green triangle: mean, dots: runs); orange: no-model and the best setting.",
                  highlight=("no-model", best)))
    err = rep.results.table("control", "error_x.csv").require("control", "t")
    series, _ = series_from(err, "t", prefer=("e_x",))
    rep.facts["control_series"] = series
    shown = [s for s in settings if s in series] or list(series)
    sec.add(error_plot(rep, series, shown, "control_fig5", "Fig. 5: x error of one seed per setting; "
                       "the paper found Δt_m = 0.15 s best.", best))


def part_control_ttest(rep, sec):
    summary = rep.json_or_note(sec, "control", "summary.json")  # without it, runs.csv still gives the test
    try:
        runs = ControlRuns(rep)
    except ResultProblem:
        runs = None
    comp = summary.get("comparison", {})
    best = summary.get("best_setting") or rep.facts.get("control_best")
    rows = []
    for key, col, label in (("rmse", "rmse_x", "RMSE"), ("iae", "iae_x", "IAE")):
        c, p = comp.get(key, {}), rep.paper["control"][key]
        again = None
        if runs and "no-model" in runs.index and best in runs.index:
            again = welch_one_sided(runs.values("no-model", col), runs.values(best, col))
        p_val = to_float(c.get("p"))
        rows.append([label, fmt(c.get("without_mean")), fmt(c.get("with_mean")),
                     "%s %%" % fmt(c.get("improvement_percent"), 4) if "improvement_percent" in c else "–",
                     fmt(c.get("t")), fmt(c.get("dof")), fmt(c.get("p")),
                     pct(1 - p_val, 2) if not math.isnan(p_val) else "–",
                     " / ".join(fmt(v) for v in again) if again else "–",
                     "%s %%" % fmt(p["improvement_percent"]), "%s %%" % fmt(p["confidence_percent"])])
        rep.facts["control_" + key] = (to_float(c.get("improvement_percent")), p_val)
    sec.add(tag("h3", "Welch's one-sided t-test: %s against no-model" % (best or "?")),
            html_table(["measure", "without model (mean)", "with model (mean)", "improvement", "t", "dof", "p",
                        "confidence 1 − p", "recomputed t / dof / p from runs.csv",
                        "paper improvement", "paper confidence"], rows, cls="wide"))
    sec.add(para("Paper: best Δt_m = %s s, %d runs per setting. H1: the error with the model is lower. The "
                 "recomputed column repeats the test from runs.csv with this script's own Student's t "
                 "(t < 0 when the model lowers the error)." % (fmt(rep.paper["control"]["best_dt_m"]),
                                                               rep.paper["control"]["runs_per_setting"]), "note"))
    if summary:
        sec.add(details("control/summary.json", json_html(summary)))


def spread_pick(values, count=4):
    """At most `count` of `values`, first and last included, evenly spread."""
    if len(values) <= count:
        return list(values)
    return [values[round(i * (len(values) - 1) / (count - 1))] for i in range(count)]


def family_boxes(rep, runs, fam, by_value, name):
    """One row of panels per value of the family (RMSE left, IAE right), the settings of
    that value as boxes, so labels stay short however many settings the family has."""
    values = list(by_value)
    width = max(4.0, 0.5 * max(len(v) for v in by_value.values()) + 2)
    fig, axs = subplots(len(values), 2, w=width, h=2.9)
    for r, val in enumerate(values):
        members = by_value[val]
        for ax, (col, label) in zip(axs[r], CONTROL_METRICS):
            boxplot(ax, [runs.values(s, col) for s, _ in members], [rest_label(rst) for _, rst in members], label,
                    highlight=[rest_label("no-model")])
            ax.set_title("%s = %s" % (fam, val) if val else fam, fontsize="medium")
    return rep.figure(fig, name, "RMSE and IAE of e_x for the `%s` settings, one row per %s; orange: without "
                      "the model; dots: the seeds." % (fam, fam))


def family_errors(rep, series, fam, by_value, name):
    """x error of one seed, one panel per value of the family (at most four, spread)."""
    values = spread_pick([v for v in by_value if any(s in series for s, _ in by_value[v])])
    if not values:
        return None
    fig, axs = subplots(1, len(values), w=4.2, h=3.2, sharey=True)
    rests = sorted({rst for v in values for s, rst in by_value[v]}, key=lambda r: (r != "no-model", natural_key(r)))
    color = {rst: ("k" if rst == "no-model" else marker_cycle(i)["color"]) for i, rst in enumerate(rests)}
    for ax, val in zip(axs[0], values):
        for s, rst in by_value[val]:
            if s in series:
                t, e = series[s]
                ax.plot(t, e, "-", lw=1.6 if rst == "no-model" else 1.0, color=color[rst], label=rest_label(rst))
        ax.axhline(0, color="k", lw=0.6)
        ax.set_title("%s = %s" % (fam, val) if val else fam, fontsize="medium")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axs[0][0].set_ylabel("e_x = x_r − x [m]")
    outside_legend(axs[0][-1])
    shown = "" if len(values) == len(by_value) else " (%d of its %d values)" % (len(values), len(by_value))
    return rep.figure(fig, name, "x error of one seed for the `%s` settings%s." % (fam, shown))


def part_control_extras(rep, sec):
    runs = ControlRuns(rep)
    families = OrderedDict()
    for s in runs.settings:
        fam, val, rest = setting_family(s)
        if fam != "main":
            families.setdefault(fam, []).append((s, val, rest))
    if not families:
        sec.add(para("runs.csv holds only the paper's sweep (no missions, latency or rate sweeps, predictors).", "note"))
        return
    series = rep.facts.get("control_series", {})
    for fam, members in families.items():
        members.sort(key=lambda m: (natural_key(m[1]), natural_key(m[2])))
        names = [s for s, _, _ in members]
        by_value = OrderedDict()
        for s, val, rest in members:
            by_value.setdefault(val, []).append((s, rest))
        sec.add(tag("h3", "Settings %s" % fam))
        vals = [to_float(v) for v in by_value]
        numeric = len(vals) > 2 and not any(math.isnan(v) for v in vals)
        if numeric:  # a sweep: the mean against the value says more than a box per setting
            fig, axs = subplots(1, 2, w=5.0, h=3.5)
            rests = sorted({r for _, _, r in members}, key=lambda r: (r != "no-model", natural_key(r)))
            for ax, (col, label) in zip(axs[0], CONTROL_METRICS):
                for i, var in enumerate(rests):
                    pts = [(to_float(v), runs.values(s, col)) for s, v, r in members if r == var]
                    pts = [(x, v) for x, v in pts if len(v)]
                    style = dict(color="k", marker="o") if var == "no-model" else marker_cycle(i)
                    ax.errorbar([x for x, _ in pts], [v.mean() for _, v in pts], yerr=[v.std() for _, v in pts],
                                capsize=3, label=rest_label(var) or fam, **style)
                ax.set_xlabel(fam)
                ax.set_ylabel(label + ", mean ± std over seeds")
                ax.grid(alpha=0.3)
            outside_legend(axs[0][1])
            sec.add(rep.figure(fig, "control_sweep_" + fam, "Mean RMSE (left) and IAE (right) of e_x against %s, "
                               "one line per predictor setting; bars: ± one standard deviation over the seeds."
                               % fam))
        else:
            sec.add(family_boxes(rep, runs, fam, by_value, "control_" + fam))
        fig = family_errors(rep, series, fam, by_value, "control_error_" + fam)
        if fig is not None:
            sec.add(fig)
        sec.add(details("the `%s` settings as numbers (%d)" % (fam, len(names)), settings_table(runs, names)))


# ------------------------------------------------------------------------ benchmarks

GB_KEYS = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
           "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
           "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}
TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def time_us(entry):
    """An entry's time in microseconds, from Google Benchmark fields or a peer's own keys."""
    if "real_time" in entry:
        return to_float(entry["real_time"]) * TO_US.get(entry.get("time_unit", "ns"), math.nan)
    for key, scale in (("time_us", 1.0), ("time_ns", 1e-3), ("time_ms", 1e3), ("time_s", 1e6), ("wall_time_s", 1e6)):
        if key in entry:
            return to_float(entry[key]) * scale
    return math.nan


def benchmark_table(entries):
    counters = list(OrderedDict((k, 0) for e in entries for k, v in e.items()
                                if k not in GB_KEYS and isinstance(v, (int, float))))
    rows, classes = [], []
    for e in entries:
        failed = e.get("error_occurred")
        rows.append([e.get("name", ""), fmt(e.get("real_time")), fmt(e.get("cpu_time")), e.get("time_unit", ""),
                     fmt(e.get("iterations"))] + [fmt(e.get(k)) for k in counters]
                    + [e.get("error_message", "failed") if failed else ""])
        classes.append("failed" if failed else None)
    return html_table(["benchmark", "real_time", "cpu_time", "time_unit", "iterations"] + counters + ["error"],
                      rows, row_classes=classes, cls="wide")


def peer_entries(obj):
    """The list of result records in a peer's JSON, whatever it is called."""
    if isinstance(obj, list):
        return [e for e in obj if isinstance(e, dict)]
    if isinstance(obj, dict):
        if isinstance(obj.get("benchmarks"), list):
            return peer_entries(obj["benchmarks"])
        for v in obj.values():
            if isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
                return v
    return []


def bench_rows(entries):
    """One row per benchmark: the `min` aggregate over repetitions when the run has
    aggregates (bench/README.md: on a shared machine the least disturbed repetition),
    else its first plain row.  Keyed by run name."""
    rows = OrderedDict()
    for e in entries:
        name = e.get("run_name", e.get("name", ""))
        if e.get("aggregate_name") == "min":
            rows[name] = e
    for e in entries:
        name = e.get("run_name", e.get("name", ""))
        if name not in rows and e.get("run_type", "iteration") == "iteration":
            rows[name] = e
    return rows


def cpu_us(entry):
    """CPU time in µs (the bench measures CPU time; wall time measures the neighbours)."""
    if "cpu_time" in entry:
        return to_float(entry["cpu_time"]) * TO_US.get(entry.get("time_unit", "ns"), math.nan)
    return time_us(entry)


def peer_cpu_us(entry):
    for key, scale in (("time_s_min", 1e6), ("time_s", 1e6), ("time_us", 1.0), ("time_ms", 1e3)):
        if key in entry:
            return to_float(entry[key]) * scale
    return time_us(entry)


def bench_ratio_rows(rows, peers):
    """The side-by-side ratios of bench/README.md, recomputed from this run's JSON."""
    out = []

    def ratio(label, num, den, what):
        a, b = rows.get(num), rows.get(den)
        if a and b and not a.get("error_occurred") and not b.get("error_occurred"):
            out.append([label, "%s / %s" % (num, den), fmt(cpu_us(a) / cpu_us(b), 3), what])

    def counter(label, name, key, what):
        e = rows.get(name)
        if e and key in e:
            out.append([label, "%s: %s" % (name, key), fmt(to_float(e[key]), 3), what])

    counter("RK4 against its RHS-evaluation limit", "BM_Run/rk4_h0.001", "overhead_ratio",
            "1.0 = nothing but RHS evaluations; the target was <= 1.05")
    mr = [(n, e) for n, e in rows.items() if n.startswith("BM_Run/mr-euler") and "overhead_ratio" in e]
    if mr:
        o = [to_float(e["overhead_ratio"]) for _, e in mr]
        sp = [to_float(e.get("split_ratio", math.nan)) for _, e in mr]
        out.append(["multirate Euler against its limit (%d runs)" % len(mr), "BM_Run/mr-euler-*: overhead_ratio",
                    "%s–%s" % (fmt(min(o), 3), fmt(max(o), 3)),
                    "the limit charges a fast call its share of components; a split call costs more "
                    "(the figure on the right)"])
        if np.isfinite(sp).any():
            out.append(["the same, each call charged what its group really costs", "split_ratio",
                        "%s–%s" % (fmt(np.nanmin(sp), 3), fmt(np.nanmax(sp), 3)),
                        "the integrator's own overhead"])
    ratio("our RK4 against boost::odeint's", "BM_Run/rk4_h0.001", "BM_Peer/odeint_rk4_h0.001",
          "same RHS call; > 1 means ours is slower")
    for run in ("arkode-erk_rk4_h0.001", "arkode-mri_MIS_KW3_H0.004_m4", "cvode_1e-8"):
        ratio("SUNDIALS wrapper against raw C API: %s" % run.split("_")[0], "BM_Run/" + run,
              "BM_RawSundials/" + run, "same counts and final state; the target was within 5 %")
    ratio("SUNDIALS' dopri5 against odeint's (1e-8)", "BM_Run/arkode-erk_DORMAND_PRINCE_7_4_5_1e-8",
          "BM_Peer/odeint_dopri5_1e-8", "different step controllers, so different step counts")
    ratio("Fig. 4's multirate run against RK4 h = 0.001", "BM_Run/mr-euler-forward_H0.004_m4",
          "BM_Run/rk4_h0.001", "the speed-up study's question, here as min CPU time")
    odeint = rows.get("BM_Peer/odeint_dopri5_1e-8")
    for fname, obj in peers:
        for e in peer_entries(obj):
            name = str(e.get("name", e.get("method", "?")))
            if odeint and "matched" in name:
                out.append(["scipy %s at odeint dopri5's accuracy" % e.get("method", name),
                            "%s: %s / BM_Peer/odeint_dopri5_1e-8" % (fname, name),
                            fmt(peer_cpu_us(e) / cpu_us(odeint), 3),
                            "CPU time; global error %s against %s" % (fmt(to_float(e.get("global_error"))),
                                                                      fmt(to_float(odeint.get("global_error"))))])
    return out


def part_bench(rep, sec):
    data = rep.results.json("bench", "bench.json")
    entries = data.get("benchmarks", []) if isinstance(data, dict) else []
    if not entries:
        raise ResultProblem("bench", "bench/bench.json has no benchmarks")
    peers = []
    for path in sorted(glob.glob(os.path.join(rep.results.path("bench"), "peers*.json"))):
        try:
            with open(path) as f:
                peers.append((os.path.basename(path), json.load(f)))
        except (OSError, ValueError) as exc:
            sec.problem("%s cannot be read (%s): rerun bench/run_bench.sh." % (path, exc))
    rows = bench_rows(entries)
    ctx = data.get("context", {}) if isinstance(data.get("context"), dict) else {}
    sec.add(para("One run of the suite on %s (%s CPUs, %s build, load average at start %s); every number "
                 "is CPU time, the fastest of the repetitions (Google Benchmark's min rows when present). "
                 "Ratios are of two benchmarks from this one run, measured side by side."
                 % (ctx.get("cpu", ctx.get("host_name", "?")), ctx.get("num_cpus", "?"),
                    ctx.get("build_type", ctx.get("library_build_type", "?")),
                    ", ".join(fmt(x, 2) for x in ctx.get("load_avg", [])) or "?")))

    ratios = bench_ratio_rows(rows, peers)
    rep.facts["bench_ratios"] = ratios
    if ratios:
        sec.add(tag("h3", "Side-by-side ratios"),
                html_table(["question", "benchmarks", "ratio", "note"], ratios))

    runs = [(n, e) for n, e in rows.items() if re.match(r"BM_(Run|Peer|RawSundials)/", n)
            and "overhead_ratio" in e and not e.get("error_occurred")]
    runs.sort(key=lambda r: natural_key(r[0].split("/", 1)[1]))
    rhs = [(n, e) for n, e in rows.items() if re.match(r"BM_Rhs/(slow|fast)/", n)
           and "component_fraction" in e and "cost_fraction" in e]
    if runs or rhs:
        fig, axs = subplots(1, 2, w=5.6, h=max(3.6, 0.2 * len(runs) + 1.2))
        ax = axs[0][0]
        if runs:
            y = np.arange(len(runs))
            ax.barh(y - 0.2, [to_float(e["overhead_ratio"]) for _, e in runs], 0.4, color="#1f77b4",
                    label="overhead_ratio (limit: components / 12)")
            ax.barh(y + 0.2, [to_float(e.get("split_ratio", math.nan)) for _, e in runs], 0.4,
                    color="#ff7f0e", label="split_ratio (each call at its group's cost)")
            ax.axvline(1.0, color="k", ls="--", lw=1)
            ax.set_yticks(y, [n.split("/", 1)[1] + (" (peer)" if n.startswith("BM_Peer") else
                                                    " (raw C)" if n.startswith("BM_Raw") else "")
                              for n, _ in runs], fontsize=7)
            ax.invert_yaxis()
            ax.set_xscale("log")
            ax.set_xlabel("run time / RHS-evaluation limit (1 = the limit)")
            ax.grid(axis="x", alpha=0.3)
            ax.legend(fontsize="small", loc="lower left", bbox_to_anchor=(0.0, 1.0), frameon=False)
        ax = axs[0][1]
        if rhs:
            colors = {"slow": "#2ca02c", "fast": "#d62728"}
            for n, e in rhs:
                _, group, part = n.split("/")
                x, yv = to_float(e["component_fraction"]), to_float(e["cost_fraction"])
                ax.plot(x, yv, "o", color=colors.get(group, "k"))
                ax.annotate("%s %s" % (part, group), (x, yv), fontsize=7, xytext=(4, 2), textcoords="offset points")
            ax.plot([0, 1], [0, 1], "k--", lw=1, label="cost in proportion to components")
            ax.set_xlim(-0.05, 1.15)
            ax.set_ylim(0, 1.15)
            ax.set_xlabel("share of the 12 components the group evaluates")
            ax.set_ylabel("cost of the group call / full RHS")
            ax.set_title("the split RHS (BM_Rhs/slow|fast/<partition>)", fontsize="medium")
            ax.grid(alpha=0.3)
            ax.legend(fontsize="small", loc="lower right")
        else:
            ax.axis("off")
        sec.add(rep.figure(fig, "bench_overhead", "Left: every whole run against the RHS-evaluation limit "
                           "(log scale; dashed: the limit). Right: what one call of a partition's slow or fast "
                           "group costs against the share of components it evaluates; points above the diagonal "
                           "are why the multirate runs sit above their limit."))

    whole = [(n, cpu_us(e), "ours") for n, e in rows.items() if re.match(r"BM_(Run|RawSundials)/", n)]
    whole += [(n, cpu_us(e), "peer") for n, e in rows.items() if n.startswith("BM_Peer/")]
    whole += [("%s: %s" % (f, e.get("name", e.get("method", "?"))), peer_cpu_us(e), "peer")
              for f, obj in peers for e in peer_entries(obj)]
    whole = [(n, v, k) for n, v, k in whole if np.isfinite(v) and v > 0]
    if whole:
        whole.sort(key=lambda r: r[1])
        fig, ax = subplots(w=7.0, h=0.2 * len(whole) + 1.2)
        ax = ax[0][0]
        ax.barh(range(len(whole)), [v for _, v, _ in whole],
                color=["#ff7f0e" if k == "peer" else "#1f77b4" for _, _, k in whole])
        ax.set_yticks(range(len(whole)), [n for n, _, _ in whole], fontsize=7)
        ax.invert_yaxis()
        ax.set_xscale("log")
        ax.set_xlabel("CPU time per run, t = 0 to 5 s [µs] (log)")
        ax.grid(axis="x", alpha=0.3)
        sec.add(rep.figure(fig, "bench_runs", "Whole runs, fastest first: ours (blue) and peers (orange: "
                           "boost::odeint, scipy solve_ivp). Accuracies differ; the table above compares at "
                           "matched accuracy."))

    chosen = list(rows.values())
    sec.add(tag("h3", "bench/bench.json, one row per benchmark (%s)" % (
        "min over repetitions" if any(e.get("aggregate_name") == "min" for e in chosen) else "as run")),
        benchmark_table(chosen))
    sec.add(details("every row of bench/bench.json (%d, with mean, median, stddev, cv)" % len(entries),
                    benchmark_table(entries)))
    if ctx:
        sec.add(details("benchmark context (machine, library, build)", json_html(ctx)))
    for name, obj in peers:
        sec.add(tag("h3", "Peers: bench/%s" % name))
        ent = peer_entries(obj)
        sec.add(benchmark_table(ent) if ent and any("real_time" in e for e in ent) else json_html(obj))
    if not peers:
        sec.add(para("No bench/peers*.json: the scipy peer was not run (bench/run_bench.sh runs it).", "note"))


# ------------------------------------------------------------------ where we differ

def part_differ(rep, sec):
    f, paper = rep.facts, rep.paper
    rows = []

    def row(quantity, theirs, ours, comment, study):
        if ours is None:
            ours, comment = "–", "not available: run `%s`." % RUN[study]
        rows.append([quantity, theirs, ours, comment])

    t2 = f.get("table2")
    chosen_paper = {r["strategy"]: r["H"] for r in paper["table2"]["rows"] if r["case"] in (1, 5, 9)}
    for s in STRATEGIES:
        ours = t2["chosen"].get(s) if t2 else None
        same = ours is not None and abs(ours - chosen_paper[s]) < 1e-12
        row("Table 2: chosen H, %s" % s, "%s s" % fmt(chosen_paper[s]), None if ours is None else "%s s" % fmt(ours),
            "the same H." if same else "a different H: the paper's cascade controller gains are not published, "
            "SPEC 1.2 substitutes one, so the trajectory and the error budget differ.", "table2")
    best_p = next(r for r in paper["table2"]["rows"] if r["case"] == paper["table2"]["best_case"])
    best = t2["best"] if t2 else None
    row("Table 2: best configuration (fastest within 10 %)",
        "%s, H = %s, m = %d: %s, %s µs" % (best_p["strategy"], fmt(best_p["H"]), best_p["m"], pct(best_p["e_pos"]), fmt(best_p["time_us"])),
        None if not t2 else ("%s, H = %s, m = %s: %s, %s µs" % (best[1], fmt(best[2]["H"]), best[2]["m"],
                                                                 pct(best[2]["e_pos_paper"]), fmt(best[0])) if best else "no row within 10 %"),
        "the same strategy as the paper." if best and best[1] == best_p["strategy"] else
        "the strategy ranking differs; see the Table 2 section.", "table2")
    ratio = t2["time_ratio"] if t2 else None
    row("Table 2 execution time, ours as a multiple of the paper's (median over the 12 cases)",
        "their times, on %s" % paper["machine"]["cpu"],
        None if ratio is None else "%.2f× theirs" % ratio,
        "times depend on the machine, the compiler and the controller inside the RHS; compare ratios within one table.",
        "table2")
    sp = f.get("speedup")
    saving = sp[0] if sp else None
    row("Fig. 4: saving of multirate against RK4", "%s %%" % fmt(paper["speedup"]["saving_percent"]),
        None if saving is None else "%s %%" % fmt(saving, 3),
        "close to the paper." if saving is not None and abs(saving - paper["speedup"]["saving_percent"]) < 5 else
        "different: the saving is bounded by the RHS evaluations saved (4 fast + 8 slow/m components against "
        "4 full RK4 stages), so it reflects our RHS cost split and the paper's unknown implementation.", "speedup")
    if sp and sp[1] is not None:
        row("Fig. 4: e_pos of the multirate run", "< 5 %", pct(sp[1]),
            "within the paper's bound." if to_float(sp[1]) < 0.05 else "above the paper's bound.", "speedup")
    w = f.get("worst")
    pw = paper["worst_variable"]
    row("Fig. 3: worst state (MAE)", "%s (%s)" % (pw["state"], fmt(pw["mae"])),
        None if not w else "%s (%s)" % (w[0], fmt(w[1])),
        "the same state." if w and w[0] == pw["state"] else "another state: our controller shapes the "
        "trajectory differently, and a normalised MAE depends on each state's range.", "worst-variable")
    g = f.get("eigen_gap")
    row("Fig. 2: time-scale gap on the real axis", "≈ %s units" % fmt(paper["eigen"]["gap_real_axis"]),
        None if not g else "%s units (median; %s to %s along the trajectory)" % (fmt(g[1], 3), fmt(g[0], 3), fmt(g[2], 3)),
        "similar." if g and abs(g[1] - paper["eigen"]["gap_real_axis"]) < 2 else
        "a different gap: the spectrum is that of SPEC 1.2's closed loop, not the paper's unpublished one.", "eigen")
    sug = f.get("suggested")
    row("Partition: fast states", "{%s} (heuristic)" % ", ".join(paper["partition"]["fast"]),
        None if sug is None else "{%s} (suggested by the eigen-analysis)" % ", ".join(sug),
        "the analysis agrees with the paper's heuristic." if sug is not None and set(sug) == set(paper["partition"]["fast"])
        else "the participation factors point elsewhere; see the eigen section.", "eigen")
    for key, what in (("claim_hmax", "hmax"), ("claim_region", "linear2 region")):
        c = f.get(key)
        row("Stability: forward largest (%s)" % what, "claimed", None if not c else
            ("holds in %d of %d cases" % (len(c[0]), len(c[0]) + len(c[1]))), c[2] if c else "", "stability")
    pc = paper["control"]
    best = f.get("control_best")
    row("Control: best Δt_m", "%s s" % fmt(pc["best_dt_m"]), None if not best else best,
        "the same." if best and abs(dt_m_of(best) - pc["best_dt_m"]) < 1e-9 else
        "different: our vehicle, sensor latency and noise are SPEC 5's stand-ins for Gazebo and ORB-SLAM2.", "control")
    for key in ("rmse", "iae"):
        c = f.get("control_" + key)
        if c is None or math.isnan(c[0]):
            row("Control: %s improvement" % key.upper(), "%s %%" % fmt(pc[key]["improvement_percent"]), None, "", "control")
            continue
        conf = "%s confidence" % pct(1 - c[1]) if not math.isnan(c[1]) else "no p-value"
        row("Control: %s improvement (confidence)" % key.upper(),
            "%s %% (%s %%)" % (fmt(pc[key]["improvement_percent"]), fmt(pc[key]["confidence_percent"])),
            "%s %% (%s)" % (fmt(c[0], 4), conf),
            "larger than the paper's." if c[0] > pc[key]["improvement_percent"] else
            "smaller than the paper's: the gain depends on how much latency and sampling cost the P loop, "
            "which our simulated sensor sets.", "control")
    sec.add(html_table(["quantity", "paper", "ours", "comment (generated from the numbers)"], rows, cls="wide"))


# ------------------------------------------------------------------------ appendix

def band_runs(record):
    """[(first exponent, last exponent, winner label, method)] merging consecutive decades
    with the same winner."""
    out = []
    for k, label, method in record:
        if out and out[-1][2] == label:
            out[-1][1] = k
        else:
            out.append([k, k, label, method])
    return out


def part_findings(rep, sec):
    """The answers a reader comes for, each generated from a number another section
    computed; a study that did not run leaves its line out and says so."""
    f, items, absent = rep.facts, [], []
    wp = f.get("wp_cheapest", {})
    for scen, record in wp.items():
        if not record:
            continue
        runs = band_runs(record)
        mr = sum(1 for _, _, m in record if wp_base(m).startswith(("mr-euler", "arkode-mri")))
        bands = "; ".join("error ≤ 1e%d%s: %s" % (a, "" if a == b else " to ≤ 1e%d" % b, label) for a, b, label, _ in runs)
        items.append("Cheapest integrator by wall time (work-precision, scenario %s): %s. A multirate "
                     "method is the cheapest in %d of %d accuracy decades." % (scen, bands, mr, len(record)))
    if not wp:
        absent.append("work-precision")
    if "suggested" in f:
        items.append("The eigen-analysis puts {%s} in the fast group (the paper: {%s})."
                     % (", ".join(f["suggested"]), ", ".join(rep.paper["partition"]["fast"])))
    else:
        absent.append("eigen")
    for key in ("claim_hmax", "claim_region"):
        if key in f:
            items.append(f[key][2])
    if "claim_hmax" not in f:
        absent.append("stability")
    if "speedup" in f:
        saving, e_pos = f["speedup"]
        items.append("Fig. 4's multirate run saves %s %% of RK4's time (paper: 82 %%) at e_pos %s."
                     % (fmt(saving, 3), pct(e_pos) if e_pos is not None else "–"))
    best = f.get("control_best")
    if "control_rmse" in f:
        items.append("Control: the multirate predictor at %s lowers the x error's RMSE by %s %% and its IAE by "
                     "%s %% (paper: 12.27 %% and 19.35 %% at Δt_m = 0.15 s)."
                     % (best, fmt(f["control_rmse"][0], 3), fmt(f.get("control_iae", (None,))[0], 3)))
    else:
        absent.append("control")
    for row in f.get("bench_ratios", [])[:3]:
        items.append("Benchmark: %s: %s (%s)." % (row[0], row[2], row[1]))
    if "bench_ratios" not in f:
        absent.append("bench")
    if items:
        sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items)))
    if absent:
        sec.add(para("Not summarised (no results): %s." % ", ".join(absent), "note"))


def part_appendix(rep, sec):
    for study in RUN:
        meta = rep.results.optional(rep.results.json, study, "meta.json")
        if meta is not None:
            sec.add(details("%s/meta.json" % study, json_html(meta)))
        elif os.path.isdir(rep.results.path(study)) and study != "bench":
            sec.add(para("%s/meta.json is missing: rerun `%s` to record the configuration." % (study, RUN[study]), "missing"))
    cmds = ["scripts/install-deps.sh            # Debian packages (as root)",
            "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j",
            "build/quadmr study all --out %s" % rep.results.root]
    cmds += [c for s, c in RUN.items() if s == "bench"]
    cmds.append("build/quadmr report --results %s --out %s" % (rep.results.root, rep.out))
    sec.add(tag("h3", "Commands to reproduce"), Raw("<pre>%s</pre>" % esc("\n".join(cmds))))
    sec.add(para("The paper's numbers come from report/paper_data.json (machine: %s, %s %s)." % (
        rep.paper["machine"]["cpu"], rep.paper["machine"]["memory"], rep.paper["machine"]["kind"]), "note"))


# ------------------------------------------------------------------------- the page

# (id, title, intro, parts); "Where we differ" is built last, from what the others found.
SECTIONS = [
    ("overview", "Results folder", "", [part_overview]),
    ("table2", "Table 2: multirate Euler against RK4",
     "The paper's rule (SPEC 4.2): for each strategy at m = 2 the largest H with e_pos < 10 %, then (H, 2), "
     "(H, 4), (H/2, 2), (H/2, 4). Errors against RK4 at h = 0.001 (the paper's reference) and against CVODE "
     "at 1e-12.", [part_table2, part_table2_search]),
    ("eigen", "Eigen-analysis and partitions (Fig. 2)",
     "Eigenvalues of the closed-loop Jacobian along the trajectory, which modes each state takes part in, "
     "and how the registered partitions compare.", [part_eigenvalues, part_participation, part_partitions, part_suggested]),
    ("worst-variable", "Worst variable (Fig. 3)",
     "MAE of the min-max normalised states for the best Table 2 configuration, and the worst state's trajectory.",
     [part_mae, part_trajectory]),
    ("speedup", "Speed-up (Fig. 4)",
     "RK4 at h = 0.001 against mr-euler-forward with fast step 0.001 and m = 4.", [part_speedup]),
    ("work-precision", "Work-precision (beyond the paper)",
     "Every integrator over a sweep of steps or tolerances: global state error against the exact reference, "
     "against wall time and RHS evaluations.", [part_work_precision, part_pareto_file]),
    ("stability", "Stability (beyond the paper)",
     "Spectral radius of one macro step of each multirate strategy on the linearised closed loop; the paper "
     "claims forward has the largest stability region.", [part_rho, part_hmax, part_region]),
    ("control", "Control application (Figs. 5 and 6)",
     "SPEC 5's in-process stand-in for the paper's Gazebo experiment: x step, latency-delayed 15 Hz pose, "
     "40 Hz P loop, with and without the multirate predictor.", [part_control_main, part_control_ttest, part_control_extras]),
    ("bench", "Benchmarks", "Google Benchmark results: per-call costs, overhead against the RHS-evaluation "
     "limit, and peers.", [part_bench]),
    ("appendix", "Appendix: configuration, versions, machine", "", [part_appendix]),
]

CSS = """
body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}table.wide{font-size:.8em}table.kv td:first-child{font-weight:bold}
tr.hl{background:#fff4d6}tr.failed{background:#fde0e0}.bad{color:#c00;font-weight:bold}
p.missing{background:#fde0e0;border-left:4px solid #c00;padding:.5em}
p.finding{background:#e6f2e6;border-left:4px solid #393;padding:.5em}
p.note{color:#555;font-size:.9em}figure{margin:1em 0}img{max-width:100%}
figcaption{font-size:.9em;color:#444}pre{background:#f6f6f6;padding:.6em;overflow-x:auto}
details{margin:.5em 0}summary{cursor:pointer;color:#225}
"""


def render(rep):
    by_id = {s.sid: s for s in rep.sections}
    order = ["overview", "findings", "differ"] + [sid for sid, *_ in SECTIONS if sid != "overview"]
    secs = [by_id[i] for i in order if i in by_id]
    toc = "".join('<li><a href="#%s">%s</a></li>' % (s.sid, esc(s.title)) for s in secs)
    body = "".join('<h2 id="%s">%s</h2>%s' % (s.sid, esc(s.title), "".join(esc(p) for p in s.parts)) for s in secs)
    title = rep.paper["source"]["title"]
    return ("<!DOCTYPE html><html lang=en><head><meta charset=utf-8><title>quadmr report</title>"
            "<style>%s</style></head><body><h1>quadmr: %s, reproduced</h1>"
            "<p class=note>Generated %s from <code>%s</code>. Paper values are the paper's published numbers "
            "(report/paper_data.json); everything else is computed from the results files.</p>"
            "<ul>%s</ul>%s</body></html>\n" % (
                CSS, esc(title), datetime.datetime.now().isoformat(timespec="seconds"),
                esc(os.path.abspath(rep.results.root)), toc, body))


def build(results_dir, out_dir, svg=False, strict=False):
    with open(os.path.join(HERE, "paper_data.json")) as f:
        paper = json.load(f)
    os.makedirs(out_dir, exist_ok=True)
    rep = Report(Results(results_dir), out_dir, paper, svg, strict)
    if not os.path.isdir(results_dir):
        rep.warn("results folder %s does not exist: run `build/quadmr study all --out %s`" % (results_dir, results_dir))
    for sid, title, intro, parts in SECTIONS:
        rep.section(sid, title, intro, parts)
    rep.section("findings", "What we found", "The answers, each generated from a number in the sections "
                "below.", [part_findings])
    rep.section("differ", "Where we differ from the paper",
                "Each row compares one published number with ours; the comment is generated from the numbers.",
                [part_differ])
    path = os.path.join(out_dir, "index.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write(render(rep))
    return path, rep


def main(argv=None):
    ap = argparse.ArgumentParser(description="Build the quadmr HTML report from a results folder.")
    ap.add_argument("--results", default="results", help="results folder (default: results)")
    ap.add_argument("--out", default=os.path.join("report", "out"), help="output folder (default: report/out)")
    ap.add_argument("--svg", action="store_true", help="also write every figure as SVG")
    ap.add_argument("--strict", action="store_true", help="raise on unexpected errors instead of noting them (for tests)")
    args = ap.parse_args(argv)
    try:
        path, _ = build(args.results, args.out, args.svg, args.strict)
    except OSError as exc:
        print("make_report: %s" % exc, file=sys.stderr)
        return 1
    print("report written to %s" % path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
