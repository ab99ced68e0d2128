"""A page section and the report being built: a part that fails becomes a note in its
section (and one line on stderr), never the end of the page."""

import csv
import html
import os
import re
import shutil
import sys

import matplotlib.pyplot as plt

from .common import RUN
from .loading import ResultProblem
from .markup import Raw, esc, para

# The sections that state answers from other sections' numbers: they never see a number
# from a withheld study or from a section that read damaged rows (issue 26).
ANSWER_SECTIONS = ("advice", "findings", "differ")
# Temporaries being written (figures, pages): removed when a signal ends the report.
PENDING = set()


def one_line(text, limit=300):
    """A message on one line and of bounded length (a note, a line on stderr)."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit] + "... (%d more)" % (len(text) - limit)


def replace_atomically(path, write):
    """write(file) into a temporary beside `path`, renamed to `path` when complete
    (SPEC 6.5): a signal or a full disk leaves the old file or none, never half a file."""
    tmp = os.path.join(os.path.dirname(path) or ".", ".%s.partial-%d" % (os.path.basename(path), os.getpid()))
    PENDING.add(tmp)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        PENDING.discard(tmp)
        if os.path.exists(tmp):
            os.remove(tmp)


def write_rows_csv(path, columns, rows):
    """Rows (dicts) as a CSV with `columns`, under a temporary name renamed when complete
    (replace_atomically): floats with 6 significant digits, None as an empty cell."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)

    def write(tmp):
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(columns)
            for r in rows:
                w.writerow(["" if r.get(c) is None else ("%.6g" % r[c] if isinstance(r.get(c), float) else r[c])
                            for c in columns])
    replace_atomically(path, write)


