"""The results folder: CSV files held column by column, JSON files, and the problem a
missing or unusable file becomes (shown in the page in place of the part)."""

import csv
import json
import os
from collections import OrderedDict

import numpy as np

from .common import RUN, to_float


class ResultProblem(Exception):
    """A results file is missing or unusable; the page shows `message` in place of the part."""

    def __init__(self, study, message):
        super().__init__(message)
        self.study = study
        self.message = message

    def advice(self):
        return "%s: run `%s`, then rebuild the report." % (self.message, RUN.get(self.study, "build/quadmr study " + self.study))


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
