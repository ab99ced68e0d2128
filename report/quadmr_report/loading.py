"""The results folder: CSV files held column by column, JSON files, and the problem a
missing or unusable file becomes (shown in the page in place of the part)."""

import csv
import io
import json
import math
import os
import re
from collections import OrderedDict

import numpy as np

from .common import RUN, to_float


def _no_duplicate_keys(pairs):
    """object_pairs_hook: a key twice in one object is damage, not its last value (issue 37:
    a meta.json with two "status" keys vouched for its study by the last one)."""
    obj = {}
    for k, v in pairs:
        if k in obj:
            raise ValueError("the key %s appears twice in one object" % json.dumps(k)[:80])
        obj[k] = v
    return obj


def load_json(f):
    """json.load, refusing duplicate keys (ValueError)."""
    return json.load(f, object_pairs_hook=_no_duplicate_keys)


class ResultProblem(Exception):
    """A results file is missing or unusable; the page shows `message` in place of the part."""

    def __init__(self, study, message):
        super().__init__(message)
        self.study = study
        self.message = message

    def advice(self):
        return "%s: run `%s`, then rebuild the report." % (self.message, RUN.get(self.study, "build/quadmr study " + self.study))


# Checked data (issue 26): a row whose numbers cannot be trusted is left out of the table
# and listed as damaged; the sections see only the rows that passed.  A damaged row is one
# that is cut (fewer or more fields than the header, or the file's last row without its
# newline: every writer ends its rows with one, SPEC 6.5), repeats the header, holds a word
# in a numeric column, or a non-finite or empty value in a column that must be finite.
#
# A column is numeric when this table names it below or when most of its cells are numbers.
# The columns that must be finite are named per file (SPEC 6.3 and what the sections
# compute with); the writers put nan/inf in others (a band not reached, a coupling of the
# partition none), which stay as they are.  In a file with a `status` column a row whose
# status is not ok may hold non-finite values: that is how a failed run is written.
FINITE = {
    "eigen/eigenvalues.csv": "*", "eigen/participation.csv": ("t", "mode", "factor"),
    "eigen/gap.csv": ("t",),
    "table2/table2.csv": "*", "table2/table2_wide.csv": "*",
    "table2/search.csv": ("H", "m", "e_pos", "e_pos_paper", "e_pos_exact"),
    "table2/single_rate.csv": ("case", "H", "m", "h", "e_pos_paper", "time_us_median"),
    "table2/single_rate_bracket.csv": ("case", "h", "e_pos_paper", "time_us_median"),
    "worst-variable/mae.csv": "*", "worst-variable/mae_paper_H.csv": "*",
    "worst-variable/trajectory.csv": "*", "worst-variable/trajectory_paper_H.csv": "*",
    "speedup/runs.csv": "*", "speedup/sweep.csv": ("h", "e_pos", "global_error", "time_us_median"),
    "work-precision/points.csv": ("parameter", "error", "e_pos", "time_us", "time_us_median", "rhs_evals"),
    "stability/rho.csv": ("m", "H", "t", "rho"), "stability/hmax.csv": ("m", "hmax"),
    "stability/hmax_by_time.csv": ("m", "t", "hmax"), "stability/region.csv": ("m", "H", "a", "b", "c", "d", "rho"),
    "control/runs.csv": ("seed", "rmse_x", "iae_x", "rmse_y", "iae_y", "rmse_z", "iae_z", "rmse_psi", "iae_psi"),
    "control/error_x.csv": ("t", "e_x"),
    "crossover/points.csv": ("tau_m", "parameter", "error", "e_pos", "time_us", "time_us_median", "rhs_evals"),
    "crossover/bands.csv": ("tau_m", "separation", "error_target"),
    "crossover/separation.csv": ("tau_m", "t", "separation"),
    "scale/runs.csv": ("N", "wall_s", "us_per_vehicle_step", "ms_per_vehicle", "rhs_evals_per_vehicle"),
    "scale/precision.csv": ("N", "parameter", "error", "e_pos", "time_us", "time_us_median", "rhs_evals"),
}
# Columns whose numbers must be positive and plausible where the writer put a number
# (issue 37: a factor of -1.53 or 1e300, or a tau_m of -0.002, reached "What we found"):
# (lowest, highest) with the lowest excluded; "nan" (a band not reached) stays a value, an
# empty cell, inf or a number outside the range is a damaged row.  A cost factor is a
# ratio of two measured costs: beyond 1e9 it is not a measurement.
_FACTOR = (0.0, 1e9)
_COST = (0.0, 1e15)
POSITIVE = {
    "crossover/bands.csv": {"tau_m": (0.0, 1e3), "separation": (0.0, 1e15), "error_target": (0.0, 1e3),
                            "factor": _FACTOR, "factor_ci95_low": _FACTOR, "factor_ci95_high": _FACTOR,
                            "dominance_factor": _FACTOR, "dominance_factor_ci95_low": _FACTOR,
                            "dominance_factor_ci95_high": _FACTOR, "best_single_cost": _COST,
                            "best_multirate_cost": _COST,
                            **{k % who: _FACTOR for who in ("same_code", "cvode")
                               for k in ("factor_over_%s", "factor_over_%s_ci95_low", "factor_over_%s_ci95_high")}},
    "crossover/points.csv": {"tau_m": (0.0, 1e3)},
    "crossover/separation.csv": {"tau_m": (0.0, 1e3)},
}
# Columns where +inf is a value, not damage: rho of a step that blows up (SPEC 6.3).
PLUS_INF = {"stability/rho.csv": ("rho",), "stability/region.csv": ("rho",)}
# Text columns that may hold numbers (names, flags, reasons).
TEXT_COLUMNS = {"strategy", "partition", "method", "status", "reason", "setting", "state", "scenario",
                "set", "chosen", "note", "verdict", "metric", "cost_measure", "basis", "kind", "name",
                "label", "model", "context", "class", "multirate", "interval", "parameter_name",
                "settings", "predictor", "sweep", "worst", "extended", "suggested_fast", "met_threshold",
                "linear_solver", "mode_label", "fast", "fast_states", "family", "variant", "group",
                "methods", "bound", "tau_m_values", "status_reason", "published_file", "runner_up",
                "runner_up_partition", "best_single", "best_multirate", "cheapest", "cheapest_partition",
                "equal_accuracy_verdict", "dominates", "dominant", "dominant_partition",
                "more_accurate_at_loosest", "not_reached_kind", "winner", "dominant_settings",
                "dominant_parameter_name", "same_code_baseline", "same_code_baseline_partition",
                "verdict_over_same_code", "cvode_baseline", "cvode_baseline_partition", "verdict_over_cvode"}