class Facts(dict):
    """The numbers each section found.  A fact set by a section that read a withheld study
    or damaged rows is kept for that section but hidden from the answer sections."""

    def __init__(self, rep):
        super().__init__()
        self.rep = rep
        self.origin = {}

    def _note(self, key):
        if key not in self.origin and self.rep.current is not None:
            self.origin[key] = self.rep.current.sid

    def _hidden(self, key):
        cur = self.rep.current
        return (cur is not None and cur.sid in ANSWER_SECTIONS and self.origin.get(key) != cur.sid
                and self.origin.get(key) in self.rep.tainted)

    def __setitem__(self, key, value):
        self._note(key)
        super().__setitem__(key, value)

    def setdefault(self, key, default=None):
        if not dict.__contains__(self, key):
            self[key] = default
        return self[key]

    def __getitem__(self, key):
        if self._hidden(key):
            raise KeyError(key)
        return super().__getitem__(key)

    def get(self, key, default=None):
        return default if self._hidden(key) or not dict.__contains__(self, key) else dict.__getitem__(self, key)

    def __contains__(self, key):
        return dict.__contains__(self, key) and not self._hidden(key)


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
    def __init__(self, results, out, paper, svg=False, strict=False, appendix=()):
        self.results = results
        self.out = out
        self.paper = paper
        self.svg = svg
        self.strict = strict
        self.sections = []
        self.facts = Facts(self)  # numbers each section found, compared with the paper at the end
        self.tainted = {}  # section id -> why its facts are hidden from the answer sections
        self._warned = set()
        self._warned_studies = set()  # studies stderr has had a line about
        self._names = set()
        self.appendix_rules = [re.compile(p + "$") for p in appendix]
        self.appendix_figures = {}  # section id -> figure fragments drawn on the appendix page
        self.appendix_subsections = {}  # section id -> [(title, html)] moved there by the page
        self.own_pages = {}  # file name -> html of a section on a page of its own (page.OWN_PAGES)
        self.current = None  # the section whose parts are running
        self.unwritten = []  # files that could not be written ("path (why)")

    def unwritable(self, path, exc):
        """A file the report could not write: said, and the exit code is 1 (issue 37: a
        full disk left results/advice.csv unwritten with exit 0)."""
        self.unwritten.append("%s (%s)" % (path, getattr(exc, "strerror", None) or exc))
        self.warn("could not write %s (%s)" % (path, exc))

    def warn(self, line):
        line = one_line(line)
        if line not in self._warned:
            self._warned.add(line)
            print("make_report: " + line, file=sys.stderr)

    def section(self, sid, title, intro, parts):
        sec = Section(sid, title)
        if intro:
            sec.add(para(intro))
        res = self.results
        res.reader, res.answer = sid, sid in ANSWER_SECTIONS
        try:
            for part in parts:
                self.attempt(sec, part)
        finally:
            res.reader, res.answer = None, False
        try:
            sec.parts[:0] = self.data_notes(sec)
        except Exception as exc:  # the notes must not cost the page either
            if self.strict:
                raise
            sec.parts.insert(0, para("could not check the data of this section (%s: %s)" % (
                type(exc).__name__, one_line(exc, 200)), "missing"))
        self.sections.append(sec)
        return sec

    def data_notes(self, sec):
        """The notes at the top of a section on the data it used: a study whose meta.json
        does not vouch for its files, damaged rows left out, studies withheld here."""
        res, notes = self.results, []
        studies = [sec.sid] if sec.sid in RUN else []
        studies += sorted(s for s in res.read_by.get(sec.sid, ()) if s not in studies)
        if sec.sid in ANSWER_SECTIONS:
            left = [(s, res.withheld(s)) for s in studies if res.withheld(s)]
            left += [(sid, why) for sid, why in self.tainted.items() if sid not in dict(left)]
            if left:
                notes.append(para("Left out of this section: " + "; ".join(
                    "%s (%s)" % (s, why) for s, why in left) + ". Those sections show what is wrong.", "missing"))
            return notes
        for s in studies:
            why = res.status(s)
            if why:
                self.tainted.setdefault(sec.sid, "results/%s: %s" % (s, why))
                notes.append(para(one_line(
                    "%s: %s. Its numbers are withheld from \u201cUse this when\u201d and \u201cWhat we found\u201d; "
                    "the figures and tables below show the files as they are, for inspection only. Rerun `%s`." % (
                        "This study" if s == sec.sid else "results/" + s, why, RUN.get(s, "build/quadmr study " + s)),
                    600), "missing"))
                if s not in self._warned_studies:
                    self._warned_studies.add(s)
                    self.warn("results/%s: %s; its numbers are left out of the findings" % (s, why))
            for name, items in res.damage.get(s, {}).items():
                self.tainted.setdefault(sec.sid, "results/%s/%s has damaged values" % (s, name))
                shown = "; ".join("%s %s" % (w, r) for w, r in items[:5])
                more = " and %d more" % (len(items) - 5) if len(items) > 5 else ""
                noun = ("value" if name.endswith(".json") else "row") + ("" if len(items) == 1 else "s")
                notes.append(para(one_line("results/%s/%s: %d damaged %s left out of this page (%s%s); the "
                                           "numbers of this section are not used in \u201cWhat we found\u201d." % (
                                               s, name, len(items), noun, shown, more), 600), "missing"))
                self.warn("results/%s/%s: %d damaged %s left out (%s%s)" % (s, name, len(items), noun, shown, more))
        return notes

    def attempt(self, sec, part):
        self.current = sec
        try:
            part(self, sec)
        except ResultProblem as exc:
            self.problem(sec, exc)
        except Exception as exc:  # a malformed file must not cost the whole page
            if self.strict:
                raise
            if isinstance(exc, OSError):  # a figure or a copy the disk refused: the exit code says so
                self.unwritten.append("%s (%s)" % (exc.filename or "a file of section " + sec.sid,
                                                   exc.strerror or exc))
            msg = "could not draw %s (%s: %s)" % (part.__name__.replace("part_", ""), type(exc).__name__, one_line(exc, 200))
            if sec.sid in RUN:
                msg += "; check results/%s or rerun `%s`" % (sec.sid, RUN[sec.sid])
            sec.problem(msg)
            self.warn(msg)
        finally:
            plt.close("all")

    def problem(self, sec, exc):
        sec.problem(one_line(exc.advice(), 600))
        self.warn(exc.advice())
        self._warned_studies.add(exc.study)

    def json_or_note(self, sec, study, name):
        """A JSON file the part can do without: {} and a note when it is missing."""
        try:
            obj = self.results.json(study, name)
            return obj if isinstance(obj, dict) else {}
        except ResultProblem as exc:
            self.problem(sec, exc)
            return {}

    def raw_link(self, study, name=""):
        """A link to a results file (the page links raw data, it does not paste it).  The file
        is copied to out/data/<study>/ and linked relative to the page, so the links still
        work when out/ is copied elsewhere."""
        src = self.results.path(study, name)
        label = "%s/%s" % (study, name) if name else study + "/"
        rel = "data/" + label
        dest = os.path.join(self.out, "data", study, name)
        try:
            if os.path.isdir(src):
                for f in sorted(os.listdir(src)):
                    if os.path.isfile(os.path.join(src, f)):
                        os.makedirs(dest, exist_ok=True)
                        replace_atomically(os.path.join(dest, f),
                                           lambda tmp, f=f: shutil.copy2(os.path.join(src, f), tmp))
            elif os.path.isfile(src):
                os.makedirs(os.path.dirname(dest), exist_ok=True)
                replace_atomically(dest, lambda tmp: shutil.copy2(src, tmp))
        except OSError as exc:
            self.unwritable(dest, exc)
        return Raw('<a href="%s"><code>%s</code></a>' % (html.escape(rel), esc(label)))

    def figure(self, fig, name, caption, appendix=False):
        """The figure saved beside the page; its HTML, or with appendix=True an empty
        fragment, the figure going to the appendix under its section's name."""
        base = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
        stem, n = base, 2
        while stem in self._names:
            stem, n = "%s_%d" % (base, n), n + 1
        self._names.add(stem)
        replace_atomically(os.path.join(self.out, stem + ".png"),
                           lambda tmp: fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight"))
        link = ""
        if self.svg:
            replace_atomically(os.path.join(self.out, stem + ".svg"),
                               lambda tmp: fig.savefig(tmp, format="svg", bbox_inches="tight"))
            link = ' (<a href="%s.svg">SVG</a>)' % stem
        plt.close(fig)
        html_fig = Raw('<figure id="fig-%s"><img src="%s.png" alt="%s" loading="lazy"><figcaption>%s%s</figcaption>'
                       '</figure>' % (stem, stem, esc(caption), esc(caption), link))
        if appendix or any(r.match(stem) for r in self.appendix_rules):
            sid = self.current.sid if self.current is not None else "other"
            self.appendix_figures.setdefault(sid, []).append(html_fig)
            return Raw("")
        return html_fig