FLAG_WORDS = {"true", "false", "yes", "no", ""}
OK_STATUS = {"ok", ""}


def _parses(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


def _short(v, n=40):
    v = str(v)
    return v if len(v) <= n else v[:n] + "... (%d more)" % (len(v) - n)


class Table:
    """A CSV file held column by column: stability/rho.csv can have ~10^6 rows, too many
    for a dict per row.  Values stay text until a caller asks for numbers.  `damaged` lists
    (line, reason) of the rows left out."""

    def __init__(self, columns, data, name="", damaged=()):
        self.columns = columns
        self.data = data
        self.name = name
        self.damaged = list(damaged)
        self._num = {}
        self._numeric = {}

    @classmethod
    def read(cls, path, name):
        with open(path, newline="", encoding="utf-8", errors="replace") as f:
            text = f.read()
        return cls.parse(text, name)

    @classmethod
    def parse(cls, text, name):
        """The table of a CSV text, its damaged rows left out (see FINITE above)."""
        if text.startswith("\ufeff"):  # a byte-order mark (a spreadsheet's save) is not part of a name
            text = text[1:]
        if "\0" in text:
            text = text.replace("\0", "\ufffd")  # the csv module refuses NUL outright
        ends = text.endswith(("\n", "\r"))
        reader = csv.reader(io.StringIO(text), skipinitialspace=True)
        columns = [c.strip() for c in next(reader, [])]
        if not columns or columns == [""]:
            raise ValueError("empty file or empty header")
        if len(set(columns)) != len(columns):
            dup = sorted({c for c in columns if columns.count(c) > 1})
            raise ValueError("the header names %s twice" % ", ".join(dup))
        n = len(columns)
        data = OrderedDict((c, []) for c in columns)
        # Appending cell by cell beats building row lists and transposing on 10^6 rows.
        appends = [v.append for v in data.values()]
        lines, damaged, last = [], [], None
        first = columns[0]
        for row in reader:
            last = reader.line_num
            if len(row) == n and row[0].strip() != first:
                for add, v in zip(appends, row):
                    add(v)
                lines.append(last)
            elif not row:
                continue
            elif [c.strip() for c in row] == columns:
                damaged.append((last, "repeats the header"))
            elif len(row) != n:
                damaged.append((last, "has %d fields, the header %d" % (len(row), n)))
            else:  # a row whose first cell is the first column's name, the rest not the header
                for add, v in zip(appends, row):
                    add(v)
                lines.append(last)
        if lines and not ends and lines[-1] == last:
            damaged.append((lines.pop(), "is cut: the file ends inside it (no newline after the last row)"))
            for v in data.values():
                v.pop()
        elif not ends and damaged and damaged[-1][0] == last and "fields" in damaged[-1][1]:
            damaged[-1] = (last, damaged[-1][1] + ", and the file ends inside it")
        nums = {}
        bad = cls._check(columns, data, lines, name, nums)
        if bad:
            damaged += list(bad.items())
            keep = [i for i, ln in enumerate(lines) if ln not in bad]
            data = OrderedDict((c, [v[i] for i in keep]) for c, v in data.items())
            nums = {c: v[keep] for c, v in nums.items()}
        damaged.sort()
        tbl = cls(columns, data, name, damaged)
        tbl._num.update(nums)  # parsed once: what num() would compute
        return tbl

    @staticmethod
    def _check(columns, data, lines, name, nums):
        """{line: reason} of the rows with a bad number; the numeric columns' values into
        `nums` (nan where a cell is not a number)."""
        bad = {}
        if not lines:
            return bad
        finite = FINITE.get(name, ())
        plus_inf = PLUS_INF.get(name, ())
        positive = POSITIVE.get(name, {})
        status = data.get("status")
        for c in columns:
            if c in TEXT_COLUMNS:
                continue
            cells = data[c]
            must = finite == "*" or c in finite
            try:
                vals = np.array(cells, dtype=float)  # the fast path: every cell a number
                words = ()
            except ValueError:
                parsed = [_parses(v) for v in cells]
                n_words = sum(1 for v, ok in zip(cells, parsed) if not ok and v.strip().lower() not in FLAG_WORDS)
                if not must and (not any(parsed) or sum(parsed) < 4 * n_words):
                    continue  # not 80 % numbers: a text column (lists, names) with some numbers
                words = {i for i, (v, ok) in enumerate(zip(cells, parsed))
                         if not ok and (must or v.strip().lower() not in FLAG_WORDS)}
                vals = np.array([float(v) if ok else np.nan for v, ok in zip(cells, parsed)])
            nums[c] = vals
            for i in sorted(words):
                what = "is empty" if cells[i].strip() == "" else "= '%s' is not a number" % _short(cells[i])
                bad.setdefault(lines[i], "%s %s" % (c, what))
            if c in positive:
                low, high = positive[c]
                for i, (v, x) in enumerate(zip(cells, vals)):
                    if i in words or (status is not None and status[i].strip().lower() not in OK_STATUS):
                        continue
                    if v.strip() == "":
                        bad.setdefault(lines[i], "%s is empty" % c)
                    elif not math.isnan(x) and not (low < x <= high):
                        bad.setdefault(lines[i], "%s = '%s' is not a number in (%g, %g]" % (c, _short(v), low, high))
            if not must:
                continue
            nonfinite = ~np.isfinite(vals)
            if c in plus_inf:
                nonfinite &= ~(vals == np.inf)
            for i in np.flatnonzero(nonfinite):
                if i in words or (status is not None and status[i].strip().lower() not in OK_STATUS):
                    continue  # a failed run's row: its values are what the run reached
                bad.setdefault(lines[i], "%s = '%s' is not a finite number" % (c, _short(cells[i])))
        return bad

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


# JSON keys whose value is a number when the writer wrote one (null stands for its nan):
# a string or a boolean there is damage, as is NaN or Infinity anywhere (no writer of
# ours spells them: nlohmann::json writes null).
NUMERIC_KEY = re.compile(r"^(p|t|dof|h|H|m|N|mean|median|factor|real_time|cpu_time|iterations|wall_time_s)$"
                         r"|(_percent|percent_.*|_mean|_median|_us|_us_.*|_low|_high|_h|_h_interpolated|"
                         r"_factor|_ratio|_error|_time_s)$|^(e_pos|saving_percent|improvement|reduction)")


def _zero_counter_cvs(obj):
    """Google Benchmark's own nan, set to None (our nan) in place: with repetitions it
    writes a `cv` aggregate, stddev / mean, for every counter, and a counter that is 0 in
    every repetition (jacobian_evals of an explicit method) has cv = 0/0 = NaN.  That is a
    value, not damage, when the same run's `mean` aggregate holds 0 for it; any other
    non-finite value stays for scrub_json to report."""
    runs = obj.get("benchmarks") if isinstance(obj, dict) else None
    if not isinstance(runs, list):
        return
    means = {b.get("run_name"): b for b in runs
             if isinstance(b, dict) and b.get("run_type") == "aggregate" and b.get("aggregate_name") == "mean"}
    for b in runs:
        if not (isinstance(b, dict) and b.get("run_type") == "aggregate" and b.get("aggregate_name") == "cv"):
            continue
        mean = means.get(b.get("run_name"), {})
        for k, v in b.items():
            if isinstance(v, float) and math.isnan(v) and mean.get(k) == 0:
                b[k] = None


def scrub_json(obj, path=""):
    """Damaged values removed from a JSON value, in place; returns [(path, reason)]."""
    found = []
    if not path:
        _zero_counter_cvs(obj)
    if isinstance(obj, dict):
        for k in list(obj):
            v = obj[k]
            where = "%s.%s" % (path, k) if path else str(k)
            if isinstance(v, (dict, list)):
                found += scrub_json(v, where)
            elif isinstance(v, float) and not math.isfinite(v):
                found.append((where, "%s is not a finite number" % v))
                del obj[k]
            elif isinstance(v, (str, bool)) and NUMERIC_KEY.search(str(k)):
                found.append((where, "= %s is not a number" % _short(json.dumps(v))))
                del obj[k]
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            where = "%s[%d]" % (path, i)
            if isinstance(v, (dict, list)):
                found += scrub_json(v, where)
            elif isinstance(v, float) and not math.isfinite(v):
                found.append((where, "%s is not a finite number" % v))
                obj[i] = None
    return found


class Results:
    """The results folder; a missing or unreadable file raises ResultProblem.

    Besides the files it keeps what the report must say about them: the damaged rows and
    values of each study (`damage`), a study's status when its meta.json does not vouch for
    its files (`status`), and which studies the answer sections may not use (`withheld`)."""

    # A file written more than this long after its study's meta.json was not written by
    # that run (SPEC 6.5: meta.json is written last); the margin allows for a copy (cp -r).
    STALE_S = 5.0

    def __init__(self, root):
        self.root = root
        self.damage = OrderedDict()  # study -> OrderedDict(file name -> [(where, reason)])
        self._status = {}
        self.reader = None  # the section reading, set by Report
        self.answer = False  # True while an answer section reads: withheld studies raise
        self.read_by = {}  # section id -> set of studies it read

    def path(self, study, name=""):
        return os.path.join(self.root, study, name)

    def _locate(self, study, name):
        if self.reader is not None:
            self.read_by.setdefault(self.reader, set()).add(study)
        if not os.path.isdir(self.path(study)):
            raise ResultProblem(study, "the study `%s` has no results (%s is missing)" % (study, self.path(study)))
        if self.answer:
            why = self.withheld(study)
            if why:
                raise Withheld(study, why)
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
                meta = load_json(f)
            return meta if isinstance(meta, dict) else {}
        except (OSError, ValueError):
            return {}

    def failure(self, study):
        """The reason meta.json gives when the study's status is not ok, else ''."""
        meta = self.meta(study)
        status = str(meta.get("status", "ok"))
        if status.lower() == "ok":
            return ""
        return "status %s, %s" % (status, meta.get("error") or meta.get("reason") or meta.get("signal")
                                  or "no reason given")

    def status(self, study):
        """'' when meta.json vouches for the study's files, else why not (one sentence):
        missing, not a file, not JSON, a status other than ok, or files written after it."""
        if study in self._status:
            return self._status[study]
        why = ""
        folder, meta = self.path(study), self.path(study, "meta.json")
        if study == "bench" or not os.path.isdir(folder):
            pass  # bench/run_bench.sh writes no meta.json; a missing folder has its own note
        elif os.path.isdir(meta):
            why = "its meta.json is a directory, not the file a finished run writes"
        elif not os.path.isfile(meta):
            why = "it has no meta.json (a study writes it last: the run did not finish, or the files are not from a run)"
        else:
            try:
                with open(meta, encoding="utf-8") as f:
                    obj = load_json(f)
                if not isinstance(obj, dict):
                    raise ValueError("not a JSON object")
            except (OSError, ValueError) as exc:
                why = "its meta.json cannot be read (%s)" % _short(exc, 120)
            else:
                status = str(obj.get("status", "ok"))
                if status.lower() != "ok":
                    reason = obj.get("error") or obj.get("reason") or obj.get("signal")
                    why = "its meta.json says status \"%s\"%s: the files beside it may be partial or from an earlier run" % (
                        _short(status), " (%s)" % _short(reason, 160) if reason else "")
                else:
                    listed = (obj.get("settings") or {}).get("files") if isinstance(obj.get("settings"), dict) else None
                    lost = sorted(f for f in listed if not os.path.isfile(os.path.join(folder, str(f)))) \
                        if isinstance(listed, dict) else []
                    t_meta = os.path.getmtime(meta)
                    newer = sorted(f for f in os.listdir(folder) if f != "meta.json"
                                   and os.path.isfile(os.path.join(folder, f))
                                   and os.path.getmtime(os.path.join(folder, f)) > t_meta + self.STALE_S)
                    if lost:
                        why = "its meta.json lists %s, which %s missing" % (", ".join(map(str, lost[:5])),
                                                                           "is" if len(lost) == 1 else "are")
                    elif newer:
                        why = "%s %s written after its meta.json (which a run writes last), so not by that run" % (
                            ", ".join(newer[:5]) + (" and %d more" % (len(newer) - 5) if len(newer) > 5 else ""),
                            "was" if len(newer) == 1 else "were")
        self._status[study] = why
        return why

    def withheld(self, study):
        """Why the answer sections may not use the study's numbers, or ''."""
        why = self.status(study)
        if why:
            return why
        if self.damage.get(study):
            names = ["results/%s/%s" % (study, n) for n in self.damage[study]]
            return "%s %s damaged values" % (", ".join(names), "has" if len(names) == 1 else "have")
        return ""

    def _record(self, study, name, items):
        if items:
            self.damage.setdefault(study, OrderedDict())[name] = list(items)

    def table(self, study, name):
        path = self._locate(study, name)
        try:
            tbl = Table.read(path, "%s/%s" % (study, name))
        except (OSError, ValueError, csv.Error, UnicodeError) as exc:
            raise ResultProblem(study, "%s cannot be read (%s)" % (path, _short(exc, 160)))
        self._record(study, name, [("line %d" % ln, why) for ln, why in tbl.damaged])
        if self.answer and tbl.damaged:
            raise Withheld(study, self.withheld(study))
        if not len(tbl):
            raise ResultProblem(study, "%s has no rows%s" % (path, " that are not damaged" if tbl.damaged else ""))
        return tbl

    def json(self, study, name):
        path = self._locate(study, name)
        try:
            with open(path, encoding="utf-8") as f:
                obj = load_json(f)
            found = scrub_json(obj)
        except (OSError, ValueError, RecursionError) as exc:  # (nested too deep for Python)
            self._record(study, name, [("the file", "cannot be read (%s)" % _short(exc, 120))])
            raise ResultProblem(study, "%s cannot be read (%s)" % (path, _short(exc, 160) or type(exc).__name__))
        self._record(study, name, found)
        if self.answer and self.damage.get(study, {}).get(name):
            raise Withheld(study, self.withheld(study))
        return obj

    def optional(self, loader, study, name):
        try:
            return loader(study, name)
        except ResultProblem:  # Withheld too: the section's top note says why
            return None


class Withheld(ResultProblem):
    """An answer section asked for a study whose numbers are withheld."""

    def advice(self):
        return "%s is left out here: %s (see its section)." % (self.study, self.message)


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
